"""HICM, the Hybrid Impedance Control Module (paper §II.1.1, eqs. 1-5).

Frames: W world, E end-effector. Task-space order and the 12-vector pose: task_space.py.
"""

import dataclasses as dc
import typing

import numpy as np
from pydrake.systems.analysis import DiscreteTimeApproximation
from pydrake.systems.framework import LeafSystem
from pydrake.systems.primitives import LinearSystem

from tjhic_drake.task_space import (
    TASK_DIM,
    pose_parts,
    rotation_exp,
    rotation_log,
)
from tjhic_drake.validation import require_nonnegative, require_vector


@dc.dataclass
class HicmConfig:
    """Desired impedance of the HICM (scenario field ``controller.hicm``), diagonal, one
    entry per task axis x y z α β γ. An axis uses the ``*_position`` values while S = 1
    and the ``*_force`` values while S = 0: the two rows of the paper's Table 1, whose
    values are the defaults.

    Attributes:
        M_position, B_position, K_position: M_d (kg or kg·m²), B_d (N·s/m or
            N·m·s/rad), K_d (N/m or N·m/rad) of the position-controlled axes.
        M_force, B_force: M_d and B_d of the force-controlled axes (no stiffness: eq. 1).
        force_travel_limit: m, not in the paper: how far the reference may move from
            X_d along a force-controlled translational axis (0: no limit, the paper's
            scheme). With no stiffness on those axes the reference keeps moving at
            F_d / B_d while there is no contact, so when contact is lost (the pad slides
            off the table) the arm would follow it without end; with a limit it stops
            there. Set it a little beyond the expected distance from X_d to the surface.
    """

    M_position: typing.List[float] = dc.field(default_factory=lambda: [477.0] * 6)
    B_position: typing.List[float] = dc.field(default_factory=lambda: [1100.0] * 6)
    K_position: typing.List[float] = dc.field(default_factory=lambda: [1100.0] * 6)
    M_force: typing.List[float] = dc.field(default_factory=lambda: [5.0] * 6)
    B_force: typing.List[float] = dc.field(default_factory=lambda: [450.0] * 6)
    force_travel_limit: float = 0.0

    def validate(self, field: str) -> None:
        """Checks every field (called once, when the scenario loads)."""
        require_nonnegative(f"{field}.force_travel_limit", self.force_travel_limit, "m",
                            " (0: no limit)")
        for name in _GAINS:
            require_vector(f"{field}.{name}", getattr(self, name), TASK_DIM, positive=True,
                           what="numbers (axes x y z α β γ)")

    def arrays(self) -> dict[str, np.ndarray]:
        """The five gain vectors as arrays."""
        return {name: np.asarray(getattr(self, name), dtype=float) for name in _GAINS}


_GAINS = ("M_position", "B_position", "K_position", "M_force", "B_force")


