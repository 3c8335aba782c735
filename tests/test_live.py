"""Live runs (tjhic_drake.run.live): the F_d slider against the ramp it must make, a
live session repeated sample for sample by the scenario.yaml it writes, and a busy
Meshcat port as one line."""

import io
import os
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from tjhic_drake.controller.ctgm import ForceProfile, SelectionSegment, TaskConfig
from tjhic_drake.run.execute import execute_run
from tjhic_drake.run.live.force_control import FORCE_SLIDER, LiveForceControl
from tjhic_drake.run.live.live_config import LiveConfig
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.run.signal_log import load_log
from tjhic_drake.run.visualization import acquire_meshcat, release_meshcat

ROOT = Path(__file__).resolve().parents[1]
T = 0.001
#: the benchmark's contact start: the pad 0.1 mm above the table, F_d ramped over 1 s
CONTACT = ROOT / "diagrams" / "experiment_force_regulation.scenario.yaml"
CONTACT_START = ("{surface: {height_offset: 0.0499}, desired_force: -20.0, "
                 "task: {force_ramp_time: 1.0}, simulation_duration: 3.0}")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def meshcat():
    meshcat = acquire_meshcat()
    yield meshcat
    release_meshcat(meshcat)


def poll_once(dut, at: float):
    """The control's state after its poll at ``at`` (a Simulator from t = at)."""
    context = dut.CreateDefaultContext()
    context.SetTime(at)
    simulator = Simulator(dut, context)
    simulator.Initialize()
    simulator.AdvanceTo(at + 1e-4)            # the poll event at ``at`` runs
    return simulator.get_context()


def test_the_slider_ramps_F_d_from_two_ticks_ahead_at_the_set_rate(meshcat):
    """At the poll at t = 0.5 s with the slider moved from −20 to −30 N: F_d holds
    −20 N up to t + 2T (the samples the CTGM has written stay), then ramps at
    live.force_rate (20 N/s) to −30 N. The F_d it gives, sampled at every tick through
    the CTGM's own ForceProfile, against numpy's linear interpolation of those knots."""
    config = LiveConfig()
    dut = LiveForceControl(meshcat, TaskConfig(), -20.0, config, T)
    meshcat.SetSliderValue(FORCE_SLIDER, -30.0)
    context = poll_once(dut, 0.5)
    changes = dut.changes(context)
    assert changes == ((0.5 + 2 * T, -20.0), (0.5 + 2 * T + 10.0 / 20.0, -30.0))
    assert dut.user_changes(context) == ((0.5, -30.0),)
    profile = ForceProfile(TaskConfig(), -20.0, changes)
    t = np.arange(0, 1500) * T
    expected = np.interp(t, [0.0, *[c[0] for c in changes]],
                         [-20.0, *[c[1] for c in changes]])
    np.testing.assert_allclose([profile.value(ti) for ti in t], expected, atol=1e-12)
    # A change during that ramp starts from where the ramp is (−25 N at 0.752 s).
    again, made = dut.changed(changes, -30.0, 0.75, -10.0)
    assert made == (0.75, -10.0)
    f_a = -20.0 - 20.0 * (0.75 + 2 * T - (0.5 + 2 * T))
    assert again[:-2] == changes[:1]
    assert again[-2][0] == 0.75 + 2 * T and again[-2][1] == pytest.approx(f_a, abs=1e-12)
    assert again[-1] == (0.75 + 2 * T + abs(-10.0 - again[-2][1]) / 20.0, -10.0)


