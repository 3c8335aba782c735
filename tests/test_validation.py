"""Validation once: every bad value is refused where the scenario enters, with one
ConfigurationError that names the field.

Two stages, each tested here case by case: loading the scenario (types, finiteness,
signs, sizes that do not depend on the arm, rules between fields), and, once the arm's
model is parsed, the checks that need it (tjhic_drake.run.checks): joint counts, names,
limits, the start pose. The systems' constructors are not involved: they trust their
configs.
"""

import pytest
from tjhic_drake.errors import ConfigurationError
from tjhic_drake.run.checks import check_scenario_against_arm
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.scenario import Scenario, apply_overrides, load_scenario
from tjhic_drake.station import StationConfig

MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"
NAME = "simulation_surface_cleaning"
NAN = ".nan"

# (case, --scenario_text, the field the error must name, words it must contain)
LOAD_CASES = [
    ("misspelled field", "{desierd_force: -20}", "desierd_force",
     ["is not a field", "did you mean desired_force"]),
    ("duration zero", "{simulation_duration: 0}", "simulation_duration", ["positive"]),
    ("duration NaN", f"{{simulation_duration: {NAN}}}", "simulation_duration", ["finite"]),
    ("force pulls away", "{desired_force: 5.0}", "desired_force", ["must be negative"]),
    ("force NaN", f"{{desired_force: {NAN}}}", "desired_force", ["finite", "NaN"]),
    ("plant step", "{plant_config: {time_step: 0}}", "plant_config.time_step",
     ["positive"]),
    ("contact model", "{plant_config: {contact_model: point}}",
     "plant_config.contact_model", ["hydroelastic"]),
    ("approximation", "{plant_config: {discrete_contact_approximation: tamsi}}",
     "plant_config.discrete_contact_approximation", ["'similar'"]),
    ("no directives", "{directives: []}", "directives", ["compose a scene"]),
    ("initial position NaN", f"{{initial_position: [0, {NAN}, 0, 0, 0, 0, 0]}}",
     "initial_position[1]", ["finite"]),
    ("stiffness", "{surface: {stiffness: -100}}", "surface.stiffness", ["positive"]),
    ("height", "{surface: {height_offset: 0.5}}", "surface.height_offset", ["within"]),
    ("friction order", "{surface: {mu_static: 0.3, mu_dynamic: 0.4}}",
     "surface.mu_dynamic", ["must not exceed"]),
    ("dissipation", "{surface: {hunt_crossley_dissipation: -1}}",
     "surface.hunt_crossley_dissipation", [">= 0"]),
    ("no waypoints", "{task: {waypoints: []}}", "task.waypoints", ["at least one"]),
    ("first waypoint late", "{task: {waypoints: [{time: 1.0}]}}",
     "task.waypoints[*].time", ["start at 0"]),
    ("waypoint times", "{task: {waypoints: [{time: 0}, {time: 0}]}}",
     "task.waypoints[*].time", ["increase strictly"]),
    ("offset size", "{task: {waypoints: [{time: 0, offset: [1, 2]}]}}",
     "task.waypoints[0].offset", ["3 finite"]),
    ("force direction", "{task: {force_direction: [0, 0, 2]}}", "task.force_direction",
     ["unit"]),
    ("ramp", "{task: {force_ramp_time: -1}}", "task.force_ramp_time", [">= 0"]),
    ("S not 0/1", "{task: {selection: [{start_time: 0, S: [1, 1, 0.5, 1, 1, 1]}]}}",
     "task.selection[0].S", ["1 (position-controlled) or 0"]),
    ("S size", "{task: {selection: [{start_time: 0, S: [1, 1, 0]}]}}",
     "task.selection[0].S", ["6 finite"]),
    ("selection late", "{task: {selection: [{start_time: 1, S: [1, 1, 0, 1, 1, 1]}]}}",
     "task.selection[*].start_time", ["start at 0"]),
    ("control period", "{controller: {control_period: 0.0015}}",
     "controller.control_period", ["whole multiple of plant_config.time_step"]),
    ("control period sign", "{controller: {control_period: -0.001}}",
     "controller.control_period", ["positive"]),
    ("impedance size", "{controller: {hicm: {M_position: [477, 477, 477, 477, 477]}}}",
     "controller.hicm.M_position", ["6 positive"]),
    ("impedance zero", "{controller: {hicm: {B_force: [450, 450, 0, 450, 450, 450]}}}",
     "controller.hicm.B_force", ["positive"]),
    ("impedance NaN", f"{{controller: {{hicm: {{M_force: [{NAN}, 5, 5, 5, 5, 5]}}}}}}",
     "controller.hicm.M_force[0]", ["finite"]),
    ("damping compensation", "{controller: {atjcm: {joint_damping_compensation: [1.5]}}}",
     "controller.atjcm.joint_damping_compensation[0]", ["must lie within [0.0, 1.0]"]),
    ("travel limit", "{controller: {hicm: {force_travel_limit: -0.1}}}",
     "controller.hicm.force_travel_limit", [">= 0"]),
    ("potential", "{controller: {atjcm: {potential: cubic}}}",
     "controller.atjcm.potential", ["'paper'", "'quadratic'"]),
    ("K_v zero", "{controller: {atjcm: {K_v: [35, 35, 0, 25, 20, 15, 5]}}}",
     "controller.atjcm.K_v", ["positive"]),
    ("K_p negative", "{controller: {atjcm: {K_p: [-650, 650, 650, 450, 450, 450, 50]}}}",
     "controller.atjcm.K_p", ["positive"]),
    ("sigma zero", "{controller: {atjcm: {sigma: [0, 8, 8, 15, 22, 22, 22]}}}",
     "controller.atjcm.sigma", ["positive"]),
    ("posture joint", "{controller: {additional_tasks: [!PostureTask {joint: 0}]}}",
     "controller.additional_tasks[0].joint", ["joint number"]),
    ("task axis", "{controller: {additional_tasks: [!FramePositionTask {frame: "
     "'rediestro::link4', axis: [0, 0, 0]}]}}",
     "controller.additional_tasks[0].axis", ["nonzero"]),
    ("task frame missing", "{controller: {additional_tasks: [!FramePositionTask {}]}}",
     "controller.additional_tasks[0].frame", ["must name the frame"]),
    ("mass scale", "{controller: {controller_model: {mass_scale: 0}}}",
     "controller.controller_model.mass_scale", ["positive"]),
    ("noise size", "{station: {force_sensor: {noise_std: [0.1, 0.1]}}}",
     "station.force_sensor.noise_std", ["6 non-negative"]),
    ("noise sign", "{station: {force_sensor: {noise_std: [0.1, 0.1, -0.1, 0, 0, 0]}}}",
     "station.force_sensor.noise_std", ["non-negative"]),
    ("filter", "{station: {force_sensor: {filter_time_constant: -1}}}",
     "station.force_sensor.filter_time_constant", [">= 0"]),
    ("sensor period", "{station: {force_sensor: {sample_period: 0.0005}}}",
     "station.force_sensor.sample_period", ["whole multiple"]),
    ("friction sign", "{station: {joint_friction: {coulomb: [1.0, -1.0]}}}",
     "station.joint_friction.coulomb", ["non-negative"]),
    ("empty name", "{station: {robot_model: ''}}", "station.robot_model", ["must name"]),
    ("publish period", "{visualization: {publish_period: 0}}",
     "visualization.publish_period", ["positive"]),
    ("logging period", f"{{logging: {{period: {NAN}}}}}", "logging.period", ["finite"]),
    ("figure kind", "{figures: [{kind: bode}]}", "figures[0].kind", ["'force'"]),
    ("figure name", "{figures: [{name: a/b}]}", "figures[0].name", ["without folders"]),
    ("figure limits", "{figures: [{ylim: [1, 0]}]}", "figures[0].ylim", ["low < high"]),
    ("watchdog", "{watchdog: {max_contact_force: 0}}", "watchdog.max_contact_force",
     ["positive"]),
    ("workspace", "{watchdog: {workspace_min: [0, 0, 0], workspace_max: [1, 1, 0]}}",
     "watchdog.workspace_min/max", ["min < max"]),
    ("moved field", "{controller: {force_sensor: {noise_std: [0, 0, 0, 0, 0, 0]}}}",
     "controller.force_sensor", ["has moved to station.force_sensor"]),
]


