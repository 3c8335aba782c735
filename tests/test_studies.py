"""The study runner (tjhic_drake/studies, scripts/study.py): a study file expanded into
points, run on a Dask LocalCluster of 2 processes, its table against each run's own
metrics.json, resumed after a stop, a point that kills its worker, a bad field."""

import json
import re
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from distributed import Client

from tjhic_drake.errors import ConfigurationError
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.studies.results_table import ResultsTable
from tjhic_drake.studies.runner import make_local_cluster, run_study
from tjhic_drake.studies.study_config import load_study, study_base

ROOT = Path(__file__).resolve().parents[1]
STUDY_SCRIPT = ROOT / "scripts" / "study.py"
# The robustness campaign's window (its pad 5 cm above the table, contact near 1.4 s),
# its first 2.5 s.
_WINDOW = study_base(ROOT / "scripts" / "studies" / "robustness.study.yaml")
_WINDOW["overrides"] = {**_WINDOW["overrides"], "simulation_duration": 2.5}
BASE = "base: " + json.dumps(_WINDOW) + "\n"
FOUR = BASE + """\
grid:
  desired_force: [-10.0, -20.0]
  surface.stiffness: [5000.0, 20000.0]
metrics: [contact_time_s, force_error_moving_rms_N]
pass_if:
  status: completed
  contact_time_s: {max: 2.0}
"""