class HybridImpedanceModule(LeafSystem):
    """HICM: the hybrid impedance outer loop, eqs. (1)-(5).

    Generates the reference trajectory X_r that the inner loop tracks, from the desired
    trajectory (X_d, Ẋ_d, Ẍ_d), the desired force F_d, the measured contact force F_e
    (exerted by the end-effector on the environment) and the selection S (diagonal,
    1 = position-controlled axis, 0 = force-controlled):

        M_d (Ẍ_r − S Ẍ_d) + B_d (Ẋ_r − S Ẋ_d) + K_d S (X_r − X_d) = (I − S) F_d − F_e   (5a)
        X_r(0) = X(0),   Ẋ_r(0) = Ẋ(0)                                            (5b)

    On a force axis (S = 0) this is eq. (1), M_d Ẍ_r + B_d Ẋ_r = F_d − F_e: in free space
    the reference moves at F_d / B_d (eq. 2), and at rest F_e = F_d exactly (no stiffness
    term). On a position axis (S = 1) it is eq. (3), a mass-spring-damper about X_d driven
    by −F_e. (M_d, B_d, K_d) per axis are Table 1's "position" row where S = 1 and its
    "force" row where S = 0 (HicmConfig).

    State. The deviation Δ = X_r ⊖ X_d and its rate Δ̇ (12 numbers): Δ_p = p_r − p_d and
    Δ_o = log(R_r R_dᵀ) (a rotation vector in W). Substituting X_r = X_d ⊕ Δ into (5a):

        M_d Δ̈ + B_d Δ̇ + K_d S Δ = u,   u = (I − S)(F_d − M_d Ẍ_d − B_d Ẋ_d) − F_e

    which is what is integrated. It is exact for translation; for orientation it treats
    Δ_o additively (Ẋ_r = Ẋ_d + Δ̇), exact to first order in |Δ_o|, which stays at the
    scale of contact torques over K_d.

    Contact loss. Optionally (HicmConfig.force_travel_limit, not in the paper) the
    reference on a force-controlled translational axis stops at a set distance from X_d.

    Integration. Exact zero-order-hold discretization: with the inputs held over a control
    period T, each axis' (Δᵢ, Δ̇ᵢ) advances by the matrix exponential of its 2x2 linear
    system (Drake's DiscreteTimeApproximation), precomputed for S = 0 and S = 1. So a
    response to inputs that are constant over each period (a step in X_d, a constant F_d
    in free space) matches the continuous solution exactly at the sample times; the only
    discretization effect is the hold of F_e, which the closed loop samples once per T.

    Outputs: X_r = X_d ⊕ Δ (what the ATJCM tracks) and Ẋ_r = Ẋ_d + Δ̇.

    Ports::

        X_d (12), Xdot_d (6), Xddot_d (6), F_d (6), F_e (6), S (6), X (12), Xdot (6)
            ──▶ HICM ──▶ X_r (12), Xdot_r (6)

    The measured pose X and velocity Ẋ (from the FKM) are read only at initialization,
    for eq. (5b).
    """

    def __init__(self, config: HicmConfig, control_period: float = 0.001):
        super().__init__()
        gains = config.arrays()
        assert control_period > 0
        self.control_period = control_period
        self._M = {1: gains["M_position"], 0: gains["M_force"]}
        self._B = {1: gains["B_position"], 0: gains["B_force"]}
        self._K = {1: gains["K_position"], 0: np.zeros(TASK_DIM)}
        # Φ (6, 2, 2) and Γ (6, 2) per value of S: [Δ; Δ̇]⁺ = Φ [Δ; Δ̇] + Γ u.
        self._Phi, self._Gamma = {}, {}
        for s in (0, 1):
            Phi, Gamma = np.empty((TASK_DIM, 2, 2)), np.empty((TASK_DIM, 2))
            for i in range(TASK_DIM):
                A = np.array(((0.0, 1.0),
                              (-self._K[s][i] / self._M[s][i], -self._B[s][i] / self._M[s][i])))
                B = np.array(((0.0,), (1.0 / self._M[s][i],)))
                discrete = DiscreteTimeApproximation(
                    LinearSystem(A, B, np.zeros((1, 2)), np.zeros((1, 1))),
                    control_period)
                Phi[i], Gamma[i] = discrete.A(), discrete.B()[:, 0]
            self._Phi[s], self._Gamma[s] = Phi, Gamma
        self._modes = {}  # S pattern → _Mode (a task has one or two)
        self._travel_limit = config.force_travel_limit

        self._X_d = self.DeclareVectorInputPort("X_d", 12)
        self._Xdot_d = self.DeclareVectorInputPort("Xdot_d", TASK_DIM)
        self._Xddot_d = self.DeclareVectorInputPort("Xddot_d", TASK_DIM)
        self._F_d = self.DeclareVectorInputPort("F_d", TASK_DIM)
        self._F_e = self.DeclareVectorInputPort("F_e", TASK_DIM)
        self._S = self.DeclareVectorInputPort("S", TASK_DIM)
        self._X = self.DeclareVectorInputPort("X", 12)
        self._Xdot = self.DeclareVectorInputPort("Xdot", TASK_DIM)
        self.DeclareDiscreteState(2 * TASK_DIM)  # [Δ (6); Δ̇ (6)]
        self.DeclareVectorOutputPort("X_r", 12, self._calc_X_r)
        self.DeclareVectorOutputPort("Xdot_r", TASK_DIM, self._calc_Xdot_r)
        self.DeclarePeriodicDiscreteUpdateEvent(control_period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)

    def _mode(self, S: np.ndarray) -> "_Mode":
        """The per-axis gains and the discrete-time update of a selection pattern S."""
        key = S.tobytes()
        mode = self._modes.get(key)
        if mode is None:
            position = S > 0.5
            mode = self._modes[key] = _Mode(
                position, self._M, self._B, self._Phi, self._Gamma)
        return mode

    def _update(self, context, discrete_state) -> None:
        mode = self._mode(self._S.Eval(context))
        inputs = np.concatenate((
            context.get_discrete_state(0).value(),
            self._F_d.Eval(context), self._Xddot_d.Eval(context),
            self._Xdot_d.Eval(context), self._F_e.Eval(context)))
        new = mode.W @ inputs                       # [Δ; Δ̇]⁺ = Φ [Δ; Δ̇] + Γ u
        if self._travel_limit > 0:
            # Force-controlled translational axes stop at |Δ| = limit (no runaway).
            over = mode.limited & (np.abs(new[:TASK_DIM]) > self._travel_limit)
            if over.any():
                new[:TASK_DIM][over] = np.sign(new[:TASK_DIM][over]) * self._travel_limit
                new[TASK_DIM:][over] = 0.0
        discrete_state.set_value(new)

    def _initialize(self, context, discrete_state) -> None:
        p, R = pose_parts(self._X.Eval(context))            # eq. (5b): X_r(0) = X(0)
        p_d, R_d = pose_parts(self._X_d.Eval(context))
        new = np.empty(2 * TASK_DIM)
        new[0:3] = p - p_d
        new[3:6] = rotation_log(R @ R_d.T)
        new[TASK_DIM:] = self._Xdot.Eval(context) - self._Xdot_d.Eval(context)  # Ẋ_r(0) = Ẋ(0)
        discrete_state.set_value(new)

    def _calc_X_r(self, context, output) -> None:
        delta = context.get_discrete_state(0).value()
        x_d = self._X_d.Eval(context)
        X_r = np.empty(12)
        X_r[:3] = x_d[:3] + delta[:3]
        # R_r = exp([Δ_o]×) R_d, column by column (x_d[3:] holds R_d's columns).
        X_r[3:] = (rotation_exp(delta[3:6]) @ x_d[3:].reshape(3, 3, order="F")
                   ).reshape(9, order="F")
        output.SetFromVector(X_r)

    def _calc_Xdot_r(self, context, output) -> None:
        delta_dot = context.get_discrete_state(0).value()[TASK_DIM:]
        output.SetFromVector(self._Xdot_d.Eval(context) + delta_dot)


