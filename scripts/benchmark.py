"""Benchmark: what the TJ-HIC controller costs on top of the simulated hardware, measured
through the package's public seams only (whole diagrams, a profiler; nothing patched).

Three diagrams of the main scenario (simulation_surface_cleaning, Meshcat off) are timed
over the same window (default its first 20 s: the free approach, first contact near
10.6 s, then contact; --quick: 12 s), interleaved: in each repeat the three simulators
advance in turn, A B C A B C …, half a simulated second each, so that all three see each
phase of the motion under the same machine load (the machine is shared):

(A) the floor: the station alone (make_station), its actuation a zero-order-hold replay
    of the torques B applied (a Drake TrajectorySource of PiecewisePolynomial.
    ZeroOrderHold). The plant and its contact do exactly what they do in B, with no
    controller; the script checks that the replay ends in B's final plant state (largest
    difference, expected ~0). Nothing in A reads the wrist sensor, so no Python runs in
    the loop (the profile below counts A's Python callbacks: expected 0).
(B) the full run: the diagram of build_run (station, TJ-HIC controller, signal loggers,
    watchdog, contact monitor), as a user runs it.
(C) station + controller only: make_station and make_tjhic_controller wired in a
    DiagramBuilder, no loggers, watchdog or monitor.

Figures (each a median with its min-max over the repeats, in wall-clock and in CPU time,
time.perf_counter and time.process_time: on a shared machine CPU time leaves out the
time the process waited for a core):

* µs per plant step of A, B, C, the ratio B/A, and B's real-time factor.
* controller_tick_us: (B − A) µs per plant step times the plant steps per control tick:
  everything the controller and its instruments add per tick, Drake's framework work
  (events, port evaluations, C++↔Python transitions) included. The same for C − A
  (the controller alone) and B − C (loggers, watchdog and contact monitor, per step).
* A profile of one separate run of B (cProfile): for each module (the files ctgm.py,
  fkm.py, hicm.py, atjcm.py, the station's wrist_force_sensor.py, watchdog.py,
  contact_monitor.py) its exclusive µs per control tick — the time during which one of
  its Python callbacks is the innermost one Drake called, the Drake work its own port
  evaluations trigger included — and its Python callbacks per tick (Drake's calls into
  that file), then the time outside every Python callback: the plant, the framework and
  the signal loggers, which are C++ (LogVectorOutput) and so appear only there and in
  B − C. Under the profiler every Python call costs more: the profiled run's slow-down
  is printed with it. The same profiler counts A's Python callbacks (expected 0).
* The size of the recorded HTML per simulated minute (build_run with Meshcat recording,
  the slope between a 1 s and a 10 s recording) and the fixed part (viewer and meshes).
* Two sweeps in a contact-dominated window (the experiment_force_regulation scenario's
  start and gains, the table raised so the pad starts 0.1 mm above it, F_d = -20 N):
  the control rate (333 Hz to 2 kHz, controller.control_period through scenario
  overrides), and the table's rigid contact geometry (half-space, box, OBJ meshes of its
  top), each with A and B timed as above.

    python3 scripts/benchmark.py [--quick] [--json FILE] [--baseline REV]

--json FILE writes every figure: the raw per-repeat timings, each derived figure's
spread, its median as a top-level key (ratio_median, controller_tick_us_median,
realtime_factor_median, …; *_cpu_median in CPU time), the profile, the HTML sizes and
the sweep tables.

--baseline REV runs the A/B/C timings on the package as of git revision REV (exported
to a temporary folder; it must have this API: make_station, make_tjhic_controller,
build_run) and on this tree, alternately, and prints both.

--hardware-loop [--duration S] times the hardware path instead: the station and the
controller as two processes over LCM, 60 s of the main task at 1 kHz and at 500 Hz
(scripts/hardware_benchmark.py; docs/hardware.md).
"""

import argparse
import collections
import cProfile
import io
import json
import os
import platform
import pstats
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

ROOT = Path(__file__).resolve().parent.parent
MAIN = "simulation_surface_cleaning"
#: The contact-dominated start of the sweeps: the experiment's posture, pad down over
#: the contact point 0.05 m above the table, the table raised to 0.1 mm below the pad.
CONTACT = "experiment_force_regulation"
CONTACT_START = ("{surface: {height_offset: 0.0499}, desired_force: -20.0, "
                 "task: {force_ramp_time: 1.0}}")
