"""A baseline in the controller's slot: the same ports, plan and diagnostics as TJ-HIC.

::

    estimated_state ──▶ FKM ─┬─ kinematics ─────────────────────────▶ law ── τ ──▶ saturation ──▶ actuation
                             └─ X, z ──▶ CTGM ── X_d, Ẋ_d, Ẍ_d, F_d, S, z_d ──▶ law
    measured_wrench (F_e) ──────────────────────────────────────────▶ law

The FKM and the CTGM are the paper's modules, unchanged, so every kind follows the same
plan (X_d, F_d, S) and is logged the same way. The law is one LeafSystem
(raibert_craig.py, operational_space.py, cartesian_impedance.py), built on the
controller's model of the arm (its masses, as TJ-HIC's gravity). Diagnostic outputs:
tau_command (before saturation), X, Xdot, z, sigma_min, sigma_min_e, X_d, Xdot_d, F_d,
S, z_d.
"""

from pydrake.math import RotationMatrix
from pydrake.systems.framework import Diagram, DiagramBuilder

from tjhic_drake.baselines.baseline_config import (
    CartesianImpedanceConfig,
    OperationalSpaceConfig,
    RaibertCraigConfig,
    resolve_targets,
)
from tjhic_drake.baselines.cartesian_impedance import CartesianImpedanceController
from tjhic_drake.baselines.operational_space import OperationalSpaceController
from tjhic_drake.baselines.raibert_craig import RaibertCraigController
from tjhic_drake.controller.arm_model import ArmModel
from tjhic_drake.controller.ctgm import TaskConfig
from tjhic_drake.controller.tjhic_controller import add_plan_and_limits

#: kind → (its config class, the law's system name).
BASELINES = {
    "raibert_craig": (RaibertCraigConfig, "Raibert-Craig"),
    "osc": (OperationalSpaceConfig, "OSC"),
    "impedance": (CartesianImpedanceConfig, "impedance"),
}


def make_baseline_controller(arm: ArmModel, config, task: TaskConfig,
                             desired_force: float,
                             R_WC: RotationMatrix = RotationMatrix()) -> Diagram:
    """The controller of kind ``config.kind`` (a ControllerConfig; its section, or the
    kind's defaults), with make_tjhic_controller's arguments and ports."""
    config_class, name = BASELINES[config.kind]
    section = getattr(config, config.kind) or config_class()
    r = len(config.additional_tasks)
    T = config.control_period
    builder = DiagramBuilder()
    fkm, ctgm, saturation = add_plan_and_limits(builder, arm, config, task, desired_force,
                                                R_WC, posed_model=True)
    if config.kind == "raibert_craig":
        law = RaibertCraigController(arm, section, section.force_damping or
                                     config.hicm.B_force, r, T, R_WC)
    elif config.kind == "osc":
        law = OperationalSpaceController(arm, section,
                                         resolve_targets(section.targets, config), r, T,
                                         R_WC)
    else:
        law = CartesianImpedanceController(arm, resolve_targets(section.targets, config),
                                           r, T, R_WC, section)
    law = builder.AddNamedSystem(name, law)
    builder.ExportInput(law.GetInputPort("F_e"), "measured_wrench")
    builder.Connect(fkm.GetOutputPort("kinematics"), law.GetInputPort("kinematics"))
    for port in ("X_d", "Xdot_d", "Xddot_d", "F_d", "S", "z_d"):
        builder.Connect(ctgm.GetOutputPort(port), law.GetInputPort(port))
    builder.Connect(law.GetOutputPort("tau"), saturation.get_input_port())
    builder.ExportOutput(law.GetOutputPort("tau"), "tau_command")
    for port in ("X", "Xdot", "z", "sigma_min", "sigma_min_e"):
        builder.ExportOutput(fkm.GetOutputPort(port), port)
    for port in ("X_d", "Xdot_d", "F_d", "S", "z_d"):
        builder.ExportOutput(ctgm.GetOutputPort(port), port)
    diagram = builder.Build()
    diagram.set_name(name)
    return diagram
