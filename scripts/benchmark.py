"""Benchmark: the TJ-HIC diagram against the plant's own cost, side by side.

(A) the floor: the same scene, contact and motion, the plant alone, driven by the
    torques that (B) applied, replayed step by step from a Drake TrajectorySource (no
    Python in the loop; the replay reproduces B's motion, which the script checks);
(B) the full TJ-HIC diagram of the main scenario (loggers and watchdog included, no
    visualization),

timed interleaved A B A B … over the same simulated window (approach and contact).
Prints, and with --json writes: µs per plant step of A and B and their ratio, B's
real-time factor, the per-tick compute time of each module (exclusive, from timers on
their callbacks in a separate instrumented run), the size of the recorded HTML per
simulated minute, and how the cost grows with the control rate and the contact mesh
resolution.

    python3 scripts/benchmark.py [--quick] [--json FILE] [--baseline REV]

--baseline REV runs this same benchmark on the package at git revision REV (in a
temporary worktree) and on the current one, alternately, and prints both.
"""

import argparse
import collections
import contextlib
import copy
import functools
import io
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
MODULES = {
    "CTGM": ("tjhic_drake.controller.ctgm", "CartesianTrajectoryGenerator"),
    "FKM": ("tjhic_drake.controller.fkm", "ForwardKinematicsModule"),
    "HICM": ("tjhic_drake.controller.hicm", "HybridImpedanceModule"),
    "ATJCM": ("tjhic_drake.controller.atjcm", "AugmentedTransposeJacobianController"),
    "sensor": ("tjhic_drake.station.wrist_force_sensor", "WristForceSensor"),
}
OTHER = {
    "watchdog": ("tjhic_drake.run.watchdog", "Watchdog"),
    "contact_monitor": ("tjhic_drake.contact_monitor", "PadContactForce"),
}


# ---------------------------------------------------------------------------------------
# Exclusive per-tick timers on the modules' Python callbacks.
# ---------------------------------------------------------------------------------------

class TickTimers:
    """Wraps every method of the given classes; charges each call's exclusive time
    (minus nested wrapped calls) to its class, per control tick."""

    def __init__(self, period: float):
        self.period = period
        self.per_tick = collections.defaultdict(lambda: collections.defaultdict(float))
        self.calls = collections.Counter()
        self._stack = []
        self._saved = []
        self.overhead = 0.0

    def install(self, classes: dict):
        import importlib

        for label, (module, name) in classes.items():
            cls = getattr(importlib.import_module(module), name)
            for attr, value in list(vars(cls).items()):
                if callable(value) and not attr.startswith("__") and \
                        not isinstance(value, (staticmethod, classmethod, property, type)):
                    self._saved.append((cls, attr, value))
                    setattr(cls, attr, self._wrap(label, value))
        self.overhead = self._calibrate()

    def _wrap(self, label, function):
        timers = self

        @functools.wraps(function)
        def wrapper(*args, **kwargs):
            tick = None
            for arg in args[1:2]:
                get_time = getattr(arg, "get_time", None)
                if get_time is not None:
                    tick = int(round(get_time() / timers.period))
            timers._stack.append(0.0)
            start = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                elapsed = time.perf_counter() - start
                nested = timers._stack.pop()
                if timers._stack:
                    timers._stack[-1] += elapsed
                if tick is not None:
                    timers.per_tick[tick][label] += elapsed - nested
                    timers.calls[label] += 1
        return wrapper

    def _calibrate(self) -> float:
        """Seconds a wrapped no-op call costs (charged to the module, subtracted)."""
        class Probe:
            def get_time(self):
                return 0.0

        wrapped = self._wrap("_probe", lambda self, context: None)
        probe = Probe()
        n = 20000
        start = time.perf_counter()
        for _ in range(n):
            wrapped(None, probe)
        cost = (time.perf_counter() - start) / n
        self.per_tick.clear()
        self.calls.clear()
        return cost

    def uninstall(self):
        for cls, attr, value in reversed(self._saved):
            setattr(cls, attr, value)
        self._saved.clear()

    def summary(self, labels) -> dict:
        """Median over ticks of each module's exclusive µs per tick (and of the sum)."""
        ticks = [tick for tick in self.per_tick if tick > 0]
        calls_per_tick = {label: self.calls[label] / max(1, len(self.per_tick))
                          for label in labels}
        out = {}
        for label in labels:
            values = [max(0.0, self.per_tick[t][label]
                          - self.overhead * calls_per_tick[label]) for t in ticks]
            out[label] = 1e6 * statistics.median(values) if values else 0.0
        totals = [sum(max(0.0, self.per_tick[t][label]
                          - self.overhead * calls_per_tick[label]) for label in labels)
                  for t in ticks]
        out["total"] = 1e6 * statistics.median(totals) if totals else 0.0
        out["calls_per_tick"] = calls_per_tick
        return out


