"""The station: the scene builds offline into a Diagram with a driver's ports, holds still
under gravity compensation through those ports alone, and its sensor reads the wrench
the true plant carries."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import DiagramBuilder
from tjhic_drake.models import MODELS_DIR
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.station import WRENCH_PORT, make_station
from tjhic_drake.station.contact_model import pad_hydroelastic_modulus

HOLD_HOME = DIAGRAMS_DIR / "hold_home.scenario.yaml"


def test_no_model_comes_from_drake_models():
    """Every model is shipped in models/: no model refers to Drake's drake_models package,
    which cannot be reached here."""
    for path in MODELS_DIR.rglob("*"):
        if path.suffix in (".sdf", ".urdf", ".yaml", ".xml"):
            assert "drake_models" not in path.read_text(), path


def test_ports_are_a_drivers():
    scenario = load_scenario(HOLD_HOME, "hold_home")
    dut = make_station(scenario.station_scenario())
    assert dut.get_name() == "station"
    inputs = {dut.get_input_port(i).get_name(): dut.get_input_port(i).size()
              for i in range(dut.num_input_ports())}
    assert inputs == {"rediestro.actuation": 7}
    outputs = {dut.get_output_port(i).get_name() for i in range(dut.num_output_ports())}
    assert outputs == {"rediestro.state_estimated", "rediestro.position_measured",
                       "rediestro.velocity_estimated", WRENCH_PORT, "contact_results",
                       "query_object", "body_poses"}
    assert dut.GetOutputPort("rediestro.state_estimated").size() == 14
    assert dut.GetOutputPort(WRENCH_PORT).size() == 6


def test_pad_modulus_is_the_one_derived_from_the_stiffness():
    """The pad's hydroelastic modulus in the built scene is pad_hydroelastic_modulus of
    surface.stiffness (contact_model's closed form)."""
    scenario = load_scenario(HOLD_HOME, "hold_home", "{surface: {stiffness: 23000}}")
    station = make_station(scenario.station_scenario())
    plant = station.GetSubsystemByName("plant")
    inspector = station.GetSubsystemByName("scene_graph").model_inspector()
    (pad,) = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("pad"))
    modulus = inspector.GetProximityProperties(pad).GetProperty(
        "hydroelastic", "hydroelastic_modulus")
    expected = pad_hydroelastic_modulus(23000.0, inspector.GetShape(pad).size(), 20.0)
    assert modulus == pytest.approx(expected, rel=1e-12)


