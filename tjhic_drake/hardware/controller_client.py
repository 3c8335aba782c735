"""The controller against an arm's driver over LCM (scripts/run_controller.py): the
unchanged TJ-HIC diagram (or any kind in the slot) between the driver's status and the
wrist sensor's messages and the driver's command sender, behind the safety layer.

The diagram::

    estimated_state (q, q̇ of the status) ─┬─▶ controller ── τ ──▶ (− g(q)) ──▶ safety layer ──▶ torque
    measured_wrench (the last lcmt_force_torque) ── F_e ───────────────┘
                                                   (the loggers read the same ports)

(− g(q): the controller model's gravity torque, removed when the driver compensates
gravity itself, hardware.driver_compensates_gravity.) The loop decodes the status and
the sensor's messages itself and sets the diagram's two inputs (a Python message in a
Drake system's state is deep-copied at every update, and a lost status needs the
measurements of the periods it missed: 2, below), and it encodes the command from the
safety layer's torque (tjhic_drake.hardware.drivers.command_message: the message
Drake's PandaCommandSender or IiwaCommandSender makes, but stamped with the stamp of the
status it answers, as drake-franka-driver expects).

The loop (:class:`ControllerLoop`, run by :func:`run_controller`), one control tick per
status message:

1. **Engage** only once a status and a sensor message have both come (within
   hardware.wait_for_messages), and only if the measured posture is within
   hardware.safety.start_tolerance of the scenario's initial_position; otherwise one
   line says which, and nothing is commanded. Engaging takes the newest messages,
   computes τ(0) (the controller's initialization) and sends it.
2. **Each tick**: wait for the next status (hardware.safety.message_timeout_periods
   control periods from the last at most; longer is a stop); set it and the newest
   sensor message as the diagram's inputs; advance the diagram to the status's own
   time and handle that time's events (the controller's update: its clock is the
   arm's); ask the safety layer; publish the command. A status that was lost is a
   tick the controller still takes, on the measurement interpolated between the
   statuses before and after it, so its integrators and its damping see the motion the
   arm made (that tick's command is not sent: the driver held the one before). A sensor silent for more than the same number of periods, a
   driver reporting that the arm takes no command (the Franka's reflex or user stop),
   the safety layer's breach, the controller's own termination (a non-finite torque)
   or a stop signal end the run: the last command sent is zero (the driver then holds
   the arm against gravity, and its watchdog on its brakes), the reason goes to
   metrics.json, every output is kept. A malformed message is dropped, counted and
   reported in one line; the run goes on with the next good one.
3. **Timing** per tick, written to metrics.json (``hardware_timing``): the compute time
   from the status's arrival to the command's publication (p50, p99, p99.9, max; and
   the tick's own CPU time beside it), the
   interval between statuses (p50 ... max, its jitter: the standard deviation, and the
   ticks later than two periods), the missed deadlines (ticks whose command left more
   than T after their status came), and the statuses lost.

The outputs are a simulation run's (log, metrics, figures, scenario, gains), all from
what the controller measured: the force metrics use the sensor (force_source
"sensor"), the recording (tjhic_drake.hardware.replay, drawn after the run) shows the
arm at the measured posture and the sensor's force.
"""

import dataclasses as dc
import gc
import sys
import time
import typing
from pathlib import Path

import drake
import numpy as np
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, Demultiplexer, Gain, PassThrough
from tjhic_drake.controller_slot import diagnostic_ports, make_controller
from tjhic_drake.errors import ConfigurationError, TjhicDrakeError
from tjhic_drake.hardware.bus import LcmBus
from tjhic_drake.hardware.drivers import CommandEncoder, DriverMessages, driver_messages
from tjhic_drake.hardware.force_torque import message_wrench
from tjhic_drake.hardware.safety_layer import SafetyLayer
from tjhic_drake.run.checks import check_scenario_against_arm
from tjhic_drake.run.execute import (
    TjhicRun,
    needs_surface_geometry,
    surface_geometry,
    task_frame,
    write_results,
)
from tjhic_drake.run.gains import resolve_gains
from tjhic_drake.run.output_folder import OutputWriter, claim_output_dir, prepare_output_dir
from tjhic_drake.run.outputs import write_diagrams, write_scenario
from tjhic_drake.run.signal_log import SIGNALS, add_signal_loggers
from tjhic_drake.run.simulate import RunStatus

