"""TJ-HIC against the classical schemes, side by side, at 1 kHz, 500 Hz and 250 Hz:
every controller kind on the paper's three runs, the robustness faults and two paths
through singular configurations, through the study runner; writes docs/comparison.md
and its figures (docs/comparison/).

    python3 scripts/compare_controllers.py [--out DIR] [--workers N] [--quick]
        [--full_paper_runs] [--rates 1kHz 500Hz 250Hz]

Each case is a study (tjhic_drake.studies) whose points are the kinds, so a second call
runs only what is missing (delete DIR to run everything again). Every kind is tuned for
the rate the same way (controller.gains: derived: TJ-HIC's gain rule, whose stiffness
and damping the baselines take; Raibert-Craig's servo capped at the rule's fastest
dampable mode: tjhic_drake/run/gains.py). The Cartesian impedance gets the integral
force action a user would add (the OSC's 0.5 and 2 /s); its plain form, without force
feedback, runs on the model-mismatch cases too, for claim (b). --quick shortens the
paper's runs to 30 s (for trying the script; the document is written from the full
runs). The paper's runs run their first PAPER_RUN_S at every rate (touch-down, the
hold, and the first slide's first 20 s), which keeps the whole comparison near an hour
and a half on two cores; --full_paper_runs runs them whole (150, 80 and 150 s).
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from distributed import Client
from matplotlib.figure import Figure

from tjhic_drake.atomic_files import write_atomically
from tjhic_drake.controller_slot import CONTROLLERS
from tjhic_drake.run.signal_log import load_log
from tjhic_drake.studies.results_table import ResultsTable
from tjhic_drake.studies.runner import make_local_cluster, run_study
from tjhic_drake.studies.study_config import load_study, study_base

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "comparison.md"
FIGURES = ROOT / "docs" / "comparison"
#: The kinds compared: every registered one that controls force (not gravity
#: compensation).
KINDS = tuple(kind for kind, entry in CONTROLLERS.items() if entry.controls_force)
NAMES = {"tjhic": "TJ-HIC", "raibert_craig": "Raibert-Craig", "osc": "OSC",
         "impedance": "Cartesian impedance", "impedance_plain":
         "Cartesian impedance, no force feedback"}
#: The integral force action the comparison gives the impedance (the OSC's own).
IMPEDANCE_FORCE = {"force_gain": [0.5] * 6, "force_integral": [2.0] * 6}
#: label → control period, s.
RATES = {"1kHz": 0.001, "500Hz": 0.002, "250Hz": 0.004}
RATE_TITLES = {"1kHz": "1 kHz", "500Hz": "500 Hz", "250Hz": "250 Hz"}
MAIN = "simulation_surface_cleaning"
#: s of each paper's run (without --full_paper_runs).
PAPER_RUN_S = 40.0
#: s of wall time a point may run (a 150 s paper run of the OSC takes ~10 min on a
#: loaded machine).
TIME_LIMIT_S = 3600.0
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
}
#: The cases on which the plain impedance runs too (claim b).
PLAIN_CASES = ("mass_0.8", "mass_1.2", "stiffness_10000")
# A free-space path through a near-singular configuration of the augmented Jacobian
# [J_e; J_c] only: the pad 0.24 m above the window's start (TOP, IK with q2 = 0 and the
# pad's orientation held), then 0.24 m back towards the base in 4 s, where σ_min of the
# augmented Jacobian falls to 0.014 (J_e keeps full rank), and back in 4 s. The table
# is 0.29 m below; z keeps its selection with a token F_d of -0.1 N (the reference sinks
# 0.2 mm/s), so x, y and the orientation are what is tracked.
TOP = [-0.092363746, 0.0, -0.216343154, -0.160942055, -0.761765576, 0.818016169,
       -0.160385405]
AUGMENTED_SINGULAR = {
    "initial_position": TOP, "simulation_duration": 9.0, "desired_force": -0.1,
    "task": {"force_ramp_time": 0.0, "waypoints": [
        {"time": 0.0}, {"time": 4.0, "offset": [-0.24, 0.0, 0.0]},
        {"time": 8.0, "offset": [0.0, 0.0, 0.0]}]},
    "controller": {"hicm": {"force_travel_limit": 0.1},
                   "gain_rule": {"contact_stiffness": []}},      # a free-space task
    "watchdog": {"min_sigma": 1e-4}}
# A path through a singularity of J_e itself, inside the workspace, 0.13-0.24 m above
# the table: SINGULAR_POSTURE, where σ_min(J_e) = 0 (a local minimum of σ_min(J_e) found
# by descent from random postures, with q2 near 0 and the pad above the table), is
# crossed along the joint-space line q(s) = SINGULAR_POSTURE + s DIRECTION, s from -0.12
# to 0.12 in 8 s (DIRECTION: the joint motion, q2 fixed, that moves the pad fastest, at
# unit pad speed): the waypoints are the forward kinematics of q(s) at s = -0.12, -0.06,
# 0, 0.06, 0.12 (the pad travels 0.21 m), so every kind must follow the pose through
# the singular one. The singular direction is mostly z and α; y is force-controlled
# with a token F_d of -0.1 N (its reference drifts 0.2 mm/s), the rest in position. The
# watchdog lets σ_min pass through 0 for up to 5 s.
SINGULAR_POSTURE = np.array([1.9186, -0.1613, -1.3583, 0.2745, 1.0928, -0.9582, -1.3478])
SINGULAR_STEPS = (-0.12, -0.06, 0.0, 0.06, 0.12)
PAPER_RUNS = {MAIN: "Simulation (§III.1, 150 s)",
              "experiment_force_regulation": "Experiment 1 (§III.2, 80 s)",
              "experiment_surface_cleaning": "Experiment 2 (§III.2, 150 s)"}


def end_effector_singular_path() -> dict:
    """The overrides of the J_e-singular path (module constants), from the forward
    kinematics of the controller's model of REDIESTRO."""
    from tjhic_drake.controller.fkm import ForwardKinematicsModule
    from tjhic_drake.run.cli import DIAGRAMS_DIR
    from tjhic_drake.run.scenario import load_scenario
    from pydrake.math import RollPitchYaw, RotationMatrix

    scenario = load_scenario(DIAGRAMS_DIR / f"{MAIN}.scenario.yaml", MAIN)
    arm = scenario.arm_model()
    fkm = ForwardKinematicsModule(arm.plant, arm.end_effector_frame,
                                  scenario.controller.additional_tasks)
    context = fkm.CreateDefaultContext()

    def kinematics(q):
        fkm.GetInputPort("state").FixValue(context, np.concatenate((q, np.zeros(7))))
        return fkm.GetOutputPort("kinematics").Eval(context)

    J = kinematics(SINGULAR_POSTURE).J_aug[:3].copy()
    J[:, 1] = 0.0                                  # q2 held: the posture task's joint
    direction = np.linalg.svd(J)[2][0]
    direction[1] = 0.0
    direction /= np.linalg.norm(J @ direction)
    waypoints = []
    for i, s in enumerate(SINGULAR_STEPS):
        X = kinematics(SINGULAR_POSTURE + s * direction).X
        R = RotationMatrix(X[3:12].reshape(3, 3, order="F"))
        waypoints.append({"time": 2.0 * i} if i == 0 else {
            "time": 2.0 * i, "position": X[:3].tolist(),
            "rpy_deg": np.degrees(RollPitchYaw(R).vector()).tolist()})
    return {
        "initial_position": (SINGULAR_POSTURE + SINGULAR_STEPS[0] * direction).tolist(),
        "simulation_duration": 9.0, "desired_force": -0.1,
        "task": {"frame": "world", "face_surface": False, "force_ramp_time": 0.0,
                 "force_direction": [0.0, 1.0, 0.0], "waypoints": waypoints,
                 "selection": [{"start_time": 0.0, "S": [1, 0, 1, 1, 1, 1]}]},
        "controller": {"hicm": {"force_travel_limit": 0.1},
                       "gain_rule": {"contact_stiffness": []},    # a free-space task
                       "additional_tasks": [{"_tag": "!PostureTask", "joint": 2,
                                             "target": None}]},
        "watchdog": {"min_sigma": 1e-9, "singular_duration": 5.0}}


