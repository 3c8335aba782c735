"""ATJCM (eqs. 12-14) against a hand computation, and gravity compensation in closed loop."""

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from conftest import random_positions, scene_directives
from tjhic_drake.controller.additional_tasks import PostureTask
from tjhic_drake.controller.atjcm import PAPER_GAINS, AtjcmConfig, AugmentedTransposeJacobianController
from tjhic_drake.controller.fkm import ForwardKinematicsModule, Kinematics
from tjhic_drake.controller.potentials import QuadraticPotential
from tjhic_drake.models import make_parser
from tjhic_drake.task_space import pose_vector
from pydrake.multibody.parsing import ModelDirectives, ProcessModelDirectives

rng = np.random.default_rng(11)
K_P = np.array([650.0, 650.0, 650.0, 450.0, 450.0, 450.0, 50.0])
SIGMA = np.array([8.0, 8.0, 8.0, 15.0, 22.0, 22.0, 22.0])
K_V = np.array([35.0, 35.0, 35.0, 25.0, 20.0, 15.0, 5.0])


def random_pose():
    from pydrake.common.eigen_geometry import Quaternion

    w = rng.normal(size=4)
    return RigidTransform(RotationMatrix(Quaternion(w / np.linalg.norm(w))),
                          rng.normal(scale=0.5, size=3))


def hand_torque(plant, q, v, X_r, X, z_d, z, J):
    """Eq. (14) written out: τ = Jᵀ K_p (1 − e^{−σỹ}) / (1 + e^{−σỹ}) − K_v q̇ + g(q),
    with the orientation error ½(n × n_r + s × s_r + a × a_r) and g = −τ_g."""
    R, R_r = X.rotation().matrix(), X_r.rotation().matrix()
    y = np.concatenate((X_r.translation() - X.translation(),
                        0.5 * sum(np.cross(R[:, i], R_r[:, i]) for i in range(3)),
                        z_d - z))
    grad = K_P * (1.0 - np.exp(-SIGMA * y)) / (1.0 + np.exp(-SIGMA * y))
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    return J.T @ grad - K_V * v - plant.CalcGravityGeneralizedForces(context), y


def random_inputs(plant, count):
    """``count`` random (q, v, X_r, X, z_d, z, J), in run_update's order: q within the
    limits, the rest anything."""
    for q in random_positions(plant, rng, count):
        yield (q, rng.normal(size=7), random_pose(), random_pose(), rng.normal(size=1),
               rng.normal(size=1), rng.normal(size=(7, 7)))


def kinematics_of(q, v, X, z, J_aug) -> Kinematics:
    """A Kinematics holding the given values, as the FKM's port would carry them."""
    kin = Kinematics(len(q), len(z))
    kin.q[:], kin.v[:], kin.X[:], kin.z[:] = q, v, X, z
    kin.J_aug[:] = J_aug
    return kin


def run_update(dut, q, v, X_r, X, z_d, z, J, context=None):
    context = context or dut.CreateDefaultContext()
    dut.GetInputPort("X_r").FixValue(context, pose_vector(X_r))
    dut.GetInputPort("z_d").FixValue(context, z_d)
    dut.GetInputPort("kinematics").FixValue(context, AbstractValue.Make(
        kinematics_of(q, v, pose_vector(X), z, J)))
    context.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(context))
    return (dut.GetOutputPort("tau").Eval(context),
            dut.GetOutputPort("y_err").Eval(context))


def test_port_sizes(controller_model):
    dut = AugmentedTransposeJacobianController(controller_model[0], AtjcmConfig(**PAPER_GAINS))
    assert [dut.get_input_port(i).get_name() for i in range(dut.num_input_ports())] == \
        ["X_r", "z_d", "Xdot_r", "kinematics"]
    assert dut.GetInputPort("X_r").size() == 12 and dut.GetInputPort("z_d").size() == 1
    assert dut.GetInputPort("Xdot_r").size() == 6
    assert [dut.get_output_port(i).size() for i in range(3)] == [7, 7, 12]


def test_torque_is_eq_14_at_random_inputs(controller_model):
    plant = controller_model[0]
    dut = AugmentedTransposeJacobianController(plant, AtjcmConfig(**PAPER_GAINS))
    for inputs in random_inputs(plant, 20):
        tau, y_err = run_update(dut, *inputs)
        tau_hand, y_hand = hand_torque(plant, *inputs)
        np.testing.assert_allclose(y_err, y_hand, atol=1e-12)
        np.testing.assert_allclose(tau, tau_hand, atol=1e-12)


