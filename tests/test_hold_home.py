"""diagrams/hold_home.py behaves like every script: metrics, log, figures, recording,
watchdog; and a figure that cannot be drawn costs only that figure."""

import io
import json

import numpy as np

from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import build_run, execute_run
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.run.signal_log import load_log

HOLD_HOME = DIAGRAMS_DIR / "hold_home.scenario.yaml"


def test_hold_home_writes_what_every_script_writes(tmp_path):
    """Gravity compensation on the true model holds the arm: the drift X_d − X stays
    within 1 µm and 1 µrad over 1 s (the plant's own friction and rounding only), and
    the run has the watchdog."""
    scenario = load_scenario(HOLD_HOME, "hold_home", "{simulation_duration: 1.0}")
    run = build_run(scenario)
    assert run.diagram.HasSubsystemNamed("watchdog")
    assert run.controller.get_name() == "gravity compensation"
    metrics = execute_run(scenario, tmp_path, progress=False, stream=io.StringIO())
    assert metrics["status"] == "completed" and metrics["files_not_written"] == {}
    written = json.loads((tmp_path / "metrics.json").read_text())
    assert written["position_error_max_m"] < 1e-6
    assert written["orientation_error_max_rad"] < 1e-6
    assert written["desired_force_N"] is None           # it controls no force
    for figure in scenario.figures:
        assert (tmp_path / "figures" / f"{figure.name}.png").stat().st_size > 1000
    assert (tmp_path / "recording.html").stat().st_size > 10_000
    log, _ = load_log(tmp_path / "log.npz")
    # τ = g(q): the commanded torque is what holds the arm still
    assert np.max(np.abs(log["v"])) < 1e-6
    assert np.allclose(log["tau_command"], log["tau_applied"])


def test_a_figure_that_fails_costs_only_itself(tmp_path):
    """A force figure on a run that logs no F_d cannot be drawn: it is reported, and the
    recording, the other figures and metrics.json are all written."""
    scenario = load_scenario(HOLD_HOME, "hold_home", "{simulation_duration: 0.3, "
                             "figures: [{kind: force, name: no_force}, "
                             "{kind: posture, name: q2}]}")
    metrics = execute_run(scenario, tmp_path, progress=False, stream=io.StringIO())
    assert list(metrics["files_not_written"]) == ["figures/no_force.png"]
    assert "KeyError" in metrics["files_not_written"]["figures/no_force.png"]
    assert (tmp_path / "figures" / "q2.png").exists()
    assert not (tmp_path / "figures" / "no_force.png").exists()
    assert (tmp_path / "recording.html").exists()
    assert json.loads((tmp_path / "metrics.json").read_text())["files_not_written"] == \
        metrics["files_not_written"]
