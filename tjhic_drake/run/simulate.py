"""Running a diagram for a scenario's duration: progress, interruption, clean stops.

:func:`run_simulation` advances a Simulator in short chunks, prints progress (simulated
time and real-time factor), and never loses a run: Ctrl-C or a termination signal
(SIGTERM, SIGHUP; :class:`StopSignals`), an exception raised inside the diagram, or a
watchdog's termination all end the loop with a :class:`RunStatus`
saying what happened, and the caller then writes everything logged up to that moment.
"""

import contextlib
import dataclasses as dc
import signal
import sys
import time
import typing

from pydrake.common import RandomGenerator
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


#: The seed of every run's random state (run_simulation).
RANDOM_SEED = 0
#: The most steps (of the plant or the controller, whichever is shorter) between two
#: checks of the run's stop flag: a plant step of 1 µs made the 0.25 s chunk 250,000
#: steps, and a study's 8 s time limit ran 100 s.
STEPS_PER_CHECK = 2000


def check_interval(time_step: float, control_period: float, longest: float = 0.25) -> float:
    """s of simulated time between checks for a stop and progress lines: ``longest``, or
    STEPS_PER_CHECK of the shorter step when that is less. It depends on simulated time
    only, so a run's results do not depend on how loaded the machine was (and the
    diagrams are discrete: a chunk's end changes nothing)."""
    steps = [step for step in (time_step, control_period) if step > 0]
    return min([longest] + [STEPS_PER_CHECK * step for step in steps])

#: The signals that stop a run cleanly: Ctrl-C, ``kill`` (SIGTERM), a closed terminal.
STOP_SIGNALS = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP")
                     if hasattr(signal, name))


class StopSignals:
    """While active, SIGINT, SIGTERM and SIGHUP only raise a flag: the simulation loop
    stops at its next check, and whatever runs afterwards inside the same ``with`` (the
    writing of the outputs) is not interrupted by a second signal. Outside the main thread
    (where Python cannot install handlers) it does nothing.

    Attributes:
        received: the signals received so far, in order.
    """

    def __init__(self, ignore_afterwards: bool = False):
        """``ignore_afterwards``: on exit, ignore these signals instead of restoring the
        previous handlers (for a process that exits right after: its outputs are
        written, and a late signal must not turn its exit status into a kill)."""
        self.received: list[int] = []
        self._previous: dict = {}
        self._ignore_afterwards = ignore_afterwards

    def __enter__(self):
        try:
            for signum in STOP_SIGNALS:
                self._previous[signum] = signal.signal(signum, self._handle)
        except ValueError:  # not the main thread: leave the signals alone
            self._restore()
        return self

    def _handle(self, signum, frame):
        self.received.append(signum)

    def _restore(self, ignore: bool = False):
        for signum, previous in self._previous.items():
            signal.signal(signum, signal.SIG_IGN if ignore else previous)
        self._previous = {}

    def __exit__(self, *exc):
        self._restore(self._ignore_afterwards)
        return False

    @property
    def reason(self) -> str:
        """Why the run was stopped, from the first signal ("" if none)."""
        if not self.received:
            return ""
        first = self.received[0]
        if first == signal.SIGINT:
            return "interrupted by the user (Ctrl-C)"
        return f"stopped by signal {signal.Signals(first).name}"


def run_simulation(
    diagram: Diagram,
    duration: float,
    simulator: typing.Optional[Simulator] = None,
    progress: bool = True,
    chunk: float = 0.25,
    before_start: typing.Optional[typing.Callable[[Simulator], None]] = None,
    stream=sys.stdout,
    stop: typing.Optional[StopSignals] = None,
    loop: "typing.Callable[[Simulator, float], tuple[str, str]] | None" = None,
) -> tuple[RunStatus, Simulator]:
    """Simulates ``diagram`` from its initial state for ``duration`` seconds.

    Args:
        simulator: an initialized Simulator of ``diagram`` to continue from where it is
            (default: a new one, initialized here).
        progress: print simulated time and real-time factor about every 5 s of wall time.
        chunk: s of simulated time between checks for Ctrl-C and progress lines.
        before_start: called with the initialized Simulator just before time advances
            (e.g. to start a Meshcat recording).
        stop: an active StopSignals whose flag ends the loop (default: one of its own,
            active only while the loop runs). Pass the caller's own to keep the signals
            deferred while it writes the outputs afterwards.
        loop: ``loop(simulator, duration) -> (status, reason)`` advances instead of the
            loop here (a live run's, tjhic_drake.run.live.session.run_live).

    Returns:
        (RunStatus, the Simulator, whose context holds everything logged so far).
    """
    initialize = simulator is None
    if initialize:
        simulator = Simulator(diagram)
        # Every run starts from the same random state, so a sensor's noise (Drake's
        # RandomSource, seeded by a per-process counter otherwise) repeats whatever ran
        # before in the process: a study's worker runs many points. For the systems
        # without random elements this is their default state.
        diagram.SetRandomContext(simulator.get_mutable_context(),
                                 RandomGenerator(RANDOM_SEED))
    wall_start = time.perf_counter()
    status, reason = "completed", ""
    with contextlib.nullcontext(stop) if stop is not None else StopSignals() as stop:
        try:
            if initialize:
                simulator.Initialize()
            if before_start is not None:
                before_start(simulator)
            wall_start = time.perf_counter()
            last_print = wall_start
            t = simulator.get_context().get_time()
            if loop is not None:
                status, reason = loop(simulator, duration)
                t = duration                      # (the loop's own; skip the one here)
            while t < duration - 1e-12:
                if stop.received:
                    status, reason = "aborted", stop.reason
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
