"""The wrist force/torque sensor: weld reaction → F_e, the paper's measured contact force.

Frames: W world, E tool centre point (frame ``eraser_pad::pad_contact``), S sensing plane
(``eraser_pad::pad_mount``, the child frame of the weld flange → S), B the tool's body,
C the tool's centre of mass. Wrenches leave the sensor in the paper's order [f; τ]
(tjhic_drake.task_space).
"""

import dataclasses as dc
import typing

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame, Joint

from tjhic_drake import kernels
from tjhic_drake.leaf_system import PythonLeafSystem
from tjhic_drake.task_space import TASK_DIM
from tjhic_drake.validation import require_nonnegative, require_positive, require_vector


@dc.dataclass
class ForceSensorConfig:
    """The sensor model (scenario field ``station.force_sensor``).

    Attributes:
        compensate_weight: subtract the static effect of the tool's weight (mass and centre
            of mass from the tool's model), as a calibrated real sensor does.
        sample_period: s, period at which noise is drawn and the filter runs (a whole
            multiple of the plant's time step).
        filter_time_constant: s, first-order low-pass filter on F_e (0: no filter):
            Drake's FirstOrderLowPassFilter discretized exactly at ``sample_period``.
        noise_std: standard deviation of additive Gaussian noise per component
            (N, N, N, N·m, N·m, N·m), drawn once per ``sample_period``.
        bias: constant offset added per component (N, N·m).

    The noise's seed is Drake's fixed default, so runs repeat exactly.
    """

    compensate_weight: bool = True
    sample_period: float = 0.001
    filter_time_constant: float = 0.0
    noise_std: typing.List[float] = dc.field(default_factory=lambda: [0.0] * 6)
    bias: typing.List[float] = dc.field(default_factory=lambda: [0.0] * 6)

    def validate(self, field: str) -> None:
        """Checks every field but the multiple of the plant step (Scenario.validate)."""
        require_positive(f"{field}.sample_period", self.sample_period, "s", 0.001)
        require_nonnegative(f"{field}.filter_time_constant", self.filter_time_constant,
                            "s", " (0: no filter)")
        require_vector(f"{field}.noise_std", self.noise_std, TASK_DIM, nonnegative=True,
                       what="numbers (f_x f_y f_z τ_x τ_y τ_z)")
        require_vector(f"{field}.bias", self.bias, TASK_DIM,
                       what="numbers (f_x f_y f_z τ_x τ_y τ_z)")

    @property
    def has_noise(self) -> bool:
        return bool(np.any(np.asarray(self.noise_std) > 0))

    @property
    def has_bias(self) -> bool:
        return bool(np.any(np.asarray(self.bias) != 0))


class WristForceSensor(PythonLeafSystem):
    """The wrench the end-effector exerts on the environment as a calibrated wrist F/T
    sensor reports it (the paper's F_e, ideal: the station adds bias, noise and the
    filter), from the reaction force of the weld between arm and tool.

    Drake reports the weld's reaction as F_CJc_Jc, the spatial force the arm applies to the
    tool body at the weld's child frame S, expressed in S. For the tool at rest,

        (arm on tool) + (weight m g at C) + (environment on tool) = 0,

    and F_e, the wrench the tool exerts on the environment (= −environment on tool),
    about E and expressed in W is

        F_e = (F_arm on tool, at S, in S) rotated by R_WS, shifted from S to E
              + (m g at C, shifted to E)

    i.e. f_e = R_WS f_S + m g_W and τ_e = R_WS τ_S + p_ES_W × R_WS f_S + p_EC_W × m g_W
    (Drake's SpatialForce.Rotate and Shift, written out in kernels.wrist_wrench; tested
    against SpatialForce). So pressing down on a horizontal
    surface gives f_e,z < 0 (the paper's sign, F_d = −20 N), and a tool hanging in free
    space reads 0. With ``compensate_weight`` off the m g terms are dropped (the raw
    sensor: in free space it reads −m g, +3.3 N up for the default pad). The tool's
    inertial forces while it accelerates are not compensated, as on a real sensor.

    The tool's pose comes from the true plant (its body_poses port): the sensor is
    hardware and knows nothing of the controller. Before the plant's first step Drake
    reports a zero reaction (its sampled outputs are not computed yet); the sensor then
    reads no force.

    Ports::

        reaction_forces (abstract, the plant's), body_poses (abstract, the plant's)
            ──▶ WristForceSensor ──▶ F_e (6)
    """

    def __init__(self, plant: MultibodyPlant, sensor_joint: Joint,
                 end_effector_frame: Frame, compensate_weight: bool = True):
        super().__init__()
        tool = sensor_joint.child_body()
        assert sensor_joint.num_velocities() == 0, "the sensor reads a weld's reaction"
        assert end_effector_frame.body().index() == tool.index(), \
            "the end-effector frame must be on the tool the sensor carries"
        context = plant.CreateDefaultContext()
        X_BS = sensor_joint.frame_on_child().GetFixedPoseInBodyFrame()
        X_BE = end_effector_frame.GetFixedPoseInBodyFrame()
        self._R_BS = X_BS.rotation().matrix()
        self._p_SE_B = X_BE.translation() - X_BS.translation()
        self._p_EC_B = tool.CalcCenterOfMassInBodyFrame(context) - X_BE.translation()
        weight = tool.get_mass(context) * plant.gravity_field().gravity_vector()
        self._weight_W = weight if compensate_weight else np.zeros(3)
        # The reaction forces are listed by joint ordinal, which is the JointIndex only
        # while no joint has been removed (a locked joint is removed and welded:
        # tjhic_drake.arms.scene); pydrake does not bind Joint::ordinal().
        self._joint_index = list(plant.GetJointIndices()).index(sensor_joint.index())
        self._tool_index = int(tool.index())

        self._reactions = self.DeclareAbstractInputPort(
            "reaction_forces", AbstractValue.Make([SpatialForce()]))
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()]))
        self.DeclareVectorOutputPort(
            "F_e", TASK_DIM, self._calc_F_e,
            {self._reactions.ticket(), self._poses.ticket()})

    def _calc_F_e(self, context, output) -> None:
        # Before the plant's first step its sampled reaction outputs are zero: the
        # kernel then reports no force rather than −m g.
        F_S_S = self._reactions.Eval(context)[self._joint_index]  # arm on tool, at S, in S
        R_WB = self._poses.Eval(context)[self._tool_index].rotation().matrix()
        kernels.wrist_wrench(R_WB, self._R_BS, F_S_S.translational(), F_S_S.rotational(),
                             self._p_SE_B, self._p_EC_B, self._weight_W,
                             output.get_mutable_value())
