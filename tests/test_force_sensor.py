"""The wrist force sensor against Drake's ContactResults, on the static press rig."""

import numpy as np
import pytest

from tjhic_drake.run.scenario import Scenario
from tjhic_drake.station.contact_model import SurfaceConfig
from tjhic_drake.station.press_rig import PressRig
from tjhic_drake.station.wrist_force_sensor import WristForceSensor


def make_rig(tilt_rpy=(0.0, 0.0, 0.0), compensate_weight=True):
    rig = PressRig(SurfaceConfig(), Scenario().plant_config, tilt_rpy=tilt_rpy)
    dut = rig.builder.AddSystem(WristForceSensor(
        rig.plant, rig.sensor_joint, rig.pad_contact, compensate_weight))
    rig.builder.Connect(rig.plant.get_reaction_forces_output_port(),
                        dut.GetInputPort("reaction_forces"))
    rig.builder.Connect(rig.plant.get_body_poses_output_port(),
                        dut.GetInputPort("body_poses"))
    rig.build()
    return rig, dut


def sensor_reading(rig, dut, context):
    """F_e as the sensor computes it from the rig's true plant."""
    return dut.GetOutputPort("F_e").Eval(dut.GetMyContextFromRoot(context))


@pytest.mark.parametrize("tilt_rpy", [(0.0, 0.0, 0.0), (0.03, -0.02, 0.4)])
@pytest.mark.parametrize("force", [5.0, 20.0])
def test_sensor_reads_the_force_on_the_surface(tilt_rpy, force):
    """Pressed statically, F_e (paper sign: what the pad exerts on the table, about E, in W)
    is minus the table's force and moment on the pad from ContactResults, within 1 % of
    the contact force; pressing down gives a negative z component."""
    rig, dut = make_rig(tilt_rpy)
    result, context = rig.press(force - rig.moving_weight, duration=1.0)
    assert result.settled_speed < 1e-3
    F_e = sensor_reading(rig, dut, context)
    expected = -np.concatenate((result.contact_force_W, result.contact_moment_E_W))
    tolerance = 0.01 * np.linalg.norm(result.contact_force_W)
    np.testing.assert_allclose(F_e, expected, atol=tolerance)
    assert F_e[2] == pytest.approx(-force, rel=0.01)
    assert F_e[2] < 0


def test_weight_compensation_in_free_space():
    """Hanging in free space (ram held up, no contact): the compensated sensor reads 0; the
    raw sensor reads −m g: holding the tool up looks like the environment pulling it up."""
    for compensate in (True, False):
        rig, dut = make_rig(compensate_weight=compensate)
        # Push up exactly the moving weight: the ram hovers at rest above the table.
        result, context = rig.press(-rig.moving_weight, duration=0.2)
        assert np.linalg.norm(result.contact_force_W) == 0.0
        F_e = sensor_reading(rig, dut, context)
        pad_mass = rig.pad_body.get_mass(rig.plant.CreateDefaultContext())
        if compensate:
            np.testing.assert_allclose(F_e, np.zeros(6), atol=1e-9)
        else:
            np.testing.assert_allclose(F_e[:3], [0.0, 0.0, 9.81 * pad_mass], atol=1e-9)


def test_arithmetic_equals_drakes_spatial_force_rotate_and_shift():
    """The sensor's written-out Rotate/Shift equals Drake's SpatialForce algebra on the
    same reaction and pose (to 1e-12), on a tilted rig where every term is non-zero."""
    from pydrake.multibody.math import SpatialForce

    rig, dut = make_rig((0.03, -0.02, 0.4))
    result, context = rig.press(10.0 - rig.moving_weight, duration=0.3)
    plant_context = rig.plant.GetMyContextFromRoot(context)
    F_S_S = rig.plant.get_reaction_forces_output_port().Eval(plant_context)[
        int(rig.sensor_joint.index())]
    tool = rig.sensor_joint.child_body()
    X_WB = rig.plant.EvalBodyPoseInWorld(plant_context, tool)
    X_BS = rig.sensor_joint.frame_on_child().GetFixedPoseInBodyFrame()
    X_BE = rig.pad_contact.GetFixedPoseInBodyFrame()
    R_WB = X_WB.rotation()
    p_SE_W = R_WB @ (X_BE.translation() - X_BS.translation())
    mass = tool.get_mass(rig.plant.CreateDefaultContext())
    p_EC_W = R_WB @ (tool.CalcCenterOfMassInBodyFrame(rig.plant.CreateDefaultContext())
                     - X_BE.translation())
    expected = (F_S_S.Rotate(R_WB @ X_BS.rotation()).Shift(p_SE_W)
                + SpatialForce(np.zeros(3), mass * rig.plant.gravity_field()
                               .gravity_vector()).Shift(-p_EC_W))
    np.testing.assert_allclose(
        sensor_reading(rig, dut, context),
        np.concatenate((expected.translational(), expected.rotational())), atol=1e-12)
