"""ATJCM, the Augmented Transpose Jacobian Controller Module (paper §II.2.1, eqs. 9-14).

Frames: W world, E end-effector (tool centre point). Task-space order: see task_space.py.
"""

import dataclasses as dc
import typing

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import EventStatus, ValueProducer

from tjhic_drake.controller.arm_model import model_joint_damping
from tjhic_drake.controller.fkm import Kinematics, require_arm_plant
from tjhic_drake.controller.potentials import (
    PaperPotential,
    PotentialFunction,
    QuadraticPotential,
)
from tjhic_drake import kernels
from tjhic_drake.task_space import POSE_DIM, TASK_DIM
from tjhic_drake.errors import config_error
from tjhic_drake.leaf_system import PythonLeafSystem
from tjhic_drake.validation import require_one_of, require_range, require_vector


@dc.dataclass
class AtjcmConfig:
    """Gains of the ATJCM (scenario field ``controller.atjcm``); one entry per augmented
    task coordinate: x y z (m), three orientation (rad), then the additional tasks.

    A gain left empty is the gain rule's (``controller.gains: derived``, the default:
    tjhic_drake/controller/gain_rule.py, for the arm, the control period and the
    transport delay), or the paper's experimental gains (§III.2, PAPER_GAINS) with
    ``controller.gains: explicit``. A gain given is used as it is.

    Attributes:
        potential: "paper" (eqs. 13-14: ∇U = K_p tanh(σ ỹ / 2)) or "quadratic"
            (∇U = (K_p σ / 2) ỹ, the same small-error stiffness without saturation).
        K_p: potential gains, N (translation) or N·m (orientation, additional tasks);
            the bound of each saturating spring.
        sigma: potential shape σ, 1/m or 1/rad; small-error stiffness is K_p σ / 2.
        K_v: joint damping, N·m·s/rad, one per joint.
        task_damping: D, N·s/m (translation) or N·m·s/rad, one per augmented task
            coordinate: damping on the rate of the task error, τ gets Jᵀ D (Ẏ_r − J q̇)
            with Ẏ_r = [Ẋ_r; 0] (the HICM's reference velocity), so it damps the arm
            about its reference without dragging it behind a moving one. Empty (the
            default): none, the paper's eq. (12) exactly. Not in the paper; for contact
            with stiff surfaces (docs/contact.md).
        task_damping_matrix: D as a whole n x n matrix (rows of n), symmetric and
            positive semi-definite, instead of ``task_damping``'s diagonal (give at most
            one of the two). The gain rule (gain_rule.py) derives this one: damping that
            is diagonal in the arm's modes, not in the task coordinates, so that a
            coordinate with a light apparent mass is not over-damped for the control
            period (docs/rates.md).
        joint_damping_compensation: c_j in [0, 1], one per joint (or one for all), the
            share of the arm model's own viscous joint damping B_j (its file's
            ``damping``) that the ATJCM gives back, τ gets + c_j B_j q̇_j: the joint
            damper is then K_v − c B_j on the controller's side, the arm's net one
            K_v + (1 − c) B_j. Not in the paper. An arm whose file carries heavy damping
            (the xArm7's 2-10 N·m·s/rad) otherwise lags its moving reference by
            J⁻ᵀ B_j q̇ / K_t, and the pad touches down that far off and stays there,
            held by friction (docs/rates.md). Empty (the default): with
            ``controller.gains: derived`` in a simulation, the gain rule's (step 4b:
            as much as the sampled loop takes); none with explicit gains and against a
            real arm (scripts/run_controller.py), whose friction the file does not
            know. The run writes what it used to gains.yaml. The paper's scenarios set
            0, the paper's eq. (12).
    """

    potential: str = "paper"
    K_p: typing.List[float] = dc.field(default_factory=list)
    sigma: typing.List[float] = dc.field(default_factory=list)
    K_v: typing.List[float] = dc.field(default_factory=list)
    task_damping: typing.List[float] = dc.field(default_factory=list)
    task_damping_matrix: list[list[float]] = dc.field(default_factory=list)
    joint_damping_compensation: typing.List[float] = dc.field(default_factory=list)

    def validate(self, field: str) -> None:
        """Checks every field (called once, when the scenario loads); that each gain has
        one entry per augmented task coordinate is checked against the arm's model
        (tjhic_drake.run.checks)."""
        require_one_of(f"{field}.potential", self.potential, POTENTIALS)
        for name, what in (("K_p", "potential gains"), ("sigma", "potential shapes"),
                           ("K_v", "joint damping gains (N·m·s/rad)")):
            require_vector(f"{field}.{name}", getattr(self, name), positive=True,
                           what=what + " (empty: derived, or the paper's)")
        for i, c in enumerate(self.joint_damping_compensation):
            require_range(f"{field}.joint_damping_compensation[{i}]", c, 0.0, 1.0)
        require_vector(f"{field}.task_damping", self.task_damping, nonnegative=True,
                       what="task damping gains, one per task coordinate (empty: none)")
        if self.task_damping_matrix:
            if self.task_damping:
                raise config_error(f"{field}.task_damping_matrix", "(a matrix)",
                                   f"and {field}.task_damping are both given: give the "
                                   "diagonal or the whole matrix, not both")
            rows = self.task_damping_matrix
            n = len(rows)
            for i, row in enumerate(rows):
                require_vector(f"{field}.task_damping_matrix[{i}]", row, n,
                               what=f"numbers (an {n} x {n} matrix: {n} rows of {n})")
            D = np.asarray(rows, dtype=float)
            if not np.allclose(D, D.T, rtol=1e-6, atol=1e-9 * np.abs(D).max()):
                raise config_error(f"{field}.task_damping_matrix", "(a matrix)",
                                   "must be symmetric (D = Dᵀ): a damper that is not "
                                   "symmetric feeds energy into the arm")
            if np.linalg.eigvalsh(0.5 * (D + D.T)).min() < -1e-9 * np.abs(D).max():
                raise config_error(f"{field}.task_damping_matrix", "(a matrix)",
                                   "must be positive semi-definite (no eigenvalue < 0): "
                                   "a negative damper feeds energy into the arm")

    def damping_matrix(self) -> "np.ndarray | None":
        """D, n x n (from task_damping_matrix, or diag(task_damping)); None if neither
        is given."""
        if self.task_damping_matrix:
            return np.asarray(self.task_damping_matrix, dtype=float)
        if self.task_damping:
            return np.diag(np.asarray(self.task_damping, dtype=float))
        return None

    @property
    def complete(self) -> bool:
        """Whether K_p, σ and K_v are all given (what the ATJCM needs)."""
        return bool(self.K_p and self.sigma and self.K_v)

    def with_paper_gains(self) -> "AtjcmConfig":
        """A copy with the paper's experimental gains (PAPER_GAINS) in every empty K_p,
        σ, K_v (``controller.gains: explicit``)."""
        return dc.replace(self, **{name: list(getattr(self, name) or PAPER_GAINS[name])
                                   for name in PAPER_GAINS})

    def make_potential(self) -> PotentialFunction:
        """The configured potential."""
        if self.potential == "paper":
            return PaperPotential(self.K_p, self.sigma)
        return QuadraticPotential(0.5 * np.asarray(self.K_p) * np.asarray(self.sigma))


