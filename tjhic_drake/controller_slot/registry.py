"""The controllers a scenario can put in the slot (``controller.kind``): one line each.

Each entry is a kind's name, its configuration section (the scenario field
``controller.<kind>``; None when the kind has none beyond the slot's own fields) and its
factory, of the slot's one signature (tjhic_drake.controller_slot.contract)::

    factory(arm, config, task, desired_force, R_WC) -> Diagram

with ``config`` the scenario's resolved ControllerConfig. A new controller is one file
(its factory, built on contract.add_plan_and_limits) and one line here; its section,
if it has one, becomes a field of ControllerConfig by itself (controller_config.py).
"""

import typing

from pydrake.systems.framework import Diagram

from tjhic_drake.baselines.baseline_config import (
    CartesianImpedanceConfig,
    OperationalSpaceConfig,
    RaibertCraigConfig,
)
from tjhic_drake.baselines.cartesian_impedance import CartesianImpedanceController
from tjhic_drake.baselines.operational_space import OperationalSpaceController
from tjhic_drake.baselines.raibert_craig import RaibertCraigController
from tjhic_drake.controller_slot.baseline_controller import baseline_factory
from tjhic_drake.controller_slot.gravity_compensation import (
    make_gravity_compensation_controller,
)
from tjhic_drake.controller_slot.tjhic_controller import make_tjhic_controller


class ControllerKind(typing.NamedTuple):
    """A registry entry: the kind's configuration section (a dataclass, or None) and
    its factory; ``controls_force``: whether it takes measured_wrench and F_d."""

    section: typing.Optional[type]
    factory: typing.Callable[..., Diagram]
    controls_force: bool = True


#: kind → its entry; the first is the default (the paper's).
CONTROLLERS: typing.Dict[str, ControllerKind] = {
    "tjhic": ControllerKind(None, make_tjhic_controller),
    "raibert_craig": ControllerKind(RaibertCraigConfig, baseline_factory(
        RaibertCraigController.from_controller_config, "Raibert-Craig")),
    "osc": ControllerKind(OperationalSpaceConfig, baseline_factory(
        OperationalSpaceController.from_controller_config, "OSC")),
    "impedance": ControllerKind(CartesianImpedanceConfig, baseline_factory(
        CartesianImpedanceController.from_controller_config, "impedance")),
    "gravity_compensation": ControllerKind(None, make_gravity_compensation_controller,
                                           controls_force=False),
}

def make_controller(arm, config, task, desired_force: float, R_WC,
                    surface=None) -> Diagram:
    """The controller ``config.kind`` names (config: a ControllerConfig, validated), by
    its registered factory; ``surface`` (a SurfaceGeometry) goes to a kind that takes
    it (TJ-HIC: a raster, the moving task frame) when given."""
    extra = {} if surface is None else {"surface": surface}
    return CONTROLLERS[config.kind].factory(arm, config, task, desired_force, R_WC,
                                            **extra)
