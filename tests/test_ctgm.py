"""CTGM: desired trajectory, force profile and selection, against independent computations."""

import dataclasses

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from tjhic_drake.controller.ctgm import (
    DESIRED,
    DESIRED_SIGNALS,
    CartesianTrajectoryGenerator,
    SelectionSegment,
    TaskConfig,
    Waypoint,
)
from tjhic_drake.errors import ConfigurationError
from tjhic_drake.task_space import pose_parts, pose_vector, rotation_exp, rotation_log

# A start that does not face the table exactly (pitch 0.05 rad): the tests of the path
# turn face_surface off, but for the one that checks it.
X_START = RigidTransform(RollPitchYaw(np.pi, 0.05, 0.3), [0.55, -0.05, 0.45])


def make_dut(task, desired_force=-20.0, targets=(None,), X=X_START, z=(0.0,),
             face_surface=False, R_WC=RotationMatrix()):
    task = dataclasses.replace(task, face_surface=face_surface)
    dut = CartesianTrajectoryGenerator(task, desired_force, targets, R_WC=R_WC)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("X").FixValue(context, pose_vector(X))
    dut.GetInputPort("z").FixValue(context, np.asarray(z, dtype=float))
    dut.ExecuteInitializationEvents(context)
    return dut, context


def sample(dut, context, t):
    """The CTGM's desired values at time t (CartesianTrajectoryGenerator.evaluate)."""
    values = dut.evaluate(dut.plan(context), t)
    return {name: getattr(values, name).copy()
            for name in ("X_d", "Xdot_d", "Xddot_d", "F_d", "S", "z_d")}


SLIDE = TaskConfig(waypoints=[
    Waypoint(time=0.0),
    Waypoint(time=2.0),
    Waypoint(time=6.0, offset=[0.15, 0.0, 0.0], rpy_deg=[180.0, 0.0, 60.0]),
    Waypoint(time=9.0, offset=[-0.05, 0.1, 0.0]),
])


def test_port_sizes():
    dut, _ = make_dut(TaskConfig(), targets=(None, 0.3), z=(0.0, 0.0))
    assert {dut.get_output_port(i).get_name(): dut.get_output_port(i).size()
            for i in range(dut.num_output_ports())} == dict(desired=60, z_d=2)
    assert [(name, DESIRED[name].stop - DESIRED[name].start) for name, _ in
            DESIRED_SIGNALS] == [("X_d", 12), ("Xdot_d", 6), ("Xddot_d", 6), ("F_d", 6),
                                 ("S", 6), ("X_d_next", 12), ("Xdot_d_next", 6),
                                 ("Xddot_d_next", 6)]
    assert DESIRED["Xddot_d_next"].stop == 60


def output(dut, context, name):
    """One of the CTGM's signals: z_d's port, or its slice of the port ``desired``."""
    if name == "z_d":
        return dut.GetOutputPort("z_d").Eval(context)
    return dut.GetOutputPort("desired").Eval(context)[DESIRED[name]]


def test_outputs_hold_the_sample_of_the_current_tick():
    """Simulated at T = 1 ms: at each tick t_k (before the tick's updates) the output
    ports hold the values at t_k, through a moving segment, the force ramp and a switch
    of S, and while holding still."""
    from pydrake.systems.analysis import Simulator

    task = TaskConfig(waypoints=SLIDE.waypoints, force_ramp_time=1.5,
                      selection=[SelectionSegment(0.0, [1, 1, 1, 1, 1, 1]),
                                 SelectionSegment(2.5, [1, 1, 0, 1, 1, 1])])
    dut, context = make_dut(task)
    simulator = Simulator(dut, context)
    simulator.Initialize()
    for t in (0.5, 1.499, 1.5, 1.501, 2.499, 2.5, 2.501, 4.0, 8.999, 9.0, 9.5):
        simulator.AdvanceTo(t)
        expected = sample(dut, context, t)
        for name, value in expected.items():
            np.testing.assert_allclose(output(dut, context, name), value,
                                       atol=1e-12, err_msg=f"{name} at t = {t}")
        # ... and X_d_next, Xdot_d_next hold the pose one period later.
        ahead = sample(dut, context, t + dut.control_period)
        for name in ("X_d", "Xdot_d"):
            np.testing.assert_allclose(output(dut, context, f"{name}_next"),
                                       ahead[name], atol=1e-12,
                                       err_msg=f"{name}_next at t = {t}")


