"""The hardware path (tjhic_drake.hardware): the station and the controller joined only
by LCM messages, in one process over ``memq://`` and in two over UDP multicast in a
network namespace of their own.

* In one process, the main task for 15 s has the metrics of the single-process run
  with one period of actuation delay (the link's), within 0.05 N and 0.5 mm.
* Faults from a relay between them (the station publishes on its own channels, the
  relay forwards to the controller's): 5 % of the statuses dropped (the run goes on, a
  tick per lost status, counted exactly), one malformed status (dropped, counted, one
  line), a 20 ms stall (the controller stops after 3 periods, zero command), a sensor
  that never publishes (refused to engage) or stops (stopped).
* Each safety limit, set to half of what the unlimited run reaches: the run stops where
  that run's log says the limit is first crossed, with the limit's field named, the
  last command zero and every output kept; a start posture within the position margin
  stops it at once.
* A driver that reports a reflex stops the controller; the command is Drake's own
  sender's, stamped with the status it answers; the recordings load in a browser.
* Refusals to engage: a posture far from the start, no driver at all, a delay shorter
  than the link's (exit 2, one line).
* Two processes: the station killed (the controller stops within 3 periods, aborted,
  outputs kept), the controller killed (the station's watchdog stops the arm: zero
  velocity from then on), the controller sent SIGTERM (it stops cleanly, zero command).
"""

import io
import json
import subprocess
import sys
from pathlib import Path

import drake
import numpy as np
import pytest
from tjhic_drake.errors import ConfigurationError
from tjhic_drake.hardware.bus import LcmBus
from tjhic_drake.hardware.controller_client import run_controller
from tjhic_drake.hardware.one_process import run_in_one_process
from tjhic_drake.hardware.two_processes import namespace_unavailable, run_in_namespace
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import execute_run
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.run.signal_log import load_log
from tjhic_drake.run.simulate import StopSignals

ROOT = Path(__file__).resolve().parent.parent
MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"
# The force-regulation experiment's start: the pad 5 cm above the table (contact at
# about 1.6 s with the HICM's reference approaching at F_d / B_d).
START = load_scenario(DIAGRAMS_DIR / "experiment_force_regulation.scenario.yaml",
                      "experiment_force_regulation").initial_position
QUICK = {"initial_position": START, "controller": {"hicm": {"force_travel_limit": 0.1}},
         "logging": {"period": 0.001}, "visualization": {"enabled": False}}
T = 0.001


def merged(a: dict, b: dict) -> dict:
    out = dict(a)
    for key, value in b.items():
        out[key] = merged(out[key], value) if isinstance(value, dict) and isinstance(
            out.get(key), dict) else value
    return out


def scenario(duration: float, extra: "dict | None" = None, base: dict = QUICK,
             name: str = "hardware"):
    return load_scenario(MAIN, name, json.dumps(merged(
        merged(base, {"simulation_duration": duration}), extra or {})))


class Relay:
    """Forwards the station's status and sensor messages (on STATION_STATUS and
    STATION_FT) to the controller's channels (PANDA_STATUS, WRIST_FORCE_TORQUE), with
    faults: ``drop`` (a fraction of the statuses, drawn with a fixed seed, at most two in
    a row: three would be the link down, message_timeout_periods), ``corrupt``
    (the status stamped that time, s, replaced by bytes that do not decode), ``stall``
    ((t0, t1): the statuses stamped in [t0, t1) held back), ``sensor_from`` (the sensor's
    messages from that time on not forwarded; 0: never), ``reflex_from`` (the statuses
    from that time on say robot_mode kReflex). It also keeps the last command the
    controller sent."""

    def __init__(self, bus, drop=0.0, corrupt=None, stall=None, sensor_from=None,
                 reflex_from=None):
        self.bus, self.drop, self.corrupt, self.stall = bus, drop, corrupt, stall
        self.reflex_from = reflex_from
        self.sensor_from = sensor_from
        self.rng = np.random.default_rng(7)
        self.dropped = 0
        self.in_a_row = 0
        self.corrupted = 0
        self.last_command = None
        bus.subscribe("STATION_STATUS", self._status)
        bus.subscribe("STATION_FT", self._sensor)
        bus.subscribe("PANDA_COMMAND", self._command)

    def _status(self, data):
        status = drake.lcmt_panda_status.decode(data)
        t = status.utime * 1e-6
        if self.reflex_from is not None and t >= self.reflex_from:
            status.robot_mode = drake.lcmt_panda_status.kReflex
            data = status.encode()
        if self.stall and self.stall[0] <= t < self.stall[1]:
            return
        if self.corrupt is not None and abs(t - self.corrupt) < 0.5 * T:
            self.corrupted += 1
            self.bus.publish("PANDA_STATUS", b"\x01not a status" + data[:5])
            return
        if t > 0 and self.in_a_row < 2 and self.rng.random() < self.drop:
            self.dropped += 1
            self.in_a_row += 1
            return
        self.in_a_row = 0
        self.bus.publish("PANDA_STATUS", data)

    def _sensor(self, data):
        t = drake.lcmt_force_torque.decode(data).timestamp * 1e-6
        if self.sensor_from is None or t < self.sensor_from:
            self.bus.publish("WRIST_FORCE_TORQUE", data)

    def _command(self, data):
        self.last_command = np.array(drake.lcmt_panda_command.decode(data).joint_torque)


