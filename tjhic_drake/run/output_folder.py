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
"""

import sys
import typing
from pathlib import Path

from tjhic_drake.atomic_files import OutputWriteError, write_atomically
from tjhic_drake.atomic_files import TMP_SUFFIX as _TMP_SUFFIX
from tjhic_drake.errors import ConfigurationError

#: The files a run writes at the top of its folder (figures go to figures/<name>.png).
RUN_OUTPUTS = ("metrics.json", "log.npz", "recording.html", "scenario.yaml", "gains.yaml",
               "diagram.dot", "diagram.svg", "controller.dot", "controller.svg")
FIGURES_DIR = "figures"


class OutputWriter:
    """Writes the files of one run into ``folder``, keeping a record: ``written`` (paths
    relative to the folder) and ``failed`` (relative path → why). A failing file does
    not stop the next one; :meth:`report` sums the failures up in one line."""

    def __init__(self, folder: Path, stream=sys.stderr):
        self.folder = Path(folder)
        self.stream = stream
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
        self.written.append(name)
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


def check_output_dir(path: "str | Path") -> Path:
    """Creates ``path`` (and parents) and checks that files can be written in it; raises
    ConfigurationError (field --out) when they cannot. Touches nothing already there."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ConfigurationError("--out", f"--out = '{path}': is a file, not a folder; "
                                 "give a folder, e.g. --out out/my_run")
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".write_test{_TMP_SUFFIX}"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise ConfigurationError(
            "--out", f"--out = '{path}': cannot write there ({e.strerror or e}); give a "
            "folder you can write to, e.g. --out out/my_run") from None
    return path


def prepare_output_dir(path: "str | Path") -> Path:
    """check_output_dir, then removes an earlier run's outputs (earlier_outputs), so the
    folder holds one run only. Raises ConfigurationError (field --out) when it cannot."""
    path = check_output_dir(path)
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
