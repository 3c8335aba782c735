"""FKM (eqs. 7, 8, 11) against MultibodyPlant calls and finite differences."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from conftest import six_joint_arm, random_positions
from tjhic_drake.controller.additional_tasks import FramePositionTask, PostureTask
from tjhic_drake.controller.fkm import ForwardKinematicsModule
from tjhic_drake.task_space import orientation_error, pose_parts, pose_vector, rotation_log

EE = "eraser_pad::pad_contact"
rng = np.random.default_rng(7)


@pytest.fixture(scope="module")
def plant(controller_model):
    return controller_model[0]


def evaluate(dut, q, v):
    """Every vector output, and the kinematics port's J_aug = [J_e; J_c] (flattened
    row-major), checking that the kinematics port holds the vector outputs' values."""
    context = dut.CreateDefaultContext()
    dut.GetInputPort("state").FixValue(context, np.concatenate((q, v)))
    out = {dut.get_output_port(i).get_name(): dut.get_output_port(i).Eval(context)
           for i in range(1, dut.num_output_ports())}
    kin = dut.GetOutputPort("kinematics").Eval(context)
    for name in ("X", "Xdot", "z"):
        np.testing.assert_array_equal(getattr(kin, name), out[name])
    out["J_aug"] = kin.J_aug.reshape(-1).copy()
    out["J_e"] = kin.J_aug[:6].reshape(-1).copy()
    out["J_c"] = kin.J_aug[6:].reshape(-1).copy()
    np.testing.assert_array_equal(kin.q, q)
    np.testing.assert_array_equal(kin.v, v)
    return out


def pose(plant, context, frame, q):
    plant.SetPositions(context, q)
    X = frame.CalcPoseInWorld(context)
    return X.translation(), X.rotation().matrix()


def pose_rate(plant, context, frame, q, dq, h=1e-6):
    """Central finite difference of the pose along dq: [ṗ; ω] (ω from log(R₁R₀ᵀ))."""
    p1, R1 = pose(plant, context, frame, q + h * dq)
    p0, R0 = pose(plant, context, frame, q - h * dq)
    return np.concatenate(((p1 - p0) / (2 * h), rotation_log(R1 @ R0.T) / (2 * h)))


def assert_jacobian_matches_finite_differences(plant, context, frame, q, J):
    for i, e in enumerate(np.eye(len(q))):
        np.testing.assert_allclose(J[:, i], pose_rate(plant, context, frame, q, e),
                                   atol=1e-6)


def test_port_sizes(plant):
    dut = ForwardKinematicsModule(plant, EE, [PostureTask(2)])
    assert dut.GetInputPort("state").size() == 14
    assert dut.get_output_port(0).get_name() == "kinematics"
    sizes = {dut.get_output_port(i).get_name(): dut.get_output_port(i).size()
             for i in range(1, dut.num_output_ports())}
    assert sizes == dict(X=12, Xdot=6, z=1, sigma_min=1, sigma_min_e=1)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("state").FixValue(context, np.zeros(14))
    assert dut.GetOutputPort("kinematics").Eval(context).J_aug.shape == (7, 7)


@pytest.mark.parametrize("frame_name", [EE, "rediestro::flange"])
def test_pose_velocity_and_jacobian(plant, frame_name):
    """At 20 seeded random states: X equals MultibodyPlant's pose of the frame; J_e equals
    CalcJacobianSpatialVelocity (rows reordered to [v; ω]) and central finite differences
    of the pose (1e-6); Ẋ equals the finite difference of the pose along q̇."""
    dut = ForwardKinematicsModule(plant, frame_name, [PostureTask(2)])
    frame = dut.end_effector_frame
    context = plant.CreateDefaultContext()
    for q in random_positions(plant, rng, 20):
        v = rng.normal(size=7)
        out = evaluate(dut, q, v)
        p, R = pose(plant, context, frame, q)
        p_dut, R_dut = pose_parts(out["X"])
        np.testing.assert_allclose(p_dut, p, atol=1e-12)
        np.testing.assert_allclose(R_dut, R, atol=1e-12)
        J_V = plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, frame,
                                                np.zeros(3), plant.world_frame(),
                                                plant.world_frame())
        J_e = out["J_e"].reshape(6, 7)
        np.testing.assert_allclose(J_e, np.vstack((J_V[3:], J_V[:3])), atol=1e-12)
        assert_jacobian_matches_finite_differences(plant, context, frame, q, J_e)
        np.testing.assert_allclose(out["Xdot"], pose_rate(plant, context, frame, q, v),
                                   atol=1e-6)


