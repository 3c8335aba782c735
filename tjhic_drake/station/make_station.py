"""The simulated hardware station: the arm with its wrist sensor and eraser pad, and the
table, as one Drake Diagram named "station".

Like the manipulation course's hardware station, it holds what a real robot's driver
would hide, and exports only the ports such a driver would have. A controller sees the
arm through them and through nothing else.

Frames (monogram notation, used throughout the package):
    W  world, z up.
    E  the tool centre point (``station.end_effector_frame``, by default
       ``eraser_pad::pad_contact``): centre of the pad's working face, z along the face's
       outward normal (pointing into the surface when pressing).
    S  the sensing plane of the wrist force/torque sensor (``station.sensor_child_frame``);
       the weld joint flange → S carries the sensor's reaction force.

Inside: the MultibodyPlant and SceneGraph of the scenario's model directives (resolved
through ``models/package.xml``, offline), the surface's contact properties, the arm's
initial joint positions, unmodeled joint friction (``station.joint_friction``), and the
wrist sensor (``station.force_sensor``): WristForceSensor on the true plant, then
bias + noise (Drake's ConstantVectorSource, RandomSource, Gain, Adder) and Drake's
FirstOrderLowPassFilter, discretized exactly at the sensor's sample period; and the
driver's transport delay on the actuation (``station.actuation_delay``, Drake's
DiscreteTimeDelay), when there is one.

Ports (``<arm>`` is ``station.robot_model``, e.g. ``rediestro``)::

    <arm>.actuation (n) ──▶ station ──▶ <arm>.state_estimated (2n)
                                        <arm>.position_measured (n)
                                        <arm>.velocity_estimated (n)
                                        wrist_sensor.wrench (6: F_e = [f; τ], W, about E)
                                        contact_results, query_object, body_poses
"""

import logging

import numpy as np
from pydrake.common.schema import Transform
from pydrake.multibody.parsing import FlattenModelDirectives, ModelDirectives
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.systems.analysis import DiscreteTimeApproximation
from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    Demultiplexer,
    DiscreteTimeDelay,
    FirstOrderLowPassFilter,
    Gain,
    RandomSource,
)
from pydrake.common import RandomDistribution

from tjhic_drake.errors import config_error
from tjhic_drake.arms import add_scene
from tjhic_drake.models import find_body, find_frame, find_weld_joint, make_parser
from tjhic_drake.station.contact_model import apply_surface_config
from tjhic_drake.station.joint_friction import JointFriction
from tjhic_drake.station.station_config import StationConfig
from tjhic_drake.station.station_scenario import StationScenario
from tjhic_drake.station.wrist_force_sensor import ForceSensorConfig, WristForceSensor
from tjhic_drake.task_space import TASK_DIM

#: Name of the exported sensor port.
WRENCH_PORT = "wrist_sensor.wrench"


def placed_table_directives(directives: list, table_model: str, surface,
                            package_map) -> list:
    """``directives`` with the weld of ``table_model`` moved up by
    ``surface.height_offset`` metres and tilted by ``surface.tilt_deg`` about the world x
    axis through the table frame's origin (SurfaceConfig); included files are flattened
    first (Drake's FlattenModelDirectives) so the weld can be found wherever it is
    written."""
    if surface.height_offset == 0.0 and surface.tilt_deg == 0.0:
        return directives
    directives = FlattenModelDirectives(ModelDirectives(directives=directives),
                                        package_map).directives
    for directive in directives:
        weld = directive.add_weld
        if weld is not None and weld.child.startswith(table_model + "::"):
            if weld.parent != "world":
                break
            weld.X_PC = Transform(surface.placed_pose(weld.X_PC.GetDeterministicValue()))
            return directives
    field = "surface.tilt_deg" if surface.tilt_deg else "surface.height_offset"
    raise config_error(field, getattr(surface, field.split(".")[1]),
                       f"needs an add_weld directive from world placing '{table_model}', "
                       "and the directives have none")


class _HalfSpaceNotice(logging.Filter):
    """Drops Drake's notice, printed whenever a Context of a scene with a rigid half space
    is made, that half spaces do not take part in *deformable* contact: the station has
    no deformable bodies, and the table's plane contact (models/table/table_plane.sdf) is
    a half space by design. Only that one message is dropped."""

    def filter(self, record: logging.LogRecord) -> bool:
        return not record.getMessage().startswith(
            "Rigid (non-deformable) half spaces are not currently supported")


def _drop_half_space_notice() -> None:
    """Installs _HalfSpaceNotice on Drake's logger, once (when a station is made, not at
    import)."""
    drake_logger = logging.getLogger("drake")
    if not any(isinstance(f, _HalfSpaceNotice) for f in drake_logger.filters):
        drake_logger.addFilter(_HalfSpaceNotice())