STATION_CHANNELS = {"hardware": {"status_channel": "STATION_STATUS",
                                 "force_torque_channel": "STATION_FT"}}


def relayed_run(duration, tmp_path, extra=None, **faults):
    bus = LcmBus("memq://")
    relay = Relay(bus, **faults)
    stream = io.StringIO()
    run = run_in_one_process(scenario(duration, extra), tmp_path, bus,
                             station_scenario=scenario(duration, merged(
                                 extra or {}, STATION_CHANNELS)), stream=stream)
    return run, relay, stream.getvalue()


def outputs_kept(folder: Path, metrics: dict) -> None:
    """Every file metrics.json lists is there, none failed, and the log is readable."""
    assert metrics["files_not_written"] == {}
    for name in metrics["files"]:
        assert (folder / name).is_file(), name
    log, _ = load_log(folder / "log.npz")
    assert log["t"].size > 0


@pytest.fixture(scope="module")
def nominal(tmp_path_factory):
    """The quick task (contact at about 1.6 s) for 3 s through the relay, no fault."""
    out = tmp_path_factory.mktemp("nominal")
    run, relay, _ = relayed_run(3.0, out)
    assert run.controller["status"] == "completed", run.controller["reason"]
    log, _ = load_log(out / "controller" / "log.npz")
    return run, log


def test_one_process_is_the_single_process_run_with_one_period_of_delay(tmp_path):
    """The main task for 15 s (contact at about 10.6 s): the force metrics from the true
    contact force (the station's) and from the sensor (the controller's), and the
    position metrics (the controller's), against execute_run of the same scenario with
    station.actuation_delay = T in one diagram."""
    main = scenario(15.0, base={"visualization": {"enabled": False}})
    assert main.station.actuation_delay == T
    run = run_in_one_process(main, tmp_path / "lcm", stream=io.StringIO())
    single = execute_run(main, tmp_path / "single", progress=False, stream=io.StringIO())
    assert run.controller["status"] == single["status"] == "completed"
    assert single["force_settle_time_s"] is not None
    for key in ("force_error_steady_max_N", "force_error_steady_rms_N"):
        assert run.station[key] == pytest.approx(single[key], abs=0.05), key
        assert run.controller[key] == pytest.approx(single["sensor_" + key], abs=0.05), key
    for key in ("contact_time_s", "force_settle_time_s"):
        assert run.station[key] == pytest.approx(single[key], abs=2 * T), key
    for key in ("position_error_max_m", "tracking_error_max_m"):
        assert run.controller[key] == pytest.approx(single[key], abs=5e-4), key
    np.testing.assert_allclose(
        load_log(tmp_path / "lcm" / "controller" / "log.npz")[0]["q"][-1],
        load_log(tmp_path / "single" / "log.npz")[0]["q"][-1], atol=1e-6)


