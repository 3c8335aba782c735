"""A baseline in the controller's slot: the same ports, plan and diagnostics as TJ-HIC.

::

    estimated_state ──▶ FKM ─┬─ kinematics ─────────────────────────▶ law ── τ ──▶ saturation ──▶ actuation
                             └─ X, z ──▶ CTGM ── X_d, Ẋ_d, Ẍ_d, F_d, S, z_d ──▶ law
    measured_wrench (F_e) ──────────────────────────────────────────▶ law

The FKM and the CTGM are the paper's modules, unchanged, so every kind follows the same
plan (X_d, F_d, S) and is logged the same way. The law is one LeafSystem
(tjhic_drake/baselines: raibert_craig.py, operational_space.py, cartesian_impedance.py),
built on the controller's model of the arm (its masses, as TJ-HIC's gravity) by its
``from_controller_config(arm, config, R_WC)``. Diagnostic outputs: tau_command (before
saturation) and the plan's (contract.PLAN_DIAGNOSTICS).
"""

import typing

from pydrake.math import RotationMatrix
from pydrake.systems.framework import Diagram, DiagramBuilder

from tjhic_drake.controller.arm_model import ArmModel
from tjhic_drake.controller.ctgm import TaskConfig
from tjhic_drake.controller_slot.contract import add_plan_and_limits, export_diagnostics


def baseline_factory(law: typing.Callable, name: str) -> typing.Callable[..., Diagram]:
    """The slot's factory of a baseline whose law is built by ``law(arm, config, R_WC)``
    (a ControllerConfig; the law's own section, or its defaults) and named ``name``
    (module docstring)."""
    def make_baseline_controller(arm: ArmModel, config, task: TaskConfig,
                                 desired_force: float,
                                 R_WC: RotationMatrix = RotationMatrix()) -> Diagram:
        builder = DiagramBuilder()
        fkm, plan, saturation = add_plan_and_limits(builder, arm, config, task,
                                                    desired_force, R_WC, posed_model=True)
        controller_law = builder.AddNamedSystem(name, law(arm, config, R_WC))
        builder.ExportInput(controller_law.GetInputPort("F_e"), "measured_wrench")
        builder.Connect(fkm.GetOutputPort("kinematics"),
                        controller_law.GetInputPort("kinematics"))
        for port in ("X_d", "Xdot_d", "Xddot_d", "F_d", "S", "z_d"):
            builder.Connect(plan[port], controller_law.GetInputPort(port))
        builder.Connect(controller_law.GetOutputPort("tau"), saturation.get_input_port())
        export_diagnostics(builder, fkm, plan,
                           {"tau_command": controller_law.GetOutputPort("tau")})
        diagram = builder.Build()
        diagram.set_name(name)
        return diagram
    make_baseline_controller.__doc__ = (
        f"The {name} baseline in the controller's slot (tjhic_drake.controller_slot."
        f"baseline_controller), with make_tjhic_controller's arguments and ports.")
    return make_baseline_controller
