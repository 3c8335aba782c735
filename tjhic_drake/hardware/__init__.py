"""The hardware path: the same controller driving an arm over Drake's LCM driver
messages (drake-franka-driver's, drake-iiwa-driver's), with a safety layer, and the
simulated station standing in for the arm behind the same messages
(scripts/serve_station.py, scripts/run_controller.py; docs/hardware.md)."""

import typing

from tjhic_drake.errors import config_error

if typing.TYPE_CHECKING:
    from tjhic_drake.run.scenario import Scenario


def check_hardware_scenario(scenario: "Scenario") -> None:
    """The rule between fields a run over LCM adds (one ConfigurationError line): the
    link delays every command by one control period at least (the command that
    answers a status is applied at the driver's next tick), so station.actuation_delay,
    the delay the gain rule designs for, must be at least controller.control_period."""
    T = scenario.controller.control_period
    delay = scenario.station.actuation_delay
    if delay < T - 1e-12:
        raise config_error("station.actuation_delay", delay, (
            f"is less than one control period ({T:g} s), but over LCM every command is "
            f"applied at the driver's tick after the status it answers: set "
            f"station.actuation_delay: {T:g} (or more, for a driver with a further "
            "delay), so the gains are derived for the delay the arm has"))
