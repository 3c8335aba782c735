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

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "study.py"
def study(tmp_path, forces, name, duration: float = 3.0) -> Path:
    path = tmp_path / name
    path.write_text(f"""\
base:
  scenario_file: {ROOT / "diagrams" / "experiment_surface_cleaning.scenario.yaml"}
  scenario_name: experiment_surface_cleaning
  overrides: {{simulation_duration: {duration}, visualization: {{enabled: false}}}}
grid:
  desired_force: {forces}
metrics: [contact_time_s]
""")
    return path


def run(*arguments, timeout=600):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, arguments), "--quiet",
                           "--workers", "1"], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


def one_error(result) -> str:
    errors = [l for l in result.stderr.splitlines() if l.startswith("error:")]
    assert result.returncode == 2 and len(errors) == 1, (result.returncode, result.stderr)
    return errors[0]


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


def test_a_full_disk_mid_study_stops_it_with_exit_1_and_one_truth(tmp_path):
    """A study whose files may not grow past 22 kB (RLIMIT_FSIZE, as a full disk: a write
    past it fails), its points' logs included: the points' rows name the files their
    runs could not write; when the table itself can no longer be written the study
    stops with one line and exit 1 (not 2, the bad-input code), and the rows written are
    read back the same from the CSV and through load_results."""
    import resource

    from tjhic_drake.studies.results_table import load_results

    a = study(tmp_path, [-10.0, -15.0, -20.0, -25.0, -30.0, -35.0], "a.study.yaml")
    out = tmp_path / "out"

    def small_files():
        resource.setrlimit(resource.RLIMIT_FSIZE, (22_000, 22_000))

    done = subprocess.run([sys.executable, str(SCRIPT), str(a), "--out", str(out),
                           "--quiet", "--workers", "1"], cwd=ROOT, capture_output=True,
                          text=True, timeout=600, preexec_fn=small_files)
    errors = [l for l in done.stderr.splitlines() if l.startswith("error:")]
    assert done.returncode == 1, done.stderr
    assert len(errors) == 1 and "results table" in errors[0], done.stderr
    rows = pd.read_csv(out / "results.csv", dtype={"id": str})
    assert 0 < len(rows) < 6
    assert rows["files_not_written"].fillna("").str.contains("log.npz").all()
    assert sorted(load_results(out)["id"]) == sorted(rows["id"])


def test_a_parquet_left_behind_is_caught_and_the_csv_read(tmp_path, caplog):
    """The table's two files disagree (the parquet was not rewritten after the last
    row): load_results reads the CSV, the one truth, and says so."""
    import shutil

    from tjhic_drake.studies.results_table import ResultsTable, load_results

    table = ResultsTable(tmp_path)
    for i in range(2):
        table.add({"id": f"p{i}", "status": "completed", "x": float(i)})
    shutil.copy(tmp_path / "results.parquet", tmp_path / "old.parquet")
    table.add({"id": "p2", "status": "completed", "x": 2.0})
    shutil.copy(tmp_path / "old.parquet", tmp_path / "results.parquet")
    assert len(pd.read_parquet(tmp_path / "results.parquet")) == 2
    with caplog.at_level("WARNING", logger="tjhic_drake"):
        frame = load_results(tmp_path)
    assert list(frame["id"]) == ["p0", "p1", "p2"]
    assert "reading the CSV" in caplog.text


@pytest.mark.parametrize("damage", ["truncated", "rows deleted", "not a table",
                                    "status column deleted", "a row twice",
                                    "a status no run gives"])
