"""The target sliders of a live run: Meshcat's sliders → the CTGM's target changes."""

import math

from pydrake.geometry import Meshcat

from tjhic_drake.run.live.live_config import LiveConfig
from tjhic_drake.run.live.live_control import LiveControl

#: the sliders' labels in Meshcat's panel, and their units' scale to SI
TARGET_X, TARGET_Y, TARGET_YAW = "target x (mm)", "target y (mm)", "target yaw (deg)"
SLIDERS = ((TARGET_X, 1e-3), (TARGET_Y, 1e-3), (TARGET_YAW, 1.0))


class LiveTargetControl(LiveControl):
    """The desired pose's target from three Meshcat sliders, as target changes the
    CTGM follows (TaskConfig's ``target_changes``: [(t_start, t_end, dx, dy, dyaw)],
    replaced whole at each change).

    The sliders are the target's offset from the path's last pose: x and y along the
    task frame's axes (mm, ± ``live.target_range``), yaw about the surface normal
    (degrees, ± ``live.yaw_range``). Every ``live.poll_period`` (a control tick t_k)
    it reads them; when the offset (dx, dy, dyaw) differs from the last one read, the
    move starts at t_s = t_k + 3T, so that no pose the CTGM has already written (it
    writes X_d at t_k + T for t_k + 2T, and the next pose for t_k + 3T, from the
    changes it read then) changes, and takes

        t_end − t_s = max(|Δ(dx, dy)| / live.target_speed, |Δdyaw| / live.yaw_rate)

    measured from the last offset read. ``user_changes`` lists every offset read, with
    its time.

    Ports::

        (Meshcat's sliders) ──▶ LiveTargetControl ──▶ target_changes (abstract)
    """

    def __init__(self, meshcat: Meshcat, config: LiveConfig, control_period: float):
        self._meshcat = meshcat
        self._speed, self._yaw_rate = config.target_speed, config.yaw_rate
        ranges = {TARGET_X: 1e3 * config.target_range, TARGET_Y: 1e3 * config.target_range,
                  TARGET_YAW: config.yaw_range}
        for name, _ in SLIDERS:
            if name in meshcat.GetSliderNames():
                meshcat.DeleteSlider(name)
            meshcat.AddSlider(name, -ranges[name], ranges[name],
                              1.0 if name != TARGET_YAW else 0.5, 0.0)
        super().__init__("target_changes", (0.0, 0.0, 0.0), config, control_period)

    def read(self) -> tuple:
        """The offset (dx, dy, dyaw) in m, m, degrees."""
        return tuple(float(self._meshcat.GetSliderValue(name)) * scale
                     for name, scale in SLIDERS)

    def changed(self, changes: tuple, last: tuple, t: float, offset: tuple):
        """The target changes after the sliders are read at ``t`` as ``offset``, the
        previous offset read being ``last`` (class docstring), and the user's change
        (t, dx, dy, dyaw)."""
        t_s = t + 3 * self._T
        move = max(math.hypot(offset[0] - last[0], offset[1] - last[1]) / self._speed,
                   abs(offset[2] - last[2]) / self._yaw_rate)
        return changes + ((t_s, t_s + move, *offset),), (t, *offset)
