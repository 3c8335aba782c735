"""The simulated station behind a driver's LCM messages (scripts/serve_station.py), as
Drake's hardware_sim does it: the same station diagram as a simulation run, and around
it what the real arm's driver does.

One period k of the serving loop (:class:`StationServer`.step), T the control period:

1. advance the station to t_k = k T (its plant steps with the command latched in the
   period before);
2. publish the wrist sensor (``lcmt_force_torque``, tjhic_drake.hardware.force_torque)
   and then the driver's status (position, velocity, the torque last commanded; Drake's status
   sender), both from the state at t_k, stamped t_k;
3. take the commands that have come and latch the newest into Drake's command receiver
   (it listens on a bus of its own, memq://, that the loop forwards the newest to;
   tjhic_drake.hardware.bus):
   the plant applies it over [t_k, t_{k+1}), in the next advance. The command that
   answers the status of t_k comes after it, so it is latched at t_{k+1} and applied
   over [t_{k+1}, t_{k+2}): the link delays every command by one period, as a real
   driver does (libfranka applies a command at the control tick after the state it
   answers). The station adds ``station.actuation_delay − T`` on top (a driver's
   further delay, in whole plant steps; tjhic_drake.hardware.check_hardware_scenario),
   so the delay the controller's gain rule assumes is the delay the arm has;
4. the driver's watchdog (:class:`DriverWatchdog`): the arm is on its brakes (every
   joint locked: zero velocity) until the first command comes, and again, for good,
   once no command has come for ``hardware.command_timeout`` of wall time; each is
   logged (``driver_events`` in metrics.json, with the station's times).

Plus, when the driver compensates gravity (the Franka and the iiwa do:
hardware.driver_compensates_gravity), the true arm's gravity torque is added to the
command.

:func:`serve_station` runs the loop in real time (each period starts at its own wall
time) until a stop signal, or until the controller's session is over (the watchdog
stopped the arm). Its outputs are a simulation run's: log.npz, metrics.json (from the
true contact force, F_d on the controller's clock: ``controller_clock_offset_s``),
scenario.yaml, recording.html of the true scene (tjhic_drake.hardware.replay).

The served station's diagram::

    (command, latched) ──▶ command receiver ──▶ (+ g(q)) ──▶ station ──▶ status sender
                                                                         (and the wrench)
                                                 log signals: q, v, f_contact, F_e, tau_applied
"""

import dataclasses as dc
import gc
import sys
import time
import typing
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import Diagram, DiagramBuilder, TriggerType
from pydrake.systems.lcm import LcmPublisherSystem, LcmSubscriberSystem
from pydrake.systems.primitives import Adder

from tjhic_drake.hardware.drivers import DriverMessages, driver_messages
from tjhic_drake.hardware.force_torque import wrench_message
from tjhic_drake.models import find_body
from tjhic_drake.run.checks import check_surface_carries_the_task
from tjhic_drake.run.contact_monitor import PadContactForce
from tjhic_drake.station import WRENCH_PORT, make_station

if typing.TYPE_CHECKING:
    from tjhic_drake.run.scenario import Scenario


@dc.dataclass
class ServedStation:
    """The served station's diagram and what the serving loop needs of it."""

    diagram: Diagram
    station: Diagram
    plant: object
    messages: DriverMessages
    command_subscriber: LcmSubscriberSystem
    command_lcm: object        # the command subscriber's own memq:// DrakeLcm
    status_publisher: LcmPublisherSystem
    force_torque_channel: str
    bus: object
    loggers: object

    def publish(self, root_context) -> None:
        """Publishes the sensor's message and then the status of ``root_context``."""
        wrench = self.station.GetOutputPort(WRENCH_PORT).Eval(
            self.station.GetMyContextFromRoot(root_context))
        self.bus.publish(self.force_torque_channel,
                         wrench_message(wrench, root_context.get_time()).encode())
        self.status_publisher.ForcedPublish(
            self.status_publisher.GetMyContextFromRoot(root_context))

    def latch_command(self, root_context, command: "bytes | None") -> None:
        """The command subscriber takes ``command`` (the newest received; None: none
        since the last period, the last one stays): the station applies it from its
        next plant step (LcmSubscriberSystem's forced update)."""
        if command is None:
            return
        self.command_lcm.Publish(self.messages.command_channel, command)
        self.command_lcm.HandleSubscriptions(0)
        self.command_subscriber.ExecuteForcedEvents(
            self.command_subscriber.GetMyMutableContextFromRoot(root_context),
            publish=False)