def test_starts_exactly_where_the_arm_is():
    """The first waypoint without a pose is the measured pose: no jump at start."""
    dut, context = make_dut(SLIDE)
    out = sample(dut, context, 0.0)
    np.testing.assert_allclose(out["X_d"], pose_vector(X_START), atol=1e-15)
    np.testing.assert_array_equal(out["Xdot_d"], np.zeros(6))
    # ... and the output ports hold that from initialization on.
    np.testing.assert_allclose(output(dut, context, "X_d"),
                               pose_vector(X_START), atol=1e-15)


def test_waypoints_are_reached_at_their_times_and_at_rest():
    dut, context = make_dut(SLIDE)
    R_2 = RotationMatrix(RollPitchYaw(np.radians([180.0, 0.0, 60.0])))
    expected = {
        2.0: (X_START.translation(), X_START.rotation()),
        6.0: (X_START.translation() + [0.15, 0.0, 0.0], R_2),
        9.0: (X_START.translation() + [-0.05, 0.1, 0.0], X_START.rotation()),
        12.0: (X_START.translation() + [-0.05, 0.1, 0.0], X_START.rotation()),
    }
    for t, (p, R) in expected.items():
        out = sample(dut, context, t)
        p_d, R_d = pose_parts(out["X_d"])
        np.testing.assert_allclose(p_d, p, atol=1e-12)
        np.testing.assert_allclose(R_d, R.matrix(), atol=1e-12)
        np.testing.assert_allclose(out["Xdot_d"], np.zeros(6), atol=1e-12)
        np.testing.assert_allclose(out["Xddot_d"], np.zeros(6), atol=1e-12)


def test_velocity_and_acceleration_are_the_derivatives():
    """Ẋ_d and Ẍ_d against central finite differences of X_d and Ẋ_d (angular velocity
    from log(R(t+h) R(t−h)ᵀ) / 2h), all through the path, including across waypoints."""
    dut, context = make_dut(SLIDE)
    h = 1e-5
    for t in np.linspace(0.01, 8.99, 97):
        before, now, after = (sample(dut, context, t + dt) for dt in (-h, 0.0, h))
        p0, R0 = pose_parts(before["X_d"])
        p1, R1 = pose_parts(after["X_d"])
        velocity = np.concatenate(((p1 - p0) / (2 * h), rotation_log(R1 @ R0.T) / (2 * h)))
        np.testing.assert_allclose(now["Xdot_d"], velocity, atol=1e-6)
        acceleration = (after["Xdot_d"] - before["Xdot_d"]) / (2 * h)
        np.testing.assert_allclose(now["Xddot_d"], acceleration, atol=1e-5)


def test_acceleration_is_continuous_at_waypoints():
    dut, context = make_dut(SLIDE)
    for t in (2.0, 6.0, 9.0):
        left, right = sample(dut, context, t - 1e-7), sample(dut, context, t + 1e-7)
        np.testing.assert_allclose(left["Xddot_d"], right["Xddot_d"], atol=1e-5)
        np.testing.assert_allclose(left["Xddot_d"], np.zeros(6), atol=1e-5)


def test_orientation_is_quaternion_slerp_in_time_scaled_by_min_jerk():
    """Halfway through a segment (minimum jerk s = ½) the orientation is the geodesic
    midpoint R_a exp(½ log(R_aᵀ R_b)) and the position the midpoint."""
    dut, context = make_dut(SLIDE)
    a, b = sample(dut, context, 2.0), sample(dut, context, 6.0)
    mid = sample(dut, context, 4.0)
    p_a, R_a = pose_parts(a["X_d"])
    p_b, R_b = pose_parts(b["X_d"])
    R_mid = R_a @ rotation_exp(0.5 * rotation_log(R_a.T @ R_b))
    p_mid, R = pose_parts(mid["X_d"])
    np.testing.assert_allclose(R, R_mid, atol=1e-9)
    np.testing.assert_allclose(p_mid, 0.5 * (p_a + p_b), atol=1e-12)
    # Peak speed of minimum jerk: 1.875 × distance / duration, at mid-segment.
    np.testing.assert_allclose(mid["Xdot_d"][:3], 1.875 * (p_b - p_a) / 4.0, atol=1e-12)


def test_absolute_waypoint_position():
    task = TaskConfig(waypoints=[Waypoint(0.0), Waypoint(1.0, position=[0.4, 0.2, 0.3])])
    dut, context = make_dut(task)
    np.testing.assert_allclose(sample(dut, context, 1.5)["X_d"][:3], [0.4, 0.2, 0.3])


