"""Regenerates docs/reproduction.md: the paper's three runs, ours beside them, and the
paper's surface-cleaning task on the Panda and the UR5 (docs/own_arm.md).

Runs the paper's three scenarios (simulation 150 s, experiment 1 80 s, experiment 2
150 s) and the arms' four (30 s and 150 s each on the Panda and the UR5), a quarter of an
hour in all, copies their figures to docs/reproduction/, and writes the report from their
metrics.json against the targets. With ``--reuse`` it takes the runs already in
out/<script>/ (out/<script>_<arm>/) instead of running them again.

    python3 scripts/make_reproduction_report.py [--reuse]
"""

import argparse
import io
import json
import shutil
import sys
from pathlib import Path

from pydrake.math import RotationMatrix

from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.figures import write_figures
from tjhic_drake.run.execute import execute_run
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.run.signal_log import load_log

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
FIGURES = DOCS / "reproduction"

# Each target: (metric, comparison, bound, what it means).
RUNS = {
    "simulation_surface_cleaning": {
        "title": "Simulation: surface cleaning with posture control (§III.1, Figs. 2-4)",
        "paper": "F_d = -20 N reached at t = 10 s and held for 150 s; x, y position "
                 "errors within ±2·10⁻⁴ m (Fig. 3); q2 within ±1·10⁻³ rad (Fig. 4).",
        "targets": [
            ("force_settle_time_s", "between", (8.0, 12.0),
             "force settled at -20 N by about 10 s (within 2 s of the paper)"),
            ("force_error_steady_max_N", "<", 0.05, "steady-state force error"),
            ("position_error_max_m", "<=", 2e-4, "x, y position error"),
            ("posture_error_max_rad", "<=", 1e-3, "q2 magnitude"),
        ],
        "figures": {"fig2_force": "Fig. 2", "fig3_position_error": "Fig. 3",
                    "fig4_q2": "Fig. 4"},
    },
    "experiment_force_regulation": {
        "title": "Experiment 1: force regulation at -10 N (§III.2, Figs. 6-7)",
        "paper": "smooth transient to F_d = -10 N, steady-state error ±0.05 N (Fig. 6); "
                 "position errors within ±0.01 m (Fig. 7a); orientation errors within "
                 "±0.05 rad (Fig. 7b).",
        "targets": [
            ("force_error_steady_max_N", "<", 0.05, "steady-state force error"),
            ("position_error_max_m", "<", 1e-3, "position error"),
            ("orientation_error_max_rad", "<", 0.01, "orientation error"),
        ],
        "figures": {"fig6_force": "Fig. 6", "fig7a_position_error": "Fig. 7(a)",
                    "fig7b_orientation_error": "Fig. 7(b)"},
    },
    "experiment_surface_cleaning": {
        "title": "Experiment 2: surface cleaning, approach then slide (§III.2, Figs. 8-10)",
        "paper": "force held while sliding, degraded by joint friction and flexibility "
                 "(Fig. 8); position errors within ±0.02 m (Fig. 9); q2 within "
                 "±1·10⁻³ rad (Fig. 10).",
        "targets": [
            ("force_error_moving_rms_N", "<", 0.5, "force error while sliding (RMS)"),
            ("position_error_max_m", "<=", 0.02, "position error"),
            ("posture_error_max_rad", "<=", 1e-3, "q2 magnitude"),
        ],
        "figures": {"fig8_force": "Fig. 8", "fig9_position_error": "Fig. 9",
                    "fig10_q2": "Fig. 10"},
    },
}

# The surface-cleaning task on the other shipped arms: (script, scenario name) →
# targets (issue "bring your own arm"), with the figures to show.
ARM_RUNS = {
    (script, arm): {
        "title": f"{arm_title}: {what}",
        "targets": targets,
        "figures": {"force": "force", "position_error": "x, y position errors"},
    }
    for arm, arm_title in (("panda", "Franka Panda (7 joints, q3 held)"),
                           ("ur5", "UR5 (6 joints, r = 0)"))
    for script, what, targets in (
        ("simulation_surface_cleaning", "the simulation's task, 30 s", [
            ("force_error_steady_max_N", "<=", 0.05, "steady-state force error"),
            ("position_error_max_m", "<=", 5e-4, "x, y position error"),
            ("torque_saturated_fraction", "<=", 0.0, "saturated fraction of the ticks"),
        ]),
        ("experiment_surface_cleaning", "the sliding experiment, 150 s", [
            ("force_error_moving_rms_N", "<=", 0.5, "force error while sliding (RMS)"),
            ("position_error_max_m", "<=", 0.02, "position error"),
            ("torque_saturated_fraction", "<=", 0.0, "saturated fraction of the ticks"),
        ]))
}

