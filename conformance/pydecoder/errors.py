"""Error kinds of a reader (spec/t3dv-format.md section 10)."""


class DecodeError(Exception):
    """A defect in the file: the decoder stops and writes nothing.

    kind is one of 'parse', 'corrupt', 'unsupported', 'limit'."""

    def __init__(self, kind, where, what):
        super().__init__(f"{where}: {what}")
        self.kind = kind


def parse(where, what):
    return DecodeError("parse", where, what)


def corrupt(where, what):
    return DecodeError("corrupt", where, what)


def unsupported(where, what):
    return DecodeError("unsupported", where, what)


def limit(where, what):
    return DecodeError("limit", where, what)
