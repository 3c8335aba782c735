"""Robustness campaign: the main scenario under a matrix of faults, pass or fail.

Each case is the main scenario (diagrams/simulation_surface_cleaning.scenario.yaml, its
gains and impedance) over a shortened but representative window: the pad starts 5 cm
above the table, touches down, holds F_d = -20 N, slides 0.1 m along y (4-8 s) and holds
again (to 10 s). One fault at a time is applied on top, as a second --scenario_text
would be. Prints the table and writes docs/robustness.md (with --write).

Pass criteria (stated once, for every case):
    completed  the run completed (no watchdog stop, no exception)
    force      steady-state RMS of the true contact force error ≤ 1 N (5 % of F_d)
    sliding    RMS force error while sliding ≤ 2 N (10 % of F_d)
    position   max x, y position error ≤ 20 mm (the paper's experimental bound; while
               sliding, friction alone displaces the reference by μ F / K_d ≈ 7 mm)
    posture    max |q2| ≤ 5 mrad
The edge case (the pad slides off the table) is judged on completed and bounded only:
    bounded    the end-effector stays within 0.10 m below the table top and ±0.6 m in y

    python3 scripts/robustness.py [--write] [--only NAME ...]
"""

import argparse
import io
import json
import sys
import time
from pathlib import Path

import numpy as np

from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import execute_run
from tjhic_drake.run.scenario import apply_overrides, load_scenario
from tjhic_drake.run.signal_log import load_log

ROOT = Path(__file__).resolve().parent.parent
# The contact-loss limit goes with the start: X_d is 5 cm above the table.
MAIN = "simulation_surface_cleaning"
DURATION = 10.0
TABLE_TOP_Z = 0.07
# Pad down, 5 cm above the contact point (0.30, 0, 0.07) m, q2 = 0.
START = [0.031236702609, 0.0, -0.032745219817, -0.037371016528, -0.122912115915,
         0.136337851652, 0.015794759354]
BASE = (f"initial_position: {START}, simulation_duration: {DURATION}, "
        "visualization: {enabled: false}, task: {force_ramp_time: 1.0, waypoints: ["
        "{time: 0.0}, {time: 4.0}, {time: 8.0, offset: [0.0, 0.1, 0.0]}]}, "
        "controller: {hicm: {force_travel_limit: 0.1}}")
BOX_TABLE = "directives: [{add_directives: {file: package://tjhic_drake/surface_cleaning_box_table.dmd.yaml}}]"
NOISE = "[0.2, 0.2, 0.2, 0.002, 0.002, 0.002]"
BIAS = "[0.2, -0.1, 0.5, 0.0, 0.0, 0.0]"
FILTER = "filter_time_constant: 0.01"

SAP = "plant_config: {discrete_contact_approximation: sap}"