def test_dropped_statuses_cost_a_tick_each_and_the_run_goes_on(nominal, tmp_path):
    run, relay, _ = relayed_run(3.0, tmp_path, drop=0.05)
    c = run.controller
    assert c["status"] == "completed", c["reason"]
    assert 100 < relay.dropped < 200                     # 5 % of 3000
    timing = c["hardware_timing"]
    assert timing["statuses_lost"] == relay.dropped
    # one tick per status received, the lost ones taken on the way: the arm's clock
    assert timing["ticks"] + relay.dropped == round(c["sim_time_s"] / T)
    assert c["sim_time_s"] >= 3.0
    base = nominal[0].station
    assert run.station["force_error_steady_max_N"] < 0.05
    assert run.station["force_error_steady_max_N"] == pytest.approx(
        base["force_error_steady_max_N"], abs=0.02)


def test_a_malformed_status_is_dropped_counted_and_reported(tmp_path):
    run, relay, printed = relayed_run(1.0, tmp_path, corrupt=0.5)
    c = run.controller
    assert relay.corrupted == 1
    assert c["status"] == "completed", c["reason"]
    assert c["hardware_timing"]["malformed_messages"] == {"status": 1, "force_torque": 0}
    assert c["hardware_timing"]["statuses_lost"] == 1
    (line,) = [l for l in printed.splitlines() if "dropped a malformed" in l]
    assert "lcmt_panda_status on PANDA_STATUS" in line


def test_a_20_ms_stall_stops_the_controller_after_3_periods_with_a_zero_command(tmp_path):
    run, relay, _ = relayed_run(3.0, tmp_path, stall=(2.0, 2.02))
    c = run.controller
    assert c["status"] == "aborted"
    assert "no lcmt_panda_status on PANDA_STATUS for 3 control periods" in c["reason"]
    assert "hardware.safety.message_timeout_periods" in c["reason"]
    assert c["sim_time_s"] == pytest.approx(2.0 - T, abs=1e-9)   # the last status's tick
    assert c["hardware_timing"]["stop_after_last_status_s"] >= 3 * T
    np.testing.assert_array_equal(relay.last_command, np.zeros(7))
    outputs_kept(tmp_path / "controller", c)


def test_a_sensor_that_never_publishes_is_refused_before_anything_is_commanded(tmp_path):
    with pytest.raises(ConfigurationError) as error:
        relayed_run(1.0, tmp_path, extra={"hardware": {"wait_for_messages": 0.3}},
                    sensor_from=0.0)
    message = str(error.value)
    assert "refused to engage" in message and "hardware.wait_for_messages" in message
    assert "lcmt_force_torque on WRIST_FORCE_TORQUE" in message
    assert "lcmt_panda_status" not in message          # the status did come
    assert not (tmp_path / "controller").exists()


def test_a_sensor_that_stops_stops_the_run(tmp_path):
    run, relay, _ = relayed_run(2.0, tmp_path, sensor_from=1.0)
    c = run.controller
    assert c["status"] == "aborted"
    assert "no lcmt_force_torque on WRIST_FORCE_TORQUE for more than 3" in c["reason"]
    # the last tick computed used a sensor message 3 periods old (0.999 s at 1.002 s);
    # the next status stops the run
    assert c["sim_time_s"] == pytest.approx(1.0 + 2 * T, abs=1e-9)
    np.testing.assert_array_equal(relay.last_command, np.zeros(7))
    outputs_kept(tmp_path / "controller", c)


def test_a_driver_in_reflex_stops_the_controller(tmp_path):
    run, relay, _ = relayed_run(1.0, tmp_path, reflex_from=0.5)
    c = run.controller
    assert c["status"] == "aborted"
    assert "robot_mode kReflex" in c["reason"]
    assert c["sim_time_s"] == pytest.approx(0.5 - T, abs=1e-9)
    np.testing.assert_array_equal(relay.last_command, np.zeros(7))