def make_station(scenario: StationScenario) -> Diagram:
    """The station of ``scenario`` (a validated scenario's StationScenario:
    ``Scenario.station_scenario()``): the Diagram "station" with the ports of the
    module docstring. Its plant is its subsystem "plant"
    (``station.GetSubsystemByName("plant")``)."""
    _drop_half_space_notice()
    config: StationConfig = scenario.station
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    parser = make_parser(plant)
    table_model = config.table_body.rpartition("::")[0]
    directives = placed_table_directives(scenario.directives, table_model,
                                         scenario.surface, parser.package_map())
    add_scene(plant, parser, directives, scenario.arm, config.robot_model)
    pad_body = find_body(plant, config.pad_body, "station.pad_body")
    table_body = find_body(plant, config.table_body, "station.table_body")
    apply_surface_config(plant, scene_graph, pad_body, table_body, scenario.surface)
    plant.Finalize()
    robot = plant.GetModelInstanceByName(config.robot_model)
    n = plant.num_velocities(robot)
    if scenario.initial_position:
        plant.SetDefaultPositions(robot, np.asarray(scenario.initial_position))
    arm = config.robot_model

    actuation = plant.get_actuation_input_port(robot)
    delay_steps = int(round(config.actuation_delay / scenario.plant_config.time_step))
    if delay_steps > 0:
        # The driver's transport delay: the torque commanded for [t, t + h) is applied
        # over [t + d, t + d + h), d = actuation_delay (StationConfig.actuation_delay).
        # DiscreteTimeDelay's buffer is shifted in the same discrete phase that the
        # controller's held torque is read in, one plant step after the plant would
        # have read it, so its own count of steps is d / h − 1 (tests/test_station.py
        # measures the delay).
        delay = builder.AddNamedSystem("actuation_delay", DiscreteTimeDelay(
            scenario.plant_config.time_step, delay_steps - 1, n))
        builder.Connect(delay.get_output_port(), actuation)
        actuation = delay.get_input_port()
    builder.ExportInput(actuation, f"{arm}.actuation")
    builder.ExportOutput(plant.get_state_output_port(robot), f"{arm}.state_estimated")
    split = builder.AddNamedSystem("state_split", Demultiplexer([n, n]))
    builder.Connect(plant.get_state_output_port(robot), split.get_input_port())
    builder.ExportOutput(split.get_output_port(0), f"{arm}.position_measured")
    builder.ExportOutput(split.get_output_port(1), f"{arm}.velocity_estimated")
    if config.joint_friction.enabled:
        friction = builder.AddNamedSystem("joint_friction", JointFriction(
            n, config.joint_friction))
        builder.Connect(plant.get_state_output_port(robot), friction.get_input_port())
        builder.Connect(friction.get_output_port(),
                        plant.get_applied_generalized_force_input_port())
    wrench = _add_wrist_sensor(builder, plant, config)
    builder.ExportOutput(wrench, WRENCH_PORT)
    builder.ExportOutput(plant.get_contact_results_output_port(), "contact_results")
    builder.ExportOutput(scene_graph.get_query_output_port(), "query_object")
    builder.ExportOutput(plant.get_body_poses_output_port(), "body_poses")
    station = builder.Build()
    station.set_name("station")
    return station


def _add_wrist_sensor(builder: DiagramBuilder, plant: MultibodyPlant,
                      config: StationConfig) -> OutputPort:
    """WristForceSensor on the true plant, then bias, noise and filter; the F_e port."""
    sensor_config: ForceSensorConfig = config.force_sensor
    end_effector = find_frame(plant, config.end_effector_frame, "station.end_effector_frame")
    sensor_frame = find_frame(plant, config.sensor_child_frame, "station.sensor_child_frame")
    sensor = builder.AddNamedSystem("wrist_sensor", WristForceSensor(
        plant, find_weld_joint(plant, sensor_frame), end_effector,
        sensor_config.compensate_weight))
    builder.Connect(plant.get_reaction_forces_output_port(),
                    sensor.GetInputPort("reaction_forces"))
    builder.Connect(plant.get_body_poses_output_port(), sensor.GetInputPort("body_poses"))
    F_e = sensor.GetOutputPort("F_e")
    T = sensor_config.sample_period
    terms = [F_e]
    if sensor_config.has_bias:
        bias = builder.AddNamedSystem("sensor_bias", ConstantVectorSource(
            np.asarray(sensor_config.bias, dtype=float)))
        terms.append(bias.get_output_port())
    if sensor_config.has_noise:
        noise = builder.AddNamedSystem("sensor_noise", RandomSource(
            RandomDistribution.kGaussian, TASK_DIM, T))
        scale = builder.AddNamedSystem("sensor_noise_std", Gain(
            np.asarray(sensor_config.noise_std, dtype=float)))
        builder.Connect(noise.get_output_port(), scale.get_input_port())
        terms.append(scale.get_output_port())
    if len(terms) > 1:
        adder = builder.AddNamedSystem("sensor_sum", Adder(len(terms), TASK_DIM))
        for i, term in enumerate(terms):
            builder.Connect(term, adder.get_input_port(i))
        F_e = adder.get_output_port()
    if sensor_config.filter_time_constant > 0:
        lowpass = builder.AddNamedSystem("sensor_filter", DiscreteTimeApproximation(
            FirstOrderLowPassFilter(sensor_config.filter_time_constant, TASK_DIM), T))
        builder.Connect(F_e, lowpass.get_input_port())
        F_e = lowpass.get_output_port()
    return F_e
