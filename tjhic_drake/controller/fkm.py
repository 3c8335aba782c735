"""FKM, the Forward Kinematics Module (paper §II.1.3, eqs. 7, 8, 11).

Frames: W world, E the end-effector (tool centre point) frame.
"""

import typing

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame, JacobianWrtVariable
from pydrake.systems.framework import ValueProducer

from tjhic_drake import kernels
from tjhic_drake.controller.additional_tasks import AdditionalTask
from tjhic_drake.controller.serial_chain import serial_chain
from tjhic_drake.leaf_system import PythonLeafSystem
from tjhic_drake.models import find_frame
from tjhic_drake.task_space import POSE_DIM, TASK_DIM


class Kinematics:
    """The FKM's results for one joint state: the value of its ``kinematics`` port.

    Attributes (numpy arrays; read them, do not modify them):
        q, v: the joint positions and velocities they were computed for.
        X: pose of E in W as [p_WE; n; s; a] (eq. 7).
        Xdot: [v_WE; ω_WE].
        J_aug: the augmented Jacobian [J_e; J_c] (n x n, eq. 11).
        z: the additional tasks' values Z = g(q) (eq. 8).
        tau_g: Drake's gravity generalized forces τ_g(q) of the FKM's model of the arm
            (the ATJCM's g(q) = −τ_g), when ``has_gravity``: the FKM computes them
            with the kinematics, on either path (the compiled serial chain's, or
            Drake's on its posed model Context). A module built on the same model (the
            ATJCM in make_tjhic_controller) may use them instead of computing its own.

    Values only: no Context travels through the port (each module that evaluates the
    model keeps its own posed Context in a cache entry of its own Context).
    """

    def __init__(self, n: int, r: int):
        self.has_gravity = False
        self.tau_g = np.zeros(n)
        self.q = np.zeros(n)
        self.v = np.zeros(n)
        self.X = np.zeros(POSE_DIM)
        self.Xdot = np.zeros(TASK_DIM)
        self.J_aug = np.zeros((n, n))
        self.z = np.zeros(r)



def resolve_frame(plant: MultibodyPlant, frame: "Frame | str") -> Frame:
    """A Frame of ``plant`` given as a Frame or a scoped name "model::frame"."""
    if not isinstance(frame, str):
        return frame
    return find_frame(plant, frame, "end-effector frame")


def require_arm_plant(plant: MultibodyPlant, num_tasks: "int | None" = None) -> int:
    """The invariants the paper's modules rely on (checked for users' scenarios by
    tjhic_drake.run.checks): a finalized plant, no floating base, n ≥ 6 joints and, when
    ``num_tasks`` is given, r = n − 6 additional tasks so that J is square. Returns n."""
    if not (isinstance(plant, MultibodyPlant) and plant.is_finalized()):
        raise ValueError("expected a finalized MultibodyPlant of the arm")
    n = plant.num_velocities()
    if plant.num_positions() != n or n < TASK_DIM:
        raise ValueError(f"the arm model must have n >= 6 joints and no floating base; it "
                         f"has {plant.num_positions()} positions, {n} velocities")
    if num_tasks is not None and TASK_DIM + num_tasks != n:
        raise ValueError(f"{num_tasks} additional task(s) for a {n}-joint arm: the "
                         f"augmented Jacobian needs n − 6 = {n - TASK_DIM} (eq. 11)")
    return n