def test_augmented_jacobian_and_its_smallest_singular_value(plant):
    """J = [J_e; J_c] with the posture row e_2ᵀ (eq. 17); σ_min from an SVD of that;
    σ_min(J_e) from the eigenvalues of J_e J_eᵀ."""
    dut = ForwardKinematicsModule(plant, EE, [PostureTask(2)])
    for q in random_positions(plant, rng, 5):
        out = evaluate(dut, q, np.zeros(7))
        J = out["J_aug"].reshape(7, 7)
        np.testing.assert_array_equal(J[:6], out["J_e"].reshape(6, 7))
        np.testing.assert_array_equal(J[6], [0, 1, 0, 0, 0, 0, 0])
        np.testing.assert_array_equal(out["J_c"], [0, 1, 0, 0, 0, 0, 0])
        assert out["z"][0] == q[1]
        assert out["sigma_min"][0] == pytest.approx(
            np.linalg.svd(J, compute_uv=False).min(), rel=1e-12)
        # σ_min(J_e) from the eigenvalues of the Gram matrix J_e J_eᵀ (6 x 6).
        J_e = J[:6]
        assert out["sigma_min_e"][0] == pytest.approx(
            np.sqrt(np.linalg.eigvalsh(J_e @ J_e.T).min()), rel=1e-8)


def test_frame_position_task_against_finite_differences(plant):
    """φ = uᵀ p_WF (elbow height): value from the plant, Jacobian by finite differences."""
    task = FramePositionTask(frame="rediestro::link4", axis=[0.0, 0.6, 0.8])
    dut = ForwardKinematicsModule(plant, EE, [task])
    elbow = plant.GetFrameByName("link4")
    context = plant.CreateDefaultContext()
    u = np.array([0.0, 0.6, 0.8])
    h = 1e-6
    for q in random_positions(plant, rng, 5):
        out = evaluate(dut, q, np.zeros(7))
        assert out["z"][0] == pytest.approx(u @ pose(plant, context, elbow, q)[0],
                                            abs=1e-12)
        fd = [(u @ pose(plant, context, elbow, q + h * e)[0]
               - u @ pose(plant, context, elbow, q - h * e)[0]) / (2 * h)
              for e in np.eye(7)]
        np.testing.assert_allclose(out["J_c"], fd, atol=1e-6)


def test_orientation_error_is_sin_theta_k():
    """e_o(R_d, R) = ½(n × n_d + s × s_d + a × a_d) = sin θ k, θ k the angle-axis of
    R_d Rᵀ, for random rotations; near 180° it vanishes (documented behaviour)."""
    for _ in range(100):
        R = RotationMatrix(_random_quaternion()).matrix()
        R_d = RotationMatrix(_random_quaternion()).matrix()
        angle_axis = RotationMatrix(R_d @ R.T).ToAngleAxis()
        expected = np.sin(angle_axis.angle()) * angle_axis.axis()
        literal = 0.5 * sum(np.cross(R[:, i], R_d[:, i]) for i in range(3))
        e_o = orientation_error(_pose(R_d), _pose(R))
        np.testing.assert_allclose(e_o, expected, atol=1e-12)
        np.testing.assert_allclose(e_o, literal, atol=1e-12)
    R = RotationMatrix(_random_quaternion()).matrix()
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    for theta in (np.pi - 1e-3, np.pi - 1e-6, np.pi):
        R_d = RotationMatrix(_angle_axis(theta, axis)).matrix() @ R
        e_o = orientation_error(_pose(R_d), _pose(R))
        np.testing.assert_allclose(e_o, np.sin(theta) * axis, atol=1e-12)
    assert np.linalg.norm(e_o) < 1e-12  # θ = π: no restoring term


def _pose(R):
    """A 12-vector pose with rotation R (position irrelevant here)."""
    return pose_vector(RigidTransform(RotationMatrix(R), rng.normal(size=3)))


def _random_quaternion():
    from pydrake.common.eigen_geometry import Quaternion

    w = rng.normal(size=4)
    return Quaternion(w / np.linalg.norm(w))


def _angle_axis(theta, axis):
    from pydrake.common.eigen_geometry import AngleAxis

    return AngleAxis(theta, axis)


def test_plants_that_break_its_invariants_are_refused(plant):
    """Internal invariants (users' scenarios are checked before, in run.checks): J must
    be square, the plant finalized, the base welded."""
    with pytest.raises(ValueError, match="n − 6 = 1"):
        ForwardKinematicsModule(plant, EE, [])
    with pytest.raises(ValueError, match="finalized"):
        ForwardKinematicsModule(MultibodyPlant(0.0), EE, [PostureTask(2)])
    floating = MultibodyPlant(0.0)
    from tjhic_drake.models import make_parser
    make_parser(floating).AddModels(url="package://tjhic_drake/eraser_pad/eraser_pad.sdf")
    floating.Finalize()
    with pytest.raises(ValueError, match="floating base"):
        ForwardKinematicsModule(floating, "eraser_pad::pad_contact", [PostureTask(2)])


def test_any_plant_a_six_joint_arm_without_additional_tasks():
    """The FKM is not tied to REDIESTRO: on a 6-joint arm built here (no additional task,
    so J = J_e is square), pose and Jacobian match the plant and finite differences."""
    plant, tool = six_joint_arm()
    dut = ForwardKinematicsModule(plant, "tool", [])
    context = plant.CreateDefaultContext()
    for q in [rng.uniform(-2, 2, 6) for _ in range(5)]:
        out = evaluate(dut, q, np.zeros(6))
        p, R = pose(plant, context, tool, q)
        np.testing.assert_allclose(out["X"][:3], p, atol=1e-12)
        assert_jacobian_matches_finite_differences(plant, context, tool, q,
                                                   out["J_aug"].reshape(6, 6))
