"""The force/position toggle of a live run: a Meshcat button → the CTGM's selection
changes on the surface normal."""

import numpy as np
from pydrake.geometry import Meshcat

from tjhic_drake.controller.ctgm import TaskConfig
from tjhic_drake.run.live.live_config import LiveConfig
from tjhic_drake.run.live.live_control import LiveControl

#: the button's label in Meshcat's panel
TOGGLE = "normal: force / position"


class LiveSelectionToggle(LiveControl):
    """Switches the surface normal between force and position control at each click
    of a Meshcat button, as selection changes the CTGM follows (TaskConfig's
    ``selection_changes``: [(t, mode)], mode 0 force, 1 position, replaced whole at
    each switch).

    Every ``live.poll_period`` (a control tick t_k) it counts the clicks; an odd
    number of new ones switches the normal's mode from what it is (the task's
    selection, or the last switch) at t_s = t_k + 3T, the first sample the CTGM has not
    written yet. The HICM's deviation state carries over the switch (eq. 5a with the
    new S), so the reference does not jump: switched to position, the normal axis
    goes back to X_d under the position row's impedance and F_d drops out there;
    switched back, the force row presses again. ``user_changes`` lists each switch,
    (t_s, mode).

    Ports::

        (Meshcat's button) ──▶ LiveSelectionToggle ──▶ selection_changes (abstract)
    """

    def __init__(self, meshcat: Meshcat, task: TaskConfig, config: LiveConfig,
                 control_period: float):
        self._meshcat = meshcat
        self._normal = np.flatnonzero(np.abs(np.asarray(task.force_direction)) > 0)
        self._segments = [(s.start_time, np.asarray(s.S, dtype=float))
                          for s in task.selection]
        if TOGGLE in meshcat.GetButtonNames():
            meshcat.DeleteButton(TOGGLE)
        meshcat.AddButton(TOGGLE)
        super().__init__("selection_changes", 0, config, control_period)

    def read(self) -> int:
        """The button's clicks so far."""
        return self._meshcat.GetButtonClicks(TOGGLE)

    def mode_at(self, changes: tuple, t: float) -> float:
        """The normal's mode at ``t`` (1 position, 0 force): the last switch's, else the
        task's selection there."""
        if changes and changes[-1][0] <= t:
            return changes[-1][1]
        S = [S for start, S in self._segments if start <= t][-1]
        return float(S[self._normal[0]])

    def changed(self, changes: tuple, counted: int, t: float, clicks: int):
        """An odd number of new clicks switches the mode at t + 3T (class docstring)."""
        if not (clicks - counted) % 2:
            return changes, None
        t_s = t + 3 * self._T
        switch = (t_s, 1.0 - self.mode_at(changes, t_s))
        return changes + (switch,), switch
