"""The compiled serial chain (tjhic_drake/controller/serial_chain.py and
kernels.serial_chain_kinematics) against MultibodyPlant's own X_WE, J_e and τ_g on every
shipped arm and the xArm7 of docs/own_arm.md, with exact and scaled masses; the
fallback to Drake's calls where the tree is not a chain the kernel handles; and the FKM
and ATJCM giving the same numbers on either path."""

import json

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    JacobianWrtVariable,
    PrismaticJoint,
    RevoluteJoint,
    RotationalInertia,
    SpatialInertia,
    UnitInertia,
)

from conftest import six_joint_arm
from tjhic_drake.controller.additional_tasks import FramePositionTask
from tjhic_drake.controller.atjcm import PAPER_GAINS, AtjcmConfig, AugmentedTransposeJacobianController
from tjhic_drake.controller.fkm import ForwardKinematicsModule, Kinematics
from tjhic_drake.controller.serial_chain import serial_chain
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.scenario import load_scenario

rng = np.random.default_rng(5)
MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"
XARM7 = DIAGRAMS_DIR.parent / "scripts" / "studies" / "rates_variants_xarm7.scenario.yaml"
ARMS = [(MAIN, "simulation_surface_cleaning"), (MAIN, "panda"), (MAIN, "ur5"),
        (XARM7, "xarm7")]
#: the Panda with its base and its pad welded at turned, shifted poses: a weld's own
#: X_FM (WeldFrames' X_AB) is part of the chain
TURNED = ("arm: {base_pose: {translation: [0.1, -0.2, 0.05], rotation: !Rpy {deg: [5, -10, 30]}},"
          " mount_offset: {translation: [0.01, 0.02, 0.03], rotation: !Rpy {deg: [0, 90, 20]}}}")


def drake_values(plant, context, frame, q, v):
    """X as [p; n; s; a], J_e as [J_v; J_ω], Ẋ and τ_g, from MultibodyPlant."""
    plant.SetPositionsAndVelocities(context, np.concatenate((q, v)))
    X_WE = frame.CalcPoseInWorld(context)
    X = np.concatenate((X_WE.translation(), X_WE.rotation().matrix().T.reshape(-1)))
    J_V = plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, frame,
                                            np.zeros(3), plant.world_frame(),
                                            plant.world_frame())
    J = np.vstack((J_V[3:], J_V[:3]))
    return X, J, J @ v, plant.CalcGravityGeneralizedForces(context)


def chain_values(chain, n, q, v):
    X, J, Xdot, tau_g = np.zeros(12), np.zeros((n, n)), np.zeros(6), np.zeros(n)
    chain.compute(q, v, X, J, Xdot, tau_g)
    return X, J[:6], Xdot, tau_g


@pytest.mark.parametrize("mass_scale", [1.0, 0.8])
@pytest.mark.parametrize("file,name,welds", [a + ("",) for a in ARMS]
                         + [(MAIN, "panda", TURNED)],
                         ids=[a[1] for a in ARMS] + ["panda_turned_welds"])
def test_the_chain_is_drake_s_kinematics_and_gravity(file, name, welds, mass_scale):
    """200 random joint states within the limits: X and J_e to 1e-13 (m, rad), τ_g to
    1e-10 N·m, with the controller model's masses exact and scaled by 0.8; also with the
    base and the pad welded at turned poses (arm.base_pose, arm.mount_offset)."""
    scenario = load_scenario(file, name, json.dumps(
        {"controller": {"controller_model": {"mass_scale": mass_scale}}}))
    if welds:
        from tjhic_drake.run.scenario import apply_overrides
        scenario = apply_overrides(scenario, welds)
    arm = scenario.arm_model()
    plant, context = arm.plant, arm.context.Clone()
    chain, why = serial_chain(plant, context, arm.end_effector_frame)
    assert chain is not None, why
    n = plant.num_velocities()
    lower = np.maximum(plant.GetPositionLowerLimits(), -np.pi)
    upper = np.minimum(plant.GetPositionUpperLimits(), np.pi)
    for _ in range(200):
        q, v = rng.uniform(lower, upper), rng.normal(size=n)
        ours, theirs = chain_values(chain, n, q, v), drake_values(
            plant, context, arm.end_effector_frame, q, v)
        for a, b, tol in zip(ours, theirs, (1e-13, 1e-13, 1e-12, 1e-10)):
            np.testing.assert_allclose(a, b, rtol=0, atol=tol)


def branched_arm():
    """The conftest's 6R arm with a seventh revolute joint on a side branch of its
    second body (not on the path to the tool): not a serial chain."""
    plant = MultibodyPlant(0.0)
    parent = plant.world_body()
    bodies = []
    for i, axis in enumerate(([0, 0, 1], [0, 1, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0],
                              [1, 0, 0])):
        body = plant.AddRigidBody(f"b{i}", SpatialInertia(1.0, np.zeros(3),
                                                          UnitInertia.SolidCube(0.1)))
        frame = plant.AddFrame(FixedOffsetFrame(f"f{i}", parent.body_frame(),
                                                RigidTransform([0.05, 0.02, 0.3])))
        plant.AddJoint(RevoluteJoint(f"j{i}", frame, body.body_frame(), axis))
        parent = body
        bodies.append(body)
    side = plant.AddRigidBody("side", SpatialInertia(0.5, np.zeros(3),
                                                     UnitInertia.SolidCube(0.1)))
    plant.AddJoint(RevoluteJoint("side_joint", bodies[1].body_frame(), side.body_frame(),
                                 [1, 0, 0]))
    tool = plant.AddFrame(FixedOffsetFrame("tool", parent.body_frame(),
                                           RigidTransform([0.0, 0.0, 0.1])))
    plant.Finalize()
    return plant, tool


