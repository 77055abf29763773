"""Status codes mapped to exception classes carrying the library's message."""
from ._lib import C, lib


class ShellfragError(Exception):
    """An error reported by libshellfrag: .status is the code, str() the message."""

    def __init__(self, status, message):
        super().__init__(message)
        self.status = status


class InvalidArgument(ShellfragError, ValueError):
    pass


class OutOfMemory(ShellfragError, MemoryError):
    pass


class VersionMismatch(ShellfragError):
    pass


class OutOfRange(ShellfragError):
    pass


class HullError(ShellfragError):
    pass


class Canceled(ShellfragError):
    pass


class StateError(ShellfragError):
    pass


class InternalError(ShellfragError):
    pass


class FileError(ShellfragError, OSError):
    pass


class FormatError(ShellfragError):
    pass


class UnstableTimeStep(ShellfragError):
    pass


class NotFound(ShellfragError, LookupError):
    pass


_BY_CODE = {
    C["SF_EINVAL"]: InvalidArgument, C["SF_ENOMEM"]: OutOfMemory, C["SF_EVERSION"]: VersionMismatch,
    C["SF_ERANGE"]: OutOfRange, C["SF_EHULL"]: HullError, C["SF_ECANCELED"]: Canceled,
    C["SF_ESTATE"]: StateError, C["SF_EINTERNAL"]: InternalError, C["SF_EIO"]: FileError,
    C["SF_EFORMAT"]: FormatError, C["SF_EUNSTABLE"]: UnstableTimeStep, C["SF_ENOTFOUND"]: NotFound,
}


def check(status, errmsg=None):
    """Raise the exception for a non-zero status. errmsg: a handle's own message getter."""
    if status == 0:
        return
    msg = ""
    if errmsg is not None:
        msg = errmsg() or ""
    if not msg:
        msg = lib.sf_last_error().decode("utf-8", "replace")
    text = lib.sf_strerror(status).decode()
    raise _BY_CODE.get(status, ShellfragError)(status, "%s: %s" % (text, msg) if msg else text)
