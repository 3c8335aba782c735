"""Every way a run ends keeps its data (issue: reliability, second pass).

The real script runs in a subprocess, is stopped by a signal (or hits a full disk), and
the test then checks what is on disk: each of the run's files either loads completely or
is absent, no temporary file is left, and metrics.json, strict JSON, says what happened.
"""

import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.output_folder import RUN_OUTPUTS
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.run.signal_log import load_log

MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.py"


def start_run(out: Path, text: str, preexec_fn=None) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, str(MAIN), "--out", str(out), "--scenario_text", text],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=preexec_fn)


def wait_until_simulating(process: subprocess.Popen, timeout=180.0) -> None:
    """Until the run prints its first progress line ("t = ..."): simulated time has then
    advanced (the first run of a fresh clone also compiles the kernels at t = 0)."""
    killer = threading.Timer(timeout, process.kill)      # never hang the suite
    killer.start()
    try:
        for line in process.stdout:
            if line.lstrip().startswith("t ="):
                return
        pytest.fail(f"the run ended before it advanced: {process.communicate()}")
    finally:
        killer.cancel()


def strict_json(path: Path) -> dict:
    def refuse(constant):
        raise ValueError(f"{path} holds {constant}: not strict JSON")
    return json.loads(path.read_text(), parse_constant=refuse)


def check_folder_is_whole(out: Path) -> dict:
    """Every file of the run loads or is absent; returns metrics.json."""
    leftovers = [p.name for p in out.rglob(".*") if p.is_file()]
    assert not leftovers, f"temporary files left: {leftovers}"
    metrics = strict_json(out / "metrics.json")
    present = sorted(str(p.relative_to(out)) for p in out.rglob("*")
                     if p.is_file() and p.name != "notes.txt")   # the user's own file
    assert sorted(metrics["files"]) == present
    if (out / "log.npz").exists():
        log, meta = load_log(out / "log.npz")
        assert log["t"].size and set(meta) == set(log)
    if (out / "scenario.yaml").exists():
        load_scenario(out / "scenario.yaml")
    if (out / "recording.html").exists():
        assert (out / "recording.html").read_text().rstrip().endswith("</html>")
    for png in (out / "figures").glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 1000
    for name in ("diagram.dot", "controller.dot"):
        if (out / name).exists():
            assert (out / name).read_text().rstrip().endswith("}")
    return metrics


@pytest.fixture
def used_folder(tmp_path) -> Path:
    """An --out folder an earlier run used: its metrics say "completed"."""
    out = tmp_path / "run"
    (out / "figures").mkdir(parents=True)
    (out / "metrics.json").write_text('{"status": "completed", "from": "another run"}')
    (out / "figures" / "from_another_run.png").write_bytes(b"\x89PNG old")
    (out / "notes.txt").write_text("the user's own file")
    return out


def test_sigterm_stops_the_run_and_keeps_everything(used_folder):
    out = used_folder
    process = start_run(out, "{simulation_duration: 60}")
    wait_until_simulating(process)
    process.send_signal(signal.SIGTERM)
    stdout, stderr = process.communicate(timeout=300)
    assert process.returncode == 1, stderr
    metrics = check_folder_is_whole(out)
    assert metrics["status"] == "aborted"
    assert "SIGTERM" in metrics["reason"]
    assert 0 < metrics["sim_time_s"] < 60
    assert metrics["files_not_written"] == {}
    for name in RUN_OUTPUTS:
        if name.endswith(".svg") and not shutil.which("dot"):
            continue
        assert (out / name).exists(), name
    # one run per folder: the earlier run's outputs are gone, the user's file is not
    assert not (out / "figures" / "from_another_run.png").exists()
    assert "from" not in metrics
    assert (out / "notes.txt").read_text() == "the user's own file"


def test_signals_while_writing_do_not_interrupt_it(tmp_path):
    """A first SIGINT stops the run; then SIGINT and SIGTERM every 20 ms until the process
    exits: the writing goes on, every file is complete, and the exit status is 1."""
    out = tmp_path / "run"
    process = start_run(out, "{simulation_duration: 60}")
    wait_until_simulating(process)
    process.send_signal(signal.SIGINT)
    sent = 1
    while process.poll() is None:
        time.sleep(0.02)
        try:
            process.send_signal(signal.SIGTERM if sent % 2 else signal.SIGINT)
            sent += 1
        except ProcessLookupError:
            break
    stdout, stderr = process.communicate(timeout=60)
    assert sent > 10, "the writing was too quick to be hit by a second signal"
    assert process.returncode == 1, (sent, stderr)
    metrics = check_folder_is_whole(out)
    assert metrics["status"] == "aborted" and "Ctrl-C" in metrics["reason"]
    assert metrics["files_not_written"] == {}
    assert "Traceback" not in stderr


