"""A live run: the controls added to a run's diagram, and the real-time loop.

``--live`` runs the scenario at real time with Meshcat served (its URL printed), the
F_d slider (force_control.LiveForceControl), the target's x, y and yaw sliders
(target_control.LiveTargetControl), the normal's force/position toggle
(selection_toggle.LiveSelectionToggle) and the F_e / F_d readouts (readout.ForceReadout)
in its panel, and two more buttons: "Pause / resume" and "Stop".
Stop ends the run as a finished one (status completed, reason "stopped by the user",
every output written); so does the scenario's duration. What the user changed is in
the outputs: scenario.yaml holds F_d's changes as ``task.force_changes``, the target's
as ``task.target_changes``, the toggle's as ``task.selection_changes``, and the run's
duration up to the stop, so running it again
repeats the session's log sample for sample; metrics.json lists each value read, with
its time (``live_changes``).
"""

import dataclasses as dc
import time
import typing

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.framework import DiagramBuilder

from tjhic_drake.run.live.force_control import LiveForceControl
from tjhic_drake.run.live.readout import ForceReadout
from tjhic_drake.run.live.selection_toggle import LiveSelectionToggle
from tjhic_drake.run.live.target_control import LiveTargetControl

STOP = "Stop"
PAUSE = "Pause / resume"
#: s of wall time between two looks at the buttons while paused
PAUSED_POLL_S = 0.05


@dc.dataclass
class LiveControls:
    """The live run's systems, in its diagram, and the Meshcat they use."""

    meshcat: Meshcat
    force: LiveForceControl
    target: LiveTargetControl
    selection: LiveSelectionToggle
    readout: ForceReadout

    def _context(self, system, context):
        return system.GetMyContextFromRoot(context)

    def task_changes(self, context) -> dict:
        """What the user changed, as TaskConfig fields (``context``: the run's)."""
        return {"force_changes": self.force.changes(self._context(self.force, context)),
                "target_changes": self.target.changes(self._context(self.target, context)),
                "selection_changes": self.selection.changes(
                    self._context(self.selection, context))}

    def user_changes(self, context) -> dict:
        """Every value the controls were read at, with its time (metrics.json's
        ``live_changes``): F_d [t, N], the target [t, dx m, dy m, dyaw degrees] and
        the normal's switches [t, mode: 0 force, 1 position]."""
        return {name: [list(change) for change in system.user_changes(
                    self._context(system, context))]
                for name, system in (("F_d", self.force), ("target", self.target),
                                     ("normal", self.selection))}


def add_live_controls(builder: DiagramBuilder, scenario, meshcat: Meshcat, controller,
                      wrench_port, force_direction_W: np.ndarray) -> LiveControls:
    """The F_d slider and the target sliders feeding ``controller``'s force_changes and
    target_changes inputs, the readouts of ``wrench_port`` (F_e) and the controller's
    F_d, and the two buttons."""
    force = builder.AddNamedSystem("live_force", LiveForceControl(
        meshcat, scenario.task, scenario.desired_force, scenario.live,
        scenario.controller.control_period))
    builder.Connect(force.GetOutputPort("force_changes"),
                    controller.GetInputPort("force_changes"))
    target = builder.AddNamedSystem("live_target", LiveTargetControl(
        meshcat, scenario.live, scenario.controller.control_period))
    builder.Connect(target.GetOutputPort("target_changes"),
                    controller.GetInputPort("target_changes"))
    selection = builder.AddNamedSystem("live_selection", LiveSelectionToggle(
        meshcat, scenario.task, scenario.live, scenario.controller.control_period))
    builder.Connect(selection.GetOutputPort("selection_changes"),
                    controller.GetInputPort("selection_changes"))
    desired = controller.HasOutputPort("F_d")    # (gravity compensation: no force)
    readout = builder.AddNamedSystem("live_readout", ForceReadout(
        meshcat, force_direction_W, scenario.live.force_limits, desired))
    builder.Connect(wrench_port, readout.GetInputPort("F_e"))
    if desired:
        builder.Connect(controller.GetOutputPort("F_d"), readout.GetInputPort("F_d"))
    for name in (PAUSE, STOP):
        if name in meshcat.GetButtonNames():
            meshcat.DeleteButton(name)
        meshcat.AddButton(name)
    return LiveControls(meshcat, force, target, selection, readout)


def run_live(simulator, duration: float, poll_period: float, controls: LiveControls,
             stop, stream) -> typing.Tuple[str, str]:
    """Advances ``simulator`` at real time to ``duration`` in steps of ``poll_period``,
    pausing while "Pause / resume" has been pressed an odd number of times; ("completed"
    | "aborted", reason): Stop or the duration give "completed", a signal (``stop``,
    StopSignals) or the diagram's own termination "aborted"."""
    meshcat = controls.meshcat
    simulator.set_target_realtime_rate(1.0)
    t = simulator.get_context().get_time()
    while t < duration - 1e-12:
        if stop.received:
            return "aborted", stop.reason
        if meshcat.GetButtonClicks(STOP):
            return "completed", "stopped by the user"
        if meshcat.GetButtonClicks(PAUSE) % 2:
            while meshcat.GetButtonClicks(PAUSE) % 2 and not stop.received \
                    and not meshcat.GetButtonClicks(STOP):
                time.sleep(PAUSED_POLL_S)
            simulator.ResetStatistics()            # real time again from here
            continue
        result = simulator.AdvanceTo(min(duration, t + poll_period))
        t = simulator.get_context().get_time()
        if result.reason() == result.ReturnReason.kReachedTerminationCondition:
            return "aborted", result.message()
    print(f"live: reached the scenario's duration, {duration:g} s", file=stream)
    return "completed", ""
