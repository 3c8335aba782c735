"""The closed-loop modal analysis (tjhic_drake.analysis.modes) against the simulation.

The main scenario's gains and impedance, the pad starting 5 cm above the table (contact
near 1.6 s), surface 20 kN/m, with the pad's friction (stiction pins it sideways) and
without. Checked:

* the one-step map iterated N times is the simulation of N periods, to the last bit,
  with one plant step per period and with two (h = T / 2);
* the states left out of the linearization do not evolve or feed back, and halving the
  finite-difference steps leaves the eigenvalues alone;
* the mode the tool says rings in the contact force after touch-down has the frequency
  (within 10 %) and damping ratio (within 25 %) measured in the time domain, from the
  zero crossings and the log decrement of F_n − F_d after contact, and again after a
  0.5 N kick along that mode at the equilibrium: about 18 Hz and ζ ≈ 0.008 with
  stiction (the inner loop's arm mode, the pad pinned), about 8.5 Hz and ζ ≈ 0.035
  without friction (the pad sliding sideways in y).
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tjhic_drake.analysis import ClosedLoop, closed_loop_modes, measure_ringing
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.scenario import apply_overrides, load_scenario

ROOT = Path(__file__).resolve().parent.parent
MAIN = "simulation_surface_cleaning"
# Pad down, 5 cm above the contact point (0.30, 0, 0.07) m, q2 = 0 (scripts/robustness.py).
START = [0.031236702609, 0.0, -0.032745219817, -0.037371016528, -0.122912115915,
         0.136337851652, 0.015794759354]
# The hand-set 1 kHz gains the main scenario had before the gain rule, with joint
# damping only (no task damping): the loop that rang, whose lightly damped modes the
# tool must predict as the time domain shows them.
SHORT = (f"{{initial_position: {START}, visualization: {{enabled: false}}, "
         "controller: {hicm: {force_travel_limit: 0.1}, gains: explicit, atjcm: "
         "{K_p: [4000, 4000, 4000, 900, 900, 900, 400], sigma: [50, 50, 50, 60, 60, 60, "
         "100], K_v: [10, 10, 10, 6, 5, 4, 1.5]}}, surface: {stiffness: 20000}}")
FRICTIONLESS = "{surface: {mu_static: 0.0, mu_dynamic: 0.0}}"
SETTLE = 2.0  # s after contact; Newton's refinement does the rest


def short_scenario(extra: str = "{}"):
    scenario = load_scenario(DIAGRAMS_DIR / f"{MAIN}.scenario.yaml", MAIN, SHORT)
    return apply_overrides(scenario, extra)


@pytest.fixture(scope="module")
def stiction():
    return closed_loop_modes(short_scenario(), settle_time=SETTLE)


@pytest.fixture(scope="module")
def frictionless():
    return closed_loop_modes(short_scenario(FRICTIONLESS), settle_time=SETTLE)


def test_map_iterated_is_the_simulation(stiction):
    """N applications of the one-step map from a state in the contact transient (0.5 s
    after touch-down) equal one simulation of N periods from it."""
    loop = stiction.closed_loop
    start = stiction.record.after_contact
    x = start.x
    for k in range(40):
        x, _ = loop.step(x, start.tick + k)
    straight, _ = loop.simulate(start.x, start.tick, 40)
    assert np.max(np.abs(x - straight)) <= 1e-10
    assert np.max(np.abs(x - start.x)) > 1e-3  # it did move


def test_map_with_two_plant_steps_per_period(monkeypatch):
    """h = T / 2: the map (two plant steps) iterated is still the simulation. (With
    these hand-set gains the loop at h = T / 2 is unstable: a 118 Hz mode at ζ −0.06
    that the 1 ms step's numerical damping hides; a run refuses them,
    run.gains.check_explicit_gains, and 3 s of it saturate the torque 89 % of the time.
    The map is checked over 30 periods, where that makes no difference.)"""
    import tjhic_drake.run.gains as gains
    monkeypatch.setattr(gains, "check_explicit_gains", lambda *a, **k: None)
    loop = ClosedLoop(short_scenario("{plant_config: {time_step: 0.0005}}"))
    state, _ = loop.settle(t_equilibrium=0.05)
    x = state.x
    for k in range(30):
        x, _ = loop.step(x, state.tick + k)
    straight, _ = loop.simulate(state.x, state.tick, 30)
    assert np.max(np.abs(x - straight)) <= 1e-10


def test_map_with_a_transport_delay():
    """T = 2 ms with a delay of one period (station.actuation_delay; the gains derived
    for it): the delay line is in the map's state, classified as torque, and the map
    iterated is still the simulation."""
    loop = ClosedLoop(short_scenario("{controller: {control_period: 0.002, gains: "
                                     "derived, atjcm: {K_p: [], sigma: [], K_v: []}}, "
                                     "station: {actuation_delay: 0.002}}"))
    delayed = [s for s in loop.states if s.subsystem == "actuation_delay"]
    assert len(delayed) == 2 * 7 and {s.kind for s in delayed} == {"τ"}
    assert all(s.role == "active" for s in delayed)
    state, _ = loop.settle(t_equilibrium=0.1)
    x = state.x
    for k in range(25):
        x, _ = loop.step(x, state.tick + k)
    straight, _ = loop.simulate(state.x, state.tick, 25)
    assert np.max(np.abs(x - straight)) <= 1e-10
    assert np.max(np.abs(x - state.x)) > 1e-6


def test_left_out_states_and_steps(stiction, frictionless):
    for analysis in (stiction, frictionless):
        # CTGM samples held, ỹ feeds nothing back, abstract state not needed.
        assert set(analysis.checks) == {"held", "output-only", "derived", "abstract"}
        assert max(analysis.checks.values()) == 0.0
        assert analysis.step_check < 1e-4
        assert analysis.refined and analysis.residual_history[-1] < 1e-3
        assert not any(m.magnitude > 1 for m in analysis.nontrivial())  # stable
        labels = {s.label for s in analysis.states}
        assert {"plant q1", "plant v7", "HICM Δ_z", "HICM Δ̇_γ", "ATJCM τ5"} <= labels
        assert not any(s.subsystem == "CTGM" or "ỹ" in s.label for s in analysis.states)


def _after_contact(analysis, begin: float, end: float):
    t, F = analysis.record.t, analysis.record.force - analysis.scenario.desired_force
    window = (t >= analysis.contact_time + begin) & (t < analysis.contact_time + end)
    return measure_ringing(t[window], F[window] - F[window].mean())


def _kicked(analysis, mode, amplitude: float = 0.5, duration: float = 1.0):
    loop = analysis.closed_loop
    ticks = int(round(duration / loop.T))
    _, forces = loop.simulate(analysis.perturbation(mode, amplitude), analysis.tick, ticks)
    t = (analysis.tick + 1 + np.arange(ticks)) * loop.T
    return measure_ringing(t, forces - analysis.force, floor=1e-3)


def _assert_agrees(predicted, measured, zeta_tolerance=0.25):
    f, zeta, half_cycles = measured
    assert half_cycles >= 6
    assert abs(f / predicted.frequency - 1) < 0.10, (f, predicted.frequency)
    assert abs(zeta / predicted.damping_ratio - 1) < zeta_tolerance, (
        zeta, predicted.damping_ratio)


def test_stiction_arm_mode_rings_as_predicted(stiction):
    mode = stiction.ringing_mode()
    assert mode is stiction.arm_mode()
    assert 16.0 < mode.frequency < 20.0 and 0.0 < mode.damping_ratio < 0.02
    assert mode.motion[0][0] == "z"           # the pad moves along the normal
    _assert_agrees(mode, _after_contact(stiction, 0.5, 2.0))
    _assert_agrees(mode, _kicked(stiction, mode))
    # The force loop proper is overdamped: two real modes, ζ of their pair ≈ 1.
    loop = stiction.force_loop()
    assert len(loop.modes) == 2 and 0.9 < loop.damping_ratio < 1.3


def test_frictionless_sliding_mode_rings_as_predicted(frictionless):
    mode = frictionless.ringing_mode()
    assert 7.5 < mode.frequency < 9.5 and 0.01 < mode.damping_ratio < 0.1
    assert mode.motion[0][0] == "y"           # the pad slides sideways
    _assert_agrees(mode, _after_contact(frictionless, 0.5, 1.5))
    _assert_agrees(mode, _kicked(frictionless, mode))


def test_script_bad_input():
    """One clear error line and exit status 2."""
    script = str(ROOT / "scripts" / "modes.py")
    scenario = str(DIAGRAMS_DIR / f"{MAIN}.scenario.yaml")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    for extra, words in ((["--at", "-1"], ["t_equilibrium", "-1"]),
                         (["--figure", "/tmp/x.png"], ["--figure", "needs --sweep"])):
        result = subprocess.run([sys.executable, script, scenario, "--scenario_name",
                                 MAIN, *extra],
                                capture_output=True, text=True, timeout=120, env=env)
        assert result.returncode == 2, result.stderr
        first = result.stderr.splitlines()[0]
        assert first.startswith("error:") and all(w in first for w in words), first
        assert "Traceback" not in result.stderr
