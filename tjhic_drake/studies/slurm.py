"""The study runner's workers as Slurm batch jobs (scripts/slurm_cluster.py;
docs/studies.md, "On Slurm"): dask-jobqueue's ``SLURMCluster`` with this project's
settings, its scheduler in the calling process.

* **One worker per core, one thread each** (``processes = cores``): a point is one
  single-threaded simulation, as on the LocalCluster.
* **No retry of a point that killed its worker**: the scheduler is started with
  ``distributed.scheduler.allowed-failures: 0`` (as make_local_cluster's), so a point
  that crashes its worker, or whose job is cancelled (``scancel``) or ends at its
  walltime, is a ``failed`` row at once, and runs again on a resume with
  ``--retry_failed``. scripts/study.py warns about a remote ``--scheduler`` started
  otherwise (runner.scheduler_retries).
* **Warm workers**: on a ``--scheduler``, the runner warms each worker as it joins (its
  study's first point, briefly) before giving it points (runner._WarmWorkers), so a
  job's first point does not pay its worker's start-up.
* **Slurm's own check first** (``sbatch --test-only``) of the job script, before any
  job is submitted.

The options (SlurmOptions) are the recipe's: partition, account, cores per job, jobs,
walltime, memory per job, the job script's prologue lines (activating the venv on the
compute nodes, say), the workers' Python, the jobs' log folder, the scheduler's host
and port.
"""

import dataclasses as dc
import re
import shutil
import sys
import typing

from tjhic_drake.errors import ConfigurationError

#: Slurm's walltime forms this accepts: [D-]HH:MM:SS, or MM:SS, or minutes
_WALLTIME = re.compile(r"^(\d+-)?\d{1,3}:\d{2}:\d{2}$|^\d{1,4}:\d{2}$|^\d+$")
#: a memory amount as dask-jobqueue reads it: a number and a unit
_MEMORY = re.compile(r"^\d+(\.\d+)?\s*(B|kB|KB|KiB|MB|MiB|GB|GiB|TB|TiB)$")


@dc.dataclass
class SlurmOptions:
    """What scripts/slurm_cluster.py asks Slurm for (module docstring)."""

    partition: str
    account: str = ""
    cores_per_job: int = 1
    jobs: int = 2
    walltime: str = "01:00:00"
    memory: str = "2GB"
    prologue: typing.Sequence[str] = ()
    host: str = ""              # the scheduler's address; "" = the first interface's
    port: int = 8786            # 0 = any free port
    python: str = ""            # the workers' Python; "" = this one (a shared path)
    log_directory: str = ""     # the jobs' output files; "" = Slurm's (slurm-<id>.out
                                # in the folder this is started from)

    def validate(self) -> None:
        """One ConfigurationError naming the first option that is wrong."""
        if not self.partition.strip():
            raise ConfigurationError("--partition", "--partition: is empty; give the Slurm "
                                     "partition to submit the workers to (sinfo lists them)")
        for name, value, least in (("--cores_per_job", self.cores_per_job, 1),
                                   ("--jobs", self.jobs, 1), ("--port", self.port, 0)):
            if value < least:
                raise ConfigurationError(name, f"{name} = {value}: must be at least {least}")
        if self.port > 65535:
            raise ConfigurationError("--port", f"--port = {self.port}: must be at most 65535")
        if not _WALLTIME.match(self.walltime):
            raise ConfigurationError("--walltime", (
                f"--walltime = {self.walltime!r}: is not a Slurm time; give HH:MM:SS "
                "(e.g. 02:00:00), D-HH:MM:SS or minutes"))
        if not _MEMORY.match(self.memory):
            raise ConfigurationError("--memory", (
                f"--memory = {self.memory!r}: is not an amount of memory; give a number "
                "and a unit, e.g. 4GB (per job)"))


def make_slurm_cluster(options: SlurmOptions):
    """The SLURMCluster of the module docstring, scaled to ``options.jobs`` jobs (their
    workers join as Slurm starts them). ConfigurationError if dask-jobqueue or Slurm's
    sbatch is missing, or an option is wrong."""
    options.validate()
    try:
        from dask_jobqueue import SLURMCluster
    except ImportError:
        raise ConfigurationError("dask-jobqueue", (
            "dask-jobqueue is not installed: pip install -e \".[slurm]\" (in this "
            "checkout) installs it")) from None
    if not shutil.which("sbatch"):
        raise ConfigurationError("sbatch", (
            "sbatch: Slurm's client is not on PATH here; run this on a machine that "
            "submits jobs to the cluster (a login node)"))
    import dask

    dask.config.set({"distributed.scheduler.allowed-failures": 0})
    # the dashboard on any free port: a second cluster (or anything on 8787) warned
    scheduler_options = {"port": options.port, "dashboard_address": ":0"}
    if options.host:
        scheduler_options["host"] = options.host
    cluster = SLURMCluster(
        queue=options.partition, account=options.account or None,
        cores=options.cores_per_job, processes=options.cores_per_job,
        memory=options.memory, walltime=options.walltime,
        job_script_prologue=list(options.prologue), python=options.python or sys.executable,
        scheduler_options=scheduler_options, log_directory=options.log_directory or None)
    _check_submission(cluster)
    cluster.scale(jobs=options.jobs)
    return cluster


def _check_submission(cluster) -> None:
    """Slurm's own check of the job script (``sbatch --test-only``): a partition, account,
    memory or walltime the cluster cannot give is one line now, not a traceback per job
    from dask-jobqueue and a study waiting for workers that never come."""
    import subprocess
    import tempfile

    with tempfile.NamedTemporaryFile("w", suffix=".sh") as script:
        script.write(cluster.job_script())
        script.flush()
        result = subprocess.run(["sbatch", "--test-only", script.name],
                                capture_output=True, text=True, timeout=60)
    if result.returncode:
        cluster.close()
        said = " ".join(line.removeprefix("sbatch: error: ").strip()
                        for line in result.stderr.splitlines() if line.strip())
        raise ConfigurationError("--partition", (
            f"Slurm refuses the workers' job (sbatch --test-only): {said}; check "
            "--partition, --account, --memory, --cores_per_job and --walltime against "
            "what sinfo shows"))