#: (Hz, h s): 333 Hz, not 250: at the experiment's posture the gain rule finds no stable
#: gains at 4 ms (least ζ −0.25 at 125 Hz; the main scenario runs at 250 Hz, docs/rates.md)
CONTROL_RATES = ((333, 0.001), (500, 0.001), (1000, 0.001), (2000, 0.0005))
MESH_CELLS = (4, 16, 32)
CHUNK = 0.5  # simulated s each variant advances in its turn
HTML_RECORDING_S = 10.0  # the longer of the two recordings (the other: 1 s)
#: Profile groups: the package's files whose Python callbacks Drake calls.
GROUPS = {
    "controller/ctgm.py": "CTGM", "controller/fkm.py": "FKM",
    "controller/hicm.py": "HICM", "controller/atjcm.py": "ATJCM",
    "station/wrist_force_sensor.py": "wrist sensor",
    "station/joint_friction.py": "joint friction",
    "run/watchdog.py": "watchdog", "run/contact_monitor.py": "contact monitor",
}
OUTSIDE = "Drake outside Python callbacks"
VARIANTS = {"floor": "A floor (station, torque replay)",
            "run": "B full run (build_run)",
            "controller": "C station + controller"}


# ---------------------------------------------------------------------------------------
# Scenarios and diagrams (public API only).
# ---------------------------------------------------------------------------------------

def scenario_of(name: str, *overrides: str):
    """The validated scenario ``name`` of diagrams/, with each override (YAML) on top."""
    from tjhic_drake.run.cli import DIAGRAMS_DIR
    from tjhic_drake.run.scenario import apply_overrides, load_scenario

    scenario = load_scenario(DIAGRAMS_DIR / f"{name}.scenario.yaml", name)
    for text in overrides:
        scenario = apply_overrides(scenario, text)
    return scenario


def quiet(scenario, window: float):
    """``scenario`` for ``window`` s without Meshcat."""
    from tjhic_drake.run.scenario import apply_overrides

    return apply_overrides(scenario, f"{{simulation_duration: {window}, "
                                     "visualization: {enabled: false}}")


def steps_per_tick(scenario) -> int:
    return int(round(scenario.controller.control_period / scenario.plant_config.time_step))


def run_diagram(scenario):
    """(B) the full run: (diagram, station)."""
    from tjhic_drake.run.execute import build_run

    run = build_run(scenario)
    return run.diagram, run.station


def controller_diagram(scenario):
    """(C) the station and the TJ-HIC controller, wired as build_run wires them, nothing
    else: (diagram, station)."""
    from tjhic_drake.run.execute import add_closed_loop

    builder = DiagramBuilder()
    loop = add_closed_loop(builder, scenario)
    return builder.Build(), loop.station


def floor_diagram(scenario, torques: np.ndarray):
    """(A) the station alone, its actuation a zero-order hold of ``torques`` (one row
    per plant step, row k applied over [k h, (k + 1) h)): (diagram, station)."""
    from tjhic_drake.station import make_station

    h = scenario.plant_config.time_step
    steps = torques.shape[0]
    # Breaks half a step off the sample times, so that rounding cannot shift a step.
    breaks = np.concatenate(([0.0], (np.arange(1, steps + 1) - 0.5) * h,
                             [(steps + 0.5) * h]))
    values = np.vstack([torques, torques[-1], torques[-1]]).T
    builder = DiagramBuilder()
    # (a --baseline revision before the station scenario took the whole scenario)
    station = builder.AddSystem(make_station(
        scenario.station_scenario() if hasattr(scenario, "station_scenario") else scenario))
    source = builder.AddSystem(TrajectorySource(
        PiecewisePolynomial.ZeroOrderHold(breaks, values)))
    builder.Connect(source.get_output_port(),
                    station.GetInputPort(f"{scenario.station.robot_model}.actuation"))
    return builder.Build(), station


def applied_torques(scenario, window: float) -> np.ndarray:
    """The torque B applied at each plant step of ``window`` (N, n), from a run of B
    logging every step (a logger's sample at t_k precedes the plant's step from t_k)."""
    from tjhic_drake.run.execute import build_run
    from tjhic_drake.run.scenario import apply_overrides

    h = scenario.plant_config.time_step
    run = build_run(apply_overrides(scenario, f"{{logging: {{period: {h}}}}}"))
    simulator = Simulator(run.diagram)
    simulator.AdvanceTo(window)
    log = run.loggers.extract(simulator.get_context())
    return log["tau_applied"][:int(round(window / h))]


