"""Figures of docs/surfaces.md, from the outputs of its studies:

    python3 scripts/study.py scripts/studies/surfaces_plane.study.yaml --out out/plane
    python3 scripts/study.py scripts/studies/surfaces_seam.study.yaml --out out/seam
    python3 scripts/study.py scripts/studies/surfaces_curved.study.yaml --out out/curved
    python3 scripts/study.py scripts/studies/surfaces_spiral.study.yaml --out out/spiral
    python3 scripts/make_surface_figures.py out/plane out/seam [--curved out/curved]
        [--spiral out/spiral] [--out docs/surfaces]

plane_force.png: f − F_d over time on REDIESTRO, one curve per stiffness, at each force
(the hold, then the slide at 8-12 s, shaded). seam_force.png: f − F_d against the pad's
position across the seam (y along the surface), soft to stiff and stiff to soft, one
curve per force, with the target's ±2 N peak band. curved_force.png and
curved_coverage.png (with --curved): for each of the curved study's points, f − F_d
along the raster (the force along the normal under the pad), and its coverage map (the
raster's rectangle in surface coordinates, where the pad pressed within ±10 % of F_d,
the pad's centre's path drawn over it). spiral_force.png and spiral_coverage.png (with
--spiral): the same for the spiral study's points (its disc in surface coordinates).
"""

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from tjhic_drake.atomic_files import write_atomically

#: m, the seam's y in the table frame (surfaces_seam.study.yaml) and the pad's start y
SEAM_Y, START_Y = 0.1, 0.0
#: m, half the pad's length along the slide (its 0.15 m side)
PAD_HALF = 0.075


def _runs(study: Path) -> pd.DataFrame:
    frame = pd.read_csv(study / "results.csv")
    return frame[frame["status"] == "completed"]


def _log(study: Path, run_id: str):
    return np.load(study / "runs" / run_id / "log.npz")


def _save(fig: Figure, target: Path) -> None:
    write_atomically(target, lambda path: fig.savefig(path, dpi=110, format="png"))
    print(f"wrote {target}")


def plane_figure(study: Path, out: Path, arm: str = "rediestro") -> None:
    runs = _runs(study)
    runs = runs[runs["case"] == arm]
    forces = sorted(runs["desired_force"].unique(), reverse=True)
    fig = Figure(figsize=(11, 3.6 * len(forces)))
    axes = fig.subplots(len(forces), 1, sharex=True, squeeze=False)[:, 0]
    for ax, force in zip(axes, forces):
        for _, run in runs[runs["desired_force"] == force].sort_values(
                "surface.stiffness").iterrows():
            log = _log(study, run["id"])
            t, error = log["t"], log["f_contact"][:, 2] - log["F_d"][:, 2]
            ax.plot(t, error, lw=0.9, label=f"{run['surface.stiffness'] / 1000:g} kN/m")
        ax.axvspan(8.0, 12.0, color="0.9", zorder=0, label="slide (≤ 47 mm/s)")
        for bound in (-0.05, 0.05):
            ax.axhline(bound, color="k", lw=0.6, ls="--")
        ax.set_ylim(-0.6, 0.6)
        ax.set_ylabel("f − F_d (N)")
        ax.set_title(f"{arm}, F_d = {force:g} N: default settings, five stiffnesses "
                     "(dashed: ±0.05 N)")
        ax.legend(loc="upper right", fontsize=8, ncol=3)
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    _save(fig, out / "plane_force.png")


def seam_figure(study: Path, out: Path, arm: str = "rediestro") -> None:
    runs = _runs(study)
    runs = runs[runs["arm"] == arm] if "arm" in runs else runs
    fig = Figure(figsize=(11, 7))
    axes = fig.subplots(2, 1, sharex=True)
    for ax, crossing in zip(axes, ("soft_to_stiff", "stiff_to_soft")):
        for _, run in runs[runs["crossing"] == crossing].sort_values(
                "desired_force", ascending=False).iterrows():
            log = _log(study, run["id"])
            moving = np.linalg.norm(log["Xdot_d"][:, :3], axis=1) > 1e-6
            y = log["X"][:, 1] - log["X"][0, 1] + START_Y
            error = log["f_contact"][:, 2] - log["F_d"][:, 2]
            ax.plot(y[moving], error[moving], lw=1.0,
                    label=f"F_d = {run['desired_force']:g} N: peak "
                          f"{run['force_error_moving_max_N']:.2f} N, RMS "
                          f"{run['force_error_moving_rms_N']:.2f} N")
        ax.axvspan(SEAM_Y - PAD_HALF, SEAM_Y + PAD_HALF, color="0.92", zorder=0,
                   label="the pad across the seam")
        ax.axvline(SEAM_Y, color="k", lw=0.8)
        for bound in (-2.0, 2.0):
            ax.axhline(bound, color="r", lw=0.6, ls="--")
        ax.set_ylabel("f − F_d (N)")
        first, second = crossing.split("_to_")
        ax.set_title(f"{arm}: the slide from the {first} strip onto the {second} one "
                     "(3 and 30 kN/m; red: the ±2 N peak target)")
        ax.legend(loc="lower left" if first == "soft" else "upper left", fontsize=8)
    axes[-1].set_xlabel("y of the pad's centre on the surface (m); the seam at 0.1")
    fig.tight_layout()
    _save(fig, out / "seam_force.png")


