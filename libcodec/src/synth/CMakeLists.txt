# module synth: sources added by its implementation
