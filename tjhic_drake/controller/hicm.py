"""HICM, the Hybrid Impedance Control Module (paper §II.1.1, eqs. 1-5).

Frames: W world, E end-effector. Task-space order and the 12-vector pose: task_space.py.
"""

import dataclasses as dc
import typing

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.systems.analysis import DiscreteTimeApproximation
from pydrake.systems.primitives import LinearSystem

from tjhic_drake.task_space import (
    POSE_DIM,
    TASK_DIM,
    left_jacobian,
    pose_parts,
    rotation_exp,
    rotation_log,
)
from tjhic_drake import kernels
from tjhic_drake.controller.ctgm import DESIRED, DESIRED_SIZE
from tjhic_drake.leaf_system import PythonLeafSystem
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
        force_damping_below: N/m, not in the paper: the contact damping schedule
            (HybridImpedanceModule, "Contact damping schedule"). In contact, on a surface
            whose stiffness the HICM estimates below this, B_force on the normal is
            lowered in proportion, so that the force loop's pole K / B_d stays that of a
            surface this stiff; on stiffer ones, and before contact, it is B_force. The
            default, 8 kN/m, is below Table 1's own surface (10 kN/m, which the estimate
            reads at 9.4-10.2 kN/m at 1 and 2 ms), so the paper's runs keep Table 1's
            B_d exactly.
            A run caps it for its control period and transport delay
            (run/gains.py, sampled_force_damping_below: the force loop a decade slower
            than the fastest mode the sampled loop can damp; 2.6 kN/m at 4 ms with a
            one-period delay). 0: Table 1's B_force always (the paper's scheme).
    """

    M_position: typing.List[float] = dc.field(default_factory=lambda: [477.0] * 6)
    B_position: typing.List[float] = dc.field(default_factory=lambda: [1100.0] * 6)
    K_position: typing.List[float] = dc.field(default_factory=lambda: [1100.0] * 6)
    M_force: typing.List[float] = dc.field(default_factory=lambda: [5.0] * 6)
    B_force: typing.List[float] = dc.field(default_factory=lambda: [450.0] * 6)
    force_travel_limit: float = 0.0
    force_damping_below: float = 8000.0

    def validate(self, field: str) -> None:
        """Checks every field (called once, when the scenario loads)."""
        require_nonnegative(f"{field}.force_travel_limit", self.force_travel_limit, "m",
                            " (0: no limit)")
        require_nonnegative(f"{field}.force_damping_below", self.force_damping_below,
                            "N/m", " (0: Table 1's B_force always)")
        for name in _GAINS:
            require_vector(f"{field}.{name}", getattr(self, name), TASK_DIM, positive=True,
                           what="numbers (axes x y z α β γ)")

    def arrays(self) -> dict[str, np.ndarray]:
        """The five gain vectors as arrays, and ``force_damping_below`` (a 0-d array)."""
        arrays = {name: np.asarray(getattr(self, name), dtype=float) for name in _GAINS}
        arrays["force_damping_below"] = np.asarray(float(self.force_damping_below))
        return arrays


_GAINS = ("M_position", "B_position", "K_position", "M_force", "B_force")

#: The contact damping schedule (HybridImpedanceModule, "Contact damping schedule"):
#: the lowest fraction of B_force it sets (on a surface 10 times softer than
#: force_damping_below and softer still, B_d stays at a tenth of B_force);
FORCE_DAMPING_FLOOR = 0.1
#: contact begins when the pad presses with this fraction of |F_d| (at least
#: TOUCH_FORCE_MIN N), and ends when it presses with less than half of that;
TOUCH_FRACTION = 0.05
TOUCH_FORCE_MIN = 0.5
#: the stiffness is estimated once the pad presses with half of |F_d|, through a
#: first-order low-pass of this time constant (s).
STIFFNESS_FILTER_S = 0.05


def force_damping_factor(stiffness: float, below: float) -> float:
    """B_d / B_force on a force axis in contact with a surface of ``stiffness`` (N/m):
    min(1, max(FORCE_DAMPING_FLOOR, stiffness / below)); 1 when ``below`` is 0 (no
    schedule) or the stiffness is not known yet (0) (kernels.damping_factor)."""
    return kernels.damping_factor(float(stiffness), float(below), FORCE_DAMPING_FLOOR)


class HybridImpedanceModule(PythonLeafSystem):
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

    Task frame. S and (M_d, B_d, K_d) act on the axes of the task (constraint) frame C,
    R_WC constant (TaskConfig.frame: by default the surface's frame, z its normal). The
    inputs arrive in W and are rotated into C; X_r leaves in W.

    State. The deviation Δ = X_r ⊖ X_d and its rate Δ̇ (12 numbers, in C): Δ_p = p_r − p_d
    and Δ_o the rotation vector of R_r R_dᵀ, so that the reference is composed exactly,

        p_r = p_d + R_WC Δ_p,    R_r = exp([R_WC Δ_o]×) R_d,

    whatever R_d does. Eq. (5a) on these coordinates (Ẋ_r − Ẋ_d ≡ Δ̇):

        M_d Δ̈ + B_d Δ̇ + K_d S Δ = u,   u = (I − S)(F_d − M_d Ẍ_d − B_d Ẋ_d) − F_e

    which is what is integrated: the orientation impedance is a mass-spring-damper on
    the rotation vector of R_r R_dᵀ. The reported angular velocity is that of R_r,
    ω_r = J_l(Δ_o) Δ̇_o + exp([Δ_o]×) ω_d (J_l: SO(3)'s left Jacobian), so that X_r and
    Ẋ_r are consistent while R_d turns.

    Moving task frame (TaskConfig.frame "surface_normal", not in the paper). C turns
    with the surface's normal under the pad (controller.surface_frame); its R_WC(t)
    arrives each tick on ``task_frame``. Δ and Δ̇ are kept on C's axes: each tick they
    are first re-expressed on the new axes, Δ ← R_WC(t)ᵀ R_WC(t − T) Δ (each 3-block; the
    frame's own rate is left out of Δ̇, a term ω_C × Δ of a few µm/s here), the inputs are
    rotated into C with R_WC(t) (the same W matrix, its input blocks turned), F_d, which
    the CTGM gives along C₀'s normal, is put on C's, and X_r is composed with R_WC(t).
    The contact damping schedule's touchdown position p_n,0 follows the turn,
    p_n,0 ← p_n,0 + (R_WC(t) − R_WC(t − T))ᵀ p(t − T), so that its depth
    δ = s (n(t) · p − p_n,0) accumulates the pad's travel along the turning normal,
    not the chord of a curved surface. With C fixed none of this runs.

    Contact loss. Optionally (HicmConfig.force_travel_limit, not in the paper) the
    reference on a force-controlled translational axis stops at a set distance from X_d.

    Integration. Exact zero-order-hold discretization: with the inputs held over a control
    period T, each axis' (Δᵢ, Δ̇ᵢ) advances by the matrix exponential of its 2x2 linear
    system (Drake's DiscreteTimeApproximation), precomputed for S = 0 and S = 1. So a
    response to inputs that are constant over each period (a step in X_d, a constant F_d
    in free space) matches the continuous solution exactly at the sample times; the only
    discretization effect is the hold of F_e, which the closed loop samples once per T.

    Contact damping schedule (HicmConfig.force_damping_below, not in the paper). On a
    force axis in contact the loop is M_d Δ̈ + B_d Δ̇ = F_d − F_e with F_e ≈ k Δ: its slow
    pole is k / B_d (plus the surface's own damping), 22 /s with Table 1's B_d on its own
    10 kN/m but 6.7 /s on 3 kN/m, where the force error then decays for seconds
    (docs/rates.md, "Why those points miss"). So on each translational force axis the
    HICM estimates the surface's stiffness, as force against penetration since touchdown:

        k̂ ← low-pass( (F_n − F_n,0) / δ ),   δ = s (p_n − p_n,0),   s = sign(F_d,n)

    with F_n = s F_e,n the pressing force and p_n the pad's position along the axis
    (from the FKM), both in C; (p_n,0, F_n,0) are taken at touchdown, when F_n first
    reaches TOUCH_FRACTION |F_d|, and k̂ once F_n ≥ |F_d| / 2 (its filter:
    STIFFNESS_FILTER_S). It lowers that axis' damper to B_d = B_force ·
    force_damping_factor(k̂, below), which keeps the pole k / B_d of a surface of
    ``below`` on softer ones. Friction does not enter (F_n and δ are along the normal).
    Before contact (the approach at F_d / B_d, eq. 2), on surfaces at least ``below``
    stiff, and once contact is lost (F_n below half the touchdown force) B_d is
    B_force, and the update is exactly the precomputed one. The estimate lives in the
    HICM's state (``contact``: per axis touched, p_n,0, F_n,0, k̂).

    Outputs: X_r = X_d ⊕ Δ (what the ATJCM tracks) and Ẋ_r (above), held in the HICM's
    state: each update, having advanced Δ, composes them with the CTGM's desired pose and
    velocity one period ahead (X_d_next, Xdot_d_next), which is the tick at which the
    ATJCM reads them. So the ATJCM sees exactly X_d(t) ⊕ Δ(t), and no output callback
    runs.

    Ports::

        desired (60: the CTGM's X_d, Xdot_d, Xddot_d, F_d, S, X_d_next, Xdot_d_next,
        Xddot_d_next, ctgm.DESIRED_SIGNALS), F_e (6), X (12), Xdot (6),
        [task_frame (9: R_WC, a moving task frame only)]
            ──▶ HICM ──▶ X_r (12), Xdot_r (6), contact_stiffness (3: k̂, a diagnostic)

    The CTGM's signals arrive in one port, read once per tick (ctgm.py, "One port").
    The measured pose X and velocity Ẋ (from the FKM) and X_d are read only at
    initialization, for eq. (5b).
    """

    def __init__(self, config: HicmConfig, control_period: float = 0.001,
                 R_WC: RotationMatrix = RotationMatrix(), moving_frame: bool = False):
        """
        Args:
            config: the desired impedance (validated).
            control_period: T, s.
            R_WC: the task frame C's orientation in W: S and the impedance act on C's
                axes (TaskConfig.frame, resolved; with ``moving_frame``, the nominal
                frame C₀ in which the CTGM gives F_d).
            moving_frame: C moves (TaskConfig.frame "surface_normal"): its R_WC arrives
                each tick on the input ``task_frame`` (class docstring, "Moving task
                frame").
        """
        super().__init__()
        gains = config.arrays()
        assert control_period > 0
        self.control_period = control_period
        self._moving = moving_frame
        self._R_WC0 = np.ascontiguousarray(R_WC.matrix())
        if moving_frame:
            R_WC = RotationMatrix()          # the modes' W: unrotated, turned each tick
        # Block rotations [R 0; 0 R] between W and C for the 6-vectors; None when C = W
        # (the arithmetic is then exactly that of a world-frame HICM).
        rotated = not np.array_equal(R_WC.matrix(), np.eye(3))
        self._R_WC = np.kron(np.eye(2), R_WC.matrix()) if rotated else None
        self._R_WC3 = np.ascontiguousarray(R_WC.matrix())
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
        self._damping_below = float(config.force_damping_below)
        self._no_schedule = np.zeros(TASK_DIM)
        self._R_CW3 = np.ascontiguousarray(R_WC.matrix().T)
        self._filter_gain = min(1.0, control_period / STIFFNESS_FILTER_S)

        self._desired = self.DeclareVectorInputPort("desired", DESIRED_SIZE)
        self._F_e = self.DeclareVectorInputPort("F_e", TASK_DIM)
        self._X = self.DeclareVectorInputPort("X", POSE_DIM)
        self._Xdot = self.DeclareVectorInputPort("Xdot", TASK_DIM)
        self._deviation = self.DeclareDiscreteState(2 * TASK_DIM)  # [Δ (6); Δ̇ (6)]
        self._X_r = self.DeclareDiscreteState(POSE_DIM)
        self._Xdot_r = self.DeclareDiscreteState(TASK_DIM)
        # per translational axis: touched (0/1), p_n,0, F_n,0, k̂ (the schedule's state)
        self._contact = self.DeclareDiscreteState(12)
        if moving_frame:
            self._frame = self.DeclareVectorInputPort("task_frame", 9)
            # the frame of the last tick (9, column by column) and p_WE then (3)
            self._last = self.DeclareDiscreteState(np.concatenate((
                self._R_WC0.reshape(9, order="F"), np.zeros(3))))
        self.DeclareStateOutputPort("X_r", self._X_r)
        self.DeclareStateOutputPort("Xdot_r", self._Xdot_r)
        self.DeclareVectorOutputPort(
            "contact_stiffness", 3,
            lambda context, out: out.SetFromVector(self.contact_estimate(context)["k"]),
            prerequisites_of_calc={self.xd_ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(control_period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)

    def _mode(self, S: np.ndarray) -> "_Mode":
        """The per-axis gains and the discrete-time update of a selection pattern S."""
        key = S.tobytes()
        mode = self._modes.get(key)
        if mode is None:
            position = S > 0.5
            mode = self._modes[key] = _Mode(
                position, self._M, self._B, self._Phi, self._Gamma, self._R_WC)
        return mode

    def _update(self, context, discrete_state) -> None:
        if self._moving:
            self._update_moving(context, discrete_state)
            return
        desired = self._desired.Eval(context)
        mode = self._mode(desired[DESIRED["S"]])
        F_e = self._F_e.Eval(context)
        B = self._no_schedule
        if self._damping_below > 0.0:
            B = self._schedule(context, discrete_state, desired, F_e, mode)
        # [Δ; Δ̇]⁺ = Φ [Δ; Δ̇] + Γ u, the force axes' travel limit, and the reference
        # composed with the next desired pose (kernels.hicm_advance), written in place
        # into the update's state (no scratch on the System).
        kernels.hicm_advance(
            mode.W, context.get_discrete_state(self._deviation).value(),
            desired[DESIRED["F_d"]], desired[DESIRED["Xddot_d"]],
            desired[DESIRED["Xdot_d"]], F_e, mode.limited,
            self._travel_limit, self._R_WC3, desired[DESIRED["X_d_next"]],
            desired[DESIRED["Xdot_d_next"]], discrete_state.get_mutable_value(
                self._deviation), discrete_state.get_mutable_value(self._X_r),
            discrete_state.get_mutable_value(self._Xdot_r), self._M[0], B,
            self.control_period)

    def _update_moving(self, context, discrete_state) -> None:
        """One tick in a moving task frame (class docstring, "Moving task frame")."""
        desired = self._desired.Eval(context)
        mode = self._mode(desired[DESIRED["S"]])
        F_e, X = self._F_e.Eval(context), self._X.Eval(context)
        R = np.ascontiguousarray(self._frame.Eval(context).reshape(3, 3, order="F"))
        last = context.get_discrete_state(self._last).value()
        R_last = last[:9].reshape(3, 3, order="F")
        # Δ, Δ̇ from the last tick's C to this one's
        turn = R.T @ R_last
        deviation = (context.get_discrete_state(self._deviation).value()
                     .reshape(4, 3) @ turn.T).reshape(12)
        R6 = np.kron(np.eye(2), R)
        W = mode.W.copy()
        n = TASK_DIM
        W[:, 2 * n:] = W[:, 2 * n:] @ np.kron(np.eye(4), R6.T)    # inputs W → C
        # F_d as the CTGM gives it, along C₀'s axes, onto C's
        F_d = np.kron(np.eye(2), R @ self._R_WC0.T) @ desired[DESIRED["F_d"]]
        B = self._no_schedule
        if self._damping_below > 0.0:
            # the touchdown position along each axis of C follows C's turn, so that the
            # depth is the pad's travel along the turning normal (class docstring)
            contact = context.get_discrete_state(self._contact).value().copy()
            contact[3:6] += (R - R_last).T @ last[9:12]
            B = self._schedule_in(contact, discrete_state, desired, F_e, mode, R.T, F_d,
                                  X)
        kernels.hicm_advance(
            W, np.ascontiguousarray(deviation), F_d, desired[DESIRED["Xddot_d"]],
            desired[DESIRED["Xdot_d"]], F_e, mode.limited, self._travel_limit, R,
            desired[DESIRED["X_d_next"]], desired[DESIRED["Xdot_d_next"]],
            discrete_state.get_mutable_value(self._deviation),
            discrete_state.get_mutable_value(self._X_r),
            discrete_state.get_mutable_value(self._Xdot_r), self._M[0], B,
            self.control_period)
        discrete_state.set_value(self._last, np.concatenate((R.reshape(9, order="F"),
                                                             X[:3])))

    @property
    def schedules_force_damping(self) -> bool:
        """Whether the contact damping schedule is on (force_damping_below > 0); off,
        its state is never written."""
        return self._damping_below > 0.0

    def contact_estimate(self, context) -> dict:
        """The contact damping schedule's state per translational axis of C (class
        docstring): ``touched`` (0/1), ``p0`` and ``F0`` at touchdown (m, N), and the
        stiffness estimate ``k`` (N/m, 0 while there is none)."""
        state = context.get_discrete_state(self._contact).value()
        return dict(touched=state[0:3], p0=state[3:6], F0=state[6:9], k=state[9:12])

    def _schedule(self, context, discrete_state, desired, F_e, mode) -> np.ndarray:
        """Advances the contact estimate (class docstring, "Contact damping schedule";
        kernels.contact_schedule) and returns the damper of each translational force
        axis whose B_d it lowers this tick (0 elsewhere: the precomputed update)."""
        return self._schedule_in(context.get_discrete_state(self._contact).value(),
                                 discrete_state, desired, F_e, mode, self._R_CW3,
                                 desired[DESIRED["F_d"]], self._X.Eval(context))

    def _schedule_in(self, state, discrete_state, desired, F_e, mode, R_CW, F_d,
                     X) -> np.ndarray:
        """_schedule from the schedule's ``state``, in the frame R_CW, with F_d in W."""
        if not mode.presses:                  # no force axis: nothing to estimate
            if state[0:3].any():
                discrete_state.set_value(self._contact, np.zeros(12))
            return self._no_schedule
        B = np.empty(TASK_DIM)
        kernels.contact_schedule(
            state, discrete_state.get_mutable_value(self._contact), mode.limited,
            X, F_e, F_d, np.ascontiguousarray(R_CW), self._B[0], self._damping_below,
            self._filter_gain, FORCE_DAMPING_FLOOR, TOUCH_FRACTION, TOUCH_FORCE_MIN, B)
        return B

    def _next_desired(self, context) -> tuple:
        """The CTGM's desired pose and velocity one period ahead (X_d_next, Xdot_d_next)."""
        desired = self._desired.Eval(context)
        return desired[DESIRED["X_d_next"]], desired[DESIRED["Xdot_d_next"]]

    def _initialize(self, context, discrete_state) -> None:
        desired = self._desired.Eval(context)
        p, R = pose_parts(self._X.Eval(context))            # eq. (5b): X_r(0) = X(0)
        p_d, R_d = pose_parts(desired[DESIRED["X_d"]])
        Xdot, Xdot_d = self._Xdot.Eval(context), desired[DESIRED["Xdot_d"]]
        delta = np.concatenate((p - p_d, rotation_log(R @ R_d.T)))
        # Ẋ_r(0) = Ẋ(0): Δ̇_p = ṗ − ṗ_d, and ω = J_l(Δ_o) Δ̇_o + exp(Δ_o) ω_d.
        delta_dot = np.concatenate((
            Xdot[:3] - Xdot_d[:3],
            np.linalg.solve(left_jacobian(delta[3:]),
                            Xdot[3:] - rotation_exp(delta[3:]) @ Xdot_d[3:])))
        R6 = self._R_WC
        if self._moving:                                   # C at the start
            R = self._frame.Eval(context).reshape(3, 3, order="F")
            R6 = np.kron(np.eye(2), R)
            discrete_state.set_value(self._last, np.concatenate((
                R.reshape(9, order="F"), self._X.Eval(context)[:3])))
        if R6 is not None:                                 # W → C
            delta, delta_dot = R6.T @ delta, R6.T @ delta_dot
        self._write(discrete_state, np.concatenate((delta, delta_dot)),
                    *self._next_desired(context), R6)

    def refresh_reference(self, context) -> None:
        """Recomputes the held X_r, Ẋ_r in ``context`` from its Δ state and the current
        X_d_next, Xdot_d_next of its desired input (for tools that write the state
        directly, such as the modal analysis)."""
        R6 = self._R_WC
        if self._moving:
            R6 = np.kron(np.eye(2), context.get_discrete_state(self._last).value()[:9]
                         .reshape(3, 3, order="F"))
        self._write(context.get_mutable_discrete_state(),
                    context.get_discrete_state(self._deviation).value().copy(),
                    *self._next_desired(context), R6)

    def _write(self, discrete_state, deviation: np.ndarray, x_d: np.ndarray,
               Xdot_d: np.ndarray, R6: "np.ndarray | None") -> None:
        """Holds [Δ; Δ̇] and the reference it gives with the CTGM's next desired pose and
        velocity: X_r = X_d ⊕ Δ and Ẋ_r, what the ATJCM uses at the next tick (R6: the
        block rotation from C to W, None when C = W)."""
        discrete_state.set_value(self._deviation, deviation)
        delta, delta_dot = deviation[:TASK_DIM], deviation[TASK_DIM:]
        if R6 is not None:                                 # C → W
            delta, delta_dot = R6 @ delta, R6 @ delta_dot
        X_r, Xdot_r = np.empty(POSE_DIM), np.empty(TASK_DIM)
        kernels.compose_reference(np.ascontiguousarray(delta),
                                  np.ascontiguousarray(delta_dot), x_d, Xdot_d, X_r, Xdot_r)
        discrete_state.set_value(self._X_r, X_r)
        discrete_state.set_value(self._Xdot_r, Xdot_r)


class _Mode:
    """Gains and the exact discrete-time update of the HICM for one selection S.

    The update [Δ; Δ̇]⁺ = Φ [Δ; Δ̇] + Γ u with u = (I − S)(F_d − M_d Ẍ_d − B_d Ẋ_d) − F_e is
    linear in (Δ, Δ̇, F_d, Ẍ_d, Ẋ_d, F_e), so it is one 12 x 36 matrix W.
    """

    def __init__(self, position, M, B, Phi, Gamma, R_WC=None):
        M = np.where(position, M[1], M[0])
        B = np.where(position, B[1], B[0])
        force = (~position).astype(float)               # the (I − S) diagonal
        self.limited = ~position & (np.arange(TASK_DIM) < 3)  # force axes, translational
        self.presses = bool(self.limited.any())       # a translational force axis at all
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
        if R_WC is not None:
            # The inputs arrive in W; the state and the impedance are in C.
            for block in range(2, 6):
                W[:, block * n:(block + 1) * n] = W[:, block * n:(block + 1) * n] @ R_WC.T
        self.W = W