def hold(text="", duration=1.0):
    """The hold-home scene held by gravity compensation through the station's ports;
    returns (scenario, station, root context after ``duration``)."""
    scenario = load_scenario(HOLD_HOME, "hold_home", text)
    arm = scenario.arm_model()
    builder = DiagramBuilder()
    station = builder.AddSystem(make_station(scenario.station_scenario()))
    gravity = builder.AddSystem(InverseDynamics(
        arm.plant, InverseDynamics.InverseDynamicsMode.kGravityCompensation, arm.context))
    builder.Connect(station.GetOutputPort("rediestro.state_estimated"),
                    gravity.get_input_port_estimated_state())
    builder.Connect(gravity.get_output_port_generalized_force(),
                    station.GetInputPort("rediestro.actuation"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration)
    return scenario, station, station.GetMyContextFromRoot(simulator.get_context())


def test_holds_still_under_gravity_compensation_and_the_sensor_reads_nothing():
    """1 s held by the controller model's gravity compensation: no NaN, the arm stays at
    its start (the exact model leaves only the plant's joint damping and the one-step
    torque latency), and the weight-compensated wrist sensor of a tool at rest in free
    space reads 0."""
    scenario, station, context = hold()
    q = station.GetOutputPort("rediestro.position_measured").Eval(context)
    state = station.GetOutputPort("rediestro.state_estimated").Eval(context)
    assert np.all(np.isfinite(state))
    np.testing.assert_array_equal(state[:7], q)
    np.testing.assert_allclose(q, scenario.initial_position, atol=1e-6)
    np.testing.assert_allclose(station.GetOutputPort(WRENCH_PORT).Eval(context),
                               np.zeros(6), atol=1e-6)


def test_sensor_bias_reaches_the_port():
    bias = [0.5, -0.25, 1.0, 0.01, 0.02, -0.03]
    _, station, context = hold(f"{{station: {{force_sensor: {{bias: {bias}}}}}}}", 0.1)
    np.testing.assert_allclose(station.GetOutputPort(WRENCH_PORT).Eval(context), bias,
                               atol=1e-6)


def test_joint_friction_opposes_motion_and_reaches_the_coulomb_level():
    """τ_f = −c tanh(q̇/v_s) − b q̇: zero at rest, opposing the velocity, and −c sign(q̇)
    − b q̇ (the Coulomb-plus-viscous limit) well above the smoothing velocity."""
    from tjhic_drake.station.joint_friction import JointFriction, JointFrictionConfig

    c = np.array([2.0, 2.0, 2.0, 2.0, 1.0, 1.0, 1.0])
    b = np.full(7, 0.5)
    dut = JointFriction(7, JointFrictionConfig(list(c), list(b), 0.01))
    context = dut.CreateDefaultContext()
    for v in (np.zeros(7), np.linspace(-2.0, 2.0, 7) + 0.1):
        dut.get_input_port().FixValue(context, np.concatenate((np.zeros(7), v)))
        tau = dut.get_output_port().Eval(context)
        assert np.all(tau * v <= 0)
        fast = np.abs(v) > 0.1
        np.testing.assert_allclose(tau[fast], (-c * np.sign(v) - b * v)[fast], rtol=1e-8)


def test_height_offset_moves_the_table_found_in_an_included_file():
    """surface.height_offset shifts the table's weld even though it sits in an included
    directives file: the table top's height in W changes by exactly the offset."""
    heights = []
    for offset in (0.0, 0.013):
        scenario = load_scenario(HOLD_HOME, "hold_home",
                                 f"{{surface: {{height_offset: {offset}}}}}")
        plant = make_station(scenario.station_scenario()).GetSubsystemByName("plant")
        context = plant.CreateDefaultContext()
        heights.append(plant.EvalBodyPoseInWorld(
            context, plant.GetBodyByName("table_top")).translation()[2])
    assert heights[1] - heights[0] == pytest.approx(0.013, abs=1e-15)


@pytest.mark.parametrize("delay", [0.001, 0.003])
def test_the_actuation_delay_applies_each_command_that_much_later(delay):
    """station.actuation_delay d: the torque the plant applies at every plant step is
    the one the controller commanded d earlier (a whole number of 1 ms steps; read at
    each step from the plant's own actuation input and the controller's output), and
    until the first command has come through, the first command τ(0) (the driver held
    the arm with it: execute.hold_first_command)."""
    from pydrake.systems.framework import EventStatus

    from tjhic_drake.run.execute import add_closed_loop, hold_first_command

    scenario = load_scenario(DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml",
                             "simulation_surface_cleaning",
                             f"{{station: {{actuation_delay: {delay}}}}}")
    builder = DiagramBuilder()
    loop = add_closed_loop(builder, scenario)
    diagram = builder.Build()
    plant = loop.station.GetSubsystemByName("plant")
    applied_port = plant.get_actuation_input_port(plant.GetModelInstanceByName("rediestro"))
    simulator = Simulator(diagram)
    simulator.Initialize()
    hold_first_command(loop.station, loop.controller, simulator.get_mutable_context())
    commanded, applied = [], []

    def record(context):
        commanded.append(loop.controller.GetOutputPort("actuation").Eval(
            loop.controller.GetMyContextFromRoot(context)).copy())
        applied.append(applied_port.Eval(plant.GetMyContextFromRoot(context)).copy())
        return EventStatus.Succeeded()

    record(simulator.get_context())
    simulator.set_monitor(record)
    simulator.AdvanceTo(0.05)
    commanded, applied = np.array(commanded), np.array(applied)
    steps = int(round(delay / 0.001))
    np.testing.assert_array_equal(applied[steps:], commanded[:-steps])
    np.testing.assert_array_equal(applied[:steps], np.tile(commanded[0], (steps, 1)))
    assert np.abs(np.diff(commanded, axis=0)).max() > 1e-6    # the command does change
