"""Figures of docs/contact.md: the contact force after first contact, one curve per
surface stiffness, with the joint damping alone and with the gain rule's task damping;
and the tilted-table run's force and position-error figures.

    python3 scripts/make_contact_figures.py [--out docs/contact]

The runs start the pad 5 cm above the table (the experiments' start posture) so that
contact comes after about 1.6 s, and run 5 s past it; the modal-analysis figures come
from scripts/modes.py --sweep --figure.
"""

import argparse
import io
import shutil
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from matplotlib.figure import Figure

STIFFNESSES = (1000.0, 3000.0, 10000.0, 30000.0, 100000.0)
#: The 1 kHz design this page measured, written out (controller.gains: explicit): the
#: main scenario's hand-set gains before the rate-aware gain rule (docs/rates.md).
HAND_GAINS = ("gains: explicit, atjcm: {K_p: [4000, 4000, 4000, 900, 900, 900, 400], "
              "sigma: [50, 50, 50, 60, 60, 60, 100], K_v: [10, 10, 10, 6, 5, 4, 1.5]")
#: The ATJCM's damping without and with that design's task damping (the previous rule's:
#: ζ = 0.5 on the force axis up to 100 kN/m, 0.15 elsewhere).
WITHOUT = HAND_GAINS + "}"
WITH = HAND_GAINS + ", task_damping: [325, 530, 1336, 42, 48, 12, 43]}"
NAME = "simulation_surface_cleaning"


def contact_run(stiffness: float, damping) -> tuple:
    """(time since first contact, true normal force) of one run."""
    from tjhic_drake.run.cli import DIAGRAMS_DIR
    from tjhic_drake.run.execute import execute_run
    from tjhic_drake.run.scenario import load_scenario
    from tjhic_drake.run.signal_log import load_log

    start = load_scenario(DIAGRAMS_DIR / "experiment_force_regulation.scenario.yaml")
    gains = f", controller: {{{damping}}}"
    scenario = load_scenario(DIAGRAMS_DIR / f"{NAME}.scenario.yaml", NAME, (
        f"{{simulation_duration: 6.7, initial_position: {start.initial_position}, "
        f"logging: {{period: 0.002}}, visualization: {{enabled: false}}, "
        f"surface: {{stiffness: {stiffness}}}{gains}}}"))
    with tempfile.TemporaryDirectory() as out:
        metrics = execute_run(scenario, out, progress=False, stream=io.StringIO())
        log, _ = load_log(Path(out) / "log.npz")
    t_c = metrics["contact_time_s"]
    return log["t"] - t_c, log["f_contact"][:, 2]


def force_figure(curves: dict, path: Path) -> None:
    fig = Figure(figsize=(10, 3.8), dpi=110)
    axes = fig.subplots(1, 2, sharey=True)
    for ax, (label, runs) in zip(axes, curves.items()):
        for stiffness, (t, f) in runs.items():
            keep = (t >= -0.1) & (t <= 5.0)
            ax.plot(t[keep], f[keep], lw=0.8, label=f"{stiffness / 1000:g} kN/m")
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("time since first contact (s)")
        ax.grid(True, lw=0.3)
    axes[0].set_ylabel("normal contact force (N)")
    axes[0].set_ylim(-32, 2)
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)


def tilted_run(out: Path) -> None:
    from tjhic_drake.run.cli import DIAGRAMS_DIR
    from tjhic_drake.run.execute import execute_run
    from tjhic_drake.run.scenario import load_scenario

    scenario = load_scenario(DIAGRAMS_DIR / f"{NAME}.scenario.yaml", NAME, (
        "{simulation_duration: 20, visualization: {enabled: false}, "
        "surface: {tilt_deg: 30.0}}"))
    with tempfile.TemporaryDirectory() as folder:
        execute_run(scenario, folder, progress=False, stream=io.StringIO())
        for figure in scenario.figures:
            shutil.copy(Path(folder) / "figures" / f"{figure.name}.png",
                        out / f"tilt30_{figure.name}.png")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs/contact"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    jobs = [(k, WITHOUT) for k in STIFFNESSES] + [(k, WITH) for k in STIFFNESSES]
    with ProcessPoolExecutor(2) as pool:
        results = list(pool.map(contact_run, *zip(*jobs)))
        tilt = pool.submit(tilted_run, args.out)
        n = len(STIFFNESSES)
        force_figure({"joint damping K_v only (eq. 12 as in the paper)":
                      dict(zip(STIFFNESSES, results[:n])),
                      "with the gain rule's task damping (the scenario's)":
                      dict(zip(STIFFNESSES, results[n:]))},
                     args.out / "force_after_contact.png")
        tilt.result()
    print(f"wrote {args.out}/")


if __name__ == "__main__":
    main()
