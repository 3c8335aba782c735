"""One run of the TJ-HIC scheme on the station, from scenario to output folder.

:func:`build_run` makes the run's diagram: the station (simulated hardware), the TJ-HIC
controller wired to its ports, and around them, connected to their exported ports only,
the loggers, the watchdog, the true-contact-force monitor and Meshcat. So the top-level
picture is "station ↔ controller" plus instruments, and the controller's own picture is
the paper's Fig. 1. :func:`execute_run` runs it and writes, whatever happens (completed,
watchdog, exception, Ctrl-C, SIGTERM, a full disk), everything logged up to the end into
the output folder, which holds that run only (run.output_folder), each file written
whole or not at all, in this order (metrics.json last, marking a complete folder):

    scenario.yaml        the fully resolved scenario (repeat the run with --scenario_file)
    gains.yaml           the controller's gains as the run used them (derived for the
                         rate, or the scenario's), as a block to paste into a scenario
    diagram.dot/svg      the whole diagram, nested (svg where Graphviz is installed)
    controller.dot/svg   the controller alone: the paper's Fig. 1
    log.npz              every signal with its sample times, names and units (signal_log)
    recording.html       the Meshcat recording, a self-contained page (visualization)
    figures/*.png        the paper's figures redrawn from this run (figures)
    metrics.json         the run's figures of merit (metrics), and which files were written

The controller is the one ``controller.kind`` names (TJ-HIC by default, a baseline, or
the gravity compensation of diagrams/hold_home.py), built by its factory in
tjhic_drake.controller_slot's registry.
"""

import contextlib
import dataclasses as dc
import math
import os
import shutil
import sys
import typing
from pathlib import Path

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.systems.framework import Diagram, DiagramBuilder
from tjhic_drake.controller_slot import diagnostic_ports, make_controller
from tjhic_drake.errors import ConfigurationError, TjhicDrakeError, config_error, shorten
from tjhic_drake.models import find_body
from tjhic_drake.run.checks import check_scenario_against_arm
from tjhic_drake.run.contact_monitor import PadContactForce
from tjhic_drake.run.gains import ResolvedGains, resolve_gains
from tjhic_drake.run.live.live_config import poll_every
from tjhic_drake.run.live.session import STOP, LiveControls, add_live_controls, run_live
from tjhic_drake.run.figures import default_figures, write_figures
from tjhic_drake.run.metrics import compute_metrics, metrics_json
from tjhic_drake.run.output_folder import (
    OutputWriter,
    claim_output_dir,
    prepare_output_dir,
)
from tjhic_drake.run.outputs import write_diagrams, write_scenario
from tjhic_drake.run.verdict import judge
from tjhic_drake.run.signal_log import SIGNALS, SignalLoggers, add_signal_loggers, save_log
from tjhic_drake.run.simulate import RunStatus, StopSignals, check_interval, run_simulation
from tjhic_drake.run.visualization import Visualization, add_visualization
from tjhic_drake.run.watchdog import Watchdog
from tjhic_drake.station import WRENCH_PORT, make_station
from tjhic_drake.surface_geometry import SurfaceGeometry

if typing.TYPE_CHECKING:
    from tjhic_drake.run.scenario import Scenario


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
    #: the controller's gains and where they came from (tjhic_drake.run.gains)
    gains: ResolvedGains
    #: N·m, the arm's effort limits (the verdict's torque headroom; None: unknown)
    effort_limits: typing.Optional[np.ndarray] = None
    #: a live run's controls (tjhic_drake.run.live; None: not live)
    live: "LiveControls | None" = None
    #: s, the longest run whose outputs fit in memory and on disk (check_outputs_fit)
    longest_duration: float = math.inf
    #: the surface's geometry (None for a mesh): the metrics' normals and coverage
    surface: "SurfaceGeometry | None" = None


@dc.dataclass
class StationAndController:
    """The station and the controller in one builder, their loop closed."""

    station: Diagram
    controller: Diagram
    #: the task frame's orientation in W (S, F_d and the impedance act on its axes)
    R_WC: RotationMatrix
    #: the controller's configuration with its gains, and where they came from
    gains: ResolvedGains
    #: N·m, the arm's effort limits (the controller's model's)
    effort_limits: typing.Optional[np.ndarray] = None
    #: the surface's geometry (surface_geometry)
    surface: "SurfaceGeometry | None" = None


