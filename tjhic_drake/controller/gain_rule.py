"""The gain rule: the ATJCM's gains (K_p, σ, the task damping D and K_v) for an arm, a
control period T and a transport delay, from target task stiffnesses (docs/rates.md).

Near ỹ = 0 the ATJCM (eq. 12 with the task damping D) is a spring of stiffness
K_t = K_p σ / 2 per augmented task coordinate, a damper D on the rate of the task error
and a joint damper K_v. On the arm at a posture q, with the augmented Jacobian J and the
mass matrix M(q), the task coordinates move as

    Λ(q) Ÿ = −K_t ỹ + D (Ẏ_r − Ẏ) − J^{-T} K_v J^{-1} Ẏ,     Λ = (J M⁻¹ Jᵀ)⁻¹,

whose modes are those of the pencil (K_t, Λ(q)): Λ is full, and a task coordinate can be
much lighter than Λ_ii says (REDIESTRO's wrist roll: (Λ⁻¹)_αα = 15.5 against
1 / Λ_αα = 1.4). But the controller is sampled: its torque is computed from the state
at t_k, held over T and applied ``delay`` later, on a plant that steps at h. So:

1. **The fastest mode the sampled loop can damp, ω_max.** One mode of unit mass,
   stiffness ω² and damping 2 ζ ω, in that loop (sampled_loop.scalar_damping_ratio):
   for each ω T, the ζ that maximizes its least sampled damping ratio over apparent
   masses within a factor μ (``mass_uncertainty``, default 2: the posture changes
   along a task, the model's masses) of the nominal; ω_max T is the largest ω T at
   which that ratio still reaches ζ_min (``damping_ratio``, default 0.3), ζ_hi the ζ it
   takes there. It depends on T only through h / T and delay / T: ω_max T = 0.68 with no
   delay, 0.23 with a delay of one period, 0.09 with two.
2. **The stiffness, capped by the sampled dynamics, with the full Λ.** K_t is the
   diagonal stiffness no larger than the targets, axis by axis, with the largest
   weighted geometric mean, whose every mode at every design posture is at most ω_max:

       max Π_i K_t,i^w_i   subject to   K_t,i ≤ K_target,i,   diag(K_t) ≼ ω_max² Λ(q_j) ∀ j,

   a convex program (the constraints are linear matrix inequalities), solved with
   Drake's MathematicalProgram. The weights w (``stiffness_priority``) favour the
   position 4 to 1: on REDIESTRO at 8 ms with a one-period delay equal weights left the
   main task's x, y error at 2.9 mm, 4 to 1 at 2.0 mm (the orientation gets softer). The postures q_j are the start and the pad's postures
   on the surface along the task (tjhic_drake.run.gains), so the cap holds wherever the
   task takes the arm.
3. **Damping that is right at every posture: Rayleigh's,** D = α Λ̲ + β diag(K_t).
   The stiffness-proportional part has the same modes as the spring at *every* posture
   (the pencils (K_t, Λ(q)) and (β K_t, Λ(q)) share their eigenvectors), each at
   ζ = β ω / 2: β = 2 ζ_hi / ω_max puts the fastest at the ratio of step 1, which the
   sampled loop damps best, and slower ones lower. The mass-proportional part adds
   α / (2 ω): α = 2 ω_lo (ζ_lo − β ω_lo / 2) lifts the slowest mode ω_lo to ζ_lo
   (``slow_damping_ratio``, 0.3). It is on the task inertia Λ(q_c) of the first
   posture on the surface; at the other postures it is a damper α Λ(q_c) on a
   different inertia, up to α λ_max(Λ(q_j)⁻¹ Λ(q_c)) per unit mass, so α is capped to
   keep that below half the damper of the fastest mode, ζ_hi ω_max (the xArm7's start
   is light where its posture on the surface is heavy: uncapped, α Λ(q_c) put a
   500 Hz mode there at ζ 0.04).
   3b. Along the surface normal the arm pressed on the surface is a mode that no gain
   can move, its stiffness the surface's in parallel with the spring, interacting with
   the HICM's force loop. Rayleigh's damping along the normal is replaced by the one
   damper d_n that maximizes the least damping ratio of the checked loop (step 6) over
   the ``contact_stiffness`` range (a one-dimensional search, gain_rule._normal_damping):
   at slow rates and long delays that is little, a damper acting that late would feed
   the mode. A damping
   diagonal in the task coordinates instead (the previous rule) put eig(Λ⁻¹ D) T at
   0.86 at 1 ms and 1.71 at 2 ms on REDIESTRO, past the explicit damper's limit of 2.
4. **K_v**, the paper's joint damping, light: 2 ζ_q √(K_q,jj M_jj) with K_q = Jᵀ K_t J
   and ζ_q = 0.02 (``joint_damping_ratio``).
   4b. **The arm's own joint damping** B_j (its file's), which MultibodyPlant applies,
   drags the pad behind a moving reference by J⁻ᵀ B_j q̇ / K_t; at the slower rates,
   where K_t is low, that is millimetres on an arm like the xArm7 (B_j 2-10
   N·m·s/rad). The ATJCM can give it back, τ += c_j B_j q̇ (not in the paper;
   AtjcmConfig.joint_damping_compensation). Given back through a sampled, delayed
   measurement, that is a negative damper acting late, which a light joint cannot
   take: fully compensated, the xArm7's wrist had a 250 Hz mode at ζ 0.044 at 2 ms with
   a delay. So c_j = min(1, 0.1 M_jj / (B_j (T + delay))) (``COMPENSATION_STEP``, M_jj
   the joint's lightest inertia over the design postures), halved twice while the check
   (step 6) refuses it, then none, before any stiffness is lowered; the check always
   sees the net joint damper K_v − c B_j beside the plant's B_j.
5. **σ = 2 K_t / K_p**, with K_p the potential's bound (``force_bound``), kept from the
   targets: the saturating spring keeps its force limit, and only its small-error slope
   follows the rate. (Capping K_p instead would leave the spring too weak to push the
   pad through friction.)
6. **The check.** The sampled loop of sampled_loop.one_period_map, with the HICM's
   impedance, the pad free and on surfaces across the ``contact_stiffness`` range (its
   ends and three per decade between: checked_surfaces; held by stiction), at every
   design posture: its least damping ratio is reported. Below
   ``min_damping_ratio`` the design backs off and steps 2-6 run again: the target
   stiffness along the surface normal halved up to four times (the HICM sets the force
   there; the inner loop only stands in series with the surface: the Panda at 125 Hz
   with no delay, F_d −10 N, had a 9 Hz mode on 1 kN/m at ζ 0.031 with its normal's
   25 kN/m), then ω_max lowered by 0.8 up to five times; if no design passes, the rate
   is refused (tjhic_drake.run.gains).

Gains the scenario gives (controller.atjcm) are kept: the rule derives the rest around
them (K_p and σ both given fix K_t, uncapped), and step 6 checks the whole.

What it trades: stiffness for the rate. At 1 ms with no delay REDIESTRO keeps its
100 kN/m; a delay of one period, or a slower rate, lowers ω_max and the stiffness goes as
(ω_max)²: x, y errors grow as 1 / K_t (docs/rates.md has the numbers).
"""

