"""A run's output folder: one run per folder, every file written whole or not at all.

* :func:`prepare_output_dir` makes the folder, checks it is writable, and removes what an
  earlier run wrote there (only the files this project writes, :data:`RUN_OUTPUTS` and
  ``figures/*.png``; metrics.json first), so a folder never mixes two runs.
* every file goes through :func:`tjhic_drake.atomic_files.write_atomically`: a reader
  sees the old file, the new one, or none, never a truncated one.
* :class:`OutputWriter` writes a run's files one after another and keeps going when one
  fails, so one failing file (a figure, a full disk) costs only that file, and reports
  what it wrote and what it could not.

metrics.json is written last (tjhic_drake.run.execute): its presence marks a complete
folder.

* :func:`claim_output_dir`: one writer per folder. A run (or a study) holds an exclusive
  lock on its folder while it writes there (``fcntl.flock`` on the folder itself; the OS
  releases it when the process ends, however it ends); a second writer is refused with
  one line naming the holder's PID, before it touches anything.
"""

import fcntl
import os
import sys
import typing
from pathlib import Path

from tjhic_drake.atomic_files import OutputWriteError, write_atomically
from tjhic_drake.atomic_files import TMP_SUFFIX as _TMP_SUFFIX
from tjhic_drake.errors import ConfigurationError
from tjhic_drake.validation import path_problem

#: The files a run writes at the top of its folder (figures go to figures/<name>.png).
RUN_OUTPUTS = ("metrics.json", "log.npz", "recording.html", "scenario.yaml", "gains.yaml",
               "diagram.dot", "diagram.svg", "controller.dot", "controller.svg")
FIGURES_DIR = "figures"
#: what shows a folder to be a finished run's (a user's own scenario.yaml alone does not)
RUN_FOLDER_MARK = ("metrics.json", "scenario.yaml")
class FolderClaim:
    """The exclusive lock on a folder (claim_output_dir): held until :meth:`release`, the
    end of a ``with`` block, or the process's end."""

    def __init__(self, folder: Path, fd: int):
        self.folder, self._fd = folder, fd

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)                    # closing drops the flock
            self._fd = None

    def __enter__(self) -> "FolderClaim":
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def _lock_holder(folder: Path) -> str:
    """The PID holding a flock on ``folder`` (Linux's /proc/locks), or "unknown"."""
    inode = os.stat(folder).st_ino
    try:
        for line in Path("/proc/locks").read_text().splitlines():
            fields = line.split()
            if len(fields) > 5 and fields[1] == "FLOCK" and \
                    fields[5].rsplit(":", 1)[-1] == str(inode):
                return fields[4]
    except OSError:
        pass
    return "unknown"


def claim_output_dir(path: "str | Path", field: str = "--out") -> FolderClaim:
    """check_output_dir, then the folder's exclusive lock (module docstring: a flock on
    the folder itself, so no file is left in it); a ConfigurationError on ``field``
    naming the holder's PID when another process holds it."""
    path = check_output_dir(path, field)
    fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise ConfigurationError(field, (
            f"{field} = '{path}': another run or study (PID {_lock_holder(path)}) is "
            f"writing there; wait for it to end, or give another {field}")) from None
    return FolderClaim(path, fd)


class OutputWriter:
    """Writes the files of one run into ``folder``, keeping a record: ``written`` (paths
    relative to the folder) and ``failed`` (relative path → why). A failing file does
    not stop the next one; :meth:`report` sums the failures up in one line."""

    def __init__(self, folder: Path, stream=None):
        self.folder = Path(folder)
        self.stream = stream if stream is not None else sys.stderr   # (at call time)
        self.written: list[str] = []
        self.failed: dict[str, str] = {}

    def write(self, name: str, write: typing.Callable[[Path], None]) -> "Path | None":
        """write_atomically(folder / name, write); None if it failed."""
        path = self.folder / name
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            write_atomically(path, write)
        except (OutputWriteError, OSError) as e:
            self.failed[name] = e.why if isinstance(e, OutputWriteError) else (
                e.strerror or str(e))
            return None
        if name not in self.written:             # (a file written again: a live run's
            self.written.append(name)            # scenario.yaml, with its changes)
        self.failed.pop(name, None)
        return path

    def report(self) -> None:
        """One line on ``stream`` naming the files that could not be written, and why
        (nothing when all were)."""
        if not self.failed:
            return
        whys = sorted(set(self.failed.values()))
        print(f"error: in {self.folder}/, {', '.join(self.failed)} could not be written "
              f"({'; '.join(whys)}); they are absent, and every file there is complete",
              file=self.stream, flush=True)


def earlier_outputs(folder: Path) -> list[Path]:
    """The files of an earlier run in ``folder``: RUN_OUTPUTS (metrics.json first),
    figures/*.png, and temporary files left by a run that was killed."""
    folder = Path(folder)
    found = [folder / name for name in RUN_OUTPUTS if (folder / name).is_file()]
    figures = folder / FIGURES_DIR
    if figures.is_dir():
        found += sorted(p for p in figures.glob("*.png") if p.is_file())
    for where in (folder, figures):
        if where.is_dir():
            found += sorted(p for p in where.glob(f".*{_TMP_SUFFIX}") if p.is_file())
    return found


