"""The mount check (tjhic_drake.run.checks._check_mount): a pad whose face does not point
out along the flange's axis, or (with task.face_surface off) does not face the surface
at the start, is refused before anything runs, with the angle and the arm.mount_offset
that fixes it; that suggestion, pasted, passes. The flange's axis is measured here from
MultibodyPlant by a finite difference (turning the last joint a little and taking the
axis of the pad's rotation), not from the joint's declared axis the check reads."""

import re
import subprocess
import sys

import numpy as np
import pytest

from tjhic_drake.errors import ConfigurationError
from tjhic_drake.run.checks import check_scenario_against_arm
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import task_frame
from tjhic_drake.run.scenario import apply_overrides, load_scenario
from tjhic_drake.task_space import rotation_log

MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"


def check(scenario):
    arm = scenario.arm_model()
    check_scenario_against_arm(scenario, arm, task_frame(scenario, arm))


def measured_flange_angle_deg(scenario) -> float:
    """The angle between the pad's z axis and the axis the pad turns about when the last
    joint turns by 1e-6 rad (its sign: out of the wrist, along the pad's offset from
    the axis' line being no help, the unsigned angle)."""
    arm = scenario.arm_model()
    plant, E = arm.plant, arm.end_effector_frame
    context = plant.CreateDefaultContext()
    q = np.asarray(scenario.initial_position, dtype=float)
    plant.SetPositions(context, q)
    R0 = plant.CalcRelativeTransform(context, plant.world_frame(), E).rotation().matrix()
    q1 = q.copy()
    q1[-1] += 1e-6
    plant.SetPositions(context, q1)
    R1 = plant.CalcRelativeTransform(context, plant.world_frame(), E).rotation().matrix()
    axis = rotation_log(R1 @ R0.T)
    axis /= np.linalg.norm(axis)
    return float(np.degrees(np.arccos(abs(axis @ R0[:, 2]))))


TURNED = "{arm: {mount_offset: {rotation: !Rpy {deg: [90.0, 0.0, 0.0]}}}}"


def test_a_pad_turned_off_the_flange_axis_is_refused_with_the_offset_that_fixes_it():
    """The Panda's pad turned 90 deg about x: the measured angle is 90 deg, the check
    says 90 and refuses on arm.mount_offset; its suggested offset, pasted, measures
    under 1e-6 deg and passes; the shipped mount measures 0 and passes."""
    shipped = load_scenario(MAIN, "panda")
    assert measured_flange_angle_deg(shipped) < 1e-3
    check(shipped)
    turned = apply_overrides(shipped, TURNED)
    assert measured_flange_angle_deg(turned) == pytest.approx(90.0, abs=1e-3)
    with pytest.raises(ConfigurationError) as caught:
        check(turned)
    message = str(caught.value)
    assert caught.value.field == "arm.mount_offset"
    assert "points 90 deg from the flange's axis" in message
    suggestion = re.search(r"(arm: \{mount_offset: .*\}\}\})", message).group(1)
    fixed = apply_overrides(turned, "{" + suggestion + "}")
    assert measured_flange_angle_deg(fixed) < 1e-3
    check(fixed)
    # a pad meant to sit at an angle: the tolerance says so
    check(apply_overrides(turned, "{arm: {mount_tolerance_deg: 95.0}}"))


def test_with_face_surface_off_a_start_that_does_not_face_the_surface_is_refused():
    """The Panda's wrist joint 6 turned by 0.8 rad at the start tilts the pad by about
    46 deg from the table's inward normal (measured here): refused on
    initial_position with task.face_surface false, allowed with it true (the CTGM turns
    the pad first)."""
    scenario = load_scenario(MAIN, "panda")
    q = list(scenario.initial_position)
    q[5] += 0.8
    tilted = apply_overrides(scenario, f"{{initial_position: {q}}}")
    arm = tilted.arm_model()
    plant = arm.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, np.asarray(q))
    z = plant.CalcRelativeTransform(context, plant.world_frame(),
                                    arm.end_effector_frame).rotation().col(2)
    angle = np.degrees(np.arccos(z @ np.array([0.0, 0.0, -1.0])))
    assert angle > 40.0
    check(tilted)                          # face_surface: true (the default)
    with pytest.raises(ConfigurationError) as caught:
        check(apply_overrides(tilted, "{task: {face_surface: false}}"))
    assert caught.value.field == "initial_position"
    assert f"points {angle:.0f} deg from the surface" in str(caught.value)


def test_the_diagram_script_refuses_a_turned_pad_in_one_line_with_exit_2(tmp_path):
    result = subprocess.run(
        [sys.executable, str(DIAGRAMS_DIR / "simulation_surface_cleaning.py"),
         "--scenario_name", "panda", "--scenario_text", TURNED, "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=300)
    assert result.returncode == 2, result.stderr
    errors = [line for line in result.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and "arm.mount_offset" in errors[0]
    assert "!Rpy" in errors[0]


Z1 = """
z1:
  arm:
    model: package://example-robot-data/robots/z1_description/urdf/z1.urdf
    mount_link: link06
    locked_joints: [jointGripper]
  station: {robot_model: z1}
  directives:
  - add_model: {name: table, file: package://tjhic_drake/table/table_plane.sdf}
  - add_weld: {parent: world, child: table::table_top, X_PC: {translation: [0.4, 0, 0]}}
  initial_position: [0.0, 1.0, -1.0, 0.0, 0.0, 0.0]
"""


def test_a_pad_beside_the_flange_axis_is_told_by_the_joint_before_it(tmp_path):
    """The Unitree Z1's link06 has its origin on joint 6's axis (x) and its z across it,
    so the pad hangs from the axis' side, not along it: the side is told by joint 5,
    behind joint 6 along −x, and the pad is refused at 90 deg; the suggested offset
    turns it to measure under 1e-3 deg and passes."""
    path = tmp_path / "z1.scenario.yaml"
    path.write_text(Z1)
    scenario = load_scenario(path, "z1")
    assert measured_flange_angle_deg(scenario) == pytest.approx(90.0, abs=1e-3)
    with pytest.raises(ConfigurationError) as caught:
        check(scenario)
    assert caught.value.field == "arm.mount_offset"
    suggestion = re.search(r"(arm: \{mount_offset: .*\}\}\})", str(caught.value)).group(1)
    fixed = apply_overrides(scenario, "{" + suggestion + "}")
    assert measured_flange_angle_deg(fixed) < 1e-3
    check(fixed)


def test_a_start_on_a_joint_limit_is_refused_before_the_watchdog_stops_it_at_t_0():
    """The Panda's joint 4 put on its upper limit: refused on initial_position, naming
    the joint and the watchdog's tolerance; 0.01 rad inside it is accepted."""
    scenario = load_scenario(MAIN, "panda")
    arm = scenario.arm_model()
    upper = arm.plant.GetPositionUpperLimits()
    q = list(scenario.initial_position)
    q[3] = float(upper[3])
    with pytest.raises(ConfigurationError) as caught:
        check(apply_overrides(scenario, f"{{initial_position: {q}}}"))
    assert caught.value.field == "initial_position"
    assert "joint 4" in str(caught.value) and "watchdog.joint_limit_tolerance" in str(
        caught.value)
    q[3] = float(upper[3]) - 0.01
    check(apply_overrides(scenario, f"{{initial_position: {q}}}"))