def add_closed_loop(builder: DiagramBuilder, scenario) -> StationAndController:
    """Checks ``scenario`` (validated; see load_scenario) against the arm's model,
    resolves the controller's gains (tjhic_drake.run.gains: derived for the rate, or
    explicit), adds the station and the controller ``controller.kind`` names (by default
    TJ-HIC; tjhic_drake.controller_slot's registry) to ``builder``
    and closes the loop through their ports: state and wrench to the controller,
    actuation back. This alone, with no instruments, is what the benchmark's variant C
    and the modal analysis use."""
    arm = scenario.arm_model()
    R_WC = task_frame(scenario, arm)
    check_scenario_against_arm(scenario, arm, R_WC)
    gains = resolve_gains(scenario, arm, R_WC)
    surface = surface_geometry(scenario, arm)
    station = builder.AddSystem(make_station(scenario.station_scenario()))
    controller = builder.AddSystem(make_controller(
        arm, gains.controller, scenario.task, scenario.desired_force, R_WC,
        surface if needs_surface_geometry(scenario.task) else None))
    robot = scenario.station.robot_model
    builder.Connect(station.GetOutputPort(f"{robot}.state_estimated"),
                    controller.GetInputPort("estimated_state"))
    if controller.HasInputPort("measured_wrench"):
        builder.Connect(station.GetOutputPort(WRENCH_PORT),
                        controller.GetInputPort("measured_wrench"))
    builder.Connect(controller.GetOutputPort("actuation"),
                    station.GetInputPort(f"{robot}.actuation"))
    return StationAndController(station, controller, R_WC, gains, arm.effort_limits,
                                surface)


def hold_first_command(station: Diagram, controller: Diagram, root_context) -> None:
    """Fills the station's actuation delay line (station.actuation_delay), if it has
    one, with the controller's first command τ(0): as if the driver had applied it for
    the delay before t = 0, holding the arm where it starts (a real arm stays on its
    brakes until the first command arrives). Call it after Simulator.Initialize, which
    computes τ(0) (the ATJCM's initialization: X_r = X(0), eq. 5b), and before time
    advances. Without it the delayed arm would get no torque at all for the first
    delay and drop under gravity."""
    if not station.HasSubsystemNamed("actuation_delay"):
        return
    delay = station.GetSubsystemByName("actuation_delay")
    tau = controller.GetOutputPort("actuation").Eval(
        controller.GetMyContextFromRoot(root_context))
    buffer = delay.GetMyMutableContextFromRoot(root_context).get_mutable_discrete_state(0)
    buffer.SetFromVector(np.tile(tau, buffer.size() // tau.size))


def build_run(scenario: "Scenario", out_dir: "Path | None" = None,
              live: bool = False) -> TjhicRun:
    """The run diagram of ``scenario`` (validated; see load_scenario): the closed loop
    (add_closed_loop), then the loggers, the watchdog and (if enabled) Meshcat, with a
    live run's controls in it if ``live`` (tjhic_drake.run.live; Meshcat must be
    enabled). An error that Drake raises while building (a model it cannot use) becomes
    a ConfigurationError. Given the output folder ``out_dir``, it also checks, before
    Meshcat is made, that the run's outputs fit (check_outputs_fit)."""
    try:
        return _build_run(scenario, out_dir, live)
    except TjhicDrakeError:
        raise
    except (RuntimeError, ValueError, TypeError, IndexError) as e:
        raise ConfigurationError("scenario", shorten(
            f"Drake could not build this scenario's station and controller "
            f"({type(e).__name__}: {e}); check directives and the station's names",
            300)) from None


def _build_run(scenario: "Scenario", out_dir, live: bool = False) -> TjhicRun:
    builder = DiagramBuilder()
    loop = add_closed_loop(builder, scenario)
    station, controller, R_WC = loop.station, loop.controller, loop.R_WC
    robot = scenario.station.robot_model

    plant = station.GetSubsystemByName("plant")
    contact = builder.AddNamedSystem("contact_force", PadContactForce(
        plant, find_body(plant, scenario.station.pad_body, "station.pad_body")))
    builder.Connect(station.GetOutputPort("contact_results"),
                    contact.GetInputPort("contact_results"))
    ports = diagnostic_ports(controller, SIGNALS)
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
            plant.GetPositionUpperLimits(),
            scenario.task.max_force_between(0.0, np.inf, scenario.desired_force)))
        builder.Connect(station.GetOutputPort(f"{robot}.state_estimated"),
                        watchdog.GetInputPort("state"))
        for name in ("tau_command", "F_e", "X", "sigma_min", "f_contact"):
            builder.Connect(ports[name], watchdog.GetInputPort(name))
    longest = math.inf
    if out_dir is not None:
        longest = check_outputs_fit(scenario, loggers, out_dir)
    visualization = add_visualization(builder, station, scenario.visualization,
                                      ports["X"], ports["f_contact"])
    controls = None
    if live:
        assert visualization is not None, "a live run needs Meshcat"
        controls = add_live_controls(
            builder, scenario, visualization.meshcat, controller, ports["F_e"],
            R_WC @ np.asarray(scenario.task.force_direction, dtype=float))
    diagram = builder.Build()
    diagram.set_name("run")
    return TjhicRun(scenario, diagram, station, controller, loggers, visualization, R_WC,
                    loop.gains, loop.effort_limits, controls, longest,
                    surface=loop.surface)