# ---------------------------------------------------------------------------------------
# The two diagrams.
# ---------------------------------------------------------------------------------------

def main_scenario(text: str = "{}"):
    from tjhic_drake.run.cli import DIAGRAMS_DIR
    from tjhic_drake.run.scenario import load_scenario

    name = "simulation_surface_cleaning"
    return load_scenario(DIAGRAMS_DIR / f"{name}.scenario.yaml", name, text)


def quiet(scenario, duration):
    """A copy of ``scenario`` for ``duration`` s with no visualization."""
    scenario = copy.deepcopy(scenario)
    scenario.simulation_duration = duration
    scenario.visualization.enabled = False
    return scenario


def reference_torques(scenario, window: float):
    """Runs B once, logging the applied torque at every plant step; returns the torque
    each plant step applied (N, n) and B's final plant state."""
    from pydrake.systems.analysis import Simulator
    from tjhic_drake.run.execute import build_run

    h = scenario.plant_config.time_step
    scenario = quiet(scenario, window)
    scenario.logging.period = h
    run = build_run(scenario)
    simulator = Simulator(run.diagram)
    simulator.AdvanceTo(window)
    context = simulator.get_context()
    # A logger's sample at t_k is taken before the discrete updates at t_k, so it is
    # the torque the plant's step from t_k uses.
    log = run.loggers.extract(context)
    steps = int(round(window / h))
    applied = log["tau_applied"][:steps]
    plant = run.systems.station.plant
    x_final = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(context))
    return applied, x_final


