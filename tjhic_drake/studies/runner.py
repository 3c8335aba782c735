"""Runs a study's points on a Dask cluster: each point in ``DIR/runs/<point id>/``, its
row in the results table as soon as it finishes.

* **The cluster.** By default a Dask ``LocalCluster`` of one single-threaded worker
  process per core (nothing to start by hand); given a scheduler's address
  (``tcp://host:8786``), the workers of an existing cluster, a dask-jobqueue one on
  Slurm included (docs/studies.md). The scheduler of a LocalCluster is told not to
  retry a point whose worker died (``distributed.scheduler.allowed-failures: 0``), so
  a point that crashes its worker, or exhausts its memory, is a ``failed`` row at once;
  scripts/slurm_cluster.py sets the same on the scheduler it starts, and
  scripts/study.py warns about an external scheduler that lacks it (scheduler_retries).
* **Warm workers.** On a cluster whose workers come and go (``warm_workers``: Slurm
  jobs, any ``--scheduler``), the runner waits for a first worker, and each worker, when
  it joins, first runs the study's first point briefly (warm_up) and only then takes
  points (_WarmWorkers). On a LocalCluster the workers import the package before the
  clock starts.
* **What crosses.** A worker receives the point's id, its resolved scenario as YAML text,
  its folder and its time limit (tjhic_drake.studies.run_point); it returns a row.
* **Resuming.** A point whose id already has a row in the table is not run again.
* **The time limit.** A point's ``time_limit`` is first a soft one: its run stops at
  its next check and writes its outputs (run_point.TimeLimit). A point that is still
  running HARD_STOP_GRACE_S (or a quarter of its limit, if longer) later, because it is
  stuck where no check comes (building a model, inside a step, in C code holding
  Python's lock), has its worker process stopped (restarted by its nanny) and a
  ``failed`` row saying so. Its clock starts when the scheduler reports it running.
* **Stopping.** Ctrl-C (or SIGTERM) stops the study: no new point starts, those running
  are cancelled (their rows are not written, so they run again on resume) and the table
  keeps every finished row.
* **Flow.** At most one point per worker thread is in flight, so a point starts as soon
  as a worker is free and the runner holds O(workers) futures, not O(points).

Figures it measures about itself, in ``DIR/study.json``: its wall time (from the first
point's submission, after the workers are up and have imported the package), the sum of
the points' wall times, the parallel efficiency (their ratio: at best the number of
workers), the
scheduling and collection time per point (the time from submitting a point to holding
its row, less the point's own wall time; median), and the runner's memory (RSS) after
10 points and at the end.
"""

import dataclasses as dc
import logging
import json
import os
import statistics
import time
import typing
import uuid
from pathlib import Path

import dask
from distributed import Client, LocalCluster, as_completed
from distributed import wait as distributed_wait
from distributed.client import FutureCancelledError
from tqdm import tqdm

from tjhic_drake.atomic_files import write_atomically
from tjhic_drake.run.simulate import StopSignals
# the study a folder holds: its identity (study_identity) and its file, whose presence
# also keeps a run's --out out of a study's folder
from tjhic_drake.run.output_folder import FIGURES_DIR, STUDY_IDENTITY
from tjhic_drake.studies.results_table import (
    RESULTS_CSV,
    RESULTS_PARQUET,
    ResultsTable,
    ResultsTableError,
)
from tjhic_drake.studies.run_point import run_point
from tjhic_drake.studies.study_config import Study, passes

RUNS_DIR = "runs"
#: s past a point's time_limit after which its worker is stopped (at least; a quarter of
#: the limit when that is longer): the soft stop's outputs get this long to be written
HARD_STOP_GRACE_S = 10.0
#: s between the runner's looks at what each worker is running
_RUNNING_POLL_S = 1.0
STUDY_STATS = "study.json"
#: what a study writes at the top of its folder (all of it its own)
STUDY_OUTPUTS = ("study.yaml", STUDY_STATS, STUDY_IDENTITY, RESULTS_CSV, RESULTS_PARQUET,
                 RUNS_DIR, FIGURES_DIR)


