"""A single-node Slurm cluster (and its munge) in a temporary folder, for the tests of
the studies on Slurm (tests/test_slurm.py) and for measuring them by hand
(docs/studies.md, "On Slurm").

Debian's ``slurmctld``, ``slurmd``, ``slurm-client`` and ``munge`` packages
(scripts/install_test_packages.sh installs them) run here as root, with everything under
one folder: a munge key and socket of its own, a ``slurm.conf`` of one node (this
machine, its CPUs) and one partition, and the daemons' state, spool, logs and pid files.
The daemons are told their config by path, the clients by ``SLURM_CONF``
(:attr:`SingleNodeSlurm.env`); nothing outside the folder is touched, and
:meth:`SingleNodeSlurm.stop` ends every process it started (and the jobs) and waits for
them.

    python3 tests/single_node_slurm.py [DIR]     # starts one, prints SLURM_CONF, waits

The configuration (from the issue that asked for this, tried here):
``ProctrackType=proctrack/linuxproc``, ``TaskPlugin=task/none``,
``SelectType=select/cons_tres`` with one core per CPU, ``SlurmUser=root``, no
accounting.
"""

import ctypes
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: the daemons and clients the cluster needs
PROGRAMS = ("munged", "slurmctld", "slurmd", "sinfo", "sbatch", "scancel", "squeue")
PARTITION = "debug"


def unavailable() -> str:
    """"" if a single-node Slurm can be started here, else why not."""
    missing = [p for p in PROGRAMS if not shutil.which(p) and not Path(f"/usr/sbin/{p}").exists()]
    if missing:
        return (f"no {', '.join(missing)} (Debian's slurmctld, slurmd, slurm-client and munge "
                "packages: scripts/install_test_packages.sh installs them)")
    if os.geteuid() != 0:
        return "Slurm's daemons run here as root (SlurmUser=root), and this is not root"
    return ""


def _program(name: str) -> str:
    return shutil.which(name) or f"/usr/sbin/{name}"