@pytest.mark.parametrize("driver", ["panda", "iiwa"])
def test_the_command_is_drake_s_sender_s_with_the_status_stamp(driver):
    """command_message and its fast encoder against Drake's own PandaCommandSender
    (kTorque) / IiwaCommandSender (kTorqueOnly), published and decoded: every field
    equal but utime, which is the stamp given."""
    from pydrake.manipulation import (IiwaCommandSender, IiwaControlMode,
                                      PandaCommandSender, PandaControlMode)
    from pydrake.systems.framework import DiagramBuilder, TriggerType
    from pydrake.systems.lcm import LcmPublisherSystem

    from tjhic_drake.hardware.drivers import DRIVER_MESSAGES, CommandEncoder, command_message

    messages = DRIVER_MESSAGES[driver]
    torque = np.random.default_rng(3).normal(size=7) * 10
    bus = LcmBus("memq://")
    builder = DiagramBuilder()
    sender = builder.AddSystem(PandaCommandSender(7, PandaControlMode.kTorque)
                               if driver == "panda"
                               else IiwaCommandSender(7, IiwaControlMode.kTorqueOnly))
    publisher = builder.AddSystem(LcmPublisherSystem.Make(
        "DRAKE", messages.command_type, bus.drake, use_cpp_serializer=True,
        publish_triggers={TriggerType.kForced}))
    builder.Connect(sender.get_output_port(), publisher.get_input_port())
    builder.ExportInput(sender.GetInputPort("torque"), "torque")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.GetInputPort("torque").FixValue(context, torque)
    received = []
    bus.subscribe("DRAKE", received.append)
    publisher.ForcedPublish(publisher.GetMyContextFromRoot(context))
    bus.handle()
    drakes = messages.command_type.decode(received[0])
    stamp = 1_700_000_000_123_456
    ours = messages.command_type.decode(CommandEncoder(messages, 7).encode(torque, stamp))
    assert ours.utime == stamp and drakes.utime == 0
    fields = [f for f in ours.__slots__ if f != "utime"]
    for field in fields:
        assert getattr(ours, field) == getattr(drakes, field), field
    assert CommandEncoder(messages, 7).encode(torque, stamp) == command_message(
        messages, torque, stamp).encode()


def commanded_torque(log: dict, scen) -> np.ndarray:
    """What the driver receives, from the controller's log: its actuation less its
    model's gravity compensation (−τ_g, Drake's sign), by MultibodyPlant."""
    arm = scen.arm_model()
    plant, context = arm.plant, arm.plant.CreateDefaultContext()
    out = np.empty_like(log["tau_applied"])
    for i, q in enumerate(log["q"]):
        plant.SetPositions(context, q)
        out[i] = log["tau_applied"][i] + plant.CalcGravityGeneralizedForces(context)
    return out


# limit → (its scenario field, from the nominal log: the half-way value and the signal
# whose first crossing of it must stop the run)
def _torque(log, scen):
    return np.abs(commanded_torque(log, scen)).max(axis=1)


def _rate(log, scen):
    tau = commanded_torque(log, scen)
    return np.r_[0.0, np.abs(np.diff(tau, axis=0)).max(axis=1) / T]


LIMITS = {
    "torque_limit": (_torque, lambda value: [value] * 7),
    "torque_rate_limit": (_rate, float),
    "velocity_limit": (lambda log, scen: np.abs(log["v"]).max(axis=1),
                       lambda value: [value] * 7),
    "force_limit": (lambda log, scen: np.linalg.norm(log["F_e"][:, :3], axis=1), float),
}


@pytest.mark.parametrize("limit", sorted(LIMITS))
def test_each_safety_limit_stops_the_run_where_it_is_first_crossed(limit, nominal,
                                                                   tmp_path):
    signal_of, field_value = LIMITS[limit]
    _, log = nominal
    signal = signal_of(log, scenario(3.0))
    value = 0.5 * signal.max()
    crossed = float(log["t"][np.argmax(signal > value)])
    run, relay, _ = relayed_run(3.0, tmp_path,
                                extra={"hardware": {"safety": {limit: field_value(value)}}})
    c = run.controller
    assert c["status"] == "aborted"
    assert c["reason"].startswith("safety: ") and f"hardware.safety.{limit}" in c["reason"]
    # the log's sample at t_k holds the command of the tick before: two periods
    assert c["sim_time_s"] == pytest.approx(crossed, abs=2 * T + 1e-9)
    np.testing.assert_array_equal(relay.last_command, np.zeros(7))
    outputs_kept(tmp_path / "controller", c)