def test_a_damaged_csv_is_refused_not_believed(damage, tmp_path):
    """The CSV is written first, so it never holds fewer rows than the parquet: when it
    does (cut mid-file, rows deleted by hand) or is no table at all, load_results, the
    resume (ResultsTable) and --summary refuse it naming the file, exit 1. (A CSV cut to
    its first 300 bytes was read as 0 rows, with a warning blaming the parquet, and the
    summary reported "0 points", exit 0; a resume would have run every point again.)"""
    from tjhic_drake.studies.results_table import (ResultsTable, ResultsTableError,
                                                    load_results)

    table = ResultsTable(tmp_path)
    for i in range(3):
        table.add({"id": f"p{i}", "status": "completed", "x": float(i)})
    csv = tmp_path / "results.csv"
    text = csv.read_text()
    lines = text.splitlines()
    csv.write_text({"truncated": text[:12], "rows deleted": "\n".join(lines[:2]) + "\n",
                    "not a table": "\x00\x01 binary",
                    # (a KeyError: 'status', exit 2; the others were counted as points)
                    "status column deleted": pd.read_csv(csv).drop(
                        columns="status").to_csv(index=False),
                    "a row twice": text + lines[1] + "\n",
                    "a status no run gives": text.replace("completed", "bogus", 1)}[damage])
    with pytest.raises(ResultsTableError, match="results.csv"):
        load_results(tmp_path)
    with pytest.raises(ResultsTableError, match="results.csv"):
        ResultsTable(tmp_path)
    done = subprocess.run([sys.executable, str(SCRIPT), "--summary", str(tmp_path)],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    errors = [l for l in done.stderr.splitlines() if l.startswith("error:")]
    assert done.returncode == 1 and len(errors) == 1 and "results.csv" in errors[0], \
        done.stderr


@pytest.mark.parametrize("damage", ["values edited", "extra column", "parquet garbage",
                                    "parquet deleted"])
def test_a_parquet_that_differs_is_read_from_the_csv_and_repaired(damage, tmp_path, caplog):
    """Same ids, other values (a status and a metric edited), an extra column, a parquet
    of garbage or none: the readers read the CSV, the one truth, with one warning (a
    resume warned five times), and a resume's table rewrites the parquet from it (the
    garbage stayed)."""
    from tjhic_drake.studies.results_table import ResultsTable, _WARNED, load_results

    table = ResultsTable(tmp_path)
    for i in range(2):
        table.add({"id": f"p{i}", "status": "completed", "x": float(i), "n": i})
    csv, parquet = tmp_path / "results.csv", tmp_path / "results.parquet"
    truth = pd.read_csv(csv, dtype={"id": str})
    if damage == "values edited":
        truth.loc[0, "status"], truth.loc[1, "x"] = "failed", 99.0
        truth.to_csv(csv, index=False)
    elif damage == "extra column":
        truth["bogus"] = 1
        truth.to_csv(csv, index=False)
    elif damage == "parquet garbage":
        parquet.write_text("not a parquet")
    else:
        parquet.unlink()
    _WARNED.clear()
    with caplog.at_level("WARNING", logger="tjhic_drake"):
        for _ in range(3):
            frame = load_results(tmp_path)
    assert caplog.text.count("reading the CSV") == 1, caplog.text
    pd.testing.assert_frame_equal(frame, truth)
    ResultsTable(tmp_path).repair()
    caplog.clear()
    _WARNED.clear()
    with caplog.at_level("WARNING", logger="tjhic_drake"):
        pd.testing.assert_frame_equal(load_results(tmp_path).astype({"n": "int64"}),
                                      truth, check_dtype=False)
    assert caplog.text == ""                              # the parquet holds the CSV's now


def test_a_csv_deleted_beside_its_parquet_is_refused(tmp_path):
    """The CSV is written first: a parquet alone means the CSV was deleted. A resume
    reran every point and --summary said "has no results.csv" (exit 2); both refuse it
    now, exit 1, naming the file."""
    from tjhic_drake.studies.results_table import ResultsTable, ResultsTableError

    table = ResultsTable(tmp_path)
    table.add({"id": "p0", "status": "completed"})
    (tmp_path / "results.csv").unlink()
    with pytest.raises(ResultsTableError, match="results.csv: is missing"):
        ResultsTable(tmp_path)
    done = subprocess.run([sys.executable, str(SCRIPT), "--summary", str(tmp_path)],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 1 and "results.csv: is missing" in done.stderr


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


def test_rows_of_points_the_study_does_not_have_are_refused_on_resume(tmp_path):
    """A row added by hand (an id of no point) was counted as a point, and the parquet
    "repaired" to hold it: the resume now refuses the table, one line, exit 1."""
    a = study(tmp_path, [-10.0], "a.study.yaml", duration=0.3)
    out = tmp_path / "out"
    assert run(a, "--out", out).returncode == 0
    csv = out / "results.csv"
    lines = csv.read_text().splitlines()
    csv.write_text("\n".join(lines + ["aaaaaaaaaaaa" + lines[1][12:]]) + "\n")
    again = run(a, "--out", out)
    errors = [l for l in again.stderr.splitlines() if l.startswith("error:")]
    assert again.returncode == 1 and len(errors) == 1, again.stderr
    assert "aaaaaaaaaaaa" in errors[0] and "results.csv" in errors[0]


def test_a_list_valued_column_is_not_taken_for_an_edit(tmp_path, caplog):
    """A grid over a list field (K_p) wrote cells that the parquet gives back as arrays:
    every read warned that one of the files was edited."""
    import logging

    from tjhic_drake.studies.results_table import ResultsTable, load_results

    table = ResultsTable(tmp_path)
    table.add({"id": "p0", "status": "completed", "controller.atjcm.K_p": []})
    table.add({"id": "p1", "status": "completed", "controller.atjcm.K_p": [1000, 50]})
    with caplog.at_level(logging.WARNING):
        frame = load_results(tmp_path)
    assert not caplog.records and list(frame["id"]) == ["p0", "p1"]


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
