"""Measures the study runner against its targets, with the runner's own figures
(DIR/study.json), on a LocalCluster:

* parallel efficiency: (sum of the points' wall times) / (the study's wall time) for
  16 points of 5 s on 2 workers (target >= 1.7);
* scheduling and collection per point, median (target <= 0.3 s);
* the runner's memory over 200 short points: RSS at the end less RSS after the first 10
  (target <= 200 MB).

    python3 scripts/benchmark_study.py [--workers 2] [--points 16] [--short 200]
        [--scheduler ADDRESS] [--json FILE] [--out DIR]

With --scheduler (e.g. scripts/slurm_cluster.py's, on a single-node Slurm started by
tests/single_node_slurm.py), on that cluster's workers, warmed as they join
(runner._WarmWorkers), and it also reports the first point against the later ones
(targets on Slurm: overhead median <= 0.1 s, the first point <= 2 x a later one,
parallel efficiency >= 1.8 on 2 workers).

The points are the robustness campaign's window (the pad 5 cm above the table, touch
down, press), its first 5 s; the short ones 0.1 s each (building the run dominates
them).
"""

import argparse
import json
import resource
import sys
import tempfile
import time
from pathlib import Path

from distributed import Client

from tjhic_drake.studies.runner import make_local_cluster, run_study
from tjhic_drake.studies.study_config import load_study, study_base

ROOT = Path(__file__).resolve().parent.parent
# The robustness campaign's window: the pad 5 cm above the table, touch down, press.
WINDOW = study_base(ROOT / "scripts" / "studies" / "robustness.study.yaml")


def study_text(duration: float, points: int) -> str:
    """``points`` points: desired forces evenly from -5 to -40 N."""
    forces = [round(-5.0 - 35.0 * i / max(points - 1, 1), 6) for i in range(points)]
    base = {**WINDOW, "overrides": {**WINDOW["overrides"], "simulation_duration": duration}}
    return json.dumps({"base": base, "grid": {"desired_force": forces}})


def run(text: str, folder: Path, client, warm_workers: bool = False) -> dict:
    path = folder / "study.yaml"
    path.write_text(text)
    study = load_study(path)
    cpu = time.process_time()
    outcome = run_study(study, folder / "out", client, progress=False,
                        warm_workers=warm_workers)
    stats = dict(outcome.stats)
    stats["runner_cpu_s"] = time.process_time() - cpu
    return stats


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--points", type=int, default=16)
    parser.add_argument("--short", type=int, default=200,
                        help="short points for the memory figure (0: none)")
    parser.add_argument("--scheduler", default=None,
                        help="an existing scheduler (e.g. scripts/slurm_cluster.py's) "
                             "instead of a LocalCluster; its workers warm as they join")
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    folder = args.out or Path(tempfile.mkdtemp(prefix="benchmark_study_"))
    start = time.perf_counter()
    cluster = None if args.scheduler else make_local_cluster(args.workers)
    with Client(args.scheduler or cluster) as client:
        remote = bool(args.scheduler)
        if remote:
            client.wait_for_workers(args.workers, timeout=600)
        cluster_up = time.perf_counter() - start
        (folder / "long").mkdir(parents=True, exist_ok=True)
        (folder / "short").mkdir(parents=True, exist_ok=True)
        long = run(study_text(5.0, args.points), folder / "long", client, remote)
        short = run(study_text(0.1, args.short), folder / "short", client, remote) \
            if args.short else None
    if cluster is not None:
        cluster.close()
    figures = {
        "scheduler": args.scheduler or "LocalCluster",
        "workers": long["workers"], "cluster_start_s": cluster_up,
        "points": args.points, "point_duration_sim_s": 5.0,
        "study_wall_s": long["study_wall_s"], "sum_point_wall_s": long["sum_point_wall_s"],
        "parallel_efficiency": long["parallel_efficiency"],
        "overhead_per_point_median_s": long["overhead_per_point_median_s"],
        "first_point_overhead_s": long["first_point_overhead_s"],
        "first_point_total_s": long["first_point_total_s"],
        "later_point_total_median_s": long["later_point_total_median_s"],
        "first_to_later": long["first_point_total_s"] / long["later_point_total_median_s"]
        if long["later_point_total_median_s"] else float("nan"),
        "runner_cpu_s": long["runner_cpu_s"],
    }
    if short:
        figures.update({
            "short_points": args.short,
            "short_study_wall_s": short["study_wall_s"],
            "short_overhead_per_point_median_s": short["overhead_per_point_median_s"],
            "runner_rss_after_10_points_MB": short["runner_rss_after_10_points_MB"],
            "runner_rss_end_MB": short["runner_rss_end_MB"],
            "runner_rss_growth_MB": short["runner_rss_end_MB"]
            - short["runner_rss_after_10_points_MB"],
            "runner_peak_rss_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3,
        })
    print(json.dumps(figures, indent=2))
    print(f"{figures['scheduler']}: parallel efficiency {figures['parallel_efficiency']:.2f} "
          f"on {figures['workers']} workers (target >= 1.7 local, 1.8 on Slurm); overhead "
          f"per point {figures['overhead_per_point_median_s']:.3f} s median (target <= 0.3 "
          f"local, 0.1 on Slurm); the first point {figures['first_point_total_s']:.2f} s "
          f"from submission to row, {figures['first_to_later']:.2f} x a later one (target "
          "<= 2)" + (f"; runner memory +{figures['runner_rss_growth_MB']:.1f} MB over "
                     f"{args.short} points after the first 10 (target <= 200)"
                     if short else ""))
    if args.json:
        args.json.write_text(json.dumps(figures, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
