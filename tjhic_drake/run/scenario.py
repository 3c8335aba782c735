"""A run of the station, described as data: the :class:`Scenario` dataclass.

Scenarios are YAML (``*.scenario.yaml``), read with Drake's ``yaml_load_typed`` so that every
field is type-checked and a misspelled field is an error. A scenario file may hold several
named scenarios (top-level keys); ``--scenario_name`` picks one, and ``--scenario_text``
overrides fields of it, as in Drake's hardware_sim example::

    python3 diagrams/hold_home.py --scenario_file diagrams/hold_home.scenario.yaml \\
        --scenario_name hold_home --scenario_text "{surface: {stiffness: 3000}}"

Loading is where a scenario is validated, once: every field's type (Drake's
yaml_load_typed), then every value and every rule between fields (Scenario.validate, with
the helpers of tjhic_drake.validation). Fields that have moved get an error naming their
new place (MOVED_FIELDS).
"""


import dataclasses as dc
import typing
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load, yaml_load_typed
from pydrake.multibody.parsing import ModelDirective
from pydrake.multibody.plant import MultibodyPlantConfig

from tjhic_drake.controller import ControllerConfig
from tjhic_drake.controller.ctgm import TaskConfig
from tjhic_drake.errors import ConfigurationError, config_error
from tjhic_drake.run.figures import FigureSpec
from tjhic_drake.run.watchdog import WatchdogConfig
from tjhic_drake.station import StationConfig
from tjhic_drake.station.contact_model import SurfaceConfig
from tjhic_drake.validation import (
    require_multiple,
    require_one_of,
    require_positive,
    require_vector,
)


def _default_plant_config() -> MultibodyPlantConfig:
    """1 ms steps, hydroelastic contact, and Drake's "similar" discrete approximation: with
    "sap" the normal force chatters (±6 N at 30 kN/m) while the pad slides on stiff
    surfaces, which "similar" and "lagged" do not (scripts/robustness.py, docs)."""
    return MultibodyPlantConfig(
        time_step=0.001,
        contact_model="hydroelastic",
        discrete_contact_approximation="similar",
    )


@dc.dataclass
class VisualizationOptions:
    """Meshcat visualization and recording (scenario field ``visualization``).

    Attributes:
        enabled: add Meshcat visualizers at all (off for batch studies and tests).
        publish_period: s, visualization update period (also the recording's frame period).
        show_contact: draw contact forces (Drake's ContactVisualizer).
        record: record the run into an animation written as a self-contained HTML file.
    """

    enabled: bool = True
    publish_period: float = 1.0 / 32
    show_contact: bool = True
    record: bool = True

    def validate(self, field: str) -> None:
        require_positive(f"{field}.publish_period", self.publish_period, "s", 1 / 32)


@dc.dataclass
class LoggingConfig:
    """Signal logging (scenario field ``logging``).

    Attributes:
        period: s, sample period of every logged signal (Drake's LogVectorOutput).
    """

    period: float = 0.01

    def validate(self, field: str) -> None:
        require_positive(f"{field}.period", self.period, "s", 0.01)


@dc.dataclass
class Scenario:
    """Everything that defines a run.

    Attributes:
        simulation_duration: s, simulated time of the run.
        desired_force: N, F_d along the surface normal (task.force_direction); negative
            presses down, as in the paper (−20 N).
        plant_config: Drake's MultibodyPlantConfig: time step (s), contact model
            ("hydroelastic" for this project), discrete contact approximation ("sap",
            "similar" or "lagged").
        directives: Drake model directives composing the scene: the arm, its tool, the
            table, and the welds between them. URLs ``package://tjhic_drake/...`` resolve to
            the project's ``models/`` folder.
        station: which model instance, bodies and frames play which role.
        initial_position: rad, the arm's joint positions at t = 0, in joint order (empty:
            the model's defaults, all zero).
        surface: the surface's effective contact stiffness (N/m), friction, dissipation,
            and an optional height offset.
        task: the desired path, the force profile and the selection S(t) (the CTGM's).
        controller: the TJ-HIC modules' configuration.
        visualization: Meshcat options.
        logging: signal logging.
        figures: the paper's figures this run redraws (figures.FigureSpec).
        watchdog: the limits beyond which a run is stopped as "aborted".
    """

    simulation_duration: float = 1.0
    desired_force: float = -20.0
    plant_config: MultibodyPlantConfig = dc.field(default_factory=_default_plant_config)
    directives: typing.List[ModelDirective] = dc.field(default_factory=list)
    station: StationConfig = dc.field(default_factory=StationConfig)
    initial_position: typing.List[float] = dc.field(default_factory=list)
    surface: SurfaceConfig = dc.field(default_factory=SurfaceConfig)
    task: TaskConfig = dc.field(default_factory=TaskConfig)
    controller: ControllerConfig = dc.field(default_factory=ControllerConfig)
    visualization: VisualizationOptions = dc.field(default_factory=VisualizationOptions)
    logging: LoggingConfig = dc.field(default_factory=LoggingConfig)
    figures: typing.List[FigureSpec] = dc.field(default_factory=list)
    watchdog: WatchdogConfig = dc.field(default_factory=WatchdogConfig)

    def validate(self) -> None:
        """Checks every field, and every rule between fields, that can be checked
        without building the arm's model; raises ConfigurationError naming the field,
        the value and what would be valid. (What needs the model, such as joint counts
        and limits, is checked by tjhic_drake.run.checks before anything runs.)"""
        require_positive("simulation_duration", self.simulation_duration, "s")
        if not self.desired_force < 0:
            raise config_error(
                "desired_force", self.desired_force, "must be negative: F_d is the force "
                "the pad exerts on the surface along its outward normal "
                "(task.force_direction), so pressing down is negative, e.g. -20 (a "
                "positive value would pull away from the surface)")
        plant = self.plant_config
        h = require_positive("plant_config.time_step", plant.time_step, "s: this project "
                             "needs a discrete plant", 0.001)
        require_one_of("plant_config.contact_model", plant.contact_model,
                       ("hydroelastic", "hydroelastic_with_fallback"))
        require_one_of("plant_config.discrete_contact_approximation",
                       plant.discrete_contact_approximation, ("sap", "similar", "lagged"))
        if not self.directives:
            raise config_error("directives", [], "must compose a scene (the arm, its "
                               "tool and the table); see models/surface_cleaning.dmd.yaml")
        self.station.validate("station")
        require_vector("initial_position", self.initial_position,
                       what="joint angles in rad (empty: the model's defaults)")
        self.surface.validate("surface")
        self.task.validate("task", self.desired_force)
        breakpoints = [force for _, force in self.task.force_breakpoints]
        if breakpoints and max(breakpoints) > 0:
            raise config_error("task.force_breakpoints", self.task.force_breakpoints,
                               "must not pull away from the surface: every F must be <= 0")
        self.controller.validate("controller")
        require_multiple("controller.control_period", self.controller.control_period, h,
                         "plant_config.time_step")
        require_multiple("station.force_sensor.sample_period",
                         self.station.force_sensor.sample_period, h,
                         "plant_config.time_step")
        self.visualization.validate("visualization")
        self.logging.validate("logging")
        for i, figure in enumerate(self.figures):
            figure.validate(f"figures[{i}]")
        self.watchdog.validate("watchdog")


