"""Operational-space hybrid motion/force control with the full dynamic model (Khatib
1987; the ``osc`` kind; OperationalSpaceConfig).

    a   = Ω (Ẍ_d + K_p e + K_d ė)                                  motion, on Ω
    F_f = Ω̄ (F_d + K_f (F_d − F_e) + K_f,i ∫(F_d − F_e) dt − B_d Ẋ)   force, on Ω̄
    τ   = J_eᵀ (Λ (a − J̇_e q̇) + F_f) + c(q, q̇) + g(q) − K_v q̇
          + N J_cᵀ (K_n (z_d − z) − D_n ż)

(notation: tjhic_drake/baselines/task_space_controller.py). In free space this gives
Ẍ = a + Λ⁻¹ F_f: the motion axes decoupled, each ë + K_d ė + K_p e = 0 with
K_p,i = K_t,i / Λ_ii and K_d,i = d_i / Λ_ii at the start posture, K_t and d TJ-HIC's
inner-loop stiffness and damping by default (baseline_config.resolve_targets): the same
bandwidth and damping ratio. The integral runs only in contact (|F_e| above 0.5 N along a force axis),
so it does not wind up on the way to the surface.
"""

import numpy as np

from tjhic_drake.baselines.baseline_config import OperationalSpaceConfig, resolve_targets
from tjhic_drake.baselines.posture import posture_gains, posture_torque, task_damping
from tjhic_drake.baselines.task_space_controller import CONTACT_FORCE, TaskSpaceController
from tjhic_drake.task_space import TASK_DIM


class OperationalSpaceController(TaskSpaceController):
    """The law of the module docstring."""

    gain_sizes = {"K_p": TASK_DIM, "K_d": TASK_DIM, "K_n": lambda n, r: r,
                  "D_n": lambda n, r: r}
    extra_state_sizes = {"force_integral": TASK_DIM}

    @classmethod
    def from_controller_config(cls, arm, controller, R_WC) -> "OperationalSpaceController":
        """The law of the slot's ControllerConfig ``controller``: its osc section (or the
        defaults), the targets completed from its TJ-HIC sections (resolve_targets)."""
        section = controller.osc or OperationalSpaceConfig()
        return cls(arm, section, resolve_targets(section.targets, controller,
                                                 "controller.osc.targets"),
                   len(controller.additional_tasks), controller.control_period, R_WC)

    def __init__(self, arm, config, targets, num_tasks: int, control_period: float,
                 R_WC):
        """``targets``: the ResolvedTargets of ``config.targets``."""
        self._targets = targets
        super().__init__(arm, num_tasks, control_period, R_WC)
        # The constant per-axis gains, in W once.
        self._B_d = self.in_world(targets.force_damping)
        self._K_f = self.in_world(np.asarray(config.force_gain, dtype=float))
        self._K_fi = self.in_world(np.asarray(config.force_integral, dtype=float))

    def initialize_gains(self, s, plan) -> dict:
        targets = self._targets
        Lambda = self.task_inertia(s)
        Lambda_C = np.diag(self._R6.T @ Lambda @ self._R6)
        K_p = targets.stiffness / Lambda_C
        K_d = task_damping(s, targets, self._R6, Lambda) / Lambda_C
        K_n, D_n = posture_gains(s, targets, self._r)
        return {"K_p": K_p, "K_d": K_d, "K_n": K_n, "D_n": D_n}

    def initialize_extra_states(self, s, plan) -> dict:
        return {"force_integral": np.zeros(TASK_DIM)}

    def law(self, s, plan, gains, states) -> tuple:
        Omega = self.in_world(plan.S)
        Omega_bar = np.eye(TASK_DIM) - Omega
        e, e_dot = self.pose_error(plan.X_d, s.X), plan.Xdot_d - s.Xdot
        a = Omega @ (plan.Xddot_d + self.in_world(gains["K_p"]) @ e
                     + self.in_world(gains["K_d"]) @ e_dot)
        force_error = plan.F_d - plan.F_e
        integral = states["force_integral"]
        touching = np.abs(Omega_bar @ plan.F_e) > CONTACT_FORCE
        integral = integral + np.where(touching, Omega_bar @ force_error, 0.0) * self._T
        F_f = Omega_bar @ (plan.F_d + self._K_f @ force_error + self._K_fi @ integral
                           - self._B_d @ s.Xdot)
        Lambda = self.task_inertia(s)
        N = self.null_space_projector(s, Lambda)
        tau = s.J.T @ (Lambda @ (a - s.Jdot_v) + F_f) + s.c + s.g \
            - self._targets.joint_damping * s.v + posture_torque(s, plan.z_d, gains["K_n"], gains["D_n"], N)
        return tau, {"force_integral": integral}
