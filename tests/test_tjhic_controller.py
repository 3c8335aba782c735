"""The TJ-HIC controller as a Diagram: Fig. 1's wiring, its actuation against an
independent computation, any arm with n >= 6, and how it plugs into the station."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from conftest import six_joint_arm
from tjhic_drake.controller.ctgm import DESIRED
from tjhic_drake.controller import ArmModel, make_arm_model
from tjhic_drake.controller_slot import ControllerConfig, make_tjhic_controller
from tjhic_drake.controller.additional_tasks import PostureTask
from tjhic_drake.controller.atjcm import PAPER_GAINS, AtjcmConfig
from tjhic_drake.controller.ctgm import SelectionSegment, TaskConfig, Waypoint
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import build_run, task_frame
from tjhic_drake.run.gains import resolve_gains
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.run.simulate import run_simulation
from tjhic_drake.station import WRENCH_PORT
from tjhic_drake.task_space import pose_parts

MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"
QUIET = "visualization: {enabled: false}"


def scenario(text=""):
    return load_scenario(MAIN, "simulation_surface_cleaning", "{" + QUIET + text + "}")


# (source module, output port) → (destination module, input port): Fig. 1's arrows.
FIG_1 = [
    # X_d, Ẋ_d, Ẍ_d, F_d, S and the next pose, in one port (ctgm.py, "One port")
    ("CTGM", "desired", "HICM", "desired"), ("CTGM", "z_d", "ATJCM", "z_d"),
    ("CTGM", "desired", "CTGM_signals", "u0"),
    ("HICM", "X_r", "ATJCM", "X_r"),
    ("FKM", "kinematics", "ATJCM", "kinematics"),
    ("FKM", "X", "HICM", "X"), ("FKM", "Xdot", "HICM", "Xdot"),
    ("FKM", "X", "CTGM", "X"), ("FKM", "z", "CTGM", "z"),
    ("ATJCM", "tau", "torque_saturation", "u0"),
]


#: A controller configuration with the paper's experimental gains (§III.2) given.
PAPER = ControllerConfig(atjcm=AtjcmConfig(**PAPER_GAINS),
                         additional_tasks=[PostureTask(joint=2, target=0.0)])


def test_the_controller_diagram_is_fig_1(arm):
    dut = make_tjhic_controller(arm, PAPER, TaskConfig(), -20.0)
    assert dut.get_name() == "TJ-HIC"
    for source, output, destination, input_ in FIG_1:
        out_port = dut.GetSubsystemByName(source).GetOutputPort(output)
        in_port = dut.GetSubsystemByName(destination).GetInputPort(input_)
        assert dut.AreConnected(out_port, in_port), (source, output, destination)
    inputs = {dut.get_input_port(i).get_name(): dut.get_input_port(i).size()
              for i in range(dut.num_input_ports())}
    assert inputs == {"estimated_state": 14, "measured_wrench": 6,   # and, abstract and
                      "force_changes": 0, "target_changes": 0,   # optional: run.live
                      "selection_changes": 0}
    assert dut.GetOutputPort("actuation").size() == 7
    names = {dut.GetSystems()[i].get_name() for i in range(len(dut.GetSystems()))}
    assert names == {"CTGM", "FKM", "HICM", "ATJCM", "torque_saturation", "CTGM_signals"}
    dot = dut.GetGraphvizString()
    for name in names:
        assert name in dot


def test_actuation_at_start_is_eq_14_with_the_plant_s_gravity(arm):
    """The controller alone, with fixed inputs: the arm at rest 0.1 rad off its posture
    task's target, moving at v. At initialization X_r = X(0) (eq. 5b), so ỹ is zero but
    for the posture row, and eq. (14) reduces to τ = e_2 K_p7 tanh(σ_7 (0 − q2) / 2)
    − K_v v + g(q), with g(q) = −τ_g(q) from the plant's CalcGravityGeneralizedForces;
    the actuation is τ saturated at the effort limits (here within them)."""
    config = PAPER
    dut = make_tjhic_controller(arm, config, TaskConfig(), -20.0)
    context = dut.CreateDefaultContext()
    q = np.array([-0.48, 0.1, -0.48, -0.31, -1.28, 1.39, -0.75])
    v = np.array([0.01, -0.02, 0.03, 0.0, 0.05, -0.01, 0.02])
    dut.GetInputPort("estimated_state").FixValue(context, np.concatenate((q, v)))
    dut.GetInputPort("measured_wrench").FixValue(context, np.zeros(6))
    dut.ExecuteInitializationEvents(context)
    plant_context = arm.plant.CreateDefaultContext()
    arm.plant.SetPositions(plant_context, q)
    K_p, sigma, K_v = (np.asarray(getattr(config.atjcm, name)) for name in
                       ("K_p", "sigma", "K_v"))
    expected = -K_v * v - arm.plant.CalcGravityGeneralizedForces(plant_context)
    expected[1] += K_p[6] * np.tanh(sigma[6] * (0.0 - q[1]) / 2)
    assert np.all(np.abs(expected) < arm.effort_limits)
    np.testing.assert_allclose(dut.GetOutputPort("actuation").Eval(context), expected,
                               rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(dut.GetOutputPort("tau_command").Eval(context), expected,
                               rtol=1e-12, atol=1e-9)


def test_the_same_controller_runs_a_six_joint_arm_with_no_additional_task():
    """A 6R arm that is not REDIESTRO, r = 0: the augmented Jacobian is J_e itself (the
    controller has no additional-task output), and in closed loop with the arm's own
    discrete plant, all axes position-controlled and no contact, the end-effector follows
    a 2 cm move to its equilibrium, where ∇U(ỹ) = 0: at X_d (eq. 14 at rest with exact
    gravity), within 0.1 mm."""
    plant, tool = six_joint_arm(time_step=0.001)
    model, model_tool = six_joint_arm()
    arm = ArmModel(model, model.CreateDefaultContext(), model_tool, np.full(6, 100.0))
    config = ControllerConfig(
        additional_tasks=[],
        atjcm=AtjcmConfig(K_p=[300.0] * 3 + [30.0] * 3, sigma=[20.0] * 6,
                          K_v=[2.0] * 6))
    task = TaskConfig(waypoints=[Waypoint(0.0), Waypoint(1.0, offset=[0.02, 0.0, 0.0])],
                      selection=[SelectionSegment(0.0, [1.0] * 6)], face_surface=False)
    controller = make_tjhic_controller(arm, config, task, -20.0)
    assert controller.GetOutputPort("z").size() == 0
    assert controller.GetOutputPort("y_err").size() == 6
    builder = DiagramBuilder()
    builder.AddSystem(plant)
    builder.AddSystem(controller)
    no_wrench = builder.AddSystem(ConstantVectorSource(np.zeros(6)))
    builder.Connect(plant.get_state_output_port(), controller.GetInputPort("estimated_state"))
    builder.Connect(no_wrench.get_output_port(), controller.GetInputPort("measured_wrench"))
    builder.Connect(controller.GetOutputPort("actuation"), plant.get_actuation_input_port())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    q0 = np.array([0.3, -0.4, 0.8, 0.2, 0.6, -0.3])
    plant.SetPositions(plant.GetMyContextFromRoot(context), q0)
    simulator = Simulator(diagram, context)
    simulator.AdvanceTo(3.0)
    plant_context = plant.GetMyContextFromRoot(context)
    controller_context = controller.GetMyContextFromRoot(context)
    p_d, R_d = pose_parts(controller.GetOutputPort("X_d").Eval(controller_context))
    X = tool.CalcPoseInWorld(plant_context)
    assert np.linalg.norm(p_d - X.translation()) < 1e-4
    np.testing.assert_allclose(R_d, X.rotation().matrix(), atol=1e-3)
    fkm = controller.GetSubsystemByName("FKM")
    kinematics = fkm.GetOutputPort("kinematics").Eval(fkm.GetMyContextFromRoot(context))
    assert kinematics.J_aug.shape == (6, 6)                # J = J_e


def test_run_wires_station_and_controller_through_ports_only():
    """The run's diagram is station ↔ controller: state and wrench from the station's
    exported ports, actuation back; nothing else crosses."""
    run = build_run(scenario())
    diagram = run.diagram
    station, controller = run.station, run.controller
    assert diagram.AreConnected(station.GetOutputPort("rediestro.state_estimated"),
                                controller.GetInputPort("estimated_state"))
    assert diagram.AreConnected(station.GetOutputPort(WRENCH_PORT),
                                controller.GetInputPort("measured_wrench"))
    assert diagram.AreConnected(controller.GetOutputPort("actuation"),
                                station.GetInputPort("rediestro.actuation"))
    top = {diagram.GetSystems()[i].get_name() for i in range(len(diagram.GetSystems()))}
    assert {"station", "TJ-HIC", "watchdog", "contact_force"} <= top
    assert not top & {"CTGM", "FKM", "HICM", "ATJCM", "plant", "wrist_sensor"}


def test_saturation_clips_the_command_and_shows_in_the_logs():
    """A fast move (0.15 m in 0.2 s) on stiff gains asks for more torque than the arm has:
    the applied torque stays at the effort limits while the logged command exceeds them."""
    run = build_run(scenario(
        ", simulation_duration: 0.6, task: {waypoints: [{time: 0}, "
        "{time: 0.2, offset: [0.0, 0.15, 0.0]}]}, controller: {atjcm: "
        "{K_p: [4000, 4000, 4000, 900, 900, 900, 400], sigma: [50, 50, 50, 60, 60, 60, 100]}}"))
    status, simulator = run_simulation(run.diagram, 0.6, progress=False)
    assert status.status == "completed", status.reason
    log = run.loggers.extract(simulator.get_context())
    plant = run.station.GetSubsystemByName("plant")
    limits = np.array([plant.get_joint_actuator(i).effort_limit()
                       for i in plant.GetJointActuatorIndices()])
    assert np.all(np.abs(log["tau_applied"]) <= limits + 1e-12)
    over = np.abs(log["tau_command"]) > limits
    assert over.any()
    np.testing.assert_allclose(np.abs(log["tau_applied"][over]),
                               np.broadcast_to(limits, over.shape)[over])


@pytest.mark.parametrize("filter_time_constant,bias", [(0.0, 0.0), (0.01, 0.3)])
def test_sensor_noise_bias_and_filter_as_wired(filter_time_constant, bias):
    """In free space (true F_e = 0) the F_e the controller sees is the configured white
    noise, std 0.2 N, plus the bias, or, through the exact discrete first-order filter
    (a = e^(−T/τ)), that noise scaled by √((1 − a)/(1 + a)) — the closed form of the
    filter's output variance — plus the bias (unit DC gain)."""
    text = (", simulation_duration: 3.0, station: {force_sensor: {noise_std: "
            f"[0.2, 0.2, 0.2, 0, 0, 0], bias: [{bias}, 0, 0, 0, 0, 0], "
            f"filter_time_constant: {filter_time_constant}}}}}")
    run = build_run(scenario(text))
    status, simulator = run_simulation(run.diagram, 3.0, progress=False)
    assert status.status == "completed", status.reason
    log = run.loggers.extract(simulator.get_context())
    F_e = log["F_e"][log["t"] > 0.5]      # samples 10 ms apart: nearly independent
    T = run.scenario.station.force_sensor.sample_period
    expected = 0.2
    if filter_time_constant:
        a = np.exp(-T / filter_time_constant)
        expected *= np.sqrt((1 - a) / (1 + a))
    np.testing.assert_allclose(F_e[:, :3].std(axis=0), expected, rtol=0.15)
    np.testing.assert_allclose(F_e[:, :3].mean(axis=0), [bias, 0.0, 0.0],
                               atol=4 * expected / 15)
    np.testing.assert_allclose(F_e[:, 3:], 0.0, atol=1e-3)  # no noise configured there


