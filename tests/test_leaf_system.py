"""The witness-lookup quirk's workaround (tjhic_drake/leaf_system.py): every Python
LeafSystem of the run and of the hardware client derives from PythonLeafSystem, and
every leaf system there still declares no witness function (what Drake's own
LeafSystem::DoGetWitnessFunctions returns), asked through Drake's
System.GetWitnessFunctions."""

import inspect

from pydrake.systems.framework import Diagram, WitnessFunctionDirection

from tjhic_drake.leaf_system import PythonLeafSystem
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import build_run
from tjhic_drake.run.scenario import load_scenario

MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"


def leaf_systems(diagram: Diagram):
    """Every LeafSystem inside ``diagram``, at any depth."""
    for system in diagram.GetSystems():
        if isinstance(system, Diagram):
            yield from leaf_systems(system)
        else:
            yield system


def check_no_witness_functions(diagram: Diagram) -> set:
    """Asserts that no leaf system of ``diagram`` declares a witness function and that
    each one written in this project derives from PythonLeafSystem; returns the names
    of this project's classes met."""
    context = diagram.CreateDefaultContext()
    ours = set()
    for system in leaf_systems(diagram):
        assert system.GetWitnessFunctions(
            diagram.GetSubsystemContext(system, context)) == [], system.get_name()
        module = inspect.getmodule(type(system))
        if module is not None and module.__name__.startswith("tjhic_drake"):
            assert isinstance(system, PythonLeafSystem), type(system).__name__
            ours.add(type(system).__name__)
    return ours


def test_no_system_of_the_run_has_witness_functions():
    run = build_run(load_scenario(MAIN, "simulation_surface_cleaning",
                                  "{visualization: {enabled: false}}"))
    ours = check_no_witness_functions(run.diagram)
    assert {"CartesianTrajectoryGenerator", "ForwardKinematicsModule",
            "HybridImpedanceModule", "AugmentedTransposeJacobianController",
            "WristForceSensor", "Watchdog", "PadContactForce"} <= ours


def test_no_system_of_the_hardware_client_has_witness_functions():
    from tjhic_drake.hardware.controller_client import make_controller_client

    client = make_controller_client(load_scenario(MAIN, "hardware"))
    assert "SafetyLayer" in check_no_witness_functions(client.run.diagram)


def test_a_python_witness_function_is_still_honoured():
    """The class attribute only caches "not overridden": a subclass that declares a
    witness function through Drake's API gets it."""

    class WithWitness(PythonLeafSystem):
        def __init__(self):
            super().__init__()
            self.DeclareContinuousState(1)
            self._witness = self.MakeWitnessFunction(
                "x", WitnessFunctionDirection.kCrossesZero,
                lambda context: context.get_continuous_state_vector()[0])

        def DoGetWitnessFunctions(self, context):
            return [self._witness]

    system = WithWitness()
    assert len(system.GetWitnessFunctions(system.CreateDefaultContext())) == 1