def test_a_start_within_the_position_margin_stops_at_the_first_tick(tmp_path):
    plant = scenario(1.0).arm_model().plant
    q = np.asarray(START)
    distance = np.minimum(q - plant.GetPositionLowerLimits(),
                          plant.GetPositionUpperLimits() - q)
    closest = int(np.argmin(distance))
    run, relay, _ = relayed_run(1.0, tmp_path, extra={"hardware": {"safety": {
        "position_margin": float(distance[closest]) + 0.01}}})
    c = run.controller
    assert c["status"] == "aborted"
    assert f"joint {closest + 1} at" in c["reason"]
    assert "hardware.safety.position_margin" in c["reason"]
    assert c["sim_time_s"] == pytest.approx(T)
    np.testing.assert_array_equal(relay.last_command, np.zeros(7))


def test_the_recordings_show_the_arm_and_the_force_in_a_browser(tmp_path):
    """The controller's recording (the measured posture, the sensor's force) and the
    station's (the true ones), drawn after the run from the logs, load in headless
    Chromium with every link, the pad and the force arrow, and span the run."""
    from meshcat_browser import inspect_meshcat_recording

    run = run_in_one_process(scenario(2.5, {"visualization": {"enabled": True}}),
                             tmp_path, stream=io.StringIO())
    assert run.station["contact_time_s"] < 2.0
    robot = "/drake/visualizer/rediestro"
    expected = [f"{robot}/link{i}" for i in range(8)] + [
        "/drake/visualizer/eraser_pad/pad", "/drake/visualizer/table/table_top",
        "/contact_force/shaft"]
    for side in ("controller", "station"):
        report = inspect_meshcat_recording(tmp_path / side / "recording.html", expected,
                                           timeout_s=90)
        assert report["scene_loaded"], (side, report)
        assert report["console_errors"] == [], report["console_errors"]
        missing = [path for path, found in report["found_paths"].items() if not found]
        assert missing == [], (side, missing)
        assert report["animation_duration_s"] == pytest.approx(2.5, abs=2 / 32)
        animated = set(report["animated_paths"])
        assert {f"{robot}/link{i}" for i in range(1, 8)} <= animated, (side, animated)
        assert any(path.startswith("/contact_force") for path in animated), (side, animated)


def test_a_posture_away_from_the_start_is_refused(tmp_path):
    away = list(START)
    away[2] += 0.1
    with pytest.raises(ConfigurationError) as error:
        run_in_one_process(scenario(1.0), tmp_path, LcmBus("memq://"),
                           station_scenario=scenario(1.0, {"initial_position": away}),
                           stream=io.StringIO())
    message = str(error.value)
    assert "refused to engage" in message and "joint 3 is 0.1000 rad away" in message
    assert "hardware.safety.start_tolerance" in message and "Nothing was commanded" in message
    assert not (tmp_path / "controller").exists()


def test_no_driver_is_refused_naming_both_messages(tmp_path):
    with StopSignals() as stop, pytest.raises(ConfigurationError) as error:
        run_controller(scenario(1.0, {"hardware": {"wait_for_messages": 0.2}}),
                       tmp_path / "out", "memq://", stop)
    message = str(error.value)
    assert "no lcmt_panda_status on PANDA_STATUS and no lcmt_force_torque on " \
           "WRIST_FORCE_TORQUE within 0.2 s" in message
    assert list((tmp_path / "out").iterdir()) == []      # checked writable, nothing written


def test_a_delay_shorter_than_the_link_s_is_one_line_and_exit_2(tmp_path):
    result = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "run_controller.py"), "--scenario_name",
         "simulation_surface_cleaning", "--lcm", "memq://", "--out", str(tmp_path / "o")],
        capture_output=True, text=True, timeout=300)
    assert result.returncode == 2, result.stderr
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith("error: station.actuation_delay = 0")
    assert "station.actuation_delay: 0.001" in line
    assert not (tmp_path / "o").exists()


# --- two processes ------------------------------------------------------------------

NAMESPACE = namespace_unavailable()


def two_processes(test):
    """A test of the station and the controller in two processes, over UDP multicast in
    a network namespace of its own: skipped where none can be made; serial (a real-time
    loop on each side, tests/conftest.py)."""
    return pytest.mark.serial(pytest.mark.skipif(bool(NAMESPACE), reason=NAMESPACE)(test))


