"""Gravity compensation alone, in the controller's slot: the station's simplest client.

``diagrams/hold_home.py`` runs it (``controller.kind: gravity_compensation``) to show the station (the arm, the wrist sensor and pad,
the table) with no TJ-HIC: the torque is Drake's InverseDynamics in gravity mode on the
controller's model of the arm, τ = g(q), saturated at the effort limits. So that a run
of it has the same log, metrics, figures and watchdog as a TJ-HIC run, it carries the
paper's FKM (X, Ẋ, z, σ_min) and CTGM (the desired path: the start pose, held) for its
diagnostic outputs; X_d − X is then how far the arm drifts from where it started.

Ports::

    estimated_state (2n) ──▶ gravity compensation ──▶ actuation (n, saturated)

and the diagnostics tau_command (n, g(q) before saturation), X, Xdot, z, sigma_min,
sigma_min_e,
X_d, Xdot_d, S, z_d. It has no measured_wrench input, and no F_d, X_r or y_err: it
controls no force.
"""

from pydrake.math import RotationMatrix
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import Diagram, DiagramBuilder

from tjhic_drake.controller.arm_model import ArmModel
from tjhic_drake.controller.ctgm import TaskConfig
from tjhic_drake.controller_slot.contract import add_plan_and_limits, export_diagnostics


def make_gravity_compensation_controller(arm: ArmModel, config, task: TaskConfig,
                                         desired_force: float,
                                         R_WC: RotationMatrix = RotationMatrix()
                                         ) -> Diagram:
    """The Diagram "gravity compensation" (module docstring); the same arguments as
    make_tjhic_controller, of which it uses the additional tasks (for z) and the control
    period (for the CTGM)."""
    builder = DiagramBuilder()
    fkm, plan, saturation = add_plan_and_limits(builder, arm, config, task, desired_force,
                                                R_WC)
    gravity = builder.AddNamedSystem("gravity", InverseDynamics(
        arm.plant, InverseDynamics.InverseDynamicsMode.kGravityCompensation, arm.context))
    builder.ConnectInput("estimated_state", gravity.get_input_port_estimated_state())
    builder.Connect(gravity.get_output_port_generalized_force(),
                    saturation.get_input_port())
    export_diagnostics(builder, fkm, plan,
                       {"tau_command": gravity.get_output_port_generalized_force()},
                       without=("F_d",))
    diagram = builder.Build()
    diagram.set_name("gravity compensation")
    return diagram
