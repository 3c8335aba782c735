"""The F_d slider of a live run: Meshcat's slider → the CTGM's force changes."""

import numpy as np
from pydrake.geometry import Meshcat

from tjhic_drake.controller.ctgm import ForceProfile, TaskConfig
from tjhic_drake.run.live.live_config import LiveConfig
from tjhic_drake.run.live.live_control import LiveControl

#: the slider's label in Meshcat's panel
FORCE_SLIDER = "F_d (N)"
#: N, the slider's step
FORCE_STEP = 0.5


#: s: knot times closer than this are one time (far below a control period)
KNOT_TIME_TOLERANCE = 1e-9


class LiveForceControl(LiveControl):
    """F_d from Meshcat's slider, as force changes the CTGM follows (TaskConfig's
    ``force_changes``: [(t, F), ...], replaced whole at each change).

    Every ``live.poll_period`` (at t_k, a control tick: live_config.poll_every) it reads
    the slider. When its value
    F* differs from the last one read, F_d is changed from two control periods on, so
    that no sample the CTGM has already written changes (it writes at t_k the one for
    t_k + T, from the changes as they were before t_k): with t_a = t_k + 2T and F_a the
    F_d of the profile so far at t_a,

        changes ← (the changes before t_a) + (t_a, F_a) + (t_a + |F* − F_a| / rate, F*)

    a ramp at ``live.force_rate`` (a change made during a ramp starts from where that
    ramp is). The slider itself keeps F* within ``live.force_limits`` (Meshcat truncates
    a value outside its range). ``user_changes`` lists every slider value read, with its
    time: what the run writes into metrics.json.

    Ports::

        (Meshcat's slider) ──▶ LiveForceControl ──▶ force_changes (abstract: a tuple of
                                                     (t, F) pairs)
    """

    def __init__(self, meshcat: Meshcat, task: TaskConfig, desired_force: float,
                 config: LiveConfig, control_period: float):
        self._meshcat = meshcat
        self._task, self._desired_force = task, desired_force
        self._rate = config.force_rate
        low, high = config.force_limits
        if FORCE_SLIDER in meshcat.GetSliderNames():
            meshcat.DeleteSlider(FORCE_SLIDER)
        first = meshcat.AddSlider(FORCE_SLIDER, low, high, FORCE_STEP,
                                  float(np.clip(desired_force, low, high)))
        super().__init__("force_changes", first, config, control_period)

    def read(self) -> float:
        return float(self._meshcat.GetSliderValue(FORCE_SLIDER))

    def changed(self, changes: tuple, last: float, t: float, value: float):
        """The force changes after the slider is read at ``t`` as ``value`` (class
        docstring), and the user's change (t, value)."""
        t_a = t + 2 * self._T
        # A ramp that ends on t_a (its end, t_a' + |ΔF|/rate, and t_a, both sums of
        # floats, may miss each other by an ulp: a CI session cut a ramp 1e-15 s short
        # of its end and recorded −15 N as −14.99999999999986) has ended: F_a is its
        # end value, and its end knot gives way to t_a's.
        ended = [point for point in changes if abs(point[0] - t_a) <= KNOT_TIME_TOLERANCE]
        f_a = float(ended[-1][1] if ended else ForceProfile(
            self._task, self._desired_force, changes).value(t_a))
        kept = tuple(point for point in changes if point[0] < t_a - KNOT_TIME_TOLERANCE)
        ramp = abs(value - f_a) / self._rate
        return (kept + ((t_a, f_a),) + (((t_a + ramp, value),) if ramp > 0 else ()),
                (t, value))
