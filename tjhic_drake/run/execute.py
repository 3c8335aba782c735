"""One run of the TJ-HIC scheme on the station, from scenario to output folder.

:func:`build_run` makes the run's diagram: the station (simulated hardware), the TJ-HIC
controller wired to its ports, and around them, connected to their exported ports only,
the loggers, the watchdog, the true-contact-force monitor and Meshcat. So the top-level
picture is "station ↔ controller" plus instruments, and the controller's own picture is
the paper's Fig. 1. :func:`execute_run` runs it and writes, whatever happens (completed,
watchdog, exception, Ctrl-C), everything logged up to the end into the output folder:

    scenario.yaml        the fully resolved scenario (repeat the run with --scenario_file)
    diagram.dot/svg      the whole diagram, nested (svg where Graphviz is installed)
    controller.dot/svg   the controller alone: the paper's Fig. 1
    log.npz              every signal with its sample times, names and units (signal_log)
    metrics.json         the run's figures of merit (metrics)
    figures/*.png        the paper's figures redrawn from this run (figures)
    recording.html       the Meshcat recording, a self-contained page (visualization)
"""

import dataclasses as dc
import json
import sys
import typing
from pathlib import Path

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.systems.framework import Diagram, DiagramBuilder

from tjhic_drake.controller import make_arm_model, make_tjhic_controller
from tjhic_drake.models import find_body
from tjhic_drake.run.checks import check_scenario_against_arm
from tjhic_drake.run.contact_monitor import PadContactForce
from tjhic_drake.run.figures import write_figures
from tjhic_drake.run.metrics import compute_metrics
from tjhic_drake.run.outputs import write_diagrams, write_scenario
from tjhic_drake.run.signal_log import SignalLoggers, add_signal_loggers, save_log
from tjhic_drake.run.simulate import RunStatus, run_simulation
from tjhic_drake.run.visualization import Visualization, add_visualization
from tjhic_drake.run.watchdog import Watchdog
from tjhic_drake.station import WRENCH_PORT, make_station


@dc.dataclass
class TjhicRun:
    """A built run: the diagram and handles to what is inside."""

    scenario: object
    diagram: Diagram
    station: Diagram
    controller: Diagram
    loggers: SignalLoggers
    visualization: typing.Optional[Visualization]
    #: the task frame's orientation in W (S, F_d and the impedance act on its axes)
    R_WC: RotationMatrix


@dc.dataclass
class StationAndController:
    """The station and the controller in one builder, their loop closed."""

    station: Diagram
    controller: Diagram
    #: the task frame's orientation in W (S, F_d and the impedance act on its axes)
    R_WC: RotationMatrix


def add_closed_loop(builder: DiagramBuilder, scenario) -> StationAndController:
    """Checks ``scenario`` (validated; see load_scenario) against the arm's model, adds
    the station and the TJ-HIC controller to ``builder`` and closes the loop through
    their ports: state and wrench to the controller, actuation back. This alone, with no
    instruments, is what the benchmark's variant C and the modal analysis use."""
    arm = make_arm_model(scenario.directives, scenario.station.end_effector_frame,
                         scenario.controller.controller_model)
    R_WC = task_frame(scenario, arm)
    check_scenario_against_arm(scenario, arm, R_WC)
    station = builder.AddSystem(make_station(scenario))
    controller = builder.AddSystem(make_tjhic_controller(
        arm, scenario.controller, scenario.task, scenario.desired_force, R_WC))
    robot = scenario.station.robot_model
    builder.Connect(station.GetOutputPort(f"{robot}.state_estimated"),
                    controller.GetInputPort("estimated_state"))
    builder.Connect(station.GetOutputPort(WRENCH_PORT),
                    controller.GetInputPort("measured_wrench"))
    builder.Connect(controller.GetOutputPort("actuation"),
                    station.GetInputPort(f"{robot}.actuation"))
    return StationAndController(station, controller, R_WC)


def build_run(scenario) -> TjhicRun:
    """The run diagram of ``scenario`` (validated; see load_scenario): the closed loop
    (add_closed_loop), then the loggers, the watchdog and (if enabled) Meshcat."""
    builder = DiagramBuilder()
    loop = add_closed_loop(builder, scenario)
    station, controller, R_WC = loop.station, loop.controller, loop.R_WC
    robot = scenario.station.robot_model

    plant = station.GetSubsystemByName("plant")
    contact = builder.AddNamedSystem("contact_force", PadContactForce(
        plant, find_body(plant, scenario.station.pad_body, "station.pad_body")))
    builder.Connect(station.GetOutputPort("contact_results"),
                    contact.GetInputPort("contact_results"))
    ports = {name: controller.GetOutputPort(name) for name in (
        "F_d", "S", "X", "X_d", "Xdot_d", "X_r", "tau_command", "z", "z_d", "y_err",
        "sigma_min")}
    ports.update({
        "F_e": station.GetOutputPort(WRENCH_PORT),
        "f_contact": contact.GetOutputPort("f_contact"),
        "q": station.GetOutputPort(f"{robot}.position_measured"),
        "v": station.GetOutputPort(f"{robot}.velocity_estimated"),
        "tau_applied": controller.GetOutputPort("actuation"),
    })
    loggers = add_signal_loggers(builder, ports, scenario.logging.period)
    if scenario.watchdog.enabled:
        watchdog = builder.AddNamedSystem("watchdog", Watchdog(
            scenario.watchdog, plant.GetPositionLowerLimits(),
            plant.GetPositionUpperLimits()))
        builder.Connect(station.GetOutputPort(f"{robot}.state_estimated"),
                        watchdog.GetInputPort("state"))
        for name in ("tau_command", "F_e", "X", "sigma_min", "f_contact"):
            builder.Connect(ports[name], watchdog.GetInputPort(name))
    visualization = add_visualization(builder, station, scenario.visualization)
    diagram = builder.Build()
    diagram.set_name("run")
    return TjhicRun(scenario, diagram, station, controller, loggers, visualization, R_WC)