def variant_diagrams(scenario, window: float, with_controller: bool = True) -> dict:
    """label → (diagram, station) of A, B (and C) for ``scenario`` (quiet)."""
    diagrams = {"floor": floor_diagram(scenario, applied_torques(scenario, window)),
                "run": run_diagram(scenario)}
    if with_controller:
        diagrams["controller"] = controller_diagram(scenario)
    return diagrams


def plant_state(station, root_context) -> np.ndarray:
    plant = station.GetSubsystemByName("plant")
    return plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(root_context))


# ---------------------------------------------------------------------------------------
# Timing.
# ---------------------------------------------------------------------------------------

def advance_in_turn(diagrams: dict, window: float, chunk: float) -> dict:
    """One timed run of each of ``diagrams`` (label → (diagram, station)) from a fresh
    default context (Initialize not timed), advancing in turn ``chunk`` simulated
    seconds each (A B C A B C …), so that all see the same simulated phase under the
    same machine load; a run the watchdog stops stays stopped. label → [wall s, CPU s,
    final context]."""
    simulators = {label: Simulator(diagram) for label, (diagram, _) in diagrams.items()}
    for simulator in simulators.values():
        simulator.Initialize()
    spent = {label: [0.0, 0.0] for label in diagrams}
    running = set(diagrams)
    for t in np.arange(chunk, window + chunk / 2, chunk):
        for label in [label for label in diagrams if label in running]:
            wall, cpu = time.perf_counter(), time.process_time()
            status = simulators[label].AdvanceTo(min(t, window))
            spent[label][0] += time.perf_counter() - wall
            spent[label][1] += time.process_time() - cpu
            if status.reason() == status.ReturnReason.kReachedTerminationCondition:
                running.discard(label)
    return {label: [*spent[label], simulators[label].get_context()] for label in diagrams}


def interleave(diagrams: dict, window: float, h: float, repeats: int) -> dict:
    """``repeats`` rounds of advance_in_turn: label → {"wall": [µs/step], "cpu":
    [µs/step], "reached_s", "x_final"}."""
    out = {label: {"wall": [], "cpu": [], "reached_s": window} for label in diagrams}
    for _ in range(repeats):
        for label, (wall, cpu, context) in advance_in_turn(diagrams, window, CHUNK).items():
            steps = context.get_time() / h
            out[label]["wall"].append(1e6 * wall / steps)
            out[label]["cpu"].append(1e6 * cpu / steps)
            out[label]["reached_s"] = min(out[label]["reached_s"], context.get_time())
            out[label]["x_final"] = plant_state(diagrams[label][1], context)
    return out


def time_variants(scenario, diagrams: dict, window: float, repeats: int):
    """``diagrams`` (variant_diagrams) timed interleaved: (timings, replay check), the
    check being the largest difference of each variant's final plant state from B's."""
    timings = interleave(diagrams, window, scenario.plant_config.time_step, repeats)
    x_B = timings["run"].pop("x_final")
    check = {label: float(np.max(np.abs(t.pop("x_final") - x_B)))
             for label, t in timings.items() if label != "run"}
    return timings, check


def spread(values) -> dict:
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def derive(timings: dict, h: float, per_tick: int) -> dict:
    """The figures of the module docstring from raw per-repeat µs/step, wall and CPU:
    {figure: {"wall": spread, "cpu": spread}}. Repeat r of each variant pairs with
    repeat r of the others (they ran back to back)."""
    def figure(function, *labels):
        return {clock: spread([function(*values) for values in
                               zip(*(timings[label][clock] for label in labels))])
                for clock in ("wall", "cpu")}

    figures = {f"us_per_step_{label}": figure(lambda x: x, label) for label in timings}
    figures["ratio"] = figure(lambda a, b: b / a, "floor", "run")
    figures["realtime_factor"] = figure(lambda b: 1e6 * h / b, "run")
    figures["realtime_factor_floor"] = figure(lambda a: 1e6 * h / a, "floor")
    figures["controller_tick_us"] = figure(lambda a, b: (b - a) * per_tick, "floor", "run")
    if "controller" in timings:
        figures["ratio_controller"] = figure(lambda a, c: c / a, "floor", "controller")
        figures["controller_only_tick_us"] = figure(lambda a, c: (c - a) * per_tick,
                                                    "floor", "controller")
        figures["instruments_us_per_step"] = figure(lambda c, b: b - c,
                                                    "controller", "run")
    return figures