#: The paper's experimental gains (§III.2, for REDIESTRO's 7 joints): order x y z, three
#: orientation, the posture task; K_v per joint.
PAPER_GAINS = {
    "K_p": [650.0, 650.0, 650.0, 450.0, 450.0, 450.0, 50.0],
    "sigma": [8.0, 8.0, 8.0, 15.0, 22.0, 22.0, 22.0],
    "K_v": [35.0, 35.0, 35.0, 25.0, 20.0, 15.0, 5.0],
}

#: The potentials AtjcmConfig.potential may name: eq. (13) or its quadratic counterpart.
POTENTIALS = ("paper", "quadratic")


class AugmentedTransposeJacobianController(PythonLeafSystem):
    """ATJCM: the transpose-Jacobian inner loop with an artificial potential (eq. 12)

        τ = Jᵀ(q) ∇U(ỹ) − K_v q̇ + g(q),     ỹ = Y_d − Y                  (eq. 12)

    (with an optional task damping D, not in the paper, τ = Jᵀ (∇U(ỹ) + D (Ẏ_r − J q̇))
    − K_v q̇ + g(q), Ẏ_r = [Ẋ_r; 0]: still no inverse of J; AtjcmConfig.task_damping;
    and with a compensation c of the model's own joint damping B_j, also not in the
    paper, K_v becomes K_v − c B_j: AtjcmConfig.joint_damping_compensation)

    with the augmented task Y = [X; Z] (eq. 9), its reference Y_d = [X_r; Z_d] (eq. 10),
    J = [J_e; J_c] the augmented Jacobian (eq. 11), and ỹ built as

        ỹ[0:3] = p_r − p                       position error (eq. 6), m
        ỹ[3:6] = e_o(R_r, R) = sin θ · k       equivalent angle-axis error (§II.1.3), rad
        ỹ[6:]  = Z_d − Z                        additional-task error

    ∇U is the gradient of a pluggable potential (default: the paper's eq. 13, giving eq. 14,
    ∇U = K_p tanh(σ ỹ / 2)). Jᵀ maps the task-space "spring forces" ∇U to joint torques
    without inverting J (feature (a)); −K_v q̇ damps in joint space.

    g(q) is gravity compensation from ``controller_plant``, the controller's own model of
    the arm: it may differ from the simulated plant (scaled masses, say) — the paper's
    feature (b), exact dynamics are not needed. With Drake's sign convention
    (M v̇ + C v = τ_g + τ) the compensation is g(q) = −τ_g(q). Built on the same model as
    the FKM (``gravity_from_kinematics``, as make_tjhic_controller builds them) it takes
    τ_g from the FKM's Kinematics, which computes it with the kinematics; otherwise it
    computes τ_g on its own model Context, posed at q, a cache entry of its Context.

    Closed-loop behaviour: at rest and with exact g, τ_ext = −Jᵀ ∇U, so a wrench F on the
    end-effector is balanced by ∇U(ỹ) = −[F; 0]: the arm behaves as a (saturating) spring
    of stiffness K_p σ / 2 about Y_d, with no steady-state coupling between task
    coordinates because J is square.

    Timing: a sampled-data controller with a zero-order hold. At each tick it samples the
    arm's state (through the FKM), computes τ and holds it until the next tick. Drake's
    discrete MultibodyPlant takes its step before the controllers update at the same
    instant, so the τ computed from q(t_k) is exactly what the plant applies over
    [t_k, t_k + T): no computational latency (tjhic_controller.py has the whole timeline).
    At initialization τ(0) is computed with X_r = X(0) (paper eq. 5b), so the first step
    already holds the arm.

    The output is the raw command; the diagram saturates it at the effort limits with
    Drake's Saturation (both are logged). A non-finite command (from a NaN anywhere
    upstream) is never output: the ATJCM ends the simulation instead, with the reason.

    Ports::

        X_r (12), Xdot_r (6, read only with task damping), z_d (r),
        kinematics (FKM: q, q̇, X, Z, J) ──▶ ATJCM ──▶ tau (n),
                                                                         y_err (n),
                                                                         X_r_used (12)

    tau, y_err and X_r_used are held together: the torque, the task error and the
    reference it was computed from, at the same tick (what a log should pair).
    """

    def __init__(self, controller_plant: MultibodyPlant, config: AtjcmConfig,
                 control_period: float = 0.001,
                 potential: typing.Optional[PotentialFunction] = None,
                 controller_context=None, gravity_from_kinematics: bool = False):
        """
        Args:
            controller_plant: the controller's model of the arm (finalized; only g(q) is
                used).
            controller_context: a Context of ``controller_plant`` holding the model's mass
                parameters (arm_model.make_arm_model); default: the
                plant's default Context.
            config: gains; ``config.K_p``/``sigma`` are ignored when ``potential`` is
                given.
            control_period: T, s.
            potential: a custom potential (object with value(ỹ) and gradient(ỹ)).
            gravity_from_kinematics: the FKM that feeds ``kinematics`` is built on the
                same plant and model Context: use its τ_g (class docstring).
        """
        super().__init__()
        n = require_arm_plant(controller_plant)
        r = n - TASK_DIM
        assert control_period > 0
        K_v = np.asarray(config.K_v, dtype=float)
        assert K_v.shape == (n,)
        share = np.asarray(config.joint_damping_compensation or [0.0], dtype=float)
        if share.any():                                          # τ += c B_j q̇
            K_v = K_v - share * model_joint_damping(controller_plant)
        self._potential = potential if potential is not None else config.make_potential()
        self._plant = controller_plant
        self._gravity_from_kinematics = gravity_from_kinematics
        model = (controller_context.Clone() if controller_context is not None
                 else controller_plant.CreateDefaultContext())
        self._K_v = K_v
        self._D = config.damping_matrix()
        assert self._D is None or self._D.shape == (n, n)
        self._no_damping = np.zeros(0)
        self._no_damping_matrix = np.zeros((0, 0))
        self._n = n
        self.control_period = control_period

        self._X_r = self.DeclareVectorInputPort("X_r", POSE_DIM)
        self._z_d = self.DeclareVectorInputPort("z_d", r)
        self._Xdot_r = self.DeclareVectorInputPort("Xdot_r", TASK_DIM)  # read with D only
        self._kinematics = self.DeclareAbstractInputPort(
            "kinematics", AbstractValue.Make(Kinematics(n, r)))
        # τ_g(q) on the ATJCM's own model Context, posed at the kinematics' q: a cache
        # entry, so that two Contexts of one diagram never share a posed model.
        self._gravity = self.DeclareCacheEntry(
            "τ_g(q) of the controller's model", ValueProducer(
                allocate=lambda: AbstractValue.Make(_PosedGravity(model.Clone(), n)),
                calc=self._calc_gravity), {self._kinematics.ticket()})
        tau_state = self.DeclareDiscreteState(n)
        y_err_state = self.DeclareDiscreteState(n)
        X_r_state = self.DeclareDiscreteState(POSE_DIM)
        self.DeclareStateOutputPort("tau", tau_state)
        self.DeclareStateOutputPort("y_err", y_err_state)
        self.DeclareStateOutputPort("X_r_used", X_r_state)
        self.DeclarePeriodicDiscreteUpdateEvent(control_period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)

    @property
    def potential(self) -> PotentialFunction:
        return self._potential

    def task_error(self, X_r: np.ndarray, z_d: np.ndarray, X: np.ndarray,
                   z: np.ndarray) -> np.ndarray:
        """ỹ = Y_d − Y (eqs. 9-10): [p_r − p (eq. 6); e_o(R_r, R) (§II.1.3); z_d − z]
        (kernels.task_error)."""
        y_err = np.empty(self._n)
        kernels.task_error(X_r, z_d, X, z, y_err)
        return y_err

    def torque(self, y_err: np.ndarray, J_aug: np.ndarray, v: np.ndarray,
               tau_g: np.ndarray, Ydot_r: "np.ndarray | None" = None) -> np.ndarray:
        """τ = Jᵀ ∇U(ỹ) − K_v q̇ − τ_g (eq. 12, g(q) = −τ_g), unsaturated; with Ydot_r
        (Ẏ_r) and the task damping D, Jᵀ D (Ẏ_r − J q̇) on top
        (kernels.transpose_jacobian_torque)."""
        return self._torque(y_err, J_aug, v, tau_g, Ydot_r)[0]

    def _calc_gravity(self, context, value) -> None:
        posed = value.get_mutable_value()
        self._plant.SetPositions(posed.context, self._kinematics.Eval(context).q)
        posed.tau_g[:] = self._plant.CalcGravityGeneralizedForces(posed.context)

    def gravity(self, context, kin: "Kinematics | None" = None) -> np.ndarray:
        """τ_g(q) for the kinematics ``kin`` (default: what ``context`` holds): the
        FKM's, or computed here (class docstring)."""
        kin = kin if kin is not None else self._kinematics.Eval(context)
        if self._gravity_from_kinematics and kin.has_gravity:
            return kin.tau_g
        return self._gravity.Eval(context).tau_g

    def _torque(self, y_err, J_aug, v, tau_g, Ydot_r) -> tuple:
        """(τ, whether every entry is finite)."""
        tau = np.empty(self._n)
        damped = Ydot_r is not None and self._D is not None
        finite = kernels.transpose_jacobian_torque(
            J_aug, self._potential.gradient(y_err), v, self._K_v, tau_g,
            Ydot_r if damped else self._no_damping,
            self._D if damped else self._no_damping_matrix, tau)
        return tau, finite

    def _compute(self, context, discrete_state, X_r: "np.ndarray | None",
                 Xdot_r: "np.ndarray | None") -> EventStatus:
        kin = self._kinematics.Eval(context)
        if X_r is None:
            X_r = kin.X
        y_err = self.task_error(X_r, self._z_d.Eval(context), kin.X, kin.z)
        Ydot_r = None
        if self._D is not None:
            Ydot_r = np.zeros(self._n)
            Ydot_r[:TASK_DIM] = kin.Xdot if Xdot_r is None else Xdot_r
        tau, finite = self._torque(y_err, kin.J_aug, kin.v, self.gravity(context, kin),
                                   Ydot_r)
        if not finite:
            # Never command a non-finite torque: stop the run, saying where it came from.
            return EventStatus.ReachedTermination(self, (
                f"ATJCM: non-finite torque command at t = {context.get_time():.3f} s "
                f"(y_err = {np.round(y_err, 6).tolist()}, q = {np.round(kin.q, 4).tolist()})"))
        discrete_state.set_value(0, tau)
        discrete_state.set_value(1, y_err)
        discrete_state.set_value(2, X_r)
        return EventStatus.Succeeded()

    def _update(self, context, discrete_state) -> EventStatus:
        return self._compute(context, discrete_state, self._X_r.Eval(context),
                             self._Xdot_r.Eval(context) if self._D is not None else None)

    def _initialize(self, context, discrete_state) -> EventStatus:
        # X_r(0) = X(0), Ẋ_r(0) = Ẋ(0) (eq. 5b).
        return self._compute(context, discrete_state, None, None)


class _PosedGravity:
    """The ATJCM's cache entry: its model Context (posed at q) and τ_g(q) there (a
    cloned Context of the diagram deep-copies both, Context and array alike)."""

    def __init__(self, context, n: int):
        self.context = context
        self.tau_g = np.zeros(n)