@pytest.mark.parametrize("case,text,field,words", LOAD_CASES,
                         ids=[c[0] for c in LOAD_CASES])
def test_loading_refuses_the_bad_value_naming_the_field(case, text, field, words):
    with pytest.raises(ConfigurationError) as error:
        load_scenario(MAIN, NAME, text)
    assert error.value.field == field, str(error.value)
    message = str(error.value)
    assert field in message
    for word in words:
        assert word in message, (word, message)


def test_overrides_are_validated_like_loading():
    scenario = load_scenario(MAIN, NAME)
    with pytest.raises(ConfigurationError, match="surface.stiffness"):
        apply_overrides(scenario, "{surface: {stiffness: 0}}")


def test_defaults_and_shipped_scenarios_are_valid():
    """The defaults with a scene whose directives hold the arm, named; the shipped
    scenarios against their arms. The default names no arm: a scene of directives must
    say which of its models is the arm."""
    directives = load_scenario(MAIN, NAME).directives
    Scenario(directives=directives, station=StationConfig(robot_model="rediestro")).validate()
    with pytest.raises(ConfigurationError, match="station.robot_model"):
        Scenario(directives=directives).validate()
    for name in ("simulation_surface_cleaning", "experiment_force_regulation",
                 "experiment_surface_cleaning", "hold_home"):
        scenario = load_scenario(DIAGRAMS_DIR / f"{name}.scenario.yaml", name)
        check_scenario_against_arm(scenario, _arm(scenario))


