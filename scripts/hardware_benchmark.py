"""The hardware loop's benchmark (scripts/benchmark.py --hardware-loop): the station and
the controller as two processes (scripts/serve_station.py, scripts/run_controller.py)
over LCM's UDP multicast in a network namespace of their own
(tjhic_drake.hardware.two_processes), the main task for --duration s (default 60) at
1 kHz (the main file's ``hardware`` scenario) and at 500 Hz (``hardware_500hz``), each
with the gains derived for its rate and one period of delay.

Printed per rate, from the two processes' metrics.json:

* the controller's compute time from a status's arrival to its command's publication
  (p50, p99, p99.9, max; wall clock) and the tick's own CPU time (p50, p99);
* the interval between statuses as the controller saw them (p50, max), the ticks later
  than two periods, the missed deadlines (a command later than T after its status);
* the station's late commands (a period that took no command answering the status
  before), its period overruns (a period that took it longer than one: the station
  fell behind real time) and its real-time factor;
* the main task's steady force error as the station measured it (true contact force);
* each process's CPU time beside the run's wall time;
* the issue's targets: compute p99 ≤ 400 µs, no tick later than two periods, steady
  force error ≤ 0.05 N.

    python3 scripts/benchmark.py --hardware-loop [--duration S] [--json FILE]

It needs a network namespace (root, or CAP_SYS_ADMIN): it says so and exits 2 if it
cannot make one.
"""

import json
import sys
import tempfile
from pathlib import Path

from tjhic_drake.hardware.two_processes import namespace_unavailable, run_in_namespace
from tjhic_drake.run.cli import DIAGRAMS_DIR

MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"
RATES = {"1 kHz": "hardware", "500 Hz": "hardware_500hz"}
TARGETS = {"compute_p99_us": 400.0, "ticks_later_than_two_periods": 0,
           "force_error_steady_max_N": 0.05}


def measure(name: str, duration: float, folder: Path) -> dict:
    """One two-process run of scenario ``name``; the figures of the module docstring."""
    result = run_in_namespace({
        "scenario_file": str(MAIN), "scenario_name": name,
        "scenario_text": json.dumps({"simulation_duration": duration,
                                     "visualization": {"enabled": False}}),
        "out": str(folder / name), "action": "none", "timeout": duration + 180})
    sides = {}
    for side in ("controller", "station"):
        path = Path(result[side]["out"]) / "metrics.json"
        if not path.exists():
            raise RuntimeError(f"{name}: the {side} wrote no metrics.json: "
                               f"{result[side]['stderr'][-1000:]}")
        sides[side] = json.loads(path.read_text())
    c, s = sides["controller"], sides["station"]
    timing = c["hardware_timing"]
    us = {key: 1e6 * value for key, value in timing["compute_time_s"].items()}
    figures = {
        "controller_status": c["status"], "controller_reason": c["reason"],
        "ticks": timing["ticks"],
        "compute_us": us, "compute_p99_us": us.get("p99"),
        "tick_cpu_us": {k: 1e6 * v for k, v in timing["compute_cpu_time_s"].items()},
        "tick_interval_ms": {k: 1e3 * v for k, v in timing["tick_interval_s"].items()},
        "ticks_later_than_two_periods": timing["ticks_later_than_two_periods"],
        "missed_deadlines": timing["missed_deadlines"],
        "statuses_lost": timing["statuses_lost"],
        "station_late_commands": s["commands_late"],
        "station_period_overruns": s["period_overruns"],
        "station_realtime_factor": s["realtime_factor"],
        "force_error_steady_max_N": s.get("force_error_steady_max_N"),
        "controller_wall_s": c["wall_time_s"],
        "controller_cpu_s": timing["process_cpu_time_s"],
        "station_wall_s": s["wall_time_s"], "station_cpu_s": s["process_cpu_time_s"],
    }
    figures["targets_met"] = {
        "compute_p99_us": figures["compute_p99_us"] is not None
        and figures["compute_p99_us"] <= TARGETS["compute_p99_us"],
        "ticks_later_than_two_periods": figures["ticks_later_than_two_periods"] == 0,
        "force_error_steady_max_N": figures["force_error_steady_max_N"] is not None
        and figures["force_error_steady_max_N"] <= TARGETS["force_error_steady_max_N"]}
    return figures


def report(rate: str, f: dict) -> str:
    def p(d, *keys, digits=0):
        return " / ".join(f"{d[k]:.{digits}f}" for k in keys if k in d)
    met = f["targets_met"]
    force = f["force_error_steady_max_N"]
    return "\n".join([
        f"{rate}: controller {f['controller_status']}"
        + (f" ({f['controller_reason']})" if f["controller_reason"] else "")
        + f", {f['ticks']} ticks",
        f"  compute, status to command (µs, wall): p50/p99/p99.9/max "
        f"{p(f['compute_us'], 'p50', 'p99', 'p999', 'max')}"
        f"   [target p99 <= 400: {'met' if met['compute_p99_us'] else 'MISSED'}]",
        f"  the tick's CPU time (µs): p50/p99 {p(f['tick_cpu_us'], 'p50', 'p99')}",
        f"  status interval (ms): p50/max {p(f['tick_interval_ms'], 'p50', 'max', digits=3)};"
        f" ticks later than 2 periods {f['ticks_later_than_two_periods']}"
        f"   [target 0: {'met' if met['ticks_later_than_two_periods'] else 'MISSED'}];"
        f" missed deadlines {f['missed_deadlines']}; statuses lost {f['statuses_lost']}",
        f"  station: late commands {f['station_late_commands']}, period overruns "
        f"{f['station_period_overruns']}, real-time factor "
        f"{f['station_realtime_factor']:.3f}",
        "  steady force error (station, true contact force): "
        + (f"{force:.4f} N" if force is not None else "— (not settled)")
        + f"   [target <= 0.05 N: {'met' if met['force_error_steady_max_N'] else 'MISSED'}]",
        f"  CPU time: controller {f['controller_cpu_s']:.1f} s in {f['controller_wall_s']:.1f}"
        f" s of its loop, station {f['station_cpu_s']:.1f} s in {f['station_wall_s']:.1f} s",
    ])


def run(duration: float, json_file: "str | None") -> int:
    why = namespace_unavailable()
    if why:
        print(f"error: --hardware-loop needs a network namespace of its own: {why}",
              file=sys.stderr)
        return 2
    results = {}
    with tempfile.TemporaryDirectory() as folder:
        for rate, name in RATES.items():
            print(f"[{rate}] two processes, {duration:g} s ...", flush=True)
            results[rate] = measure(name, duration, Path(folder))
            print(report(rate, results[rate]), flush=True)
    if json_file:
        Path(json_file).write_text(json.dumps(results, indent=2) + "\n")
    return 0
