"""The baselines' configurations (scenario fields ``controller.raibert_craig``,
``controller.osc``, ``controller.impedance``) and the tuning rule they share.

Fair tuning: every kind is tuned by the same rule from the same targets as TJ-HIC.

* **Position axes, the same task-space stiffness and damping.** TJ-HIC's inner loop is
  a spring K_t,i = K_p σ / 2 and a damper d_i (its task damping, from the gain rule,
  tjhic_drake/controller/gain_rule.py) per task axis, on the arm's task inertia Λ_ii:
  bandwidth ω_i = √(K_t,i / Λ_ii). The Cartesian impedance gets the same K_t and d; the
  OSC the acceleration gains K_p,i = K_t,i / Λ_ii and K_d,i = d_i / Λ_ii at the start
  posture, which are ω_i² and the same damping ratio. The same joint damping K_v, too.
  (A damping ratio of 0.7 on every axis would be the textbook choice; on REDIESTRO's
  light wrist, d T / M_jj then approaches 1 and the sampled damper goes unstable, which
  is why the gain rule gives the orientation axes ζ 0.15.) Resolved-rate IK cannot
  reach those bandwidths through a joint PD, so it gets the fastest loop its joint
  servo allows (below).
* **Force axes, the same force loop.** TJ-HIC's HICM makes a force axis a damper B_d
  driven by F_d − F_e (eq. 1): it approaches at F_d / B_d and, on a surface of
  stiffness K_c, the force converges at K_c / B_d. Raibert–Craig's force loop is the
  admittance v = (F_d − F_e) / B_d (plus an integral), the OSC's and the impedance's a
  damping B_d on the force axes with F_d fed forward; the OSC adds explicit force
  feedback. Every kind uses Table 1's B_d (450 N·s/m) by default.
* **The additional tasks** (the posture q2) at TJ-HIC's posture stiffness, in the
  (dynamically consistent, for OSC and impedance) null space of J_e.
* **Every kind uses the controller's model** (ArmModel: masses, gravity), so a
  ``controller_model`` mass error hits them all.

By default every number comes from the scenario's own TJ-HIC sections (resolve_targets),
so a comparison on any arm is tuned by the gain rule that tuned TJ-HIC there.
"""

import dataclasses as dc
import typing

import numpy as np

from tjhic_drake.errors import config_error
from tjhic_drake.validation import require_nonnegative, require_positive, require_vector


@dc.dataclass
class TaskSpaceTargets:
    """The targets the rule turns into each kind's gains. Every field left empty is
    TJ-HIC's own, from the same scenario (resolve_targets): so each kind is tuned to
    the numbers the gain rule gave TJ-HIC, on any arm.

    Attributes:
        stiffness: K_t, 6 task stiffnesses (N/m ×3, N·m/rad ×3) of the position axes;
            default TJ-HIC's small-error stiffness K_p σ / 2 (its first six).
        damping: 6 task dampings (N·s/m, N·m·s/rad); default TJ-HIC's task damping
            (its diagonal: the gain rule's damping is a whole matrix, which the
            impedance takes as it is), else 2 · 0.15 √(K Λ_ii).
        force_damping: B_d, 6 (N·s/m, N·m·s/rad), the damping of the force axes;
            default Table 1's (controller.hicm.B_force).
        posture_stiffness: one per additional task (N·m/rad or N/m); default TJ-HIC's.
        posture_damping: one per additional task; default TJ-HIC's task damping.
        joint_damping: n joint dampings K_v (N·m·s/rad), default TJ-HIC's.
    """

    stiffness: typing.List[float] = dc.field(default_factory=list)
    damping: typing.List[float] = dc.field(default_factory=list)
    force_damping: typing.List[float] = dc.field(default_factory=list)
    posture_stiffness: typing.List[float] = dc.field(default_factory=list)
    posture_damping: typing.List[float] = dc.field(default_factory=list)
    joint_damping: typing.List[float] = dc.field(default_factory=list)

    def validate(self, field: str) -> None:
        for name in ("stiffness", "damping", "force_damping"):
            value = getattr(self, name)
            if value:
                require_vector(f"{field}.{name}", value, 6, positive=True)
        for name in ("posture_stiffness", "posture_damping", "joint_damping"):
            require_vector(f"{field}.{name}", getattr(self, name), nonnegative=True)


@dc.dataclass
class ResolvedTargets:
    """TaskSpaceTargets with TJ-HIC's numbers in every empty field (arrays)."""

    stiffness: np.ndarray
    damping: "np.ndarray | None"     # None: 2 · 0.15 √(K Λ_ii) at the start
    #: TJ-HIC's whole task damping on the position axes (6 x 6, in W), when it has one
    #: (the gain rule's) and the targets give no damping of their own
    damping_matrix: "np.ndarray | None"
    force_damping: np.ndarray
    posture_stiffness: np.ndarray
    posture_damping: "np.ndarray | None"
    joint_damping: np.ndarray


#: ζ of the damping derived when TJ-HIC's scenario has no task damping (the gain rule's
#: on the position axes).
DEFAULT_DAMPING_RATIO = 0.15


