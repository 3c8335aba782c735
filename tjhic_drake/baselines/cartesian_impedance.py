"""Cartesian impedance control with full dynamics compensation, the way Franka-style
controllers do it (the ``impedance`` kind; CartesianImpedanceConfig).

    F = Ω (K e + D ė) + Ω̄ (F_d − B_d Ẋ)
    τ = J_eᵀ F + c(q, q̇) + g(q) − K_v q̇ + N J_cᵀ (K_n (z_d − z) − D_n ż)

(notation: tjhic_drake/baselines/task_space_controller.py). K, D, K_v and the posture's
K_n, D_n are TJ-HIC's own by default (baseline_config.resolve_targets): each position
axis has TJ-HIC's inner-loop stiffness and damping. On the force axes F_d is a
feed-forward and B_d a damper: no force is measured, so F_e = F_d at rest only as far as
the model (g, the pad's weight) is right.
"""

import numpy as np

from tjhic_drake.baselines.posture import posture_gains, posture_torque, task_damping
from tjhic_drake.baselines.task_space_controller import TaskSpaceController
from tjhic_drake.task_space import TASK_DIM


class CartesianImpedanceController(TaskSpaceController):
    """The law of the module docstring."""

    gain_sizes = {"K": TASK_DIM, "D": TASK_DIM, "K_n": lambda n, r: r,
                  "D_n": lambda n, r: r}

    def __init__(self, arm, targets, num_tasks: int, control_period: float, R_WC):
        """``targets``: the ResolvedTargets of CartesianImpedanceConfig.targets."""
        self._targets = targets
        super().__init__(arm, num_tasks, control_period, R_WC)
        self._B_d = self.in_world(targets.force_damping)      # constant, in W once

    def initialize_gains(self, s, plan) -> dict:
        targets = self._targets
        D = task_damping(s, targets, self._R6, self.task_inertia(s))
        K_n, D_n = posture_gains(s, targets, self._r)
        return {"K": targets.stiffness, "D": D, "K_n": K_n, "D_n": D_n}

    def law(self, s, plan, gains, states) -> tuple:
        Omega = self.in_world(plan.S)
        Omega_bar = np.eye(TASK_DIM) - Omega
        e, e_dot = self.pose_error(plan.X_d, s.X), plan.Xdot_d - s.Xdot
        F = Omega @ (self.in_world(gains["K"]) @ e + self.in_world(gains["D"]) @ e_dot) \
            + Omega_bar @ (plan.F_d - self._B_d @ s.Xdot)
        tau = s.J.T @ F + s.c + s.g - self._targets.joint_damping * s.v
        if self._r:                            # the posture, in J_e's null space
            N = self.null_space_projector(s, self.task_inertia(s))
            tau = tau + posture_torque(s, plan.z_d, gains["K_n"], gains["D_n"], N)
        return tau, {}
