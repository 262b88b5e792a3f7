"""Errors of the probeseq package: one exception carrying the library's
result code (libformat/pseq.h, append-only) and its message."""

# pseq_result_t values (libformat/pseq.h); never renumbered.
OK = 0
INVALID_ARGUMENT = 1
OUT_OF_MEMORY = 2
IO = 3
BAD_MAGIC = 4
VERSION = 5
TRUNCATED = 6
CHECKSUM = 7
CORRUPT = 8
DECOMPRESS = 9
LIMIT = 10
NO_INDEX = 11
NOT_FOUND = 12
UNSUPPORTED = 13
EXISTS = 14
COMPRESS = 15
BUFFER_TOO_SMALL = 16
WRONG_KIND = 17
STATE = 18


class ProbeseqError(Exception):
    """A failed library call: `code` is the pseq_result_t, `message` the
    library's text with its values, `path` the file concerned (or None)."""

    def __init__(self, code, message, path=None):
        self.code = int(code)
        self.message = message
        self.path = path
        prefix = f"{path}: " if path and not message.startswith(str(path)) else ""
        super().__init__(prefix + message)