def study_text(scenario_file: Path, scenario_name: str, base: dict, points: dict) -> str:
    """A study of the given base and {point name: overrides}, as the runner reads it."""
    return json.dumps({
        "base": {"scenario_file": str(scenario_file), "scenario_name": scenario_name,
                 "overrides": base},
        "time_limit": TIME_LIMIT_S,
        "points": [{"name": name, "overrides": overrides}
                   for name, overrides in points.items()]}, indent=1)


def merge(a: dict, b: dict) -> dict:
    out = dict(a)
    for key, value in b.items():
        out[key] = merge(out[key], value) if isinstance(value, dict) and \
            isinstance(out.get(key), dict) else value
    return out


def kind_points(extra: dict, plain: bool = False) -> dict:
    """{kind: overrides}: every kind on ``extra``, the impedance with its force
    feedback; with ``plain``, the impedance without it too."""
    points = {kind: merge(extra, {"controller": {"kind": kind}}) for kind in KINDS}
    points["impedance"] = merge(points["impedance"],
                                {"controller": {"impedance": IMPEDANCE_FORCE}})
    if plain:
        points["impedance_plain"] = merge(extra, {"controller": {"kind": "impedance"}})
    return points


def paper_run_duration(rate: float, quick: bool, full: bool) -> "float | None":
    """s of the paper's runs at the control period ``rate``; None: their own."""
    if quick:
        return 30.0
    return None if full else PAPER_RUN_S