# name → (what it is, extra scenario override, criteria)
CASES = {
    "nominal": ("no fault", "", "standard"),
    "mass_0.8": ("controller's masses x0.8 (gravity model too light)",
                 "controller: {controller_model: {mass_scale: 0.8}}", "standard"),
    "mass_1.2": ("controller's masses x1.2 (gravity model too heavy)",
                 "controller: {controller_model: {mass_scale: 1.2}}", "standard"),
    "joint_friction": ("unmodeled joint friction: Coulomb 2 N·m (joints 1-4), 1 N·m "
                       "(5-7), viscous 2 N·m·s/rad",
                       "station: {joint_friction: {coulomb: [2, 2, 2, 2, 1, 1, 1], "
                       "viscous: [2, 2, 2, 2, 2, 2, 2]}}", "standard"),
    "noise": ("sensor noise 0.2 N (2 mN·m) std, no filter",
              f"station: {{force_sensor: {{noise_std: {NOISE}}}}}", "standard"),
    "noise_filtered": ("sensor noise 0.2 N std, 10 ms low-pass filter",
                       f"station: {{force_sensor: {{noise_std: {NOISE}, {FILTER}}}}}",
                       "standard"),
    "bias": ("sensor bias (0.2, -0.1, 0.5) N, no filter",
             f"station: {{force_sensor: {{bias: {BIAS}}}}}", "standard"),
    "bias_filtered": ("sensor bias (0.2, -0.1, 0.5) N, 10 ms low-pass filter",
                      f"station: {{force_sensor: {{bias: {BIAS}, {FILTER}}}}}",
                      "standard"),
    "stiffness_1000": ("surface 1000 N/m", "surface: {stiffness: 1000}", "contact"),
    "stiffness_3000": ("surface 3000 N/m", "surface: {stiffness: 3000}", "contact"),
    "stiffness_30000": ("surface 30000 N/m", "surface: {stiffness: 30000}", "contact"),
    "stiffness_100000": ("surface 100000 N/m", "surface: {stiffness: 100000}", "contact"),
    "surface_up_1cm": ("table 1 cm higher than expected (earlier contact)",
                       "surface: {height_offset: 0.01}", "standard"),
    "surface_down_1cm": ("table 1 cm lower than expected (later contact)",
                         "surface: {height_offset: -0.01}", "standard"),
    "friction_low": ("pad-table friction μ 0.1 while sliding",
                     "surface: {mu_static: 0.1, mu_dynamic: 0.1}", "standard"),
    "friction_high": ("pad-table friction μ 1.0/0.8 while sliding",
                      "surface: {mu_static: 1.0, mu_dynamic: 0.8}", "standard"),
    "stiffness_30000_sap": ("surface 30000 N/m, with Drake's SAP contact approximation "
                           "instead of the default similar", "surface: {stiffness: 30000}, "
                           + SAP, "standard"),
    "friction_high_sap": ("pad-table friction μ 1.0/0.8, with SAP instead of similar",
                          "surface: {mu_static: 1.0, mu_dynamic: 0.8}, " + SAP, "standard"),
    "edge": ("the pad slides off the table's edge (finite box table, 0.5 m slide)",
             BOX_TABLE + ", task: {force_ramp_time: 1.0, waypoints: [{time: 0.0}, "
             "{time: 3.0}, {time: 8.0, offset: [0.0, 0.5, 0.0]}]}", "edge"),
    "edge_no_limit": ("the same, with the paper's unbounded force axis "
                      "(force_travel_limit 0)",
                      BOX_TABLE + ", task: {force_ramp_time: 1.0, waypoints: [{time: 0.0}, "
                      "{time: 3.0}, {time: 8.0, offset: [0.0, 0.5, 0.0]}]}, "
                      "controller: {hicm: {force_travel_limit: 0.0}}", "edge"),
    "rate_250Hz": ("control at 250 Hz", "controller: {control_period: 0.004}", "standard"),
    "rate_500Hz": ("control at 500 Hz", "controller: {control_period: 0.002}", "standard"),
    "rate_1kHz": ("control at 1 kHz (the default)", "controller: {control_period: 0.001}",
                  "standard"),
}


# For a failing case, what a user can do about it, measured: case → (advice, override
# on top of the case's own).
REMEDIES = {
    "noise_filtered": ("a faster filter, 2 ms", "station: {force_sensor: "
                       "{filter_time_constant: 0.002}}"),
    "bias_filtered": ("a faster filter, 2 ms", "station: {force_sensor: "
                      "{filter_time_constant: 0.002}}"),
    "rate_250Hz": ("the experiment's softer gains (K_p σ / 2 = 2.6 kN/m) and a 10 ms "
                   "sensor filter against aliasing",
                   "controller: {atjcm: {K_p: [650, 650, 650, 450, 450, 450, 50], "
                   "sigma: [8, 8, 8, 15, 22, 22, 22], K_v: [35, 35, 35, 25, 20, 15, 5], "
                   "task_damping: []}}, station: {force_sensor: {filter_time_constant: 0.01}}"),
    "rate_500Hz": ("the experiment's softer gains (K_p σ / 2 = 2.6 kN/m)",
                   "controller: {atjcm: {K_p: [650, 650, 650, 450, 450, 450, 50], "
                   "sigma: [8, 8, 8, 15, 22, 22, 22], K_v: [35, 35, 35, 25, 20, 15, 5], "
                   "task_damping: []}}"),
}


def static_force_error(metrics: dict, log: dict) -> float:
    """max |f − F_d| along z from 1 s after settling until the pad starts to slide (the
    metrics' steady window runs on into the slide); inf if it never settled."""
    settle = metrics.get("force_settle_time_s")
    if settle is None:
        return float("inf")
    t = log["t"]
    moving = np.flatnonzero(np.linalg.norm(log["Xdot_d"][:, :3], axis=1) > 1e-6)
    end = t[moving[0]] if moving.size else t[-1] + 1.0
    window = (t >= settle + 1.0) & (t < end)
    if not window.any():
        return float("inf")
    return float(np.max(np.abs(log["f_contact"][window, 2] - log["F_d"][window, 2])))


