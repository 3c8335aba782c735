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
import math
import typing
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load, yaml_load_typed
from pydrake.multibody.parsing import ModelDirective
from pydrake.multibody.plant import MultibodyPlantConfig

from tjhic_drake.arms import SHIPPED_ARMS, ArmConfig
from tjhic_drake.arms.scene import pad_box_size
from tjhic_drake.controller.arm_model import ArmModel, make_arm_model
from tjhic_drake.controller_slot import ControllerConfig
from tjhic_drake.controller.coverage_path import check_task_on_surface
from tjhic_drake.controller.ctgm import TaskConfig
from tjhic_drake.errors import ConfigurationError, config_error, shorten
# The one import up a layer, on purpose: the user's scenario carries the hardware
# path's settings (its ``hardware`` field, a plain dataclass that imports only the
# validation helpers), so that one file describes a run in simulation and on the arm.
from tjhic_drake.hardware.hardware_config import HardwareConfig
from tjhic_drake.run.live.live_config import LiveConfig
from tjhic_drake.run.figures import FigureSpec
from tjhic_drake.run.verdict import VerdictConfig
from tjhic_drake.run.watchdog import WatchdogConfig
from tjhic_drake.station import StationConfig
from tjhic_drake.station.station_scenario import StationScenario
from tjhic_drake.station.contact_model import SurfaceConfig
from tjhic_drake.validation import (
    path_problem,
    require_all_finite,
    require_at_least,
    require_known_fields,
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
        show_contact: draw the contact force (tjhic_drake.run.force_arrow: an arrow from
            the pad into the surface, 1 cm per N, with a legend).
        record: record the run into an animation written as a self-contained HTML file.
        port: the live Meshcat server's TCP port; 0: the first free one from 7000
            (Drake's default). Runs in one process (a study's worker, a test session)
            reuse the Meshcat of a finished run, so its port.
    """

    enabled: bool = True
    publish_period: float = 1.0 / 32
    show_contact: bool = True
    record: bool = True
    port: int = 0

    def validate(self, field: str) -> None:
        require_positive(f"{field}.publish_period", self.publish_period, "s", 1 / 32)
        if not (self.port == 0 or 1024 <= self.port <= 65535):
            raise config_error(f"{field}.port", self.port, "must be 0 (the first free port "
                               "from 7000) or a TCP port from 1024 to 65535")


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
        arm: the arm, when it is not in ``directives``: a shipped arm (``rediestro``,
            ``panda``, ``ur5``) or any model file, its mount, locked joints and effort
            limits (tjhic_drake.arms.ArmConfig; docs/own_arm.md). Null: the directives
            hold the arm.
        directives: Drake model directives composing the scene: the table, and, when
            ``arm`` is null, the arm, its tool and the welds between them. URLs
            ``package://tjhic_drake/...`` resolve to the project's ``models/`` folder.
        station: which model instance, bodies and frames play which role.
        initial_position: rad, the arm's joint positions at t = 0, in joint order (empty:
            the model's defaults, all zero).
        surface: the surface's effective contact stiffness (N/m), friction, dissipation,
            an optional height offset and tilt, and which side is soft: the pad (the
            paper's) or the surface, a layer in strips of their own stiffness or a
            sphere or a cylinder (station.contact_model.SurfaceConfig,
            docs/surfaces.md).
        task: the desired path, the force profile and the selection S(t) (the CTGM's).
        controller: the TJ-HIC modules' configuration.
        visualization: Meshcat options.
        logging: signal logging.
        figures: the paper's figures this run redraws (figures.FigureSpec).
        watchdog: the limits beyond which a run is stopped as "aborted".
        hardware: the hardware path over LCM: the driver's messages and channels, the
            station's driver watchdog, the safety layer's limits (scripts/serve_station.py,
            scripts/run_controller.py; docs/hardware.md). A simulation run ignores it.
        verdict: the rules of the run's verdict (saturation, settling, chatter, torque
            headroom: tjhic_drake.run.verdict).
        live: what a live run's controls may do (``--live``: tjhic_drake.run.live); a
            run that is not live ignores it.
    """

    simulation_duration: float = 1.0
    desired_force: float = -20.0
    plant_config: MultibodyPlantConfig = dc.field(default_factory=_default_plant_config)
    arm: typing.Optional[ArmConfig] = None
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
    hardware: HardwareConfig = dc.field(default_factory=HardwareConfig)
    verdict: VerdictConfig = dc.field(default_factory=VerdictConfig)
    live: LiveConfig = dc.field(default_factory=LiveConfig)

    def arm_model(self) -> ArmModel:
        """The controller's model of this scenario's arm (controller.arm_model): the
        same directives and arm as the station's, with the controller model's masses."""
        return make_arm_model(self.directives, self.station.end_effector_frame,
                              self.controller.controller_model, self.arm,
                              self.station.robot_model)

    def station_scenario(self) -> StationScenario:
        """The station's part of this scenario: what make_station builds from."""
        return StationScenario(self.plant_config, self.directives, self.arm,
                               self.station, self.surface, self.initial_position)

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
        if self.arm is not None and self.arm.keep_collision and \
                plant.contact_model == "hydroelastic":
            # the published collision meshes have no hydroelastic properties: Drake's
            # strict hydroelastic model throws at their first contact query
            raise config_error(
                "arm.keep_collision", True, "needs plant_config.contact_model: "
                "hydroelastic_with_fallback (the arm's collision meshes have no "
                "hydroelastic properties, so strict hydroelastic contact aborts the run "
                "at their first query); set it, or leave keep_collision out")
        if not self.directives:
            raise config_error("directives", [], "must compose a scene (the arm, its "
                               "tool and the table); see models/surface_cleaning.dmd.yaml")
        robot = self.station.robot_model
        if self.arm is None and not robot:
            raise config_error(
                "station.robot_model", robot, "must name the arm's model instance in the "
                "directives (its ports are named after it), e.g. station: {robot_model: "
                "rediestro}; or give the arm as arm: {model: ...}")
        if self.arm is not None:
            self.arm.validate("arm")
            if robot in SHIPPED_ARMS and self.arm.model in SHIPPED_ARMS and \
                    robot != self.arm.model:
                raise config_error(
                    "station.robot_model", robot,
                    f"names the shipped arm {robot!r}, but arm.model is "
                    f"{self.arm.model!r}: leave station.robot_model out (the arm's model "
                    "instance is then named after it) or give it its own name")
        self.station.validate("station")
        require_vector("initial_position", self.initial_position,
                       what="joint angles in rad (empty: the model's defaults)")
        self.surface.validate("surface")
        self.task.validate("task", self.desired_force)
        for name in ("force_breakpoints", "force_changes"):
            points = getattr(self.task, name)
            if points and max(force for _, force in points) > 0:
                raise config_error(f"task.{name}", points, "must not pull away from the "
                                   "surface: every F must be <= 0")
        self.controller.validate("controller")
        check_task_on_surface(self.task, self.surface, self.controller.kind,
                              pad_box_size())
        require_multiple("controller.control_period", self.controller.control_period, h,
                         "plant_config.time_step")
        if self.station.actuation_delay > 0:
            require_multiple("station.actuation_delay", self.station.actuation_delay, h,
                             "plant_config.time_step")
        require_multiple("station.force_sensor.sample_period",
                         self.station.force_sensor.sample_period, h,
                         "plant_config.time_step")
        self.visualization.validate("visualization")
        self.logging.validate("logging")
        self.live.validate("live")
        if len(self.figures) > MAX_FIGURES:     # 3000 took 250 s to draw, deaf to signals
            raise config_error("figures", f"{len(self.figures)} figures", f"are more than "
                               f"{MAX_FIGURES}, each drawn after the run (about 0.1 s each, "
                               "while a stop signal waits); draw the rest from log.npz "
                               "(scripts/export_log.py)")
        for i, figure in enumerate(self.figures):
            figure.validate(f"figures[{i}]")
        names = [figure.name for figure in self.figures]
        for name in names:
            if names.count(name) > 1:
                raise config_error("figures[*].name", names, f"names {name!r} twice: each "
                                   "figure needs its own file name")
        self.watchdog.validate("watchdog")
        self.hardware.validate("hardware")
        self.verdict.validate("verdict")
        for period_field, period in (
                ("logging.period", self.logging.period),
                ("watchdog.period", self.watchdog.period),
                ("visualization.publish_period", self.visualization.publish_period)):
            require_at_least(period_field, period, h, "plant_config.time_step")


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


#: The most figures a run draws (Scenario.figures).
MAX_FIGURES = 50
#: The largest scenario file or --scenario_text accepted, bytes (checked before parsing).
MAX_SCENARIO_BYTES = 1_000_000
#: The most YAML nodes a scenario may expand to, aliases counted at every use (a scenario
#: has a few hundred; this bounds "billion laughs" alias bombs).
MAX_YAML_NODES = 100_000
#: libyaml's reader where PyYAML has it, for the text this package writes (ten times
#: faster on a large scenario; the user's text goes through SafeLoader, whose errors
#: the messages above are written for).
_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def read_scenario_file(filename: "str | Path", field: str = "--scenario_file",
                       fix: str = "give the path of a YAML scenario file, e.g. "
                                  "diagrams/hold_home.scenario.yaml") -> str:
    """The text of a scenario file; ConfigurationError (``field``, ending with ``fix``)
    if it is missing, a folder, unreadable, not UTF-8 text, or larger than
    MAX_SCENARIO_BYTES. A leading "~" is the home folder, as a shell reads it."""
    path = Path(filename).expanduser()
    problem = path_problem(path)
    if problem:
        raise ConfigurationError(field, f"{field} = '{path}': {problem}; {fix}")
    try:
        size = path.stat().st_size
        if size > MAX_SCENARIO_BYTES:
            what = field.lstrip("-").split(".")[-1].replace("_", " ")   # scenario file, ...
            raise ConfigurationError(
                field, f"{field} = '{path}': is {size:,} bytes; a {what} may be at most "
                f"{MAX_SCENARIO_BYTES:,} bytes (is it the right file?)")
        with open(path, "rb") as f:
            raw = f.read(MAX_SCENARIO_BYTES + 1)
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigurationError(field, f"{field} = '{path}': is not a text (UTF-8) file; "
                                 f"{fix}") from None
    except OSError as e:
        raise ConfigurationError(field, f"{field} = '{path}': cannot be read "
                                 f"({e.strerror or e}); {fix}") from None


def parse_scenario_yaml(text: str, where: str):
    """The untyped YAML data of ``text`` (from ``where``: a file name or --scenario_text),
    after bounding its size and its alias expansion; ConfigurationError (field
    ``where``) naming the line and column of a syntax error."""
    if len(text.encode("utf-8")) > MAX_SCENARIO_BYTES:
        raise ConfigurationError(where, f"{where}: is {len(text.encode('utf-8')):,} bytes; "
                                 f"a scenario may be at most {MAX_SCENARIO_BYTES:,} bytes")
    try:
        data = _parse_with_libyaml(text, where)
    except ConfigurationError:
        raise
    except Exception:  # noqa: BLE001 -- a text libyaml refuses: told by the reader below
        data = _parse_with_safe_loader(text, where)
    if not isinstance(data, dict):
        raise ConfigurationError(where, f"{where}: is not a scenario: its top level must be "
                                 f"a mapping of fields (or of named scenarios), not "
                                 f"{type(data).__name__}")
    return data


class _LibyamlLoader(_YAML_LOADER):
    """libyaml's reader with Drake's reading of a tagged mapping (pydrake's
    yaml_load_data: the mapping plus its tag as ``_tag``)."""


_LibyamlLoader.add_multi_constructor(
    "", lambda loader, tag, node: {**loader.construct_mapping(node), "_tag": tag})


def _parse_with_libyaml(text: str, where: str):
    """What Drake's yaml_load reads from ``text`` (root keys starting with ``_`` left
    out), parsed once by libyaml, its nodes counted on the way (five times faster than
    Python's reader, which reads a valid scenario three times). A text it refuses is
    read again by _parse_with_safe_loader, whose errors the messages are written for."""
    loader = _LibyamlLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _count_nodes(node, where)
        data = loader.construct_document(node)
    finally:
        loader.dispose()
    if isinstance(data, dict):
        data = {key: value for key, value in data.items()
                if not (isinstance(key, str) and key.startswith("_"))}
    return data


def _parse_with_safe_loader(text: str, where: str):
    """The untyped data of ``text`` by Python's SafeLoader and Drake's yaml_load, its
    syntax errors told with their line and column."""
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        if node is not None:
            _count_nodes(node, where)
        data = yaml_load(data=text) if node is not None else None
    except ConfigurationError:
        raise
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        at = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        raise ConfigurationError(where, f"{where}: is not valid YAML ({at}"
                                 f"{e.problem or e.context})") from None
    except RecursionError:
        raise ConfigurationError(where, f"{where}: nests deeper than the YAML reader "
                                 "follows; a scenario is a few levels deep") from None
    except (yaml.YAMLError, ValueError, TypeError) as e:
        raise ConfigurationError(where, f"{where}: is not valid YAML "
                                 f"({type(e).__name__}: {e})") from None
    return data


class _TooManyNodes(Exception):
    pass


def _count_nodes(root, where: "str | None") -> int:
    """The number of nodes ``root`` expands to, every alias counted at each use (aliases
    share node objects, so counts are memoized). Past MAX_YAML_NODES it stops counting
    with a ConfigurationError (field ``where``); with ``where`` None (a text this package
    wrote, without aliases) it counts them all."""
    counts: dict = {}
    active: set = set()

    def count(node) -> int:
        key = id(node)
        if key in counts:
            return counts[key]
        if key in active:
            raise ConfigurationError(where, f"{where}: has a YAML alias that refers to "
                                     "itself; a scenario must be a finite tree")
        active.add(key)
        total = 1
        if isinstance(node, yaml.MappingNode):
            children = [child for pair in node.value for child in pair]
        elif isinstance(node, yaml.SequenceNode):
            children = node.value
        else:
            children = []
        for child in children:
            total += count(child)
            if total > MAX_YAML_NODES and where is not None:
                raise _TooManyNodes
        active.discard(key)
        counts[key] = total
        return total

    try:
        return count(root)
    except _TooManyNodes:
        raise ConfigurationError(
            where, f"{where}: expands to more than {MAX_YAML_NODES:,} YAML nodes "
            "(aliases counted at each use); a scenario has a few hundred") from None


def load_scenario(
    filename: "str | Path | None" = None,
    scenario_name: "str | None" = None,
    scenario_text: str = "{}",
    schema: type = Scenario,
    file_field: str = "--scenario_file",
    live: bool = False,
):
    """Reads a scenario: defaults, then the named scenario of ``filename`` (if given),
    then the fields in ``scenario_text`` (YAML) on top. Unknown or misspelled fields,
    non-finite numbers anywhere, and every invalid value raise ConfigurationError.

    A file holds named scenarios (top-level keys), or one scenario's fields at the top
    level (as run.outputs writes scenario.yaml). ``scenario_name`` may be left out when
    the file holds a single scenario; a file holding several needs one (the error lists
    them). It is ignored for a file of bare fields. Files and texts are bounded
    (MAX_SCENARIO_BYTES, MAX_YAML_NODES) before they are parsed. ``file_field``: what
    the file's errors call it (a study's base.scenario_file, say). ``live``: for a
    --live run, which alone may have simulation_duration: inf."""
    scenario = schema()
    scenario_text = scenario_text if scenario_text.strip() else "{}"
    if filename is not None:
        file_text = read_scenario_file(filename, file_field)
        data = parse_scenario_yaml(file_text, f"{file_field} {filename}")
        scenario_name = _child_name(data, scenario_name, schema, filename)
        chosen = data[scenario_name] if scenario_name else data
        if not isinstance(chosen, dict):
            raise ConfigurationError(
                "--scenario_name", f"--scenario_name = {scenario_name!r}: in {filename} "
                f"it is {type(chosen).__name__}, not a scenario (a mapping of fields)")
        _check_moved_fields(chosen, str(filename))
        where = f"{filename}" + (f" [{scenario_name}]" if scenario_name else "")
        scenario = _load_typed(schema, file_text, scenario_name, scenario, where)
    _check_moved_fields(parse_scenario_yaml(scenario_text, "--scenario_text"),
                        "--scenario_text")
    scenario = _load_typed(schema, scenario_text, None, scenario,
                           f"--scenario_text {scenario_text!r}")
    return _finish(scenario, live)


def _finish(scenario, live: bool = False):
    """The last steps of every load (load_scenario, apply_overrides): every number
    finite, every rule of Scenario.validate, the arm's path completed, and the scenario's
    written form (scenario.yaml) within what a load accepts back. ``live`` (a --live
    run, tjhic_drake.run.live): simulation_duration may be inf, the run then going
    until its Stop button."""
    checked = scenario
    if math.isinf(scenario.simulation_duration) and scenario.simulation_duration > 0:
        if not live:
            raise ConfigurationError("simulation_duration", (
                "simulation_duration = inf: a run needs a finite duration; only a --live "
                "run may go on without an end (until its Stop button). Give a duration "
                "in s, or add --live"))
        checked = dc.replace(scenario, simulation_duration=1.0)
    require_all_finite(checked)
    checked.validate()
    scenario = _complete_the_arm(scenario)
    require_writable_back(scenario)
    return scenario


def require_writable_back(scenario) -> None:
    """Raises ConfigurationError, naming the longest list field, when the scenario.yaml a
    run would write for ``scenario`` is past MAX_SCENARIO_BYTES or MAX_YAML_NODES: what a
    run writes, it must accept back. (A compact input, e.g. 15,000 waypoints as
    ``{time: t}``, is written out with every field of each entry, 3-4 times larger.)

    The nodes are counted only when the text could hold MAX_YAML_NODES of them (each
    takes at least one byte), so a usual scenario pays for one dump (7 ms for the main scenario)."""
    text = yaml_dump_typed(scenario)
    size = len(text.encode("utf-8"))
    nodes = _count_nodes(yaml.compose(text, Loader=_YAML_LOADER), None) \
        if size > MAX_YAML_NODES else 0
    if size <= MAX_SCENARIO_BYTES and nodes <= MAX_YAML_NODES:
        return
    field, length = _longest_list(scenario)
    over = (f"{size:,} bytes, more than the {MAX_SCENARIO_BYTES:,}" if size > MAX_SCENARIO_BYTES
            else f"{nodes:,} YAML nodes, more than the {MAX_YAML_NODES:,}")
    fits = int(length * min(MAX_SCENARIO_BYTES / size, MAX_YAML_NODES / max(nodes, 1)) * 0.9)
    raise ConfigurationError(
        field, f"{field}: its {length:,} entries make the scenario.yaml a run writes (every "
        f"field of each entry) {over} a scenario may have, so the run could not be "
        f"repeated from it; give at most about {fits:,} entries (e.g. fewer, farther-apart "
        f"waypoints: the path is interpolated between them)")


def _longest_list(value, path: str = "") -> tuple[str, int]:
    """(dotted field path, length) of the longest list anywhere in a dataclass tree."""
    best = (path or "scenario", 0)
    if dc.is_dataclass(value):
        children = [(f"{path}.{f.name}" if path else f.name, getattr(value, f.name))
                    for f in dc.fields(value)]
    elif isinstance(value, (list, tuple)):
        best = (path, len(value))
        children = [(f"{path}[{i}]", item) for i, item in enumerate(value)]
    else:
        children = []
    for child_path, child in children:
        found = _longest_list(child, child_path)
        if found[1] > best[1]:
            best = found
    return best


def _load_typed(schema, text: str, child_name, defaults, where: str):
    """Drake's yaml_load_typed of ``text`` over ``defaults``, its errors (an unknown field,
    a value of the wrong type) told as one ConfigurationError; an unknown field by its
    path, with the valid names (validation.require_known_fields)."""
    data = parse_scenario_yaml(text, where) if text.strip() not in ("", "{}") else {}
    if child_name is not None:
        data = data.get(child_name, {}) if isinstance(data, dict) else {}
    require_known_fields(schema, data)
    try:
        return yaml_load_typed(schema=schema, data=text, child_name=child_name,
                               defaults=defaults)
    except ConfigurationError:
        raise
    except Exception as e:  # noqa: BLE001 -- whatever Drake's YAML reader raises
        raise ConfigurationError("scenario", f"cannot read the scenario ({shorten(where, 120)}): "
                                 f"{type(e).__name__ + ': ' if not str(e) else ''}"
                                 f"{e}") from None


def _child_name(data, name, schema, filename):
    """The key of ``data`` to read (None: the file's top level is the scenario)."""
    fields = {field.name for field in dc.fields(schema)}
    named_like_a_field = (name is not None and name in data and isinstance(data[name], dict)
                          and data[name] and set(data[name]) <= fields)
    if data and set(data) <= fields and not named_like_a_field:
        return None                       # a bare scenario, e.g. a run's scenario.yaml
    names = sorted(str(key) for key in data)
    if name is None and len(names) == 1:
        return next(iter(data))
    if name is None or name not in data:
        shown = ", ".join(names[:20]) + (f" and {len(names) - 20} more"
                                          if len(names) > 20 else "")
        given = "no --scenario_name" if name is None else f"--scenario_name = {name!r}"
        raise ConfigurationError(
            "--scenario_name", f"{given}: {filename} holds the scenarios {shown}; "
            "name one of them with --scenario_name")
    return name


def apply_overrides(scenario: "Scenario", scenario_text: str, live: bool = False):
    """A copy of ``scenario`` with the fields of ``scenario_text`` (YAML) on top, validated
    (``live`` as in load_scenario); nested fields merge, so successive overrides
    compose."""
    _check_moved_fields(parse_scenario_yaml(scenario_text, "overrides"), "overrides")
    scenario = _load_typed(type(scenario), scenario_text, None, scenario,
                           f"overrides {scenario_text!r}")
    return _finish(scenario, live)


def _complete_the_arm(scenario: "Scenario") -> "Scenario":
    """``scenario`` with a relative arm.model path made absolute (against the working
    folder, where it is looked for: so the scenario.yaml a run writes repeats from any
    folder) and station.robot_model filled in from its ``arm`` when it names none (the
    arm's model instance, and its ports, are named after it)."""
    if scenario.arm is None:
        return scenario
    model = scenario.arm.model
    if model and not model.startswith(("package://", "file://", "/")) and \
            model not in SHIPPED_ARMS:
        scenario = dc.replace(scenario, arm=dc.replace(
            scenario.arm, model=str(Path(model).expanduser().resolve())))
    if scenario.station.robot_model:
        return scenario
    return dc.replace(scenario, station=dc.replace(
        scenario.station, robot_model=scenario.arm.instance_name()))


def dump_scenario(scenario: "Scenario", filename: "str | Path") -> None:
    """Writes the fully resolved scenario, so the run can be repeated exactly."""
    yaml_dump_typed(scenario, filename=str(filename))