# Variations run (shortened) to measure the causes the notes name: name →
# (scenario, simulated seconds, --scenario_text).
ABLATIONS = {
    "sim_step": ("simulation_surface_cleaning", 13.0, "{task: {force_ramp_time: 0.0}}"),
    "sim_experiment_gains": ("simulation_surface_cleaning", 13.0,
                             "{controller: {gains: explicit, atjcm: {K_p: [650, 650, "
                             "650, 450, 450, 450, 50], sigma: [8, 8, 8, 15, 22, 22, 22], "
                             "K_v: [35, 35, 35, 25, 20, 15, 5]}}}"),
    "exp1_short_ramp": ("experiment_force_regulation", 15.0,
                        "{task: {force_ramp_time: 1.0}}"),
}

# What we know about each difference, by run: written by hand, with the numbers filled
# in from the runs (``{name[metric]}``: an ABLATIONS run, ``{run[metric]}``: this run).
NOTES = {
    "simulation_surface_cleaning": """\
* **Desired force.** The paper's F_d is a constant -20 N. Ours ramps from 0 to -20 N over
  the first second: with a step, the HICM's reference accelerates at F_d / M_d = 4 m/s²
  from rest (M_d = 5 kg, Table 1), and the inner loop turns that jolt into lateral
  error: with a step, `position_error_max_m` = {sim_step[position_error_max_m]:.2g} m
  and `posture_error_max_rad` = {sim_step[posture_error_max_rad]:.2g} rad (a 13 s run).
  From 1 s on the two profiles are the same.
* **Timing.** The pad starts 0.45 m above the table and the reference descends at
  F_d / B_d = 44 mm/s (eq. 2), so contact comes at {run[contact_time_s]:.2f} s and the
  force settles at {run[force_settle_time_s]:.2f} s; the paper reaches -20 N at 10 s.
* **Inner-loop gains.** The paper gives no ATJCM gains for its simulation. Ours are
  stiffer than its experiment's (small-error stiffness K_p σ/2 = 100 kN/m instead of
  2.6 kN/m) with lighter joint damping: on this arm, whose Jacobian is short (isotropy at
  L = 0.14 m), joint damping K_v q̇ maps to large task-space damping that couples the
  vertical descent into x and y. With the experiment's gains the same run (13 s) has
  {sim_experiment_gains[position_error_max_m]:.2g} m of lateral error and
  {sim_experiment_gains[posture_error_max_rad]:.2g} rad of q2 error. On top of the joint
  damping the ATJCM has a task damping on the rate of the task error (not in the paper;
  the gain rule of docs/contact.md), which keeps the force from ringing on stiffer
  surfaces and leaves the lateral error as it was.
* **The arm.** REDIESTRO's real kinematics and masses are not public; this is the
  isotropic stand-in of models/rediestro. Errors depend on the arm through the
  Jacobian; the scheme and the impedance are the paper's.
""",
    "experiment_force_regulation": """\
* **A simulation of an experiment.** No friction, flexibility or sensor noise (the
  robustness campaign adds them), so our errors are smaller than the paper's measured
  ones; the paper's gains K_p, K_v, σ and Table 1's impedance are used as given.
* **Desired force.** F_d ramps to -10 N over 10 s ("reach the desired force in 10 s",
  §III.1). The pad starts 5 cm above the table and touches down at about 15 mm/s. With a
  1 s ramp it touches down at 22 mm/s, and the lateral lag of the inner loop at that
  moment, which friction then locks in, gives `position_error_max_m` =
  {exp1_short_ramp[position_error_max_m]:.2g} m (a 15 s run).
* **Position error.** The residual x, y error is that lag, frozen by static friction at
  touchdown: the hybrid impedance complies with the friction force (K_d = 1100 N/m)
  rather than sliding the pad back.
""",
    "experiment_surface_cleaning": """\
* **Sliding.** 0.15 m along +y, to -0.15 m and back (minimum-jerk segments of 30, 60 and
  30 s, peak 9.4 mm/s), after a 20 s approach segment; RMS force error while sliding
  {run[force_error_moving_rms_N]:.2g} N.
* **Force while sliding.** The paper's force degrades while sliding from unmodeled joint
  friction and flexibility; the simulated arm has neither, so the force stays within a
  fraction of a newton. The position errors ({run[position_error_max_m]:.2g} m) are
  mostly the impedance at work: the friction force on the pad (about μ·20 N = 8 N)
  displaces the reference by F / K_d = 8 N / 1100 N/m ≈ 7 mm from X_d, plus the inner
  loop's lag behind X_r ({run[tracking_error_max_m]:.2g} m at most).
""",
}


