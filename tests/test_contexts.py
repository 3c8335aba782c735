"""State lives in Contexts, not on Systems: two Contexts of one closed-loop diagram,
advanced interleaved tick by tick from different initial states, each equal its own
run alone, bit for bit; and one diagram simulated twice by one reused Simulator gives
the same run twice. For TJ-HIC (the compiled kinematics) and the OSC (whose FKM and law
evaluate a posed model of the arm: the cached model Contexts)."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import add_closed_loop
from tjhic_drake.run.scenario import load_scenario

MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"
TICKS = 60                     # control ticks of 1 ms: the start, the first approach
OFFSETS = (0.0, 0.03)          # rad on every joint: two initial states


def closed_loop(kind: str):
    scenario = load_scenario(MAIN, "simulation_surface_cleaning",
                             f"{{controller: {{kind: {kind}}}}}")
    builder = DiagramBuilder()
    loop = add_closed_loop(builder, scenario)
    return builder.Build(), loop.station.GetSubsystemByName("plant"), scenario


def start(diagram, plant, scenario, offset: float) -> Simulator:
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context),
                       np.asarray(scenario.initial_position) + offset)
    simulator.Initialize()
    return simulator


def record(simulator, t: float) -> np.ndarray:
    simulator.AdvanceTo(t)
    discrete = simulator.get_context().get_discrete_state()
    return np.concatenate([discrete.get_vector(i).CopyToVector()
                           for i in range(discrete.num_groups())])


@pytest.mark.parametrize("kind", ["tjhic", "osc"])
def test_two_contexts_interleaved_tick_by_tick_each_equal_their_own_run(kind):
    """Every tick, the whole state (the plant's, the controller's) of each interleaved
    run is bitwise the state of the same run alone."""
    diagram, plant, scenario = closed_loop(kind)
    T = scenario.controller.control_period
    alone = []
    for offset in OFFSETS:
        simulator = start(diagram, plant, scenario, offset)
        alone.append([record(simulator, (k + 1) * T) for k in range(TICKS)])
    assert not np.array_equal(alone[0][-1], alone[1][-1])      # two different runs
    interleaved = [start(diagram, plant, scenario, offset) for offset in OFFSETS]
    for k in range(TICKS):
        for run, simulator in enumerate(interleaved):
            np.testing.assert_array_equal(record(simulator, (k + 1) * T), alone[run][k],
                                          err_msg=f"run {run}, tick {k + 1}")


@pytest.mark.parametrize("kind", ["tjhic", "osc"])
def test_a_reused_simulator_repeats_its_run_bit_for_bit(kind):
    """Simulated once, reset to the diagram's default Context with the same initial
    state and initialized again, the same Simulator gives the same states."""
    diagram, plant, scenario = closed_loop(kind)
    T = scenario.controller.control_period
    simulator = start(diagram, plant, scenario, OFFSETS[1])
    first = [record(simulator, (k + 1) * T) for k in range(TICKS)]
    context = simulator.get_mutable_context()
    context.SetTimeStateAndParametersFrom(diagram.CreateDefaultContext())
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context),
                       np.asarray(scenario.initial_position) + OFFSETS[1])
    simulator.Initialize()
    second = [record(simulator, (k + 1) * T) for k in range(TICKS)]
    for k, (a, b) in enumerate(zip(first, second)):
        np.testing.assert_array_equal(a, b, err_msg=f"tick {k + 1}")


@pytest.mark.parametrize("kind,law", [("tjhic", "ATJCM"), ("osc", "OSC")])
def test_evaluating_one_context_leaves_another_s_results_alone(kind, law):
    """The controller alone, two Contexts at two arm states: what the law computes in
    the first (its update; for the OSC also the dynamics it evaluates, M(q) and g(q))
    is the same before and after the second is evaluated. (A model Context shared by the
    Contexts, posed by whichever was evaluated last, gave the first the second's
    M and g.)"""
    from tjhic_drake.controller_slot import make_controller
    from tjhic_drake.run.execute import task_frame
    from tjhic_drake.run.gains import resolve_gains

    scenario = load_scenario(MAIN, "simulation_surface_cleaning",
                             f"{{controller: {{kind: {kind}}}}}")
    arm = scenario.arm_model()
    R_WC = task_frame(scenario, arm)
    controller = make_controller(arm, resolve_gains(scenario, arm, R_WC).controller,
                                 scenario.task, scenario.desired_force, R_WC)
    system = controller.GetSubsystemByName(law)
    n = arm.num_joints
    contexts = []
    for offset in OFFSETS:
        context = controller.CreateDefaultContext()
        q = np.asarray(scenario.initial_position) + offset
        controller.GetInputPort("estimated_state").FixValue(
            context, np.concatenate((q, np.full(n, 0.1))))
        controller.GetInputPort("measured_wrench").FixValue(context, np.zeros(6))
        contexts.append(context)

    def evaluate(context) -> list:
        own = system.GetMyContextFromRoot(context)
        update = system.EvalUniquePeriodicDiscreteUpdate(own)
        out = [update.get_vector(i).CopyToVector() for i in range(update.num_groups())]
        if hasattr(system, "arm_state"):
            state = system.arm_state(own)
            out += [state.M.copy(), state.g.copy()]
        return out

    first = evaluate(contexts[0])
    other = evaluate(contexts[1])
    assert not np.array_equal(first[0], other[0])
    for a, b in zip(evaluate(contexts[0]), first):
        np.testing.assert_array_equal(a, b)