def needs_surface_geometry(task) -> bool:
    """Whether the controller takes the surface's geometry: a coverage path (raster,
    spiral) is laid on it, the moving task frame's model normal comes from it."""
    return task.coverage() is not None or task.frame == "surface_normal"


def surface_geometry(scenario: "Scenario", arm) -> "SurfaceGeometry | None":
    """The surface's SurfaceGeometry, placed where the station places the table (the
    table body's pose in the arm's model, moved by surface.height_offset and
    tilt_deg); None for a mesh."""
    return SurfaceGeometry.from_scenario(scenario, arm.plant)


def task_frame(scenario: "Scenario", arm) -> RotationMatrix:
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


#: Bytes a Meshcat recording takes per frame, measured on the main scene (12.4 MB for
#: 4,800 frames of the 150 s run, 32 frames/s), for the size estimate.
RECORDING_BYTES_PER_FRAME = 2600


def check_outputs_fit(scenario: "Scenario", loggers: SignalLoggers, out_dir: Path) -> float:
    """Refuses (ConfigurationError on simulation_duration) a run whose log, held in
    memory while it runs and copied once when saved, would not fit in half the memory
    available now, or whose log and recording would not fit on the output folder's
    disk. The log: duration / logging.period samples × (logged values + 1) × 8 bytes.
    Returns the longest duration, s, that fits both (what a live run without an end,
    simulation_duration inf, may run for)."""
    duration, period = scenario.simulation_duration, scenario.logging.period
    values = 1 + loggers.num_values
    memory = _available_memory()
    folder = Path(out_dir).resolve()
    while not folder.exists():
        folder = folder.parent
    disk = shutil.disk_usage(folder).free
    longest = _longest_that_fits(scenario, values, memory, disk)
    if math.isinf(duration):
        return longest
    samples = int(duration / period) + 1
    log_bytes = samples * values * 8
    recording = 0
    options = scenario.visualization
    if options.enabled and options.record:
        recording = (int(duration / options.publish_period) + 1) \
            * RECORDING_BYTES_PER_FRAME
    needs = [(2 * log_bytes + recording, memory / 2, "half the memory available"),
             (log_bytes + recording, disk, f"the free space on {folder}")]
    for need, have, what in needs:
        if need > have:
            raise config_error(
                "simulation_duration", duration,
                f"would log {samples:,} samples of {values} values ({_size(log_bytes)}: "
                f"duration / logging.period × values × 8 bytes)"
                + (f" and record {_size(recording)} of animation" if recording else "")
                + f", {_size(need)} in all, more than {what} ({_size(have)}): shorten "
                "the run, or lengthen logging.period (and visualization.publish_period, "
                "or set visualization.record: false)")
    return longest


def _longest_that_fits(scenario: "Scenario", values: int, memory: float,
                       disk: float) -> float:
    """s: the longest run whose log (``values`` per sample) and recording fit in half
    of ``memory`` and in ``disk`` bytes (check_outputs_fit's sums, per simulated
    second, solved for the duration)."""
    period, options = scenario.logging.period, scenario.visualization
    recording = RECORDING_BYTES_PER_FRAME / options.publish_period \
        if options.enabled and options.record else 0.0
    log = values * 8 / period                              # bytes per simulated s
    return max(0.0, min(memory / 2 / (2 * log + recording), disk / (log + recording)))


