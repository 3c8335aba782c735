"""``scripts/study.py --summary DIR``: a study table's counts and its worst points."""

import json
from pathlib import Path

import pandas as pd

from tjhic_drake.errors import ConfigurationError
from tjhic_drake.studies.results_table import RESULTS_CSV, load_results


def print_summary(folder: "str | Path", worst: int = 3) -> int:
    """Prints how many points completed, aborted and failed, how many passed their
    criteria, and for each metric the study names (DIR/study.yaml) the ``worst`` points
    with the largest values. Returns 0 when every point completed and none failed its
    criteria, else 1."""
    folder = Path(folder)
    if not (folder / RESULTS_CSV).exists():
        raise ConfigurationError("--summary", f"--summary = '{folder}': has no "
                                 f"{RESULTS_CSV}; give a study's --out folder")
    frame = load_results(folder)
    counts = frame["status"].value_counts().to_dict()
    print(f"{len(frame)} points: " + ", ".join(f"{counts.get(s, 0)} {s}" for s in
                                                 ("completed", "aborted", "failed")))
    judged = frame[frame["passed"].notna()] if "passed" in frame else frame.iloc[0:0]
    if len(judged):
        passed = judged["passed"].astype(bool)
        print(f"criteria: {int(passed.sum())} passed, {int((~passed).sum())} failed")
        for _, row in judged[~passed].iterrows():
            failed = row.get("failed")
            failed = json.loads(failed) if isinstance(failed, str) else failed
            print(f"  fail  {_name(row)}: {', '.join(failed) or row['status']}"
                  + (f" ({row['reason']})" if isinstance(row.get("reason"), str)
                     and row["reason"] else ""))
    for _, row in frame[frame["status"] == "failed"].iterrows():
        if not len(judged) or row["id"] not in set(judged["id"]):
            print(f"  failed  {_name(row)}: {row['reason']}")
    for metric in _study_metrics(folder) if worst else []:
        if metric not in frame or frame[metric].isna().all():
            continue
        rows = frame.dropna(subset=[metric]).sort_values(metric, ascending=False)
        print(f"worst {metric}:")
        for _, row in rows.head(worst).iterrows():
            print(f"  {row[metric]:.4g}  {_name(row)}")
    bad = counts.get("completed", 0) != len(frame) or (
        len(judged) and not judged["passed"].astype(bool).all())
    return 1 if bad else 0


def _name(row: pd.Series) -> str:
    label = row.get("label")
    return f"{row['id']} ({label})" if isinstance(label, str) and label else str(row["id"])


def _study_metrics(folder: Path) -> list:
    """The metrics the study file in the folder names."""
    import yaml

    path = folder / "study.yaml"
    if not path.exists():
        return []
    data = yaml.safe_load(path.read_text()) or {}
    return list(data.get("metrics", []) or [])
