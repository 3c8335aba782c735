"""The scenario's ``live`` section: what a live run's controls may do."""

import dataclasses as dc
import typing

from tjhic_drake.errors import config_error
from tjhic_drake.validation import require_positive, require_vector


@dc.dataclass
class LiveConfig:
    """A live run's controls (scenario field ``live``; used only with ``--live``).

    Attributes:
        force_limits: [lowest, highest] N, the F_d slider's range (F_d along the
            surface normal, negative pressing: [-40, 0] by default); the slider cannot
            be set outside it.
        force_rate: N/s, how fast F_d follows the slider (a ramp, as the paper's
            F_d steps are too sharp for a real arm).
        target_range: m, the target sliders' range along the task frame's x and y
            (± this, from the path's last pose).
        yaw_range: degrees, the yaw slider's range about the surface normal (±).
        target_speed: m/s, and yaw_rate: degrees/s, how fast the desired pose goes
            to a new target (a minimum-jerk move taking the longer of the two).
        poll_period: s between two reads of the page's controls, at least; a live
            run reads them every whole number of control periods nearest to it
            (poll_every).
    """

    force_limits: typing.List[float] = dc.field(default_factory=lambda: [-40.0, 0.0])
    force_rate: float = 20.0
    target_range: float = 0.1
    yaw_range: float = 45.0
    target_speed: float = 0.02
    yaw_rate: float = 15.0
    poll_period: float = 0.05

    def validate(self, field: str) -> None:
        low, high = require_vector(f"{field}.force_limits", self.force_limits, 2,
                                   what="numbers [lowest, highest] in N")
        if not low < high <= 0:
            raise config_error(f"{field}.force_limits", self.force_limits,
                               "must be [lowest, highest] with lowest < highest <= 0 N "
                               "(F_d presses: negative), e.g. [-40, 0]")
        require_positive(f"{field}.force_rate", self.force_rate, "N/s", 20.0)
        require_positive(f"{field}.target_range", self.target_range, "m", 0.1)
        if not self.yaw_range < 180:
            raise config_error(f"{field}.yaw_range", self.yaw_range,
                               "must be below 180 degrees")
        require_positive(f"{field}.yaw_range", self.yaw_range, "degrees", 45.0)
        require_positive(f"{field}.target_speed", self.target_speed, "m/s", 0.02)
        require_positive(f"{field}.yaw_rate", self.yaw_rate, "degrees/s", 15.0)
        require_positive(f"{field}.poll_period", self.poll_period, "s", 0.05)


def poll_every(config: LiveConfig, control_period: float) -> float:
    """s between two reads of the page's controls: the whole number of control periods
    nearest ``config.poll_period``, at least one (the slider's change must start on a
    control tick)."""
    return control_period * max(1, round(config.poll_period / control_period))