import dataclasses as dc
import functools
import math
import typing

import numpy as np
from pydrake.solvers import MathematicalProgram, Solve

from tjhic_drake.controller.arm_model import ArmModel, model_joint_damping
from tjhic_drake.controller.atjcm import AtjcmConfig
from tjhic_drake.controller.fkm import ForwardKinematicsModule
from tjhic_drake.controller.hicm import force_damping_factor
from tjhic_drake.controller.sampled_loop import (
    PIN_DAMPING,
    ContactModel,
    LoopGains,
    fastest_dampable_mode,
    one_period_map,
    robust_mode_damping,
    least_mode_shape,
    sampled_modes,
)
from tjhic_drake.errors import TjhicDrakeError, config_error
from tjhic_drake.task_space import TASK_DIM
from tjhic_drake.validation import require_range, require_vector

#: The targets' defaults per kind of task coordinate: (stiffness, force bound K_p):
#: REDIESTRO's 1 kHz design (docs/contact.md), 100 kN/m and 4 kN on the position,
#: 27 kN·m/rad and 900 N·m on the orientation, 20 kN·m/rad and 400 N·m per additional
#: task (σ = 2 K_t / K_p = 50, 60, 100).
DEFAULT_TARGETS = {"translation": (1e5, 4000.0), "rotation": (2.7e4, 900.0),
                   "additional": (2e4, 400.0)}
