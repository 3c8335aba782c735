"""The rule that derives the ATJCM's gains (K_p, σ and the damping) for an arm, from a
target task-space stiffness and damping ratio at a posture.

Near ỹ = 0 the ATJCM (eq. 12, with its task damping D) is a spring of stiffness
K_t = K_p σ / 2 per augmented task coordinate, a damper D on the rate of the task error
and a joint damper K_v. Seen from the task coordinates Y at the posture q,

    Λ Ÿ = −K_t ỹ + D (Ẏ_r − Ẏ) − J^{-T} K_v J^{-1} Ẏ + F,     Λ = (J M⁻¹ Jᵀ)⁻¹,

with J the augmented Jacobian and M(q) the arm's mass matrix. The rule:

1. K_p = 2 K_t / σ: σ (the saturation shape) and the target stiffness K_t are given,
   except that no coordinate may be faster than the sampled loop can damp: each
   K_t,i is capped at Λ_ii (ω_max / T)², so that its undamped frequency ω_i, with the
   contact on the force axes, keeps ω_i T ≤ ω_max T (``max_omega_T``, default 0.7).
   A target the cap lowers is reported (``capped``). REDIESTRO's gains stay under it
   (the fastest is the pad's yaw, ω T = 0.67, whose closed loop the modal analysis
   shows damped: docs/contact.md); on the Panda, whose wrist is light
   (Λ_yaw = 0.008 kg·m²), REDIESTRO's 27 kN·m/rad would put the yaw at ω T = 1.85, past
   what the 1 kHz loop can sample.
2. Each task coordinate i gets the damping d_i = 2 ζ_i √(k_i Λ_ii) of a mass Λ_ii on a
   spring k_i: k_i = K_t,i, plus, on the force-controlled axes, the stiffest contact
   K_c the task must handle, in parallel with the ATJCM's spring (the pad pinned by
   stiction between the arm and the surface). On those axes it also gets back what the
   HICM's force loop takes: X_r follows −F_e through 1/(M_d s² + B_d s), which at the arm
   mode's ω² = k_i / Λ_ii acts as the damping −K_t K_c B_d / (M_d² ω⁴ + B_d² ω²).
3. D = diag(d), the ATJCM's task damping: diagonal in the task coordinates, so it damps
   each of them without coupling them (joint damping with the same diagonal,
   diag(Jᵀ D J), couples the descent into x and y: 4x the lateral error on REDIESTRO),
   and on the error's rate, so it does not drag the arm behind a moving reference.
   K_v is light joint damping: the user's, or else 2 ζ_q √(K_q,jj M_jj) per joint,
   with K_q = Jᵀ diag(K_t) J the joint stiffness the task springs give and ζ_q = 0.02
   (``joint_damping_ratio``; REDIESTRO's hand-set K_v of Table-1 runs is 0.017-0.039 of
   the same measure).
4. Each joint's (Jᵀ D J + K_v)_jj T / M_jj is reported, a rough measure of how stiff the
   damper is for the control period T (the damping is explicit at T). It is no stability
   test: the modal analysis is. On REDIESTRO, ζ = 0.5 on x and y (instead of 0.3) makes a
   500 Hz wrist mode unstable at 1 kHz (ζ −0.05 at 1 kN/m).

What it achieves is checked on the closed loop, with the modal analysis
(tjhic_drake.analysis.closed_loop_modes): docs/contact.md.
"""

import dataclasses as dc

import numpy as np

from tjhic_drake.controller.arm_model import ArmModel
from tjhic_drake.controller.atjcm import AtjcmConfig
from tjhic_drake.controller.fkm import ForwardKinematicsModule