def test_a_slider_dragged_through_its_ramps_is_replayed_bit_for_bit(meshcat):
    """A drag: the slider read at 40 polls 20 ms apart, back and forth (−12 to −28 N),
    so that nearly every change cuts the ramp before it short. F_d as the live CTGM evaluates
    it (at each tick t_k, the sample for t_k + T from the changes before t_k's poll)
    against F_d of the replay's task (the final changes, with live.force_rate as
    task.force_changes_rate, as a live run writes them): equal sample for sample (a
    hold linear through the knots differed by an ulp); and both within 1e-12 N of the
    line through the final knots (numpy's interpolation)."""
    config = LiveConfig()
    task = TaskConfig(force_changes_rate=config.force_rate)
    dut = LiveForceControl(meshcat, task, -20.0, config, T)
    rng = np.random.default_rng(7)
    polls = {round(0.3 + 0.02 * i, 9): float(np.clip(
        -20.0 - 8.0 * np.sin(i / 5) + rng.uniform(-0.5, 0.5), *config.force_limits))
        for i in range(40)}
    changes, last, live = (), -20.0, []
    ticks = np.arange(0, 2500) * T
    for t in ticks:
        live.append(ForceProfile(task, -20.0, changes).value(t + T))
        value = polls.get(round(t, 9))
        if value is not None and value != last:
            changes, _ = dut.changed(changes, last, t, value)
            last = value
    replayed = TaskConfig(force_changes=[list(c) for c in changes],
                          force_changes_rate=config.force_rate)
    replayed.validate("task", -20.0)
    replay = [ForceProfile(replayed, -20.0).value(t + T) for t in ticks]
    cut = sum(1 for a, b in zip(changes, changes[1:]) if b[1] != a[1])
    assert len(changes) > 30 and cut > 30
    np.testing.assert_array_equal(replay, live)
    knots = np.array(changes)
    expected = np.interp(ticks + T, [0.0, *knots[:, 0]], [-20.0, *knots[:, 1]])
    np.testing.assert_allclose(live, expected, rtol=0, atol=1e-12)


def test_a_change_on_the_tick_a_ramp_ends_starts_from_its_end_value(meshcat):
    """Two polls one ramp's length apart (−20 → −30 N at 20 N/s: 0.5 s), at ticks
    where the first ramp's end and the second change's start, each a sum of floats,
    miss each other by an ulp (found by search): the second ramp starts from −30 N
    exactly, the first's end knot gives way to it, and F_d of the replay's task equals
    the live one at every tick."""
    config = LiveConfig()
    task = TaskConfig(force_changes_rate=config.force_rate)
    dut = LiveForceControl(meshcat, task, -20.0, config, T)
    k = next(k for k in range(100, 3000)
             if (k * T + 2 * T) + 0.5 != (k + 500) * T + 2 * T)
    first, _ = dut.changed((), -20.0, k * T, -30.0)
    second, _ = dut.changed(first, -30.0, (k + 500) * T, -10.0)
    assert second[-2] == ((k + 500) * T + 2 * T, -30.0) and len(second) == 3
    replayed = TaskConfig(force_changes=[list(c) for c in second],
                          force_changes_rate=config.force_rate)
    replayed.validate("task", -20.0)
    ticks = np.arange(0, k + 1600) * T
    live = [ForceProfile(task, -20.0, first if t + T < second[-2][0] else second).value(
        t + T) for t in ticks]
    np.testing.assert_array_equal([ForceProfile(replayed, -20.0).value(t + T)
                                   for t in ticks], live)


def test_a_force_change_rate_the_knots_do_not_follow_is_refused():
    """force_changes_rate with knots 10 N/s apart while the rate says 20: one
    ConfigurationError naming task.force_changes_rate."""
    from tjhic_drake.errors import ConfigurationError

    with pytest.raises(ConfigurationError) as raised:
        TaskConfig(force_changes=[[1.0, -20.0], [2.0, -30.0]],
                   force_changes_rate=20.0).validate("task", -20.0)
    assert raised.value.field == "task.force_changes_rate"
    TaskConfig(force_changes=[[1.0, -20.0], [1.5, -30.0], [3.0, -30.0]],
               force_changes_rate=20.0).validate("task", -20.0)


def test_the_slider_cannot_leave_the_scenario_s_limits(meshcat):
    """Meshcat's slider holds live.force_limits: a value below the range is truncated to
    its end, and F_d ramps to that end, not to the value asked for."""
    config = LiveConfig(force_limits=[-35.0, -5.0])
    dut = LiveForceControl(meshcat, TaskConfig(), -20.0, config, T)
    meshcat.SetSliderValue(FORCE_SLIDER, -100.0)
    assert meshcat.GetSliderValue(FORCE_SLIDER) == -35.0
    meshcat.SetSliderValue(FORCE_SLIDER, 3.0)
    assert meshcat.GetSliderValue(FORCE_SLIDER) == -5.0
    context = poll_once(dut, 0.2)
    assert dut.changes(context)[-1][1] == -5.0