#: Step 2's default weights per kind of task coordinate (GainRuleConfig.stiffness_priority).
DEFAULT_PRIORITY = {"translation": 4, "rotation": 1, "additional": 1}


@dc.dataclass
class GainRuleConfig:
    """The gain rule's targets and margins (scenario field ``controller.gain_rule``;
    used when ``controller.gains`` is ``derived``). Every list has one entry per
    augmented task coordinate (x y z, three orientation, then the additional tasks);
    empty: the defaults of DEFAULT_TARGETS.

    Attributes:
        stiffness: K_target, N/m, N·m/rad: the small-error stiffness K_p σ / 2 wanted;
            the rule lowers it where the rate cannot damp it (module docstring, step 2).
        force_bound: K_p, N, N·m: the bound of each saturating spring (eq. 13).
        stiffness_priority: whole numbers ≥ 1, how much each coordinate's stiffness
            counts where the cap must trade one against another (step 2's weights);
            default 4 on the position, 1 on the orientation and the additional tasks:
            the task's accuracy is in position and force, and a light wrist would
            otherwise take the position's stiffness down with the orientation's.
        damping_ratio: ζ_min, the least sampled damping ratio every mode of the inner
            loop keeps over the mass uncertainty (step 1).
        slow_damping_ratio: ζ_lo, the damping ratio of the slowest mode (step 3).
        mass_uncertainty: μ ≥ 1, the factor on every apparent mass the damping must
            tolerate (step 1).
        joint_damping_ratio: ζ_q of K_v (step 4).
        contact_stiffness: [lowest, highest] N/m, the surfaces the check covers (step 6);
            empty: a task in free space (no surface in the check, no damper of step 3b,
            and the design postures at the waypoints themselves: tjhic_drake.run.gains).
        min_damping_ratio: the least damping ratio of the checked loop below which the
            gains are refused (step 6).
    """

    stiffness: typing.List[float] = dc.field(default_factory=list)
    force_bound: typing.List[float] = dc.field(default_factory=list)
    stiffness_priority: typing.List[int] = dc.field(default_factory=list)
    damping_ratio: float = 0.3
    slow_damping_ratio: float = 0.3
    mass_uncertainty: float = 2.0
    joint_damping_ratio: float = 0.02
    contact_stiffness: typing.List[float] = dc.field(default_factory=lambda: [1e3, 1e5])
    min_damping_ratio: float = 0.05

    def validate(self, field: str) -> None:
        for name in ("stiffness", "force_bound"):
            require_vector(f"{field}.{name}", getattr(self, name), positive=True,
                           what="numbers, one per task coordinate (empty: the defaults)")
        for i, w in enumerate(self.stiffness_priority):
            if not (isinstance(w, int) and 1 <= w <= 16):
                raise config_error(f"{field}.stiffness_priority[{i}]", w,
                                   "must be a whole number from 1 to 16")
        require_range(f"{field}.damping_ratio", self.damping_ratio, 0.01, 0.9)
        require_range(f"{field}.slow_damping_ratio", self.slow_damping_ratio, 0.0, 2.0)
        require_range(f"{field}.mass_uncertainty", self.mass_uncertainty, 1.0, 10.0)
        require_range(f"{field}.joint_damping_ratio", self.joint_damping_ratio, 0.0, 1.0)
        if self.contact_stiffness:
            require_vector(f"{field}.contact_stiffness", self.contact_stiffness, 2,
                           positive=True, what="numbers [lowest, highest] in N/m (empty: "
                           "a task in free space)")
        if self.contact_stiffness and self.contact_stiffness[0] > self.contact_stiffness[1]:
            raise config_error(f"{field}.contact_stiffness", self.contact_stiffness,
                               "must be [lowest, highest] in N/m")
        require_range(f"{field}.min_damping_ratio", self.min_damping_ratio, -1.0, 0.9)

    def priorities(self, r: int) -> np.ndarray:
        """The weights of step 2 for r additional tasks, the defaults filled in."""
        kinds = ["translation"] * 3 + ["rotation"] * 3 + ["additional"] * r
        return np.array(self.stiffness_priority or [DEFAULT_PRIORITY[k] for k in kinds],
                        dtype=int)

    def targets(self, r: int) -> typing.Tuple[np.ndarray, np.ndarray]:
        """(K_target, K_p) for r additional tasks, the defaults filled in."""
        kinds = ["translation"] * 3 + ["rotation"] * 3 + ["additional"] * r
        stiffness = np.array(self.stiffness or [DEFAULT_TARGETS[k][0] for k in kinds],
                             dtype=float)
        bound = np.array(self.force_bound or [DEFAULT_TARGETS[k][1] for k in kinds],
                         dtype=float)
        return stiffness, bound