def prismatic_arm():
    """A prismatic joint at the base, then the 6R arm's first five revolute joints."""
    plant = MultibodyPlant(0.0)
    slide = plant.AddRigidBody("slide", SpatialInertia.MakeFromCentralInertia(
        2.0, [0.01, 0.0, 0.02], RotationalInertia(0.02, 0.03, 0.04)))
    plant.AddJoint(PrismaticJoint("rail", plant.world_frame(), slide.body_frame(),
                                  [0.6, 0.8, 0.0]))
    parent = slide
    for i, axis in enumerate(([0, 0, 1], [0, 1, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0])):
        body = plant.AddRigidBody(f"b{i}", SpatialInertia.MakeFromCentralInertia(
            1.0, [0.0, 0.01 * i, 0.05], RotationalInertia(0.01, 0.01, 0.01)))
        frame = plant.AddFrame(FixedOffsetFrame(f"f{i}", parent.body_frame(),
                                                RigidTransform([0.05, 0.02, 0.3])))
        plant.AddJoint(RevoluteJoint(f"j{i}", frame, body.body_frame(), axis))
        parent = body
    tool = plant.AddFrame(FixedOffsetFrame("tool", parent.body_frame(),
                                           RigidTransform([0.0, 0.0, 0.1])))
    plant.Finalize()
    return plant, tool


def test_a_prismatic_joint_and_the_conftest_arm_are_chains():
    for plant, tool in (prismatic_arm(), six_joint_arm()):
        context = plant.CreateDefaultContext()
        chain, why = serial_chain(plant, context, tool)
        assert chain is not None, why
        n = plant.num_velocities()
        for _ in range(50):
            q, v = rng.uniform(-2, 2, n), rng.normal(size=n)
            for a, b in zip(chain_values(chain, n, q, v),
                            drake_values(plant, context, tool, q, v)):
                np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)


def test_a_tree_that_is_not_a_chain_falls_back_to_drake_s_calls():
    plant, tool = branched_arm()
    chain, why = serial_chain(plant, plant.CreateDefaultContext(), tool)
    assert chain is None and "not on the path" in why


def kinematics_of(fkm, q, v) -> Kinematics:
    context = fkm.CreateDefaultContext()
    fkm.GetInputPort("state").FixValue(context, np.concatenate((q, v)))
    return fkm.GetOutputPort("kinematics").Eval(context)


def test_the_fkm_and_the_atjcm_give_the_same_numbers_on_either_path(controller_model):
    """REDIESTRO: the compiled FKM against the FKM that poses its model Context (and a
    FramePositionTask, which reads that Context, keeps the Drake path); τ_g of either
    against MultibodyPlant's CalcGravityGeneralizedForces, and the ATJCM's torque from
    either FKM's Kinematics, to 1e-10 N·m."""
    plant, context = controller_model
    scenario = load_scenario(MAIN, "simulation_surface_cleaning")
    tasks = scenario.controller.additional_tasks
    frame = scenario.station.end_effector_frame
    compiled = ForwardKinematicsModule(plant, frame, tasks, context)
    posed = ForwardKinematicsModule(plant, frame, tasks, context, compiled=False)
    elbow = ForwardKinematicsModule(
        plant, frame, [FramePositionTask(frame="rediestro::link4", axis=[0, 0, 1])],
        context)
    assert compiled.why_not_compiled == "" and elbow.why_not_compiled.startswith(
        "an additional task")
    atjcm = AugmentedTransposeJacobianController(plant, AtjcmConfig(**PAPER_GAINS),
                                                 controller_context=context)
    for _ in range(20):
        q, v = rng.uniform(-1.5, 1.5, 7), rng.normal(size=7)
        a, b = kinematics_of(compiled, q, v), kinematics_of(posed, q, v)
        assert a.has_gravity and b.has_gravity
        for name in ("X", "Xdot", "J_aug", "z"):
            np.testing.assert_allclose(getattr(a, name), getattr(b, name), atol=1e-13)
        at_q = context.Clone()
        plant.SetPositions(at_q, q)
        drake_tau_g = plant.CalcGravityGeneralizedForces(at_q)
        np.testing.assert_array_equal(b.tau_g, drake_tau_g)
        np.testing.assert_allclose(a.tau_g, drake_tau_g, rtol=0, atol=1e-10)
        y = rng.normal(scale=0.01, size=7)
        torques = [atjcm.torque(y, kin.J_aug, kin.v, kin.tau_g) for kin in (a, b)]
        np.testing.assert_allclose(torques[0], torques[1], rtol=0, atol=1e-10)