# ---------------------------------------------------------------------------------------
# Profile: per-module time and Python callbacks, from cProfile's caller/callee edges.
# ---------------------------------------------------------------------------------------

def profile_run(diagram, window: float) -> tuple[pstats.Stats, float, float]:
    """(cProfile statistics, wall s, simulated s) of one run of ``diagram``."""
    simulator = Simulator(diagram)
    simulator.Initialize()
    profiler = cProfile.Profile()
    start = time.perf_counter()
    profiler.enable()
    simulator.AdvanceTo(window)
    profiler.disable()
    wall = time.perf_counter() - start
    return pstats.Stats(profiler), wall, simulator.get_context().get_time()


def package_dir() -> Path:
    """The folder of the tjhic_drake package imported (this tree's, or --baseline's)."""
    import inspect

    import tjhic_drake

    return Path(inspect.getfile(tjhic_drake)).resolve().parent


def is_drake(function: tuple) -> bool:
    """A pydrake C++ function (cProfile labels built-ins ('~', 0, '<built-in …>'))."""
    return function[0] == "~" and "pydrake" in function[2]


def group_of(function: tuple, package: Path):
    """The profile group of a Python function (None for a built-in)."""
    if function[0] == "~":
        return None
    try:
        relative = Path(function[0]).resolve().relative_to(package).as_posix()
    except ValueError:
        return "other Python"
    return GROUPS.get(relative, "other tjhic_drake")


def attribute(stats: pstats.Stats) -> tuple[dict, dict, int]:
    """(exclusive seconds by group, Drake→Python calls by group and callback,
    Python→Drake port evaluations). A callback is a call from a pydrake built-in into
    Python (an edge of cProfile's call graph); its time is its inclusive time minus that
    of the callbacks nested in it, which Drake runs inside the pydrake calls it makes
    (those calls' inclusive minus inline time). What no callback holds is Drake's."""
    package = package_dir()
    seconds, calls = collections.Counter(), collections.defaultdict(collections.Counter)
    evaluations = 0
    for function, (_, _, _, _, callers) in stats.stats.items():
        group = group_of(function, package)
        for caller, (count, _, inline, total) in callers.items():
            if group and is_drake(caller):
                seconds[group] += total
                calls[group][function[2]] += count
            elif is_drake(function) and group_of(caller, package):
                seconds[group_of(caller, package)] -= total - inline
                evaluations += count if function[2].endswith(".Eval>") else 0
    seconds[OUTSIDE] = stats.total_tt - sum(seconds.values())
    return dict(seconds), calls, evaluations


def module_profile(scenario, diagrams: dict, window: float,
                   unprofiled_us_per_step: float) -> dict:
    """Per-module figures of one profiled run of B, and A's callback count."""
    h, T = scenario.plant_config.time_step, scenario.controller.control_period
    stats, wall, reached = profile_run(diagrams["run"][0], window)
    seconds, calls, evaluations = attribute(stats)
    ticks = reached / T
    modules = {group: {"us_per_tick": 1e6 * s / ticks,
                       "share": s / stats.total_tt,
                       "callbacks_per_tick": sum(calls[group].values()) / ticks,
                       "callbacks": {name: n / ticks for name, n in calls[group].items()}}
               for group, s in sorted(seconds.items(), key=lambda item: -item[1])}
    floor_calls = attribute(profile_run(diagrams["floor"][0], window)[0])[1]
    return {"modules": modules,
            "callbacks_per_tick": sum(sum(c.values()) for c in calls.values()) / ticks,
            "port_evaluations_per_tick": evaluations / ticks,
            "slowdown": 1e6 * wall / (reached / h) / unprofiled_us_per_step,
            "floor_callbacks_per_tick": sum(sum(c.values()) for c in
                                            floor_calls.values()) / ticks}


