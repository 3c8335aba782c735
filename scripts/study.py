"""Runs a study: every point of a study file, on all local cores or a Dask cluster.

    python3 scripts/study.py STUDY.yaml --out DIR [--workers N] [--scheduler ADDRESS]
        [--retry_failed] [--quiet]
    python3 scripts/study.py --summary DIR [--worst N]

Each point runs in DIR/runs/<point id>/ with the usual outputs (the recording only if the
study asks for it); DIR/results.csv and DIR/results.parquet get its row as it finishes;
DIR/figures/ the metrics the study names over its swept fields; DIR/study.json the
runner's own figures (parallel efficiency, overhead per point, memory). Running the same
command again runs only the points with no row; Ctrl-C stops it, keeping every finished
row. By default a Dask LocalCluster of one worker process per core; --scheduler
tcp://host:8786 uses an existing cluster (docs/studies.md: on Slurm with dask-jobqueue).

A bad study file is one line naming the field, exit 2, before anything runs. Exit 0 when
every point completed (and passed, if the study has criteria), 1 otherwise, 130 if
stopped.
"""

import argparse
import sys
from pathlib import Path

from tjhic_drake.errors import ConfigurationError
from tjhic_drake.run.cli import OneLineErrors, docstring_summary, nonempty_path, run_main
from tjhic_drake.studies.summary import check_doc


def make_parser() -> argparse.ArgumentParser:
    parser = OneLineErrors(description=docstring_summary(__doc__))
    parser.add_argument("study_file", type=Path, nargs="?", help="the study's YAML file")
    parser.add_argument("--out", type=nonempty_path, help="the study's folder")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace another study's results in --out (never files a "
                             "study does not write)")
    parser.add_argument("--workers", type=int, default=None,
                        help="local worker processes (default: one per core)")
    parser.add_argument("--scheduler", default=None,
                        help="address of an existing Dask scheduler, e.g. tcp://host:8786")
    parser.add_argument("--retry_failed", action="store_true",
                        help="run again the points whose row is 'failed'")
    parser.add_argument("--summary", type=nonempty_path, default=None, metavar="DIR",
                        help="print the table's counts and worst points, run nothing")
    parser.add_argument("--worst", type=int, default=3,
                        help="with --summary: how many worst points per metric")
    parser.add_argument("--doc", type=nonempty_path, default=None, metavar="FILE",
                        help="after the run, write the table between the markers "
                             "<!-- STUDY: begin --> and <!-- STUDY: end --> of this "
                             "Markdown file (STUDY: the study file's name without "
                             ".study.yaml) and copy the figures next to it")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--debug", action="store_true",
                        help="show Python tracebacks of errors")
    return parser


def write_doc(doc: Path, study, frame, figures) -> None:
    """--doc: the table and the figures (docs/studies/<study>/) into ``doc``."""
    import shutil

    from tjhic_drake.studies.summary import markdown_table, write_into_doc

    name = study.path.name.removesuffix(".study.yaml")
    folder = doc.parent / "studies" / name
    folder.mkdir(parents=True, exist_ok=True)
    lines = [markdown_table(frame, study.swept, study.metrics), ""]
    for figure in figures:
        shutil.copy(figure, folder / figure.name)
        lines += [f"![{figure.stem}](studies/{name}/{figure.name})", ""]
    write_into_doc(doc, name, "\n".join(lines).rstrip())
    print(f"wrote {doc}")


def main(args) -> int:
    from tjhic_drake.studies.summary import print_summary

    if args.summary is not None:
        return print_summary(args.summary, args.worst)
    if args.study_file is None or args.out is None:
        raise ConfigurationError("study_file", "study_file and --out: give both (or "
                                 "--summary DIR)")
    if args.workers is not None:
        _check_workers(args.workers)
    from distributed import Client

    from tjhic_drake.studies.runner import (
        claim_study_dir,
        make_local_cluster,
        pending_points,
        run_study,
    )
    from tjhic_drake.studies.study_config import load_study

    study = load_study(args.study_file)           # every point checked before any runs
    if args.doc is not None:                      # and the --doc file, before any runs
        check_doc(args.doc, study.path.name.removesuffix(".study.yaml"))
    print(f"{args.study_file}: {len(study.points)} points; writing to {args.out}/",
          flush=True)
    with claim_study_dir(study, Path(args.out), args.overwrite):   # one writer, this study
        cluster = client = None
        try:
            # A finished study starts no workers: its re-run only reports (and redraws).
            if pending_points(study, Path(args.out), args.retry_failed):
                if args.scheduler:
                    client = _connect(Client, args.scheduler)
                    _warn_if_retrying(client, args.scheduler)
                else:
                    cluster = make_local_cluster(args.workers)
                    client = Client(cluster)
            outcome = run_study(study, args.out, client, progress=not args.quiet,
                                retry_failed=args.retry_failed,
                                warm_workers=bool(args.scheduler))
        finally:
            if cluster is not None:
                client.close()
                cluster.close()
        return _report(args, study, outcome)


