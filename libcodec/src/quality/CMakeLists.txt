# module quality: sources added by its implementation
