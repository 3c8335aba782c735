"""Hybrid position/force control (Raibert and Craig 1981; the ``raibert_craig`` kind;
RaibertCraigConfig): resolved-rate inverse kinematics on the position axes, a PI force
loop on the force axes, a joint PD with gravity compensation underneath.

    v_cmd = Ω (Ẋ_d + K_ik e) + Ω̄ B_d⁻¹ ((F_d − F_e) + k_i ∫(F_d − F_e) dt)   (∫ in contact)
    q̇_cmd = J⁺ v_cmd + (I − J⁺ J_e) J_cᵀ k_n (z_d − z),   J⁺ = J_eᵀ (J_e J_eᵀ + λ² I)⁻¹
    q_cmd ← q_cmd + T q̇_cmd                                  (q_cmd(0) = q(0))
    τ     = K_q (q_cmd − q) + D_q (q̇_cmd − q̇) + g(q)

(notation: tjhic_drake/baselines/task_space_controller.py). The force loop is the
HICM's force axis as an admittance: in free space the pad moves at F_d / B_d, on a
surface of stiffness K_c the force converges at K_c / B_d, with the same B_d. The joint
PD is K_q,j = M_jj ω_q², D_q,j = 2 ζ_q ω_q M_jj at the start posture. The integral
runs only in contact (|F_e| above 0.5 N along a force axis): in free space it would wind
up and speed the approach. The damped
pseudo-inverse is the classical scheme's answer to singularities: near one, J⁺ stays
bounded at the price of tracking.
"""

import numpy as np

from tjhic_drake.baselines.baseline_config import RaibertCraigConfig
from tjhic_drake.baselines.task_space_controller import CONTACT_FORCE, TaskSpaceController
from tjhic_drake.task_space import TASK_DIM


class RaibertCraigController(TaskSpaceController):
    """The law of the module docstring."""

    gain_sizes = {"K_q": lambda n, r: n, "D_q": lambda n, r: n}
    extra_state_sizes = {"q_cmd": lambda n, r: n, "force_integral": TASK_DIM}

    @classmethod
    def from_controller_config(cls, arm, controller, R_WC) -> "RaibertCraigController":
        """The law of the slot's ControllerConfig ``controller``: its raibert_craig
        section (or the defaults), Table 1's B_force where the section gives none."""
        section = controller.raibert_craig or RaibertCraigConfig()
        return cls(arm, section, section.force_damping or controller.hicm.B_force,
                   len(controller.additional_tasks), controller.control_period, R_WC)

    def __init__(self, arm, config, force_damping, num_tasks: int,
                 control_period: float, R_WC):
        """``force_damping``: B_d, 6 (config.force_damping, or Table 1's)."""
        self._config = config
        super().__init__(arm, num_tasks, control_period, R_WC)
        # The constant per-axis gains, in W once.
        self._admittance = self.in_world(1.0 / np.asarray(force_damping, dtype=float))
        self._K_ik = self.in_world(np.asarray(config.ik_gain, dtype=float))

    def initialize_gains(self, s, plan) -> dict:
        c = self._config
        M = np.diag(s.M)
        return {"K_q": M * c.joint_bandwidth ** 2,
                "D_q": 2.0 * c.joint_damping_ratio * c.joint_bandwidth * M}

    def initialize_extra_states(self, s, plan) -> dict:
        return {"q_cmd": s.q.copy(), "force_integral": np.zeros(TASK_DIM)}

    def damped_pseudo_inverse(self, J: np.ndarray) -> np.ndarray:
        lam = self._config.pseudo_inverse_damping
        return J.T @ np.linalg.inv(J @ J.T + lam ** 2 * np.eye(J.shape[0]))

    def law(self, s, plan, gains, states) -> tuple:
        c = self._config
        Omega = self.in_world(plan.S)
        Omega_bar = np.eye(TASK_DIM) - Omega
        force_error = Omega_bar @ (plan.F_d - plan.F_e)
        touching = np.abs(Omega_bar @ plan.F_e) > CONTACT_FORCE
        integral = states["force_integral"] + np.where(touching, force_error, 0.0) * self._T
        v_cmd = Omega @ (plan.Xdot_d + self._K_ik @ self.pose_error(plan.X_d, s.X)) \
            + Omega_bar @ self._admittance @ (force_error + c.force_integral * integral)
        J_plus = self.damped_pseudo_inverse(s.J)
        qdot_cmd = J_plus @ v_cmd
        if self._r:
            qdot_cmd += (np.eye(self._n) - J_plus @ s.J) @ (
                s.J_c.T @ (c.posture_gain * (plan.z_d - s.z)))
        q_cmd = states["q_cmd"] + self._T * qdot_cmd
        tau = gains["K_q"] * (q_cmd - s.q) + gains["D_q"] * (qdot_cmd - s.v) + s.g
        return tau, {"q_cmd": q_cmd, "force_integral": integral}
