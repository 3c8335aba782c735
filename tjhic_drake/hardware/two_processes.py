"""The station and the controller as two processes (scripts/serve_station.py and
scripts/run_controller.py) over LCM's UDP multicast, confined to a network namespace of
their own: nothing leaves the loopback interface of that namespace, and nothing from
the host's network reaches it. For the tests and ``scripts/benchmark.py
--hardware-loop``.

    unshare -n -- python3 -m tjhic_drake.hardware.two_processes '<JSON>'

runs, inside the new namespace: ``ip link set lo up``, ``ip route add 224.0.0.0/4 dev
lo`` (LCM's multicast group on loopback), the station, then the controller once the
station has printed its first line, and then the JSON's ``action`` at ``at`` s after
the controller engaged: ``none`` (both run to their end), ``kill_station`` or
``kill_controller`` (SIGKILL), ``term_controller`` (SIGTERM). It prints one JSON line:
the exit codes, the output folders, and the wall times of the events.
:func:`run_in_namespace` does all this from the calling process.

The JSON: ``scenario_file``, ``scenario_name``, ``scenario_text`` (both processes),
``station_text`` (YAML on top, for the station only), ``out`` (the two outputs go to
``out``/station and ``out``/controller), ``action``, ``at``, ``timeout`` (s, the most
either may take).
"""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from tjhic_drake.run.cli import DIAGRAMS_DIR

SCRIPTS = DIAGRAMS_DIR.parent / "scripts"
NAMESPACE_SETUP = (("ip", "link", "set", "lo", "up"),
                   ("ip", "route", "add", "224.0.0.0/4", "dev", "lo"))
ACTIONS = ("none", "kill_station", "kill_controller", "term_controller")


def namespace_unavailable() -> str:
    """"" if this process can make a network namespace (``unshare -n``) and set up
    loopback multicast in it, else why not."""
    script = " && ".join(" ".join(command) for command in NAMESPACE_SETUP)
    try:
        result = subprocess.run(["unshare", "-n", "--", "sh", "-c", script],
                                capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as e:
        return f"unshare -n failed: {e}"
    if result.returncode:
        return ("cannot make a network namespace with loopback multicast (unshare -n; "
                f"needs root or CAP_SYS_ADMIN): {result.stderr.strip()[:200]}")
    return ""


def run_in_namespace(spec: dict) -> dict:
    """Runs ``spec`` (module docstring) in a new network namespace; its result."""
    timeout = float(spec.get("timeout", 300)) + 60
    result = subprocess.run(
        ["unshare", "-n", "--", sys.executable, "-m", "tjhic_drake.hardware.two_processes",
         json.dumps(spec)], capture_output=True, text=True, timeout=timeout,
        cwd=DIAGRAMS_DIR.parent)
    lines = [line for line in result.stdout.splitlines() if line.startswith("{")]
    if result.returncode or not lines:
        raise RuntimeError(f"two_processes failed ({result.returncode}): "
                           f"{result.stderr[-2000:]}")
    return json.loads(lines[-1])


def _script(name: str, spec: dict, out: Path, extra_text: str = "") -> list:
    text = spec.get("scenario_text", "{}")
    command = [sys.executable, str(SCRIPTS / f"{name}.py"),
               "--scenario_file", spec["scenario_file"], "--scenario_text", text,
               "--out", str(out)]
    if spec.get("scenario_name"):
        command += ["--scenario_name", spec["scenario_name"]]
    if extra_text:
        # --scenario_text once: merge the two texts as flow mappings, later wins
        command[command.index("--scenario_text") + 1] = _merged(text, extra_text)
    return command


def _merged(base: str, extra: str) -> str:
    import yaml

    def merge(a, b):
        out = dict(a)
        for key, value in b.items():
            out[key] = merge(out[key], value) if isinstance(value, dict) and isinstance(
                out.get(key), dict) else value
        return out

    return json.dumps(merge(yaml.safe_load(base) or {}, yaml.safe_load(extra) or {}))


class _Reader(threading.Thread):
    """Collects a process's stdout lines, noting when one containing ``mark`` came."""

    def __init__(self, stream, mark: str):
        super().__init__(daemon=True)
        self.stream, self.mark = stream, mark
        self.lines = []
        self.marked = threading.Event()
        self.marked_at = None

    def run(self):
        for line in self.stream:
            self.lines.append(line.rstrip("\n"))
            if self.mark in line and not self.marked.is_set():
                self.marked_at = time.monotonic()
                self.marked.set()


def _run(spec: dict) -> dict:
    """Inside the namespace: the module docstring's sequence."""
    for command in NAMESPACE_SETUP:
        subprocess.run(command, check=True)
    action = spec.get("action", "none")
    if action not in ACTIONS:
        raise ValueError(f"action {action!r}: one of {ACTIONS}")
    timeout = float(spec.get("timeout", 300))
    out = Path(spec["out"])
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    station = subprocess.Popen(_script("serve_station", spec, out / "station",
                                       spec.get("station_text", "")),
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env=env)
    station_out = _Reader(station.stdout, "serve_station:")
    station_out.start()
    events = {}
    if not station_out.marked.wait(timeout):
        station.kill()
        raise RuntimeError("the station did not start")
    controller = subprocess.Popen(_script("run_controller", spec, out / "controller"),
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                  text=True, env=env)
    controller_out = _Reader(controller.stdout, "run_controller: engaged")
    controller_out.start()
    start = time.monotonic()
    while not controller_out.marked.wait(0.1):
        if controller.poll() is not None or time.monotonic() - start > timeout:
            break
    if controller_out.marked.is_set() and action != "none":
        time.sleep(max(0.0, controller_out.marked_at + float(spec.get("at", 1.0))
                       - time.monotonic()))
        target = station if action == "kill_station" else controller
        events["action_wall_s"] = time.monotonic() - controller_out.marked_at
        target.send_signal(signal.SIGTERM if action == "term_controller"
                           else signal.SIGKILL)
    result = {"events": events}
    for name, process, reader in (("controller", controller, controller_out),
                                  ("station", station, station_out)):
        try:
            process.wait(timeout)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
        reader.join(5)
        result[name] = {"returncode": process.returncode, "stdout": reader.lines,
                        "stderr": process.stderr.read()[-4000:], "out": str(out / name)}
    return result


if __name__ == "__main__":
    print(json.dumps(_run(json.loads(sys.argv[1]))), flush=True)
