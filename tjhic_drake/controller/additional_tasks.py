"""Additional (secondary) tasks Z = g(q) that resolve the arm's redundancy (paper §II.2-II.3).

Configuration control (Seraji 1989) adds r = n − 6 task coordinates to the end-effector
pose, so that the augmented Jacobian J = [J_e; J_c] (eq. 11) is square. Each task here is a
scalar kinematic function φ(q) with its Jacobian ∂φ/∂q (1 x n) and a desired value φ_d:

* :class:`PostureTask` — φ(q) = q_k, the paper's posture control (eqs. 15-17 with k = 2):
  ∂φ/∂q = e_kᵀ. Holds one joint at its home value.
* :class:`FramePositionTask` — φ(q) = uᵀ p_WF(q), the position of a frame F of the arm
  along a world axis u; ∂φ/∂q = uᵀ J_v_WF. With F at the elbow and u = z this is "keep the
  elbow up", a common swivel (arm-angle) control for a 7-DOF arm that, unlike the posture
  task, does not freeze any joint.

Each config is a YAML-loadable dataclass (scenario field ``controller.additional_tasks``,
tagged ``!PostureTask`` / ``!FramePositionTask``); :meth:`validate` checks it when the
scenario loads (the joint number and the frame against the arm are checked once the arm's
model is built, tjhic_drake.run.checks); :meth:`make_evaluator` binds it to a plant once,
and the evaluator's ``calc(plant, context, q) -> (φ, ∂φ/∂q as an (n,) row)`` runs in the
FKM's per-tick path.
"""

import dataclasses as dc
import typing

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from tjhic_drake.errors import config_error
from tjhic_drake.models import find_frame
from tjhic_drake.validation import require_finite, require_vector


@dc.dataclass
class PostureTask:
    """φ(q) = q_k (paper eq. 15 with k = ``joint``).

    Attributes:
        joint: 1-based joint number k, as the paper's "q2" (joint = 2); required.
        target: φ_d, rad. None holds the value the joint has at the start of the run.
    """

    joint: int = 0
    target: typing.Optional[float] = 0.0

    def validate(self, field: str) -> None:
        if isinstance(self.joint, bool) or not isinstance(self.joint, int) \
                or self.joint < 1:
            raise config_error(f"{field}.joint", self.joint,
                               "must be a joint number 1, 2, ... (1-based, as q2)")
        if self.target is not None:
            require_finite(f"{field}.target", self.target, "rad")

    def make_evaluator(self, plant) -> "_PostureEvaluator":
        n = plant.num_velocities()
        assert 1 <= self.joint <= n
        return _PostureEvaluator(self.joint - 1, n)


@dc.dataclass
class FramePositionTask:
    """φ(q) = uᵀ p_WF(q): the position of frame F along the unit world axis u.

    Attributes:
        frame: scoped frame name of F, required (no arm's frame is a default), e.g.
            "rediestro::link4", REDIESTRO's elbow.
        axis: u, a nonzero world direction (normalized on use).
        target: φ_d, m. None holds the value at the start of the run.
    """

    frame: str = ""
    axis: typing.List[float] = dc.field(default_factory=lambda: [0.0, 0.0, 1.0])
    target: typing.Optional[float] = None

    def validate(self, field: str) -> None:
        if not self.frame:
            raise config_error(f"{field}.frame", self.frame, 'must name the frame whose '
                               'position the task holds, e.g. "rediestro::link4"')
        u = require_vector(f"{field}.axis", self.axis, 3)
        if not np.linalg.norm(u) > 0:
            raise config_error(f"{field}.axis", self.axis,
                               "must be a nonzero 3-vector (a world direction)")
        if self.target is not None:
            require_finite(f"{field}.target", self.target, "m")

    def make_evaluator(self, plant) -> "_FramePositionEvaluator":
        u = np.asarray(self.axis, dtype=float)
        frame = find_frame(plant, self.frame, "FramePositionTask.frame")
        return _FramePositionEvaluator(plant, frame, u / np.linalg.norm(u))


AdditionalTask = typing.Union[PostureTask, FramePositionTask]


class _PostureEvaluator:
    #: φ and ∂φ/∂q from q alone (the FKM may then skip posing its model Context)
    needs_context = False

    def __init__(self, index: int, n: int):
        self._index = index
        self._J_c = np.zeros(n)
        self._J_c[index] = 1.0  # ∂φ/∂q = e_kᵀ (eq. 17)

    def calc(self, plant, context, q: np.ndarray) -> tuple[float, np.ndarray]:
        return q[self._index], self._J_c  # φ(q) = q_k (eq. 15)


class _FramePositionEvaluator:
    needs_context = True                  # reads the frame's pose in the posed Context

    def __init__(self, plant, frame, u: np.ndarray):
        self._frame = frame
        self._world = plant.world_frame()
        self._u = u
        self._origin = np.zeros(3)

    def calc(self, plant, context, q: np.ndarray) -> tuple[float, np.ndarray]:
        p_WF = self._frame.CalcPoseInWorld(context).translation()
        J_v_WF = plant.CalcJacobianTranslationalVelocity(
            context, JacobianWrtVariable.kV, self._frame, self._origin, self._world,
            self._world)  # (3, n)
        return float(self._u @ p_WF), self._u @ J_v_WF
