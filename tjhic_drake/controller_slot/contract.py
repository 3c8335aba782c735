"""The controller's slot: the ports every controller a scenario can name has, and the
plan and limits they all share.

The contract. A controller in the slot is a Diagram with::

    estimated_state (2n: q, q̇), measured_wrench (6: F_e, paper order [f; τ], in W
    about E; absent for a controller that controls no force), force_changes,
    target_changes and selection_changes (abstract, optional: F_d's, the target's and
    the normal's force/position changes from a live session, tjhic_drake.run.live)
        ──▶ controller ──▶ actuation (n, saturated at the effort limits)

and, for the loggers and monitors, those of :data:`DIAGNOSTICS` it has, under these
names (tjhic_drake.run.signal_log logs each one present). It sees only what a real
arm's driver gives: the joint state and the wrist sensor's wrench. Its factory has one
signature, ``factory(arm, config, task, desired_force, R_WC) -> Diagram`` (the
registry: tjhic_drake.controller_slot.registry).

Every kind builds on :func:`add_plan_and_limits`: the paper's FKM on the controller's
model of the arm, the CTGM's plan started from the FKM's pose, and Drake's Saturation
at the effort limits; so every kind follows the same plan (X_d, F_d, S) and is logged
the same way.
"""

import typing

from pydrake.math import RotationMatrix
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import Demultiplexer, Saturation

from tjhic_drake.controller.arm_model import ArmModel
from tjhic_drake.controller.ctgm import (
    DESIRED_SIGNALS,
    CartesianTrajectoryGenerator,
    TaskConfig,
)
from tjhic_drake.controller.fkm import ForwardKinematicsModule

#: The diagnostic outputs a controller in the slot may export, in the order they are
#: exported: name → what it is (signal_log.SIGNALS has the units).
DIAGNOSTICS = {
    "tau_command": "the torque before saturation",
    "y_err": "the inner loop's task error ỹ (TJ-HIC's ATJCM)",
    "X": "the measured pose of E (FKM)",
    "Xdot": "the measured twist of E (FKM)",
    "z": "the additional tasks' values (FKM)",
    "sigma_min": "the augmented Jacobian's smallest singular value (FKM)",
    "sigma_min_e": "J_e's smallest singular value (FKM)",
    "X_d": "the desired pose (CTGM)",
    "Xdot_d": "the desired twist (CTGM)",
    "F_d": "the desired wrench (CTGM; absent where no force is controlled)",
    "S": "the selection (CTGM)",
    "z_d": "the additional tasks' targets (CTGM)",
    "X_r": "the reference the held torque was computed from (TJ-HIC's HICM, as the "
           "ATJCM used it)",
    "contact_stiffness": "the surface's stiffness as the HICM estimates it, per "
                         "translational axis of the task frame (TJ-HIC's HICM; 0: none)",
    "task_frame": "the moving task frame's R_WC (TJ-HIC with task.frame surface_normal)",
}

#: The plan's diagnostics, exported by every kind from its FKM and CTGM.
PLAN_DIAGNOSTICS = {"X": "FKM", "Xdot": "FKM", "z": "FKM", "sigma_min": "FKM",
                    "sigma_min_e": "FKM", "X_d": "CTGM", "Xdot_d": "CTGM", "F_d": "CTGM",
                    "S": "CTGM", "z_d": "CTGM"}


def add_plan_and_limits(builder: DiagramBuilder, arm: ArmModel, config,
                        task: TaskConfig, desired_force: float,
                        R_WC: RotationMatrix = RotationMatrix(),
                        posed_model: bool = False, surface=None) -> tuple:
    """What every controller in the slot shares: the paper's FKM on the controller's
    model (``config``: a ControllerConfig, for its additional tasks and control period),
    fed by the exported input ``estimated_state`` (``posed_model``: its model Context
    posed at every state, for a law that evaluates the dynamics there, which also
    computes its own g(q); else the compiled chain where it applies); the CTGM's plan,
    started from the FKM's pose; and Drake's Saturation at the effort limits, exported
    as ``actuation``. Returns (FKM, plan, saturation): ``plan`` maps each of the CTGM's
    signals (DESIRED_SIGNALS, ``z_d``, and ``desired``, all of them in one port) to its
    output port; the caller connects its torque to the saturation's input. ``surface``:
    the surface's SurfaceGeometry, which a raster (task.path) is laid on."""
    fkm = builder.AddNamedSystem("FKM", ForwardKinematicsModule(
        arm.plant, arm.end_effector_frame, config.additional_tasks, arm.context,
        compiled=not posed_model, gravity=not posed_model))
    ctgm = builder.AddNamedSystem("CTGM", CartesianTrajectoryGenerator(
        task, desired_force, [t.target for t in config.additional_tasks],
        config.control_period, R_WC, surface))
    # Each desired signal on a port of its own, from the CTGM's one port (C++: no Python
    # runs for a logger or a baseline that reads one).
    split = builder.AddNamedSystem("CTGM_signals", Demultiplexer(
        [size for _, size in DESIRED_SIGNALS]))
    builder.Connect(ctgm.GetOutputPort("desired"), split.get_input_port())
    plan = {name: split.get_output_port(i) for i, (name, _) in enumerate(DESIRED_SIGNALS)}
    plan.update(desired=ctgm.GetOutputPort("desired"), z_d=ctgm.GetOutputPort("z_d"))
    saturation = builder.AddNamedSystem(
        "torque_saturation", Saturation(-arm.effort_limits, arm.effort_limits))
    builder.ExportInput(fkm.GetInputPort("state"), "estimated_state")
    # F_d's, the target's and the selection's live changes (tjhic_drake.run.live
    # connects them; left unconnected, the CTGM follows its own profile and path)
    for name in ("force_changes", "target_changes", "selection_changes"):
        builder.ExportInput(ctgm.GetInputPort(name), name)
    for name in ("X", "z"):
        builder.Connect(fkm.GetOutputPort(name), ctgm.GetInputPort(name))
    builder.ExportOutput(saturation.get_output_port(), "actuation")
    return fkm, plan, saturation


def export_diagnostics(builder: DiagramBuilder, fkm, plan: typing.Mapping[str, OutputPort],
                       own: typing.Mapping[str, OutputPort],
                       without: typing.Collection[str] = ()) -> None:
    """Exports the diagnostics in DIAGNOSTICS' order: the plan's (PLAN_DIAGNOSTICS, from
    ``fkm`` and ``plan``, add_plan_and_limits' ports of the CTGM's signals; less
    ``without``) and the kind's ``own`` (name → port)."""
    unknown = set(own) - set(DIAGNOSTICS)
    assert not unknown, f"not diagnostics of the slot: {sorted(unknown)}"
    for name in DIAGNOSTICS:
        if name in own:
            builder.ExportOutput(own[name], name)
        elif name in PLAN_DIAGNOSTICS and name not in without:
            builder.ExportOutput(plan[name] if PLAN_DIAGNOSTICS[name] == "CTGM"
                                 else fkm.GetOutputPort(name), name)


def diagnostic_ports(controller, among: typing.Collection[str] = DIAGNOSTICS
                     ) -> typing.Dict[str, OutputPort]:
    """The diagnostics ``controller`` (a Diagram in the slot) exports, of those named
    ``among`` (the log's: signal_log.SIGNALS, which leaves Xdot out): name → port."""
    return {name: controller.GetOutputPort(name) for name in DIAGNOSTICS
            if name in among and controller.HasOutputPort(name)}