def _die_with_parent() -> None:
    """In a daemon's child process before exec: SIGTERM when the process that started it
    dies (prctl PR_SET_PDEATHSIG), so a killed test run leaves no daemon behind."""
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class SingleNodeSlurm:
    """The cluster of the module docstring in ``folder``: :meth:`start`, :meth:`stop`
    (also as a context manager)."""

    def __init__(self, folder: "str | Path", cpus: "int | None" = None):
        self.folder = Path(folder).resolve()
        self.cpus = cpus or os.cpu_count() or 1
        self.conf = self.folder / "slurm.conf"
        self.node = socket.gethostname().split(".")[0]
        # what jobs may ask for: the machine's memory, less a tenth for the rest
        self.memory_mb = int(0.9 * os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
                             / 2**20)
        self._daemons: list = []

    @property
    def env(self) -> dict:
        """The environment for Slurm's clients (sbatch, squeue, scancel, dask-jobqueue)."""
        return dict(os.environ, SLURM_CONF=str(self.conf))

    def _write_config(self) -> None:
        f = self.folder
        for sub in ("state", "spool"):
            (f / sub).mkdir(parents=True, exist_ok=True)
        key = f / "munge.key"
        key.write_bytes(os.urandom(1024))
        key.chmod(0o400)
        self.conf.write_text("\n".join((
            "ClusterName=tjhic",
            f"SlurmctldHost={self.node}(127.0.0.1)",
            "SlurmUser=root",
            "SlurmdUser=root",
            "AuthType=auth/munge",
            "CredType=cred/munge",
            f"AuthInfo=socket={f / 'munge.sock'}",
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_Core",
            "SchedulerType=sched/backfill",
            "MpiDefault=none",
            "ReturnToService=2",
            "JobCompType=jobcomp/none",
            "AccountingStorageType=accounting_storage/none",
            "JobAcctGatherType=jobacct_gather/none",
            # a job cancelled or ended lets go of its processes at once
            "KillWait=2",
            f"StateSaveLocation={f / 'state'}",
            f"SlurmdSpoolDir={f / 'spool'}",
            f"SlurmctldPidFile={f / 'slurmctld.pid'}",
            f"SlurmdPidFile={f / 'slurmd.pid'}",
            f"SlurmctldLogFile={f / 'slurmctld.log'}",
            f"SlurmdLogFile={f / 'slurmd.log'}",
            f"SlurmctldPort={_free_port()}",
            f"SlurmdPort={_free_port()}",
            f"NodeName={self.node} NodeAddr=127.0.0.1 CPUs={self.cpus} "
            f"RealMemory={self.memory_mb} State=UNKNOWN",
            f"PartitionName={PARTITION} Nodes={self.node} Default=YES MaxTime=INFINITE "
            "State=UP",
        )) + "\n")

    def start(self, timeout: float = 60.0) -> "SingleNodeSlurm":
        """Starts munged, slurmctld and slurmd (in the foreground of processes of their
        own) and waits until the node is idle; RuntimeError with the logs' tails if it
        does not come up within ``timeout`` s."""
        self._write_config()
        f = self.folder
        logs = open(f / "daemons.out", "ab")
        self._daemons.append(subprocess.Popen(
            [_program("munged"), "-F", "-f", f"--key-file={f / 'munge.key'}",
             f"--socket={f / 'munge.sock'}", f"--pid-file={f / 'munged.pid'}",
             f"--log-file={f / 'munged.log'}", f"--seed-file={f / 'munged.seed'}"],
            stdout=logs, stderr=logs, start_new_session=True, preexec_fn=_die_with_parent))
        self._wait(lambda: (f / "munge.sock").exists(), 10.0, "munged")
        for daemon in (("slurmctld", "-D", "-i"), ("slurmd", "-D")):
            self._daemons.append(subprocess.Popen(
                [_program(daemon[0]), *daemon[1:], "-f", str(self.conf)],
                stdout=logs, stderr=logs, start_new_session=True, env=self.env,
                preexec_fn=_die_with_parent))
        self._wait(self._idle, timeout, "the node")
        return self

    def _idle(self) -> bool:
        result = subprocess.run([_program("sinfo"), "-h", "-o", "%t"], env=self.env,
                                capture_output=True, text=True)
        return result.returncode == 0 and "idle" in result.stdout

    def _wait(self, ready, timeout: float, what: str) -> None:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if ready():
                return
            dead = [p.args[0] for p in self._daemons if p.poll() is not None]
            if dead:
                break
            time.sleep(0.2)
        tails = "\n".join(f"{log.name}: {log.read_text()[-600:]}"
                          for log in sorted(self.folder.glob("*.log")) + [
                              self.folder / "daemons.out"] if log.exists())
        self.stop()
        raise RuntimeError(f"single-node Slurm: {what} did not come up within "
                           f"{timeout:g} s\n{tails}")

    def jobs(self) -> list:
        """The job ids in the queue (pending or running)."""
        result = subprocess.run([_program("squeue"), "-h", "-o", "%i"], env=self.env,
                                capture_output=True, text=True)
        return result.stdout.split()

    def cancel(self, job_id: str) -> None:
        subprocess.run([_program("scancel"), str(job_id)], env=self.env, check=True)

    def stop(self) -> None:
        """Cancels every job, ends the daemons (SIGTERM, then SIGKILL after 10 s) and
        waits for them."""
        if any(p.poll() is None for p in self._daemons):
            subprocess.run([_program("scancel"), "--full", "--user=root"], env=self.env,
                           capture_output=True)
            end = time.monotonic() + 10
            while self.jobs() and time.monotonic() < end:
                time.sleep(0.2)
        for process in reversed(self._daemons):
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGTERM)
        for process in reversed(self._daemons):
            try:
                process.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
        self._daemons.clear()

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()


if __name__ == "__main__":
    why = unavailable()
    if why:
        print(f"single_node_slurm: {why}", file=sys.stderr)
        sys.exit(2)
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(
        prefix="slurm_"))
    with SingleNodeSlurm(folder) as slurm:
        print(f"export SLURM_CONF={slurm.conf}   # Ctrl-C stops the cluster", flush=True)
        stops = {signal.SIGINT, signal.SIGTERM}
        for signum in stops:                  # (a background job starts with SIGINT
            signal.signal(signum, signal.SIG_DFL)   # ignored: it would never come)
        signal.pthread_sigmask(signal.SIG_BLOCK, stops)
        signal.sigwait(stops)