def study_identity(study: Study) -> str:
    """The SHA-256 of the study's points (their ids, each the hash of its resolved
    scenario, so of the base and the axes), in order: two studies with the same points
    are the same study, whatever their files' comments."""
    import hashlib

    return hashlib.sha256("\n".join(p.id for p in study.points).encode()).hexdigest()


def claim_study_dir(study: Study, out_dir: Path, overwrite: bool = False):
    """The study's folder, claimed for this process (output_folder.claim_output_dir: one
    writer per folder) and checked to be this study's: a new or empty folder, or one
    whose STUDY_IDENTITY is this study's (a resume). A folder holding files the study did
    not write, or another study's results, is refused (ConfigurationError on --out)
    unless ``overwrite``, which removes the other study's files first (never a file a
    study does not write). Returns the claim (a context manager; keep it to the end)."""
    import shutil

    from tjhic_drake.errors import ConfigurationError
    from tjhic_drake.run.output_folder import claim_output_dir, enclosing_output

    out_dir = Path(out_dir)
    inside = enclosing_output(out_dir)
    if inside is not None:       # inside another study's runs/, or a run's folder: its
        raise ConfigurationError("--out", (                  # --overwrite would remove it
            f"--out = '{out_dir}': is inside {inside[1]}: a study there would mix with "
            "it, or be removed with it; give a folder of its own, e.g. --out out/my_study"))
    claim = claim_output_dir(out_dir)
    identity = study_identity(study)
    present = sorted(p.name for p in out_dir.iterdir())
    foreign = [name for name in present if name not in STUDY_OUTPUTS]
    marker = out_dir / STUDY_IDENTITY
    try:
        recorded = _recorded_identity(marker, overwrite)
        if foreign:
            raise ConfigurationError("--out", (
                f"--out = '{out_dir}': holds files a study did not write "
                f"({', '.join(foreign[:3])}{', ...' if len(foreign) > 3 else ''}); give a "
                "new or empty folder"))
        if present and recorded != identity:
            if not overwrite:
                what = (f"another study's results (its identity {recorded[:12]}, this "
                        f"one's {identity[:12]})" if recorded else
                        "a study's files but no study identity")
                raise ConfigurationError("--out", (
                    f"--out = '{out_dir}': holds {what}; give another --out, or "
                    "--overwrite to replace them"))
            _require_only_points(out_dir / RUNS_DIR)
            for name in present:                     # every one a study's own
                target = out_dir / name
                shutil.rmtree(target) if target.is_dir() else target.unlink()
    except BaseException:
        claim.release()
        raise
    if recorded != identity:
        write_atomically(marker, lambda f: f.write_text(json.dumps(
            {"identity": identity, "points": len(study.points)}) + "\n"))
    return claim


def _require_only_points(runs: Path) -> None:
    """Before --overwrite removes ``runs``: ConfigurationError (--out) when it holds
    anything but a study's point folders (a file, a study of its own, a folder another
    process is writing in), which removing it would destroy."""
    from tjhic_drake.errors import ConfigurationError
    from tjhic_drake.run.output_folder import study_mark, writer_of

    if not runs.is_dir():
        return
    for entry in sorted(runs.iterdir()):
        what = None
        if not entry.is_dir() or entry.is_symlink():
            what = "is not a point's folder"
        elif study_mark(entry):
            what = "is a study's folder of its own"
        elif (holder := writer_of(entry)) is not None:
            what = f"is being written by another process (PID {holder})"
        if what:
            raise ConfigurationError("--out", (
                f"--out = '{runs.parent}': its {RUNS_DIR}/{entry.name} {what}; --overwrite "
                "removes only a study's own points: move it, or give another --out"))


