"""TJ-HIC against the classical schemes, side by side: every controller kind on the
paper's three runs, the robustness faults and a near-singular path, through the study
runner; writes docs/comparison.md and its figures (docs/comparison/).

    python3 scripts/compare_controllers.py [--out DIR] [--workers N] [--quick]

Each case is a study (tjhic_drake.studies) whose points are the four kinds, so a second
call runs only what is missing (delete DIR to run everything again). --quick shortens
the paper's runs to 30 s (for trying the script; the document is written from the full
runs).
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from distributed import Client
from matplotlib.figure import Figure

from tjhic_drake.run.output_folder import write_atomically
from tjhic_drake.run.signal_log import load_log
from tjhic_drake.studies.results_table import ResultsTable
from tjhic_drake.studies.runner import make_local_cluster, run_study
from tjhic_drake.studies.study_config import load_study, study_base

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "comparison.md"
FIGURES = ROOT / "docs" / "comparison"
KINDS = ("tjhic", "raibert_craig", "osc", "impedance")
NAMES = {"tjhic": "TJ-HIC", "raibert_craig": "Raibert-Craig", "osc": "OSC",
         "impedance": "Cartesian impedance"}
MAIN = "simulation_surface_cleaning"
# The robustness campaign's window (scripts/studies/robustness.study.yaml): the pad
# 5 cm above the table, touch down, hold F_d = -20 N, slide 0.1 m along y (4-8 s),
# hold to 10 s.
WINDOW = study_base(ROOT / "scripts" / "studies" / "robustness.study.yaml")["overrides"]
# family → {case: overrides on the window}
FAULTS = {
    "model mismatch": {
        "mass_0.8": {"controller": {"controller_model": {"mass_scale": 0.8}}},
        "mass_1.2": {"controller": {"controller_model": {"mass_scale": 1.2}}}},
    "joint friction": {
        "joint_friction": {"station": {"joint_friction": {
            "coulomb": [2, 2, 2, 2, 1, 1, 1], "viscous": [2, 2, 2, 2, 2, 2, 2]}}}},
    "sensor": {
        "noise": {"station": {"force_sensor": {
            "noise_std": [0.2, 0.2, 0.2, 0.002, 0.002, 0.002]}}},
        "bias": {"station": {"force_sensor": {"bias": [0.2, -0.1, 0.5, 0.0, 0.0, 0.0]}}}},
    "surface stiffness": {
        f"stiffness_{k}": {"surface": {"stiffness": float(k)}}
        for k in (1000, 3000, 10000, 30000, 100000)},
    "control rate": {"rate_500Hz": {"controller": {"control_period": 0.002}}},
}
# A free-space path through a near-singular configuration: the pad 0.24 m above the
# window's start (TOP, IK with q2 = 0 and the pad's orientation held), then 0.24 m back
# towards the base in 4 s, where σ_min of the augmented Jacobian falls to 0.014 (the same
# IK along the path), and back in 4 s. The table is 0.29 m below; z keeps its selection
# with a token F_d of -0.1 N (the reference sinks 0.2 mm/s), so x, y and the
# orientation are what is tracked.
TOP = [-0.092363746, 0.0, -0.216343154, -0.160942055, -0.761765576, 0.818016169,
       -0.160385405]
SINGULAR = {"initial_position": TOP, "simulation_duration": 9.0, "desired_force": -0.1,
            "task": {"force_ramp_time": 0.0, "waypoints": [
                {"time": 0.0}, {"time": 4.0, "offset": [-0.24, 0.0, 0.0]},
                {"time": 8.0, "offset": [0.0, 0.0, 0.0]}]},
            "controller": {"hicm": {"force_travel_limit": 0.1}},
            "watchdog": {"min_sigma": 1e-4}}
PAPER_RUNS = {MAIN: "Simulation (§III.1, 150 s)",
              "experiment_force_regulation": "Experiment 1 (§III.2, 80 s)",
              "experiment_surface_cleaning": "Experiment 2 (§III.2, 150 s)"}



def study_text(scenario_file: Path, scenario_name: str, base: dict, points: dict) -> str:
    """A study of the given base and {point name: overrides}, as the runner reads it."""
    return json.dumps({
        "base": {"scenario_file": str(scenario_file), "scenario_name": scenario_name,
                 "overrides": base},
        "points": [{"name": name, "overrides": overrides}
                   for name, overrides in points.items()]}, indent=1)


def merge(a: dict, b: dict) -> dict:
    out = dict(a)
    for key, value in b.items():
        out[key] = merge(out[key], value) if isinstance(value, dict) and \
            isinstance(out.get(key), dict) else value
    return out


def kind_points(extra: dict) -> dict:
    return {kind: merge(extra, {"controller": {"kind": kind}}) for kind in KINDS}


def studies(quick: bool) -> dict:
    """case name → study text."""
    out = {}
    for name in PAPER_RUNS:
        base = {"simulation_duration": 30.0} if quick else {}
        out[name] = study_text(ROOT / "diagrams" / f"{name}.scenario.yaml", name, base,
                               kind_points({}))
    for family, cases in FAULTS.items():
        for case, overrides in cases.items():
            out[case] = study_text(ROOT / "diagrams" / f"{MAIN}.scenario.yaml", MAIN,
                                   WINDOW, kind_points(overrides))
    out["singular_path"] = study_text(ROOT / "diagrams" / f"{MAIN}.scenario.yaml", MAIN,
                                      SINGULAR, kind_points({}))
    return out


def draw_paper_run(case: str, rows: dict, out: Path) -> Path:
    """Force along the normal and the x, y position error of every kind over time."""
    fig = Figure(figsize=(7.0, 5.2), dpi=110)
    force_ax, position_ax = fig.subplots(2, 1, sharex=True)
    for kind in KINDS:
        log, _ = load_log(out / case / "runs" / rows[kind]["id"] / "log.npz")
        t = log["t"]
        force_ax.plot(t, log["f_contact"][:, 2], label=NAMES[kind], lw=1)
        e = log["X_d"][:, :2] - log["X"][:, :2]
        position_ax.plot(t, 1e3 * np.linalg.norm(e, axis=1), label=NAMES[kind], lw=1)
    force_ax.set_ylabel("contact force z (N)")
    position_ax.set_ylabel("|x, y error| (mm)")
    position_ax.set_xlabel("time (s)")
    position_ax.set_yscale("symlog", linthresh=0.01)
    for ax in (force_ax, position_ax):
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7)
    force_ax.set_title(PAPER_RUNS[case], fontsize=9)
    fig.tight_layout()
    return write_atomically(FIGURES / f"{case}.png", lambda f: fig.savefig(f, format="png"))


def draw_family(family: str, cases: dict, table: dict) -> Path:
    """Per case of a fault family, each kind's force error (steady RMS, or while sliding
    when it never settled) and x, y error, as grouped bars."""
    fig = Figure(figsize=(7.0, 4.6), dpi=110)
    force_ax, position_ax = fig.subplots(2, 1, sharex=True)
    names = list(cases)
    width = 0.8 / len(KINDS)
    for i, kind in enumerate(KINDS):
        x = np.arange(len(names)) + (i - 1.5) * width
        force = [_force_error(table[c][kind]) for c in names]
        position = [1e3 * (table[c][kind].get("position_error_max_m") or np.nan)
                    for c in names]
        force_ax.bar(x, force, width, label=NAMES[kind])
        position_ax.bar(x, position, width, label=NAMES[kind])
    force_ax.set_ylabel("force error (N)")
    position_ax.set_ylabel("max x, y error (mm)")
    for ax in (force_ax, position_ax):
        ax.set_yscale("log")
        ax.grid(True, lw=0.3, axis="y")
    position_ax.set_xticks(range(len(names)), names, fontsize=8)
    force_ax.legend(fontsize=7)
    force_ax.set_title(f"{family} (aborted runs: no bar)", fontsize=9)
    fig.tight_layout()
    slug = family.replace(" ", "_")
    return write_atomically(FIGURES / f"faults_{slug}.png",
                            lambda f: fig.savefig(f, format="png"))


def _force_error(row: dict) -> float:
    if row.get("status") != "completed":
        return np.nan
    value = row.get("force_error_steady_rms_N")
    if value is None or value != value:
        value = row.get("force_error_moving_rms_N")
    return np.nan if value is None else value


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "comparison")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    texts = studies(args.quick)
    cluster = make_local_cluster(args.workers)
    table = {}
    with Client(cluster) as client:
        for case, text in texts.items():
            folder = args.out / case
            folder.mkdir(parents=True, exist_ok=True)
            (folder / "study.json.yaml").write_text(text)
            study = load_study(folder / "study.json.yaml")
            print(f"{case}: {len(study.points)} kinds", flush=True)
            run_study(study, folder, client, progress=False)
            rows = {r["label"]: r for r in ResultsTable(folder).rows}
            table[case] = rows
    cluster.close()
    FIGURES.mkdir(parents=True, exist_ok=True)
    figures = [draw_paper_run(case, table[case], args.out) for case in PAPER_RUNS]
    figures += [draw_family(family, cases, table) for family, cases in FAULTS.items()]
    (args.out / "table.json").write_text(json.dumps(table, indent=1, default=str))
    from comparison_report import write_report

    write_report(DOC, table, PAPER_RUNS, FAULTS, KINDS, NAMES, figures,
                 quick=args.quick)
    print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    sys.exit(main())
