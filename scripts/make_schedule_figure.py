"""docs/rates.md's figure of the HICM's contact damping schedule on a soft surface: the
force error after first contact and what the schedule measured, with Table 1's B_force
throughout (controller.hicm.force_damping_below: 0) and with the schedule (the default).

    python3 scripts/make_schedule_figure.py [--out docs/rates/soft_surface.png]
        [--scenario_text "{surface: {stiffness: 3000}, desired_force: -30}"]

The run is the rates study's point that missed before the schedule: REDIESTRO's main
task on 3 kN/m at F_d = −30 N, at 1 kHz with a one-period transport delay, logged at
1 ms.
"""

import argparse
import io
import json
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

ROOT = Path(__file__).resolve().parent.parent
POINT = {"controller": {"gains": "derived"}, "logging": {"period": 0.001},
         "surface": {"stiffness": 3000.0}, "desired_force": -30.0,
         "station": {"actuation_delay": 0.001}, "simulation_duration": 14.0,
         "visualization": {"enabled": False}}


def run(below: float, text: str) -> dict:
    """One run of the point with force_damping_below = ``below``: its log's time since
    contact, force error, k̂ along z, and its metrics."""
    from tjhic_drake.run.cli import DIAGRAMS_DIR
    from tjhic_drake.run.execute import execute_run
    from tjhic_drake.run.scenario import apply_overrides, load_scenario
    from tjhic_drake.run.signal_log import load_log

    scenario = load_scenario(DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml",
                             "simulation_surface_cleaning", json.dumps(POINT))
    scenario = apply_overrides(scenario, text)
    scenario = apply_overrides(scenario, json.dumps(
        {"controller": {"hicm": {"force_damping_below": below}}}))
    with tempfile.TemporaryDirectory() as out:
        metrics = execute_run(scenario, out, progress=False, stream=io.StringIO())
        log, _ = load_log(Path(out) / "log.npz")
    t_c = metrics["contact_time_s"]
    return dict(t=log["t"] - t_c, error=log["f_contact"][:, 2] - log["F_d"][:, 2],
                k=log["contact_stiffness"][:, 2], metrics=metrics,
                B_force=float(scenario.controller.hicm.B_force[2]), below=below)


def draw(runs: list, path: Path, text: str) -> None:
    from tjhic_drake.controller.hicm import force_damping_factor

    fig = Figure(figsize=(10, 3.8), dpi=110)
    force, schedule = fig.subplots(1, 2)
    for r, colour in zip(runs, ("tab:gray", "tab:blue")):
        m = r["metrics"]
        label = ("Table 1's B_d (force_damping_below: 0)" if r["below"] == 0 else
                 f"the schedule (force_damping_below: {r['below']:g} N/m)")
        keep = (r["t"] >= 0) & (r["t"] <= 4.0)
        force.semilogy(r["t"][keep], np.abs(r["error"][keep]) + 1e-6, lw=0.7,
                       color=colour, label=f"{label}: steady max "
                       f"{m['force_error_steady_max_N']:.4f} N")
        force.axvline(m["steady_state_start_s"] - m["contact_time_s"], color=colour,
                      ls="--", lw=0.8)
        if r["below"] > 0:
            t, k = r["t"][keep], r["k"][keep]
            B = np.array([r["B_force"] * force_damping_factor(v, r["below"]) for v in k])
            schedule.plot(t, k / 1000.0, color="tab:blue", lw=1.0,
                          label="k̂, the HICM's estimate (kN/m)")
            schedule.plot(t, B / 100.0, color="tab:orange", lw=1.0,
                          label="B_d on the normal (100 N·s/m)")
    force.axhline(0.05, color="k", lw=0.6, ls=":")
    force.set_xlabel("time since first contact (s)")
    force.set_ylabel("|f − F_d| (N)")
    force.set_ylim(1e-4, 40)
    force.set_title("force error (dashed: the steady window's start; dotted: 0.05 N)",
                    fontsize=9)
    force.legend(fontsize=7, loc="upper right")
    schedule.set_xlabel("time since first contact (s)")
    schedule.set_title("what the schedule measured and set", fontsize=9)
    schedule.legend(fontsize=7)
    fig.suptitle("REDIESTRO, 3 kN/m, F_d −30 N, 1 ms with a 1 ms delay"
                 + ("" if text == "{}" else f", then {text}"), fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "rates" /
                        "soft_surface.png")
    parser.add_argument("--scenario_text", default="{}")
    args = parser.parse_args()
    from tjhic_drake.controller.hicm import HicmConfig

    with ProcessPoolExecutor(2) as pool:
        runs = list(pool.map(run, (0.0, HicmConfig().force_damping_below),
                             (args.scenario_text,) * 2))
    draw(runs, args.out, args.scenario_text)
    for r in runs:
        m = r["metrics"]
        print(f"force_damping_below {r['below']:g}: steady max "
              f"{m['force_error_steady_max_N']:.4f} N, settle after contact "
              f"{m['force_settle_after_contact_s']:.3f} s, k̂ "
              f"{m['contact_stiffness_estimate_N_per_m']}")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
