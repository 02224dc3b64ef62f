# module topology: sources added by its implementation