# 250 Hz: the behaviours tested are the rate's; a 4 ms period keeps them clear of a
# loaded machine's scheduling (the 1 kHz and 500 Hz loop: scripts/benchmark.py).
T_TWO = 0.004
TWO = {"simulation_duration": 8.0, "initial_position": START,
       "controller": {"control_period": T_TWO, "hicm": {"force_travel_limit": 0.1}},
       "station": {"actuation_delay": T_TWO}, "logging": {"period": T_TWO},
       "visualization": {"enabled": False}}
#: the controller's link timeout in the tests that do not test it: 10 periods (40 ms),
#: not the default 3 (12 ms), which a stall of this shared machine's scheduler crossed
#: once in CI before the SIGTERM the test sends (the timeout's own test keeps 3)
LINK_TIMEOUT_PERIODS = 10


def two_process_run(tmp_path, action: str, at: float = 2.0,
                    timeout_periods: int = LINK_TIMEOUT_PERIODS) -> dict:
    text = {**TWO, "hardware": {"safety": {"message_timeout_periods": timeout_periods}}}
    result = run_in_namespace({
        "scenario_file": str(MAIN), "scenario_name": "hardware",
        "scenario_text": json.dumps(text), "out": str(tmp_path), "action": action,
        "at": at, "timeout": 120})
    for side in ("station", "controller"):
        path = Path(result[side]["out"]) / "metrics.json"
        result[side]["metrics"] = json.loads(path.read_text()) if path.exists() else None
    return result


@two_processes
def test_killing_the_station_stops_the_controller_within_3_periods(tmp_path):
    result = two_process_run(tmp_path, "kill_station", timeout_periods=3)
    controller = result["controller"]
    assert controller["returncode"] == 1, controller["stderr"]
    m = controller["metrics"]
    assert m["status"] == "aborted"
    assert "no lcmt_panda_status on PANDA_STATUS for 3 control periods" in m["reason"]
    # 3 periods from the last status, and the scheduler's few ms
    stop = m["hardware_timing"]["stop_after_last_status_s"]
    assert 3 * T_TWO <= stop <= 3 * T_TWO + 0.005, stop
    assert m["sim_time_s"] == pytest.approx(2.0, abs=0.2)
    outputs_kept(Path(controller["out"]), m)


def _after_stop(station_metrics: dict) -> float:
    (event,) = [e for e in station_metrics["driver_events"]
                if "hardware.command_timeout" in e["event"]]
    return event["t_s"]


@two_processes
def test_killing_the_controller_lets_the_station_s_watchdog_stop_the_arm(tmp_path):
    result = two_process_run(tmp_path, "kill_controller")
    station = result["station"]
    assert station["returncode"] == 0, station["stderr"]
    m = station["metrics"]
    assert "the controller stopped commanding" in m["reason"]
    stopped = _after_stop(m)
    assert stopped - m["controller_clock_offset_s"] == pytest.approx(2.0, abs=0.3)
    log, _ = load_log(Path(station["out"]) / "log.npz")
    after = log["t"] > stopped + T_TWO
    assert after.sum() > 10
    assert np.abs(log["v"][after]).max() == 0.0          # on its brakes
    assert np.abs(log["v"][log["t"] < stopped - 0.1]).max() > 1e-4   # it was moving


@two_processes
def test_sigterm_stops_the_controller_cleanly_with_a_zero_command(tmp_path):
    result = two_process_run(tmp_path, "term_controller")
    controller, station = result["controller"], result["station"]
    assert controller["returncode"] == 1, controller["stderr"]
    m = controller["metrics"]
    assert m["status"] == "aborted" and "SIGTERM" in m["reason"]
    outputs_kept(Path(controller["out"]), m)
    # The station applied zero torque (its gravity compensation alone) from the
    # controller's last command until its watchdog put the arm on its brakes.
    sm = station["metrics"]
    stopped = _after_stop(sm)
    log, _ = load_log(Path(station["out"]) / "log.npz")
    scen = scenario(1.0, TWO)
    gravity = -commanded_torque({"tau_applied": np.zeros_like(log["tau_applied"]),
                                 "q": log["q"]}, scen)
    end = m["sim_time_s"] + sm["controller_clock_offset_s"]
    zero = (log["t"] > end + 2 * T_TWO) & (log["t"] < stopped)
    assert zero.sum() >= 3
    np.testing.assert_allclose(log["tau_applied"][zero], gravity[zero], atol=1e-9)
