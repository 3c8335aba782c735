"""What the three baseline laws share: a sampled controller that reads the FKM's
kinematics, the CTGM's plan and the measured wrench, and holds its torque for a period.

Notation (paper order, task vectors [x y z α β γ] in W):

    e = [p_d − p; e_o(R_d, R)]     the pose error (eq. 6 and §II.1.3's e_o, as TJ-HIC's)
    ė = Ẋ_d − Ẋ                    its rate, Ẋ = J_e q̇
    Ω = R₆ diag(S) R₆ᵀ              the selection in W (S in the task frame C,
                                    R₆ = diag(R_WC, R_WC)); Ω̄ = I − Ω the force axes
    M(q), c(q, q̇) = C(q, q̇) q̇, g(q) the controller's model's mass matrix, Coriolis and
                                    gravity terms (g: the torque that holds the arm)
    Λ = (J_e M⁻¹ J_eᵀ)⁻¹           the task inertia; J̄ = M⁻¹ J_eᵀ Λ
    N = I − J_eᵀ J̄ᵀ                the dynamically consistent null-space projector
    J̇_e q̇                          the bias acceleration of E (Drake's
                                    CalcBiasSpatialAcceleration)

A per-axis gain given in C (a 6-vector k) acts in W as R₆ diag(k) R₆ᵀ.

Timeline: like the ATJCM, a periodic discrete update at the control period computes τ
from the state it sees and holds it (the ``tau`` state port), so the torque over
[t, t + T) is a function of the state at t. An initialization event computes the
first torque, and the gains that the tuning rule derives from the start posture
(tjhic_drake/baselines/baseline_config.py), which are kept in the discrete state.

Ports::

    kinematics (FKM), F_e (6), X_d (12), Xdot_d (6), Xddot_d (6), F_d (6), S (6),
    z_d (r) ──▶ law ──▶ tau (n)
"""

import dataclasses as dc

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RotationMatrix
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import EventStatus, ValueProducer

from tjhic_drake.controller.arm_model import ArmModel
from tjhic_drake.controller.fkm import Kinematics
from tjhic_drake.leaf_system import PythonLeafSystem
from tjhic_drake.task_space import POSE_DIM, TASK_DIM, orientation_error

#: N, the force along a force axis above which a force integral runs (OSC,
#: Raibert-Craig): in free space it would wind up and speed the approach.
CONTACT_FORCE = 0.5


@dc.dataclass
class Plan:
    """The CTGM's plan and the measured wrench at one tick (all in W but S)."""

    X_d: np.ndarray
    Xdot_d: np.ndarray
    Xddot_d: np.ndarray
    F_d: np.ndarray
    S: np.ndarray
    z_d: np.ndarray
    F_e: np.ndarray


@dc.dataclass
class ArmState:
    """The arm's kinematics and the controller model's dynamics at one tick."""

    q: np.ndarray
    v: np.ndarray
    X: np.ndarray
    Xdot: np.ndarray
    J: np.ndarray            # J_e, 6 x n, paper order
    J_c: np.ndarray          # r x n
    z: np.ndarray
    M: np.ndarray
    c: np.ndarray            # C(q, q̇) q̇
    g: np.ndarray            # the torque that holds the arm against gravity
    Jdot_v: np.ndarray       # J̇_e q̇, paper order