def make_served_station(scenario: "Scenario", bus) -> ServedStation:
    """The served station's diagram (module docstring) for ``scenario`` on ``bus`` (an
    LcmBus the serving loop pumps), with its signal loggers."""
    from pydrake.lcm import DrakeLcm

    from tjhic_drake.run.signal_log import add_signal_loggers

    command_lcm = DrakeLcm("memq://")

    hardware = scenario.hardware
    messages = driver_messages(hardware)
    T = scenario.controller.control_period
    extra = round(scenario.station.actuation_delay - T, 12)
    check_surface_carries_the_task(scenario)
    served = dc.replace(scenario.station_scenario(), station=dc.replace(
        scenario.station, actuation_delay=max(0.0, extra)))
    builder = DiagramBuilder()
    station = builder.AddSystem(make_station(served))
    plant = station.GetSubsystemByName("plant")
    robot = scenario.station.robot_model
    n = plant.num_velocities()
    position = station.GetOutputPort(f"{robot}.position_measured")
    velocity = station.GetOutputPort(f"{robot}.velocity_estimated")

    command_sub = builder.AddNamedSystem("command_subscriber", LcmSubscriberSystem.Make(
        messages.command_channel, messages.command_type, command_lcm,
        use_cpp_serializer=True))
    receiver = builder.AddNamedSystem("command_receiver", messages.make_command_receiver(n))
    builder.Connect(command_sub.get_output_port(), receiver.get_input_port(0))
    builder.Connect(position, receiver.GetInputPort("position_measured"))
    torque = receiver.GetOutputPort("torque")
    if hardware.driver_compensates_gravity:
        gravity = builder.AddNamedSystem("driver_gravity_compensation", InverseDynamics(
            plant, InverseDynamics.InverseDynamicsMode.kGravityCompensation))
        builder.Connect(station.GetOutputPort(f"{robot}.state_estimated"),
                        gravity.get_input_port_estimated_state())
        total = builder.AddNamedSystem("driver_torque", Adder(2, n))
        builder.Connect(torque, total.get_input_port(0))
        builder.Connect(gravity.get_output_port_generalized_force(), total.get_input_port(1))
        applied = total.get_output_port()
    else:
        applied = torque
    builder.Connect(applied, station.GetInputPort(f"{robot}.actuation"))

    sender = builder.AddNamedSystem("status_sender", messages.make_status_sender(n))
    builder.Connect(position, sender.GetInputPort("position_measured"))
    builder.Connect(velocity, sender.GetInputPort(messages.velocity_port))
    builder.Connect(torque, sender.GetInputPort("torque_commanded"))
    if messages.position_commanded_port:
        builder.Connect(position, sender.GetInputPort(messages.position_commanded_port))
    status_pub = builder.AddNamedSystem("status_publisher", LcmPublisherSystem.Make(
        messages.status_channel, messages.status_type, bus.drake, use_cpp_serializer=True,
        publish_triggers={TriggerType.kForced}))
    builder.Connect(sender.get_output_port(), status_pub.get_input_port())

    contact = builder.AddNamedSystem("contact_force", PadContactForce(
        plant, find_body(plant, scenario.station.pad_body, "station.pad_body")))
    builder.Connect(station.GetOutputPort("contact_results"),
                    contact.GetInputPort("contact_results"))
    loggers = add_signal_loggers(builder, {
        "q": position, "v": velocity, "f_contact": contact.GetOutputPort("f_contact"),
        "F_e": station.GetOutputPort(WRENCH_PORT), "tau_applied": applied},
        scenario.logging.period)
    diagram = builder.Build()
    diagram.set_name("served station")
    return ServedStation(diagram, station, plant, messages, command_sub, command_lcm,
                         status_pub, hardware.force_torque_channel, bus, loggers)