def test_each_log_row_pairs_the_torque_with_the_state_and_reference_it_came_from():
    """Eq. (14) recomputed from one row of the log alone — its q, v, X_r and z_d, with
    J and g(q) from MultibodyPlant calls at that q — equals the row's tau_command, during
    the approach (X_r moving at F_d / B_d) and in contact. (Eq. 14 as in the paper: with
    task damping τ also needs Ẋ_r, which the log does not hold.)"""
    from pydrake.multibody.tree import JacobianWrtVariable

    run = build_run(scenario(", simulation_duration: 11.0, logging: {period: 0.001}, "
                             "controller: {atjcm: {task_damping: [0, 0, 0, 0, 0, 0, 0]}, "
                             # no task damping: the rule's check on this 10 kN/m only
                             "gain_rule: {contact_stiffness: [10000, 10000], "
                             "min_damping_ratio: 0.0}}"))
    status, simulator = run_simulation(run.diagram, 11.0, progress=False)
    assert status.status == "completed", status.reason
    log = run.loggers.extract(simulator.get_context())
    plant = run.station.GetSubsystemByName("plant")
    context = plant.CreateDefaultContext()
    frame = plant.GetFrameByName("pad_contact")
    config = run.gains.controller.atjcm                     # the gains the run derived
    K_p, sigma, K_v = (np.asarray(getattr(config, name)) for name in ("K_p", "sigma", "K_v"))
    rows = [int(i) for i in np.searchsorted(log["t"], [5.0, 9.0, 10.8])]
    assert abs(log["f_contact"][rows[-1], 2]) > 5.0          # the last one is in contact
    for i in rows:
        q, v = log["q"][i], log["v"][i]
        plant.SetPositionsAndVelocities(context, np.concatenate((q, v)))
        X = frame.CalcPoseInWorld(context)
        p_r, R_r = pose_parts(log["X_r"][i])
        R = X.rotation().matrix()
        y = np.concatenate((p_r - X.translation(),
                            0.5 * sum(np.cross(R[:, k], R_r[:, k]) for k in range(3)),
                            log["z_d"][i] - q[1:2]))
        J_V = plant.CalcJacobianSpatialVelocity(
            context, JacobianWrtVariable.kV, frame, np.zeros(3), plant.world_frame(),
            plant.world_frame())
        J = np.vstack((J_V[3:], J_V[:3], np.eye(7)[1]))
        tau = J.T @ (K_p * np.tanh(sigma * y / 2)) - K_v * v \
            - plant.CalcGravityGeneralizedForces(context)
        np.testing.assert_allclose(log["tau_command"][i], tau, rtol=1e-9, atol=1e-8)


