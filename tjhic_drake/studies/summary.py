"""``scripts/study.py --summary DIR``: a study table's counts and its worst points."""

import json
from pathlib import Path

import pandas as pd

from tjhic_drake.errors import ConfigurationError
from tjhic_drake.studies.results_table import RESULTS_CSV, RESULTS_PARQUET, load_results


def print_summary(folder: "str | Path", worst: int = 3) -> int:
    """Prints how many points completed, aborted and failed, how many passed their
    criteria, and for each metric the study names (DIR/study.yaml) the ``worst`` points
    with the largest values. Returns 0 when every point completed and none failed its
    criteria, else 1."""
    folder = Path(folder)
    if not (folder / RESULTS_CSV).exists() and not (folder / RESULTS_PARQUET).exists():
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


def markdown_table(frame: pd.DataFrame, fields: list, metrics: list) -> str:
    """The table as Markdown: the point's fields, its status, the metrics, the verdict;
    first the point's label (its name) when the fields do not tell the rows apart (a
    study of listed points, whose names were missing from the table)."""
    swept = [c for c in fields if c in frame]
    named = "label" in frame and (not swept or frame.duplicated(swept, keep=False).any())
    columns = (["label"] if named else []) + swept + ["status"] + \
        [m for m in metrics if m in frame]
    titles = ["point" if c == "label" else c for c in columns]
    lines = ["| " + " | ".join([markdown_text(c) for c in titles] + ["result"]) + " |",
             "|" + "---|" * (len(columns) + 1)]
    for _, row in frame.sort_values([c for c in fields if c in frame] or ["id"]).iterrows():
        cells = [markdown_text(format_cell(row[c])) for c in columns]
        failed = row.get("failed")
        failed = json.loads(failed) if isinstance(failed, str) else (failed or [])
        verdict = ("—" if pd.isna(row.get("passed")) else "pass" if row["passed"] else
                   "**fail** (" + ", ".join(markdown_text(f) for f in failed) + ")")
        lines.append("| " + " | ".join(cells + [verdict]) + " |")
    return "\n".join(lines)


def markdown_text(text: str) -> str:
    """``text`` as a Markdown table cell that shows it as written: HTML escaped (a grid
    value ``<img onerror=...>`` is text, not markup), ``|`` escaped (it would split the
    cell), and the Markdown marks that would format it escaped."""
    import html

    text = html.escape(str(text), quote=False)
    for mark in ("\\", "|", "*", "_", "`", "[", "]"):
        text = text.replace(mark, "\\" + mark)
    return text.replace("\n", " ")


def format_cell(value, scale: float = 1.0) -> str:
    """A table cell: "—" for a missing or NaN value, 3 significant digits for a number
    (times ``scale``), a string as it is."""
    if value is None or (isinstance(value, float) and value != value):
        return "—"
    if isinstance(value, (float, int)) and not isinstance(value, bool):
        return f"{value * scale:.3g}"
    return str(value)


def check_doc(doc: Path, marker: str) -> None:
    """ConfigurationError (--doc) unless write_into_doc can write ``doc``: a file (or a
    new one) in an existing folder that can be written, holding the pair of markers
    once, begin before end, or neither. Checked before the study runs (a folder, a
    missing folder, or half a pair of markers failed after it, with raw errors)."""
    from tjhic_drake.atomic_files import can_write_in
    from tjhic_drake.validation import path_problem

    doc = Path(doc)
    fix = "give a Markdown file in an existing folder, e.g. --doc docs/studies.md"
    problem = path_problem(doc)
    if problem and problem != "no such file":
        raise ConfigurationError("--doc", f"--doc = '{doc}': {problem}; {fix}")
    parent = doc.parent                                 # "." for a bare file name
    if path_problem(parent, "folder") or not can_write_in(parent):
        raise ConfigurationError("--doc", f"--doc = '{doc}': its folder '{parent}' is not "
                                 f"there or cannot be written; {fix}")
    figures = parent / "studies" / marker        # where the figures are copied
    for folder in (parent / "studies", figures):
        problem = path_problem(folder, "folder")
        if problem and (folder.exists() or folder.is_symlink()
                        or "no such folder" not in problem):
            raise ConfigurationError("--doc", (
                f"--doc = '{doc}': the study's figures go to '{figures}', but '{folder}' "
                f"{problem}; move it, or give --doc in another folder"))
    if not doc.exists():
        return
    try:
        document = doc.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigurationError("--doc", f"--doc = '{doc}': cannot be read as text "
                                 f"({type(e).__name__}); {fix}") from None
    begin, end = f"<!-- {marker}: begin -->", f"<!-- {marker}: end -->"
    counts = document.count(begin), document.count(end)
    if counts != (0, 0) and (counts != (1, 1) or document.index(begin) > document.index(end)):
        raise ConfigurationError("--doc", (
            f"--doc = '{doc}': holds '{begin}' {counts[0]} time(s) and '{end}' "
            f"{counts[1]} time(s); the table goes between one pair, begin before end "
            "(or neither, to append one)"))


def write_into_doc(doc: Path, marker: str, text: str) -> None:
    """Replaces what is between ``<!-- marker: begin -->`` and ``<!-- marker: end -->``
    in ``doc`` (appends the pair if missing), written whole."""
    from tjhic_drake.atomic_files import write_atomically

    document = doc.read_text() if doc.exists() else ""
    begin, end = f"<!-- {marker}: begin -->", f"<!-- {marker}: end -->"
    if begin in document:
        before, rest = document.split(begin, 1)
        document = before + begin + "\n" + text + "\n" + end + rest.split(end, 1)[1]
    else:
        document += f"\n{begin}\n{text}\n{end}\n"
    write_atomically(doc, lambda f: f.write_text(document))
