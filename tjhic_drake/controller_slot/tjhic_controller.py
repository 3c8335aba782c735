"""The TJ-HIC controller: the paper's Fig. 1 as one Drake Diagram named "TJ-HIC".

::

    estimated_state ──▶ FKM ─┬─ kinematics (q, q̇, X, Z, J) ──────────────────────▶ ATJCM
                             ├─ X, z ──▶ CTGM ─┬─ desired: X_d … S ───────▶ HICM      ▲ ▲
                             └─ X, Ẋ ──────────┼───────────────────────────▶ HICM      │ │
    measured_wrench (F_e) ─────────────────────┼───────────────────────────▶ HICM ─X_r─┘ │
                                               └─ Z_d ───────────────────────────────────┘
    ATJCM ── τ ──▶ torque_saturation ──▶ actuation

The controller sees only what a real arm's driver gives: the joint state and the wrist
sensor's wrench (the station's ports). Inside are the paper's four modules, each its own
LeafSystem named as in the paper (so ``GetGraphvizString()`` reads like Fig. 1), and
Drake's Saturation at the actuators' effort limits. It runs unchanged on any arm with
n ≥ 6 joints and r = n − 6 additional tasks (none for a 6-joint arm).

Ports::

    estimated_state (2n), measured_wrench (6: F_e, paper order [f; τ], in W about E)
        ──▶ TJ-HIC ──▶ actuation (n, saturated)

and, for loggers and monitors (read-only views of the modules' outputs): tau_command
(n, before saturation), X (12), Xdot (6), z (r), sigma_min (1), sigma_min_e (1), X_d
(12), Xdot_d (6),
F_d (6), S (6), z_d (r), X_r (12), y_err (n). tau_command, y_err and X_r are those of
one tick of the ATJCM: X_r is the reference the held torque was computed from (the
HICM's own output is one period ahead of it, see the timeline below).

Timeline of one control tick (period T, a multiple of the plant's step h; for T = h):

1. The plant steps from t_k to t_k + h with the torque held since the last tick, and
   samples its outputs (the weld's reaction force over that step); in the same phase the
   CTGM writes the desired values of t_k + h. (Both are unrestricted updates.)
2. Then, seeing the new state q(t_k + h): the FKM computes the kinematics; the HICM
   integrates eq. (5) over the next period with the sensor's new F_e; the ATJCM computes
   τ from q(t_k + h) and the HICM's reference X_r, and holds it. (Discrete updates,
   simultaneous among themselves.)

So the torque applied over [t, t + T) is a function of the state at t, with no
computational latency: an ideal sampled controller with zero-order hold. The ATJCM uses
the reference X_r the HICM holds at that tick (computed from the previous tick's
inputs), as in any cascade of sampled loops. Loggers sample at the start of a tick.
"""

from pydrake.math import RotationMatrix
from pydrake.systems.framework import Diagram, DiagramBuilder

from tjhic_drake.controller.arm_model import ArmModel
from tjhic_drake.controller.atjcm import AugmentedTransposeJacobianController
from tjhic_drake.controller.ctgm import TaskConfig
from tjhic_drake.controller.hicm import HybridImpedanceModule
from tjhic_drake.controller.surface_frame import SurfaceNormalFrame
from tjhic_drake.controller_slot.contract import add_plan_and_limits, export_diagnostics


def make_tjhic_controller(arm: ArmModel, config, task: TaskConfig,
                          desired_force: float,
                          R_WC: RotationMatrix = RotationMatrix(),
                          surface=None) -> Diagram:
    """The TJ-HIC controller for ``arm`` (module docstring: ports and timeline).

    Args:
        arm: the controller's model of the arm (tjhic_drake.controller.make_arm_model).
        config: the slot's ControllerConfig (validated): gains (every ATJCM gain
            given: a scenario's, resolved by tjhic_drake.run.gains.resolve_gains),
            impedance, additional tasks, control period.
        task: the CTGM's desired path, force profile and selection (validated).
        desired_force: N, F_d along task.force_direction.
        R_WC: orientation in W of the task frame C in which S, F_d, the impedance and
            the waypoints' offsets are expressed (task.frame, resolved by the caller:
            the surface's frame, or W; with task.frame "surface_normal" the nominal
            frame C₀ that SurfaceNormalFrame turns).
        surface: the surface's SurfaceGeometry (tjhic_drake.surface_geometry), for a
            raster (task.path) and the model's normal (task.normal_from "model").
    """
    if not config.atjcm.complete:
        raise ValueError("make_tjhic_controller needs every ATJCM gain (K_p, sigma, K_v): "
                         "resolve a scenario's with tjhic_drake.run.gains.resolve_gains, "
                         "or give them")
    T = config.control_period
    builder = DiagramBuilder()
    fkm, plan, saturation = add_plan_and_limits(builder, arm, config, task, desired_force,
                                                R_WC, surface=surface)
    moving = task.frame == "surface_normal"
    hicm = builder.AddNamedSystem("HICM", HybridImpedanceModule(config.hicm, T, R_WC,
                                                                moving))
    own = {}
    if moving:
        frame = builder.AddNamedSystem("task_frame", SurfaceNormalFrame(
            R_WC.matrix(), task.normal_from, surface, task.normal_gain,
            abs(desired_force) / 2, T))
        builder.Connect(fkm.GetOutputPort("X"), frame.GetInputPort("X"))
        builder.Connect(plan["X_d"], frame.GetInputPort("X_d"))
        builder.Connect(frame.GetOutputPort("R_WC"), hicm.GetInputPort("task_frame"))
        builder.Connect(frame.GetOutputPort("R_WF"),
                        plan["desired"].get_system().GetInputPort("task_frame"))
        own["task_frame"] = frame.GetOutputPort("R_WC")
    atjcm = builder.AddNamedSystem("ATJCM", AugmentedTransposeJacobianController(
        arm.plant, config.atjcm, T, controller_context=arm.context,
        gravity_from_kinematics=True))
    if moving:
        builder.ConnectInput(builder.ExportInput(hicm.GetInputPort("F_e"),
                                                 "measured_wrench"),
                             frame.GetInputPort("F_e"))
    else:
        builder.ExportInput(hicm.GetInputPort("F_e"), "measured_wrench")
    builder.Connect(fkm.GetOutputPort("kinematics"), atjcm.GetInputPort("kinematics"))
    for name in ("X", "Xdot"):
        builder.Connect(fkm.GetOutputPort(name), hicm.GetInputPort(name))
    builder.Connect(plan["desired"], hicm.GetInputPort("desired"))
    builder.Connect(plan["z_d"], atjcm.GetInputPort("z_d"))
    builder.Connect(hicm.GetOutputPort("X_r"), atjcm.GetInputPort("X_r"))
    builder.Connect(hicm.GetOutputPort("Xdot_r"), atjcm.GetInputPort("Xdot_r"))
    builder.Connect(atjcm.GetOutputPort("tau"), saturation.get_input_port())
    export_diagnostics(builder, fkm, plan, {
        "tau_command": atjcm.GetOutputPort("tau"), "y_err": atjcm.GetOutputPort("y_err"),
        "X_r": atjcm.GetOutputPort("X_r_used"),
        "contact_stiffness": hicm.GetOutputPort("contact_stiffness"), **own})
    diagram = builder.Build()
    diagram.set_name("TJ-HIC")
    return diagram
