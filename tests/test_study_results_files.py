"""A study's results table (tjhic_drake.studies.results_table) against what damages it:
a full disk mid-study, a parquet left behind or differing from the CSV (the one truth),
a damaged or deleted CSV, rows of points the study does not have, list-valued cells."""

import subprocess
import sys

import pandas as pd
import pytest

from study_script import ROOT, SCRIPT, run, study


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