@pytest.mark.parametrize("task,times,values", [
    (TaskConfig(), [0.0, 3.0, 100.0], [-20.0, -20.0, -20.0]),
    (TaskConfig(force_ramp_time=10.0), [0.0, 2.5, 10.0, 50.0], [0.0, -5.0, -20.0, -20.0]),
    (TaskConfig(force_breakpoints=[[0.0, 0.0], [4.0, -10.0], [6.0, -20.0]]),
     [0.0, 2.0, 5.0, 6.0, 9.0], [0.0, -5.0, -15.0, -20.0, -20.0]),
])
def test_force_profile(task, times, values):
    """F_d(t) = f(t) n, n = force_direction (z): constant, ramp, or piecewise linear."""
    dut, context = make_dut(task)
    for t, f in zip(times, values):
        np.testing.assert_allclose(sample(dut, context, t)["F_d"], [0, 0, f, 0, 0, 0],
                                   atol=1e-12)


def test_selection_segments():
    task = TaskConfig(selection=[SelectionSegment(0.0, [1, 1, 1, 1, 1, 1]),
                                 SelectionSegment(5.0, [1, 1, 0, 1, 1, 1])])
    dut, context = make_dut(task)
    np.testing.assert_array_equal(sample(dut, context, 4.999)["S"], np.ones(6))
    np.testing.assert_array_equal(sample(dut, context, 5.0)["S"], [1, 1, 0, 1, 1, 1])


def test_additional_task_references():
    """A target None holds the measured start value; a number is used as given."""
    dut, context = make_dut(TaskConfig(), targets=(None, 0.25), z=(0.7, -0.1))
    np.testing.assert_array_equal(sample(dut, context, 3.0)["z_d"], [0.7, 0.25])


def test_the_pad_is_turned_to_face_the_surface_by_the_smallest_rotation():
    """A start 0.05 rad off facing a flat table: over [0, align_time] X_d turns, about E
    (its position fixed), by the rotation of angle 0.05 rad about z_E × (−z_W) that puts
    E's z on −z_W, and then holds; at t = 0 it is the start (no jump)."""
    dut, context = make_dut(TaskConfig(align_time=2.0), face_surface=True)
    R0 = X_START.rotation().matrix()
    axis = np.cross(R0[:, 2], [0.0, 0.0, -1.0])
    angle = np.arctan2(np.linalg.norm(axis), R0[:, 2] @ [0.0, 0.0, -1.0])
    assert angle == pytest.approx(0.05, abs=1e-12)
    for t, fraction in ((0.0, 0.0), (1.0, 0.5), (2.0, 1.0), (5.0, 1.0)):
        p_d, R_d = pose_parts(sample(dut, context, t)["X_d"])
        np.testing.assert_allclose(p_d, X_START.translation(), atol=1e-12)
        expected = rotation_exp(fraction * angle * axis / np.linalg.norm(axis)) @ R0
        np.testing.assert_allclose(R_d, expected, atol=1e-12)
    np.testing.assert_allclose(R_d[:, 2], [0.0, 0.0, -1.0], atol=1e-12)


def test_offsets_and_force_are_in_the_task_frame():
    """With the task frame tilted 15° about x: an offset of 0.1 m along C's y moves X_d by
    R_WC [0, 0.1, 0], and F_d = f R_WC n, in W."""
    R_WC = RotationMatrix.MakeXRotation(np.radians(15.0))
    task = TaskConfig(waypoints=[Waypoint(0.0), Waypoint(3.0, offset=[0.0, 0.1, 0.0])])
    dut, context = make_dut(task, R_WC=R_WC)
    out = sample(dut, context, 3.0)
    np.testing.assert_allclose(out["X_d"][:3] - X_START.translation(),
                               R_WC.matrix() @ [0.0, 0.1, 0.0], atol=1e-12)
    np.testing.assert_allclose(out["F_d"][:3], -20.0 * R_WC.matrix()[:, 2], atol=1e-12)


@pytest.mark.parametrize("task,field", [
    (TaskConfig(waypoints=[]), "task.waypoints"),
    (TaskConfig(force_breakpoints=[[0.0, 0.0], [1.0]]), r"task.force_breakpoints\[1\]"),
    (TaskConfig(force_breakpoints=[[0.0, 0.0], [0.0, -20.0]]), r"task.force_breakpoints"),
    (TaskConfig(waypoints=[Waypoint(1.0)]), r"task.waypoints\[\*\].time"),
    (TaskConfig(waypoints=[Waypoint(0.0), Waypoint(0.0)]), "task.waypoints"),
    (TaskConfig(waypoints=[Waypoint(0.0, offset=[1.0, 2.0])]), "offset"),
    (TaskConfig(force_direction=[0.0, 0.0, 2.0]), "task.force_direction"),
    (TaskConfig(force_ramp_time=-1.0), "task.force_ramp_time"),
    (TaskConfig(force_breakpoints=[[0.0, 0.0], [1.0, -10.0]]), "task.force_breakpoints"),
    (TaskConfig(selection=[SelectionSegment(0.0, [1, 1, 2, 1, 1, 1])]),
     r"task.selection\[0\].S"),
    (TaskConfig(selection=[SelectionSegment(1.0)]), "task.selection"),
    (TaskConfig(selection=[SelectionSegment(0.0, [1, 1, 1, 1, 1, 1])]),
     r"task.selection\[0\].S.*controls axis z in position.*force_direction"),
    (TaskConfig(force_direction=[0.0, 0.6, 0.8]), r"controls axis y in position"),
    (TaskConfig(frame="table"), "task.frame"),
])
def test_bad_task_is_a_named_error(task, field):
    """TaskConfig.validate, the CTGM's part of loading a scenario (test_validation.py
    goes through the loader)."""
    with pytest.raises(ConfigurationError, match=field):
        task.validate("task", -20.0)


