"""One point of a study, run where a worker runs it: from the scenario's YAML text to a
row of the results table. Nothing of pydrake crosses a process boundary: the worker
gets text and returns a dict of numbers and strings.
"""

import contextlib
import io
import math
import time
from pathlib import Path

from tjhic_drake.errors import TjhicDrakeError
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.run.simulate import StopSignals


class TimeLimit(StopSignals):
    """A StopSignals whose flag also rises once ``seconds`` of wall time have passed: the
    simulation stops at its next check (simulate.check_interval: 0.25 s of simulated
    time, or 2000 steps when shorter) and the run writes its outputs, as for Ctrl-C,
    with the reason "time limit". Its row is ``failed``, not ``aborted``: the runner's
    limit, not the controller's outcome, ended it, so ``--retry_failed`` (with a larger
    ``time_limit``) runs it again. A point stuck where no check comes (a build, one long
    step) is stopped by the runner instead (runner.hard_stop_after)."""

    @property
    def expired(self) -> bool:
        return not self._received and time.monotonic() >= self._deadline

    def __init__(self, seconds: float):
        super().__init__()
        self._deadline = time.monotonic() + seconds
        self._seconds = seconds

    @property
    def received(self):
        if self._received or time.monotonic() < self._deadline:
            return self._received
        return ["time limit"]

    @received.setter
    def received(self, value):
        self._received = value

    @property
    def reason(self) -> str:
        if self._received:
            return super().reason
        return f"time limit: the point ran longer than {self._seconds:g} s of wall time"


def run_point(point_id: str, scenario_yaml: str, out_dir: str, time_limit: float) -> dict:
    """Runs one point into ``out_dir`` and returns its row: id, status (completed,
    aborted, failed), reason, wall and CPU seconds, and every scalar of metrics.json.
    A scenario that cannot be built, anything the run raises, or a run stopped by the
    time limit, is a ``failed`` row with the reason; the worker lives on."""
    from tjhic_drake.run.execute import execute_run   # pydrake, on the worker only

    wall, cpu = time.perf_counter(), time.process_time()
    row = {"id": point_id}
    try:
        scenario = load_scenario(scenario_text=scenario_yaml)
        # the run's own console lines (a file it could not write) stay in the worker:
        # the row says what they would
        with TimeLimit(time_limit) as stop, contextlib.redirect_stderr(io.StringIO()):
            metrics = execute_run(scenario, Path(out_dir), progress=False,
                                  stream=io.StringIO(), stop=stop)
        row["status"], row["reason"] = metrics["status"], metrics["reason"]
        if metrics["status"] == "aborted" and stop.expired:
            row["status"] = "failed"
        row.update({key: _cell(value) for key, value in metrics.items()
                    if key not in ("status", "reason") and _is_scalar(value)})
        # a file the run could not write (a full disk) is named in its row
        row["files_not_written"] = ", ".join(metrics.get("files_not_written") or [])
    except TjhicDrakeError as e:
        row["status"], row["reason"] = "failed", str(e)
    except Exception as e:  # noqa: BLE001 -- a point's failure must not end the study
        row["status"], row["reason"] = "failed", f"{type(e).__name__}: {e}"
    row["wall_s"] = time.perf_counter() - wall
    row["cpu_s"] = time.process_time() - cpu
    return row


def _is_scalar(value) -> bool:
    return value is None or isinstance(value, (bool, int, float, str))


def _cell(value):
    """A table cell: None for a non-finite number (metrics.json writes them as null)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