def test_the_target_sliders_move_the_target_from_three_ticks_ahead_at_the_set_speed(
        meshcat):
    """The target sliders read at t = 0.4 s as (12 mm, −5 mm, 6°) from (0, 0, 0): one
    change from t + 3T, taking the longer of |Δ(x, y)| / target_speed (13 mm at
    20 mm/s: 0.65 s) and |Δyaw| / yaw_rate (6° at 15°/s: 0.4 s)."""
    from tjhic_drake.run.live.target_control import TARGET_X, TARGET_Y, TARGET_YAW
    from tjhic_drake.run.live.target_control import LiveTargetControl

    dut = LiveTargetControl(meshcat, LiveConfig(), T)
    for name, value in ((TARGET_X, 12.0), (TARGET_Y, -5.0), (TARGET_YAW, 6.0)):
        meshcat.SetSliderValue(name, value)
    context = poll_once(dut, 0.4)
    ((t_s, t_end, dx, dy, dyaw),) = dut.changes(context)
    assert t_s == 0.4 + 3 * T
    assert t_end - t_s == pytest.approx(np.hypot(0.012, 0.005) / 0.02, abs=1e-12)
    assert (dx, dy, dyaw) == pytest.approx((0.012, -0.005, 6.0), abs=1e-15)
    meshcat.SetSliderValue(TARGET_X, 500.0)                 # beyond target_range
    assert meshcat.GetSliderValue(TARGET_X) == 100.0


def test_the_toggle_switches_the_normal_at_each_odd_number_of_clicks(meshcat):
    """LiveSelectionToggle's rule (its clicks come from a browser: the Chromium test
    clicks it): from force (the task's S_z = 0), one new click switches to position at
    t + 3T, two new clicks in one poll leave it as it was, and the next click switches
    back to force."""
    from tjhic_drake.run.live.selection_toggle import LiveSelectionToggle

    dut = LiveSelectionToggle(meshcat, TaskConfig(
        selection=[SelectionSegment(0.0, [1, 1, 0, 1, 1, 1])]), LiveConfig(), T)
    changes, made = dut.changed((), 0, 1.0, 1)
    assert changes == ((1.0 + 3 * T, 1.0),) and made == changes[0]
    assert dut.changed(changes, 1, 2.0, 3) == (changes, None)
    again, made = dut.changed(changes, 3, 2.5, 4)
    assert again == changes + ((2.5 + 3 * T, 0.0),)


class _Printed(io.StringIO):
    """A stream that says when a line with ``word`` has been printed."""

    def __init__(self, word: str):
        super().__init__()
        self.word, self.seen = word, threading.Event()

    def write(self, text):
        if self.word in text:
            self.seen.set()
        return super().write(text)