def studies(rate: float, quick: bool, full: bool = False) -> dict:
    """case name → study text, at the control period ``rate``."""
    at_rate = {"controller": {"control_period": rate}}
    out = {}
    duration = paper_run_duration(rate, quick, full)
    for name in PAPER_RUNS:
        base = merge({} if duration is None else {"simulation_duration": duration},
                     at_rate)
        if name != MAIN:       # the paper's experimental gains: derived at other rates
            base = merge(base, {"controller": {"gains": "explicit"}} if rate == 0.001
                         else {"controller": {"gains": "derived", "atjcm": {
                             "K_p": [], "sigma": [], "K_v": []}}})
        out[name] = study_text(ROOT / "diagrams" / f"{name}.scenario.yaml", name, base,
                               kind_points({}))
    for family, cases in FAULTS.items():
        for case, overrides in cases.items():
            out[case] = study_text(ROOT / "diagrams" / f"{MAIN}.scenario.yaml", MAIN,
                                   merge(WINDOW, at_rate),
                                   kind_points(overrides, case in PLAIN_CASES))
    for case, path in (("augmented_singular_path", AUGMENTED_SINGULAR),
                       ("singular_path", end_effector_singular_path())):
        out[case] = study_text(ROOT / "diagrams" / f"{MAIN}.scenario.yaml", MAIN,
                               merge(path, at_rate), kind_points({}))
    return out


def draw_paper_run(rate: str, case: str, rows: dict, out: Path) -> Path:
    """Force along the normal and the x, y position error of every kind over time."""
    fig = Figure(figsize=(7.0, 5.2), dpi=110)
    force_ax, position_ax = fig.subplots(2, 1, sharex=True)
    for kind in KINDS:
        log, _ = load_log(out / rate / case / "runs" / rows[kind]["id"] / "log.npz")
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
    force_ax.set_title(f"{PAPER_RUNS[case]}, {RATE_TITLES[rate]}", fontsize=9)
    fig.tight_layout()
    return write_atomically(FIGURES / f"{rate}_{case}.png",
                            lambda f: fig.savefig(f, format="png"))