def test_the_segment_lookup_is_the_scan_it_replaces():
    """_within bisects the path's moving segments (in time order, not overlapping)
    instead of scanning them every tick: the same answer as the scan, at segment ends,
    inside the margin, between and outside segments."""
    from tjhic_drake.controller.ctgm import _within

    rng = np.random.default_rng(3)
    edges = np.cumsum(rng.uniform(0.0, 0.3, 400))
    intervals = [(float(edges[i]), float(edges[i + 1])) for i in range(0, 398, 2)]
    times = np.concatenate((edges, edges + 1e-3, rng.uniform(-1, edges[-1] + 1, 2000)))
    for margin in (0.0, 1e-3, 0.05):
        for t in times:
            assert _within(intervals, t, margin) == any(
                a <= t <= b + margin for a, b in intervals), (t, margin)
    assert not _within([], 1.0, 0.1)


def test_target_changes_move_the_pose_by_minimum_jerk_from_where_it_is():
    """task.target_changes (a live session's target sliders): from t_start the desired
    pose goes, by a minimum-jerk segment, to the path's last pose shifted along C's x,
    y and turned about the normal, reached at t_end and held; a second change during
    that move starts from where the pose is. Against the closed form (1e-12)."""
    from pydrake.common.eigen_geometry import AngleAxis

    changes = [[1.0, 2.0, 0.02, -0.01, 10.0], [1.5, 3.5, 0.0, 0.03, 0.0]]
    one = TaskConfig(target_changes=changes[:1])
    dut, context = make_dut(one)
    plan = dut.plan(context)
    R0, p0 = X_START.rotation(), X_START.translation()
    target = RigidTransform(RotationMatrix(AngleAxis(np.radians(10.0), [0, 0, 1.0])) @ R0,
                            p0 + [0.02, -0.01, 0.0])
    for t in (0.5, 0.999):
        np.testing.assert_allclose(sample(dut, context, t)["X_d"], pose_vector(X_START),
                                   atol=1e-12)
    halfway = pose_parts(sample(dut, context, 1.5)["X_d"])[0]
    np.testing.assert_allclose(halfway, p0 + [0.01, -0.005, 0.0], atol=1e-12)
    for t in (2.0, 5.0):
        np.testing.assert_allclose(sample(dut, context, t)["X_d"], pose_vector(target),
                                   atol=1e-12)
    assert plan.moving == [(1.0, 2.0)]
    two, context2 = make_dut(TaskConfig(target_changes=changes))
    at = sample(two, context2, 1.5)["X_d"]
    np.testing.assert_allclose(at, sample(dut, context, 1.5)["X_d"], atol=1e-12)
    np.testing.assert_allclose(pose_parts(sample(two, context2, 3.5)["X_d"])[0],
                               p0 + [0.0, 0.03, 0.0], atol=1e-12)


def test_selection_changes_switch_the_normal_between_force_and_position():
    """task.selection_changes (a live session's toggle): from each switch on, the axes
    along the force direction take its mode, the others keep the selection's; the
    CTGM's output holds it from the switch's tick, through a Simulator at 1 ms."""
    from pydrake.systems.analysis import Simulator

    task = TaskConfig(selection=[SelectionSegment(0.0, [1, 1, 0, 1, 1, 1])],
                      selection_changes=[[0.5, 1.0], [1.2, 0.0]])
    dut, context = make_dut(task)
    simulator = Simulator(dut, context)
    simulator.Initialize()
    for t, S_z in ((0.2, 0.0), (0.499, 0.0), (0.5, 1.0), (1.0, 1.0), (1.2, 0.0),
                   (2.0, 0.0)):
        simulator.AdvanceTo(t)
        S = output(dut, context, "S")
        assert list(S) == [1, 1, S_z, 1, 1, 1], (t, S)
