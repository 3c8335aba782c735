"""A study's results table: one row per finished point, in ``DIR/results.csv`` and
``DIR/results.parquet``, each rewritten whole (write_atomically: a temporary file, then
os.replace) every
time a point finishes, so that a stopped study keeps every finished row and a reader
never sees half a file.

Columns: the point's id and label, its fields (the swept paths; ``name`` and ``what``
for listed points), status and reason, wall and CPU seconds, ``passed`` and ``failed``
(the criteria it failed), then every metric of metrics.json.
"""

import json
from pathlib import Path

import pandas as pd

from tjhic_drake.atomic_files import write_atomically

RESULTS_CSV = "results.csv"
RESULTS_PARQUET = "results.parquet"


class ResultsTable:
    """The rows of one study's folder, as they are written."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.rows: list[dict] = []
        csv = self.folder / RESULTS_CSV
        if csv.exists():
            self.rows = [_from_csv(row) for row in
                         pd.read_csv(csv, dtype={"id": str}).to_dict("records")]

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
        self.folder.mkdir(parents=True, exist_ok=True)
        write_atomically(self.folder / RESULTS_CSV, lambda f: frame.to_csv(f, index=False))
        write_atomically(self.folder / RESULTS_PARQUET,
                         lambda f: frame.to_parquet(f, index=False))


def _from_csv(row: dict) -> dict:
    """A row read back: NaN cells as None, ``failed`` as a list."""
    clean = {k: (None if isinstance(v, float) and v != v else v) for k, v in row.items()}
    if isinstance(clean.get("failed"), str):
        clean["failed"] = json.loads(clean["failed"])
    return clean


def load_results(folder: "str | Path") -> pd.DataFrame:
    """The results table of a study folder (results.parquet, else results.csv)."""
    folder = Path(folder)
    if (folder / RESULTS_PARQUET).exists():
        return pd.read_parquet(folder / RESULTS_PARQUET)
    return pd.read_csv(folder / RESULTS_CSV, dtype={"id": str})