class DriverWatchdog:
    """The driver's watchdog over the command channel (module docstring): ``check``,
    called once a period, locks every joint of the arm until the first command,
    releases them when it comes, and locks them for good once none has come for
    ``timeout`` s of wall time; ``events`` lists what it did, with the station's time.
    (The locks are the plant Context's joint locks.)

    A command is stamped with the stamp of the status it answers
    (tjhic_drake.hardware.drivers.command_message): the first one's is where the
    controller's clock starts (``clock_offset``: station time − controller time), and a
    period that takes no command answering the status of the period before counts as
    a late command (``late``)."""

    def __init__(self, served: ServedStation, bus, timeout: float, period: float):
        self._plant = served.plant
        self._timeout = timeout
        self._period = period
        self._type = served.messages.command_type
        plant = served.plant
        self._joints = [plant.get_joint(plant.get_joint_actuator(i).joint().index())
                        for i in plant.GetJointActuatorIndices()]
        self.commands = 0
        self.malformed = 0
        self.late = 0
        self.last_command = None               # wall time (monotonic)
        self._newest_stamp = None              # the newest command's stamp, s
        self.clock_offset = None               # station time − controller time, s
        self.events: typing.List[dict] = []
        self.held = False
        self.stopped = False
        self.newest = None                     # the newest command's bytes, not yet taken
        bus.subscribe(served.messages.command_channel, self._on_command)

    def _on_command(self, data: bytes) -> None:
        try:
            stamp = self._type.decode(data).utime * 1e-6
        except Exception:  # noqa: BLE001 -- a corrupt packet: counted, not applied
            self.malformed += 1
            return
        self.commands += 1
        self.last_command = time.monotonic()
        self._newest_stamp = stamp
        self.newest = data
        if self.clock_offset is None:
            self.clock_offset = stamp

    def _lock(self, root_context, held: bool) -> None:
        plant_context = self._plant.GetMyMutableContextFromRoot(root_context)
        for joint in self._joints:
            (joint.Lock if held else joint.Unlock)(plant_context)
        self.held = held

    def start(self, root_context) -> None:
        """On the brakes until the first command."""
        self._lock(root_context, True)
        self.events.append({"t_s": root_context.get_time(),
                            "event": "brakes held until the first command"})

    def check(self, root_context) -> None:
        """Once a period, after the commands that came have been taken."""
        t = root_context.get_time()
        if self.commands and not self.stopped and not self.held:
            self.late += int(self._newest_stamp < t - 1.5 * self._period)
        if self.stopped:
            return
        if self.held and self.commands:
            self._lock(root_context, False)
            self.events.append({"t_s": t, "event": "first command: brakes released"})
        elif (not self.held and self.last_command is not None
              and time.monotonic() - self.last_command > self._timeout):
            self._lock(root_context, True)
            self.stopped = True
            self.events.append({"t_s": t, "event": (
                f"no command for {self._timeout:g} s (hardware.command_timeout): the arm "
                "is stopped, brakes held")})


class StationServer:
    """The serving loop of the module docstring, one period per :meth:`step`; wall-clock
    pacing is the caller's (serve_station: real time; a test: as fast as it runs)."""

    def __init__(self, scenario: "Scenario", bus):
        from tjhic_drake.run.execute import task_frame

        self.scenario = scenario
        self.bus = bus
        self.period = scenario.controller.control_period
        self.served = make_served_station(scenario, bus)
        self.R_WC = task_frame(scenario, scenario.arm_model())
        self.watchdog = DriverWatchdog(self.served, bus, scenario.hardware.command_timeout,
                                       self.period)
        self.simulator = Simulator(self.served.diagram)
        self.context = self.simulator.get_mutable_context()
        self.k = 0
        self.overruns = 0          # periods that took longer than one (serve_station)
        self.overrun_times: typing.List[float] = []   # the first 100, station time

    def start(self) -> None:
        """t = 0: the arm on its brakes, the first status and sensor message out."""
        self.simulator.Initialize()
        self.watchdog.start(self.context)
        self.served.publish(self.context)

    def step(self) -> None:
        """Period k → k + 1 (module docstring, 1-4)."""
        self.k += 1
        self.simulator.AdvanceTo(self.k * self.period)
        self.served.publish(self.context)
        self.bus.handle()
        self.served.latch_command(self.context, self.watchdog.newest)
        self.watchdog.newest = None
        self.watchdog.check(self.context)

    def finish(self, status: str, reason: str, wall_time: float,
               out_dir: "Path | None", stream=None) -> dict:
        """The station's metrics, and, with ``out_dir``, its outputs written there."""
        from tjhic_drake.hardware.replay import write_replay
        from tjhic_drake.run.metrics import force_metrics, metrics_json, surface_normal
        from tjhic_drake.run.output_folder import OutputWriter, prepare_output_dir
        from tjhic_drake.run.outputs import write_scenario
        from tjhic_drake.run.signal_log import save_log

        scenario = self.scenario
        log = self.served.loggers.extract(self.context)
        t = log["t"]
        offset = self.watchdog.clock_offset
        metrics = {"status": status, "reason": reason, "sim_time_s": self.context.get_time(),
                   "wall_time_s": wall_time,
                   "realtime_factor": self.context.get_time() / wall_time
                   if wall_time > 0 else 0.0,
                   "desired_force_N": scenario.desired_force, "force_source": "contact",
                   "commands_received": self.watchdog.commands,
                   "commands_malformed": self.watchdog.malformed,
                   "commands_late": self.watchdog.late,
                   "period_overruns": self.overruns,
                   "period_overrun_times_s": self.overrun_times,
                   "process_cpu_time_s": time.process_time(),
                   "controller_clock_offset_s": offset,
                   "driver_events": self.watchdog.events}
        if t.size and offset is not None:
            # F_d on the controller's clock: station time − offset.
            n = surface_normal(scenario, self.R_WC)
            times, values = scenario.task.force_profile(scenario.desired_force)
            engaged = t >= offset
            tc = t[engaged] - offset
            metrics.update(force_metrics(
                tc, log["f_contact"][engaged] @ n, log["F_e"][engaged, :3] @ n,
                np.interp(tc, times, values), None))
        if out_dir is None:
            return metrics
        out_dir = Path(out_dir)
        prepare_output_dir(out_dir)
        writer = OutputWriter(out_dir)
        write_scenario(scenario, writer)
        writer.write("log.npz", lambda tmp: save_log(log, tmp))
        if scenario.visualization.enabled and t.size:
            writer.write("recording.html", lambda tmp: write_replay(
                scenario, t, log["q"], log["f_contact"], tmp))
        metrics["files"] = writer.written + ["metrics.json"]
        metrics["files_not_written"] = dict(writer.failed)
        writer.write("metrics.json", lambda tmp: tmp.write_text(metrics_json(metrics)))
        stream = stream or sys.stdout
        for event in self.watchdog.events:
            print(f"  t = {event['t_s']:.3f} s: {event['event']}", file=stream)
        print(f"serve_station: {status}" + (f" ({reason})" if reason else "")
              + f"; wrote {out_dir}/", file=stream, flush=True)
        writer.report()
        return metrics