# Why the metrics moved since the previous report (written by hand with each change).
CHANGE_CAUSES = """\
Since the previous report: the sections of the Panda and the UR5 were added (the arm
is now a scenario field, docs/own_arm.md). REDIESTRO's three runs were run again and
no metric moved by more than 1 % but their wall times (the machine's load)."""


def changes_section(changes) -> str:
    """Every metric that moved since the report was last generated (its metrics files
    are kept in docs/reproduction/), with the relative change."""
    lines = ["## Changes since the previous report", "",
             "Metrics that differ by more than 1 % (or changed status) from the "
             "`docs/reproduction/metrics_*.json` of the previous report; timing metrics "
             "depend on the machine's load as much as on the code.", "",
             CHANGE_CAUSES, "",
             "| run | metric | before | after | change |", "|---|---|---|---|---|"]
    count = 0
    for title, before, after in changes:
        for key, new in after.items():
            old = before.get(key)
            if isinstance(new, float) and isinstance(old, float) and old != 0:
                relative = new / old - 1
                if abs(relative) > 0.01:
                    lines.append(f"| {title} | {key} | {old:.4g} | {new:.4g} | "
                                 f"{100 * relative:+.1f} % |")
                    count += 1
            elif new != old and not (isinstance(new, float) and isinstance(old, float)):
                lines.append(f"| {title} | {key} | {old} | {new} | |")
                count += 1
    if count == 0:
        lines.append("| — | no metric changed by more than 1 % | | | |")
    return "\n".join(lines) + "\n"


def check(value, comparison, bound) -> bool:
    if value is None:
        return False
    if comparison == "between":
        return bound[0] <= value <= bound[1]
    return value < bound if comparison == "<" else value <= bound


def fmt(value) -> str:
    if value is None:
        return "—"
    if isinstance(value, float):
        return f"{value:.3g}"
    return str(value)


def bound_text(comparison, bound) -> str:
    return f"{bound[0]:g} to {bound[1]:g}" if comparison == "between" else \
        f"{comparison} {bound:g}"


def target_rows(spec: dict, metrics: dict) -> list:
    lines = ["| target | bound | ours | met |", "|---|---|---|---|"]
    for metric, comparison, bound, meaning in spec["targets"]:
        ok = check(metrics.get(metric), comparison, bound)
        lines.append(f"| {meaning} (`{metric}`) | {bound_text(comparison, bound)} | "
                     f"{fmt(metrics.get(metric))} | {'yes' if ok else '**no**'} |")
    return lines


def section(name: str, spec: dict, metrics: dict, ablations: dict) -> str:
    lines = [f"## {spec['title']}", "", f"`python3 diagrams/{name}.py`", "",
             f"**The paper:** {spec['paper']}", "", *target_rows(spec, metrics)]
    lines += ["", "All metrics of the run:", "", "| metric | value |", "|---|---|"]
    lines += [f"| {key} | {fmt(value)} |" for key, value in metrics.items()
              if not isinstance(value, (list, dict))]      # not the lists of files
    lines.append("")
    for figure, caption in spec["figures"].items():
        lines += [f"**{caption}** (ours):", "",
                  f"![{caption}](reproduction/{figure}.png)", ""]
    lines += ["**Differences and their causes:**", "",
              NOTES[name].format(run=metrics, **ablations)]
    return "\n".join(lines)


def arm_section(script: str, arm: str, spec: dict, metrics: dict) -> str:
    """A section of the task on another arm: its targets, its metrics, its figures."""
    lines = [f"## {spec['title']}", "",
             f"`python3 diagrams/{script}.py --scenario_name {arm}`", "",
             *target_rows(spec, metrics), "",
             "| metric | value |", "|---|---|"]
    lines += [f"| {key} | {fmt(metrics.get(key))} | " for key in (
        "status", "contact_time_s", "force_settle_time_s", "force_error_steady_max_N",
        "force_error_moving_rms_N", "position_error_max_m", "orientation_error_max_rad",
        "posture_error_max_rad", "sigma_min_min", "torque_saturated_fraction",
        "realtime_factor")]
    lines.append("")
    for figure, caption in spec["figures"].items():
        lines += [f"![{arm} {caption}](reproduction/{arm}_{script}_{figure}.png)", ""]
    return "\n".join(lines)