def _recorded_identity(marker: Path, overwrite: bool) -> "str | None":
    """The identity a study folder records (None: no file). A file that is not the
    runner's JSON ({"identity": "<sha256>", ...}) was damaged: ResultsTableError (exit 1)
    naming it, unless ``overwrite`` (the folder is then another study's, replaced)."""
    if not marker.exists():
        return None
    try:
        recorded = json.loads(marker.read_text()).get("identity")
        if isinstance(recorded, str):
            return recorded
    except (ValueError, AttributeError, OSError, UnicodeDecodeError):
        pass
    if overwrite:
        return ""
    raise ResultsTableError(
        f"{marker}: is not a study's identity (JSON with an \"identity\" string): it was "
        "damaged or edited; restore it, or give --overwrite to replace the folder's study")


@dc.dataclass
class StudyOutcome:
    """What a call of run_study did."""

    ran: int                # points run now
    skipped: int            # points that already had a row
    stopped: bool           # stopped by a signal (or a fault) before the end
    stats: dict             # the figures of the module docstring
    fault: str = ""         # why the study stopped itself (its table could not be written)


def make_local_cluster(workers: "int | None" = None) -> LocalCluster:
    """A LocalCluster of ``workers`` single-threaded processes (default: one per core)
    whose scheduler does not retry a point that killed its worker. Its processes log
    only critical errors: a point's own errors are in its row, and a worker's heartbeat
    that races the cluster's shutdown is not one."""
    dask.config.set({"distributed.scheduler.allowed-failures": 0})
    return LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                        processes=True, dashboard_address=":0",
                        silence_logs=logging.CRITICAL)


#: simulated s of a study's first point that each worker runs when it joins (_WarmWorkers)
WARM_UP_S = 0.01
#: s the runner waits for a first worker (a Slurm job may queue this long)
WAIT_FOR_WORKERS_S = 600.0


def warm_up(scenario_yaml: str = "") -> int:
    """What a worker runs before its first point: imports the package
    (pydrake and the compiled kernels), then, given a study's first point, runs it for
    WARM_UP_S of simulated time into a temporary folder, removed after: numba's kernels
    loaded from its cache, the first model parse and the first figures are then paid
    here, not inside a point. A scenario that does not run is left to its point to
    report. The worker's process id."""
    import contextlib
    import io
    import shutil
    import tempfile

    from tjhic_drake.run.execute import execute_run
    from tjhic_drake.run.scenario import apply_overrides, load_scenario

    if scenario_yaml:
        folder = Path(tempfile.mkdtemp(prefix="tjhic_warm_up_"))
        try:
            with contextlib.redirect_stderr(io.StringIO()):
                scenario = apply_overrides(load_scenario(scenario_text=scenario_yaml),
                                           f"{{simulation_duration: {WARM_UP_S}}}")
                execute_run(scenario, folder, progress=False, stream=io.StringIO())
        except Exception:  # noqa: BLE001 -- its point will say what is wrong
            pass
        finally:
            shutil.rmtree(folder, ignore_errors=True)
    return os.getpid()


class _WarmWorkers:
    """The workers a study may give points to, on a cluster whose workers come and go
    (Slurm jobs start when Slurm starts them, end at their walltime or on scancel): each
    worker that joins first runs :func:`warm_up` as a task pinned to it, and takes points
    only once that is done, so that no point waits behind a worker's start-up."""

    def __init__(self, client: Client, scenario_yaml: str):
        self._client, self._yaml = client, scenario_yaml
        self.warm: dict = {}                    # address -> threads
        self._warming: dict = {}                # address -> its warm-up's future

    def refresh(self) -> int:
        """Starts the warm-up of each worker that joined, admits those whose warm-up is
        done, forgets those that left; the threads of the admitted workers."""
        threads = self._client.nthreads()
        for address in list(self.warm):
            if address not in threads:
                del self.warm[address]
        for address, future in list(self._warming.items()):
            if address not in threads:
                future.cancel()
                del self._warming[address]
            elif future.done():
                self.warm[address] = threads[address]
                future.release()
                del self._warming[address]
        for address in threads:
            if address not in self.warm and address not in self._warming:
                self._warming[address] = self._client.submit(
                    warm_up, self._yaml, workers=[address], allow_other_workers=False,
                    pure=False, key=f"warm-up-{uuid.uuid4().hex[:12]}")
        return sum(self.warm.values())

    def wait(self) -> int:
        """refresh(), after waiting for the warm-ups under way (the study's start)."""
        self.refresh()
        distributed_wait(list(self._warming.values()))
        return self.refresh()