def _limit_file_size(limit_bytes: int):
    def preexec():
        # A file may not grow beyond limit_bytes: writes past it fail with EFBIG, as
        # they would with ENOSPC on a full disk. (Python ignores SIGXFSZ.)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))
    return preexec


def test_a_full_disk_leaves_complete_files_or_none(tmp_path):
    """With files limited to 400 kB the recording (megabytes) cannot be written: it is
    absent, not truncated; the rest is complete; metrics.json names what is missing and
    stderr says so in one line."""
    out = tmp_path / "run"
    process = start_run(out, "{simulation_duration: 2}", preexec_fn=_limit_file_size(400_000))
    stdout, stderr = process.communicate(timeout=300)
    assert process.returncode == 1, stderr
    metrics = check_folder_is_whole(out)
    assert metrics["status"] == "completed"
    assert "recording.html" in metrics["files_not_written"]
    assert not (out / "recording.html").exists()
    assert (out / "log.npz").exists() and (out / "metrics.json").exists()
    errors = [line for line in stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and "recording.html" in errors[0] and "full" in errors[0], stderr


def test_a_real_full_disk(tmp_path):
    """The same on a 2 MB tmpfs (needs root and mount; skipped where it cannot mount)."""
    mount = tmp_path / "small_disk"
    mount.mkdir()
    if os.geteuid() != 0 or not shutil.which("mount"):
        pytest.skip("mounting a small tmpfs needs root and mount(8)")
    made = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mount)],
                          capture_output=True, text=True)
    if made.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {made.stderr.strip()}")
    try:
        out = mount / "run"
        process = start_run(out, "{simulation_duration: 2}")
        stdout, stderr = process.communicate(timeout=300)
        assert process.returncode == 1, stderr
        not_written = []
        if (out / "metrics.json").exists():
            metrics = check_folder_is_whole(out)
            not_written = list(metrics["files_not_written"])
        assert "recording.html" in not_written or not (out / "metrics.json").exists()
        assert not (out / "recording.html").exists()
        assert not [p for p in out.rglob(".*") if p.is_file()]
        errors = [line for line in stderr.splitlines() if line.startswith("error:")]
        assert len(errors) == 1 and "disk is full" in errors[0], stderr
    finally:
        subprocess.run(["umount", str(mount)], capture_output=True)


def test_a_stop_is_seen_within_a_bounded_number_of_steps(tmp_path):
    """The stop flag (Ctrl-C, a study's time limit) is checked every 0.25 s of simulated
    time, or every STEPS_PER_CHECK plant steps when those are shorter: with a 10 µs plant
    step, 2000 steps are 0.02 s. (With the fixed 0.25 s chunk, a 1 µs step made a check
    250,000 steps apart, and an 8 s time limit ran 100 s.) A flag raised after the first
    check stops the run at the end of the first chunk."""
    import io

    from tjhic_drake.run.execute import execute_run
    from tjhic_drake.run.simulate import STEPS_PER_CHECK, StopSignals

    class StopAfterFirstCheck(StopSignals):
        checks = 0

        @property
        def received(self):
            type(self).checks += 1
            return [] if self.checks <= 1 else [signal.SIGINT]

        @received.setter
        def received(self, value):
            pass

    time_step = 1e-5
    scenario = load_scenario(
        DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml",
        "simulation_surface_cleaning",
        f"{{plant_config: {{time_step: {time_step}}}, simulation_duration: 1.0, "
        "visualization: {enabled: false}}")
    with StopAfterFirstCheck() as stop:
        metrics = execute_run(scenario, tmp_path / "out", progress=False,
                              stream=io.StringIO(), stop=stop)
    assert metrics["status"] == "aborted"
    assert metrics["sim_time_s"] == pytest.approx(STEPS_PER_CHECK * time_step, abs=1e-12)
