"""Cartesian impedance control with full dynamics compensation, the way Franka-style
controllers do it (the ``impedance`` kind; CartesianImpedanceConfig).

    F = Ω (K e + D ė) + Ω̄ (F_d + K_f (F_d − F_e) + K_f,i ∫(F_d − F_e) dt − B_d Ẋ)
    τ = J_eᵀ F + c(q, q̇) + g(q) − K_v q̇ + N J_cᵀ (K_n (z_d − z) − D_n ż)

(notation: tjhic_drake/baselines/task_space_controller.py). K, D, K_v and the posture's
K_n, D_n are TJ-HIC's own by default (baseline_config.resolve_targets): each position
axis has TJ-HIC's inner-loop stiffness, and its damping is TJ-HIC's whole task damping
matrix when TJ-HIC has one (the gain rule's: Ω D Ω in W, so that the damper is right for
the control period on the arm's light axes too), else per axis. On the force axes F_d
is a feed-forward and B_d a damper; the force feedback K_f and the integral K_f,i
(in contact only, as the OSC's) are off by default, the plain impedance: no force
measured, so F_e = F_d at rest only as far as the model (g, the pad's weight) is right.
"""

import numpy as np

from tjhic_drake.baselines.baseline_config import CartesianImpedanceConfig, resolve_targets
from tjhic_drake.baselines.posture import posture_gains, posture_torque, task_damping
from tjhic_drake.baselines.task_space_controller import CONTACT_FORCE, TaskSpaceController
from tjhic_drake.task_space import TASK_DIM


class CartesianImpedanceController(TaskSpaceController):
    """The law of the module docstring."""

    gain_sizes = {"K": TASK_DIM, "D": TASK_DIM, "K_n": lambda n, r: r,
                  "D_n": lambda n, r: r}
    extra_state_sizes = {"force_integral": TASK_DIM}

    @classmethod
    def from_controller_config(cls, arm, controller, R_WC) -> "CartesianImpedanceController":
        """The law of the slot's ControllerConfig ``controller``: its impedance section
        (or the defaults), the targets completed from its TJ-HIC sections."""
        section = controller.impedance or CartesianImpedanceConfig()
        return cls(arm, resolve_targets(section.targets, controller,
                                        "controller.impedance.targets"),
                   len(controller.additional_tasks), controller.control_period, R_WC,
                   section)

    def __init__(self, arm, targets, num_tasks: int, control_period: float, R_WC,
                 config=None):
        """``targets``: the ResolvedTargets of CartesianImpedanceConfig.targets;
        ``config``: the CartesianImpedanceConfig (its force feedback; default none)."""
        self._targets = targets
        super().__init__(arm, num_tasks, control_period, R_WC)
        self._B_d = self.in_world(targets.force_damping)      # constant, in W once
        self._D_matrix = targets.damping_matrix               # in W, or None
        force_gain = [0.0] * 6 if config is None else config.force_gain
        force_integral = [0.0] * 6 if config is None else config.force_integral
        self._K_f = self.in_world(np.asarray(force_gain, dtype=float))
        self._K_fi = self.in_world(np.asarray(force_integral, dtype=float))
        self._feedback = bool(np.any(self._K_f) or np.any(self._K_fi))

    def initialize_gains(self, s, plan) -> dict:
        targets = self._targets
        D = task_damping(s, targets, self._R6, self.task_inertia(s))
        K_n, D_n = posture_gains(s, targets, self._r)
        return {"K": targets.stiffness, "D": D, "K_n": K_n, "D_n": D_n}

    def initialize_extra_states(self, s, plan) -> dict:
        return {"force_integral": np.zeros(TASK_DIM)}

    def law(self, s, plan, gains, states) -> tuple:
        Omega = self.in_world(plan.S)
        Omega_bar = np.eye(TASK_DIM) - Omega
        e, e_dot = self.pose_error(plan.X_d, s.X), plan.Xdot_d - s.Xdot
        D = (self._D_matrix if self._D_matrix is not None
             else self.in_world(gains["D"]))
        force = plan.F_d - self._B_d @ s.Xdot
        integral = states["force_integral"]
        if self._feedback:
            force_error = plan.F_d - plan.F_e
            touching = np.abs(Omega_bar @ plan.F_e) > CONTACT_FORCE
            integral = integral + np.where(touching, Omega_bar @ force_error,
                                           0.0) * self._T
            force = force + self._K_f @ force_error + self._K_fi @ integral
        F = Omega @ (self.in_world(gains["K"]) @ e + D @ Omega @ e_dot) \
            + Omega_bar @ force
        tau = s.J.T @ F + s.c + s.g - self._targets.joint_damping * s.v
        if self._r:                            # the posture, in J_e's null space
            N = self.null_space_projector(s, self.task_inertia(s))
            tau = tau + posture_torque(s, plan.z_d, gains["K_n"], gains["D_n"], N)
        return tau, {"force_integral": integral}