def scheduler_retries(client: Client) -> int:
    """The scheduler's ``allowed-failures``: how many times it runs again a task whose
    worker died (0 wanted: the point is then a failed row at once)."""
    return int(client.run_on_scheduler(
        lambda dask_scheduler: dask_scheduler.allowed_failures))


def wait_for_workers(client: Client, stream=None, timeout: float = WAIT_FOR_WORKERS_S):
    """Returns once the cluster has a worker; says that it waits if none is there yet;
    ConfigurationError (the scheduler) if none joins within ``timeout`` s."""
    import sys

    from tjhic_drake.errors import ConfigurationError

    if client.nthreads():
        return
    print(f"waiting for a worker to join the scheduler (up to {timeout:g} s) ...",
          file=stream or sys.stdout, flush=True)
    try:
        client.wait_for_workers(1, timeout=timeout)
    except TimeoutError:
        raise ConfigurationError("--scheduler", (
            f"--scheduler: no worker joined {client.scheduler.address} within "
            f"{timeout:g} s; are its workers (or Slurm jobs: squeue) running?")) from None


def pending_points(study: Study, out_dir: Path, retry_failed: bool = False,
                   table: "ResultsTable | None" = None) -> list:
    """The points of ``study`` with no row in ``out_dir``'s table yet (and, with
    ``retry_failed``, those whose row is ``failed``); ``table``: that table, if read
    already."""
    table = table if table is not None else ResultsTable(Path(out_dir))
    done = table.finished_ids if not retry_failed else {
        r["id"] for r in table.rows if r["status"] != "failed"}
    return [p for p in study.points if p.id not in done]