def test_a_live_session_steered_from_chromium_is_repeated_by_its_scenario(tmp_path):
    """The contact start at real time, in headless Chromium through the page: F_d typed
    into the slider's box three times (real key events; −30, −15 and −25 N), then Stop.

    * Each change shows in the page's F_d readout, which the server sets from the
      controller's F_d, within 0.5 s of the key press.
    * The target's x slider typed to 15 mm moves X_d 15 mm along C's x; the pad goes
      more than half the way, and stays within the sliding task's 20 mm of it.
    * The measured contact force reaches the last F_d (within 5 %) within the main
      task's settling bound (2 s) after its ramp.
    * The normal's toggle, clicked twice: position control (S_z 1: the pad lifts and
      the force falls), then force control again (the force back at F_d).
    * Pause holds the simulation (1.5 s of wall time, not simulated); Stop ends the
      run as a finished one: completed, "stopped by the user", every output written;
      metrics.json lists the three values read, with their times.
    * Its scenario.yaml (task.force_changes, its duration up to the stop), run again
      not live, gives the same log: every signal, sample for sample."""
    from meshcat_browser import (
        click_button,
        open_live_page,
        slider_value,
        start_chromium,
        type_slider,
    )

    from tjhic_drake.run.live.readout import DESIRED
    from tjhic_drake.run.live.session import PAUSE, STOP
    from tjhic_drake.run.live.selection_toggle import TOGGLE
    from tjhic_drake.run.live.target_control import TARGET_X

    def shot(browser):
        """The page while paused, drawn (docs/live.md's picture with
        TJHIC_WRITE_DOCS=1)."""
        browser.execute_script(
            "if (window.viewer) { delete window.viewer.render; window.viewer.set_dirty(); }")
        time.sleep(1.0)
        path = (ROOT / "docs" / "live" / "live_page.png"
                if os.environ.get("TJHIC_WRITE_DOCS") else tmp_path / "live_page.png")
        path.parent.mkdir(parents=True, exist_ok=True)
        browser.save_screenshot(str(path))
        pictures.append(path)
        browser.execute_script("if (window.viewer) window.viewer.render = function () {};")

    port = free_port()
    scenario = load_scenario(CONTACT, None, CONTACT_START[:-1].replace(
        "simulation_duration: 3.0", "simulation_duration: 30.0")
        + f", visualization: {{port: {port}}}}}")
    stream = _Printed("live: open")
    seen, problems, pictures = {}, [], []

    def user():
        try:
            assert stream.seen.wait(120), "the live run never started"
            with start_chromium() as browser:
                open_live_page(browser, f"http://localhost:{port}",
                               (FORCE_SLIDER, DESIRED, STOP))
                start = time.monotonic()
                for at, value in ((2.5, -30.0), (3.5, -15.0), (4.5, -25.0)):
                    if at == 4.5:                  # the target 15 mm along C's x first
                        time.sleep(max(0.0, start + 4.0 - time.monotonic()))
                        type_slider(browser, TARGET_X, 15.0)
                    time.sleep(max(0.0, start + at - time.monotonic()))
                    type_slider(browser, FORCE_SLIDER, value)
                    pressed = time.monotonic()             # (its Enter key: sent)
                    while slider_value(browser, DESIRED) == seen.get("shown", -20.0) \
                            and time.monotonic() - pressed < 5.0:
                        time.sleep(0.02)
                    seen[value] = time.monotonic() - pressed
                    seen["shown"] = slider_value(browser, DESIRED)
                time.sleep(max(0.0, start + 5.5 - time.monotonic()))
                click_button(browser, PAUSE)           # 1.5 s of wall time paused
                time.sleep(1.5)
                shot(browser)
                click_button(browser, PAUSE)
                for at in (11.0, 14.0):                  # position, then force again
                    time.sleep(max(0.0, start + at - time.monotonic()))
                    click_button(browser, TOGGLE)
                time.sleep(max(0.0, start + 17.5 - time.monotonic()))
                click_button(browser, STOP)
        except Exception as e:  # noqa: BLE001 -- reported by the test below
            import traceback
            problems.append(f"{type(e).__name__}: {e}\n{traceback.format_exc()}")

    hand = threading.Thread(target=user)
    hand.start()
    live = execute_run(scenario, tmp_path / "live", progress=False, stream=stream,
                       live=True)
    hand.join()
    assert not problems, problems
    assert live["status"] == "completed" and live["reason"] == "stopped by the user"
    assert live["sim_time_s"] < 30.0
    assert not live["files_not_written"]
    # paused for 1.5 s of wall time: the simulation waited
    assert live["wall_time_s"] - live["sim_time_s"] >= 1.3, live["wall_time_s"]
    (picture,) = pictures
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and picture.stat().st_size > 20e3
    assert {"log.npz", "recording.html", "scenario.yaml", "metrics.json"} <= set(
        live["files"])
    for value in (-30.0, -15.0, -25.0):
        assert seen[value] < 0.5, seen
    assert [value for _, value in live["live_changes"]["F_d"]] == [-30.0, -15.0, -25.0]
    ((t_target, *offset),) = live["live_changes"]["target"]
    assert offset == [0.015, 0.0, 0.0]

    log = load_log(tmp_path / "live" / "log.npz")[0]
    n = np.array([0.0, 0.0, 1.0])
    t_last = live["live_changes"]["F_d"][-1][0]
    ramp = abs(-25.0 - -15.0) / LiveConfig().force_rate
    (t_position, position), (t_force, force_mode) = live["live_changes"]["normal"]
    assert (position, force_mode) == (1.0, 0.0)
    settled = (log["t"] >= t_last + ramp) & (log["t"] <= t_last + ramp + 2.0)
    force = log["f_contact"][:, :3] @ n
    assert np.any(np.abs(force[settled] - -25.0) <= 0.05 * 25.0)
    held = (log["t"] > t_last + ramp + 2.0) & (log["t"] < t_position)
    assert held.any() and np.all(np.abs(force[held] - -25.0) <= 0.05 * 25.0), (t_last, t_position, live["live_changes"])
    # The toggle: S_z 1 from the first switch to the second, 0 around them; in
    # position control the pad goes back to X_d's height, just above the table, and the
    # force falls below a quarter of F_d within 3 s; in force control again it is back
    # within 5 % of F_d within the settling bound plus the approach (3 s).
    S_z = log["S"][:, 2]
    assert np.all(S_z[(log["t"] >= t_position) & (log["t"] < t_force)] == 1.0)
    assert np.all(S_z[(log["t"] < t_position) | (log["t"] >= t_force)] == 0.0)
    # ... with no jump of the reference at either switch (the HICM's deviation carries
    # over): between two 10 ms samples there X_r,z moves no faster than the force
    # row's approach, |F_d| / B_d (eq. 2: 56 mm/s), with half of it to spare
    approach = 25.0 / scenario.controller.hicm.B_force[2]
    around = [np.abs(np.diff(log["X_r"][(log["t"] > t - 0.1) & (log["t"] < t + 0.1), 2]))
              for t in (t_position, t_force)]
    assert max(a.max() for a in around) < 1.5 * approach * scenario.logging.period
    lifted = (log["t"] >= t_position) & (log["t"] <= t_position + 3.0)
    assert np.any(np.abs(force[lifted]) < 0.25 * 25.0)
    pressed = (log["t"] >= t_force) & (log["t"] <= t_force + 3.0)
    assert np.any(np.abs(force[pressed] - -25.0) <= 0.05 * 25.0)

    # The target: X_d 15 mm along C's x (here W's) once its move (0.75 s at 20 mm/s)
    # is over; the pad there within 1 mm a second later, pressing all the while.
    before = log["t"] < t_target
    after = log["t"] >= t_target + 3 * T + 0.015 / LiveConfig().target_speed
    x_d = log["X_d"][:, 0]
    assert np.all(x_d[after] - x_d[before][-1] == pytest.approx(0.015, abs=1e-9))
    # The pad follows and may stop short, held by friction against the position row's
    # compliance (Table 1's K_d 1100 N/m); where stiction stops it depends on when, in
    # the session's wall-clock timing, the F_d changes come (10-15 mm of the 15 in runs
    # here). So: nearer the new target than the old one before the toggle, and within
    # the sliding task's 20 mm of it throughout (docs/rates.md).
    held = log["t"] >= t_target + 1.75
    last = np.flatnonzero(held & (log["t"] < t_position))[-1]
    assert abs(log["X"][last, 0] - x_d[last]) < 0.015 / 2
    assert np.all(np.abs(log["X"][held, 0] - x_d[held]) < 0.020)

    again = load_scenario(tmp_path / "live" / "scenario.yaml")
    # F_d's three ramps as knots: each at most live.force_rate steep, ending on the
    # values set (a ramp that starts on the tick the one before ends shares its knot:
    # 5 knots or 6, as the page's changes fell in simulated time)
    knots = np.array(again.task.force_changes)
    assert 5 <= len(knots) <= 6 and np.all(np.diff(knots[:, 0]) > 0)
    rate = np.abs(np.diff(knots[:, 1]) / np.diff(knots[:, 0]))
    assert np.all(rate <= again.live.force_rate * (1 + 1e-9)), knots
    assert {-30.0, -15.0} <= set(knots[:, 1]) and knots[-1, 1] == -25.0
    assert len(again.task.target_changes) == 1
    assert len(again.task.selection_changes) == 2
    assert again.simulation_duration == live["sim_time_s"]
    replay = execute_run(again, tmp_path / "replay", progress=False, stream=io.StringIO())
    assert replay["status"] == "completed"
    other = load_log(tmp_path / "replay" / "log.npz")[0]
    assert set(other) == set(log)
    for name in log:
        np.testing.assert_array_equal(other[name], log[name], err_msg=name)


