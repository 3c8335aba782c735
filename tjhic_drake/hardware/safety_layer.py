"""The safety layer between a controller and the driver's command sender: the limits a
real driver or libfranka enforces (hardware.safety, SafetyConfig).

At every control tick, with the torque about to be sent τ_k (what the driver receives:
the controller's torque, less its g(q) when the driver compensates gravity), the
previous tick's τ_{k−1}, the measured state (q, q̇) and wrench F_e, a breach is the
first of

    |τ_k,j| > torque_limit_j                         the torque limit
    |τ_k,j − τ_{k−1},j| > torque_rate_limit · T      the torque-rate limit
    q_j < q_lower,j + margin  or  q_j > q_upper,j − margin
    |q̇_j| > velocity_limit_j
    |f| > force_limit                                 f the wrench's force part

Once it has breached, the ``torque`` output is zero (the safe command: a driver that
compensates gravity then just holds the arm against it) and ``breach`` says why; the
run's loop (tjhic_drake.hardware.controller_client) sends that command once and stops.
The loop also ``disengage``s it when it stops for any other reason: the output is then
zero for good (a discrete state of its Context).
(Messages that stop coming are the loop's to see, not this system's.)

Ports::

    torque (n), estimated_state (2n), measured_wrench (6) ──▶ SafetyLayer ──▶ torque (n),
                                                                             breach (str)
"""

import numpy as np
from pydrake.common.value import AbstractValue

from tjhic_drake import kernels
from tjhic_drake.leaf_system import PythonLeafSystem


class SafetyLayer(PythonLeafSystem):
    """The checks of the module docstring, at the control period T."""

    def __init__(self, control_period: float, torque_limit: np.ndarray,
                 torque_rate_limit: float, position_lower: np.ndarray,
                 position_upper: np.ndarray, position_margin: float,
                 velocity_limit: np.ndarray, force_limit: float):
        super().__init__()
        n = len(torque_limit)
        assert control_period > 0 and len(position_lower) == len(position_upper) == n
        self._n = n
        self._T = control_period
        self._torque_limit = np.asarray(torque_limit, dtype=float)
        self._rate = torque_rate_limit
        self._lower = np.asarray(position_lower, dtype=float) + position_margin
        self._upper = np.asarray(position_upper, dtype=float) - position_margin
        self._velocity_limit = np.asarray(velocity_limit, dtype=float)
        self._force_limit = force_limit
        self._rate_step = torque_rate_limit * control_period * (1 + 1e-9)
        self._torque = self.DeclareVectorInputPort("torque", n)
        self._state = self.DeclareVectorInputPort("estimated_state", 2 * n)
        self._wrench = self.DeclareVectorInputPort("measured_wrench", 6)
        self._previous = self.DeclareDiscreteState(n)
        self._engaged = self.DeclareDiscreteState(np.ones(1))
        self.DeclarePeriodicDiscreteUpdateEvent(control_period, 0.0, self._remember)
        self.DeclareInitializationDiscreteUpdateEvent(self._remember)
        self.DeclareVectorOutputPort("torque", n, self._calc_torque)
        self._breach_port = self.DeclareAbstractOutputPort(
            "breach", lambda: AbstractValue.Make(""), self._calc_breach)

    def _remember(self, context, discrete_state) -> None:
        # At tick k the input is still the command sent at tick k − 1 (the controller's
        # held torque updates in the same discrete phase): the previous command.
        discrete_state.set_value(self._previous, self._torque.Eval(context))

    def breach(self, context) -> str:
        """"" or why the command may not be sent (module docstring)."""
        return self._breach_port.Eval(context)

    def _calc_breach(self, context, output) -> None:
        # The fast path is one compiled test of every limit (kernels; NaN fails it);
        # only a breach spells out which.
        tau = self._torque.Eval(context)
        x = self._state.Eval(context)
        wrench = self._wrench.Eval(context)
        previous = context.get_discrete_state(self._previous).value()
        if kernels.within_safety_limits(tau, previous, x, wrench, self._torque_limit,
                                        self._rate_step, self._lower, self._upper,
                                        self._velocity_limit, self._force_limit):
            output.set_value("")
            return
        n = self._n
        f = wrench[:3]
        output.set_value(self._why(context, tau, np.abs(tau - previous), x[:n], x[n:],
                                   float(np.sqrt(f @ f))))

    def _why(self, context, tau, rate, q, v, force) -> str:
        checks = (
            (~(np.abs(tau) <= self._torque_limit),
             lambda j: f"joint {j + 1}'s torque command {tau[j]:.2f} N·m exceeds "
                       f"hardware.safety.torque_limit ({self._torque_limit[j]:g} N·m)"),
            (~(rate <= self._rate_step),
             lambda j: f"joint {j + 1}'s torque command changed by "
                       f"{rate[j] / self._T:.0f} N·m/s, above "
                       f"hardware.safety.torque_rate_limit ({self._rate:g} N·m/s)"),
            (~((q >= self._lower) & (q <= self._upper)),
             lambda j: f"joint {j + 1} at {q[j]:.4f} rad is within "
                       f"hardware.safety.position_margin of its limit "
                       f"[{self._lower[j]:.4f}, {self._upper[j]:.4f}] rad (margin included)"),
            (~(np.abs(v) <= self._velocity_limit),
             lambda j: f"joint {j + 1} moves at {v[j]:.3f} rad/s, above "
                       f"hardware.safety.velocity_limit ({self._velocity_limit[j]:g} rad/s)"),
        )
        at = f" at t = {context.get_time():.3f} s"
        for failed, why in checks:
            hits = np.flatnonzero(failed)
            if hits.size:
                if not np.isfinite(np.concatenate((tau, q, v))).all():
                    return f"safety: a non-finite command or measurement{at}"
                return f"safety: {why(int(hits[0]))}{at}"
        if not np.isfinite(force):
            return f"safety: a non-finite wrist force{at}"
        return (f"safety: the wrist sensor reads {force:.1f} N, above "
                f"hardware.safety.force_limit ({self._force_limit:g} N){at}")

    def disengage(self, context) -> None:
        """From now on the torque output is zero (the run's loop, when it stops)."""
        context.get_mutable_discrete_state(self._engaged).SetFromVector(np.zeros(1))

    def _calc_torque(self, context, output) -> None:
        engaged = context.get_discrete_state(self._engaged).value()[0] > 0.5
        if not engaged or self._breach_port.Eval(context):
            output.SetFromVector(np.zeros(self._n))
        else:
            output.SetFromVector(self._torque.Eval(context))
