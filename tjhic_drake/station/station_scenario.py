"""What the station is built from, and nothing of the run: the plant, the scene, the arm,
the station's parts, the surface and where the arm starts. make_station takes only this;
the run's scenario (tjhic_drake.run.scenario.Scenario, the YAML a user writes) hands it
over with ``Scenario.station_scenario()``, and the checks that need both the station and
the task (the pad's force range, the start against the arm) live in
tjhic_drake.run.checks.
"""

import dataclasses as dc
import typing

from pydrake.multibody.parsing import ModelDirective
from pydrake.multibody.plant import MultibodyPlantConfig

from tjhic_drake.arms import ArmConfig
from tjhic_drake.station.contact_model import SurfaceConfig
from tjhic_drake.station.station_config import StationConfig


@dc.dataclass(frozen=True)
class StationScenario:
    """The station's part of a scenario (validated with it: Scenario.validate).

    Attributes:
        plant_config: Drake's MultibodyPlantConfig (time step, hydroelastic contact).
        directives: the model directives of the scene.
        arm: the arm when it is not in ``directives`` (None: they hold it).
        station: which model instance, bodies and frames play which role, and the
            hardware's own models (sensor, joint friction, actuation delay).
        surface: the surface's stiffness, friction, dissipation, placement.
        initial_position: rad, the arm's joint positions at t = 0 (empty: the model's
            defaults).
    """

    plant_config: MultibodyPlantConfig
    directives: typing.List[ModelDirective]
    arm: typing.Optional[ArmConfig]
    station: StationConfig
    surface: SurfaceConfig
    initial_position: typing.List[float]