def _arm(scenario):
    return scenario.arm_model()


ARM_CASES = [
    ("gain size", "{controller: {atjcm: {K_p: [650, 650, 650]}}}", "controller.atjcm.K_p",
     ["7 entries"]),
    ("K_v size", "{controller: {atjcm: {K_v: [1, 1, 1, 1, 1, 1]}}}",
     "controller.atjcm.K_v", ["7 entries"]),
    ("too few tasks", "{controller: {additional_tasks: []}}",
     "controller.additional_tasks", ["n − 6 = 1 task", "!PostureTask {joint: J"]),
    ("posture joint beyond n", "{controller: {additional_tasks: [!PostureTask {joint: 8}]}}",
     "controller.additional_tasks[0].joint", ["from 1 to 7"]),
    ("task frame", "{controller: {additional_tasks: [!FramePositionTask {frame: "
     "'rediestro::elbow'}]}}", "controller.additional_tasks[0].frame", ["no such frame"]),
    ("friction size", "{station: {joint_friction: {viscous: [1, 1]}}}",
     "station.joint_friction.viscous", ["7 numbers"]),
    ("initial position size", "{initial_position: [0, 0, 0]}", "initial_position",
     ["7 finite joint angles"]),
    ("initial position beyond a limit", "{initial_position: [0, 9, 0, 0, 0, 0, 0]}",
     "initial_position", ["joint 2", "outside its limits"]),
    ("robot model", "{station: {robot_model: iiwa}}", "station.robot_model",
     ["no such model", "rediestro"]),
    ("end-effector frame", "{station: {end_effector_frame: 'eraser_pad::tip'}}",
     "station.end_effector_frame", ["no such frame", "eraser_pad::pad_contact"]),
    ("end-effector off the tool", "{station: {end_effector_frame: 'rediestro::link3'}}",
     "station.end_effector_frame", ["on the tool"]),
    ("pad body", "{station: {pad_body: 'eraser_pad::sponge'}}", "station.pad_body",
     ["no such body"]),
    ("sensor frame not welded", "{station: {sensor_child_frame: 'rediestro::link3'}}",
     "station.sensor_child_frame", ["not welded"]),
    ("missing model file", "{directives: [{add_model: {name: arm, file: "
     "'package://tjhic_drake/nothing.sdf'}}]}", "directives", ["Drake could not build"]),
    ("floating base", "{directives: [{add_model: {name: rediestro, file: "
     "'package://tjhic_drake/rediestro/rediestro.sdf'}}, {add_model: {name: eraser_pad, "
     "file: 'package://tjhic_drake/eraser_pad/eraser_pad.sdf'}}, {add_weld: {parent: "
     "'rediestro::flange', child: 'eraser_pad::pad_mount'}}, {add_model: {name: table, "
     "file: 'package://tjhic_drake/table/table_plane.sdf'}}, {add_weld: {parent: world, "
     "child: 'table::table_top'}}]}", "station.robot_model", ["floating"]),
    ("singular at start", "{controller: {additional_tasks: [!FramePositionTask {frame: "
     "'eraser_pad::pad_contact', axis: [0, 0, 1]}]}}", "controller.additional_tasks",
     ["singular", "σ_min"]),
    ("waypoint out of reach", "{task: {waypoints: [{time: 0}, {time: 5, offset: [2, 0, 0]}]}}",
     "task.waypoints[1]", ["beyond its reach"]),
    ("first waypoint not the start", "{task: {waypoints: [{time: 0, position: "
     "[0.5, 0.2, 0.3]}]}}", "task.waypoints[0].position", ["jump at start"]),
    ("first orientation not the start", "{task: {waypoints: [{time: 0, rpy_deg: "
     "[180, 0, 30]}]}}", "task.waypoints[0].rpy_deg", ["jump at start"]),
]


@pytest.mark.parametrize("case,text,field,words", ARM_CASES,
                         ids=[c[0] for c in ARM_CASES])
def test_checks_against_the_arm_refuse_naming_the_field(case, text, field, words):
    scenario = load_scenario(MAIN, NAME, text)   # each field alone is valid
    with pytest.raises(ConfigurationError) as error:
        check_scenario_against_arm(scenario, _arm(scenario))
    assert error.value.field == field, str(error.value)
    for word in [field] + words:
        assert word in str(error.value), (word, str(error.value))


def test_the_error_crosses_process_boundaries():
    import pickle

    from tjhic_drake.errors import ConfigurationError as Error

    error = pickle.loads(pickle.dumps(Error("surface.stiffness", "surface.stiffness = 0")))
    assert (error.field, str(error)) == ("surface.stiffness", "surface.stiffness = 0")