class ForwardKinematicsModule(PythonLeafSystem):
    """FKM: end-effector pose, velocity, Jacobians and the additional tasks (§II.1.3).

    Given the joint state x = [q; q̇] of an n-joint arm, computes

        X = f(q)                         (eq. 7)   pose of E in W
        Ẋ = J_e(q) q̇                                [v_WE; ω_WE]
        J_e = ∂X/∂q  (6 x n)                       rows [J_v_WE; J_ω_WE] (paper order)
        Z = g(q),  J_c = ∂g/∂q  (r x n)   (eq. 8)   the additional tasks, r = n − 6
        J = [J_e; J_c]  (n x n)            (eq. 11) the augmented Jacobian
        σ_min(J), σ_min(J_e)                        their smallest singular values

    σ_min is in mixed units (its rows are m/rad and rad/rad); it is a monitor, not a
    control input: configuration control assumes J has full rank, and σ_min → 0 says that
    assumption is failing. σ_min(J_e) → 0 is a singularity of the end-effector's
    Jacobian itself, which stresses the classical schemes' J⁺, Λ and J⁻ᵀ too (the
    augmented J is then singular as well). Each is only computed when someone evaluates
    its port.

    The kinematics come from ``plant`` (the controller's model of the arm, which may be a
    different MultibodyPlant from the simulated one) at the frame ``end_effector_frame``.
    Works for any finalized plant with n actuated joints and no floating base. For a
    serial chain (tjhic_drake.controller.serial_chain) whose additional tasks need q
    alone, X, J_e, Ẋ and the gravity τ_g(q) that the ATJCM needs are one compiled loop
    over the joints (``compiled``, the default; the same numbers as Drake's to 1e-15,
    and 1e-13 N·m for τ_g); otherwise Drake's calls on a posed model Context.

    Ports (poses as 12-vectors [p; n; s; a], see tjhic_drake.task_space)::

        state (2n) ──▶ FKM ──▶ kinematics (abstract: Kinematics: q, v, X, Xdot, J_aug, z),
                               and as vectors X (12), Xdot (6), z (r), sigma_min (1),
                               sigma_min_e (1)

    Everything is computed once per new state into ``kinematics``, which the ATJCM reads
    (one value instead of five ports per control tick); the vector ports are views of it
    for the CTGM and HICM (which read the start pose), loggers and monitors.
    """

    def __init__(self, plant: MultibodyPlant, end_effector_frame: "Frame | str",
                 additional_tasks: typing.Sequence[AdditionalTask],
                 plant_context=None, compiled: bool = True, gravity: bool = True):
        """``plant_context``: a Context of ``plant`` holding the controller's model
        parameters (arm_model.make_arm_model; cloned here); default: the plant's
        default Context. ``compiled``: use the compiled serial chain where the arm is
        one (class docstring); False always takes Drake's calls on the posed model
        Context (the baselines: their laws evaluate the dynamics with Drake, and their
        kinematics then come from the same calls). ``gravity``: compute τ_g on Drake's
        path too (False where nothing reads it: the baselines evaluate their own);
        the compiled chain computes it with the kinematics at no extra cost."""
        super().__init__()
        n = require_arm_plant(plant, len(additional_tasks))
        evaluators = [task.make_evaluator(plant) for task in additional_tasks]
        r = len(evaluators)
        self._plant = plant
        self._frame = resolve_frame(plant, end_effector_frame)
        self._world = plant.world_frame()
        # The model's parameters (its masses): the template of the posed model Context
        # each Context of this system keeps in its cache (below), and what the compiled
        # chain reads its constants from, once.
        model = (plant_context.Clone() if plant_context is not None
                 else plant.CreateDefaultContext())
        self._evaluators = evaluators
        self._gravity = gravity
        self._n, self._r = n, r
        self._origin = np.zeros(3)
        self._chain, self.why_not_compiled = None, "compiled is False"
        if compiled:
            if any(e.needs_context for e in evaluators):
                self.why_not_compiled = "an additional task reads the posed model Context"
            else:
                self._chain, self.why_not_compiled = serial_chain(
                    plant, model, self._frame)

        self._state = self.DeclareVectorInputPort("state", 2 * n)
        # Drake's path: the model Context posed at the state, a cache entry of this
        # system's Context (as Drake's JointStiffnessController keeps its plant's), so
        # that two Contexts of one diagram never share it.
        self._posed_model = None if self._chain is not None else self.DeclareCacheEntry(
            "the controller's model of the arm, posed at the state", ValueProducer(
                allocate=lambda: AbstractValue.Make(model.Clone()),
                calc=self._pose_model), {self._state.ticket()})
        self._kinematics = self.DeclareAbstractOutputPort(
            "kinematics", lambda: AbstractValue.Make(Kinematics(n, r)),
            self._calc_kinematics, {self._state.ticket()})
        deps = {self._state.ticket()}  # (via kinematics, which depends on the state only)
        self.DeclareVectorOutputPort("X", POSE_DIM, self._calc_X, deps)
        self.DeclareVectorOutputPort("Xdot", TASK_DIM, self._calc_Xdot, deps)
        self.DeclareVectorOutputPort("z", r, self._calc_z, deps)
        self.DeclareVectorOutputPort("sigma_min", 1, self._calc_sigma_min, deps)
        self.DeclareVectorOutputPort("sigma_min_e", 1, self._calc_sigma_min_e, deps)

    @property
    def num_joints(self) -> int:
        return self._n

    @property
    def end_effector_frame(self) -> Frame:
        return self._frame

    def _calc_kinematics(self, context, abstract_value) -> None:
        kin = abstract_value.get_mutable_value()
        x = self._state.Eval(context)
        n = self._n
        kin.q[:] = q = x[:n]
        kin.v[:] = v = x[n:]
        if self._chain is not None:                                   # eqs. (7), (8)
            kin.has_gravity = True
            self._chain.compute(q, v, kin.X, kin.J_aug, kin.Xdot, kin.tau_g)
            for i, evaluator in enumerate(self._evaluators):
                kin.z[i], kin.J_aug[TASK_DIM + i] = evaluator.calc(None, None, q)
            return
        plant, ctx = self._plant, self._posed_model.Eval(context)
        M = self._frame.CalcPoseInWorld(ctx).GetAsMatrix34()          # eq. (7)
        J_V_WE = plant.CalcJacobianSpatialVelocity(
            ctx, JacobianWrtVariable.kV, self._frame, self._origin, self._world,
            self._world)                                              # (6, n) [ω; v]
        # X = [p; n; s; a], J_e = [J_v_WE; J_ω_WE], Ẋ = J_e q̇ (kernels).
        kernels.end_effector_kinematics(M, J_V_WE, v, kin.X, kin.J_aug, kin.Xdot)
        for i, evaluator in enumerate(self._evaluators):              # eq. (8)
            kin.z[i], kin.J_aug[TASK_DIM + i] = evaluator.calc(plant, ctx, q)
        kin.has_gravity = self._gravity
        if self._gravity:
            kin.tau_g[:] = plant.CalcGravityGeneralizedForces(ctx)

    def _pose_model(self, context, value) -> None:
        self._plant.SetPositionsAndVelocities(value.get_mutable_value(),
                                              self._state.Eval(context))

    def _kin(self, context) -> Kinematics:
        return self._kinematics.Eval(context)

    def _calc_X(self, context, output) -> None:
        output.SetFromVector(self._kin(context).X)

    def _calc_Xdot(self, context, output) -> None:
        output.SetFromVector(self._kin(context).Xdot)

    def _calc_z(self, context, output) -> None:
        output.SetFromVector(self._kin(context).z)

    def _calc_sigma_min(self, context, output) -> None:
        singular_values = np.linalg.svd(self._kin(context).J_aug, compute_uv=False)
        output.SetAtIndex(0, singular_values[-1])

    def _calc_sigma_min_e(self, context, output) -> None:
        singular_values = np.linalg.svd(self._kin(context).J_aug[:TASK_DIM],
                                        compute_uv=False)
        output.SetAtIndex(0, singular_values[-1])