if typing.TYPE_CHECKING:
    from tjhic_drake.run.scenario import Scenario


@dc.dataclass
class ControllerClient:
    """The client's diagram and the handles the loop needs."""

    run: TjhicRun
    safety: SafetyLayer
    messages: DriverMessages
    force_torque_channel: str
    num_joints: int

    @property
    def status_channel(self) -> str:
        return self.messages.status_channel

    @property
    def status_type(self) -> type:
        return self.messages.status_type


def make_controller_client(scenario: "Scenario") -> ControllerClient:
    """The client diagram of the module docstring for ``scenario``."""
    hardware = scenario.hardware
    messages = driver_messages(hardware)
    arm = scenario.arm_model()
    R_WC = task_frame(scenario, arm)
    check_scenario_against_arm(scenario, arm, R_WC)
    gains = resolve_gains(scenario, arm, R_WC, real_arm=True)
    n = arm.num_joints
    T = scenario.controller.control_period
    builder = DiagramBuilder()
    state = builder.AddNamedSystem("estimated_state", PassThrough(2 * n))
    builder.ExportInput(state.get_input_port(), "estimated_state")
    joints = builder.AddNamedSystem("joints", Demultiplexer([n, n]))
    builder.Connect(state.get_output_port(), joints.get_input_port())
    ft = builder.AddNamedSystem("measured_wrench", PassThrough(6))
    builder.ExportInput(ft.get_input_port(), "measured_wrench")
    controller = builder.AddSystem(make_controller(
        arm, gains.controller, scenario.task, scenario.desired_force, R_WC,
        surface_geometry(scenario, arm) if needs_surface_geometry(scenario.task)
        else None))
    builder.Connect(state.get_output_port(), controller.GetInputPort("estimated_state"))
    if controller.HasInputPort("measured_wrench"):
        builder.Connect(ft.get_output_port(), controller.GetInputPort("measured_wrench"))
    command = controller.GetOutputPort("actuation")
    if hardware.driver_compensates_gravity:
        gravity = builder.AddNamedSystem("model_gravity", InverseDynamics(
            arm.plant, InverseDynamics.InverseDynamicsMode.kGravityCompensation,
            arm.context))
        builder.Connect(state.get_output_port(), gravity.get_input_port_estimated_state())
        negative = builder.AddNamedSystem("less_gravity", Gain(-1.0, n))
        builder.Connect(gravity.get_output_port_generalized_force(),
                        negative.get_input_port())
        less = builder.AddNamedSystem("command_less_gravity", Adder(2, n))
        builder.Connect(command, less.get_input_port(0))
        builder.Connect(negative.get_output_port(), less.get_input_port(1))
        command = less.get_output_port()
    safety_config = hardware.safety
    plant = arm.plant
    safety = builder.AddNamedSystem("safety_layer", SafetyLayer(
        T, np.asarray(safety_config.torque_limit or arm.effort_limits, dtype=float),
        safety_config.torque_rate_limit, plant.GetPositionLowerLimits(),
        plant.GetPositionUpperLimits(), safety_config.position_margin,
        np.asarray(safety_config.velocity_limit or plant.GetVelocityUpperLimits(),
                   dtype=float),
        safety_config.force_limit))
    builder.Connect(command, safety.GetInputPort("torque"))
    builder.Connect(state.get_output_port(), safety.GetInputPort("estimated_state"))
    builder.Connect(ft.get_output_port(), safety.GetInputPort("measured_wrench"))
    ports = diagnostic_ports(controller, SIGNALS)
    ports.update({"F_e": ft.get_output_port(), "q": joints.get_output_port(0),
                  "v": joints.get_output_port(1),
                  "tau_applied": controller.GetOutputPort("actuation")})
    loggers = add_signal_loggers(builder, ports, scenario.logging.period, forced=True)
    diagram = builder.Build()
    diagram.set_name("controller client")
    run = TjhicRun(scenario, diagram, None, controller, loggers, None, R_WC, gains)
    return ControllerClient(run, safety, messages, hardware.force_torque_channel, n)