def check_output_dir(path: "str | Path", field: str = "--out") -> Path:
    """Creates ``path`` (and parents) and checks that files can be written in it; raises
    ConfigurationError (``field``) when they cannot, or when it is empty (which would
    write into the working folder). Touches nothing already there."""
    if str(path) == "":
        raise ConfigurationError(field, f"{field} = '': give a folder, e.g. {field} "
                                 "out/my_run (an empty one would be the working folder)")
    path = Path(path)
    problem = path_problem(path, "folder")
    if problem and (os.path.lexists(path) or "no such folder" not in problem):
        # there but not a folder: a file, a loop of links, a link to nothing, a path
        # through a file (a folder that is not there yet is made below)
        raise ConfigurationError(field, f"{field} = '{path}': {problem}; give a folder, "
                                 f"e.g. {field} out/my_run")
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".write_test{_TMP_SUFFIX}"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise ConfigurationError(
            field, f"{field} = '{path}': cannot write there ({e.strerror or e}); give a "
            f"folder you can write to, e.g. {field} out/my_run") from None
    return path


#: The file that marks a study's folder (written by tjhic_drake.studies.runner).
STUDY_IDENTITY = "study_identity.json"


def study_mark(folder: Path) -> "str | None":
    """What shows ``folder`` to be a study's folder (its identity file, or a results
    table beside a runs/ folder, as a study whose identity file was lost has), or None."""
    if (folder / STUDY_IDENTITY).exists():
        return STUDY_IDENTITY
    if (folder / "runs").is_dir() and any((folder / name).exists() for name in
                                          ("results.csv", "results.parquet")):
        return "results table and runs/"
    return None


def _spellings(path: "str | Path") -> list:
    """``path`` as given (made absolute) and with its links followed: a link into a
    study's or a run's folder is inside it."""
    given = Path(os.path.abspath(path))
    try:
        resolved = Path(path).resolve()
    except (OSError, RuntimeError):          # a loop of links: told by check_output_dir
        return [given]
    return [given] if resolved == given else [given, resolved]


def enclosing_study(path: "str | Path") -> "tuple[Path, str] | None":
    """(the study folder, its mark) of ``path`` or of the nearest of its parents that is a
    study's folder (study_mark), through links too, or None: a user's run there would
    mix with the study's points (the study's own point runs are not asked)."""
    for folder in _spellings(path):
        for candidate in (folder, *folder.parents):
            mark = study_mark(candidate)
            if mark:
                return candidate, mark
    return None


def writer_of(folder: "str | Path") -> "str | None":
    """The PID of another process writing in ``folder`` (holding its lock:
    claim_output_dir), or None (also when it is not a folder)."""
    try:
        fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        fcntl.flock(fd, fcntl.LOCK_UN)
        return None
    except BlockingIOError:
        return _lock_holder(Path(folder))
    finally:
        os.close(fd)


def enclosing_output(path: "str | Path") -> "tuple[Path, str] | None":
    """(folder, what it is) of the nearest parent of ``path`` (through links too) that is
    a study's folder, a run's folder (it holds RUN_FOLDER_MARK), or a folder
    another process is writing in; None when there is none. A run or a study inside one
    would mix with it, or be removed with it. (``path`` itself is not asked.)"""
    for folder in _spellings(path):
        for parent in folder.parents:
            mark = study_mark(parent)
            if mark:
                return parent, f"the study folder {parent} (its {mark})"
            holder = writer_of(parent)
            if holder is not None:
                return parent, (f"{parent}, where another run or study (PID {holder}) is "
                                "writing")
            if all((parent / name).is_file() for name in RUN_FOLDER_MARK):
                marks = " and ".join(RUN_FOLDER_MARK)
                return parent, f"the run folder {parent} (its {marks})"
    return None


def _require_a_run_s_folder(path: Path) -> None:
    """Raises ConfigurationError (--out) when ``path`` holds what a run would remove but
    no run wrote: a study's folder, or figures/*.png with no run's file beside them (a
    main run into a study's folder deleted the study's figures, and into a user's folder
    their own figures/*.png)."""
    mark = study_mark(path)
    if mark:
        raise ConfigurationError("--out", f"--out = '{path}': holds a study's results "
                                 f"({mark}); give a run its own folder, e.g. --out "
                                 "out/my_run")
    if any((path / name).is_file() for name in RUN_OUTPUTS):
        return                                      # an earlier run's folder: replaced
    figures = sorted(p.name for p in (path / FIGURES_DIR).glob("*.png")) \
        if (path / FIGURES_DIR).is_dir() else []
    if figures:
        shown = ", ".join(figures[:3]) + (", ..." if len(figures) > 3 else "")
        raise ConfigurationError("--out", (
            f"--out = '{path}': holds {FIGURES_DIR}/{shown} but no run's files (no "
            "metrics.json or scenario.yaml): a run would replace them; give a new or "
            "empty folder, or move them"))


def prepare_output_dir(path: "str | Path") -> Path:
    """check_output_dir, then removes an earlier run's outputs (earlier_outputs), so the
    folder holds one run only. Raises ConfigurationError (field --out) when it cannot,
    or when the folder holds figures no run wrote, or a study (_require_a_run_s_folder)."""
    path = check_output_dir(path)
    _require_a_run_s_folder(path)
    try:
        for old in earlier_outputs(path):
            old.unlink()
        figures = path / FIGURES_DIR
        if figures.is_dir() and not any(figures.iterdir()):
            figures.rmdir()
    except OSError as e:
        raise ConfigurationError(
            "--out", f"--out = '{path}': cannot write there ({e.strerror or e}); give a "
            "folder you can write to, e.g. --out out/my_run") from None
    return path