def _available_memory() -> float:
    """Bytes of memory available (Linux: MemAvailable; else the physical memory)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024
    except OSError:
        pass
    return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))


def _size(n: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if n < 1000 or unit == "PB":
            return f"{n:.3g} {unit}"
        n /= 1000
    return f"{n:.3g} PB"


def execute_run(scenario: "Scenario", out_dir: Path, progress: bool = True, stream=sys.stdout,
                stop: "StopSignals | None" = None, live: bool = False) -> dict:
    """Builds and runs ``scenario``, writes the output folder, returns the metrics.

    Nothing is written when the scenario cannot be built or its outputs would not fit
    (ConfigurationError). Then the folder is emptied of an earlier run's outputs
    (prepare_output_dir), and from there on every ending keeps its data: SIGINT, SIGTERM
    and SIGHUP stop the simulation at its next check (StopSignals) and stay deferred
    while the outputs are written, each file atomically, metrics.json last. ``stop``:
    the caller's active StopSignals, to keep signals deferred beyond this call (default:
    its own). ``live``: at real time in Meshcat, steered from the page
    (tjhic_drake.run.live.session); its scenario.yaml then holds what the user changed."""
    out_dir = Path(out_dir)
    existed = out_dir.exists()
    if live:
        # F_d's live changes are ramps at live.force_rate, evaluated from each ramp's
        # start (TaskConfig.force_changes_rate), so that the replay repeats them bit for
        # bit; not over force changes the scenario lists already (they keep their lines)
        task = scenario.task if scenario.task.force_changes else dc.replace(
            scenario.task, force_changes_rate=scenario.live.force_rate)
        scenario = dc.replace(scenario, task=task, visualization=dc.replace(
            scenario.visualization, enabled=True))
    with contextlib.nullcontext(stop) if stop is not None else StopSignals() as stop, \
            claim_output_dir(out_dir):
        try:
            run = build_run(scenario, out_dir, live=live)
        except ConfigurationError:
            if not existed and not any(out_dir.iterdir()):
                out_dir.rmdir()            # bad input leaves no empty folder behind
            raise
        prepare_output_dir(out_dir)
        writer = OutputWriter(out_dir)
        write_scenario(scenario, writer)
        writer.write("gains.yaml", lambda tmp: tmp.write_text(run.gains.as_yaml()))
        print(run.gains.summary(), file=stream)
        write_diagrams(run.diagram, run.controller, writer)

        def start(simulator):
            hold_first_command(run.station, run.controller,
                               simulator.get_mutable_context())
            if run.visualization is not None:
                run.visualization.start_recording(live=live)

        loop, duration = None, scenario.simulation_duration
        if live:
            if math.isinf(duration):           # until Stop, or what the outputs hold
                duration = run.longest_duration
                until = (f"it runs until then (or at most {duration / 3600:.3g} h of "
                         "simulated time, what memory and disk hold of its log and "
                         "recording)")
            else:
                until = f"it runs until then or to its {duration:g} s"
            print(f"live: open {run.visualization.meshcat.web_url()} in a browser; "
                  f"'{STOP}' in its panel ends the run; {until}", file=stream, flush=True)

            def loop(simulator, duration):
                return run_live(simulator, duration, poll_every(
                    scenario.live, scenario.controller.control_period), run.live, stop,
                    stream)

        chunk = check_interval(scenario.plant_config.time_step,
                               scenario.controller.control_period)
        status, simulator = run_simulation(run.diagram, duration,
                                           progress=progress and not live,
                                           before_start=start, stream=stream, stop=stop,
                                           chunk=chunk, loop=loop)
        extra = None
        if live:
            context = simulator.get_context()
            extra = {"live_changes": run.live.user_changes(context)}
            write_scenario(replay_scenario(scenario, run.live.task_changes(context),
                                           status.sim_time_s), writer)
        return write_results(run, simulator.get_context(), status, out_dir, stream,
                             writer, extra=extra)


def replay_scenario(scenario: "Scenario", changes: dict, duration: float) -> "Scenario":
    """The scenario of a live run as it ran: its changes (TaskConfig fields: F_d's
    task.force_changes, the target's task.target_changes) and its duration up to where
    it stopped; running it repeats the session's log."""
    return dc.replace(scenario, simulation_duration=duration, task=dc.replace(
        scenario.task, **{name: [list(c) for c in value]
                          for name, value in changes.items()}))


def write_results(run: TjhicRun, context, status: RunStatus, out_dir: Path,
                  stream=sys.stdout, writer: "OutputWriter | None" = None,
                  extra: "dict | None" = None,
                  recording: "typing.Callable[[dict, Path], object] | None" = None) -> dict:
    """log.npz, recording.html, figures and, last, metrics.json of a finished (or
    stopped) run, each written whole or not at all; a file that cannot be written (a
    full disk, a figure that cannot be drawn) costs only itself, and metrics.json lists
    what was written (``files``) and what was not (``files_not_written``); ``extra``:
    more entries for metrics.json (the hardware loop's timing); ``recording``: (log,
    path) → writes recording.html from the log (the hardware loop draws it after the
    run, tjhic_drake.hardware.replay) instead of the run's live visualization."""
    out_dir = Path(out_dir)
    writer = writer if writer is not None else OutputWriter(out_dir)
    log = run.loggers.extract(context)
    writer.write("log.npz", lambda tmp: save_log(log, tmp))
    try:
        metrics = compute_metrics(log, run.scenario, status, run.R_WC, run.surface)
    except Exception as e:  # noqa: BLE001 -- a metric must not cost the folder
        metrics = {"status": status.status, "reason": status.reason,
                   "sim_time_s": status.sim_time_s, "wall_time_s": status.wall_time_s,
                   "metrics_error": shorten(f"{type(e).__name__}: {e}", 300)}
    verdict = judge(metrics, log.get("tau_applied", np.zeros((0, 0))), run.effort_limits,
                    run.scenario.verdict)
    metrics.update(verdict.as_metrics())
    if recording is not None and log["t"].size:
        writer.write("recording.html", lambda tmp: recording(log, tmp))
    elif run.visualization is not None:
        writer.write("recording.html", run.visualization.write_html)
    figures = write_figures(log, run.scenario.figures or default_figures(log), run.R_WC,
                            run.scenario.task.force_direction, out_dir, writer=writer) \
        if log["t"].size else []
    metrics.update(extra or {})
    metrics["files"] = writer.written + ["metrics.json"]
    metrics["files_not_written"] = dict(writer.failed)
    writer.write("metrics.json", lambda tmp: tmp.write_text(metrics_json(metrics)))
    if "metrics.json" in writer.failed:
        metrics["files"].remove("metrics.json")
    print(format_metrics(metrics), file=stream)
    print(f"wrote {out_dir}/:", file=stream)
    if "recording.html" in writer.written:
        print(f"  recording  {out_dir / 'recording.html'}   (open it in a browser)",
              file=stream)
    print(f"  figures    {out_dir / 'figures'}/ ({len(figures)}: "
          f"{', '.join(p.name for p in figures)})", file=stream)
    print(f"  metrics    {out_dir / 'metrics.json'}", file=stream)
    print(f"  log        {out_dir / 'log.npz'}; scenario {out_dir / 'scenario.yaml'}; "
          f"diagrams {out_dir / 'diagram.dot'}, {out_dir / 'controller.dot'}",
          file=stream)
    writer.report()
    print(verdict.summary(), file=stream)
    return metrics


def run_script(script: str, description: str, scenario_name: "str | None" = None,
               argv: typing.Optional[typing.Sequence[str]] = None) -> None:
    """The whole of a diagram script: arguments (``argv``, default the command line),
    scenario, run, outputs, exit status (0 completed with every file written and a
    passed verdict, 1 aborted, a failed verdict (tjhic_drake.run.verdict) or a file not
    written, 2 bad input). ``scenario_name`` is the scenario read from the
    script's own file (diagrams/<script>.scenario.yaml) when --scenario_name is not
    given; any other file needs --scenario_name only if it holds several scenarios."""
    from tjhic_drake.run.cli import make_argument_parser, run_main
    from tjhic_drake.run.scenario import apply_overrides, load_scenario

    parser = make_argument_parser(script, description)
    own_file = parser.get_default("scenario_file")

    def main(args) -> int:
        name = args.scenario_name
        if name is None and Path(args.scenario_file) == own_file:
            name = scenario_name
        scenario = load_scenario(args.scenario_file, name, args.scenario_text,
                                 live=args.live)
        if args.meshcat_port is not None:
            scenario = apply_overrides(scenario, f"{{visualization: {{port: "
                                                 f"{args.meshcat_port}}}}}", live=args.live)
        print(f"{script}: {args.scenario_file}" + (f" [{name}]" if name else "") +
              f", {scenario.simulation_duration:g} s simulated; writing to {args.out}/",
              flush=True)
        # Signals stay deferred from here to the exit: one that comes while the run is
        # being built stops it at t = 0, with its outputs; once they are written, the
        # process exits with its status whatever comes (argv None: a real command line).
        with StopSignals(ignore_afterwards=argv is None) as stop:
            metrics = execute_run(scenario, args.out, stop=stop, live=args.live)
            complete = metrics["status"] == "completed" and not metrics["files_not_written"]
            return 0 if complete and metrics.get("verdict") == "passed" else 1

    run_main(main, parser, argv)
