"""Starts the study runner's workers as Slurm batch jobs and keeps their Dask scheduler
running: dask-jobqueue's SLURMCluster, one single-threaded worker per core, the
scheduler told not to retry a point that killed its worker (allowed-failures 0).

    python3 scripts/slurm_cluster.py --partition PART [--account ACCOUNT] [--jobs 2]
        [--cores_per_job 1] [--walltime 01:00:00] [--memory 2GB]
        [--prologue "source ~/tjhic-drake/.venv/bin/activate"] [--python PYTHON]
        [--log_directory DIR] [--host ADDR] [--port 8786]

It prints the scheduler's address (``scheduler: tcp://host:port``), then the workers as
they join; give that address to ``scripts/study.py STUDY.yaml --out DIR --scheduler
ADDRESS``. Ctrl-C (or SIGTERM) cancels the jobs and stops the scheduler. Run it on a
machine that submits jobs (a login node), with ``--out`` of the study on a file system
the compute nodes share (docs/studies.md, "On Slurm"). Wrong options are one line,
exit 2.
"""

import time

from tjhic_drake.run.cli import OneLineErrors, docstring_summary, run_main
from tjhic_drake.run.simulate import StopSignals
from tjhic_drake.studies.slurm import SlurmOptions, make_slurm_cluster


def make_parser():
    parser = OneLineErrors(description=docstring_summary(__doc__))
    parser.add_argument("--partition", required=True, help="the Slurm partition (queue)")
    parser.add_argument("--account", default="", help="the Slurm account, if any")
    parser.add_argument("--jobs", type=int, default=2, help="batch jobs to start")
    parser.add_argument("--cores_per_job", type=int, default=1,
                        help="cores per job: that many single-threaded workers each")
    parser.add_argument("--walltime", default="01:00:00", help="each job's walltime")
    parser.add_argument("--memory", default="2GB", help="memory per job, e.g. 4GB")
    parser.add_argument("--prologue", action="append", default=[],
                        help="a line the job script runs first (repeatable)")
    parser.add_argument("--python", default="",
                        help="the workers' Python (default: this one, on a shared path)")
    parser.add_argument("--log_directory", default="",
                        help="where the jobs' output goes (default: Slurm's slurm-<id>.out "
                             "here)")
    parser.add_argument("--host", default="",
                        help="the scheduler's address, as the compute nodes reach it")
    parser.add_argument("--port", type=int, default=8786, help="the scheduler's port")
    parser.add_argument("--debug", action="store_true",
                        help="show Python tracebacks of errors")
    return parser


def main(args) -> int:
    options = SlurmOptions(args.partition, args.account, args.cores_per_job, args.jobs,
                           args.walltime, args.memory, tuple(args.prologue), args.host,
                           args.port, args.python, args.log_directory)
    with StopSignals() as stop:
        cluster = make_slurm_cluster(options)
        try:
            print(f"scheduler: {cluster.scheduler_address}", flush=True)
            print(f"{options.jobs} jobs of {options.cores_per_job} workers submitted to "
                  f"{options.partition}; Ctrl-C cancels them", flush=True)
            workers = 0
            while not stop.received:
                joined = len(cluster.scheduler_info.get("workers", {}))
                if joined != workers:
                    workers = joined
                    print(f"workers: {workers}", flush=True)
                time.sleep(1.0)
        finally:
            cluster.close()
    print("slurm_cluster: jobs cancelled, scheduler stopped", flush=True)
    return 0


if __name__ == "__main__":
    run_main(main, make_parser())