class _Arrivals:
    """Counts the messages of one channel and keeps the last one's arrival (wall time),
    its own timestamp (s), the message and its ``values(message)`` (a vector); a message
    that does not decode, or that ``values`` refuses (ValueError: a status for another
    number of joints), is counted as malformed and its line kept in ``malformed_lines``."""

    def __init__(self, bus, channel: str, message_type: type, timestamp_field: str,
                 values: typing.Callable[[object], np.ndarray]):
        self.count = 0
        self.arrival = None
        self.stamp = None
        self.message = None
        self.value = None
        self.malformed = 0
        self.malformed_lines: typing.List[str] = []
        self._type, self._field, self._values = message_type, timestamp_field, values
        self._channel = channel
        bus.subscribe(channel, self._on_message)

    def _on_message(self, data: bytes) -> None:
        arrival = time.perf_counter()
        try:
            message = self._type.decode(data)
            value = self._values(message)
            if not np.isfinite(value).all():
                raise ValueError("a value that is not finite")
        except Exception as e:  # noqa: BLE001 -- whatever a corrupt packet raises
            self.malformed += 1
            self.malformed_lines.append(
                f"hardware: dropped a malformed {self._type.__name__} on {self._channel} "
                f"({len(data)} bytes: {type(e).__name__}: {e})")
            return
        self.count += 1
        self.arrival = arrival
        self.message, self.value = message, value
        self.stamp = getattr(message, self._field) * 1e-6


def _status_values(messages: DriverMessages, n: int) -> typing.Callable:
    """A status message → x = [q; q̇] (2n), refusing a status of another size."""
    def values(message) -> np.ndarray:
        q = getattr(message, messages.position_field)
        v = getattr(message, messages.velocity_field)
        if message.num_joints != n or len(q) != n or len(v) != n:
            raise ValueError(f"a status of {message.num_joints} joints, the arm has {n}")
        return np.concatenate((q, v))
    return values


#: ticks between two collections of Python's young objects (ControllerLoop.engage)
GC_EVERY = 100


def _advance(simulator, t: float) -> str:
    """The diagram to ``t`` and that time's events (the controller's update, every
    module's at once, as a simulation runs them); "" or why the controller stopped
    itself (the ATJCM refuses a non-finite torque)."""
    result = simulator.AdvanceTo(t)
    if result.reason() != result.ReturnReason.kReachedTerminationCondition:
        result = simulator.AdvancePendingEvents()
    if result.reason() == result.ReturnReason.kReachedTerminationCondition:
        return result.message()
    return ""


def _percentiles(values: typing.Sequence[float]) -> dict:
    values = np.asarray(values, dtype=float)
    if not values.size:
        return {}
    return {"p50": float(np.percentile(values, 50)), "p99": float(np.percentile(values, 99)),
            "p999": float(np.percentile(values, 99.9)), "max": float(values.max())}