def judge(metrics: dict, log: dict, criteria: str) -> dict:
    checks = {"completed": metrics["status"] == "completed"}
    if criteria == "edge":
        z = log["X"][:, 2]
        y = log["X"][:, 1]
        checks["bounded"] = bool(z.min() >= TABLE_TOP_Z - 0.10 and np.abs(y).max() <= 0.6)
        return checks

    def at_most(key, bound):
        value = metrics.get(key)
        return value is not None and value <= bound

    if criteria == "contact":
        # The contact-quality bounds (docs/contact.md): settled (±5 %) within 2 s of
        # first contact, then within 0.05 N, and 0.2 N RMS while sliding.
        settle, contact = metrics.get("force_settle_time_s"), metrics.get("contact_time_s")
        checks["settles_in_2_s"] = (settle is not None and contact is not None
                                    and settle - contact <= 2.0)
        checks["force"] = static_force_error(metrics, log) <= 0.05
        checks["sliding"] = at_most("force_error_moving_rms_N", 0.2)
    else:
        checks["force"] = at_most("force_error_steady_rms_N", 1.0)
        checks["sliding"] = at_most("force_error_moving_rms_N", 2.0)
    checks["position"] = at_most("position_error_max_m", 0.02)
    checks["posture"] = at_most("posture_error_max_rad", 5e-3)
    return checks


def run_case(name: str, out: Path, remedy: str = "") -> dict:
    what, extra, criteria = CASES[name]
    scenario = load_scenario(DIAGRAMS_DIR / f"{MAIN}.scenario.yaml", MAIN, "{" + BASE + "}")
    scenario = apply_overrides(scenario, "{" + extra + "}")
    if remedy:
        scenario = apply_overrides(scenario, "{" + remedy + "}")
        name = name + "+remedy"
    folder = out / name
    folder.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    metrics = execute_run(scenario, folder, progress=False, stream=io.StringIO())
    log, _ = load_log(folder / "log.npz")
    checks = judge(metrics, log, criteria)
    return {"case": name, "what": what, "metrics": metrics, "checks": checks,
            "passed": all(checks.values()), "wall_s": time.perf_counter() - start,
            "z_min": float(log["X"][:, 2].min()) if log["t"].size else None}


def fmt(value, scale=1.0, digits=3) -> str:
    return "—" if value is None else f"{value * scale:.{digits}g}"


def table(results) -> str:
    lines = ["| case | fault | status | settle (s) | force RMS (N) | sliding RMS (N) | "
             "max x,y error (mm) | max q2 (mrad) | result |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        m = r["metrics"]
        failed = [k for k, ok in r["checks"].items() if not ok]
        status = m["status"] if m["status"] == "completed" else f"aborted: {m['reason']}"
        lines.append(
            f"| {r['case']} | {r['what']} | {status} | {fmt(m['force_settle_time_s'])} | "
            f"{fmt(m['force_error_steady_rms_N'])} | {fmt(m['force_error_moving_rms_N'])} | "
            f"{fmt(m['position_error_max_m'], 1e3)} | {fmt(m['posture_error_max_rad'], 1e3)} | "
            + ("pass" if r["passed"] else "**fail** (" + ", ".join(failed) + ")") + " |")
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true",
                        help="write the table into docs/robustness.md")
    parser.add_argument("--only", nargs="*", help="run only these cases")
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "robustness")
    args = parser.parse_args()
    names = args.only or list(CASES)
    results = []
    remedies = []
    for name in names:
        result = run_case(name, args.out)
        results.append(result)
        print(f"{name:18s} {'pass' if result['passed'] else 'FAIL'}  "
              f"{json.dumps({k: v for k, v in result['checks'].items()})}  "
              f"({result['wall_s']:.1f} s)", flush=True)
        if not result["passed"] and name in REMEDIES:
            advice, override = REMEDIES[name]
            fixed = run_case(name, args.out, override)
            fixed["what"] = f"{CASES[name][0]}, with {advice}"
            remedies.append(fixed)
            print(f"  with {advice}: {'pass' if fixed['passed'] else 'FAIL'}", flush=True)
    text = table(results)
    if remedies:
        text += "\n\nThe failing cases again, each with the remedy the notes below suggest:\n\n"
        text += table(remedies)
    print(text)
    (args.out / "results.json").write_text(json.dumps(results + remedies, indent=2,
                                                      default=float))
    if args.write:
        path = ROOT / "docs" / "robustness.md"
        document = path.read_text() if path.exists() else ""
        begin, end = "<!-- table: begin -->", "<!-- table: end -->"
        if begin in document:
            head, rest = document.split(begin, 1)
            tail = rest.split(end, 1)[1]
            document = head + begin + "\n" + text + "\n" + end + tail
        else:
            document += f"\n{begin}\n{text}\n{end}\n"
        path.write_text(document)
        print(f"wrote {path}")
    return 0 if all(r["passed"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
