"""A study's folder is its own (tjhic_drake.studies.runner.claim_study_dir), with real
processes: a second runner on a study's --out is refused naming the first's PID; another
study there is refused unless --overwrite; a folder holding a user's files is refused and
left untouched; the same study resumes there."""

import json
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from study_script import ROOT, SCRIPT, one_error, run, study


def test_a_second_runner_on_a_study_s_folder_is_refused(tmp_path):
    a = study(tmp_path, [-10.0, -20.0, -30.0], "a.study.yaml")
    out = tmp_path / "out"
    first = subprocess.Popen([sys.executable, str(SCRIPT), str(a), "--out", str(out),
                              "--quiet", "--workers", "1"], cwd=ROOT,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not (out / "study_identity.json").exists():
            assert time.monotonic() < deadline and first.poll() is None, first.stderr.read()
            time.sleep(0.1)
        second = run(a, "--out", out)
        assert f"(PID {first.pid})" in one_error(second)
        _, first_err = first.communicate(timeout=600)
    finally:
        first.kill()
    assert first.returncode == 0, first_err
    rows = pd.read_csv(out / "results.csv")
    assert len(rows) == 3 and rows["id"].is_unique        # each point ran once


def test_another_study_is_refused_unless_overwrite_and_the_same_one_resumes(tmp_path):
    a = study(tmp_path, [-10.0], "a.study.yaml", duration=0.3)
    b = study(tmp_path, [-20.0], "b.study.yaml", duration=0.3)
    out = tmp_path / "out"
    assert run(a, "--out", out).returncode == 0
    again = run(a, "--out", out)                          # the same study: resumes
    assert again.returncode == 0 and "ran 0, skipped 1" in again.stdout
    line = one_error(run(b, "--out", out))
    assert "another study's results" in line and "--overwrite" in line
    assert len(pd.read_csv(out / "results.csv")) == 1      # a's row, untouched
    replaced = run(b, "--out", out, "--overwrite")
    assert replaced.returncode == 0, replaced.stderr
    rows = pd.read_csv(out / "results.csv")
    assert list(rows["desired_force"]) == [-20.0]          # b's alone, no mixing


def test_a_folder_of_a_user_s_files_is_refused_and_left_alone(tmp_path):
    a = study(tmp_path, [-10.0], "a.study.yaml")
    user = tmp_path / "mine"
    (user / "figures").mkdir(parents=True)
    (user / "notes.txt").write_text("my notes")
    (user / "results.csv").write_text("x,y\n1,2\n")
    before = {p: p.read_bytes() for p in user.rglob("*") if p.is_file()}
    line = one_error(run(a, "--out", user))
    assert "holds files a study did not write (notes.txt)" in line
    assert {p: p.read_bytes() for p in user.rglob("*") if p.is_file()} == before
    assert sorted(p.name for p in user.iterdir()) == ["figures", "notes.txt", "results.csv"]


@pytest.mark.parametrize("doc,words", [
    ("FOLDER", "is a folder"), ("/nonexistent/dir/x.md", "its folder"),
    ("/proc/x.md", "its folder"), ("END_FIRST", "begin before end"),
    ("BEGIN_ONLY", "1 time(s) and"), ("", "is empty"),
    ("STUDIES_A_FILE", "is a file, not a folder")])
def test_a_doc_that_cannot_be_written_is_refused_before_the_study_runs(doc, words,
                                                                        tmp_path):
    """--doc was checked only after the run: a folder, a missing folder (silently made),
    /proc, markers out of order or half a pair failed after every point ran, with raw
    errors (IsADirectoryError, IndexError). Now one line, exit 2, and nothing ran."""
    a = study(tmp_path, [-10.0], "a.study.yaml")
    if doc == "FOLDER":
        doc = str(tmp_path)
    elif doc in ("END_FIRST", "BEGIN_ONLY"):
        path = tmp_path / "doc.md"
        path.write_text("<!-- a: end -->\n<!-- a: begin -->\n" if doc == "END_FIRST"
                        else "<!-- a: begin -->\n")
        doc = str(path)
    elif doc == "STUDIES_A_FILE":     # where the figures go (a NotADirectoryError after)
        (tmp_path / "studies").write_text("")
        doc = str(tmp_path / "doc.md")
    done = run(a, "--out", tmp_path / "out", "--doc", doc)
    assert words in one_error(done)
    assert not (tmp_path / "out" / "runs").exists()
    assert not Path("/nonexistent").exists()


@pytest.mark.parametrize("identity", ["not json {", "", "[1, 2]", '{"identity": 5}'])
def test_a_damaged_identity_file_is_one_line_naming_it(identity, tmp_path):
    """study_identity.json that is not the runner's JSON gave raw JSONDecodeError,
    AttributeError or TypeError lines, exit 2; now one line naming the file, exit 1
    (a fault of what is on disk), and --overwrite replaces the folder's study."""
    a = study(tmp_path, [-10.0], "a.study.yaml")
    out = tmp_path / "out"
    out.mkdir()
    (out / "study_identity.json").write_text(identity)
    done = run(a, "--out", out)
    errors = [l for l in done.stderr.splitlines() if l.startswith("error:")]
    assert done.returncode == 1 and len(errors) == 1, done.stderr
    assert "study_identity.json: is not a study's identity" in errors[0]
    if identity == "not json {":               # one study run is enough to show it
        assert run(a, "--out", out, "--overwrite").returncode == 0
        assert json.loads((out / "study_identity.json").read_text())["points"] == 1


def test_a_base_scenario_file_error_names_the_study_field(tmp_path):
    """A study's base.scenario_file that is a loop of symbolic links was called
    --scenario_file, an option study.py does not have."""
    (tmp_path / "loop_a.yaml").symlink_to(tmp_path / "loop_b.yaml")
    (tmp_path / "loop_b.yaml").symlink_to(tmp_path / "loop_a.yaml")
    path = tmp_path / "s.study.yaml"
    path.write_text(f"base: {{scenario_file: {tmp_path / 'loop_a.yaml'}}}\n")
    line = one_error(run(path, "--out", tmp_path / "out"))
    assert "base.scenario_file = " in line and "loop of symbolic links" in line


def _study_script():
    import importlib.util

    spec = importlib.util.spec_from_file_location("study_script", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_workers_are_bounded_by_the_machine(tmp_path):
    import os

    too_many = subprocess.run([sys.executable, str(SCRIPT), str(ROOT / "scripts" / "studies"
                               / "smallest.study.yaml"), "--out", str(tmp_path / "p"),
                               "--workers", "1000"], cwd=ROOT, capture_output=True,
                              text=True, timeout=120)
    line = one_error(too_many)
    assert "--workers = 1000" in line and f"{os.cpu_count()} CPUs" in line
    assert not (tmp_path / "p").exists()                   # refused before any folder


def test_a_scheduler_that_never_answers_is_one_line_within_the_timeout(monkeypatch):
    """A client whose handshake never returns (as with a listener that is not Dask):
    one line on --scheduler once the hard timeout has passed, the attempt left behind."""
    import threading

    from tjhic_drake.errors import ConfigurationError

    study = _study_script()
    monkeypatch.setattr(study, "CONNECT_TIMEOUT", 0.5)
    never = threading.Event()

    def hangs(address, timeout):
        never.wait()

    with pytest.raises(ConfigurationError, match="no Dask scheduler answered within 0.5 s"):
        study._connect(hangs, "tcp://127.0.0.1:1")
    never.set()


def test_a_study_inside_another_study_or_a_busy_point_is_refused_and_overwrite_spares_it(
        tmp_path):
    """A study's --out inside another study's runs/ (itself, or through a link) was
    accepted, and --overwrite of the outer study then removed the inner one, even while
    it ran: a study there is refused, and --overwrite refuses a runs/ holding anything
    but points (nothing is removed)."""
    a = study(tmp_path, [-10.0], "a.study.yaml", duration=0.3)
    b = study(tmp_path, [-20.0], "b.study.yaml", duration=0.3)
    out = tmp_path / "out"
    assert run(a, "--out", out).returncode == 0
    (tmp_path / "link").symlink_to(out / "runs")
    for inner in (out / "runs" / "nested", tmp_path / "link" / "nested"):
        assert "inside the study folder" in one_error(run(b, "--out", inner))
    assert not (out / "runs" / "nested").exists()
    nested = out / "runs" / "nested"                # put there by hand, or by an old run
    nested.mkdir()
    (nested / "study_identity.json").write_text('{"identity": "x", "points": 1}\n')
    before = sorted(str(p.relative_to(out)) for p in out.rglob("*"))
    line = one_error(run(b, "--out", out, "--overwrite"))
    assert "runs/nested" in line and "study" in line
    assert sorted(str(p.relative_to(out)) for p in out.rglob("*")) == before