@dc.dataclass
class DerivedGains:
    """The rule's result and what it was derived from."""

    atjcm: AtjcmConfig
    task_inertia: np.ndarray        # Λ_ii, kg or kg·m²
    task_damping: np.ndarray        # d_i, N·s/m or N·m·s/rad
    explicit_damping: np.ndarray    # (Jᵀ D J + K_v)_jj T / M_jj per joint
    stiffness: np.ndarray           # K_t,i actually used, after the cap
    capped: np.ndarray              # bool, K_t,i lowered by the cap
    omega_T: np.ndarray             # ω_i T with the contact on the force axes
    sigma_min: float                # σ_min of the augmented Jacobian at the posture


def derive_atjcm_gains(arm: ArmModel, q: np.ndarray, additional_tasks, stiffness,
                       sigma, damping_ratio, force_axes=(2,),
                       contact_stiffness: float = 0.0,
                       force_impedance: tuple = (5.0, 450.0),
                       control_period: float = 0.001,
                       potential: str = "paper", joint_damping=None,
                       max_omega_T: float = 0.7,
                       joint_damping_ratio: float = 0.02) -> DerivedGains:
    """The ATJCM gains of the module docstring's rule.

    Args:
        arm: the controller's model of the arm.
        q: rad, the posture (e.g. where the pad meets the surface).
        additional_tasks: the r = n − 6 additional tasks.
        stiffness: K_t, n small-error stiffnesses (N/m, N·m/rad, then the tasks').
        sigma: σ, n potential shapes (1/m, 1/rad, ...).
        damping_ratio: ζ_i, one per task coordinate, or one for all.
        force_axes: the task axes (0-5) that are force-controlled.
        contact_stiffness: K_c, N/m, the stiffest surface on the force axes.
        force_impedance: (M_d, B_d) of the force axes (Table 1: 5 kg, 450 N·s/m).
        control_period: T, s.
        joint_damping: K_v, one per joint (default: step 3's, from
            ``joint_damping_ratio``).
        max_omega_T: the cap of step 1 on ω_i T.
    """
    n = arm.num_joints
    fkm = ForwardKinematicsModule(arm.plant, arm.end_effector_frame, additional_tasks)
    context = fkm.CreateDefaultContext()
    fkm.GetInputPort("state").FixValue(context, np.concatenate((q, np.zeros(n))))
    J = fkm.GetOutputPort("kinematics").Eval(context).J_aug.copy()
    plant_context = arm.context.Clone()
    arm.plant.SetPositions(plant_context, q)
    M = arm.plant.CalcMassMatrix(plant_context)
    Lambda = np.linalg.inv(J @ np.linalg.solve(M, J.T))
    lam = np.diag(Lambda)
    contact = np.zeros(n)
    contact[list(force_axes)] = contact_stiffness
    target = np.asarray(stiffness, dtype=float)
    K_t = np.minimum(target, np.maximum(lam * (max_omega_T / control_period) ** 2
                                        - contact, 0.0))
    capped = K_t < target
    zeta = np.broadcast_to(np.asarray(damping_ratio, dtype=float), (n,))
    k = K_t + contact
    d = 2.0 * zeta * np.sqrt(k * lam)
    M_d, B_d = force_impedance
    for i in force_axes:
        w2 = k[i] / lam[i]
        d[i] += K_t[i] * contact_stiffness * B_d / (M_d**2 * w2**2 + B_d**2 * w2)
    if joint_damping is None:
        K_q = np.diag(J.T @ np.diag(K_t) @ J)
        K_v = 2.0 * joint_damping_ratio * np.sqrt(K_q * np.diag(M))
    else:
        K_v = np.asarray(joint_damping, dtype=float)
    total = np.diag(J.T @ np.diag(d) @ J) + K_v
    sigma = np.asarray(sigma, dtype=float)
    atjcm = AtjcmConfig(potential=potential, K_p=(2.0 * K_t / sigma).tolist(),
                        sigma=sigma.tolist(), K_v=K_v.tolist(), task_damping=d.tolist())
    return DerivedGains(atjcm, lam, d, total * control_period / np.diag(M), K_t, capped,
                        np.sqrt(k / lam) * control_period,
                        float(np.linalg.svd(J, compute_uv=False)[-1]))