class _Mode:
    """Gains and the exact discrete-time update of the HICM for one selection S.

    The update [Δ; Δ̇]⁺ = Φ [Δ; Δ̇] + Γ u with u = (I − S)(F_d − M_d Ẍ_d − B_d Ẋ_d) − F_e is
    linear in (Δ, Δ̇, F_d, Ẍ_d, Ẋ_d, F_e), so it is one 12 x 36 matrix W.
    """

    def __init__(self, position, M, B, Phi, Gamma):
        M = np.where(position, M[1], M[0])
        B = np.where(position, B[1], B[0])
        force = (~position).astype(float)               # the (I − S) diagonal
        self.limited = ~position & (np.arange(TASK_DIM) < 3)  # force axes, translational
        P = np.where(position[:, None, None], Phi[1], Phi[0])    # (6, 2, 2)
        G = np.where(position[:, None], Gamma[1], Gamma[0])      # (6, 2)
        n = TASK_DIM
        W = np.zeros((2 * n, 6 * n))
        for row, (phi, gamma) in enumerate(((P[:, 0], G[:, 0]), (P[:, 1], G[:, 1]))):
            r = slice(row * n, (row + 1) * n)
            W[r, 0:n] = np.diag(phi[:, 0])                        # Δ
            W[r, n:2 * n] = np.diag(phi[:, 1])                    # Δ̇
            W[r, 2 * n:3 * n] = np.diag(gamma * force)            # F_d
            W[r, 3 * n:4 * n] = np.diag(-gamma * force * M)        # Ẍ_d
            W[r, 4 * n:5 * n] = np.diag(-gamma * force * B)        # Ẋ_d
            W[r, 5 * n:6 * n] = np.diag(-gamma)                   # F_e
        self.W = W
