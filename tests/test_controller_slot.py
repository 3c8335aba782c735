"""The controller's slot: every registered kind keeps the port contract, and a new kind
is one factory and one registry line (a fifth, toy kind here), its section a field of
the scenario's ``controller`` by itself."""

import dataclasses as dc
import io

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, Demultiplexer, Gain
from tjhic_drake.controller_slot import (
    CONTROLLERS,
    DIAGNOSTICS,
    ControllerKind,
    add_plan_and_limits,
)
from tjhic_drake.controller_slot.contract import export_diagnostics
from tjhic_drake.controller_slot.controller_config import make_controller_config
from tjhic_drake.errors import ConfigurationError
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import execute_run, task_frame
from tjhic_drake.run.gains import resolve_gains
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.run.signal_log import load_log

HOLD_HOME = DIAGRAMS_DIR / "hold_home.scenario.yaml"
MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"
DAMPING = 2.0        # N·m·s/rad, the toy's joint damper


@pytest.mark.parametrize("kind", list(CONTROLLERS))
def test_every_registered_kind_keeps_the_port_contract(kind):
    """Built by its factory for REDIESTRO, each kind has estimated_state (2n) in and
    actuation (n) out, measured_wrench (6) exactly when it controls force, and no
    output outside actuation and DIAGNOSTICS."""
    scenario = load_scenario(MAIN, "simulation_surface_cleaning",
                             f"{{controller: {{kind: {kind}, gains: explicit}}}}")
    arm = scenario.arm_model()
    R_WC = task_frame(scenario, arm)
    gains = resolve_gains(scenario, arm, R_WC)
    controller = CONTROLLERS[kind].factory(arm, gains.controller, scenario.task,
                                           scenario.desired_force, R_WC)
    n = arm.num_joints
    assert controller.GetInputPort("estimated_state").size() == 2 * n
    assert controller.GetOutputPort("actuation").size() == n
    assert controller.HasInputPort("measured_wrench") == CONTROLLERS[kind].controls_force
    outputs = [controller.get_output_port(i).get_name()
               for i in range(controller.num_output_ports())]
    assert outputs[0] == "actuation" and set(outputs[1:]) <= set(DIAGNOSTICS)
    assert outputs[1:] == [name for name in DIAGNOSTICS if name in outputs]  # in order
    assert ("F_d" in outputs) == CONTROLLERS[kind].controls_force


@dc.dataclass
class DamperSection:
    """The toy's section: its joint damper."""

    damping: float = DAMPING

    def validate(self, field: str) -> None:
        if not self.damping >= 0:
            raise ConfigurationError(f"{field}.damping", "must be ≥ 0")


def make_damped_gravity_controller(arm, config, task, desired_force, R_WC):
    """The toy: τ = g(q) − c q̇ (Drake's InverseDynamics in gravity mode, a Gain on q̇),
    on the slot's shared plan and limits."""
    builder = DiagramBuilder()
    fkm, plan, saturation = add_plan_and_limits(builder, arm, config, task,
                                                desired_force, R_WC)
    n = arm.num_joints
    gravity = builder.AddSystem(InverseDynamics(
        arm.plant, InverseDynamics.InverseDynamicsMode.kGravityCompensation, arm.context))
    split = builder.AddSystem(Demultiplexer([n, n]))
    section = getattr(config, "toy", None) or DamperSection()
    damper = builder.AddSystem(Gain(-section.damping, n))
    total = builder.AddSystem(Adder(2, n))
    builder.ConnectInput("estimated_state", gravity.get_input_port_estimated_state())
    builder.ConnectInput("estimated_state", split.get_input_port())
    builder.Connect(split.get_output_port(1), damper.get_input_port())
    builder.Connect(gravity.get_output_port_generalized_force(), total.get_input_port(0))
    builder.Connect(damper.get_output_port(), total.get_input_port(1))
    builder.Connect(total.get_output_port(), saturation.get_input_port())
    export_diagnostics(builder, fkm, plan, {"tau_command": total.get_output_port()},
                       without=("F_d",))
    return builder.Build()


def test_a_kind_s_section_becomes_a_field_of_the_controller_config(monkeypatch):
    """Registered with a section, a kind is an optional field of the controller's
    dataclass named as the kind, loaded from YAML by Drake's yaml_load_typed and
    validated: only with its own kind; the registry's other kinds keep theirs."""
    from pydrake.common.yaml import yaml_load_typed

    from tjhic_drake.controller_slot import controller_config

    registry = {**CONTROLLERS, "toy": ControllerKind(
        DamperSection, make_damped_gravity_controller, controls_force=False)}
    Config = make_controller_config(registry)
    fields = {f.name for f in dc.fields(Config)}
    assert "toy" in fields
    assert {k for k in CONTROLLERS if CONTROLLERS[k].section} <= fields
    monkeypatch.setattr(controller_config, "CONTROLLERS", registry)
    config = yaml_load_typed(schema=Config, data="{kind: toy, toy: {damping: 3.0}}")
    assert config.toy == DamperSection(3.0)
    config.validate("controller")
    other = yaml_load_typed(schema=Config, data="{kind: tjhic, toy: {damping: 3.0}}")
    with pytest.raises(ConfigurationError, match="controller.toy"):
        other.validate("controller")


def test_a_fifth_kind_is_one_factory_and_one_registry_line(tmp_path, monkeypatch):
    """Registered with one line, the toy runs as a scenario's controller.kind through
    the whole run (log, metrics). Its logged command is g(q) − c q̇ at the logged state:
    MultibodyPlant's CalcGravityGeneralizedForces (independent of the InverseDynamics
    the toy uses) to 1e-9 N·m."""
    monkeypatch.setitem(CONTROLLERS, "toy", ControllerKind(
        None, make_damped_gravity_controller, controls_force=False))
    scenario = load_scenario(HOLD_HOME, "hold_home", "{simulation_duration: 0.3, "
                             "controller: {kind: toy}}")
    metrics = execute_run(scenario, tmp_path, progress=False, stream=io.StringIO())
    assert metrics["status"] == "completed", metrics["reason"]
    log, _ = load_log(tmp_path / "log.npz")
    plant: MultibodyPlant = scenario.arm_model().plant
    context = plant.CreateDefaultContext()
    for q, v, tau in zip(log["q"][::50], log["v"][::50], log["tau_command"][::50]):
        plant.SetPositions(context, q)
        np.testing.assert_allclose(
            tau, -plant.CalcGravityGeneralizedForces(context) - DAMPING * v, atol=1e-9)
