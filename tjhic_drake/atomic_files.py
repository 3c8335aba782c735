"""Files written whole or not at all, for every floor of the package (the runs' output
folders, the studies, the arm-model cache, the report scripts).

:func:`write_atomically` writes a file to a temporary name in the same folder, flushes it
to disk and moves it into place with ``os.replace``, so a reader sees the old file, the
new one, or none: never a truncated one. When the disk is full (or a file-size limit is
hit) the temporary file is removed and :class:`OutputWriteError` says which file and
why.
"""

import errno
import os
import typing
from pathlib import Path

from tjhic_drake.errors import TjhicDrakeError

#: The temporary files' suffix (an output folder's clean-up removes strays).
TMP_SUFFIX = ".partial"


class OutputWriteError(TjhicDrakeError):
    """A file of the output folder could not be written (it is absent, not truncated)."""

    def __init__(self, path: Path, cause: BaseException):
        self.path = Path(path)
        if isinstance(cause, OSError) and cause.errno in (errno.ENOSPC, errno.EDQUOT,
                                                          errno.EFBIG):
            why = f"the disk is full ({os.strerror(cause.errno)})"
        elif isinstance(cause, OSError):
            why = cause.strerror or str(cause)
        else:
            why = f"{type(cause).__name__}: {cause}"
        self.why = why
        super().__init__(f"could not write {self.path}: {why}; it was not written")


def can_write_in(folder: Path, make: bool = False) -> bool:
    """Whether a file can be made in ``folder`` (made first when ``make``): a probe
    file, removed at once (permissions alone say yes for root on /proc)."""
    try:
        if make:
            Path(folder).mkdir(parents=True, exist_ok=True)
        probe = Path(folder) / f".probe_{os.getpid()}{TMP_SUFFIX}"
        probe.write_bytes(b"")
        probe.unlink()
        return True
    except OSError:
        return False


def _temporary(path: Path) -> Path:
    return path.with_name(f".{path.name}.{os.getpid()}{TMP_SUFFIX}")


def write_atomically(path: "str | Path", write: typing.Callable[[Path], None]) -> Path:
    """Calls ``write(tmp)`` to write the file at a temporary path next to ``path``, then
    fsyncs it and moves it to ``path`` (os.replace). On any failure the temporary file is
    removed and OutputWriteError raised (KeyboardInterrupt and SystemExit pass through,
    after the clean-up)."""
    path = Path(path)
    tmp = _temporary(path)
    try:
        write(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException as e:
        try:
            tmp.unlink()
        except OSError:
            pass
        if isinstance(e, (KeyboardInterrupt, SystemExit)):
            raise
        raise OutputWriteError(path, e) from e
    return path
