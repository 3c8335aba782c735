"""The hardware path's settings (scenario field ``hardware``): which driver's messages,
on which LCM channels, the station's driver watchdog, and the safety layer's limits
(docs/hardware.md)."""

import dataclasses as dc
import typing

from tjhic_drake.errors import config_error
from tjhic_drake.validation import (
    require_nonnegative,
    require_one_of,
    require_positive,
    require_vector,
)

#: The driver message sets (tjhic_drake.hardware.drivers).
DRIVERS = ("panda", "iiwa")


@dc.dataclass
class SafetyConfig:
    """The limits the safety layer enforces between the controller and the command
    sender, as a real driver or libfranka does (scenario field ``hardware.safety``). A
    breach stops the run cleanly: the command is made safe (zero torque: the driver's
    own gravity compensation holds the arm) and then no longer sent, so the driver's
    watchdog holds the brakes; the reason goes to metrics.json and every output is kept.

    Attributes:
        torque_limit: N·m per joint, the largest commanded torque (what the driver
            receives); empty: the arm's effort limits.
        torque_rate_limit: N·m/s, the largest change of any joint's commanded torque
            per second (libfranka's limit, 1000).
        position_margin: rad, how close a joint may come to a position limit.
        velocity_limit: rad/s per joint; empty: the arm model's velocity limits.
        force_limit: N, the largest force the wrist sensor may read (|f|).
        message_timeout_periods: a status or sensor message missing for more than this
            many control periods stops the run.
        start_tolerance: rad, the controller refuses to engage while any joint is
            farther than this from the scenario's initial_position.
    """

    torque_limit: typing.List[float] = dc.field(default_factory=list)
    torque_rate_limit: float = 1000.0
    position_margin: float = 0.02
    velocity_limit: typing.List[float] = dc.field(default_factory=list)
    force_limit: float = 100.0
    message_timeout_periods: int = 3
    start_tolerance: float = 0.05

    def validate(self, field: str) -> None:
        require_vector(f"{field}.torque_limit", self.torque_limit, positive=True,
                       what="N·m, one per joint (empty: the arm's effort limits)")
        require_positive(f"{field}.torque_rate_limit", self.torque_rate_limit, "N·m/s",
                         1000.0)
        require_nonnegative(f"{field}.position_margin", self.position_margin, "rad")
        require_vector(f"{field}.velocity_limit", self.velocity_limit, positive=True,
                       what="rad/s, one per joint (empty: the model's velocity limits)")
        require_positive(f"{field}.force_limit", self.force_limit, "N", 100.0)
        if not (isinstance(self.message_timeout_periods, int)
                and self.message_timeout_periods >= 1):
            raise config_error(f"{field}.message_timeout_periods",
                               self.message_timeout_periods,
                               "must be a whole number of control periods >= 1, e.g. 3")
        require_positive(f"{field}.start_tolerance", self.start_tolerance, "rad", 0.05)


@dc.dataclass
class HardwareConfig:
    """The hardware path (scenario field ``hardware``): scripts/serve_station.py and
    scripts/run_controller.py (docs/hardware.md).

    Attributes:
        driver: the message set: ``panda`` (drake-franka-driver in torque mode:
            lcmt_panda_status / lcmt_panda_command) or ``iiwa`` (drake-iiwa-driver with
            joint_torque: lcmt_iiwa_status / lcmt_iiwa_command). Any arm uses it with
            its own number of joints (REDIESTRO the panda set with 7).
        lcm_url: the LCM bus ("" : Drake's default, or $LCM_DEFAULT_URL); the scripts'
            --lcm overrides it.
        status_channel, command_channel: "" : the driver's own (PANDA_STATUS and
            PANDA_COMMAND, or IIWA_STATUS and IIWA_COMMAND).
        force_torque_channel: the wrist sensor's lcmt_force_torque (F_e in W about E,
            N and N·m).
        driver_compensates_gravity: the driver adds the arm's gravity torque to every
            command (the Franka's and the iiwa's torque interfaces do): the controller
            sends its torque less its own model's g(q), and the simulated station adds
            the true g(q).
        command_timeout: s, the station's driver watchdog: with no command for this
            long the arm is stopped (brakes held) and the stop is logged. The arm is on
            its brakes until the first command comes.
        wait_for_messages: s, how long the controller waits for the first status and
            sensor messages before refusing to engage.
        safety: the safety layer's limits (SafetyConfig).
    """

    driver: str = "panda"
    lcm_url: str = ""
    status_channel: str = ""
    command_channel: str = ""
    force_torque_channel: str = "WRIST_FORCE_TORQUE"
    driver_compensates_gravity: bool = True
    command_timeout: float = 0.05
    wait_for_messages: float = 10.0
    safety: SafetyConfig = dc.field(default_factory=SafetyConfig)

    def validate(self, field: str) -> None:
        require_one_of(f"{field}.driver", self.driver, DRIVERS)
        if not self.force_torque_channel:
            raise config_error(f"{field}.force_torque_channel", self.force_torque_channel,
                               "must name an LCM channel, e.g. WRIST_FORCE_TORQUE")
        require_positive(f"{field}.command_timeout", self.command_timeout, "s", 0.05)
        require_positive(f"{field}.wait_for_messages", self.wait_for_messages, "s", 10.0)
        self.safety.validate(f"{field}.safety")