# ---------------------------------------------------------------------------------------
# Recorded HTML.
# ---------------------------------------------------------------------------------------

def recording_mb(scenario, duration: float) -> float:
    """MB of the recording.html of a ``duration`` s run (build_run, Meshcat recording)."""
    from tjhic_drake.run.execute import build_run
    from tjhic_drake.run.scenario import apply_overrides

    run = build_run(apply_overrides(scenario, f"{{simulation_duration: {duration}, "
                                    "visualization: {enabled: true, record: true}}"))
    simulator = Simulator(run.diagram)
    simulator.Initialize()
    run.visualization.start_recording()
    simulator.AdvanceTo(duration)
    with tempfile.TemporaryDirectory() as folder:
        page = run.visualization.write_html(Path(folder) / "recording.html")
        return page.stat().st_size / 1e6


def html_size(scenario, duration: float) -> dict:
    """MB per simulated minute (slope between a 1 s and a ``duration`` s recording) and
    the fixed part (viewer and meshes, the intercept)."""
    short, long = recording_mb(scenario, 1.0), recording_mb(scenario, duration)
    per_minute = (long - short) / ((duration - 1.0) / 60.0)
    return {"html_mb_per_sim_minute": per_minute, "html_mb_fixed": short - per_minute / 60,
            "html_mb_recording": long, "html_recording_s": duration}


# ---------------------------------------------------------------------------------------
# Sweeps, in a contact-dominated window.
# ---------------------------------------------------------------------------------------

def sweep_row(scenario, window: float, repeats: int) -> dict:
    """A and B of ``scenario`` timed interleaved: their medians and derived figures."""
    scenario = quiet(scenario, window)
    diagrams = variant_diagrams(scenario, window, with_controller=False)
    timings, check = time_variants(scenario, diagrams, window, repeats)
    h = scenario.plant_config.time_step
    figures = derive(timings, h, steps_per_tick(scenario))
    row = {f"{name}_median": figure["wall"]["median"] for name, figure in figures.items()}
    row["ratio_cpu_median"] = figures["ratio"]["cpu"]["median"]
    row["replay_max_state_error"] = check["floor"]
    row["completed"] = timings["run"]["reached_s"] >= window - 1e-9
    return row


def control_rate_table(window: float, repeats: int) -> list:
    rows = []
    for rate, h in CONTROL_RATES:
        # gains derived for each rate (docs/rates.md): the scenario's explicit 1 kHz
        # gains are unstable below 500 Hz, and the load-time check refuses them
        period = 0.003 if rate == 333 else 1.0 / rate
        rate_override = (f"{{plant_config: {{time_step: {h}}}, "
                         f"controller: {{control_period: {period}, gains: derived}}}}")
        scenario = scenario_of(CONTACT, CONTACT_START, rate_override)
        rows.append({"control_rate_hz": rate, "plant_step_ms": 1e3 * h,
                     **sweep_row(scenario, window, repeats)})
    return rows


def mesh_table_scene(folder: Path, cells: int) -> str:
    """A scenario override: the scene with a table whose rigid contact geometry is an OBJ
    mesh of its top, cells x cells squares of two triangles each."""
    from tjhic_drake.models import MODELS_DIR

    xs, ys = np.linspace(-0.3, 0.3, cells + 1), np.linspace(-0.4, 0.4, cells + 1)
    vertices = "".join(f"v {x:.6f} {y:.6f} 0\n" for x in xs for y in ys)
    faces = ""
    for i in range(cells):
        for j in range(cells):  # counter-clockwise seen from above: normals +z
            a, b, c, d = (1 + (i + di) * (cells + 1) + j + dj
                          for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)))
            faces += f"f {a} {b} {c}\nf {a} {c} {d}\n"
    obj = folder / f"table_top_{cells}.obj"
    obj.write_text(vertices + faces)
    sdf = folder / f"table_{cells}.sdf"
    sdf.write_text(f"""<?xml version="1.0"?>
<sdf version="1.9"><model name="table"><link name="table_top">
  <inertial><mass>20</mass><inertia><ixx>1</ixx><iyy>1</iyy><izz>1</izz>
  <ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>
  <collision name="top"><geometry><mesh><uri>{obj.as_uri()}</uri></mesh></geometry>
    <drake:proximity_properties><drake:rigid_hydroelastic/>
    <drake:mu_dynamic>0.4</drake:mu_dynamic><drake:mu_static>0.5</drake:mu_static>
    </drake:proximity_properties></collision>
</link></model></sdf>""")
    plane = "package://tjhic_drake/table/table_plane.sdf"
    scene = (MODELS_DIR / "surface_cleaning.dmd.yaml").read_text()
    if plane not in scene:
        raise RuntimeError(f"models/surface_cleaning.dmd.yaml no longer adds {plane}")
    directives = folder / f"scene_{cells}.dmd.yaml"
    directives.write_text(scene.replace(plane, sdf.as_uri()))
    return scene_override(directives.as_uri())