def run_or_reuse(script: str, name: str, out: Path, reuse: bool) -> dict:
    """The metrics of scenario ``name`` of ``script``'s file, run into ``out`` (unless
    ``reuse`` and a run is there), its figures redrawn from its log with the scenario
    file's specs (so --reuse picks up changes to the figures without simulating)."""
    if not (reuse and (out / "metrics.json").exists()):
        print(f"running {script} [{name}] ...", flush=True)
        scenario = load_scenario(DIAGRAMS_DIR / f"{script}.scenario.yaml", name)
        out.mkdir(parents=True, exist_ok=True)
        execute_run(scenario, out, progress=True, stream=sys.stdout)
    shown = load_scenario(DIAGRAMS_DIR / f"{script}.scenario.yaml", name)
    log, _ = load_log(out / "log.npz")
    write_figures(log, shown.figures, RotationMatrix(), shown.task.force_direction, out)
    return json.loads((out / "metrics.json").read_text())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reuse", action="store_true",
                        help="use the runs already in out/<script>/")
    args = parser.parse_args()
    FIGURES.mkdir(parents=True, exist_ok=True)
    ablations = {}
    for key, (name, duration, text) in ABLATIONS.items():
        out = ROOT / "out" / "ablations" / key
        if not (args.reuse and (out / "metrics.json").exists()):
            print(f"running {key} ({name}, {duration:g} s, {text}) ...", flush=True)
            scenario = load_scenario(
                DIAGRAMS_DIR / f"{name}.scenario.yaml", name,
                text[:-1] + f", simulation_duration: {duration}, "
                "visualization: {enabled: false}}")
            out.mkdir(parents=True, exist_ok=True)
            execute_run(scenario, out, progress=False, stream=io.StringIO())
        ablations[key] = json.loads((out / "metrics.json").read_text())
    sections, summary, changes = [], [], []
    for name, spec in RUNS.items():
        out = ROOT / "out" / name
        metrics = run_or_reuse(name, name, out, args.reuse)
        previous_file = FIGURES / f"metrics_{name}.json"
        if previous_file.exists():
            changes.append((spec["title"], json.loads(previous_file.read_text()), metrics))
        for figure in spec["figures"]:
            shutil.copy(out / "figures" / f"{figure}.png", FIGURES / f"{figure}.png")
        (FIGURES / f"metrics_{name}.json").write_text(json.dumps(metrics, indent=2) + "\n")
        met = sum(check(metrics.get(m), c, b) for m, c, b, _ in spec["targets"])
        summary.append(f"| {spec['title']} | {met} of {len(spec['targets'])} | "
                       f"{fmt(metrics['realtime_factor'])} |")
        sections.append(section(name, spec, metrics, ablations))
    for (script, arm), spec in ARM_RUNS.items():
        out = ROOT / "out" / f"{script}_{arm}"
        metrics = run_or_reuse(script, arm, out, args.reuse)
        for figure in spec["figures"]:
            shutil.copy(out / "figures" / f"{figure}.png",
                        FIGURES / f"{arm}_{script}_{figure}.png")
        met = sum(check(metrics.get(m), c, b) for m, c, b, _ in spec["targets"])
        summary.append(f"| {spec['title']} | {met} of {len(spec['targets'])} | "
                       f"{fmt(metrics['realtime_factor'])} |")
        sections.append(arm_section(script, arm, spec, metrics))
    text = "\n".join([
        "# Reproducing Shah and Patel (CCA 2005)",
        "",
        "Generated by `python3 scripts/make_reproduction_report.py` from the runs'",
        "`metrics.json` (the paper's three on REDIESTRO, then the task on the Panda and",
        "the UR5: docs/own_arm.md); figures are from the same runs. Metric definitions:",
        "`tjhic_drake/run/metrics.py`. Force metrics use the true contact force",
        "(Drake's ContactResults); the sensor's reading is in `sensor_force_error_*`.",
        "",
        "| run | targets met | real-time factor |",
        "|---|---|---|",
        *summary,
        "",
        *sections,
        changes_section(changes),
    ])
    (DOCS / "reproduction.md").write_text(text)
    print(f"wrote {DOCS / 'reproduction.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