#: a local worker's memory, about (the package, pydrake and a run)
WORKER_MB = 300
#: s to wait for a scheduler to answer, whatever it is
CONNECT_TIMEOUT = 30.0


def _check_workers(workers: int) -> None:
    """--workers within 1 and the smaller of the CPU count and the memory available for
    WORKER_MB each (1000 were accepted, at 300 MB each)."""
    import os

    import psutil

    cpus = os.cpu_count() or 1
    memory = int(psutil.virtual_memory().available / (WORKER_MB * 1e6))
    most = max(1, min(cpus, memory))
    if not 1 <= workers <= most:
        raise ConfigurationError("--workers", (
            f"--workers = {workers}: must be from 1 to {most} on this machine ({cpus} CPUs, "
            f"memory for {memory} workers of about {WORKER_MB} MB)"))


def _connect(client_type, address: str):
    """A Dask client on ``address``, or one line within CONNECT_TIMEOUT s: a listener
    that is not a Dask scheduler can hold the handshake past the client's own timeout
    (the attempt is left to a daemon thread, which does not hold the exit)."""
    import threading

    result = {}

    def attempt():
        try:
            result["client"] = client_type(address, timeout="20s")
        except Exception as e:  # noqa: BLE001 -- reported below, in one line
            result["error"] = e

    thread = threading.Thread(target=attempt, daemon=True)
    thread.start()
    thread.join(CONNECT_TIMEOUT)
    if "client" in result:
        return result["client"]
    if "error" in result:
        raise ConfigurationError("--scheduler", (
            f"--scheduler = {address}: cannot connect ({type(result['error']).__name__}: "
            f"{result['error']})")) from None
    raise ConfigurationError("--scheduler", (
        f"--scheduler = {address}: no Dask scheduler answered within "
        f"{CONNECT_TIMEOUT:g} s; is it one, and is it running?"))


def _warn_if_retrying(client, address: str) -> None:
    """One warning line when the scheduler at ``address`` runs again a point whose worker
    died (its allowed-failures is not 0): such a point would run up to that many more
    times, on other workers, before its row says failed."""
    from tjhic_drake.studies.runner import scheduler_retries

    retries = scheduler_retries(client)
    if retries:
        print(f"warning: --scheduler = {address}: the scheduler runs a point whose worker "
              f"died again, up to {retries} times (distributed.scheduler.allowed-failures "
              f"= {retries}); start it with allowed-failures 0 (scripts/slurm_cluster.py "
              "does) so that such a point is a failed row at once", file=sys.stderr,
              flush=True)


def _report(args, study, outcome) -> int:
    """The figures, the run's figures of merit, the --doc table and the summary; a
    study that stopped itself on a fault (its table could not be written) says why in
    one line and exits 1, its finished rows kept."""
    from tjhic_drake.studies.figures import draw_study_figures
    from tjhic_drake.studies.results_table import ResultsTable
    from tjhic_drake.studies.summary import print_summary

    if outcome.fault:
        print(f"error: {outcome.fault}", file=sys.stderr)
        return 1

    table = ResultsTable(args.out)
    figures = draw_study_figures(table.frame(), study.swept, study.metrics, args.out)
    stats = outcome.stats
    print(f"ran {outcome.ran}, skipped {outcome.skipped} already finished"
          + (", stopped before the end (run the same command to resume)"
             if outcome.stopped else ""))
    if outcome.ran and stats.get("parallel_efficiency") is not None:
        print(f"study wall {stats['study_wall_s']:.1f} s for {stats['sum_point_wall_s']:.1f} s "
              f"of points on {stats['workers']} workers: parallel efficiency "
              f"{stats['parallel_efficiency']:.2f}; overhead per point (median) "
              f"{stats['overhead_per_point_median_s']:.3f} s")
    if figures:
        print(f"figures: {', '.join(str(f) for f in figures)}")
    if args.doc is not None:
        write_doc(args.doc, study, table.frame(), figures)
    code = print_summary(args.out, worst=0)
    return 130 if outcome.stopped else code


if __name__ == "__main__":
    run_main(main, make_parser())
