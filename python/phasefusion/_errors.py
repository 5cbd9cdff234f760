"""The exceptions: one base class carrying the library's pf_status and message, one subclass per
status (include/phasefusion.h, pf_status)."""


class Error(Exception):
    """A failed libphasefusion call. `status` is the pf_status code, `message` pf_last_error()'s
    text, which names the field or file that is wrong."""

    status = 4  # PF_ERROR_INTERNAL unless a subclass says otherwise

    def __init__(self, message, status=None):
        super().__init__(message)
        self.message = message
        if status is not None:
            self.status = status


class BadInputError(Error, ValueError):
    """PF_ERROR_BAD_INPUT: the request or a file's content is wrong; the message names it."""

    status = 1


class FileError(Error, OSError):
    """PF_ERROR_IO: a file could not be read (or, for Motion.save, written)."""

    status = 2

    def __init__(self, message, status=None):
        Error.__init__(self, message, status)

    def __str__(self):
        return self.message


class Cancelled(Error):
    """PF_ERROR_CANCELLED: the progress callback returned True (or raised)."""

    status = 3


class InternalError(Error):
    """PF_ERROR_INTERNAL: a bug or a library fault."""

    status = 4


class UnsupportedError(Error):
    """PF_ERROR_UNSUPPORTED: not in this build (reserved: every format and request is built today)."""

    status = 5


class LibraryNotFound(Error, ImportError):
    """libphasefusion could not be found or loaded, or speaks another ABI."""

    status = 4

    def __init__(self, message):
        Error.__init__(self, message)

    def __str__(self):
        return self.message


class Notice(UserWarning):
    """What the CLI warns about on stderr for a request (words a prompt has that the model does not
    know, read as <unk>): generate() warns with it; Motion.notices keeps them."""


_BY_STATUS = {c.status: c for c in (BadInputError, FileError, Cancelled, InternalError, UnsupportedError)}


def error_for_status(status, message):
    cls = _BY_STATUS.get(status, Error)
    return cls(message, status)
