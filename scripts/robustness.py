"""Robustness campaign: the main scenario under a matrix of faults, pass or fail.

The campaign is the study scripts/studies/robustness.study.yaml (its cases, each with a
name and its pass criteria, are there); this script runs it with the study runner
(tjhic_drake.studies, on all local cores), prints the table and, with --write, puts it
into docs/robustness.md. The study's rows are kept in --out (results.csv, runs/), so a
second call runs only what changed or did not finish.

    python3 scripts/robustness.py [--write] [--only NAME ...] [--workers N] [--out DIR]
"""

import argparse
from pathlib import Path

from distributed import Client

from tjhic_drake.errors import config_error
from tjhic_drake.run.cli import run_main
from tjhic_drake.studies.results_table import ResultsTable
from tjhic_drake.studies.runner import make_local_cluster, run_study
from tjhic_drake.studies.study_config import load_study
from tjhic_drake.studies.summary import format_cell

ROOT = Path(__file__).resolve().parent.parent
STUDY = ROOT / "scripts" / "studies" / "robustness.study.yaml"
REMEDY = "+remedy"


def table(rows) -> str:
    lines = ["| case | fault | status | settle after contact (s) | force RMS (N) | sliding RMS (N) | "
             "max x,y error (mm) | max q2 (mrad) | result |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        status = r["status"] if r["status"] == "completed" else f"{r['status']}: {r['reason']}"
        lines.append(
            f"| {r['label']} | {r['what']} | {status} | {format_cell(r.get('force_settle_after_contact_s'))} | "
            f"{format_cell(r.get('force_error_steady_rms_N'))} | {format_cell(r.get('force_error_moving_rms_N'))} | "
            f"{format_cell(r.get('position_error_max_m'), 1e3)} | {format_cell(r.get('posture_error_max_rad'), 1e3)} | "
            + ("pass" if r["passed"] else "**fail** (" + ", ".join(r["failed"]) + ")") + " |")
    return "\n".join(lines)


def make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true",
                        help="write the table into docs/robustness.md")
    parser.add_argument("--only", nargs="*", help="run only these cases")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "robustness")
    parser.add_argument("--debug", action="store_true")
    return parser


def main(args) -> int:
    study = load_study(STUDY)
    if args.only:
        names = {p.label for p in study.points}
        unknown = sorted(set(args.only) - names)
        if unknown:
            raise config_error("--only", unknown, f"names no case; the cases are "
                               f"{', '.join(p.label for p in study.points)}")
        study.points = [p for p in study.points if p.label in args.only]
    cluster = make_local_cluster(args.workers)
    with Client(cluster) as client:
        run_study(study, args.out, client)
    cluster.close()
    rows = {r["id"]: r for r in ResultsTable(args.out).rows}
    ordered = [rows[p.id] for p in study.points if p.id in rows]
    cases = [r for r in ordered if not r["label"].endswith(REMEDY)]
    remedies = [r for r in ordered if r["label"].endswith(REMEDY)]
    text = table(cases)
    if remedies:
        text += ("\n\nThe cases with the remedies the notes below suggest (each its "
                 "case's fault and the remedy):\n\n" + table(remedies))
    print(text)
    if args.write:
        path = ROOT / "docs" / "robustness.md"
        document = path.read_text() if path.exists() else ""
        begin, end = "<!-- table: begin -->", "<!-- table: end -->"
        if begin in document:
            before, rest = document.split(begin, 1)
            after = rest.split(end, 1)[1]
            document = before + begin + "\n" + text + "\n" + end + after
        else:
            document += f"\n{begin}\n{text}\n{end}\n"
        path.write_text(document)
        print(f"wrote {path}")
    return 0 if all(r["passed"] for r in cases) else 1


if __name__ == "__main__":
    run_main(main, make_parser())