def test_the_reference_used_is_the_current_desired_pose_composed_with_the_deviation():
    """While X_d moves (a 5 cm slide in 0.5 s), at every tick the ATJCM's X_r_used is
    the CTGM's desired pose of that tick, X_d(t), composed with the HICM's deviation Δ
    from before the tick (p_r = p_d + Δ_p, R_r = exp([Δ_o]×) R_d, to 1e-12): the HICM's
    held reference, written a tick ahead with X_d_next, is exactly what a reference
    computed at the tick would be."""
    from tjhic_drake.task_space import rotation_exp

    run = build_run(scenario(", task: {waypoints: [{time: 0}, {time: 0.5, offset: "
                             "[0.0, 0.05, 0.0]}]}"))
    simulator = Simulator(run.diagram)
    simulator.Initialize()
    context = simulator.get_mutable_context()
    parts = {name: run.controller.GetSubsystemByName(name) for name in ("CTGM", "HICM",
                                                                          "ATJCM")}
    ctx = {name: system.GetMyContextFromRoot(context) for name, system in parts.items()}
    moved = 0.0
    for k in range(1, 400):
        deviation = ctx["HICM"].get_discrete_state(0).value().copy()   # Δ before the tick
        simulator.AdvanceTo(k * 0.001)
        desired = parts["CTGM"].GetOutputPort("desired").Eval(ctx["CTGM"])
        X_d = desired[DESIRED["X_d"]]
        X_r = parts["ATJCM"].GetOutputPort("X_r_used").Eval(ctx["ATJCM"])
        p_d, R_d = pose_parts(X_d)
        p_r, R_r = pose_parts(X_r)
        np.testing.assert_allclose(p_r, p_d + deviation[:3], atol=1e-12)
        np.testing.assert_allclose(R_r, rotation_exp(deviation[3:6]) @ R_d, atol=1e-12)
        moved = max(moved, abs(p_d[1] - pose_parts(desired[DESIRED["X_d_next"]])[0][1]))
    assert moved > 1e-5        # X_d did move between ticks (up to 0.15 mm per tick)


