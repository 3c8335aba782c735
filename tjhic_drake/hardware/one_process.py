"""The station and the controller in one process, joined only by LCM messages on an
in-process bus (``memq://``): the hardware path with no network and no clock, for tests
and for a dry run of a scenario's hardware settings.

Each side is its own diagram and Simulator, as in two processes, and they take turns:
the station serves one period (advance to t_k, sensor and status out, commands in:
StationServer.step), then the controller ticks on that status (ControllerLoop), and so
on. Its commands are so applied one period after the status they answer, as over a
real link: the run is the single-process run with ``station.actuation_delay`` = T.

A relay between them (a test's faults: dropped, corrupted, stalled messages) is an LCM
subscriber on the station's channels that publishes on the controller's: give the two
sides scenarios whose ``hardware`` channels differ (``station_scenario``).
"""

import typing
import dataclasses as dc
import sys
import time
from pathlib import Path

from tjhic_drake.errors import TjhicDrakeError
from tjhic_drake.hardware import check_hardware_scenario
from tjhic_drake.hardware.bus import LcmBus
from tjhic_drake.hardware.controller_client import ControllerLoop
from tjhic_drake.hardware.station_server import StationServer
from tjhic_drake.run.output_folder import OutputWriter, prepare_output_dir
from tjhic_drake.run.outputs import write_scenario

if typing.TYPE_CHECKING:
    from tjhic_drake.run.scenario import Scenario


@dc.dataclass
class OneProcessRun:
    """What a run in one process measured: each side's metrics (the controller's as a
    hardware run writes them, the station's from the true contact force)."""

    station: dict
    controller: dict


def run_in_one_process(scenario: "Scenario", out_dir: "str | Path", bus: "LcmBus | None" = None,
                       station_scenario=None, stream=None) -> OneProcessRun:
    """Runs ``scenario`` (the controller's side; ``station_scenario``: the station's,
    default the same) over ``bus`` (default a new ``memq://`` LcmBus), writing the
    controller's outputs to ``out_dir``/controller and the station's to
    ``out_dir``/station."""
    stream = stream or sys.stdout
    station_scenario = station_scenario or scenario
    check_hardware_scenario(scenario)
    bus = bus or LcmBus("memq://")
    out_dir = Path(out_dir)
    server = StationServer(station_scenario, bus)
    loop = ControllerLoop(scenario, bus, stream)
    server.start()
    loop.wait_for_messages(scenario.hardware.wait_for_messages)
    loop.engage()
    controller_dir = out_dir / "controller"
    prepare_output_dir(controller_dir)
    writer = OutputWriter(controller_dir)
    write_scenario(scenario, writer)
    reason = ""
    wall = time.perf_counter()
    periods = scenario.hardware.safety.message_timeout_periods
    missed = 0
    try:
        while not loop.done:
            server.step()
            bus.handle()                         # what a relay forwarded, if any
            # A status lost on the way: the station serves on (the arm's clock runs),
            # up to the periods the controller waits for one; then it stops.
            missed = 0 if loop.has_new_status() else missed + 1
            if 0 < missed < periods:
                continue
            reason = loop.wait_for_status() or loop.tick()
            if reason:
                break
    except TjhicDrakeError as e:
        reason = str(e)
    finally:
        loop.stop()
    server.step()                              # the zero command reaches the station
    controller = loop.finish(reason, controller_dir, writer)
    station = server.finish("completed", "", time.perf_counter() - wall,
                            out_dir / "station", stream)
    return OneProcessRun(station, controller)
