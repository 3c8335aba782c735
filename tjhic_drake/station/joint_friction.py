"""Unmodeled joint friction in the simulated arm (a disturbance the controller ignores).

The paper blames its experiment's degraded force tracking on joint friction and
flexibility, which its simulation (and ours, by default) does not have. This system adds
friction to the *simulated* plant only, through its applied-generalized-force input, so
robustness studies can put it back:

    τ_f,i = −c_i tanh(q̇_i / v_s) − b_i q̇_i

Coulomb friction c (N·m) smoothed over the velocity scale v_s (rad/s: below it the
friction fades linearly to zero, which keeps the discrete solver's step smooth), plus
viscous friction b (N·m·s/rad) on top of the model's own joint damping.
"""

import dataclasses as dc
import typing

import numpy as np

from tjhic_drake.leaf_system import PythonLeafSystem
from tjhic_drake.validation import require_positive, require_vector


@dc.dataclass
class JointFrictionConfig:
    """Friction of the simulated arm's joints (scenario field ``station.joint_friction``).

    Attributes:
        coulomb: c_i, N·m per joint (empty: none).
        viscous: b_i, N·m·s/rad per joint (empty: none).
        smoothing_velocity: v_s, rad/s.
    """

    coulomb: typing.List[float] = dc.field(default_factory=list)
    viscous: typing.List[float] = dc.field(default_factory=list)
    smoothing_velocity: float = 0.01

    @property
    def enabled(self) -> bool:
        return bool(self.coulomb) or bool(self.viscous)

    def validate(self, field: str) -> None:
        """Checks every field; that each list has one entry per joint is checked
        against the arm's model (tjhic_drake.run.checks)."""
        for name in ("coulomb", "viscous"):
            require_vector(f"{field}.{name}", getattr(self, name), nonnegative=True,
                           what="numbers, one per joint (empty: none)")
        require_positive(f"{field}.smoothing_velocity", self.smoothing_velocity, "rad/s")

    def arrays(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """(c, b) for an n-joint arm (zeros where a list is empty)."""
        return tuple(np.asarray(getattr(self, name) or [0.0] * n, dtype=float)
                     for name in ("coulomb", "viscous"))


class JointFriction(PythonLeafSystem):
    """τ_f = −c tanh(q̇ / v_s) − b q̇ (module docstring).

    Ports::

        state (2n) ──▶ JointFriction ──▶ generalized_force (n)
    """

    def __init__(self, num_joints: int, config: JointFrictionConfig):
        super().__init__()
        self._c, self._b = config.arrays(num_joints)
        assert self._c.shape == self._b.shape == (num_joints,)
        self._v_s = config.smoothing_velocity
        self._n = num_joints
        self._state = self.DeclareVectorInputPort("state", 2 * num_joints)
        self.DeclareVectorOutputPort("generalized_force", num_joints, self._calc)

    def _calc(self, context, output) -> None:
        v = self._state.Eval(context)[self._n:]
        output.SetFromVector(-self._c * np.tanh(v / self._v_s) - self._b * v)