def run_study(study: Study, out_dir: Path, client: "Client | None",
              progress: bool = True, retry_failed: bool = False,
              on_submit: typing.Callable[[str, object], None] = None,
              warm_workers: bool = False) -> StudyOutcome:
    """Runs every point of ``study`` that has no row yet (module docstring).

    ``warm_workers`` (for a cluster whose workers come and go, such as Slurm jobs: the
    runner's ``--scheduler``): each worker, when it joins, first runs the study's first
    point for WARM_UP_S into a temporary folder, and takes points only after
    (_WarmWorkers); otherwise the workers there at the start import the package.

    ``retry_failed`` runs again the points whose row is ``failed``. ``on_submit(id,
    future)`` is called as each point is submitted (the tests use it to find a point's
    worker). ``client`` may be None when no point is pending (pending_points)."""
    out_dir = Path(out_dir)
    (out_dir / RUNS_DIR).mkdir(parents=True, exist_ok=True)
    write_atomically(out_dir / "study.yaml", lambda f: f.write_text(study.text))
    table = ResultsTable(out_dir)
    foreign = sorted(table.finished_ids - {p.id for p in study.points})
    if foreign:              # the folder is this study's (claim_study_dir): rows edited in
        raise ResultsTableError(
            f"{out_dir / RESULTS_CSV}: holds {len(foreign)} rows of points this study does "
            f"not have (ids {', '.join(foreign[:3])}{', ...' if len(foreign) > 3 else ''}):"
            " it was edited or mixed; restore it, or delete both results files to run "
            "the study's points again")
    table.repair()
    todo = pending_points(study, out_dir, retry_failed, table)
    if not todo:           # nothing to run: no worker is asked, the stats stay the run's
        stats_file = out_dir / STUDY_STATS
        stats = json.loads(stats_file.read_text()) if stats_file.exists() else {}
        return StudyOutcome(0, len(study.points), False, stats)
    wait_for_workers(client)
    if warm_workers:
        workers = _WarmWorkers(client, todo[0].scenario_yaml)
        slots = max(1, workers.wait())
    else:
        workers = None
        client.run(warm_up)
        slots = max(1, sum(client.nthreads().values()))
    import psutil
    me = psutil.Process()
    start = time.perf_counter()
    submitted, overheads, walls, totals, rss_after_10 = {}, [], [], [], None
    counts = {"done": 0, "failed": 0}
    bar = tqdm(total=len(study.points), initial=len(study.points) - len(todo),
               disable=not progress, unit="point", dynamic_ncols=True)
    pending = iter(todo)
    stopped, fault = False, ""
    hard_limit = hard_stop_after(study.time_limit)
    started: dict = {}                     # future key -> when first seen running
    last_poll = 0.0

    def submit_next(queue, point=None) -> bool:
        point = next(pending, None) if point is None else point
        if point is None:
            return False
        # a key of its own for each submission: the scheduler hands back a result it
        # still holds for a key, so the same point submitted again in one client session
        # (a retry, the same point of another study) got its old row, never running
        future = client.submit(run_point, point.id, point.scenario_yaml,
                               str(out_dir / RUNS_DIR / point.id), study.time_limit,
                               key=f"point-{point.id}-{uuid.uuid4().hex[:12]}", pure=False)
        submitted[future.key] = (point, time.perf_counter(), future)
        if on_submit is not None:
            on_submit(point.id, future)
        queue.add(future)
        return True

    with StopSignals() as stop:
        queue = as_completed([], with_results=False)
        for _ in range(slots):
            if not submit_next(queue):
                break
        while not queue.is_empty() and not fault:
            if stop.received:
                stopped = True
                break
            batch = queue.next_batch(block=False)
            if not batch:
                now = time.perf_counter()
                if now - last_poll >= _RUNNING_POLL_S:
                    last_poll = now
                    batch, bystanders = _overdue(client, submitted, started, hard_limit,
                                                 now)
                    for key in bystanders:   # on a restarted worker: not theirs to fail
                        point, _, _ = submitted.pop(key)
                        started.pop(key, None)
                        submit_next(queue, point)
                    if workers is not None:    # workers that joined, warm, or left
                        slots = max(1, workers.refresh())
                        while not stop.received and len(submitted) < slots \
                                and submit_next(queue):
                            pass
                if not batch:
                    time.sleep(0.05)
                    continue
            for future in batch:
                if future.key not in submitted:       # cancelled by a hard stop: its row
                    continue                          # is written already
                point, submitted_at, _ = submitted.pop(future.key)
                started.pop(future.key, None)
                row = future.row if isinstance(future, HardStop) else _collect(future, point)
                if not isinstance(future, HardStop):
                    # the scheduler forgets the row at once, even if someone else (an
                    # on_submit callback) holds the future: a result it still held was
                    # recomputed, so the point run again, on another worker whenever its
                    # worker was restarted (a hard stop)
                    future.release()
                if row is None:           # cancelled by a stop: runs again on resume
                    continue
                walls.append(row["wall_s"])
                if row["wall_s"] > 0:     # not a point whose worker died
                    totals.append(time.perf_counter() - submitted_at)
                    overheads.append(totals[-1] - row["wall_s"])
                row = {"id": point.id, "label": point.label, **point.fields, **row}
                ok, failed = passes(row, point.pass_if)   # (a criterion may name a field)
                row.update(passed=ok if point.pass_if else None, failed=failed)
                try:
                    table.add(row)
                except ResultsTableError as e:   # a full disk: stop, keep what is written
                    fault, stopped = str(e), True
                    break
                counts["failed" if row["status"] == "failed" else "done"] += 1
                if counts["done"] + counts["failed"] == 10:
                    rss_after_10 = me.memory_info().rss
                if not stop.received:
                    submit_next(queue)
                bar.update(1)
                bar.set_postfix(done=counts["done"], failed=counts["failed"],
                                running=len(submitted))
        if stopped:
            client.cancel([future for _, _, future in submitted.values()])
    bar.close()
    wall = time.perf_counter() - start
    ran = counts["done"] + counts["failed"]
    stats = {
        "points": len(study.points), "ran": ran,
        "skipped": len(study.points) - len(todo), "stopped": stopped,
        "workers": slots, "study_wall_s": wall,
        "sum_point_wall_s": sum(walls),
        "parallel_efficiency": sum(walls) / wall if walls and wall else None,
        "overhead_per_point_median_s": statistics.median(overheads) if overheads else None,
        # the first point collected against the others, from submission to its row
        "first_point_overhead_s": overheads[0] if overheads else None,
        "first_point_total_s": totals[0] if totals else None,
        "later_point_total_median_s": statistics.median(totals[1:]) if len(totals) > 1
        else None,
        "runner_rss_after_10_points_MB": rss_after_10 / 1e6 if rss_after_10 else None,
        "runner_rss_end_MB": me.memory_info().rss / 1e6,
    }
    if not fault:                 # (a full disk would refuse this file too)
        write_atomically(out_dir / STUDY_STATS,
                         lambda f: f.write_text(json.dumps(stats, indent=2) + "\n"))
    return StudyOutcome(ran, len(study.points) - len(todo), stopped, stats, fault)


