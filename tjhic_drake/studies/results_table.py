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

import pandas as pd

from tjhic_drake.atomic_files import OutputWriteError, write_atomically
from tjhic_drake.errors import TjhicDrakeError

_LOG = logging.getLogger("tjhic_drake")

RESULTS_CSV = "results.csv"
RESULTS_PARQUET = "results.parquet"


class ResultsTableError(TjhicDrakeError):
    """The table could not be written (the study stops, with every row written so far),
    or what is on disk was damaged since: a fault, exit status 1, not bad input."""

    exit_status = 1


class ResultsTable:
    """The rows of one study's folder, as they are written."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.rows: list[dict] = []
        if (self.folder / RESULTS_CSV).exists():
            self.rows = [_from_csv(row) for row in
                         load_results(self.folder).to_dict("records")]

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
    """The results table of a study folder: results.parquet (typed), checked against
    results.csv (the one truth: module docstring). A parquet behind the CSV (its ids a
    part of the CSV's) is the CSV's, with a warning. A CSV that cannot be read, or that
    lacks rows the parquet holds, was damaged or edited since the runner wrote it (the
    CSV is written first): ResultsTableError, naming the file."""
    folder = Path(folder)
    csv, parquet = folder / RESULTS_CSV, folder / RESULTS_PARQUET
    truth = _read_csv(csv)
    if not parquet.exists():
        return truth
    try:
        frame = pd.read_parquet(parquet)
    except Exception as e:  # noqa: BLE001 -- whatever a damaged parquet makes arrow raise
        _LOG.warning("%s: results.parquet cannot be read (%s: %s); reading the CSV",
                     folder, type(e).__name__, e)
        return truth
    lost = sorted(set(frame["id"]) - set(truth["id"])) if "id" in frame else []
    if lost:
        raise ResultsTableError(
            f"{csv}: lacks {len(lost)} rows that results.parquet holds (ids "
            f"{', '.join(lost[:3])}{', ...' if len(lost) > 3 else ''}): it was damaged or "
            "edited after the study wrote it; restore it, or delete both results files to "
            "run the study's points again")
    if sorted(truth["id"]) != sorted(frame["id"]):
        _LOG.warning("%s: results.parquet holds %d rows, results.csv %d (the parquet "
                     "was not rewritten after the last point); reading the CSV",
                     folder, len(frame), len(truth))
        return truth
    return frame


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
    if "id" not in truth or truth["id"].isna().any():
        raise ResultsTableError(
            f"{csv}: is not a whole results table (a row without an id: truncated or "
            "edited); restore it, or delete both results files to run the study's points "
            "again")
    return truth