def floor_diagram(scenario, applied):
    """The station alone, its actuation a ZOH replay of ``applied`` (one row per step)."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial
    from tjhic_drake.station import add_station

    h = scenario.plant_config.time_step
    steps = applied.shape[0]
    breaks = np.concatenate(([0.0], (np.arange(1, steps + 1) - 0.5) * h, [(steps + 0.5) * h]))
    values = np.vstack([applied, applied[-1], applied[-1]]).T
    builder = DiagramBuilder()
    station = add_station(builder, scenario)
    source = builder.AddSystem(TrajectorySource(
        PiecewisePolynomial.ZeroOrderHold(breaks, values)))
    builder.Connect(source.get_output_port(),
                    station.plant.get_actuation_input_port(station.robot))
    return builder.Build(), station


def time_diagram(diagram, window: float) -> tuple[float, float]:
    """(wall seconds, simulated seconds reached) simulating ``window`` from a fresh
    default context (a run the watchdog stops ends early)."""
    from pydrake.systems.analysis import Simulator

    simulator = Simulator(diagram)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(window)
    return time.perf_counter() - start, simulator.get_context().get_time()


def measure_pair(scenario, window, repeats, check_replay=True):
    """Interleaved A/B timings: {floor: [µs/step], tjhic: [µs/step], replay_error}."""
    from tjhic_drake.run.execute import build_run

    h = scenario.plant_config.time_step
    applied, x_B = reference_torques(scenario, window)
    floor, station = floor_diagram(scenario, applied)
    tjhic = build_run(quiet(scenario, window)).diagram
    replay_error = None
    if check_replay:
        from pydrake.systems.analysis import Simulator

        simulator = Simulator(floor)
        simulator.AdvanceTo(window)
        x_A = station.plant.GetPositionsAndVelocities(
            station.plant.GetMyContextFromRoot(simulator.get_context()))
        replay_error = float(np.max(np.abs(x_A - x_B)))
    result = {"floor": [], "tjhic": [], "replay_error": replay_error,
              "tjhic_reached_s": window}
    for _ in range(repeats):
        wall, reached = time_diagram(floor, window)
        result["floor"].append(1e6 * wall / (reached / h))
        wall, reached = time_diagram(tjhic, window)
        result["tjhic"].append(1e6 * wall / (reached / h))
        result["tjhic_reached_s"] = min(result["tjhic_reached_s"], reached)
    return result


def module_costs(scenario, window):
    from tjhic_drake.run.execute import build_run

    timers = TickTimers(scenario.controller.control_period)
    timers.install({**MODULES, **OTHER})
    try:
        diagram = build_run(quiet(scenario, window)).diagram
        time_diagram(diagram, window)  # (instrumented: its wall time is not reported)
    finally:
        timers.uninstall()
    modules = timers.summary(list(MODULES))
    others = timers.summary(list(OTHER))
    modules["other_python_total"] = others["total"]
    return modules


def null_structure(scenario, window, repeats) -> "float | None":
    """µs per plant step of B with every module's computation replaced by a no-op that
    still reads the same input ports and writes the same outputs: the cost of the
    Drake-Python structure alone (events, port evaluations, callbacks), plus the plant
    in free space (the arm then holds its start, out of contact). None if this version
    of the package does not have the expected methods."""
    import importlib

    patches = {
        ("tjhic_drake.controller.fkm", "ForwardKinematicsModule", "_calc_kinematics"):
            lambda self, context, value: [self._state.Eval(context)] and None,
        ("tjhic_drake.station.wrist_force_sensor", "WristForceSensor", "_calc_F_e"):
            lambda self, context, output: (self._reactions.Eval(context),
                                           self._kinematics.Eval(context),
                                           output.SetFromVector(np.zeros(6))) and None,
        ("tjhic_drake.controller.hicm", "HybridImpedanceModule", "_update"):
            lambda self, context, state: [port.Eval(context) for port in (
                self._S, self._F_d, self._Xddot_d, self._Xdot_d, self._F_e)] and None,
        ("tjhic_drake.controller.hicm", "HybridImpedanceModule", "_calc_X_r"):
            lambda self, context, output: (self._X_d.Eval(context),
                                           output.SetFromVector(np.zeros(12))) and None,
        ("tjhic_drake.controller.atjcm", "AugmentedTransposeJacobianController", "_update"):
            lambda self, context, state: (self._X_r.Eval(context), self._z_d.Eval(context),
                                          self._kinematics.Eval(context)) and None,
        ("tjhic_drake.controller.ctgm", "CartesianTrajectoryGenerator", "_update"):
            lambda self, context, state: None,
    }
    saved = []
    try:
        for (module, name, method), function in patches.items():
            cls = getattr(importlib.import_module(module), name)
            if not hasattr(cls, method) or not hasattr(cls, "__init__"):
                return None
            saved.append((cls, method, getattr(cls, method)))
        probe = importlib.import_module("tjhic_drake.controller.atjcm").AugmentedTransposeJacobianController
        if not hasattr(probe, "_compute"):
            return None
        for (module, name, method), function in patches.items():
            setattr(getattr(importlib.import_module(module), name), method, function)
        import tjhic_drake.run.execute as paper_run

        # (The pre-run checks would read the no-op kinematics: skip them.)
        saved.append((paper_run, "check_task_against_arm",
                      paper_run.check_task_against_arm))
        paper_run.check_task_against_arm = lambda *args: None
        diagram = paper_run.build_run(quiet(scenario, window)).diagram
    except Exception as e:  # noqa: BLE001 -- an older version with other internals
        print(f"(null-structure run skipped: {type(e).__name__}: {e})", file=sys.stderr)
        return None
    finally:
        for cls, method, value in saved:
            setattr(cls, method, value)
    h = scenario.plant_config.time_step
    costs = []
    for _ in range(repeats):
        wall, reached = time_diagram(diagram, window)
        costs.append(1e6 * wall / (reached / h))
    return statistics.median(costs)


def html_size(scenario, window) -> tuple[float, float]:
    """(MB of recording.html per simulated minute, MB of the page without any frames):
    the slope and intercept of the page's size between a 1 s and a ``window`` recording
    (the intercept is Meshcat's viewer and the scene's meshes)."""
    from tjhic_drake.run.execute import execute_run

    sizes = []
    for duration in (1.0, window):
        recorded = copy.deepcopy(scenario)
        recorded.simulation_duration = duration
        recorded.visualization.enabled = True
        recorded.visualization.record = True
        with tempfile.TemporaryDirectory() as folder:
            execute_run(recorded, Path(folder), progress=False, stream=io.StringIO())
            sizes.append((Path(folder) / "recording.html").stat().st_size / 1e6)
    per_minute = (sizes[1] - sizes[0]) / ((window - 1.0) / 60.0)
    return per_minute, sizes[0] - per_minute / 60.0


# ---------------------------------------------------------------------------------------
# Sweeps: control rate and contact mesh resolution, in a contact-dominated window.
# ---------------------------------------------------------------------------------------

def near_contact_text(extra: str = "") -> str:
    """A scenario override starting the pad 5 mm above the table (contact within 0.1 s)."""
    from tjhic_drake.dh_robot import load_dh_robot, solve_augmented_ik
    from tjhic_drake.station import MODELS_DIR

    robot = load_dh_robot(MODELS_DIR / "rediestro" / "rediestro.yaml")
    geometry = robot.task_geometry
    start = np.array(geometry.p_WP_start, dtype=float)
    start[2] -= geometry.descent_length - 0.005
    R = np.diag([1.0, -1.0, -1.0])
    q = solve_augmented_ik(robot.dh_array(), robot.isotropy.p_FP, start, R,
                           robot.posture("table_contact"))
    return "{initial_position: %s%s}" % (np.round(q, 12).tolist(), extra)


def table_mesh_directives(folder: Path, cells: int):
    """Directives of the scene with a table whose rigid contact surface is an OBJ mesh
    of its top, a cells x cells grid of triangle pairs (the contact mesh resolution)."""
    from pydrake.common.yaml import yaml_load_typed
    from pydrake.multibody.parsing import ModelDirectives
    from tjhic_drake.station import MODELS_DIR

    xs = np.linspace(-0.3, 0.3, cells + 1)
    ys = np.linspace(-0.4, 0.4, cells + 1)
    vertices = [(x, y, 0.0) for x in xs for y in ys]

    def index(i, j):
        return i * (cells + 1) + j + 1

    faces = []
    for i in range(cells):
        for j in range(cells):  # counter-clockwise seen from above: normals +z
            faces += [(index(i, j), index(i + 1, j), index(i + 1, j + 1)),
                      (index(i, j), index(i + 1, j + 1), index(i, j + 1))]
    obj = folder / f"table_top_{cells}.obj"
    obj.write_text("".join(f"v {x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in vertices)
                   + "".join(f"f {a} {b} {c}\n" for a, b, c in faces))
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
    scene = MODELS_DIR / "surface_cleaning.dmd.yaml"
    directives = yaml_load_typed(schema=ModelDirectives, data=scene.read_text()).directives
    for directive in directives:
        if directive.add_model is not None and directive.add_model.name == "table":
            directive.add_model.file = sdf.as_uri()
    return directives, 2 * cells * cells


def sweeps(window: float, repeats: int) -> dict:
    from pydrake.common.yaml import yaml_load_typed
    from pydrake.multibody.parsing import ModelDirectives
    from tjhic_drake.station import MODELS_DIR

    rates = []
    # The experiment's gains: the main scenario's stiff gains are not stable below 1 kHz
    # (the robustness campaign shows it), and this table is about cost.
    gains = ("atjcm: {K_p: [650, 650, 650, 450, 450, 450, 50], "
             "sigma: [8, 8, 8, 15, 22, 22, 22], K_v: [35, 35, 35, 25, 20, 15, 5]}")
    for rate in (250, 500, 1000, 2000):
        step = 0.001 if rate <= 1000 else 0.0005
        text = near_contact_text(f", plant_config: {{time_step: {step}}}, controller: "
                                 f"{{control_period: {1.0 / rate}, {gains}}}")
        scenario = main_scenario(text)
        pair = measure_pair(scenario, window, repeats, check_replay=False)
        a, b = statistics.median(pair["floor"]), statistics.median(pair["tjhic"])
        rates.append({"control_rate_hz": rate, "plant_step_ms": 1e3 * step,
                      "us_per_step_floor": a, "us_per_step_tjhic": b, "ratio": b / a,
                      "realtime_factor": 1e6 * step / b,
                      "controller_us_per_tick": (b - a) * (1.0 / rate) / step,
                      "completed": pair["tjhic_reached_s"] >= window - 1e-9})
    meshes = []
    variants = [("half-space", None), ("box (12 triangles)", "box")]
    with tempfile.TemporaryDirectory() as folder:
        for cells in (4, 16, 32):
            variants.append((f"mesh top {cells}x{cells}", cells))
        for label, variant in variants:
            scenario = main_scenario(near_contact_text())
            if variant == "box":
                box = MODELS_DIR / "surface_cleaning_box_table.dmd.yaml"
                if not box.exists():
                    box = MODELS_DIR / "surface_cleaning.dmd.yaml"
                scenario.directives = yaml_load_typed(
                    schema=ModelDirectives, data=box.read_text()).directives
                triangles = 12
            elif variant is None:
                plane = MODELS_DIR / "surface_cleaning.dmd.yaml"
                if "table_plane" not in plane.read_text():
                    meshes.append({"table_contact": label, "triangles": None,
                                   "note": "not in this version"})
                    continue
                triangles = 0
            else:
                scenario.directives, triangles = table_mesh_directives(Path(folder),
                                                                       variant)
            pair = measure_pair(scenario, window, repeats, check_replay=False)
            a, b = statistics.median(pair["floor"]), statistics.median(pair["tjhic"])
            meshes.append({"table_contact": label, "triangles": triangles,
                           "us_per_step_floor": a, "us_per_step_tjhic": b,
                           "ratio": b / a})
    return {"control_rate": rates, "contact_mesh": meshes}


# ---------------------------------------------------------------------------------------

def run_benchmark(quick: bool, window: float, repeats: int, do_sweeps: bool) -> dict:
    scenario = main_scenario()
    h = scenario.plant_config.time_step
    pair = measure_pair(scenario, window, repeats)
    floor, tjhic = pair["floor"], pair["tjhic"]
    ratios = [b / a for a, b in zip(floor, tjhic)]
    result = {
        "machine": {"platform": platform.platform(), "processor": platform.processor(),
                    "cpus": os.cpu_count(), "python": platform.python_version()},
        "window_s": window, "repeats": repeats, "plant_step_s": h,
        "replay_max_state_error": pair["replay_error"],
        "us_per_step_floor": floor, "us_per_step_tjhic": tjhic, "ratio": ratios,
        "us_per_step_floor_median": statistics.median(floor),
        "us_per_step_tjhic_median": statistics.median(tjhic),
        "ratio_median": statistics.median(ratios),
        "realtime_factor_median": statistics.median([1e6 * h / b for b in tjhic]),
        "realtime_factor_floor_median": statistics.median([1e6 * h / a for a in floor]),
    }
    result["us_per_step_null_structure_median"] = null_structure(
        main_scenario(), window, repeats)
    modules = module_costs(main_scenario(), window)
    result["controller_tick_us"] = {k: v for k, v in modules.items()
                                    if k not in ("total", "calls_per_tick")}
    result["controller_tick_us_median"] = modules["total"]
    result["callbacks_per_tick"] = modules["calls_per_tick"]
    result["html_mb_per_sim_minute"], result["html_mb_fixed"] = html_size(
        main_scenario(), min(window, 10.0))
    if do_sweeps:
        result.update(sweeps(1.0 if quick else 3.0, 1 if quick else repeats))
    return result


def fmt_range(values) -> str:
    return f"{statistics.median(values):7.1f} ({min(values):.1f}-{max(values):.1f})"


def report(result: dict, label: str = "") -> str:
    lines = [f"== {label or 'this version'}: {result['window_s']:g} s window, "
             f"{result['repeats']} repeats, plant step {1e3 * result['plant_step_s']:g} ms"]
    lines.append(f"  replay of B's torques: max state error {result['replay_max_state_error']}")
    lines.append(f"  µs per plant step, median (min-max): floor A {fmt_range(result['us_per_step_floor'])}"
                 f"   TJ-HIC B {fmt_range(result['us_per_step_tjhic'])}")
    lines.append(f"  ratio B/A {result['ratio_median']:.3f} "
                 f"({min(result['ratio']):.3f}-{max(result['ratio']):.3f}); real-time "
                 f"factor B {result['realtime_factor_median']:.2f}, A "
                 f"{result['realtime_factor_floor_median']:.2f}")
    if result.get("us_per_step_null_structure_median") is not None:
        lines.append(f"  the same diagram with every module's computation a no-op (ports, events "
                     f"and callbacks only): {result['us_per_step_null_structure_median']:.1f} "
                     "µs per plant step")
    ticks = result["controller_tick_us"]
    lines.append("  compute per control tick (µs, median, exclusive): " + ", ".join(
        f"{k} {v:.1f}" for k, v in ticks.items()) +
        f"; modules total {result['controller_tick_us_median']:.1f}")
    lines.append(f"  recorded HTML: {result['html_mb_per_sim_minute']:.2f} MB per simulated "
                 f"minute on top of {result.get('html_mb_fixed', float('nan')):.2f} MB for "
                 "the viewer and meshes")
    if "control_rate" in result:
        lines.append("  control rate | plant step | µs/step A | µs/step B | B/A | RTF B | controller µs/tick"
                     "  (experiment's gains, in contact)")
        for row in result["control_rate"]:
            lines.append(f"  {row['control_rate_hz']:9d} Hz | {row['plant_step_ms']:7.2f} ms |"
                         f" {row['us_per_step_floor']:9.1f} | {row['us_per_step_tjhic']:9.1f} |"
                         f" {row['ratio']:.2f} | {row['realtime_factor']:5.2f} |"
                         f" {row['controller_us_per_tick']:.1f}"
                         + ("" if row.get("completed", True) else "  (stopped early)"))
        lines.append("  table contact | triangles | µs/step A | µs/step B | B/A")
        for row in result["contact_mesh"]:
            if row["triangles"] is None:
                lines.append(f"  {row['table_contact']:>18s} | {row.get('note')}")
                continue
            lines.append(f"  {row['table_contact']:>18s} | {row['triangles']:9d} |"
                         f" {row['us_per_step_floor']:9.1f} | {row['us_per_step_tjhic']:9.1f} |"
                         f" {row['ratio']:.2f}")
    return "\n".join(lines)


def compare(revision: str, args) -> int:
    """Runs this benchmark on REV and on the working tree, alternately."""
    with tempfile.TemporaryDirectory() as folder:
        worktree = Path(folder) / "baseline"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach",
                        str(worktree), revision], check=True, capture_output=True)
        try:
            runs = {"baseline": [], "current": []}
            trees = {"baseline": worktree, "current": ROOT}
            for repeat in range(args.repeats):
                for label in ("baseline", "current"):
                    out = Path(folder) / f"{label}_{repeat}.json"
                    env = dict(os.environ, PYTHONPATH=str(trees[label]))
                    command = [sys.executable, str(Path(__file__).resolve()), "--json",
                               str(out), "--repeats", "1", "--window", str(args.window)]
                    if args.quick:
                        command.append("--quick")
                    if repeat > 0:
                        command.append("--no-sweeps")
                    print(f"[{label} {repeat + 1}/{args.repeats}] {trees[label]}",
                          flush=True)
                    subprocess.run(command, check=True, env=env, cwd=trees[label],
                                   stdout=subprocess.DEVNULL)
                    runs[label].append(json.loads(out.read_text()))
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                            str(worktree)], check=False, capture_output=True)
    merged = {}
    for label, results in runs.items():
        first = dict(results[0])
        for key in ("us_per_step_floor", "us_per_step_tjhic", "ratio"):
            first[key] = [v for r in results for v in r[key]]
        first["repeats"] = len(first["ratio"])
        first["us_per_step_floor_median"] = statistics.median(first["us_per_step_floor"])
        first["us_per_step_tjhic_median"] = statistics.median(first["us_per_step_tjhic"])
        first["ratio_median"] = statistics.median(first["ratio"])
        h = first["plant_step_s"]
        first["realtime_factor_median"] = statistics.median(
            [1e6 * h / b for b in first["us_per_step_tjhic"]])
        first["realtime_factor_floor_median"] = statistics.median(
            [1e6 * h / a for a in first["us_per_step_floor"]])
        first["controller_tick_us_median"] = statistics.median(
            [r["controller_tick_us_median"] for r in results])
        merged[label] = first
    for label in ("baseline", "current"):
        print(report(merged[label], f"{label} ({revision if label == 'baseline' else 'working tree'})"))
    if args.json:
        Path(args.json).write_text(json.dumps(merged, indent=2) + "\n")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="a first look in under a minute (12 s window, 1 repeat, "
                             "short sweeps)")
    parser.add_argument("--json", help="write the figures to this JSON file")
    parser.add_argument("--window", type=float, default=None,
                        help="simulated seconds per timed run (default 20; quick 12)")
    parser.add_argument("--repeats", type=int, default=None,
                        help="interleaved A/B repeats (default 3; quick 1)")
    parser.add_argument("--no-sweeps", action="store_true",
                        help="skip the control-rate and mesh-resolution tables")
    parser.add_argument("--baseline", help="also benchmark this git revision, alternately")
    args = parser.parse_args()
    args.window = args.window or (12.0 if args.quick else 20.0)
    args.repeats = args.repeats or (1 if args.quick else 3)
    if args.baseline:
        return compare(args.baseline, args)
    with contextlib.redirect_stderr(io.StringIO()):
        result = run_benchmark(args.quick, args.window, args.repeats, not args.no_sweeps)
    print(report(result))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