class NoStableGains(TjhicDrakeError):
    """The rule finds no gains for the rate and delay (tjhic_drake.run.gains says which
    rate works)."""


@dc.dataclass
class CheckedCase:
    """One case of the check (step 6): its posture, surface, least ζ and that mode's
    frequency."""

    posture: int
    contact_stiffness: float          # 0: free space
    damping_ratio: float
    frequency: float
    #: the joint and the task coordinate (0-based) that move most in that mode (−1: none)
    joint: int = -1
    task_axis: int = -1


@dc.dataclass
class DerivedGains:
    """The rule's result and what it was derived from.

    Attributes:
        atjcm: the ATJCM's gains.
        stiffness: K_t used (N/m, N·m/rad); ``capped``: lowered from the target.
        omega_max: rad/s, step 1's fastest dampable mode; ``zeta_fast`` its ζ.
        alpha, beta: step 3's Rayleigh coefficients (1/s, s); contact_damping:
            step 3b's damper along the surface normal (N·s/m; NaN when the scenario
            gives the task damping).
        modes: rad/s, the spring's modes at each design posture (rows).
        checks: step 6's cases; ``least`` the least damped of them.
        postures: the design postures (rad).
        backed_off: what the check's back-off lowered (step 6), "" if nothing.
    """

    atjcm: AtjcmConfig
    stiffness: np.ndarray
    capped: np.ndarray
    omega_max: float
    zeta_fast: float
    alpha: float
    beta: float
    contact_damping: float
    modes: np.ndarray
    checks: typing.List[CheckedCase]
    postures: np.ndarray
    control_period: float
    delay: float
    #: "" or what step 6's back-off lowered to pass the check
    backed_off: str = ""

    @property
    def least(self) -> CheckedCase:
        return min(self.checks, key=lambda c: c.damping_ratio)


class PostureKinematics(typing.NamedTuple):
    """M(q) and the augmented Jacobian J(q) at a posture."""

    M: np.ndarray
    J: np.ndarray


def posture_kinematics(arm: ArmModel, additional_tasks, q: np.ndarray
                       ) -> PostureKinematics:
    """M and J = [J_e; J_c] of the controller's model at ``q`` (the FKM's J)."""
    n = arm.num_joints
    fkm = ForwardKinematicsModule(arm.plant, arm.end_effector_frame, additional_tasks)
    context = fkm.CreateDefaultContext()
    fkm.GetInputPort("state").FixValue(context, np.concatenate((q, np.zeros(n))))
    J = fkm.GetOutputPort("kinematics").Eval(context).J_aug.copy()
    plant_context = arm.context.Clone()
    arm.plant.SetPositions(plant_context, q)
    return PostureKinematics(arm.plant.CalcMassMatrix(plant_context), J)


def task_inertia(kinematics: PostureKinematics) -> np.ndarray:
    """Λ = (J M⁻¹ Jᵀ)⁻¹, symmetrized."""
    M, J = kinematics
    Lambda = np.linalg.inv(J @ np.linalg.solve(M, J.T))
    return 0.5 * (Lambda + Lambda.T)


