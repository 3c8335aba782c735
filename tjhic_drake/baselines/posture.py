"""The additional tasks (the posture) of the torque-level baselines: a spring and damper
on z − z_d, its torque kept out of the task by the null-space projector N."""

import numpy as np

from tjhic_drake.baselines.baseline_config import DEFAULT_DAMPING_RATIO


def posture_gains(s, targets, r: int) -> tuple[np.ndarray, np.ndarray]:
    """(K_n, D_n): the posture stiffness and damping of the ResolvedTargets (one per
    task, or one for all); a damping not given is 2 · 0.15 √(K_n Λ_c), with
    Λ_c = (J_c M⁻¹ J_cᵀ)⁻¹'s diagonal at the start posture."""
    if r == 0:
        return np.zeros(0), np.zeros(0)
    K = np.broadcast_to(targets.posture_stiffness, (r,)).astype(float)
    if targets.posture_damping is not None and len(targets.posture_damping):
        return K, np.broadcast_to(targets.posture_damping, (r,)).astype(float)
    Lambda_c = np.diag(np.linalg.inv(s.J_c @ np.linalg.solve(s.M, s.J_c.T)))
    return K, 2.0 * DEFAULT_DAMPING_RATIO * np.sqrt(K * Lambda_c)


def posture_torque(s, z_d: np.ndarray, K: np.ndarray, D: np.ndarray,
                   N: np.ndarray) -> np.ndarray:
    """N J_cᵀ (K (z_d − z) − D ż), ż = J_c q̇."""
    if len(z_d) == 0:
        return np.zeros(len(s.q))
    return N @ (s.J_c.T @ (K * (z_d - s.z) - D * (s.J_c @ s.v)))


def task_damping(s, targets, R6: np.ndarray, Lambda: np.ndarray) -> np.ndarray:
    """The 6 position-axis dampings of the ResolvedTargets, in C; not given:
    2 · 0.15 √(K Λ_ii), Λ's diagonal in C."""
    if targets.damping is not None:
        return targets.damping
    Lambda_C = np.diag(R6.T @ Lambda @ R6)
    return 2.0 * DEFAULT_DAMPING_RATIO * np.sqrt(targets.stiffness * Lambda_C)
