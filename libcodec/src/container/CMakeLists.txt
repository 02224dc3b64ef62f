# module container: sources added by its implementation
