"""A study's results table: one row per finished point, in ``DIR/results.csv`` and
``DIR/results.parquet``, each rewritten whole (write_atomically: a temporary file, then
os.replace) every time a point finishes, so that a stopped study keeps every finished
row and a reader never sees half a file.

**One truth.** Both files are written from the same rows, the CSV first: if it cannot be
written (a full disk) the parquet is not written either, and the study stops
(ResultsTableError), so the parquet is never ahead of the CSV. A parquet that is behind
(the CSV was written, the parquet was not) is caught by :func:`load_results`, which
reads both and, where their ids differ, takes the CSV, with a warning. A CSV behind the
parquet, or one that is no table, cannot come from the runner: it was damaged, and is
refused (ResultsTableError) rather than believed, by the readers and by a resume.

Columns: the point's id and label, its fields (the swept paths; ``name`` and ``what``
for listed points), status and reason, wall and CPU seconds, ``passed`` and ``failed``
(the criteria it failed), then every metric of metrics.json.
"""

import json
import logging
from pathlib import Path

import numpy as np
import pandas as pd

from tjhic_drake.atomic_files import OutputWriteError, write_atomically
from tjhic_drake.errors import TjhicDrakeError

_LOG = logging.getLogger("tjhic_drake")

RESULTS_CSV = "results.csv"
RESULTS_PARQUET = "results.parquet"


#: the statuses a row may have
STATUSES = ("completed", "aborted", "failed")


class ResultsTableError(TjhicDrakeError):
    """The table could not be written (the study stops, with every row written so far),
    or what is on disk was damaged since: a fault, exit status 1, not bad input."""

    exit_status = 1


class ResultsTable:
    """The rows of one study's folder, as they are written."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.rows: list[dict] = []
        self.problem = None     # why the parquet did not hold the CSV's rows (_load)
        csv, parquet = self.folder / RESULTS_CSV, self.folder / RESULTS_PARQUET
        if csv.exists() or parquet.exists():
            frame, self.problem = _load(self.folder)
            if self.problem:
                _warn_once(self.folder, self.problem)
            self.rows = [_from_csv(row) for row in frame.to_dict("records")]

    def repair(self) -> None:
        """Rewrites both files from the CSV's rows when the parquet did not hold them (a
        resume: the parquet of garbage stayed garbage)."""
        if self.problem and self.rows:
            self.write()
            self.problem = None

    @property
    def finished_ids(self) -> set:
        return {row["id"] for row in self.rows}

    def add(self, row: dict) -> None:
        """Adds (or replaces, by id) a row and rewrites both files."""
        self.rows = [r for r in self.rows if r["id"] != row["id"]] + [row]
        self.write()

    def frame(self) -> pd.DataFrame:
        return pd.DataFrame(self.rows)

    def write(self) -> None:
        frame = self.frame()
        if "failed" in frame:
            frame["failed"] = frame["failed"].map(
                lambda v: v if isinstance(v, str) else json.dumps(v or []))
        kept = len(self.rows) - 1                # in the CSV, should its write fail
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            write_atomically(self.folder / RESULTS_CSV,
                             lambda f: frame.to_csv(f, index=False))
            kept += 1
            write_atomically(self.folder / RESULTS_PARQUET,
                             lambda f: frame.to_parquet(f, index=False))
        except (OutputWriteError, OSError) as e:
            why = e.why if isinstance(e, OutputWriteError) else (e.strerror or str(e))
            raise ResultsTableError(
                f"the results table in {self.folder}/ could not be written ({why}): the "
                f"study stopped with {kept} rows in results.csv; free space and run the "
                "same command again to resume") from None


def _from_csv(row: dict) -> dict:
    """A row read back: NaN cells as None, ``failed`` as a list."""
    clean = {k: (None if isinstance(v, float) and v != v else v) for k, v in row.items()}
    if isinstance(clean.get("failed"), str):
        clean["failed"] = json.loads(clean["failed"])
    return clean


def load_results(folder: "str | Path") -> pd.DataFrame:
    """The results table of a study folder: results.parquet (typed) when it holds what
    results.csv (the one truth: module docstring) holds, else the CSV, with one warning
    saying why (a parquet behind, unreadable, missing, or edited). A CSV that is missing,
    cannot be read, or lacks rows the parquet holds was damaged or edited since the
    runner wrote it (the CSV is written first): ResultsTableError, naming the file."""
    frame, problem = _load(Path(folder))
    if problem:
        _warn_once(Path(folder), problem)
    return frame


_WARNED: set = set()


def _warn_once(folder: Path, problem: str) -> None:
    """One warning per folder and problem in a process (a resume reads its table from
    several places; the warning was printed five times)."""
    key = (str(folder.resolve()), problem)
    if key not in _WARNED:
        _WARNED.add(key)
        _LOG.warning("%s: %s", folder, problem)


def _load(folder: Path) -> "tuple[pd.DataFrame, str | None]":
    """(the table, why the CSV was read instead of the parquet, or None)."""
    csv, parquet = folder / RESULTS_CSV, folder / RESULTS_PARQUET
    fix = "restore it, or delete both results files to run the study's points again"
    if not csv.exists():
        if parquet.exists():
            raise ResultsTableError(
                f"{csv}: is missing, while results.parquet is there: it was deleted after "
                f"the study wrote it (the CSV is written first); {fix}")
        raise FileNotFoundError(csv)
    truth = _read_csv(csv)
    if not parquet.exists():
        return truth, ("results.parquet is missing; reading the CSV" if len(truth)
                       else None)
    try:
        frame = pd.read_parquet(parquet)
    except Exception as e:  # noqa: BLE001 -- whatever a damaged parquet makes arrow raise
        return truth, (f"results.parquet cannot be read ({type(e).__name__}); reading "
                       "the CSV")
    ids = set(frame["id"]) if "id" in frame else set()
    lost = sorted(ids - set(truth["id"]))
    if lost:
        raise ResultsTableError(
            f"{csv}: lacks {len(lost)} rows that results.parquet holds (ids "
            f"{', '.join(lost[:3])}{', ...' if len(lost) > 3 else ''}): it was damaged or "
            f"edited after the study wrote it; {fix}")
    if sorted(truth["id"]) != sorted(ids):
        return truth, (f"results.parquet holds {len(frame)} rows, results.csv "
                       f"{len(truth)} (the parquet was not rewritten after the last "
                       "point); reading the CSV")
    if not _same_rows(frame, truth):
        return truth, ("results.parquet and results.csv hold the same points with other "
                       "values or columns (one was edited); reading the CSV, the one truth")
    return frame, None


def _same_rows(frame: pd.DataFrame, truth: pd.DataFrame) -> bool:
    """Whether the parquet's rows, written as the runner writes the CSV and read back,
    are the CSV's (so types that the CSV does not keep, 1 and 1.0, compare equal)."""
    import io

    # a list-valued cell (a grid over K_p) comes back from the parquet as an array,
    # which to_csv prints without commas: back to the list the CSV was written from
    frame = frame.map(lambda v: v.tolist() if isinstance(v, np.ndarray) else v)
    again = pd.read_csv(io.StringIO(frame.to_csv(index=False)), dtype={"id": str})
    if list(again.columns) != list(truth.columns):
        return False
    return again.sort_values("id", ignore_index=True).equals(
        truth.sort_values("id", ignore_index=True))