def cap_stiffness(inertias: typing.Sequence[np.ndarray], target: np.ndarray,
                  omega_max: float, priority: "np.ndarray | None" = None) -> np.ndarray:
    """Step 2: the K_t of largest weighted geometric mean Π (K_t,i / target_i)^w_i
    (w = ``priority``, whole numbers; default all 1) with 0 < K_t ≤ ``target`` and
    diag(K_t) ≼ ω_max² Λ_j for every Λ_j in ``inertias`` (Drake's MathematicalProgram;
    in the variables k = K_t / target, so that every constraint is well scaled)."""
    n = target.size
    scale = np.diag(1.0 / np.sqrt(target))
    prog = MathematicalProgram()
    k = prog.NewContinuousVariables(n, "k")
    prog.AddBoundingBoxConstraint(0.0, 1.0, k)
    for Lambda in inertias:
        # ω_max² S Λ S − diag(k) ≽ 0, S = diag(target)^(−1/2): written as X ≽ 0 with the
        # entries of X tied to k.
        bound = omega_max ** 2 * scale @ Lambda @ scale
        X = prog.NewSymmetricContinuousVariables(n, "X")
        prog.AddPositiveSemidefiniteConstraint(X)
        for i in range(n):
            for j in range(i, n):
                prog.AddLinearEqualityConstraint(
                    X[i, j] + (k[i] if i == j else 0.0) == bound[i, j])
    weights = np.ones(n, dtype=int) if priority is None else np.asarray(priority, int)
    rows = np.repeat(np.arange(n), weights)             # k_i counted w_i times
    select = np.zeros((rows.size, n))
    select[np.arange(rows.size), rows] = 1.0
    prog.AddMaximizeGeometricMeanCost(select, np.zeros(rows.size), k)
    result = Solve(prog)
    if not result.is_success():
        raise TjhicDrakeError(f"the gain rule's stiffness cap could not be solved "
                              f"({result.get_solver_id().name()}: "
                              f"{result.get_solution_result()})")
    k_value = np.clip(result.GetSolution(k), 0.0, 1.0)
    # The interior-point solution sits on the constraints to ~1e-8; pull it inside so
    # that diag(K_t) ≼ ω_max² Λ holds exactly.
    excess = max(_largest_mode(np.diag(target * k_value), L) for L in inertias) \
        / omega_max ** 2
    return target * k_value / max(1.0, excess)


def _largest_mode(K: np.ndarray, Lambda: np.ndarray) -> float:
    """The largest ω² of the pencil (K, Λ)."""
    return float(np.max(pencil_modes(K, Lambda)))


def pencil_modes(K: np.ndarray, Lambda: np.ndarray) -> np.ndarray:
    """The ω² of K φ = ω² Λ φ (Λ positive definite), ascending: the eigenvalues of
    L⁻¹ K L⁻ᵀ with Λ = L Lᵀ."""
    L_inv = np.linalg.inv(np.linalg.cholesky(Lambda))
    return np.linalg.eigvalsh(L_inv @ K @ L_inv.T)