class TaskSpaceController(PythonLeafSystem):
    """The base of the baseline laws (module docstring). A subclass gives
    ``law(state, plan, gains, states) -> (τ, states)`` and, if it has gains derived at
    the start or states of its own (integrators), ``gain_sizes`` and
    ``initialize_gains``, ``extra_state_sizes`` and ``initialize_extra_states``; a size
    may be a function of (n, r)."""

    #: sizes of the gain vectors the subclass derives at the start, by name
    gain_sizes: dict = {}
    #: sizes of the subclass's own discrete states (integrators, ...), by name
    extra_state_sizes: dict = {}

    def __init__(self, arm: ArmModel, num_tasks: int, control_period: float,
                 R_WC: RotationMatrix = RotationMatrix()):
        super().__init__()
        n, r = arm.num_joints, num_tasks
        self._arm, self._n, self._r, self._T = arm, n, r, control_period
        self._R6 = np.kron(np.eye(2), R_WC.matrix())
        self._kinematics = self.DeclareAbstractInputPort(
            "kinematics", AbstractValue.Make(Kinematics(n, r)))
        # The controller's model posed at the kinematics' (q, q̇), where the law
        # evaluates the dynamics: a cache entry of this system's Context, so that two
        # Contexts of one diagram never share it.
        model = arm.context.Clone()
        self._posed_model = self.DeclareCacheEntry(
            "the controller's model of the arm, posed at (q, q̇)", ValueProducer(
                allocate=lambda: AbstractValue.Make(model.Clone()),
                calc=self._pose_model), {self._kinematics.ticket()})
        self._inputs = {name: self.DeclareVectorInputPort(name, size) for name, size in (
            ("F_e", TASK_DIM), ("X_d", POSE_DIM), ("Xdot_d", TASK_DIM), ("Xddot_d", TASK_DIM),
            ("F_d", TASK_DIM), ("S", TASK_DIM), ("z_d", r))}
        self._tau = self.DeclareDiscreteState(n)
        self.DeclareStateOutputPort("tau", self._tau)
        sizes = {**{f"gain:{k}": v for k, v in self.gain_sizes.items()},
                 **self.extra_state_sizes}
        self._states = {name: self.DeclareDiscreteState(size(n, r) if callable(size)
                                                        else size)
                        for name, size in sizes.items()}
        self.DeclarePeriodicDiscreteUpdateEvent(control_period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)

    # --- what a subclass uses ---------------------------------------------------------

    def _pose_model(self, context, value) -> None:
        kin = self._kinematics.Eval(context)
        self._arm.plant.SetPositionsAndVelocities(value.get_mutable_value(),
                                                  np.concatenate((kin.q, kin.v)))

    def arm_state(self, context) -> ArmState:
        """The FKM's kinematics (views of its cached value: read, never modified) and
        the dynamics of the controller's model, posed at (q, q̇) in this system's
        cache."""
        kin = self._kinematics.Eval(context)
        plant, ctx = self._arm.plant, self._posed_model.Eval(context)
        world = plant.world_frame()
        bias = plant.CalcBiasSpatialAcceleration(ctx, JacobianWrtVariable.kV,
                                                 self._arm.end_effector_frame,
                                                 np.zeros(3), world, world)
        return ArmState(
            q=kin.q, v=kin.v, X=kin.X, Xdot=kin.Xdot, J=kin.J_aug[:TASK_DIM],
            J_c=kin.J_aug[TASK_DIM:], z=kin.z, M=plant.CalcMassMatrix(ctx),
            c=plant.CalcBiasTerm(ctx),
            g=-plant.CalcGravityGeneralizedForces(ctx),
            Jdot_v=np.concatenate((bias.translational(), bias.rotational())))

    def plan(self, context) -> Plan:
        return Plan(**{name: port.Eval(context) for name, port in self._inputs.items()})

    def in_world(self, per_axis: np.ndarray) -> np.ndarray:
        """R₆ diag(k) R₆ᵀ for per-axis gains (or a 0/1 selection) k given in C."""
        return self._R6 @ np.diag(per_axis) @ self._R6.T

    @staticmethod
    def pose_error(X_d: np.ndarray, X: np.ndarray) -> np.ndarray:
        return np.concatenate((X_d[:3] - X[:3], orientation_error(X_d, X)))

    @staticmethod
    def task_inertia(s: ArmState) -> np.ndarray:
        return np.linalg.inv(s.J @ np.linalg.solve(s.M, s.J.T))

    @staticmethod
    def null_space_projector(s: ArmState, Lambda: np.ndarray) -> np.ndarray:
        """N = I − J_eᵀ J̄ᵀ, J̄ = M⁻¹ J_eᵀ Λ (torques in the dynamically consistent null
        space of J_e: they produce no task acceleration)."""
        J_bar = np.linalg.solve(s.M, s.J.T) @ Lambda
        return np.eye(len(s.q)) - s.J.T @ J_bar.T

    # --- what a subclass gives --------------------------------------------------------

    def law(self, s: ArmState, plan: Plan, gains: dict, states: dict) -> tuple:
        """(τ, the subclass's states after this tick, by name)."""
        raise NotImplementedError

    def initialize_gains(self, s: ArmState, plan: Plan) -> dict:
        """The gains derived at the start posture, by name (gain_sizes)."""
        return {}

    def initialize_extra_states(self, s: ArmState, plan: Plan) -> dict:
        """The subclass's states at the start, by name (extra_state_sizes)."""
        return {}

    # --- events -----------------------------------------------------------------------

    def _compute(self, context, discrete_state, gains: dict, states: dict,
                 s: "ArmState | None" = None, plan: "Plan | None" = None) -> EventStatus:
        if s is None:
            s, plan = self.arm_state(context), self.plan(context)
        tau, states = self.law(s, plan, gains, states)
        if not np.all(np.isfinite(tau)):
            return EventStatus.ReachedTermination(self, (
                f"{self.get_name()}: non-finite torque command at t = "
                f"{context.get_time():.3f} s (q = {np.round(s.q, 4).tolist()})"))
        discrete_state.set_value(self._tau, tau)
        for name, value in states.items():
            discrete_state.set_value(self._states[name], value)
        return EventStatus.Succeeded()

    def _update(self, context, discrete_state) -> EventStatus:
        gains = {name: context.get_discrete_state(self._states[f"gain:{name}"]).get_value()
                 for name in self.gain_sizes}
        states = {name: context.get_discrete_state(self._states[name]).get_value()
                  for name in self.extra_state_sizes}
        return self._compute(context, discrete_state, gains, states)

    def _initialize(self, context, discrete_state) -> EventStatus:
        s, plan = self.arm_state(context), self.plan(context)
        gains = self.initialize_gains(s, plan)
        for name, value in gains.items():
            discrete_state.set_value(self._states[f"gain:{name}"], value)
        return self._compute(context, discrete_state, gains,
                             self.initialize_extra_states(s, plan), s, plan)