def test_a_busy_meshcat_port_is_one_line_naming_the_option(tmp_path):
    """--live on a port another Meshcat serves: exit 2, one line naming
    visualization.port and --meshcat_port, and no run folder."""
    port = free_port()
    busy = acquire_meshcat(port)
    try:
        done = subprocess.run(
            [sys.executable, str(ROOT / "diagrams" / "experiment_force_regulation.py"),
             "--live", "--meshcat_port", str(port), "--out", str(tmp_path / "o")],
            cwd=ROOT, capture_output=True, text=True, timeout=300)
    finally:
        release_meshcat(busy, port)
    lines = [line for line in done.stderr.splitlines() if "INFO:drake" not in line]
    assert done.returncode == 2, done.stderr
    assert len(lines) == 1, lines
    assert f"visualization.port = {port}" in lines[0] and "--meshcat_port" in lines[0]
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("T, expected", [(0.001, 0.05), (0.004, 0.048), (0.008, 0.048),
                                         (0.003, 0.051), (0.1, 0.1)])
def test_the_controls_are_read_on_control_ticks_nearest_the_poll_period(T, expected):
    """live.poll_period (50 ms) rounded to whole control periods, at least one: a
    slider's change must start on a tick, at any rate the gain rule allows."""
    from tjhic_drake.run.live.live_config import poll_every

    assert poll_every(LiveConfig(), T) == pytest.approx(expected, abs=1e-12)
    assert round(poll_every(LiveConfig(), T) / T, 9).is_integer()