def study_file(tmp_path, text, name="study.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_cases_cross_the_grid_and_a_field_can_follow_another(tmp_path):
    """Two cases (each its own base: another scenario name, its own overrides and tags)
    times a grid of two periods and a delay of 0 and 1 period: 8 points, each with its
    case's fields and tags as columns, its delay the period times the factor, and the
    criteria set pass_if_by names (task@period), or the study's pass_if where none is
    named."""
    main = ROOT / "diagrams" / "simulation_surface_cleaning.scenario.yaml"
    text = f"""\
base:
  scenario_file: {main}
  scenario_name: simulation_surface_cleaning
  overrides: {{simulation_duration: 2.0}}
cases:
- {{name: here, tags: {{task: main}}}}
- {{name: there, scenario_name: panda, tags: {{task: main}},
   overrides: {{simulation_duration: 3.0}}}}
grid:
  controller.control_period: [0.001, 0.004]
  station.actuation_delay: {{of: controller.control_period, times: [0.0, 1.0]}}
pass_if: {{status: completed}}
pass_if_by: [task, controller.control_period]
criteria:
  main@0.004: {{status: completed, force_error_steady_max_N: {{max: 0.1}}}}
"""
    study = load_study(study_file(tmp_path, text))
    assert len(study.points) == 8
    assert study.swept == ["case", "controller.control_period",
                           "station.actuation_delay.times"]
    for point in study.points:
        scenario = load_scenario(scenario_text=point.scenario_yaml)
        T = point.fields["controller.control_period"]
        assert scenario.controller.control_period == T
        assert scenario.station.actuation_delay == pytest.approx(
            T * point.fields["station.actuation_delay.times"], abs=1e-15)
        assert point.fields["task"] == "main"
        here = point.fields["case"] == "here"
        assert scenario.station.robot_model == ("rediestro" if here else "panda")
        assert scenario.simulation_duration == (2.0 if here else 3.0)
        expected = {"status": {"equals": "completed"}}
        if T == 0.004:
            expected["force_error_steady_max_N"] = {"max": 0.1}
        assert point.pass_if == expected
    bad = text.replace("of: controller.control_period", "of: controller.period")
    with pytest.raises(ConfigurationError, match="'period' is not a field"):
        load_study(study_file(tmp_path, bad, "bad.yaml"))


def test_a_grid_is_the_product_of_its_fields(tmp_path):
    """Four points, each the base with its two values set, ids distinct and the same
    when the file is read again; a scale multiplies the base's list; random samples
    repeat with their seed and stay within their bounds."""
    study = load_study(study_file(tmp_path, FOUR))
    assert len(study.points) == 4 and study.swept == ["desired_force", "surface.stiffness"]
    seen = set()
    for point in study.points:
        scenario = load_scenario(scenario_text=point.scenario_yaml)
        assert scenario.desired_force == point.fields["desired_force"]
        assert scenario.surface.stiffness == point.fields["surface.stiffness"]
        assert scenario.simulation_duration == 2.5 and not scenario.visualization.enabled
        seen.add((point.fields["desired_force"], point.fields["surface.stiffness"]))
    assert seen == {(-10.0, 5000.0), (-10.0, 20000.0), (-20.0, 5000.0), (-20.0, 20000.0)}
    assert len({p.id for p in study.points}) == 4
    assert [p.id for p in load_study(study_file(tmp_path, FOUR, "again.yaml")).points] \
        == [p.id for p in study.points]
    base_B = load_scenario(scenario_text=study.points[0].scenario_yaml).controller.hicm.B_force
    scaled = load_study(study_file(tmp_path, BASE + (
        "grid:\n  controller.hicm.B_force: {scale: [0.5, 2.0]}\n"), "scaled.yaml"))
    for point in scaled.points:
        B = load_scenario(scenario_text=point.scenario_yaml).controller.hicm.B_force
        np.testing.assert_allclose(B, np.array(base_B) *
                                   point.fields["controller.hicm.B_force.scale"])
    random = BASE + ("random: {samples: 5, seed: %d, fields: {surface.stiffness: "
                     "{log_uniform: [1000.0, 100000.0]}, desired_force: {uniform: "
                     "[-40.0, -5.0]}}}\n")
    a, b, c = (load_study(study_file(tmp_path, random % seed, f"r{i}.yaml"))
               for i, seed in enumerate((7, 7, 8)))
    values = [p.fields for p in a.points]
    assert values == [p.fields for p in b.points] != [p.fields for p in c.points]
    assert all(1000 <= v["surface.stiffness"] <= 1e5 and -40 <= v["desired_force"] <= -5
               for v in values)


@pytest.mark.parametrize("text,words", [
    (BASE + "grid: {surface.stifness: [1.0]}\n",
     ["grid.surface.stifness", "'stifness' is not a field of surface", "stiffness"]),
    (BASE + "grids: {desired_force: [-10.0]}\n", ["grids", "not a study field"]),
    (BASE + "grid: {desired_force: [5.0]}\n", ["desired_force", "must be negative"]),
    (BASE + "random: {samples: 2, fields: {desired_force: {gauss: [0, 1]}}}\n",
     ["random.fields.desired_force", "uniform"]),
    (BASE + "grid: {visualization.enabled: {scale: [2.0]}}\n",
     ["grid.visualization.enabled.scale", "number"]),
    (BASE + "points: [{name: a, pass_if: strict}]\n", ["points[0].pass_if", "strict"]),
    ("grid: {desired_force: [-10.0]}\n", ["base", "scenario_file"]),
    # (the adversarial pass's: each ran every point first, or named the wrong thing)
    (BASE + "metrics: [status]\n", ["metrics[0]", "is text, not a number"]),
    (BASE + "random: {samples: 2, fields: {desired_force: {choice: []}}}\n",
     ["random.fields.desired_force.choice", "non-empty"]),
    (BASE.replace('"scenario_file"', '"scenario_flie"'), ["base.scenario_flie",
                                                        "not a field of base"]),
    (BASE + "grid: {controller.kind: [tjhic, osc]}\n"
     "pass_if: {controller.kindd: {equals: osc}}\n",
     ["pass_if.controller.kindd", "no metric nor column"]),
])
def test_a_bad_study_is_one_line_naming_the_field(tmp_path, text, words):
    with pytest.raises(ConfigurationError) as error:
        load_study(study_file(tmp_path, text))
    message = str(error.value)
    assert "\n" not in message
    for word in words:
        assert word in message, (word, message)


def test_a_criterion_may_compare_a_point_s_own_columns_and_text_ones(tmp_path):
    """pass_if on a grid field (controller.kind equals osc) was refused as "no metric nor
    column", and one on the row's reason as a number; both are checked now, and a
    criterion on a grid field is judged with the point's fields in the row."""
    from tjhic_drake.studies.study_config import passes

    study = load_study(study_file(tmp_path, BASE + (
        "grid: {controller.kind: [tjhic, osc]}\n"
        "pass_if: {controller.kind: {equals: osc}, reason: {equals: ''}}\n")))
    for point in study.points:
        row = {**point.fields, "reason": ""}
        assert passes(row, point.pass_if) == (
            (True, []) if point.fields["controller.kind"] == "osc"
            else (False, ["controller.kind"]))


def test_the_script_refuses_a_bad_field_before_anything_runs(tmp_path):
    path = study_file(tmp_path, BASE + "grid: {surface.stifness: [1.0]}\n")
    done = subprocess.run([sys.executable, str(STUDY_SCRIPT), str(path), "--out",
                           str(tmp_path / "out")], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: grid.surface.stifness")
    assert not (tmp_path / "out").exists()


@pytest.fixture(scope="module")
def client():
    cluster = make_local_cluster(2)
    with Client(cluster) as client:
        yield client
    cluster.close()


@pytest.mark.serial          # a Dask cluster of its own; time limits
def test_four_points_on_two_processes(tmp_path, client, capsys):
    """Every point has its folder and its row; the row's metrics are its metrics.json's,
    its verdict the criteria's on them; the figures are drawn; the runner's figures
    are in study.json."""
    from tjhic_drake.studies.figures import draw_study_figures

    study = load_study(study_file(tmp_path, FOUR))
    outcome = run_study(study, tmp_path / "out", client, progress=False)
    assert (outcome.ran, outcome.skipped, outcome.stopped) == (4, 0, False)
    frame = pd.read_parquet(tmp_path / "out" / "results.parquet")
    assert len(frame) == 4 and set(frame["id"]) == {p.id for p in study.points}
    assert len(pd.read_csv(tmp_path / "out" / "results.csv")) == 4
    for _, row in frame.iterrows():
        metrics = json.loads((tmp_path / "out" / "runs" / row["id"] /
                              "metrics.json").read_text())
        assert row["status"] == metrics["status"] == "completed"
        for key in ("contact_time_s", "force_error_moving_rms_N", "sigma_min_min",
                    "position_error_max_m"):
            assert (row[key] == metrics[key]) or (pd.isna(row[key]) and metrics[key] is None)
        # pass_if: completed, and in contact by 2 s.
        assert row["passed"] == (metrics["status"] == "completed"
                                 and metrics["contact_time_s"] is not None
                                 and metrics["contact_time_s"] <= 2.0)
        assert 0 < row["cpu_s"] and 0 < row["wall_s"]
    stats = json.loads((tmp_path / "out" / "study.json").read_text())
    assert stats["workers"] == 2 and stats["ran"] == 4
    assert stats["sum_point_wall_s"] == pytest.approx(frame["wall_s"].sum())
    figures = draw_study_figures(frame, study.swept, study.metrics, tmp_path / "out")
    assert [f.name for f in figures] == ["contact_time_s.png", "force_error_moving_rms_N.png"]
    assert all(f.stat().st_size > 0 for f in figures)
    # --summary: the counts, each failing point, and the worst by each named metric.
    from tjhic_drake.studies.summary import print_summary

    capsys.readouterr()
    code = print_summary(tmp_path / "out", worst=2)
    text = capsys.readouterr().out
    assert code == (0 if frame["passed"].all() else 1)
    assert "4 points: 4 completed, 0 aborted, 0 failed" in text
    assert f"criteria: {int(frame['passed'].sum())} passed" in text
    assert text.count("  fail  ") == int((~frame["passed"].astype(bool)).sum())
    worst = frame.sort_values("contact_time_s", ascending=False)["id"].iloc[0]
    assert text.split("worst contact_time_s:")[1].splitlines()[1].split()[1] == worst
    # Run again, finished: nothing pending, no worker asked (client None), the table
    # and study.json as they were.
    from tjhic_drake.studies.runner import pending_points

    assert pending_points(study, tmp_path / "out") == []
    before = (tmp_path / "out" / "study.json").read_text()
    again = run_study(study, tmp_path / "out", None, progress=False)
    assert (again.ran, again.skipped, again.stopped) == (0, 4, False)
    assert (tmp_path / "out" / "study.json").read_text() == before
    assert pd.read_parquet(tmp_path / "out" / "results.parquet").equals(frame)


@pytest.mark.serial          # a Dask cluster of its own; time limits
def test_a_point_that_kills_its_worker_is_a_failed_row(tmp_path, client):
    """A worker process killed (SIGKILL, as the OS does on out-of-memory) while it runs a
    point: that point's row is failed with the reason, the others complete, and the
    cluster goes on (its nanny restarts the worker)."""
    study = load_study(study_file(tmp_path, BASE + """\
points:
- {name: long, overrides: {simulation_duration: 30.0}}
- {name: short_a}
- {name: short_b, overrides: {desired_force: -10.0}}
- {name: unreachable, overrides: {task: {waypoints: [{time: 0.0}, {time: 1.0, offset: [2.0, 0.0, 0.0]}]}}}
"""))
    futures = {}

    def on_submit(point_id, future):
        futures[point_id] = future

    long_id = study.points[0].id

    def kill_the_long_point_s_worker():
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            future = futures.get(long_id)
            if future is not None:
                where = [w for w, keys in client.processing().items() if future.key in keys]
                if where:
                    time.sleep(1.0)           # well into the run
                    try:
                        client.run(lambda: os.kill(os.getpid(), signal.SIGKILL),
                                   workers=where)
                    except Exception:  # noqa: BLE001 -- the worker died mid-call
                        pass
                    return
            time.sleep(0.05)

    killer = threading.Thread(target=kill_the_long_point_s_worker)
    killer.start()
    outcome = run_study(study, tmp_path / "out", client, progress=False,
                        on_submit=on_submit)
    killer.join()
    rows = {r["label"]: r for r in ResultsTable(tmp_path / "out").rows}
    assert outcome.ran == 4
    assert rows["long"]["status"] == "failed"
    assert "worker process died" in rows["long"]["reason"]
    assert rows["short_a"]["status"] == rows["short_b"]["status"] == "completed"
    # A point whose run raises (here the model's reach check) is failed with the reason.
    assert rows["unreachable"]["status"] == "failed"
    assert "beyond its reach" in rows["unreachable"]["reason"]


@pytest.mark.serial          # a Dask cluster of its own; time limits
def test_a_point_past_its_time_limit_stops_cleanly_and_keeps_its_outputs(tmp_path,
                                                                          client, capsys):
    """time_limit: the run stops at its next check, its folder written (the run itself
    aborted with the reason); its row is failed, so the summary counts it as failed and
    exits 1, and --retry_failed would run it again."""
    from tjhic_drake.studies.summary import print_summary

    study = load_study(study_file(tmp_path, BASE + """\
time_limit: 10.0
points:
- {name: long, overrides: {simulation_duration: 60.0}}
"""))
    run_study(study, tmp_path / "out", client, progress=False)
    (row,) = ResultsTable(tmp_path / "out").rows
    assert row["status"] == "failed" and "time limit" in row["reason"]
    assert 10.0 <= row["wall_s"] < 60.0
    assert 0 < row["sim_time_s"] < 60.0
    metrics = json.loads((tmp_path / "out" / "runs" / row["id"] / "metrics.json").read_text())
    assert metrics["status"] == "aborted" and metrics["sim_time_s"] == row["sim_time_s"]
    capsys.readouterr()
    assert print_summary(tmp_path / "out") == 1
    assert "1 points: 0 completed, 0 aborted, 1 failed" in capsys.readouterr().out


def _hang_the_build_of(run_folder: str) -> None:
    """On a worker: the build of the run into ``run_folder`` never ends, in C code that
    holds Python's lock (a sum over 10¹⁵ integers), as a large mesh's conversion held it
    for 57 s in the adversarial pass. Neither the run's own check nor the worker's event
    loop can run. It is matched on the whole folder, not the point's id: the same point
    of another test's study must never hang (a worker that did took the test to 576 s)."""
    import tjhic_drake.run.execute as execute

    build = getattr(execute, "_unpatched_build_run", execute.build_run)
    execute._unpatched_build_run = build

    def build_run(scenario, out_dir, *args, **kwargs):
        if Path(out_dir).resolve() == Path(run_folder).resolve():
            sum(range(10 ** 15))
        return build(scenario, out_dir, *args, **kwargs)

    execute.build_run = build_run


def _unhang() -> None:
    import tjhic_drake.run.execute as execute

    execute.build_run = getattr(execute, "_unpatched_build_run", execute.build_run)


@pytest.mark.serial          # a Dask cluster of its own; time limits
def test_a_point_stuck_where_no_check_comes_has_its_worker_stopped(tmp_path, client,
                                                                  monkeypatch):
    """time_limit is a hard limit over build and run: a point stuck in its build cannot
    see the soft limit, so the runner stops its worker process once the point has run
    hard_stop_after(time_limit) (its grace lowered here to 3 s), writes a failed row
    saying so, and the study goes on: the other point completes, and the stuck worker's
    process is gone (its nanny started a new one)."""
    import psutil

    from tjhic_drake.studies import runner

    monkeypatch.setattr(runner, "HARD_STOP_GRACE_S", 3.0)
    study = load_study(study_file(tmp_path, BASE + """\
time_limit: 4.0
points:
- {name: stuck}
- {name: fine, overrides: {desired_force: -10.0, simulation_duration: 0.3}}
"""))
    # 'fine' is short and its limit wide: when the scheduler had queued it behind the
    # stuck point, it runs again on the restarted worker, whose first point pays the
    # process's first build (CI: a 2 s limit failed it at 2.9 s)
    stuck = study.points[0].id
    client.run(_hang_the_build_of, str(tmp_path / "out" / "runs" / stuck))
    pids = set(client.run(os.getpid).values())
    try:
        outcome = run_study(study, tmp_path / "out", client, progress=False)
    finally:
        client.run(_unhang)
    rows = {r["label"]: r for r in ResultsTable(tmp_path / "out").rows}
    assert outcome.ran == 2 and not outcome.stopped
    assert rows["stuck"]["status"] == "failed"
    assert "past its hard limit of 7 s" in rows["stuck"]["reason"]
    assert "its worker process was stopped and restarted" in rows["stuck"]["reason"]
    assert rows["stuck"]["wall_s"] >= runner.hard_stop_after(4.0)
    assert rows["fine"]["status"] == "completed", (rows["fine"]["reason"],
                                                   rows["fine"]["wall_s"])
    assert not (tmp_path / "out" / "runs" / stuck / "metrics.json").exists()
    gone = [pid for pid in pids if not psutil.pid_exists(pid)]
    assert len(gone) == 1, pids
    client.wait_for_workers(2, timeout=60)          # the module's other tests use both


@pytest.mark.serial          # a Dask cluster of its own; time limits
def test_the_same_point_in_two_studies_of_one_session_runs_in_each(tmp_path, client):
    """Each submission has a key of its own: with the point's id as the key, a second
    study holding the same point, in the same client session while the first one's
    future was still held, got the first one's row back from the scheduler, and its
    folder stayed empty."""
    study = load_study(study_file(tmp_path, BASE.replace('"simulation_duration": 2.5',
                                                         '"simulation_duration": 0.3')))
    held = []
    run_study(study, tmp_path / "one", client, progress=False,
              on_submit=lambda point_id, future: held.append(future))
    run_study(study, tmp_path / "two", client, progress=False)
    # the runner released every row it collected, though on_submit's list still holds
    # the futures: a worker restarted later (a hard stop) cannot make the scheduler run
    # one of these points again
    held_keys = {future.key for future in held}
    assert not held_keys & {key for keys in client.has_what().values() for key in keys}
    (point,) = study.points
    for folder in ("one", "two"):
        metrics = tmp_path / folder / "runs" / point.id / "metrics.json"
        assert metrics.exists(), folder
        (row,) = ResultsTable(tmp_path / folder).rows
        assert row["sim_time_s"] == json.loads(metrics.read_text())["sim_time_s"]


@pytest.mark.serial          # a Dask cluster of its own; time limits
def test_a_stopped_study_resumes_where_it_stopped(tmp_path):
    """SIGINT while the study runs: exit 130, every finished point has its row (and only
    those); the same command again runs only the rest and leaves the finished runs as
    they were."""
    # eight points, so that the signal, sent once the first row is written, finds
    # several still to run however the points' ends bunch up (with four, a CI run once
    # saw the study finish first: exit 1)
    path = study_file(tmp_path, FOUR.replace("surface.stiffness: [5000.0, 20000.0]",
                                             "surface.stiffness: [5000.0, 10000.0, "
                                             "20000.0, 40000.0]"))
    total = 8
    out = tmp_path / "out"
    command = [sys.executable, str(STUDY_SCRIPT), str(path), "--out", str(out),
               "--workers", "2", "--quiet"]
    first = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and first.poll() is None:
        if (out / "results.csv").exists():
            break
        time.sleep(0.1)
    first.send_signal(signal.SIGINT)
    stdout, stderr = first.communicate(timeout=120)
    assert first.returncode == 130, stdout[-1000:] + stderr[-2000:]
    finished = pd.read_csv(out / "results.csv", dtype={"id": str})
    assert 1 <= len(finished) < total
    assert set(finished["status"]) == {"completed"}
    stamps = {i: (out / "runs" / i / "metrics.json").stat().st_mtime_ns
              for i in finished["id"]}
    second = subprocess.run(command, capture_output=True, text=True, timeout=300)
    table = pd.read_csv(out / "results.csv")
    assert len(table) == total
    # Exit 0 only if every point passed its criteria (the -10 N points touch down later
    # than pass_if's 2 s, so this study has failures).
    assert second.returncode == (0 if table["passed"].all() else 1), second.stderr[-2000:]
    assert f"ran {total - len(finished)}, skipped {len(finished)}" in second.stdout
    assert all((out / "runs" / i / "metrics.json").stat().st_mtime_ns == stamp
               for i, stamp in stamps.items())


def test_a_noisy_point_repeats_whatever_ran_before_it_in_the_process(tmp_path):
    """A worker runs many points: the sensor's noise of a scenario is the same on the
    second run in one process as on the first (run_simulation seeds every run's random
    state), so a point's row depends on its scenario alone."""
    import io

    from tjhic_drake.run.execute import execute_run
    from tjhic_drake.run.signal_log import load_log

    text = ("{simulation_duration: 0.3, visualization: {enabled: false}, station: "
            "{force_sensor: {noise_std: [0.2, 0.2, 0.2, 0.002, 0.002, 0.002]}}}")
    readings = []
    for i in range(2):
        scenario = load_scenario(ROOT / "diagrams" / "simulation_surface_cleaning.scenario.yaml",
                                 "simulation_surface_cleaning", text)
        execute_run(scenario, tmp_path / str(i), progress=False, stream=io.StringIO())
        readings.append(load_log(tmp_path / str(i) / "log.npz")[0]["F_e"])
    assert np.std(readings[0][:, 2]) > 0.1                      # it is noisy
    np.testing.assert_array_equal(readings[0], readings[1])


@pytest.fixture
def drawn(monkeypatch):
    """The matplotlib Figures saved while the test runs, in order."""
    from matplotlib.figure import Figure

    figures = []
    original = Figure.savefig

    def keep(self, *args, **kwargs):
        figures.append(self)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", keep)
    return figures


def test_figures_of_a_study_swept_over_names_draw_a_bar_per_name(tmp_path, drawn):
    """A study of cases alone sweeps the column ``case`` (names, not numbers): one bar
    per completed case, at its metric's value, in the table's order; a case and a number
    make a heat map labelled with both (the runner drew nothing of the kind before: it
    raised converting the names to numbers, after every point had run)."""
    from tjhic_drake.studies.figures import draw_study_figures

    frame = pd.DataFrame({"case": ["rediestro_3ms", "panda_4ms", "xarm7_2ms", "ur5"],
                          "status": ["completed"] * 3 + ["failed"],
                          "position_error_max_m": [1e-4, 1.6e-3, 1.8e-3, None],
                          "desired_force": [-10.0, -30.0, -10.0, -30.0]})
    (bars,) = draw_study_figures(frame, ["case"], ["position_error_max_m"], tmp_path / "one")
    (grid,) = draw_study_figures(frame, ["case", "desired_force"],
                                 ["position_error_max_m"], tmp_path / "two")
    assert bars.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and grid.stat().st_size > 0
    ax = drawn[0].axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["rediestro_3ms", "panda_4ms",
                                                           "xarm7_2ms"]
    assert [p.get_height() for p in ax.patches] == pytest.approx([1e-4, 1.6e-3, 1.8e-3])
    heat = drawn[1].axes[0]
    assert [t.get_text() for t in heat.get_xticklabels()] == ["rediestro_3ms",
                                                             "panda_4ms", "xarm7_2ms"]
    assert [t.get_text() for t in heat.get_yticklabels()] == ["-30", "-10"]
    # the unit is named, and one cell 16-18 times the rest fits a linear scale from
    # the data's least to its most (LOG_SPREAD 20)
    assert heat.images[0].colorbar.ax.get_ylabel() == "position_error_max_m (m)"
    assert heat.images[0].norm.vmin == pytest.approx(1e-4)
    assert heat.images[0].norm.vmax == pytest.approx(1.8e-3)
    assert ax.get_ylabel() == "position_error_max_m (m)"


def test_a_heat_map_whose_values_spread_over_decades_has_a_logarithmic_scale(tmp_path,
                                                                            drawn):
    """One cell 1000 times the others: a logarithmic colour scale from the least to the
    most value, so the others are told apart (on a linear one, all but that cell would
    sit in the bottom 0.3 % of it); the colour bar names the unit."""
    from matplotlib.colors import LogNorm
    from tjhic_drake.studies.figures import draw_study_figures

    frame = pd.DataFrame({"a": [1.0, 1.0, 2.0, 2.0], "b": [10.0, 20.0, 10.0, 20.0],
                          "status": ["completed"] * 4,
                          "force_error_steady_max_N": [0.001, 0.002, 0.004, 1.0]})
    draw_study_figures(frame, ["a", "b"], ["force_error_steady_max_N"], tmp_path)
    image = drawn[0].axes[0].images[0]
    assert isinstance(image.norm, LogNorm)
    assert (image.norm.vmin, image.norm.vmax) == pytest.approx((0.001, 1.0))
    # the two smallest cells are a tenth of the scale apart, not 0.1 % of it
    assert image.norm(0.002) - image.norm(0.001) == pytest.approx(np.log10(2) / 3)
    assert image.colorbar.ax.get_ylabel() == "force_error_steady_max_N (N)"


@pytest.mark.parametrize("text,words", [
    ("grid: {desired_force: [" + ", ".join(["-10.0"] * 1000) + "], surface.stiffness: ["
     + ", ".join(str(1000.0 + i) for i in range(1000)) + "]}\n", ["1,000,000 points", "grid"]),
    ("random: {samples: 1000000000, fields: {desired_force: {uniform: [-40, -5]}}}\n",
     ["random.samples", "1,000,000,000 points"]),
    ("cases: [" + ", ".join(f"{{name: c{i}}}" for i in range(200)) + "]\ngrid: "
     "{surface.stiffness: [" + ", ".join(str(1000.0 + i) for i in range(200)) + "]}\n",
     ["cases x grid", "40,000 points (200 cases x 200 grid points)"]),
    ("grid: {}\n", ["grid", "is empty"]),
    # criteria values, pass_if_by and metrics names: each ran every point first, then
    # died on a TypeError, failed every point, or applied nothing, exit 0
    ("grid: {desired_force: [-10.0]}\npass_if: {position_error_max_m: {max: a}}\n",
     ["pass_if.position_error_max_m.max", "finite number"]),
    ("grid: {desired_force: [-10.0]}\npass_if: {position_error_max_m: {max: .nan}}\n",
     ["pass_if.position_error_max_m.max", "finite number"]),
    ("grid: {desired_force: [-10.0]}\npass_if: {position_error_max_m: {equals: small}}\n",
     ["pass_if.position_error_max_m.equals", "is a number"]),
    ("grid: {desired_force: [-10.0]}\npass_if_by: [nosuchcol]\n",
     ["pass_if_by[0]", "no column", "desired_force"]),
    ("grid: {desired_force: [-10.0]}\npass_if_by: [desired_force]\ncriteria: {x: {status: "
     "completed}}\n", ["pass_if_by", "no criteria set for any point", "'-10'",
                        "criteria has x"]),
    ("grid: {desired_force: [-10.0]}\nmetrics: [nosuch_metric]\n", ["metrics[0]",
                                                                    "nosuch_metric"]),
    ("random: {samples: 2, fields: {desired_force: {uniform: [-10, -20]}}}\n",
     ["random.fields.desired_force.uniform", "low < high"]),
    ("time_limit: .inf\n", ["time_limit", "finite"]),
    ("time_limit: 1e-9\n", ["time_limit", "YAML reads 1e-9 as text"]),
    ("grid: {desired_force: [-10.0, -20.0]}\npass_if: {contact_tme_s: {max: 2.0}}\n",
     ["pass_if.contact_tme_s", "did you mean contact_time_s"]),
    ("grid: {desired_force: [-10.0, -20.0]}\npass_if: {status: complete}\n",
     ["pass_if.status", "completed, aborted, failed"]),
])
def test_unbounded_or_mistyped_studies_are_refused_before_any_point_resolves(
        tmp_path, text, words):
    """Sizes counted from the axes' lengths (a 10⁶ grid, 10⁹ samples: refused at once,
    not after resolving), an empty grid, a misspelled criterion, a status no point has."""
    with pytest.raises(ConfigurationError) as caught:
        load_study(study_file(tmp_path, BASE + text))
    assert all(w in str(caught.value) for w in words), str(caught.value)


def test_random_draws_that_coincide_are_one_point(tmp_path):
    """choice over two values, 6 samples: the draws repeat, as they will; the study holds
    each distinct scenario once (2 points), not a refusal."""
    study = load_study(study_file(tmp_path, BASE + (
        "random: {samples: 6, seed: 1, fields: {desired_force: {choice: [-10.0, -20.0]}}}\n")))
    assert sorted(p.fields["desired_force"] for p in study.points) == [-20.0, -10.0]


def test_the_doc_table_shows_grid_values_as_text():
    """Grid values reach --doc's Markdown as text: HTML escaped (an <img onerror> is
    not markup), a | escaped (it does not split the cell): each row keeps its cells."""
    from tjhic_drake.studies.summary import markdown_table

    frame = pd.DataFrame({"id": ["a", "b"], "what": ["<img src=x onerror=alert(1)>", "a|b"],
                          "status": ["completed"] * 2, "passed": [True, True]})
    table = markdown_table(frame, ["what"], [])
    assert "<img" not in table and "&lt;img src=x onerror=alert(1)&gt;" in table
    rows = table.splitlines()[2:]
    # three cells each: what, status, result (an escaped | splits none)
    assert all(len(re.split(r"(?<!\\)\|", row.strip("|"))) == 3 for row in rows), rows
    # a study of listed points: the rows are told apart by their names, escaped too
    named = pd.DataFrame({"id": ["a", "b"], "label": ["<b>x</b>|", "plain"],
                          "status": ["completed"] * 2, "passed": [True, False],
                          "failed": ["[]", '["contact_time_s"]']})
    table = markdown_table(named, [], [])
    assert table.splitlines()[0] == "| point | status | result |"
    assert "| &lt;b&gt;x&lt;/b&gt;\\| | completed | pass |" in table, table
    assert "| plain | completed | **fail** (contact\\_time\\_s) |" in table, table


def test_a_hard_stop_resubmits_the_other_points_on_the_worker_it_restarts():
    """The runner's _overdue, on a scheduler (a stand-in here) that had given the stuck
    point's worker another point too: the stuck one is cancelled and failed, its worker
    restarted, and the other one is cancelled and handed back to be submitted again,
    not failed (CI once saw it failed as if it had killed the worker: allowed-failures
    0 makes a restarted worker's points KilledWorker)."""
    from types import SimpleNamespace

    from tjhic_drake.studies import runner

    cancelled, restarted = [], []

    class Scheduler:
        def processing(self):
            return {"w1": ["stuck", "other"], "w2": ["fine"]}

        def cancel(self, futures):
            cancelled.append(futures)

        def restart_workers(self, workers, timeout, raise_for_error):
            restarted.extend(workers)
            return {worker: "OK" for worker in workers}

    point = SimpleNamespace(id="p")
    submitted = {key: (point, 0.0, f"future of {key}") for key in ("stuck", "other",
                                                                     "fine")}
    started = {"stuck": 0.0, "other": 99.0, "fine": 99.0}
    stops, bystanders = runner._overdue(Scheduler(), submitted, started, 10.0, 100.0)
    assert [stop.key for stop in stops] == ["stuck"]
    assert "past its hard limit of 10 s" in stops[0].row["reason"]
    assert bystanders == ["other"] and restarted == ["w1"]
    assert cancelled == ["future of stuck", ["future of other"]]


def test_a_grid_of_per_joint_lists_is_checked_against_the_arm_before_anything_runs(
        tmp_path):
    """A grid over controller.atjcm.K_p lists of the wrong length ran every point to a
    failed row, exit 1 (a main run refuses it at load, exit 2): each point's per-joint
    lists are checked against its arm's model as the study loads, one model per arm."""
    text = BASE + ("grid: {controller.atjcm.K_p: [[1000, 1000, 1000, 50, 50, 50, 10], "
                   "[1000, 1000, 1000, 50, 50, 50]]}\n")
    with pytest.raises(ConfigurationError) as error:
        load_study(study_file(tmp_path, text))
    assert error.value.field == "controller.atjcm.K_p"
    assert "must have 7 entries" in str(error.value) and "point" in str(error.value)
    good = BASE + ("grid: {controller.atjcm.K_p: [[1000, 1000, 1000, 50, 50, 50, 10], "
                   "[2000, 2000, 2000, 50, 50, 50, 10]]}\n")
    assert len(load_study(study_file(tmp_path, good, "good.yaml")).points) == 2