def resolve_targets(targets: TaskSpaceTargets, controller,
                    field: str = "targets") -> ResolvedTargets:
    """``targets`` completed from the ControllerConfig ``controller`` (its atjcm and
    hicm sections: TJ-HIC's tuning); a ConfigurationError on ``field``'s entry whose
    length is not the arm's (one per additional task, one per joint)."""
    atjcm, hicm = controller.atjcm, controller.hicm
    K_t = 0.5 * np.asarray(atjcm.K_p, dtype=float) * np.asarray(atjcm.sigma, dtype=float)
    n = K_t.size
    for name, size, what in (("posture_stiffness", n - 6, "one per additional task"),
                             ("posture_damping", n - 6, "one per additional task"),
                             ("joint_damping", n, "one per joint")):
        given = getattr(targets, name)
        if given and len(given) != size:
            raise config_error(f"{field}.{name}", given,
                               f"must hold {size} numbers ({what} of this {n}-joint arm)"
                               ", or be left empty for TJ-HIC's")
    matrix = atjcm.damping_matrix()
    D = None if matrix is None else np.diag(matrix)

    def pick(given, default):
        return np.asarray(given, dtype=float) if len(given) else default

    return ResolvedTargets(
        stiffness=pick(targets.stiffness, K_t[:6]),
        damping=pick(targets.damping, None if D is None else D[:6]),
        damping_matrix=(None if matrix is None or len(targets.damping)
                        else matrix[:6, :6]),
        force_damping=pick(targets.force_damping, np.asarray(hicm.B_force, dtype=float)),
        posture_stiffness=pick(targets.posture_stiffness, K_t[6:]),
        posture_damping=pick(targets.posture_damping, None if D is None else D[6:]),
        joint_damping=pick(targets.joint_damping, np.asarray(atjcm.K_v, dtype=float)))


@dc.dataclass
class RaibertCraigConfig:
    """Hybrid position/force control (Raibert and Craig 1981), controller.raibert_craig.

    Attributes:
        ik_gain: 1/s, the resolved-rate loop's gain on the pose error (6 axes).
        pseudo_inverse_damping: λ of J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹ (m; rad for rotations).
        force_damping: B_d of the admittance v = (F_d − F_e) / B_d, N·s/m (6 axes);
            default Table 1's (controller.hicm.B_force), as the HICM's force axes.
        force_integral: 1/s, the integral's gain relative to the proportional one.
        joint_bandwidth: rad/s, the joint PD's ω_q: K_q = M_jj ω_q², D_q = 2 ζ_q ω_q M_jj
            at the start posture.
        joint_damping_ratio: ζ_q.
        posture_gain: 1/s, the additional tasks' rate in the null space of J_e.
    """

    ik_gain: typing.List[float] = dc.field(default_factory=lambda: [20.0] * 6)
    pseudo_inverse_damping: float = 0.01
    force_damping: typing.List[float] = dc.field(default_factory=list)
    force_integral: float = 2.0
    joint_bandwidth: float = 120.0
    joint_damping_ratio: float = 1.0
    posture_gain: float = 10.0

    def validate(self, field: str) -> None:
        require_vector(f"{field}.ik_gain", self.ik_gain, 6, positive=True)
        if self.force_damping:
            require_vector(f"{field}.force_damping", self.force_damping, 6, positive=True)
        for name in ("pseudo_inverse_damping", "joint_bandwidth", "joint_damping_ratio",
                     "posture_gain"):
            require_positive(f"{field}.{name}", getattr(self, name))
        require_nonnegative(f"{field}.force_integral", self.force_integral, "1/s")


@dc.dataclass
class OperationalSpaceConfig:
    """Operational-space hybrid motion/force control (Khatib 1987), controller.osc.

    Attributes:
        targets: the position and posture targets and B_d (TaskSpaceTargets).
        force_gain: K_f, the explicit force feedback F_d + K_f (F_d − F_e), per axis.
        force_integral: 1/s, K_f,i ∫(F_d − F_e) while in contact (|F_e| > 0.5 N).
    """

    targets: TaskSpaceTargets = dc.field(default_factory=TaskSpaceTargets)
    force_gain: typing.List[float] = dc.field(default_factory=lambda: [0.5] * 6)
    force_integral: typing.List[float] = dc.field(default_factory=lambda: [2.0] * 6)

    def validate(self, field: str) -> None:
        self.targets.validate(f"{field}.targets")
        require_vector(f"{field}.force_gain", self.force_gain, 6, nonnegative=True)
        require_vector(f"{field}.force_integral", self.force_integral, 6, nonnegative=True)


@dc.dataclass
class CartesianImpedanceConfig:
    """Cartesian impedance with full dynamics compensation (Franka-style),
    controller.impedance.

    Attributes:
        targets: the position and posture targets and B_d (TaskSpaceTargets); F_d is a
            feed-forward on the force axes.
        force_gain: K_f, proportional force feedback F_d + K_f (F_d − F_e) per axis of C,
            as the OSC's (default 0: none, the plain impedance).
        force_integral: 1/s, K_f,i ∫(F_d − F_e) while in contact, per axis of C: the
            integral force action a user of a Cartesian impedance adds to hold a force
            on a surface whose position or stiffness is not known (Franka's
            force example does). Default 0: none. The comparison turns both on, with the
            OSC's 0.5 and 2 /s (docs/comparison.md).
    """

    targets: TaskSpaceTargets = dc.field(default_factory=TaskSpaceTargets)
    force_gain: typing.List[float] = dc.field(default_factory=lambda: [0.0] * 6)
    force_integral: typing.List[float] = dc.field(default_factory=lambda: [0.0] * 6)

    def validate(self, field: str) -> None:
        self.targets.validate(f"{field}.targets")
        require_vector(f"{field}.force_gain", self.force_gain, 6, nonnegative=True)
        require_vector(f"{field}.force_integral", self.force_integral, 6, nonnegative=True)