def _curved_record(study: Path, run_id: str):
    """A curved-study run's RunRecord, as its metrics read it (its surface's normals)."""
    from tjhic_drake.run.execute import surface_geometry, task_frame
    from tjhic_drake.run.metrics import RunRecord
    from tjhic_drake.run.scenario import load_scenario
    from tjhic_drake.run.signal_log import load_log

    folder = study / "runs" / run_id
    scenario = load_scenario(folder / "scenario.yaml")
    arm = scenario.arm_model()
    log, _ = load_log(folder / "log.npz")
    return RunRecord.from_run(log, scenario, None, task_frame(scenario, arm),
                              surface_geometry(scenario, arm))


def curved_figures(study: Path, out: Path, name: str = "curved") -> None:
    from tjhic_drake.run.metrics import coverage_map

    runs = _runs(study).sort_values("case")
    records = [(run, _curved_record(study, run["id"])) for _, run in runs.iterrows()]
    fig = Figure(figsize=(11, 2.6 * len(records)))
    axes = fig.subplots(len(records), 1, squeeze=False)[:, 0]
    for ax, (run, record) in zip(axes, records):
        coverage = record.scenario.task.coverage()
        window = record.t >= coverage.start_time - 2.0
        ax.plot(record.t[window], (record.f - record.F_d)[window], lw=0.7)
        ax.axvspan(coverage.start_time, record.t[record.moving].max(), color="0.92",
                   zorder=0, label=f"the {record.scenario.task.path}")
        ax.set_ylim(-1.0, 1.0)
        ax.set_ylabel("f − F_d (N)")
        ax.set_title(f"{run['case']}: RMS {run['force_error_moving_rms_N']:.3f} N, peak "
                     f"{run['force_error_moving_max_N']:.2f} N while it runs", fontsize=9)
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    _save(fig, out / f"{name}_force.png")

    fig = Figure(figsize=(4 * len(records), 4.2))
    axes = fig.subplots(1, len(records), squeeze=False)[0]
    for ax, (run, record) in zip(axes, records):
        cover = coverage_map(record)
        u, v = cover["u"], cover["v"]
        shown = np.where(cover["inside"], cover["covered"].astype(float), np.nan)
        ax.imshow(shown.T, origin="lower", cmap="Greens", vmin=0, vmax=1.4,
                  extent=(u[0], u[-1], v[0], v[-1]), aspect="equal")
        path = record.scenario.task.coverage().path()
        ax.plot(path[:, 0], path[:, 1], "k-", lw=0.5)
        ax.set_title(f"{run['case']}\ncoverage {100 * run['coverage_fraction']:.1f} %",
                     fontsize=9)
        ax.set_xlabel("u (m)")
    axes[0].set_ylabel("v (m)")
    fig.tight_layout()
    _save(fig, out / f"{name}_coverage.png")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("plane", type=Path, help="surfaces_plane.study.yaml's output")
    parser.add_argument("seam", type=Path, help="surfaces_seam.study.yaml's output")
    parser.add_argument("--curved", type=Path,
                        help="surfaces_curved.study.yaml's output (its two figures)")
    parser.add_argument("--spiral", type=Path,
                        help="surfaces_spiral.study.yaml's output (its two figures)")
    parser.add_argument("--out", type=Path, default=Path("docs/surfaces"))
    args = parser.parse_args()
    for study in (args.plane, args.seam) + tuple(s for s in (args.curved, args.spiral)
                                                  if s):
        if not (study / "results.csv").is_file():
            print(f"error: {study}: no results.csv; run the study first "
                  "(see this script's --help)", file=sys.stderr)
            return 2
    args.out.mkdir(parents=True, exist_ok=True)
    plane_figure(args.plane, args.out)
    seam_figure(args.seam, args.out)
    if args.curved:
        curved_figures(args.curved, args.out)
    if args.spiral:
        curved_figures(args.spiral, args.out, "spiral")
    return 0


if __name__ == "__main__":
    sys.exit(main())