#: Fields that have moved, as (old path, new path or None if removed, why).
MOVED_FIELDS = (
    ("controller.force_sensor", "station.force_sensor",
     "the wrist sensor is hardware, part of the station"),
    ("station.force_sensor.noise_seed", None,
     "it never had an effect: the noise's seed is fixed, so runs repeat exactly"),
)


def _check_moved_fields(data, where: str) -> None:
    """A ConfigurationError for the first field of MOVED_FIELDS found in ``data`` (the
    untyped YAML of a scenario)."""
    if not isinstance(data, dict):
        return
    for old, new, why in MOVED_FIELDS:
        node = data
        for key in old.split("."):
            node = node.get(key) if isinstance(node, dict) else None
            if node is None:
                break
        else:
            if new is None:
                message = f"{old} ({where}): has been removed ({why}); delete it"
            else:
                message = (f"{old} ({where}): has moved to {new} ({why}); write it "
                           f"there")
            raise ConfigurationError(old, message)


def load_scenario(
    filename: "str | Path | None" = None,
    scenario_name: "str | None" = None,
    scenario_text: str = "{}",
    schema: type = Scenario,
):
    """Reads a scenario: defaults, then the named scenario of ``filename`` (if given),
    then the fields in ``scenario_text`` (YAML) on top. Unknown or misspelled fields
    raise ConfigurationError.

    A file holds named scenarios (top-level keys), or one scenario's fields at the top
    level (as run.outputs writes scenario.yaml); ``scenario_name`` may be left out when the
    file holds a single named scenario, and is ignored for a file of bare fields."""
    scenario = schema()
    scenario_text = scenario_text if scenario_text.strip() else "{}"
    try:
        if filename is not None:
            data = yaml_load(filename=str(filename))
            scenario_name = _child_name(data, scenario_name, schema, filename)
            _check_moved_fields(data.get(scenario_name, data) if scenario_name else data,
                                str(filename))
        _check_moved_fields(yaml_load(data=scenario_text), "--scenario_text")
        if filename is not None:
            scenario = yaml_load_typed(
                schema=schema, filename=str(filename), child_name=scenario_name,
                defaults=scenario)
        scenario = yaml_load_typed(schema=schema, data=scenario_text, defaults=scenario)
    except ConfigurationError:
        raise
    except (RuntimeError, ValueError, TypeError, AssertionError, OSError,
            yaml.YAMLError) as e:
        where = f"{filename}" + (f" [{scenario_name}]" if scenario_name else "")
        raise ConfigurationError(
            "scenario", f"cannot read the scenario ({where}; --scenario_text "
            f"{scenario_text!r}): {e}") from None
    scenario.validate()
    return scenario


def _child_name(data, name, schema, filename):
    """The key of ``data`` to read (None: the file's top level is the scenario)."""
    if not isinstance(data, dict):
        return name
    fields = {field.name for field in dc.fields(schema)}
    if data and set(data) <= fields:
        return None                       # a bare scenario, e.g. a run's scenario.yaml
    names = sorted(data)
    if name is None and len(names) == 1:
        return names[0]
    if name is None or name not in data:
        raise ConfigurationError(
            "--scenario_name", f"--scenario_name = {name!r}: {filename} holds the "
            f"scenarios {', '.join(names)}; name one of them")
    return name


def apply_overrides(scenario, scenario_text: str):
    """A copy of ``scenario`` with the fields of ``scenario_text`` (YAML) on top, validated;
    nested fields merge, so successive overrides compose."""
    try:
        _check_moved_fields(yaml_load(data=scenario_text), "overrides")
        scenario = yaml_load_typed(schema=type(scenario), data=scenario_text,
                                   defaults=scenario)
    except ConfigurationError:
        raise
    except (RuntimeError, ValueError, TypeError, AssertionError, OSError,
            yaml.YAMLError) as e:
        raise ConfigurationError(
            "scenario", f"cannot apply the scenario overrides {scenario_text!r}: "
            f"{e}") from None
    scenario.validate()
    return scenario


def dump_scenario(scenario, filename: "str | Path") -> None:
    """Writes the fully resolved scenario, so the run can be repeated exactly."""
    yaml_dump_typed(scenario, filename=str(filename))