def test_task_damping_adds_J_transpose_D_times_the_error_rate(controller_model):
    """With task damping D, τ = eq. (14) + Jᵀ D (Ẏ_r − J q̇), Ẏ_r = [Ẋ_r; 0], at random
    inputs, and with Ẋ_r = J_e q̇ (the end-effector moving with its reference: only the
    posture row's rate is damped then)."""
    plant = controller_model[0]
    D = np.array([300.0, 500.0, 1300.0, 40.0, 50.0, 10.0, 40.0])
    dut = AugmentedTransposeJacobianController(plant, AtjcmConfig(**PAPER_GAINS, task_damping=list(D)))
    for inputs in random_inputs(plant, 5):
        v, J = inputs[1], inputs[-1]
        for rate in (rng.normal(size=6), (J @ v)[:6]):
            context = dut.CreateDefaultContext()
            dut.GetInputPort("Xdot_r").FixValue(context, rate)
            tau, _ = run_update(dut, *inputs, context)
            tau_hand, _ = hand_torque(plant, *inputs)
            Ydot_r = np.concatenate((rate, [0.0]))
            np.testing.assert_allclose(tau, tau_hand + J.T @ (D * (Ydot_r - J @ v)),
                                       atol=1e-9)


def test_joint_damping_compensation_gives_back_the_model_files_damping(controller_model):
    """With joint_damping_compensation c, τ = eq. (14) + c B_j q̇, B_j the <damping> of
    each joint as REDIESTRO's model file writes it (read from its text here)."""
    import re
    from tjhic_drake.models import MODELS_DIR

    text = (MODELS_DIR / "rediestro" / "rediestro.sdf").read_text()
    B_file = np.array([float(b) for b in re.findall(r"<damping>([^<]+)</damping>", text)])
    assert B_file.shape == (7,) and np.all(B_file > 0)
    plant = controller_model[0]
    for c in ([0.0], [0.6], [1.0, 0.5, 0.25, 0.0, 1.0, 0.3, 0.8]):
        dut = AugmentedTransposeJacobianController(
            plant, AtjcmConfig(**PAPER_GAINS, joint_damping_compensation=c))
        for inputs in random_inputs(plant, 3):
            tau, _ = run_update(dut, *inputs)
            tau_hand, _ = hand_torque(plant, *inputs)
            np.testing.assert_allclose(tau, tau_hand + np.asarray(c) * B_file * inputs[1],
                                       atol=1e-12)


def test_custom_potential_is_used(controller_model):
    """A user potential (here quadratic) replaces eq. (13): τ = Jᵀ k ỹ − K_v q̇ + g."""
    plant = controller_model[0]
    stiffness = K_P * SIGMA / 2
    dut = AugmentedTransposeJacobianController(
        plant, AtjcmConfig(**PAPER_GAINS), potential=QuadraticPotential(stiffness))
    q, v = random_positions(plant, rng, 1)[0], rng.normal(size=7)
    X, X_r, J = random_pose(), random_pose(), rng.normal(size=(7, 7))
    tau, y_err = run_update(dut, q, v, X_r, X, np.zeros(1), np.ones(1), J)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    np.testing.assert_allclose(tau, J.T @ (stiffness * y_err) - K_V * v
                               - plant.CalcGravityGeneralizedForces(context), atol=1e-12)
    config_quadratic = AugmentedTransposeJacobianController(
        plant, AtjcmConfig(**PAPER_GAINS, potential="quadratic"))
    np.testing.assert_allclose(run_update(config_quadratic, q, v, X_r, X, np.zeros(1),
                                          np.ones(1), J)[0], tau, atol=1e-12)


def test_gravity_compensation_holds_the_arm_still(controller_model):
    """Closed loop on a simulated arm (no contact) with ỹ = 0 (X_r := X, z_d := z): only
    −K_v q̇ + g(q) acts, and the arm stays put: max joint drift < 1e-6 rad over 1 s."""
    controller_plant = controller_model[0]
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001), builder)
    ProcessModelDirectives(ModelDirectives(directives=scene_directives()), plant,
                           make_parser(plant))
    plant.Finalize()
    robot = plant.GetModelInstanceByName("rediestro")
    q0 = random_positions(plant, rng, 1)[0] * 0.5
    plant.SetDefaultPositions(robot, q0)
    fkm = builder.AddSystem(ForwardKinematicsModule(
        controller_plant, "eraser_pad::pad_contact", [PostureTask(2)]))
    dut = builder.AddSystem(AugmentedTransposeJacobianController(
        controller_plant, AtjcmConfig(**PAPER_GAINS)))
    state = plant.get_state_output_port(robot)
    builder.Connect(state, fkm.GetInputPort("state"))
    builder.Connect(fkm.GetOutputPort("kinematics"), dut.GetInputPort("kinematics"))
    builder.Connect(fkm.GetOutputPort("X"), dut.GetInputPort("X_r"))
    builder.Connect(fkm.GetOutputPort("z"), dut.GetInputPort("z_d"))
    builder.Connect(dut.GetOutputPort("tau"), plant.get_actuation_input_port(robot))
    logger = LogVectorOutput(state, builder, 0.01)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(1.0)
    q = logger.FindLog(simulator.get_context()).data()[:7]
    assert np.max(np.abs(q - q0[:, None])) < 1e-6


def test_an_unfinalized_plant_is_refused():
    """An internal invariant (a user's scenario never gets this far: run.checks)."""
    from pydrake.multibody.plant import MultibodyPlant

    with pytest.raises(ValueError, match="finalized"):
        AugmentedTransposeJacobianController(MultibodyPlant(0.0), AtjcmConfig(**PAPER_GAINS))