def scene_override(url: str) -> str:
    return f"{{directives: [{{add_directives: {{file: '{url}'}}}}]}}"


def contact_mesh_table(window: float, repeats: int) -> list:
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        variants = [("half-space (default)", 0, "{}"),
                    ("box", 12, scene_override(
                        "package://tjhic_drake/surface_cleaning_box_table.dmd.yaml"))]
        variants += [(f"OBJ top {n} x {n}", 2 * n * n, mesh_table_scene(Path(folder), n))
                     for n in MESH_CELLS]
        for label, triangles, override in variants:
            scenario = scenario_of(CONTACT, override, CONTACT_START)
            rows.append({"table_contact": label, "triangles": triangles,
                         **sweep_row(scenario, window, repeats)})
    return rows


# ---------------------------------------------------------------------------------------
# The benchmark and its report.
# ---------------------------------------------------------------------------------------

def timing_result(scenario, diagrams: dict, window: float, repeats: int) -> dict:
    """The A/B/C timings of the main scenario: raw values (derived: add_figures)."""
    timings, check = time_variants(scenario, diagrams, window, repeats)
    return {"machine": {"platform": platform.platform(), "processor": platform.processor(),
                        "cpus": os.cpu_count(), "python": platform.python_version()},
            "package": str(package_dir()),
            "scenario": MAIN, "window_s": window, "repeats": repeats,
            "plant_step_s": scenario.plant_config.time_step,
            "steps_per_tick": steps_per_tick(scenario),
            "replay_max_state_error": check["floor"],
            "controller_max_state_error": check["controller"],
            "timings": timings}


def add_figures(result: dict) -> dict:
    """``result`` with the derived figures and their medians as top-level keys."""
    result["figures"] = derive(result["timings"], result["plant_step_s"],
                               result["steps_per_tick"])
    for name, figure in result["figures"].items():
        result[f"{name}_median"] = figure["wall"]["median"]
        result[f"{name}_cpu_median"] = figure["cpu"]["median"]
    return result


def run_benchmark(args) -> dict:
    scenario = quiet(scenario_of(MAIN), args.window)
    diagrams = variant_diagrams(scenario, args.window)
    result = add_figures(timing_result(scenario, diagrams, args.window, args.repeats))
    if args.timing_only:
        return result
    result["profile"] = module_profile(scenario, diagrams, args.window,
                                       result["us_per_step_run_median"])
    result.update(html_size(quiet(scenario_of(MAIN), 1.0), HTML_RECORDING_S))
    if not args.no_sweeps:
        window, repeats = (1.0, 1) if args.quick else (3.0, args.repeats)
        result["sweep_window_s"] = window
        result["control_rate"] = control_rate_table(window, repeats)
        result["contact_mesh"] = contact_mesh_table(window, repeats)
    return result


def fmt(spread: dict, digits: int = 1) -> str:
    return (f"{spread['median']:.{digits}f} ({spread['min']:.{digits}f}-"
            f"{spread['max']:.{digits}f})")


def figure_line(result: dict, name: str, text: str, digits: int = 1) -> str:
    figure = result["figures"][name]
    return (f"  {text:<44s} wall {fmt(figure['wall'], digits):<24s}"
            f" CPU {fmt(figure['cpu'], digits)}")


