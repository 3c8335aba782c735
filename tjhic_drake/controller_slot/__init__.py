"""The controller's slot: the port contract every controller has (contract), the
registry of the kinds a scenario can name (registry), and the ``controller`` field that
picks one (controller_config). TJ-HIC, the paper's (tjhic_controller), is one of them."""

from tjhic_drake.controller_slot.contract import (
    DIAGNOSTICS,
    add_plan_and_limits,
    diagnostic_ports,
)
from tjhic_drake.controller_slot.controller_config import ControllerConfig
from tjhic_drake.controller_slot.registry import CONTROLLERS, ControllerKind, make_controller
from tjhic_drake.controller_slot.tjhic_controller import make_tjhic_controller

__all__ = ["CONTROLLERS", "ControllerConfig", "ControllerKind", "DIAGNOSTICS",
           "add_plan_and_limits", "diagnostic_ports", "make_controller",
           "make_tjhic_controller"]
