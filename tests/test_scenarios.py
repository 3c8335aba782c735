"""Every scenario file runs (shortened to a few seconds past first contact) and obeys
the physics it is meant to show; the diagram scripts work from the command line."""

import io
import json
import subprocess
import sys

import numpy as np
import pytest

from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import execute_run
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.run.signal_log import SIGNALS, load_log

# scenario name → simulated seconds: a few seconds past first contact.
SHORT_RUNS = {
    "simulation_surface_cleaning": 13.0,   # contact near 10.7 s (0.45 m approach)
    "experiment_force_regulation": 12.0,   # contact near 6.8 s, F_d constant from 10 s
    "experiment_surface_cleaning": 26.0,   # contact near 2.5 s; sliding from 20 s
}


_RUNS = {}


def _short_run(name, tmp_path_factory):
    """Runs scenario ``name`` for SHORT_RUNS[name] seconds, once per test session."""
    if name not in _RUNS:
        scenario = load_scenario(DIAGRAMS_DIR / f"{name}.scenario.yaml", name,
                                 f"{{simulation_duration: {SHORT_RUNS[name]}, "
                                 "visualization: {enabled: false}}")
        out = tmp_path_factory.mktemp(name)
        metrics = execute_run(scenario, out, progress=False, stream=io.StringIO())
        _RUNS[name] = name, scenario, out, metrics
    return _RUNS[name]


@pytest.fixture(scope="module", params=sorted(SHORT_RUNS))
def short_run(request, tmp_path_factory):
    return _short_run(request.param, tmp_path_factory)


def test_run_completes_and_writes_everything(short_run):
    name, scenario, out, metrics = short_run
    assert metrics["status"] == "completed", metrics["reason"]
    for path in ("scenario.yaml", "log.npz", "metrics.json", "diagram.dot"):
        assert (out / path).stat().st_size > 0
    for figure in scenario.figures:
        assert (out / "figures" / f"{figure.name}.png").stat().st_size > 0
    written = json.loads((out / "metrics.json").read_text())
    assert written.keys() == metrics.keys()
    for key, value in metrics.items():
        assert written[key] == (pytest.approx(value) if isinstance(value, float)
                                else value), key
    assert sorted(written["files"]) == sorted(
        str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())
    assert written["files_not_written"] == {}
    log, meta = load_log(out / "log.npz")
    # every signal but the moving task frame's (task.frame surface_normal only)
    assert set(log) == (set(SIGNALS) - {"task_frame"}) | {"t"}
    assert all(meta[name]["units"] for name in log)
    assert log["t"][-1] == pytest.approx(SHORT_RUNS[name], abs=scenario.logging.period)
    for signal in log.values():
        assert np.all(np.isfinite(signal))
    # The written scenario reads back as the one that ran.
    again = load_scenario(out / "scenario.yaml")
    assert again.desired_force == scenario.desired_force
    assert again.initial_position == scenario.initial_position


def test_free_space_approach_then_force_converges_to_F_d(short_run):
    """Before contact F_e = 0 and the reference descends at F_d(t) / B_d (eq. 2); after
    contact the true force converges to F_d (no stiffness on the force axis)."""
    name, scenario, out, metrics = short_run
    log, _ = load_log(out / "log.npz")
    t, f = log["t"], log["f_contact"][:, 2]
    t_contact = metrics["contact_time_s"]
    assert t_contact is not None and t_contact < SHORT_RUNS[name] - 2.0
    before = t < t_contact - 0.5
    assert np.all(np.abs(log["F_e"][before, 2]) < 0.05)
    # Reference speed in free space, once F_d is constant and the M/B transient is over.
    B = scenario.controller.hicm.B_force[2]
    steady = before & (t > scenario.task.force_ramp_time + 0.2)
    if steady.sum() > 10:
        speed = np.gradient(log["X_r"][:, 2], t)[steady]
        np.testing.assert_allclose(speed, log["F_d"][steady, 2] / B, rtol=0.02)
    F_d = scenario.desired_force
    last = t > SHORT_RUNS[name] - 1.0
    np.testing.assert_array_equal(log["F_d"][last, 2], F_d)  # the profile is done
    assert np.max(np.abs(f[last] - F_d)) < 0.02 * abs(F_d)
    assert metrics["force_settle_time_s"] is not None


def test_posture_is_held_and_the_jacobian_keeps_full_rank(short_run):
    name, scenario, out, metrics = short_run
    assert metrics["posture_error_max_rad"] < 5e-3
    assert metrics["sigma_min_min"] > 0.05
    assert metrics["orientation_error_max_rad"] < 0.01


def test_sliding_holds_contact_and_follows_the_path(tmp_path_factory):
    """Experiment 2's slide (from 20 s): the pad stays pressed and on the path."""
    name, scenario, out, metrics = _short_run("experiment_surface_cleaning",
                                              tmp_path_factory)
    log, _ = load_log(out / "log.npz")
    moving = np.linalg.norm(log["Xdot_d"][:, :3], axis=1) > 1e-6
    assert moving.sum() > 100  # it did slide
    assert np.all(log["f_contact"][moving, 2] < -0.5 * abs(scenario.desired_force))
    assert metrics["force_error_moving_rms_N"] < 0.1 * abs(scenario.desired_force)
    assert metrics["position_error_max_m"] < 0.02  # the paper's bound


def test_scenario_text_overrides_the_desired_force(tmp_path):
    """The script, run as a user would: --scenario_text changes F_d and the force settles
    at the new value; exit status 0; metrics.json says so."""
    script = DIAGRAMS_DIR / "experiment_force_regulation.py"
    result = subprocess.run(
        [sys.executable, str(script), "--out", str(tmp_path), "--scenario_text",
         "{desired_force: -6.0, simulation_duration: 12.0, visualization: {enabled: false}}"],
        capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["desired_force_N"] == -6.0
    log, _ = load_log(tmp_path / "log.npz")
    np.testing.assert_allclose(log["f_contact"][-50:, 2], -6.0, atol=0.05)
    assert "force settled" in result.stdout