def derive_atjcm_gains(arm: ArmModel, postures: typing.Sequence[np.ndarray],
                       additional_tasks, rule: GainRuleConfig, control_period: float,
                       delay: float, plant_step: float, hicm: dict,
                       selection: np.ndarray, desired_force: float,
                       hunt_crossley_dissipation: float,
                       given: typing.Optional[AtjcmConfig] = None,
                       contact_posture: int = 0,
                       R_WC: "np.ndarray | None" = None,
                       normal: typing.Sequence[float] = (0.0, 0.0, 1.0)) -> DerivedGains:
    """The gains of the module docstring for the control period T, the transport
    ``delay`` (s) and the plant step h, designed over ``postures`` (the first the
    start; ``contact_posture`` the index of the first on the surface, where the
    mass-proportional damping is taken). ``given``: the scenario's own ATJCM section;
    the gains it gives are kept. ``hicm``: the HICM's impedance (HicmConfig.arrays()),
    ``selection``: S on the surface, on the axes of the task frame ``R_WC``;
    ``desired_force`` and the pad's ``hunt_crossley_dissipation`` give the contact's
    damping in the check, ``normal`` its direction in W."""
    T, h = control_period, plant_step
    n = arm.num_joints
    r = n - TASK_DIM
    given = given if given is not None else AtjcmConfig()
    kinematics = [posture_kinematics(arm, additional_tasks, np.asarray(q)) for q in postures]
    inertias = [task_inertia(k) for k in kinematics]
    target, bound = rule.targets(r)
    omega_max = fastest_dampable_mode(delay / T, h / T, rule.damping_ratio,
                                      rule.mass_uncertainty) / T
    if omega_max <= 0:
        raise NoStableGains(
            f"with a transport delay of {delay / T:g} control periods no mode of the "
            f"sampled loop can be damped to controller.gain_rule.damping_ratio = "
            f"{rule.damping_ratio}")
    fixed = bool(given.K_p and given.sigma)
    B_j = model_joint_damping(arm.plant)
    if given.joint_damping_compensation or not B_j.any():
        shares = [np.broadcast_to(np.asarray(given.joint_damping_compensation or [0.0],
                                             dtype=float), (n,))]
    else:
        # Step 4b: the share of the arm's own damping given back, per joint, no more
        # than a sampled, delayed damper on that joint's lightest inertia can take
        # (c_j B_j (T + delay) / M_jj ≤ COMPENSATION_STEP); halved while the check
        # refuses it, and none before the stiffness is lowered.
        lightest = np.min([np.diag(M) for M, _ in kinematics], axis=0)
        first = np.minimum(1.0, COMPENSATION_STEP * lightest /
                           np.maximum(B_j * (T + delay), 1e-300))
        shares = [first * f for f in (1.0, 0.5, 0.25)] + [np.zeros(n)]
    for share in shares:
        design = functools.partial(
            _design, arm, kinematics, inertias, rule,
            dc.replace(given, joint_damping_compensation=[float(c) for c in share]),
            bound, T, delay, h, hicm, selection, desired_force,
            hunt_crossley_dissipation, contact_posture, R_WC, normal, postures, target)
        derived = design(omega_max, target)
        if fixed or derived.least.damping_ratio >= rule.min_damping_ratio:
            return derived
    # Step 6 refused the design: lower the stiffness along the surface normal first
    # (the force axis: the HICM sets the force there, the inner loop's stiffness only
    # stands in series with the surface's), then every stiffness (ω_max), until it
    # passes; the best design if none does.
    along_normal = np.zeros(target.size)
    along_normal[:3] = np.asarray(normal, dtype=float) ** 2
    best = derived
    attempts = [(omega_max, target * (1.0 - (1.0 - s) * along_normal), f"the target "
                 f"stiffness along the surface normal × {s:g}") for s in BACK_OFF_NORMAL]
    lowered = attempts[-1][1]
    attempts += [(omega_max * s, lowered, f"the normal's target × {BACK_OFF_NORMAL[-1]:g}"
                  f", ω_max × {s:g}") for s in BACK_OFF_OMEGA]
    for omega, goal, why in attempts:
        if best.least.damping_ratio >= rule.min_damping_ratio:
            break
        candidate = dc.replace(design(omega, goal), backed_off=why)
        if candidate.least.damping_ratio > best.least.damping_ratio:
            best = candidate
    return best


#: Step 4b's bound on the compensated joint damper per step: c_j B_j (T + delay) / M_jj.
COMPENSATION_STEP = 0.1

#: Step 6's back-off when the check refuses: factors on the normal's target stiffness,
#: then on ω_max (every stiffness goes as its square).
BACK_OFF_NORMAL = (0.5, 0.25, 0.125, 0.0625)
BACK_OFF_OMEGA = (0.8, 0.64, 0.51, 0.41, 0.33)


