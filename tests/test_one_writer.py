"""One writer per folder (tjhic_drake.run.output_folder.claim_output_dir), with real
processes: a second run into a folder a run is writing is refused in one line naming the
first's PID, before it touches anything, and the first run's folder is all its own; once
the first has ended (or been killed: the OS drops its lock) the folder takes a new run.
``--out ""`` is refused."""

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
MAIN = ROOT / "diagrams" / "simulation_surface_cleaning.py"


def start(out: Path, text: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, str(MAIN), "--out", str(out),
                             "--scenario_text", text], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def wait_until_writing(process: subprocess.Popen) -> None:
    """Until the run prints its gains: it has claimed and emptied its folder then."""
    for line in process.stdout:
        if line.startswith("gains:"):
            return
    raise AssertionError(process.stderr.read())


A = "{simulation_duration: 12.0, desired_force: -20.0, visualization: {enabled: false}}"
B = "{simulation_duration: 0.3, desired_force: -30.0, visualization: {enabled: false}}"


def test_a_second_run_into_a_folder_being_written_is_refused(tmp_path):
    out = tmp_path / "out"
    first = start(out, A)
    try:
        wait_until_writing(first)
        second = subprocess.run([sys.executable, str(MAIN), "--out", str(out),
                                 "--scenario_text", B], cwd=ROOT, capture_output=True,
                                text=True, timeout=300)
        assert second.returncode == 2
        errors = [l for l in second.stderr.splitlines() if l.startswith("error:")]
        assert len(errors) == 1 and f"(PID {first.pid})" in errors[0], second.stderr
        # nor inside it (a whole run was written into the busy run's folder)
        inside = subprocess.run([sys.executable, str(MAIN), "--out", str(out / "sub"),
                                 "--scenario_text", B], cwd=ROOT, capture_output=True,
                                text=True, timeout=300)
        errors = [l for l in inside.stderr.splitlines() if l.startswith("error:")]
        assert inside.returncode == 2 and len(errors) == 1, inside.stderr
        assert f"(PID {first.pid})" in errors[0] and not (out / "sub").exists()
        first.communicate(timeout=600)
    finally:
        first.kill()
    assert first.returncode == 0
    # the folder is the first run's alone
    assert yaml.safe_load((out / "scenario.yaml").read_text())["desired_force"] == -20.0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["sim_time_s"] == 12.0 and metrics["desired_force_N"] == -20.0
    # ended: the folder takes the next run
    again = subprocess.run([sys.executable, str(MAIN), "--out", str(out),
                            "--scenario_text", B], cwd=ROOT, capture_output=True,
                           text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert yaml.safe_load((out / "scenario.yaml").read_text())["desired_force"] == -30.0


def test_a_killed_writer_leaves_the_folder_free(tmp_path):
    out = tmp_path / "out"
    first = start(out, A)
    wait_until_writing(first)
    os.kill(first.pid, signal.SIGKILL)
    first.wait(timeout=60)
    again = subprocess.run([sys.executable, str(MAIN), "--out", str(out),
                            "--scenario_text", B], cwd=ROOT, capture_output=True,
                           text=True, timeout=300)
    assert again.returncode == 0, again.stderr


def test_an_empty_out_is_refused_in_one_line(tmp_path):
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "mine.png").write_bytes(b"a user's own")
    done = subprocess.run([sys.executable, str(MAIN), "--out", ""], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        l for l in done.stderr.splitlines() if l.startswith("error:")]
    assert "--out" in done.stderr and "is empty" in done.stderr
    assert (tmp_path / "figures" / "mine.png").read_bytes() == b"a user's own"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures"]


@pytest.mark.parametrize("holder", ["a study's folder", "a study's point folder",
                                    "a study without its identity file", "a user's figures",
                                    "a link to a study's point folder",
                                    "another run's figures folder"])
def test_a_run_never_replaces_what_no_run_wrote(holder, tmp_path):
    """A main run into a study's folder deleted the study's figures/<metric>.png and
    wrote a run beside its table; into one of its runs/<id>, it replaced that point's
    files under its row; into a user's folder, their own figures/*.png. The run replaces
    an earlier run's files only: here it is refused, one line, exit 2, and the folder is
    as it was."""
    folder = tmp_path / "there"
    (folder / "figures").mkdir(parents=True)
    (folder / "figures" / "mine.png").write_bytes(b"not a run's")
    out = folder
    if holder not in ("a user's figures", "another run's figures folder"):
        (folder / "runs" / "abc").mkdir(parents=True)
        (folder / "runs" / "abc" / "metrics.json").write_text("{}")
        (folder / "results.csv").write_text("id,status\nabc,completed\n")
        if holder != "a study without its identity file":
            (folder / "study_identity.json").write_text('{"identity": "x", "points": 1}\n')
        if holder == "a study's point folder":
            out = folder / "runs" / "abc"
        if holder == "a link to a study's point folder":   # (it replaced the point's files)
            out = tmp_path / "link"
            out.symlink_to(folder / "runs" / "abc")
    if holder == "another run's figures folder":           # (two runs mixed in one)
        (folder / "metrics.json").write_text("{}")
        (folder / "scenario.yaml").write_text("{}")
        out = folder / "figures"
    before = sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))
    done = subprocess.run([sys.executable, str(MAIN), "--out", str(out),
                           "--scenario_text", "{simulation_duration: 0.1}"],
                          capture_output=True, text=True, timeout=300)
    errors = [l for l in done.stderr.splitlines() if l.startswith("error:")]
    assert done.returncode == 2 and len(errors) == 1, done.stderr
    assert "--out" in errors[0] and str(out) in errors[0]
    assert "--out" in errors[0]
    assert {"a user's figures": "figures/mine.png", "another run's figures folder":
            "the run folder"}.get(holder, "study") in errors[0]
    assert sorted(str(p.relative_to(folder)) for p in folder.rglob("*")) == before
    assert (folder / "figures" / "mine.png").read_bytes() == b"not a run's"

