"""Bad input gets one clear, named error before anything runs.

Each case runs a diagram script's entry point in-process with a bad --scenario_text (or
--out) and checks: exit status 2, one message on stderr naming the field, the bad value
and what would be valid, and no traceback. Two cases also go through a real subprocess,
with and without --debug.
"""

import subprocess
import sys

import pytest

from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import run_script

MAIN = "simulation_surface_cleaning"

# (case, --scenario_text, words the message must contain)
CASES = [
    ("misspelled field", "{desierd_force: -20}", ["desierd_force", "did you mean desired_force"]),
    ("unknown nested field", "{surface: {stifness: 100}}",
     ["surface.stifness", "is not a field of surface", "stiffness"]),
    ("non-positive gain", "{controller: {atjcm: {K_v: [35, 35, 0, 25, 20, 15, 5]}}}",
     ["controller.atjcm.K_v", "positive"]),
    ("gain of the wrong size", "{controller: {atjcm: {K_p: [650, 650, 650]}}}",
     ["controller.atjcm.K_p", "7 entries"]),
    ("damping compensation of the wrong size",
     "{controller: {atjcm: {joint_damping_compensation: [1.0, 0.5, 0.5]}}}",
     ["controller.atjcm.joint_damping_compensation", "1 entry", "7 (one per joint)"]),
    ("damping compensation above 1",
     "{controller: {atjcm: {joint_damping_compensation: [2.0]}}}",
     ["controller.atjcm.joint_damping_compensation[0]", "[0.0, 1.0]"]),
    ("non-positive impedance", "{controller: {hicm: {B_force: [450, 450, -1, 450, 450, 450]}}}",
     ["controller.hicm.B_force", "positive"]),
    ("negative schedule knee", "{controller: {hicm: {force_damping_below: -1}}}",
     ["controller.hicm.force_damping_below", ">= 0", "0: Table 1's B_force always"]),
    ("infinite schedule knee", "{controller: {hicm: {force_damping_below: .inf}}}",
     ["controller.hicm.force_damping_below", "finite"]),
    ("S not 0/1", "{task: {selection: [{start_time: 0, S: [1, 1, 0.5, 1, 1, 1]}]}}",
     ["task.selection[0].S", "1 (position-controlled) or 0"]),
    ("waypoint out of reach", "{task: {waypoints: [{time: 0}, {time: 5, offset: [2, 0, 0]}]}}",
     ["task.waypoints[1]", "beyond its reach"]),
    ("first waypoint is not the start", "{task: {waypoints: [{time: 0, position: [0.5, 0.2, 0.3]}]}}",
     ["task.waypoints[0].position", "jump at start", "Leave position out"]),
    ("first orientation is not the start", "{task: {waypoints: [{time: 0, rpy_deg: [180, 0, 30]}]}}",
     ["task.waypoints[0].rpy_deg", "jump at start"]),
    ("control period not a multiple of the step", "{controller: {control_period: 0.0015}}",
     ["controller.control_period", "0.0015", "whole multiple"]),
    ("singular augmented Jacobian at start",
     "{controller: {additional_tasks: [!FramePositionTask {frame: 'eraser_pad::pad_contact', "
     "axis: [0, 0, 1]}]}}",
     ["controller.additional_tasks", "singular", "σ_min"]),
    ("endless run without --live", "{simulation_duration: .inf}",
     ["simulation_duration = inf", "finite", "--live"]),
    ("live force limits upside down", "{live: {force_limits: [0, -40]}}",
     ["live.force_limits", "lowest < highest <= 0"]),
    ("live poll period not positive", "{live: {poll_period: 0}}",
     ["live.poll_period", "positive"]),
    ("live switch neither force nor position", "{task: {selection_changes: [[1.0, 0.5]]}}",
     ["task.selection_changes[0][1]", "must be 0"]),
    ("live target change ending before it starts",
     "{task: {target_changes: [[2.0, 1.0, 0.01, 0.0, 0.0]]}}",
     ["task.target_changes[0][1]", ">= its t_start"]),
    ("live force change pulls away", "{task: {force_changes: [[1.0, -20.0], [2.0, 5.0]]}}",
     ["task.force_changes", "every F must be <= 0"]),
    ("desired force pulls away", "{desired_force: 5.0}",
     ["desired_force", "5.0", "must be negative"]),
    ("non-positive surface stiffness", "{surface: {stiffness: -100}}",
     ["surface.stiffness", "-100", "positive"]),
    ("surface too soft for the pad", "{surface: {stiffness: 300}}",
     ["surface.stiffness", "too soft", "at least"]),
    ("bad duration", "{simulation_duration: 0}", ["simulation_duration", "positive"]),
    ("initial position of the wrong size", "{initial_position: [0, 0, 0]}",
     ["initial_position", "7 finite joint angles"]),
]


def run(capsys, *argv):
    with pytest.raises(SystemExit) as exit_info:
        run_script(MAIN, "test", MAIN, list(argv))
    out, err = capsys.readouterr()
    return exit_info.value.code, out, err


@pytest.mark.parametrize("case,text,words", CASES, ids=[c[0] for c in CASES])
def test_bad_scenario_is_one_named_message(case, text, words, capsys, tmp_path):
    code, out, err = run(capsys, "--scenario_text", text, "--out", str(tmp_path))
    assert code == 2, (out, err)
    message = err.strip().splitlines()[0]
    assert message.startswith("error: ")
    for word in words:
        assert word in message, (word, message)
    assert "Traceback" not in err
    assert not (tmp_path / "metrics.json").exists()  # nothing ran


def test_unwritable_output_folder(capsys, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    code, out, err = run(capsys, "--out", str(blocker / "run"))
    assert code == 2
    assert "--out" in err and "has a file where its path needs a folder" in err
    assert "Traceback" not in err


def test_script_prints_one_line_and_exits_2_and_debug_shows_the_traceback(tmp_path):
    command = [sys.executable, str(DIAGRAMS_DIR / f"{MAIN}.py"), "--out", str(tmp_path),
               "--scenario_text", "{desired_force: 5.0}"]
    plain = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert plain.returncode == 2
    assert "Traceback" not in plain.stderr
    assert plain.stderr.startswith("error: desired_force = 5.0: must be negative")
    debug = subprocess.run(command + ["--debug"], capture_output=True, text=True,
                           timeout=300)
    assert debug.returncode == 2
    assert "Traceback" in debug.stderr and "ConfigurationError" in debug.stderr