def _design(arm, kinematics, inertias, rule, given, bound, T, delay, h, hicm, selection,
            desired_force, hunt_crossley_dissipation, contact_posture, R_WC, normal,
            postures, target, omega_max, goal) -> DerivedGains:
    """Steps 2-6 for the fastest mode ``omega_max`` and the target stiffness ``goal``
    (``target``: the configured one, for DerivedGains.capped)."""
    r = arm.num_joints - TASK_DIM
    if given.K_p and given.sigma:
        bound = np.asarray(given.K_p, dtype=float)
        stiffness = 0.5 * bound * np.asarray(given.sigma, dtype=float)
    else:
        if given.K_p:
            bound = np.asarray(given.K_p, dtype=float)
        stiffness = cap_stiffness(inertias, goal, omega_max, rule.priorities(r))
        if given.sigma:
            bound = 2.0 * stiffness / np.asarray(given.sigma, dtype=float)
    sigma = (np.asarray(given.sigma, dtype=float) if given.sigma
             else 2.0 * stiffness / bound)
    modes = np.sqrt(np.maximum([pencil_modes(np.diag(stiffness), L) for L in inertias],
                               0.0))
    zeta_fast = robust_mode_damping(round(omega_max * T, 5), delay / T, h / T,
                                    rule.mass_uncertainty)[0]
    beta = 2.0 * zeta_fast / omega_max
    slowest = float(np.min(modes))
    alpha = max(0.0, 2.0 * slowest * (rule.slow_damping_ratio - 0.5 * beta * slowest))
    # The mass-proportional part is on the task inertia at the first posture on the
    # surface; at another posture, where the arm is lighter in some direction, it acts
    # as a larger damper per unit mass: keep it there below half the damper of the
    # fastest mode, 2 ζ_hi ω_max (the arm's inertia turns between postures: the
    # xArm7's start is light where its posture on the surface is heavy).
    heaviest = max(float(np.max(pencil_modes(inertias[contact_posture], L)))
                   for L in inertias)
    alpha = min(alpha, zeta_fast * omega_max / heaviest)
    M_c, J_c = kinematics[contact_posture]
    if given.K_v:
        K_v = np.asarray(given.K_v, dtype=float)
    else:
        K_q = np.diag(J_c.T @ np.diag(stiffness) @ J_c)
        K_v = 2.0 * rule.joint_damping_ratio * np.sqrt(np.maximum(K_q, 0.0) * np.diag(M_c))
        K_v = np.maximum(K_v, 1e-6)                      # the ATJCM wants K_v > 0
    # Steps 3b and 6 on the surfaces of checked_surfaces: across the range, not only at
    # its two ends, where the least ζ can be far above what it is between.
    # The ATJCM gives back the share of the arm's own damping B_j that the scenario
    # compensates (AtjcmConfig.joint_damping_compensation): the check sees its net
    # joint damper, K_v − c B_j, beside the plant's B_j.
    compensated = K_v - np.asarray(given.joint_damping_compensation, dtype=float) * \
        model_joint_damping(arm.plant)
    check = functools.partial(
        check_sampled_loop, arm, kinematics, stiffness, K_v=compensated, T=T,
        delay=delay, h=h,
        hicm=hicm, selection=selection,
        contact_range=checked_surfaces(rule.contact_stiffness),
        desired_force=desired_force, hunt_crossley_dissipation=hunt_crossley_dissipation,
        R_WC=R_WC, normal=normal, first_on_surface=contact_posture)
    normal_damping = math.nan
    if given.task_damping_matrix or given.task_damping:
        D = given.damping_matrix()
    else:
        rayleigh = alpha * inertias[contact_posture] + beta * np.diag(stiffness)
        if rule.contact_stiffness:
            D, normal_damping = _normal_damping(rayleigh, normal,
                                                inertias[contact_posture],
                                                max(rule.contact_stiffness), check,
                                                contact_posture)
        else:
            D = 0.5 * (rayleigh + rayleigh.T)
    atjcm = AtjcmConfig(potential=given.potential, K_p=bound.tolist(),
                        sigma=sigma.tolist(), K_v=K_v.tolist(), task_damping=[],
                        task_damping_matrix=D.tolist(),
                        joint_damping_compensation=given.joint_damping_compensation)
    checks = check(D=D)
    return DerivedGains(atjcm, stiffness, stiffness < target * (1 - 1e-9), omega_max,
                        zeta_fast, alpha, beta, normal_damping, modes, checks,
                        np.array([np.asarray(q) for q in postures]), T, delay)


def _normal_damping(rayleigh: np.ndarray, normal: typing.Sequence[float],
                    inertia: np.ndarray, stiffest: float, check, first_on_surface: int
                    ) -> typing.Tuple[np.ndarray, float]:
    """Step 3b: (D, d_n): Rayleigh's damping with its row and column along the surface
    normal n replaced by d_n n nᵀ, D = P R P + d_n n nᵀ (P = I − n nᵀ; positive
    semi-definite as R is), d_n the least value of [0, 2 √(K_max m_n)] (m_n the apparent
    mass along n) whose least damping ratio of the checked loop at the postures on the
    surface (``check``: free and on the surfaces; from ``first_on_surface`` on) is within
    0.005 of the best, over a grid refined twice about it."""
    n = rayleigh.shape[0]
    n6 = np.zeros(n)
    n6[:3] = normal
    P = np.eye(n) - np.outer(n6, n6)
    base = P @ rayleigh @ P
    mass = 1.0 / float(n6 @ np.linalg.solve(inertia, n6))
    high = 2.0 * math.sqrt(stiffest * mass)

    def least(d_n: float) -> float:
        return min(c.damping_ratio for c in check(D=base + d_n * np.outer(n6, n6))
                   if c.posture >= first_on_surface)

    def smallest_best(grid, scores) -> int:
        # The least damper within 0.005 of the best: past the point where the loop's
        # least damped mode is another one, more damping only adds a lagging force.
        return int(np.flatnonzero(np.asarray(scores) >= max(scores) - 0.005)[0])

    grid = np.concatenate(([0.0], np.geomspace(high / 300, high, 16)))
    scores = [least(d) for d in grid]
    for _ in range(2):
        i = smallest_best(grid, scores)
        low_d, high_d = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
        grid = np.linspace(low_d, high_d, 7)
        scores = [least(d) for d in grid]
    d_n = float(grid[smallest_best(grid, scores)])
    D = base + d_n * np.outer(n6, n6)
    return 0.5 * (D + D.T), d_n