def draw_singular_path(rate: str, rows: dict, out: Path) -> Path:
    """σ_min(J_e), the tracking error and the largest joint torque of every kind along
    the J_e-singular path."""
    fig = Figure(figsize=(7.0, 6.4), dpi=110)
    sigma_ax, error_ax, torque_ax = fig.subplots(3, 1, sharex=True)
    for kind in KINDS:
        log, _ = load_log(out / rate / "singular_path" / "runs" / rows[kind]["id"]
                          / "log.npz")
        t = log["t"]
        sigma_ax.plot(t, log["sigma_min_e"][:, 0], label=NAMES[kind], lw=1)
        e = log["X_d"][:, :3] - log["X"][:, :3]
        error_ax.plot(t, 1e3 * np.linalg.norm(e[:, [0, 2]], axis=1), label=NAMES[kind],
                      lw=1)
        torque_ax.plot(t, np.max(np.abs(log["tau_applied"]), axis=1), label=NAMES[kind],
                       lw=1)
    sigma_ax.set_ylabel("σ_min(J_e)")
    error_ax.set_ylabel("|x, z error| (mm)")
    error_ax.set_yscale("symlog", linthresh=0.01)
    torque_ax.set_ylabel("max |τ_j| (N·m)")
    torque_ax.set_xlabel("time (s)")
    for ax in (sigma_ax, error_ax, torque_ax):
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7)
    sigma_ax.set_title(f"Through a singularity of J_e, {RATE_TITLES[rate]}", fontsize=9)
    fig.tight_layout()
    return write_atomically(FIGURES / f"{rate}_singular_path.png",
                            lambda f: fig.savefig(f, format="png"))


def draw_family(rate: str, family: str, cases: dict, table: dict) -> Path:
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
    force_ax.set_title(f"{family}, {RATE_TITLES[rate]} (aborted runs: no bar)", fontsize=9)
    fig.tight_layout()
    slug = family.replace(" ", "_")
    return write_atomically(FIGURES / f"{rate}_faults_{slug}.png",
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
    parser.add_argument("--full_paper_runs", action="store_true")
    parser.add_argument("--rates", nargs="+", default=list(RATES), choices=list(RATES))
    args = parser.parse_args()
    cluster = make_local_cluster(args.workers)
    table = {}
    with Client(cluster) as client:
        for rate in args.rates:
            table[rate] = {}
            for case, text in studies(RATES[rate], args.quick,
                                      args.full_paper_runs).items():
                folder = args.out / rate / case
                folder.mkdir(parents=True, exist_ok=True)
                (folder / "study.json.yaml").write_text(text)
                study = load_study(folder / "study.json.yaml")
                print(f"{rate} {case}: {len(study.points)} kinds", flush=True)
                run_study(study, folder, client, progress=False, retry_failed=True)
                table[rate][case] = {r["label"]: r for r in ResultsTable(folder).rows}
    cluster.close()
    FIGURES.mkdir(parents=True, exist_ok=True)
    figures = {}
    for rate in args.rates:
        figures[rate] = [draw_paper_run(rate, case, table[rate][case], args.out)
                         for case in PAPER_RUNS]
        figures[rate] += [draw_family(rate, family, cases, table[rate])
                          for family, cases in FAULTS.items()]
        figures[rate].append(draw_singular_path(rate, table[rate]["singular_path"],
                                                args.out))
    (args.out / "table.json").write_text(json.dumps(table, indent=1, default=str))
    from comparison_report import write_report

    durations = {rate: paper_run_duration(RATES[rate], args.quick, args.full_paper_runs)
                 for rate in args.rates}
    write_report(DOC, table, PAPER_RUNS, FAULTS, KINDS, NAMES, figures,
                 RATE_TITLES, durations)
    print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    sys.exit(main())