class ControllerLoop:
    """The loop of the module docstring on ``bus`` (an LcmBus): :meth:`wait_for_messages`,
    :meth:`engage`, then :meth:`wait_for_status` and :meth:`tick` until either returns
    a reason to stop or the duration is reached (:attr:`done`), then :meth:`finish`."""

    def __init__(self, scenario: "Scenario", bus, stream=None):
        self.scenario = scenario
        self.bus = bus
        self.stream = stream or sys.stdout
        self.client = make_controller_client(scenario)
        self.run = self.client.run
        self.period = scenario.controller.control_period
        #: hardware.safety.message_timeout_periods, read on every tick
        self._timeout_periods = scenario.hardware.safety.message_timeout_periods
        self.status = _Arrivals(bus, self.client.status_channel, self.client.status_type,
                                "utime", _status_values(self.client.messages,
                                                        self.client.num_joints))
        self.sensor = _Arrivals(bus, self.client.force_torque_channel,
                                drake.lcmt_force_torque, "timestamp", message_wrench)
        self.simulator = Simulator(self.run.diagram)
        self.context = self.simulator.get_mutable_context()
        self._logger_context = self.run.loggers.logger.GetMyContextFromRoot(self.context)
        self._log_every = max(1, int(round(scenario.logging.period
                                           / scenario.controller.control_period)))
        self._safety_context = self.client.safety.GetMyContextFromRoot(self.context)
        self._torque_port = self.client.safety.GetOutputPort("torque")
        self._encoder = CommandEncoder(self.client.messages, self.client.num_joints)
        self._command_channel = self.client.messages.command_channel
        self._state = self.run.diagram.GetInputPort("estimated_state").FixValue(
            self.context, np.zeros(2 * self.client.num_joints))
        self._previous_state = None            # (stamp, x) of the last tick's status
        self._wrench = self.run.diagram.GetInputPort("measured_wrench").FixValue(
            self.context, np.zeros(6))
        self.computes: typing.List[float] = []
        self.compute_cpu: typing.List[float] = []     # the tick's own CPU time
        self.intervals: typing.List[float] = []
        self.late = 0
        self.lost = 0
        self.stop_after_last_status = None
        self._reported_malformed = 0
        self._seen = 0
        self._sensor_seen = 0
        self._quiet_sensor = 0
        self._start_stamp = None
        self._last_arrival = None
        self.wall_start = None

    @property
    def done(self) -> bool:
        return self.context.get_time() >= self.scenario.simulation_duration - 1e-9

    def _report_malformed(self) -> None:
        lines = self.status.malformed_lines + self.sensor.malformed_lines
        for line in lines[self._reported_malformed:]:
            print(line, file=self.stream, flush=True)
        self._reported_malformed = len(lines)

    def wait_for_messages(self, seconds: float) -> None:
        """Until a status and a sensor message have both come; after ``seconds``, a
        ConfigurationError naming what is missing (nothing is commanded)."""
        end = time.perf_counter() + seconds
        while (not self.status.count or not self.sensor.count) \
                and time.perf_counter() < end:
            self.bus.handle(0.02)
        self._report_malformed()
        client = self.client
        missing = [f"{what} on {channel}" for what, channel, arrivals in (
            (client.status_type.__name__, client.status_channel, self.status),
            ("lcmt_force_torque", client.force_torque_channel, self.sensor))
            if not arrivals.count]
        if missing:
            raise ConfigurationError("hardware.wait_for_messages", (
                f"hardware: refused to engage: no {' and no '.join(missing)} within "
                f"{seconds:g} s (hardware.wait_for_messages); is the driver (or "
                "scripts/serve_station.py) running on the same --lcm URL and channels? "
                "Nothing was commanded"))

    def _set_inputs(self, x: np.ndarray) -> None:
        """The diagram's inputs: the state ``x`` and the newest sensor message."""
        # (GetMutableData marks what depends on an input out of date)
        self._state.GetMutableData().get_mutable_value().SetFromVector(x)
        self._wrench.GetMutableData().get_mutable_value().SetFromVector(self.sensor.value)

    def check_start_posture(self) -> None:
        """Refuses to engage (ConfigurationError) while the measured posture (the last
        status) is farther than hardware.safety.start_tolerance from initial_position."""
        self.bus.handle()
        self._set_inputs(self.status.value)
        scenario = self.scenario
        if not scenario.initial_position:
            return
        q = self.status.value[:self.client.num_joints]
        start = np.asarray(scenario.initial_position, dtype=float)
        far = np.abs(q - start)
        tolerance = scenario.hardware.safety.start_tolerance
        if far.max() > tolerance:
            j = int(np.argmax(far))
            raise ConfigurationError("initial_position", (
                f"hardware: refused to engage: the arm measures "
                f"{np.round(q, 4).tolist()} rad, the scenario's initial_position is "
                f"{np.round(start, 4).tolist()} rad: joint {j + 1} is {far[j]:.4f} rad "
                f"away, more than hardware.safety.start_tolerance ({tolerance:g} rad); "
                "move the arm to its start (or set initial_position to where it is). "
                "Nothing was commanded"))

    def warm_up(self, ticks: int = 10) -> None:
        """Runs ``ticks`` control ticks on a copy of the diagram's Context, on the last
        status, and throws them away: the first ticks of a fresh diagram cost many
        periods (caches, first calls), which the arm must not wait for. Then collects
        Python's garbage and takes its collector in hand (below)."""
        self.bus.handle()
        self._set_inputs(self.status.value)
        simulator = Simulator(self.run.diagram, self.context.Clone())
        simulator.Initialize()
        context = simulator.get_context()
        safety = self.client.safety
        for k in range(1, ticks + 1):
            _advance(simulator, k * self.period)
            safety.GetOutputPort("torque").Eval(safety.GetMyContextFromRoot(context))
            self.run.loggers.logger.ForcedPublish(
                self.run.loggers.logger.GetMyContextFromRoot(context))
        # From here on Python's collector runs when the loop has time for it (after a
        # command, every GC_EVERY ticks), not when an allocation count says (in the
        # middle of a tick), and what exists now is never scanned again (gc.freeze).
        gc.collect()
        gc.freeze()
        gc.disable()

    def engage(self) -> None:
        """Latches the newest messages, initializes the controller on them (τ(0): the
        controller's time 0 is that status's stamp) and sends τ(0). Checks the start
        posture again first (the arm may have moved since)."""
        self.check_start_posture()
        self.simulator.Initialize()
        self._seen, self._sensor_seen = self.status.count, self.sensor.count
        self._start_stamp = self.status.stamp
        self._previous_state = (self.status.stamp, self.status.value)
        self._last_arrival = self.status.arrival
        self._publish()
        self.run.loggers.logger.ForcedPublish(self._logger_context)      # t = 0
        self.wall_start = time.perf_counter()

    def wait_for_status(self) -> str:
        """Blocks until a new status has come: "" then, else why the run stops (none
        within hardware.safety.message_timeout_periods control periods of the last:
        N − 1 statuses lost in a row are ridden through when the next is on time)."""
        periods = self._timeout_periods
        has_new = self.has_new_status
        deadline = self._last_arrival + periods * self.period
        while not has_new():
            left = deadline - time.perf_counter()
            if left <= 0:
                break
            self.bus.handle(left)
        self.bus.handle()                        # the sensor's message of the same tick
        self._report_malformed()
        if self.status.count == self._seen:
            self.stop_after_last_status = time.perf_counter() - self._last_arrival
            bad = (f" ({self.status.malformed} malformed messages on it so far)"
                   if self.status.malformed else "")
            return (f"hardware: no {self.client.status_type.__name__} on "
                    f"{self.client.status_channel} for {periods} control periods "
                    f"(hardware.safety.message_timeout_periods){bad}: the arm's driver "
                    "stopped or the link is down")
        return ""

    def has_new_status(self) -> bool:
        """Whether a status has come since the last tick (as handled so far)."""
        return self.status.count != self._seen


    def tick(self) -> str:
        """One control tick on the status just come (module docstring, 2); "" or why
        the run stops."""
        T = self.period
        cpu = time.thread_time()
        self._seen = self.status.count
        received = self.status.arrival
        self.intervals.append(received - self._last_arrival)
        self._last_arrival = received
        stopped = self.client.messages.stopped(self.status.message)
        if stopped:
            return f"hardware: the arm's driver reports {stopped}"
        self._quiet_sensor = (0 if self.sensor.count != self._sensor_seen
                              else self._quiet_sensor + 1)
        self._sensor_seen = self.sensor.count
        periods = self._timeout_periods
        if self._quiet_sensor > periods:
            return (f"hardware: no lcmt_force_torque on {self.client.force_torque_channel}"
                    f" for more than {periods} control periods "
                    "(hardware.safety.message_timeout_periods): the wrist sensor stopped")
        stamp, x = self.status.stamp, self.status.value
        previous = int(round(self.context.get_time() / T))
        tick = max(int(round((stamp - self._start_stamp) / T)), previous + 1)
        if tick - previous - 1 >= periods:
            return (f"hardware: {tick - previous - 1} statuses in a row were not seen "
                    f"(from t = {(previous + 1) * T:.3f} s), "
                    f"hardware.safety.message_timeout_periods is {periods}: the link "
                    "dropped them or the controller fell behind the arm")
        t0, x0 = self._previous_state
        for k in range(previous + 1, tick):       # statuses lost on the way
            fraction = (self._start_stamp + k * T - t0) / (stamp - t0)
            self._set_inputs(x0 + fraction * (x - x0))
            why = _advance(self.simulator, k * T)
            if why:
                return why
        self.lost += tick - previous - 1
        self._set_inputs(x)
        why = _advance(self.simulator, tick * T)
        if why:
            return why
        self._previous_state = (stamp, x)
        breach = self.client.safety.breach(self._safety_context)
        self._publish()
        sent = time.perf_counter()
        self.computes.append(sent - received)
        self.compute_cpu.append(time.thread_time() - cpu)
        self.late += int(sent - received > T)
        if tick % self._log_every == 0:         # after the command: not in its time
            self.run.loggers.logger.ForcedPublish(self._logger_context)
        if tick % GC_EVERY == 0:
            gc.collect(1)
        return breach                         # if any, the command just sent was zero

    def _publish(self) -> None:
        """Sends the safety layer's torque, stamped with the last status's own stamp."""
        torque = self._torque_port.Eval(self._safety_context)
        self.bus.publish(self._command_channel,
                         self._encoder.encode(torque, self.status.message.utime))

    def stop(self) -> None:
        """The safe last command: zero torque (the driver's gravity compensation holds
        the arm; with no command after it, its watchdog holds the brakes). Python's
        collector is back on its own."""
        gc.enable()
        safety = self.client.safety
        safety.disengage(safety.GetMyMutableContextFromRoot(self.context))
        self._publish()

    def timing(self) -> dict:
        """The loop's timing (module docstring, 3), s."""
        T = self.period
        intervals = np.asarray(self.intervals, dtype=float)
        return {"ticks": len(self.computes), "control_period_s": T,
                "compute_time_s": _percentiles(self.computes),
                # the CPU time of the tick itself (from its start, not the arrival)
                "compute_cpu_time_s": _percentiles(self.compute_cpu),
                "tick_interval_s": _percentiles(intervals),
                "tick_interval_jitter_s": float(np.std(intervals)) if intervals.size
                else None,
                "tick_interval_deviation_max_s": float(np.max(np.abs(intervals - T)))
                if intervals.size else None,
                "ticks_later_than_two_periods": int(np.sum(intervals > 2 * T)),
                "missed_deadlines": self.late,
                "statuses_lost": self.lost,
                # s from the last status to the stop, when it stopped for want of one
                "stop_after_last_status_s": self.stop_after_last_status,
                "process_cpu_time_s": time.process_time(),
                "malformed_messages": {"status": self.status.malformed,
                                       "force_torque": self.sensor.malformed}}

    def finish(self, reason: str, out_dir, writer: OutputWriter) -> dict:
        """metrics.json and the other outputs (module docstring); the metrics."""
        from tjhic_drake.hardware.replay import write_replay

        wall = time.perf_counter() - self.wall_start if self.wall_start else 0.0
        status = RunStatus("aborted" if reason else "completed", reason,
                           self.context.get_time(), wall)
        scenario = self.scenario
        recording = (lambda log, path: write_replay(scenario, log["t"], log["q"],
                                                    log["F_e"][:, :3], path)) \
            if scenario.visualization.enabled else None
        return write_results(self.run, self.context, status, out_dir, self.stream, writer,
                             extra={"hardware_timing": self.timing()}, recording=recording)