def hard_stop_after(time_limit: float) -> float:
    """s of wall time after which a running point's worker is stopped (module docstring,
    "The time limit")."""
    return time_limit + max(HARD_STOP_GRACE_S, 0.25 * time_limit)


@dc.dataclass
class HardStop:
    """A point stopped by the runner: its future's key and its row (a stand-in for the
    future in the loop of run_study)."""

    key: str
    row: dict


def _overdue(client: Client, submitted: dict, started: dict, hard_limit: float,
             now: float) -> tuple:
    """(HardStops of the points running longer than ``hard_limit``, the keys of the
    other points that were on their workers). Each overdue point's future is cancelled
    and its worker restarted (through its nanny, which kills the process if it does not
    stop: a worker stuck in C code cannot answer); the other points the scheduler had
    given that worker are cancelled too, to be submitted again by the caller (with
    allowed-failures 0 the restart would fail them as if they had killed it).
    ``started`` (key -> when first seen running) is updated from the scheduler."""
    processing = client.processing()
    running = {key: worker for worker, keys in processing.items()
               for key in keys if key in submitted}
    for key in running:
        started.setdefault(key, now)
    stops, bystanders = [], []
    for key, worker in running.items():
        if now - started[key] < hard_limit or key in bystanders:
            continue
        point, _, future = submitted[key]
        client.cancel(future)
        others = [k for k in processing.get(worker, ()) if k in submitted and k != key]
        client.cancel([submitted[k][2] for k in others])
        bystanders += others
        outcome = client.restart_workers([worker], timeout=60, raise_for_error=False)
        how = ("its worker process was stopped and restarted" if outcome.get(worker) == "OK"
               else f"its worker could not be restarted ({outcome.get(worker, 'no nanny')}: "
               "stop it by hand)")
        stops.append(HardStop(key, {
            "id": point.id, "status": "failed", "wall_s": now - started[key], "cpu_s": None,
            "reason": f"time limit: the point still ran {now - started[key]:.0f} s after it "
                      f"started, past its hard limit of {hard_limit:g} s (time_limit plus "
                      f"the grace to write its outputs), stuck where the run's own check "
                      f"does not come (a build, or one long step); {how}",
            "files_not_written": "every output (the point never finished)"}))
    return stops, bystanders


def _collect(future, point) -> "dict | None":
    """The row of a finished future; a failed row when its worker died or it raised;
    None when it was cancelled."""
    try:
        return future.result()
    except FutureCancelledError:
        return None
    except Exception as e:  # noqa: BLE001 -- KilledWorker, a lost connection, ...
        name = type(e).__name__
        why = ("its worker process died while running it (a crash, or out of memory)"
               if name == "KilledWorker" else f"{name}: {e}")
        return {"id": point.id, "status": "failed", "reason": why, "wall_s": 0.0,
                "cpu_s": 0.0}
