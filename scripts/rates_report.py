"""The rates study's table (scripts/studies/rates.study.yaml, docs/rates.md): per arm,
task, control period and transport delay, the worst of each target metric over the
study's surfaces and forces, how many of its points met every target, and which did
not (with their numbers).

    python3 scripts/rates_report.py out/rates [out/rates_again ...] [--write]

With several folders, a point of a later one (same case, period, delay, surface and
force) replaces the earlier one's row: a study run again on some of its points after a
change, with the rows it replaced counted in the output.

The study's own criteria (its pass_if_by sets) judge every point; this script only
groups them. --write puts the tables into docs/rates.md (between its ``rates-table``
and ``rates-misses`` markers) and the rows, one per point, into docs/rates/results.csv.
"""

import argparse
import json
from pathlib import Path

import pandas as pd

from tjhic_drake.run.cli import run_main
from tjhic_drake.atomic_files import write_atomically
from tjhic_drake.studies.results_table import ResultsTable
from tjhic_drake.studies.summary import format_cell, write_into_doc

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "rates.md"
PERIOD, DELAY = "controller.control_period", "station.actuation_delay.times"
#: column → (heading, scale, unit), the metrics the targets are on, per task.
METRICS = {
    "main": {"force_settle_after_contact_s": ("settle after contact", 1.0, "s"),
             "force_error_steady_max_N": ("steady max |F − F_d|", 1.0, "N"),
             "position_error_max_m": ("x, y error", 1e3, "mm")},
    "slide": {"force_error_moving_rms_N": ("sliding RMS force error", 1.0, "N"),
              "position_error_max_m": ("position error while sliding", 1e3, "mm")},
}
KEEP = ["case", "task", "arm", PERIOD, DELAY, "surface.stiffness", "desired_force",
        "status", "reason", "passed", "failed", "force_settle_after_contact_s",
        "force_error_steady_max_N", "position_error_max_m", "force_error_moving_rms_N",
        "torque_saturated_fraction", "wall_s", "cpu_s"]


def summary_table(frame: pd.DataFrame, task: str) -> str:
    metrics = METRICS[task]
    head = ["arm", "T (ms)", "delay"] + [f"{h} ({u}), worst" for h, _, u in
                                         metrics.values()] + ["points meeting every target"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    rows = frame[frame["task"] == task]
    for (arm, T, delay), group in rows.groupby(["arm", PERIOD, DELAY], sort=False):
        cells = [arm, f"{1e3 * T:g}", "none" if delay == 0 else "one period"]
        completed = group[group["status"] == "completed"]
        for column, (_, scale, _) in metrics.items():
            values = completed[column].dropna()
            cells.append(format_cell(float(values.max()) if len(values) else None, scale))
        passed = int(group["passed"].fillna(False).astype(bool).sum())
        cells.append(f"{passed} of {len(group)}" + ("" if len(completed) == len(group)
                                                    else f" ({len(group) - len(completed)}"
                                                         " not completed)"))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def misses_table(frame: pd.DataFrame) -> str:
    misses = frame[~frame["passed"].fillna(False).astype(bool)]
    if misses.empty:
        return "Every point met every target."
    head = ["arm", "task", "T (ms)", "delay", "K (kN/m)", "F_d (N)", "status", "missed",
            "settle (s)", "steady max (N)", "position (mm)", "sliding RMS (N)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for _, r in misses.iterrows():
        failed = r["failed"] if isinstance(r["failed"], list) else json.loads(r["failed"])
        status = r["status"] if r["status"] == "completed" else f"{r['status']}: {r['reason']}"
        lines.append("| " + " | ".join([
            r["arm"], r["task"], f"{1e3 * r[PERIOD]:g}",
            "none" if r[DELAY] == 0 else "one period",
            f"{r['surface.stiffness'] / 1e3:g}", f"{r['desired_force']:g}", status,
            ", ".join(failed), format_cell(r.get("force_settle_after_contact_s")),
            format_cell(r.get("force_error_steady_max_N")),
            format_cell(r.get("position_error_max_m"), 1e3),
            format_cell(r.get("force_error_moving_rms_N"))]) + " |")
    return "\n".join(lines)


def make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", type=Path, nargs="+",
                        help="the study's --out folder, then any folders of points run "
                             "again (a later one's row replaces an earlier one's)")
    parser.add_argument("--write", action="store_true",
                        help="write the tables into docs/rates.md, the rows into "
                             "docs/rates/results.csv")
    parser.add_argument("--debug", action="store_true")
    return parser


def main(args) -> int:
    key = ["case", PERIOD, DELAY, "surface.stiffness", "desired_force"]
    frames = [pd.DataFrame(ResultsTable(folder).rows) for folder in args.folders]
    frame = pd.concat(frames, ignore_index=True)
    replaced = len(frame)
    frame = frame.drop_duplicates(subset=key, keep="last")
    replaced -= len(frame)
    if replaced:
        print(f"{replaced} rows of {args.folders[0]} replaced by the later folders' points")
    order = {name: i for i, name in enumerate(("rediestro", "panda", "ur5"))}
    frame = frame.sort_values(["task", "arm", PERIOD, DELAY, "surface.stiffness",
                               "desired_force"],
                              key=lambda c: c.map(order) if c.name == "arm" else c)
    text = "\n\n".join([f"**Main task**\n\n{summary_table(frame, 'main')}",
                        f"**Sliding task**\n\n{summary_table(frame, 'slide')}"])
    misses = misses_table(frame)
    print(text + "\n\n" + misses)
    print(f"{len(frame)} points; {int(frame['passed'].fillna(False).astype(bool).sum())} "
          "met every target")
    if args.write:
        write_into_doc(DOC, "rates-table", text)
        write_into_doc(DOC, "rates-misses", misses)
        csv = ROOT / "docs" / "rates" / "results.csv"
        csv.parent.mkdir(parents=True, exist_ok=True)
        kept = frame[[c for c in KEEP if c in frame]].copy()
        kept["failed"] = kept["failed"].map(lambda v: v if isinstance(v, str)
                                            else json.dumps(v or []))
        write_atomically(csv, lambda f: kept.to_csv(f, index=False))
        print(f"wrote {DOC} and {csv}")
    return 0


if __name__ == "__main__":
    run_main(main, make_parser())