#: Step 6 checks the contact_stiffness range at this many surfaces per decade (and its
#: two ends): the least ζ is not monotonic in the surface's stiffness. The Panda at
#: 4 ms with a delay of 4 ms had ζ 0.066 on 1 kN/m and 0.072 on 100 kN/m, but −0.019
#: at 16 kN/m (8.2 Hz), and its runs on 10 and 30 kN/m oscillated at 7 Hz, growing.
SURFACES_PER_DECADE = 3


def checked_surfaces(contact_range: typing.Sequence[float]) -> typing.List[float]:
    """The surfaces (N/m) step 6 checks: the range's ends and SURFACES_PER_DECADE per
    decade between them, evenly on a log scale; [] for none."""
    if not contact_range:
        return []
    low, high = float(min(contact_range)), float(max(contact_range))
    if high <= low:
        return [low]
    count = max(2, int(math.ceil(SURFACES_PER_DECADE * math.log10(high / low))) + 1)
    return [float(k) for k in np.geomspace(low, high, count)]


def check_sampled_loop(arm: ArmModel, kinematics: typing.Sequence[PostureKinematics],
                       stiffness: np.ndarray, *, D: np.ndarray, K_v: np.ndarray, T: float,
                       delay: float, h: float, hicm: dict, selection: np.ndarray,
                       contact_range: typing.Sequence[float], desired_force: float,
                       hunt_crossley_dissipation: float,
                       R_WC: "np.ndarray | None" = None,
                       normal: typing.Sequence[float] = (0.0, 0.0, 1.0),
                       first_on_surface: int = 0,
                       mode_shapes: bool = False) -> typing.List[CheckedCase]:
    """Step 6: the least damping ratio of the sampled loop (sampled_loop) at every
    posture in free space, and at the postures on the surface (from
    ``first_on_surface`` on) on each stiffness of ``contact_range`` (along ``normal``,
    in W). ``mode_shapes``: also which joint and task coordinate move most in each
    case's least damped mode (sampled_loop.least_mode_shape)."""
    selection = np.asarray(selection, dtype=float)
    B_j = model_joint_damping(arm.plant)
    surfaces = [0.0] + sorted(set(float(k) for k in contact_range))
    # the HICM's contact damping schedule: the B_d it sets on each surface
    force_axes = (selection < 0.5) & (np.arange(TASK_DIM) < 3)
    below = float(hicm.get("force_damping_below", 0.0))
    gains = {}
    for K_c in surfaces:
        B_force = np.asarray(hicm["B_force"], dtype=float).copy()
        B_force[force_axes] *= force_damping_factor(K_c, below)
        gains[K_c] = LoopGains(np.asarray(stiffness), np.asarray(D), np.asarray(K_v),
                               selection, {**hicm, "B_force": B_force})
    cases = []
    for j, (M, J) in enumerate(kinematics):
        for K_c in (surfaces if j >= first_on_surface else [0.0]):
            contact = ContactModel() if K_c == 0 else ContactModel(
                K_c, hunt_crossley_dissipation * abs(desired_force), PIN_DAMPING,
                tuple(float(c) for c in normal))
            A = one_period_map(M, J, gains[K_c], T, delay, h, contact, B_j, R_WC)
            zeta, frequency = sampled_modes(A, T).least
            shape = least_mode_shape(A, T, J) if mode_shapes else (-1, -1)
            cases.append(CheckedCase(j, K_c, zeta, frequency, *shape))
    return cases