def report_timing(result: dict, label: str) -> list:
    n = result["steps_per_tick"]
    lines = [f"== {label}: {result['window_s']:g} s of {result['scenario']}, "
             f"{result['repeats']} repeat(s), interleaved every {CHUNK:g} s, plant step "
             f"{1e3 * result['plant_step_s']:g} ms, {n} plant step(s) per control tick",
             "  final plant state vs B's, max |Δx|: A (replay) "
             f"{result['replay_max_state_error']:.3g}, C "
             f"{result['controller_max_state_error']:.3g}",
             "  µs per plant step, median (min-max):"]
    lines += [figure_line(result, f"us_per_step_{key}", f"  {text}")
              for key, text in VARIANTS.items()]
    for name, text, digits in (
            ("ratio", "ratio B/A", 3), ("ratio_controller", "ratio C/A", 3),
            ("realtime_factor", "real-time factor B", 2),
            ("realtime_factor_floor", "real-time factor A", 2),
            ("controller_tick_us", f"controller tick µs, (B − A) x {n} step/tick", 1),
            ("controller_only_tick_us", f"   the same, (C − A) x {n} step/tick", 1),
            ("instruments_us_per_step", "instruments µs per step (B − C)", 1)):
        lines.append(figure_line(result, name, text, digits))
    return lines


def report_profile(profile: dict) -> list:
    lines = [f"  profile of one run of B (cProfile, {profile['slowdown']:.2f}x the "
             "unprofiled time): exclusive µs per control tick, share of the run, Python "
             "callbacks per tick"]
    for group, module in profile["modules"].items():
        callbacks = ", ".join(f"{name} {n:.2f}" for name, n in module["callbacks"].items())
        lines.append(f"    {group:<31s} {module['us_per_tick']:7.1f} µs "
                     f"{100 * module['share']:5.1f} %  {module['callbacks_per_tick']:5.2f}"
                     + (f"  ({callbacks})" if callbacks else ""))
    lines.append(f"    Python callbacks per tick {profile['callbacks_per_tick']:.2f}; port "
                 "evaluations from Python per tick "
                 f"{profile['port_evaluations_per_tick']:.2f}; A under the same profiler: "
                 f"{profile['floor_callbacks_per_tick']:.2f} callbacks per tick")
    return lines


#: The sweep tables' columns: (header, row → cell).
TIMING_COLUMNS = (
    ("µs/step A", lambda row: f"{row['us_per_step_floor_median']:9.1f}"),
    ("µs/step B", lambda row: f"{row['us_per_step_run_median']:9.1f}"),
    ("B/A (CPU)",
     lambda row: f"{row['ratio_median']:4.2f} ({row['ratio_cpu_median']:4.2f})"),
    ("RTF B", lambda row: f"{row['realtime_factor_median']:5.2f}"),
    ("controller µs/tick", lambda row: f"{row['controller_tick_us_median']:18.1f}"
     + ("" if row["completed"] else " (stopped early)")),
)
RATE_COLUMNS = (("rate", lambda row: f"{row['control_rate_hz']:4d} Hz"),
                ("plant step", lambda row: f"{row['plant_step_ms']:7.2f} ms"))
MESH_COLUMNS = (("table contact", lambda row: f"{row['table_contact']:>20s}"),
                ("triangles", lambda row: f"{row['triangles']:9d}"))


def table(title: str, columns, rows: list) -> list:
    lines = [title, "    " + " | ".join(header for header, _ in columns)]
    return lines + ["    " + " | ".join(cell(row) for _, cell in columns) for row in rows]


def report_sweeps(result: dict) -> list:
    window = f"{result['sweep_window_s']:g} s in contact ({CONTACT}'s start and gains)"
    return (table(f"  control rate, {window}:", RATE_COLUMNS + TIMING_COLUMNS,
                  result["control_rate"])
            + table(f"  table contact geometry, {window}:", MESH_COLUMNS + TIMING_COLUMNS,
                    result["contact_mesh"]))


def report(result: dict, label: str = "this version") -> str:
    lines = report_timing(result, label)
    if "profile" in result:
        lines += report_profile(result["profile"])
        lines.append(f"  recorded HTML: {result['html_mb_per_sim_minute']:.2f} MB per "
                     f"simulated minute on top of {result['html_mb_fixed']:.2f} MB "
                     f"(viewer, meshes); the {result['html_recording_s']:g} s page "
                     f"{result['html_mb_recording']:.2f} MB")
    if "control_rate" in result:
        lines += report_sweeps(result)
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------
# --baseline: the same timings on another revision, alternately.
# ---------------------------------------------------------------------------------------

