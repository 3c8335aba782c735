"""The watchdog: stops a run that has gone wrong, and says why.

Checked every ``period`` seconds; the first violation ends the simulation through Drake's
EventStatus.ReachedTermination, so the Simulator returns cleanly and the run's outputs
(log, metrics with status "aborted" and the reason, recording) are written as usual.
"""

import dataclasses as dc
import typing

import numpy as np
from pydrake.systems.framework import EventStatus

from tjhic_drake.errors import config_error
from tjhic_drake.leaf_system import PythonLeafSystem
from tjhic_drake.task_space import POSE_DIM
from tjhic_drake.validation import require_nonnegative, require_positive, require_vector


@dc.dataclass
class WatchdogConfig:
    """Limits of a safe run (scenario field ``watchdog``).

    Attributes:
        enabled: check at all.
        period: s between checks.
        max_contact_force: N, largest allowed |true contact force|.
        max_force_ratio: 0 (off), or the force limit scaled to the task: a run is also
            stopped once |true contact force| exceeds this many times the task's
            largest |F_d| (a pad that chatters between 0 and −67 N at F_d = −20 N stays
            under 200 N; with 3 it stops at 60 N). Touchdown on a stiff surface at the
            approach speed peaks above |F_d|: leave room for it.
        joint_limit_tolerance: rad; a joint within this of a position limit counts as
            having hit it.
        min_sigma: smallest allowed σ_min of the augmented Jacobian (full rank, eq. 11) …
        singular_duration: … for at most this long, s.
        workspace_min, workspace_max: m, the box in W the end-effector must stay in.
    """

    enabled: bool = True
    period: float = 0.02
    max_contact_force: float = 200.0
    max_force_ratio: float = 0.0
    joint_limit_tolerance: float = 1e-3
    min_sigma: float = 1e-3
    singular_duration: float = 0.1
    workspace_min: typing.List[float] = dc.field(default_factory=lambda: [-1.5, -1.5, -0.2])
    workspace_max: typing.List[float] = dc.field(default_factory=lambda: [1.5, 1.5, 2.0])

    def validate(self, field: str) -> None:
        for name in ("period", "max_contact_force", "min_sigma", "singular_duration"):
            require_positive(f"{field}.{name}", getattr(self, name))
        require_nonnegative(f"{field}.joint_limit_tolerance", self.joint_limit_tolerance,
                            "rad")
        require_nonnegative(f"{field}.max_force_ratio", self.max_force_ratio, "",
                            " (0: off)")
        low = require_vector(f"{field}.workspace_min", self.workspace_min, 3)
        high = require_vector(f"{field}.workspace_max", self.workspace_max, 3)
        if (low >= high).any():
            raise config_error(f"{field}.workspace_min/max",
                               [self.workspace_min, self.workspace_max],
                               "must be two 3-vectors with min < max on every axis")


class Watchdog(PythonLeafSystem):
    """Ends the simulation at the first of:

    * NaN or Inf in the arm's state, the commanded torque, F_e or the end-effector pose;
    * |true contact force| > max_contact_force (or max_force_ratio |F_d|, when lower);
    * a joint within joint_limit_tolerance of a position limit;
    * σ_min(J_aug) < min_sigma for longer than singular_duration;
    * the end-effector outside [workspace_min, workspace_max].

    Ports::

        state (2n), tau_command (n), F_e (6), X (12), sigma_min (1), f_contact (3)
            ──▶ watchdog
    """

    def __init__(self, config: WatchdogConfig, lower_limits: np.ndarray,
                 upper_limits: np.ndarray, largest_desired_force: float = 0.0):
        super().__init__()
        # the force limit and the field that sets it (module docstring)
        scaled = config.max_force_ratio * abs(largest_desired_force)
        if 0.0 < scaled < config.max_contact_force:
            self._max_force = scaled
            self._max_force_field = (f"watchdog.max_force_ratio = {config.max_force_ratio:g}"
                                     f" times |F_d| {abs(largest_desired_force):g} N")
        else:
            self._max_force = config.max_contact_force
            self._max_force_field = (f"watchdog.max_contact_force = "
                                     f"{config.max_contact_force} N")
        n = len(lower_limits)
        self._config = config
        self._lower = np.asarray(lower_limits, dtype=float)
        self._upper = np.asarray(upper_limits, dtype=float)
        self._n = n
        self._box_min = np.asarray(config.workspace_min, dtype=float)
        self._box_max = np.asarray(config.workspace_max, dtype=float)
        self._state = self.DeclareVectorInputPort("state", 2 * n)
        self._tau = self.DeclareVectorInputPort("tau_command", n)
        self._F_e = self.DeclareVectorInputPort("F_e", 6)
        self._X = self.DeclareVectorInputPort("X", POSE_DIM)
        self._sigma = self.DeclareVectorInputPort("sigma_min", 1)
        self._f_contact = self.DeclareVectorInputPort("f_contact", 3)
        # Time since when σ_min has been below min_sigma (NaN: it is not).
        self.DeclareDiscreteState([np.nan])
        self.DeclarePeriodicDiscreteUpdateEvent(config.period, 0.0, self._check)

    def _check(self, context, discrete_state) -> EventStatus:
        t = context.get_time()
        n = self._n
        x = self._state.Eval(context)
        for name, port in (("joint state", self._state), ("commanded torque", self._tau),
                           ("contact force F_e", self._F_e),
                           ("end-effector pose", self._X)):
            value = x if port is self._state else port.Eval(context)
            if not np.all(np.isfinite(value)):
                bad = np.flatnonzero(~np.isfinite(value))
                return self._stop(f"non-finite {name} (entries {bad.tolist()}) at "
                                  f"t = {t:.3f} s")
        force = float(np.linalg.norm(self._f_contact.Eval(context)))
        if force > self._max_force:
            return self._stop(f"contact force {force:.1f} N exceeds "
                              f"{self._max_force_field} at t = {t:.3f} s")
        q = x[:n]
        tol = self._config.joint_limit_tolerance
        hit = np.flatnonzero((q <= self._lower + tol) | (q >= self._upper - tol))
        if hit.size:
            j = int(hit[0])
            return self._stop(f"joint {j + 1} at {q[j]:.4f} rad reached its limit "
                              f"[{self._lower[j]:.4f}, {self._upper[j]:.4f}] rad at "
                              f"t = {t:.3f} s")
        p = self._X.Eval(context)[:3]
        if np.any(p < self._box_min) or np.any(p > self._box_max):
            return self._stop(f"end-effector at {np.round(p, 4).tolist()} m left the "
                              f"workspace box {self._box_min.tolist()}..."
                              f"{self._box_max.tolist()} m at t = {t:.3f} s")
        sigma = float(self._sigma.Eval(context)[0])
        since = context.get_discrete_state(0).get_value()[0]
        if sigma < self._config.min_sigma:
            if np.isnan(since):
                discrete_state.set_value([t])
            elif t - since > self._config.singular_duration:
                return self._stop(
                    f"augmented Jacobian near singular (σ_min = {sigma:.2e} < "
                    f"{self._config.min_sigma}) for {t - since:.3f} s, more than "
                    f"watchdog.singular_duration = {self._config.singular_duration} s, "
                    f"at t = {t:.3f} s")
        elif not np.isnan(since):
            discrete_state.set_value([np.nan])
        return EventStatus.Succeeded()

    def _stop(self, message: str) -> EventStatus:
        return EventStatus.ReachedTermination(self, f"watchdog: {message}")