def test_gravity_is_the_controller_model_s_with_scaled_masses():
    """With the controller's model 20 % heavier than the arm, the torque at rest at the
    start is g(q) of that model (its own Context, posed here), not of the true arm: the
    ATJCM evaluates g(q) in the FKM's already posed Context only because both were
    cloned from the same model Context."""
    s = scenario(", controller: {controller_model: {mass_scale: 1.2}}")
    arm = make_arm_model(s.directives, s.station.end_effector_frame,
                         s.controller.controller_model)
    controller = resolve_gains(s, arm, task_frame(s, arm)).controller
    dut = make_tjhic_controller(arm, controller, TaskConfig(), -20.0)
    context = dut.CreateDefaultContext()
    q = np.array(s.initial_position)
    dut.GetInputPort("estimated_state").FixValue(context, np.concatenate((q, np.zeros(7))))
    dut.GetInputPort("measured_wrench").FixValue(context, np.zeros(6))
    dut.ExecuteInitializationEvents(context)
    model = arm.context.Clone()
    arm.plant.SetPositions(model, q)
    heavy = -arm.plant.CalcGravityGeneralizedForces(model)
    true = arm.plant.CreateDefaultContext()
    arm.plant.SetPositions(true, q)
    light = -arm.plant.CalcGravityGeneralizedForces(true)
    assert np.max(np.abs(heavy - light)) > 1.0              # the models differ
    K_p, sigma = np.asarray(controller.atjcm.K_p), np.asarray(controller.atjcm.sigma)
    expected = heavy.copy()
    expected[1] += K_p[6] * np.tanh(sigma[6] * (0.0 - q[1]) / 2)   # the posture row
    np.testing.assert_allclose(dut.GetOutputPort("tau_command").Eval(context), expected,
                               rtol=1e-12, atol=1e-9)