def task_frame(scenario, arm) -> RotationMatrix:
    """R_WC of scenario.task.frame: W, or the surface's frame: the table body's
    orientation in the arm's model, tilted by surface.tilt_deg about W's x as the station
    tilts it (make_station.placed_table_directives)."""
    if scenario.task.frame == "world":
        return RotationMatrix()
    plant = arm.plant
    table = find_body(plant, scenario.station.table_body, "station.table_body")
    R_WT = plant.EvalBodyPoseInWorld(plant.CreateDefaultContext(), table).rotation()
    if scenario.surface.tilt_deg == 0.0:
        return R_WT
    return RotationMatrix.MakeXRotation(np.radians(scenario.surface.tilt_deg)) @ R_WT


def format_metrics(metrics: dict) -> str:
    """A short human summary of metrics.json."""
    def fmt(key, unit="", scale=1.0, digits=3):
        value = metrics.get(key)
        return "—" if value is None else f"{value * scale:.{digits}g}{unit}"

    lines = [
        f"status: {metrics['status']}" + (f" ({metrics['reason']})" if metrics["reason"]
                                          else ""),
        f"simulated {fmt('sim_time_s', ' s')} in {fmt('wall_time_s', ' s')} "
        f"(real-time factor {fmt('realtime_factor')})",
        f"F_d = {fmt('desired_force_N', ' N')}; first contact at "
        f"{fmt('contact_time_s', ' s')}; force settled (±5 %) at "
        f"{fmt('force_settle_time_s', ' s')}",
        f"steady force error: max {fmt('force_error_steady_max_N', ' N')}, "
        f"RMS {fmt('force_error_steady_rms_N', ' N')}; while sliding RMS "
        f"{fmt('force_error_moving_rms_N', ' N')}",
        f"max position error {fmt('position_error_max_m', ' mm', 1e3)}, tracking "
        f"{fmt('tracking_error_max_m', ' mm', 1e3)}, orientation "
        f"{fmt('orientation_error_max_rad', ' mrad', 1e3)}, posture "
        f"{fmt('posture_error_max_rad', ' mrad', 1e3)}",
    ]
    return "\n".join(lines)


def execute_run(scenario, out_dir: Path, progress: bool = True,
                stream=sys.stdout) -> dict:
    """Builds and runs ``scenario``, writes the output folder, returns the metrics."""
    out_dir = Path(out_dir)
    run = build_run(scenario)
    write_scenario(scenario, out_dir)
    write_diagrams(run.diagram, run.controller, out_dir)

    def start(simulator):
        if run.visualization is not None:
            run.visualization.start_recording()

    status, simulator = run_simulation(run.diagram, scenario.simulation_duration,
                                       progress=progress, before_start=start,
                                       stream=stream)
    return write_results(run, simulator.get_context(), status, out_dir, stream)


def write_results(run: TjhicRun, context, status: RunStatus, out_dir: Path,
                  stream=sys.stdout) -> dict:
    """log.npz, metrics.json, figures and recording.html of a finished (or stopped) run."""
    log = run.loggers.extract(context)
    save_log(log, out_dir / "log.npz")
    metrics = compute_metrics(log, run.scenario, status, run.R_WC)
    (out_dir / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    figures = write_figures(log, run.scenario.figures, run.R_WC,
                            run.scenario.task.force_direction, out_dir) \
        if log["t"].size else []
    html = None
    if run.visualization is not None:
        html = run.visualization.write_html(out_dir / "recording.html")
    print(format_metrics(metrics), file=stream)
    print(f"wrote {out_dir}/:", file=stream)
    if html:
        print(f"  recording  {html}   (open it in a browser)", file=stream)
    print(f"  figures    {out_dir / 'figures'}/ ({len(figures)}: "
          f"{', '.join(p.name for p in figures)})", file=stream)
    print(f"  metrics    {out_dir / 'metrics.json'}", file=stream)
    print(f"  log        {out_dir / 'log.npz'}; scenario {out_dir / 'scenario.yaml'}; "
          f"diagrams {out_dir / 'diagram.dot'}, {out_dir / 'controller.dot'}",
          file=stream)
    return metrics


def run_script(script: str, description: str, scenario_name: str,
               argv: typing.Optional[typing.Sequence[str]] = None) -> None:
    """The whole of a diagram script: arguments (``argv``, default the command line),
    scenario, run, outputs, exit status (0 completed, 1 aborted, 2 bad input)."""
    from tjhic_drake.run.cli import make_argument_parser, prepare_output_dir, run_main
    from tjhic_drake.run.scenario import load_scenario

    def main(args) -> int:
        scenario = load_scenario(args.scenario_file, args.scenario_name,
                                 args.scenario_text)
        out = prepare_output_dir(args.out)
        print(f"{script}: {args.scenario_name}, {scenario.simulation_duration:g} s "
              f"simulated; writing to {out}/")
        metrics = execute_run(scenario, out)
        return 0 if metrics["status"] == "completed" else 1

    run_main(main, make_argument_parser(script, description, scenario_name), argv)