def run_controller(scenario: "Scenario", out_dir, lcm_url: str, stop, stream=None) -> dict:
    """The loop of the module docstring on ``lcm_url``; writes ``out_dir`` and returns
    the metrics. Refusing to engage (no messages, a posture too far from the start) is
    a ConfigurationError, with nothing commanded and nothing written."""
    from tjhic_drake.hardware import check_hardware_scenario

    stream = stream or sys.stdout
    out_dir = Path(out_dir)
    check_hardware_scenario(scenario)
    claim = claim_output_dir(out_dir)           # released when the outputs are written
    bus = LcmBus(lcm_url)
    loop = ControllerLoop(scenario, bus, stream)
    loop.wait_for_messages(scenario.hardware.wait_for_messages)
    loop.check_start_posture()
    # Everything that takes time is written before engaging: once τ(0) is out, a tick
    # is due every period (the driver's watchdog stops the arm otherwise).
    prepare_output_dir(out_dir)
    writer = OutputWriter(out_dir)
    write_scenario(scenario, writer)
    writer.write("gains.yaml", lambda tmp: tmp.write_text(loop.run.gains.as_yaml()))
    write_diagrams(loop.run.diagram, loop.run.controller, writer)
    loop.warm_up()
    loop.engage()
    print(f"run_controller: engaged on {loop.client.status_channel} at "
          f"{bus.url} (t = {loop.status.stamp:.3f} s on the arm's clock), "
          f"{loop.run.gains.summary()}", file=stream, flush=True)
    reason = ""
    try:
        while not loop.done:
            if stop.received:
                reason = stop.reason
                break
            reason = loop.wait_for_status() or loop.tick()
            if reason:
                break
    except TjhicDrakeError as e:
        reason = str(e)
    except Exception as e:  # noqa: BLE001 -- the run stops, its outputs are kept
        # A signal that lands inside the bus's wait interrupts it (LCM's
        # lcm_handle_timeout() returns -1: OSError); the signal is then the reason.
        reason = stop.reason if stop.received else f"{type(e).__name__}: {e}"
    finally:
        loop.stop()
    with claim:
        return loop.finish(reason, out_dir, writer)