#: periods between two collections of Python's young objects (serve_station)
GC_EVERY = 100

#: s: how long the station keeps serving after its watchdog stopped the arm (the
#: controller's last messages are logged), before it writes its outputs.
LINGER = 0.5


def serve_station(scenario: "Scenario", out_dir, lcm_url: str, stop, stream=None) -> dict:
    """Serves ``scenario``'s station on ``lcm_url`` in real time until a stop signal
    (``stop``, an active StopSignals) or LINGER s after its watchdog stopped the arm,
    then writes its outputs to ``out_dir`` (module docstring) and returns its metrics."""
    from tjhic_drake.hardware import check_hardware_scenario
    from tjhic_drake.hardware.bus import LcmBus
    from tjhic_drake.run.output_folder import claim_output_dir

    stream = stream or sys.stdout
    check_hardware_scenario(scenario)
    claim = claim_output_dir(Path(out_dir))     # held to the process's end
    bus = LcmBus(lcm_url)
    server = StationServer(scenario, bus)
    messages = server.served.messages
    T = server.period
    server.start()
    # Python's collector runs when the loop has time (after a period, every GC_EVERY
    # periods), not when an allocation count says, and what exists now is never
    # scanned again: a full collection of this process takes tens of milliseconds.
    gc.collect()
    gc.freeze()
    gc.disable()
    print(f"serve_station: {scenario.hardware.force_torque_channel}, "
          f"{messages.status_channel} out, {messages.command_channel} in, on "
          f"{bus.url}, every {T * 1e3:g} ms in real time; the arm is on its "
          "brakes until the first command", file=stream, flush=True)
    status, reason = "completed", ""
    wall = time.perf_counter()
    next_period = wall + T
    stopped_at = None
    try:
        while True:
            if stop.received:
                status, reason = "aborted", stop.reason
                break
            if server.watchdog.stopped:
                stopped_at = stopped_at or time.perf_counter()
                if time.perf_counter() - stopped_at > LINGER:
                    reason = "the controller stopped commanding; the arm is on its brakes"
                    break
            _wait_until(next_period)
            server.step()
            # A period that overran is not made up by a burst of statuses (the link
            # would then carry them faster than the arm's rate): the next starts one
            # period after this one ended, and the overrun is counted.
            if server.k % GC_EVERY == 0:
                gc.collect(1)
            now = time.perf_counter()
            if now > next_period + T:
                server.overruns += 1
                if len(server.overrun_times) < 100:
                    server.overrun_times.append(server.context.get_time())
                next_period = now
            next_period += T
    except Exception as e:  # noqa: BLE001 -- the station stops, its outputs are kept
        status, reason = "aborted", f"{type(e).__name__}: {e}"
    wall = time.perf_counter() - wall
    gc.enable()
    with claim:
        return server.finish(status, reason, wall, out_dir, stream)


def _wait_until(deadline: float) -> None:
    """Sleeps to within 0.2 ms of ``deadline`` (perf_counter), then spins to it."""
    left = deadline - time.perf_counter()
    if left > 2e-4:
        time.sleep(left - 2e-4)
    while time.perf_counter() < deadline:
        pass