def export_revision(revision: str, folder: Path) -> Path:
    """The tree of ``revision`` (package, models, diagrams) extracted into ``folder``;
    SystemExit with one line if it has not the API this benchmark uses."""
    def git(*command) -> subprocess.CompletedProcess:
        return subprocess.run(["git", "-C", str(ROOT), *command], capture_output=True)

    needed = ("tjhic_drake/station/make_station.py", "tjhic_drake/run/execute.py")
    if git("rev-parse", "--verify", "--quiet", f"{revision}^{{commit}}").returncode:
        raise SystemExit(f"benchmark.py: --baseline {revision}: not a git revision")
    if any(git("cat-file", "-e", f"{revision}:{path}").returncode for path in needed):
        raise SystemExit(f"benchmark.py: --baseline {revision}: that revision predates the "
                         "station/controller API (make_station, add_closed_loop, "
                         "build_run) this benchmark measures through; pick a later one")
    archive = git("archive", "--format=tar", revision, "tjhic_drake", "models", "diagrams")
    tarfile.open(fileobj=io.BytesIO(archive.stdout)).extractall(folder, filter="data")
    return folder


def merge(results: list) -> dict:
    """One result from several single-repeat ones: their raw timings concatenated."""
    merged = dict(results[0])
    merged["timings"] = {
        label: {clock: [v for r in results for v in r["timings"][label][clock]]
                for clock in ("wall", "cpu")}
        for label in results[0]["timings"]}
    merged["repeats"] = len(results)
    return add_figures(merged)


def compare(revision: str, args) -> int:
    """This benchmark's timings on REV and on this tree, alternately, one repeat each."""
    with tempfile.TemporaryDirectory() as folder:
        trees = {"baseline": export_revision(revision, Path(folder) / "baseline"),
                 "current": ROOT}
        runs = {label: [] for label in trees}
        for repeat in range(args.repeats):
            for label, tree in trees.items():
                out = Path(folder) / f"{label}_{repeat}.json"
                print(f"[{label} {repeat + 1}/{args.repeats}] {tree}", flush=True)
                command = [sys.executable, str(Path(__file__).resolve()), "--timing-only",
                           "--repeats", "1", "--window", str(args.window),
                           "--json", str(out)]
                subprocess.run(command, check=True, cwd=tree, stdout=subprocess.DEVNULL,
                               env=dict(os.environ, PYTHONPATH=str(tree)))
                runs[label].append(json.loads(out.read_text()))
    merged = {label: merge(results) for label, results in runs.items()}
    for label, result in merged.items():
        name = revision if label == "baseline" else "this tree"
        print(report(result, f"{label} ({name})"))
    if args.json:
        Path(args.json).write_text(json.dumps(merged, indent=2) + "\n")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=" ".join(__doc__.split("\n\n")[0].split()))
    parser.add_argument("--quick", action="store_true",
                        help="a first look in about a minute: 12 s window, 1 repeat, "
                             "1 s sweeps")
    parser.add_argument("--json", help="write the figures to this JSON file")
    parser.add_argument("--window", type=float, default=None,
                        help="simulated seconds per timed run (default 20; quick 12)")
    parser.add_argument("--repeats", type=int, default=None,
                        help="interleaved repeats (default 3; quick 1)")
    parser.add_argument("--no-sweeps", action="store_true",
                        help="skip the control-rate and contact-geometry tables")
    parser.add_argument("--timing-only", action="store_true",
                        help="only the A/B/C timings (no profile, HTML or sweeps)")
    parser.add_argument("--baseline", metavar="REV",
                        help="also time git revision REV (which must have this API), "
                             "alternately")
    parser.add_argument("--hardware-loop", action="store_true",
                        help="instead: the hardware loop's timing, the station and the "
                             "controller as two processes over LCM "
                             "(scripts/hardware_benchmark.py)")
    parser.add_argument("--duration", type=float, default=60.0,
                        help="with --hardware-loop: simulated seconds per rate "
                             "(default 60)")
    args = parser.parse_args()
    if args.hardware_loop:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from hardware_benchmark import run as hardware_loop

        return hardware_loop(args.duration, args.json)
    args.window = args.window or (12.0 if args.quick else 20.0)
    args.repeats = args.repeats or (1 if args.quick else 3)
    if args.baseline:
        return compare(args.baseline, args)
    result = run_benchmark(args)
    print(report(result))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