def test_only_a_live_run_may_go_on_without_an_end(tmp_path):
    """simulation_duration: inf is refused, one line naming it and --live, for a run
    that is not live; live, it loads, and the run's end is what its outputs can hold
    (check_outputs_fit's sums for the log and the recording, solved for the duration)."""
    from tjhic_drake.errors import ConfigurationError
    from tjhic_drake.run.execute import build_run

    with pytest.raises(ConfigurationError, match="only a --live run") as error:
        load_scenario(CONTACT, None, "{simulation_duration: .inf}")
    assert error.value.field == "simulation_duration"
    scenario = load_scenario(CONTACT, None, "{simulation_duration: .inf, visualization: "
                             "{enabled: true}}", live=True)
    run = build_run(scenario, tmp_path, live=True)
    per_second = (2 * (1 + run.loggers.num_values) * 8 / scenario.logging.period
                  + 2600 / scenario.visualization.publish_period)
    from tjhic_drake.run.execute import _available_memory
    assert run.longest_duration == pytest.approx(_available_memory() / 2 / per_second,
                                                 rel=0.05)
    release_meshcat(run.visualization.meshcat)


def test_every_diagram_script_s_scenario_builds_live(tmp_path):
    """--live on every diagram script: each one's scenario builds with the live
    controls, among them hold_home's gravity compensation, which controls no force
    (its readout shows F_e alone)."""
    from tjhic_drake.run.execute import build_run

    from tjhic_drake.run.scenario import parse_scenario_yaml

    for script in sorted((ROOT / "diagrams").glob("*.scenario.yaml")):
        names = list(parse_scenario_yaml(script.read_text(), str(script)))
        scenario = load_scenario(script, names[0] if len(names) > 1 else None,
                                 "{visualization: {enabled: true}}", live=True)
        run = build_run(scenario, tmp_path / script.stem, live=True)
        assert run.live is not None
        assert run.controller.HasOutputPort("F_d") == \
            run.live.readout.HasInputPort("F_d"), script.name
        release_meshcat(run.visualization.meshcat)
