"""A run that goes wrong stops safely and keeps everything.

Each case makes a short run go wrong in one way and checks what was written: metrics.json
with status "aborted" and a reason naming the cause, the log up to that moment, the
figures and (where visualization is on) the recording.
"""

import io
import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from tjhic_drake.run.cli import DIAGRAMS_DIR
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus

from tjhic_drake.run.execute import build_run, execute_run, write_results
from tjhic_drake.run.simulate import run_simulation
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.run.signal_log import load_log

SLIDE = "experiment_surface_cleaning"   # touches the table at about 1.8 s
MAIN = "simulation_surface_cleaning"    # descends from 0.52 m at 44 mm/s


def load(name, text, duration, visualization):
    return load_scenario(
        DIAGRAMS_DIR / f"{name}.scenario.yaml", name,
        f"{{simulation_duration: {duration}, visualization: {{enabled: "
        f"{'true' if visualization else 'false'}}}, {text}}}")


def run(tmp_path, name, text, duration=4.0, visualization=False):
    scenario = load(name, text, duration, visualization)
    metrics = execute_run(scenario, tmp_path, progress=False, stream=io.StringIO())
    assert metrics == json.loads((tmp_path / "metrics.json").read_text())
    log, _ = load_log(tmp_path / "log.npz")
    return metrics, log


def check_aborted(metrics, log, words, before):
    assert metrics["status"] == "aborted"
    for word in words:
        assert word in metrics["reason"], metrics["reason"]
    assert metrics["sim_time_s"] < before
    # The log runs up to the stop (one logging period at most short of it).
    assert log["t"].size > 0
    assert abs(log["t"][-1] - metrics["sim_time_s"]) <= 0.0105


def run_broken(tmp_path, break_it, duration=4.0, visualization=False):
    """The sliding experiment, run through the public pieces (build_run, a Simulator,
    run_simulation, write_results) with ``break_it(run, simulator)`` applied at 0.5 s,
    as a fault would strike in the middle of a run."""
    run = build_run(load(SLIDE, "", duration, visualization))
    simulator = Simulator(run.diagram)
    simulator.Initialize()
    if run.visualization is not None:
        run.visualization.start_recording()
    simulator.AdvanceTo(0.5)
    break_it(run, simulator)
    status, simulator = run_simulation(run.diagram, duration, simulator=simulator,
                                       progress=False)
    metrics = write_results(run, simulator.get_context(), status, tmp_path,
                            stream=io.StringIO())
    assert metrics == json.loads((tmp_path / "metrics.json").read_text())
    log, _ = load_log(tmp_path / "log.npz")
    return metrics, log


def corrupt_the_reference(run, simulator):
    """NaN in the HICM's state, as a broken upstream computation would leave it."""
    hicm = run.controller.GetSubsystemByName("HICM")
    context = hicm.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    context.SetDiscreteState(0, np.full(12, np.nan))   # Δ, Δ̇


def test_nan_command_stops_the_run_and_the_recording_is_kept(tmp_path):
    metrics, log = run_broken(tmp_path, corrupt_the_reference, visualization=True)
    check_aborted(metrics, log, ["ATJCM", "non-finite torque"], 1.0)
    assert metrics["sim_time_s"] == pytest.approx(0.5, abs=0.0015)
    assert np.all(np.isfinite(log["q"]))        # the NaN never reached the arm
    assert (tmp_path / "recording.html").stat().st_size > 1e6
    assert (tmp_path / "figures" / "fig8_force.png").exists()


def test_exception_inside_the_simulation(tmp_path):
    def raise_later(run, simulator):
        def monitor(context):
            if context.get_time() > 0.7:
                raise ZeroDivisionError("broken")
            return EventStatus.Succeeded()
        simulator.set_monitor(monitor)

    metrics, log = run_broken(tmp_path, raise_later)
    check_aborted(metrics, log, ["ZeroDivisionError", "broken"], 1.0)


def test_contact_force_beyond_the_limit(tmp_path):
    metrics, log = run(tmp_path, SLIDE, "watchdog: {max_contact_force: 5.0}")
    check_aborted(metrics, log, ["contact force", "max_contact_force = 5.0"], 4.0)
    assert metrics["contact_time_s"] is not None
    # It stopped within one watchdog period of the force first exceeding the limit.
    first_over = log["t"][np.argmax(np.linalg.norm(log["f_contact"], axis=1) > 5.0)]
    assert metrics["sim_time_s"] - first_over <= 0.02 + 1e-9


def test_a_force_limit_scaled_to_the_desired_force(tmp_path):
    """watchdog.max_force_ratio 0.25 on the sliding experiment (F_d −20 N): the limit is
    5 N, a quarter of |F_d|, below max_contact_force, and the run stops within one
    watchdog period of the force first passing it, naming the ratio."""
    metrics, log = run(tmp_path, SLIDE, "watchdog: {max_force_ratio: 0.25}")
    check_aborted(metrics, log, ["contact force", "max_force_ratio = 0.25",
                                 "|F_d| 20 N"], 4.0)
    first_over = log["t"][np.argmax(np.linalg.norm(log["f_contact"], axis=1) > 5.0)]
    assert metrics["sim_time_s"] - first_over <= 0.02 + 1e-9


def test_joint_at_its_limit(tmp_path):
    text = ("task: {waypoints: [{time: 0}, {time: 0.3, offset: [0.3, 0.0, 0.0]}]}, "
            "controller: {atjcm: {K_p: [4000, 4000, 4000, 900, 900, 900, 400], "
            "sigma: [50, 50, 50, 60, 60, 60, 100]}}")
    metrics, log = run(tmp_path, MAIN, text, duration=1.0)
    check_aborted(metrics, log, ["joint", "reached its limit"], 1.0)


def test_near_singular_augmented_jacobian_for_too_long(tmp_path):
    metrics, log = run(tmp_path, SLIDE,
                       "watchdog: {min_sigma: 10.0, singular_duration: 0.05}")
    check_aborted(metrics, log, ["near singular", "singular_duration = 0.05"], 0.2)


def test_end_effector_leaves_the_workspace(tmp_path):
    metrics, log = run(tmp_path, MAIN,
                       "watchdog: {workspace_min: [-1.5, -1.5, 0.45]}", duration=3.0)
    check_aborted(metrics, log, ["left the workspace box"], 3.0)
    assert log["X"][-1, 2] < 0.46


def test_ctrl_c_still_writes_everything(tmp_path):
    """SIGINT to the main script while it simulates: exit status 1, status aborted with
    the reason, log, figures and recording up to that moment."""
    process = subprocess.Popen(
        [sys.executable, str(DIAGRAMS_DIR / f"{MAIN}.py"), "--out", str(tmp_path),
         "--scenario_text", "{simulation_duration: 60}"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while not (tmp_path / "diagram.dot").exists() and time.time() < deadline:
        time.sleep(0.2)   # the diagram is written just before the simulation starts
    time.sleep(3.0)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=120)
    assert process.returncode == 1, err
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["status"] == "aborted"
    assert "Ctrl-C" in metrics["reason"]
    assert 0 < metrics["sim_time_s"] < 60
    log, _ = load_log(tmp_path / "log.npz")
    assert abs(log["t"][-1] - metrics["sim_time_s"]) <= 0.0105
    assert (tmp_path / "recording.html").stat().st_size > 1e6
    assert "status: aborted" in out