def _read_csv(csv: Path) -> pd.DataFrame:
    """results.csv as a frame; ResultsTableError when it cannot be read as a table of
    rows with ids (a truncated or foreign file)."""
    try:
        truth = pd.read_csv(csv, dtype={"id": str})
    except FileNotFoundError:
        raise
    except Exception as e:  # noqa: BLE001 -- pandas' parser errors, a binary file, ...
        raise ResultsTableError(
            f"{csv}: cannot be read as a results table ({type(e).__name__}: "
            f"{str(e).splitlines()[0] if str(e) else ''}); restore it, or delete both "
            "results files to run the study's points again") from None
    fix = "restore it, or delete both results files to run the study's points again"
    missing = [name for name in ("id", "status") if name not in truth]
    if missing:
        raise ResultsTableError(f"{csv}: has no {' and no '.join(missing)} column (it was "
                                f"edited, or is not a study's table); {fix}")
    if truth["id"].isna().any():
        raise ResultsTableError(
            f"{csv}: is not a whole results table (a row without an id: truncated or "
            f"edited); {fix}")
    twice = sorted(set(truth["id"][truth["id"].duplicated()]))
    if twice:
        raise ResultsTableError(
            f"{csv}: holds {len(twice)} points twice (ids {', '.join(twice[:3])}"
            f"{', ...' if len(twice) > 3 else ''}): it was edited or mixed; {fix}")
    statuses = set(truth["status"].dropna()) - set(STATUSES)
    if statuses or truth["status"].isna().any():
        shown = ", ".join(repr(s) for s in sorted(map(str, statuses))) or "an empty one"
        raise ResultsTableError(
            f"{csv}: holds the status {shown}, which no run gives (only "
            f"{', '.join(STATUSES)}): it was edited; {fix}")
    return truth
