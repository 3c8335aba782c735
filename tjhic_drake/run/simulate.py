"""Running a diagram for a scenario's duration: progress, interruption, clean stops.

:func:`run_simulation` advances a Simulator in short chunks, prints progress (simulated
time and real-time factor), and never loses a run: Ctrl-C, an exception raised inside
the diagram, or a watchdog's termination all end the loop with a :class:`RunStatus`
saying what happened, and the caller then writes everything logged up to that moment.
"""

import dataclasses as dc
import signal
import sys
import time
import typing

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram


@dc.dataclass
class RunStatus:
    """How a run ended.

    Attributes:
        status: "completed" or "aborted".
        reason: why it was aborted ("" when completed).
        sim_time_s: simulated time reached, s.
        wall_time_s: wall-clock time of the simulation loop, s.
    """

    status: str
    reason: str
    sim_time_s: float
    wall_time_s: float

    @property
    def realtime_factor(self) -> float:
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else 0.0


class _InterruptFlag:
    """Turns SIGINT (Ctrl-C) into a flag checked between simulation chunks."""

    def __init__(self):
        self.raised = False
        self._previous = None

    def __enter__(self):
        self._previous = signal.getsignal(signal.SIGINT)
        try:
            signal.signal(signal.SIGINT, self._handle)
        except ValueError:  # not in the main thread: leave Ctrl-C alone
            self._previous = None
        return self

    def _handle(self, signum, frame):
        self.raised = True

    def __exit__(self, *exc):
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
        return False


def run_simulation(
    diagram: Diagram,
    duration: float,
    simulator: typing.Optional[Simulator] = None,
    progress: bool = True,
    chunk: float = 0.25,
    before_start: typing.Optional[typing.Callable[[Simulator], None]] = None,
    stream=sys.stdout,
) -> tuple[RunStatus, Simulator]:
    """Simulates ``diagram`` from its initial state for ``duration`` seconds.

    Args:
        simulator: an initialized Simulator of ``diagram`` to continue from where it is
            (default: a new one, initialized here).
        progress: print simulated time and real-time factor about every 5 s of wall time.
        chunk: s of simulated time between checks for Ctrl-C and progress lines.
        before_start: called with the initialized Simulator just before time advances
            (e.g. to start a Meshcat recording).

    Returns:
        (RunStatus, the Simulator, whose context holds everything logged so far).
    """
    initialize = simulator is None
    if initialize:
        simulator = Simulator(diagram)
    wall_start = time.perf_counter()
    status, reason = "completed", ""
    with _InterruptFlag() as interrupt:
        try:
            if initialize:
                simulator.Initialize()
            if before_start is not None:
                before_start(simulator)
            wall_start = time.perf_counter()
            last_print = wall_start
            t = simulator.get_context().get_time()
            while t < duration - 1e-12:
                if interrupt.raised:
                    status, reason = "aborted", "interrupted by the user (Ctrl-C)"
                    break
                result = simulator.AdvanceTo(min(duration, t + chunk))
                t = simulator.get_context().get_time()
                if result.reason() == result.ReturnReason.kReachedTerminationCondition:
                    status, reason = "aborted", result.message()
                    break
                now = time.perf_counter()
                if progress and now - last_print > 5.0:
                    last_print = now
                    print(f"  t = {t:7.2f} / {duration:.2f} s   "
                          f"real-time factor {t / (now - wall_start):5.2f}",
                          file=stream, flush=True)
        except KeyboardInterrupt:
            status, reason = "aborted", "interrupted by the user (Ctrl-C)"
        except Exception as e:  # noqa: BLE001 -- any failure inside the diagram
            status, reason = "aborted", f"{type(e).__name__}: {e}"
    wall = time.perf_counter() - wall_start
    return RunStatus(status, reason, simulator.get_context().get_time(), wall), simulator
