"""The gain rule (controller/gain_rule.py, run/gains.py) against MultibodyPlant calls and
closed forms made here."""

import dataclasses as dc
import json

import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable

from conftest import six_joint_arm
from tjhic_drake.controller import ArmModel
from tjhic_drake.controller.gain_rule import (
    GainRuleConfig,
    cap_stiffness,
    derive_atjcm_gains,
)
from tjhic_drake.controller.hicm import HicmConfig
from tjhic_drake.controller.sampled_loop import fastest_dampable_mode
from tjhic_drake.errors import ConfigurationError
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import task_frame
from tjhic_drake.run.gains import resolve_gains
from tjhic_drake.run.scenario import load_scenario

MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"
POSTURES = (np.array([0.3, -0.4, 0.8, 0.2, 0.6, -0.3]),
            np.array([0.2, -0.6, 1.1, 0.1, 0.4, -0.2]))


def plant_task_inertia(plant, tool, q):
    """Λ = (J M⁻¹ Jᵀ)⁻¹ from the plant's own Jacobian (paper order [v; ω]) and mass
    matrix at q; and J."""
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    J_V = plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, tool,
                                            np.zeros(3), plant.world_frame(),
                                            plant.world_frame())
    J = np.vstack((J_V[3:], J_V[:3]))
    M = plant.CalcMassMatrix(context)
    return np.linalg.inv(J @ np.linalg.solve(M, J.T)), J, M


def largest_mode(K, Lambda) -> float:
    """The largest ω² of K φ = ω² Λ φ, from numpy's eigenvalues of Λ⁻¹ K."""
    return float(np.max(np.linalg.eigvals(np.linalg.solve(Lambda, K)).real))


def test_the_stiffness_cap_is_the_best_one_inside_the_sampled_limit():
    """Step 2 on two random task inertias: K ≤ the target, every mode of (K, Λ_j) at
    most ω_max, and no coordinate below its target could be raised alone by 1 %
    without a mode exceeding ω_max (the optimum of a product under convex constraints);
    a target within the limit is kept as it is."""
    rng = np.random.default_rng(3)
    inertias = []
    for _ in range(2):
        A = rng.normal(size=(6, 6))
        inertias.append(A @ A.T + 0.2 * np.eye(6))
    target = np.array([4e4, 4e4, 4e4, 900.0, 900.0, 300.0])
    omega = 40.0
    K = cap_stiffness(inertias, target, omega)
    assert np.all(K <= target * (1 + 1e-9))
    assert max(largest_mode(np.diag(K), L) for L in inertias) <= omega ** 2 * (1 + 1e-6)
    for i in np.flatnonzero(K < target * 0.999):
        raised = K.copy()
        raised[i] *= 1.01
        assert max(largest_mode(np.diag(raised), L) for L in inertias) > omega ** 2
    low = 1e-3 * target
    np.testing.assert_allclose(cap_stiffness(inertias, low, omega), low, rtol=1e-6)


def test_the_rule_on_a_six_joint_arm():
    """On a 6R arm built here: ω_max is step 1's; the cap holds at both postures with
    Λ from the plant's Jacobian and mass matrix; σ = 2 K_t / K_p with K_p the bound; the
    damping is Rayleigh's, α Λ(q_c) + β K_t with β = 2 ζ_hi / ω_max, its row and column
    along the normal replaced by d_n n nᵀ; K_v = 2 · 0.02 · √(K_q,jj M_jj)."""
    plant, tool = six_joint_arm()
    arm = ArmModel(plant, plant.CreateDefaultContext(), tool, np.full(6, 100.0))
    T, delay, h = 0.004, 0.004, 0.001
    rule = GainRuleConfig(stiffness=[5e4, 5e4, 5e4, 500.0, 500.0, 500.0],
                          force_bound=[2000.0, 2000.0, 2000.0, 200.0, 200.0, 200.0])
    dut = derive_atjcm_gains(arm, POSTURES, [], rule, T, delay, h, HicmConfig().arrays(),
                             np.array([1, 1, 0, 1, 1, 1.0]), -20.0, 10.0,
                             contact_posture=1)
    omega = fastest_dampable_mode(delay / T, h / T, 0.3, 2.0) / T
    assert dut.omega_max == pytest.approx(omega)
    (L0, _, _), (L1, J1, M1) = (plant_task_inertia(plant, tool, q) for q in POSTURES)
    K = dut.stiffness
    for L in (L0, L1):
        assert largest_mode(np.diag(K), L) <= omega ** 2 * (1 + 1e-6)
    np.testing.assert_allclose(dut.atjcm.K_p, rule.force_bound)
    np.testing.assert_allclose(np.array(dut.atjcm.sigma), 2 * K / rule.force_bound,
                               rtol=1e-12)
    beta = 2 * dut.zeta_fast / omega
    assert dut.beta == pytest.approx(beta)
    n = np.array([0, 0, 1.0, 0, 0, 0])
    P = np.eye(6) - np.outer(n, n)
    D = P @ (dut.alpha * L1 + beta * np.diag(K)) @ P + dut.contact_damping * np.outer(n, n)
    np.testing.assert_allclose(np.array(dut.atjcm.task_damping_matrix), D, rtol=1e-6,
                               atol=1e-9 * np.abs(D).max())
    K_q = np.diag(J1.T @ np.diag(K) @ J1)
    np.testing.assert_allclose(dut.atjcm.K_v, 2 * 0.02 * np.sqrt(K_q * np.diag(M1)),
                               rtol=1e-9)
    assert dut.least.damping_ratio > 0.05


def test_rayleigh_damping_gives_every_mode_its_ratio():
    """The claim of step 3: with D = α Λ + β K, each mode φ of (K, Λ) has the damping
    ratio φᵀ D φ / (2 ω φᵀ Λ φ) = α / (2 ω) + β ω / 2 (Λ from the plant)."""
    plant, tool = six_joint_arm()
    Lambda, _, _ = plant_task_inertia(plant, tool, POSTURES[0])
    K = np.diag([5e4, 4e4, 3e4, 600.0, 500.0, 400.0])
    alpha, beta = 12.0, 0.003
    D = alpha * Lambda + beta * K
    w2, vectors = np.linalg.eig(np.linalg.solve(Lambda, K))
    for omega2, phi in zip(w2.real, vectors.T.real):
        omega = np.sqrt(omega2)
        ratio = (phi @ D @ phi) / (2 * omega * (phi @ Lambda @ phi))
        assert ratio == pytest.approx(alpha / (2 * omega) + beta * omega / 2, rel=1e-6)


@pytest.fixture(scope="module")
def main_arm():
    scenario = load_scenario(MAIN, "simulation_surface_cleaning")
    arm = scenario.arm_model()
    return scenario, arm, task_frame(scenario, arm)


def with_rate(scenario_text: str):
    return load_scenario(MAIN, "simulation_surface_cleaning", scenario_text)


def test_derived_gains_follow_the_rate(main_arm):
    """REDIESTRO's main task: at 1 kHz with no delay the rule keeps the 100 kN/m of the
    position (σ = 50 with K_p = 4 kN, as the hand design had); a slower rate or a
    delay lowers every stiffness, and the least damping ratio the rule checks stays
    above its bound."""
    _, arm, R_WC = main_arm
    fast = resolve_gains(with_rate("{}"), arm, R_WC).derived
    np.testing.assert_allclose(fast.stiffness[:3], 1e5, rtol=1e-6)
    np.testing.assert_allclose(np.array(fast.atjcm.sigma[:3]), 50.0, rtol=1e-6)
    previous = fast.stiffness
    for T in (0.002, 0.004, 0.008):
        slow = resolve_gains(with_rate(json.dumps({
            "controller": {"control_period": T},
            "station": {"actuation_delay": T}})), arm, R_WC).derived
        assert np.all(slow.stiffness <= previous * (1 + 1e-6))
        assert np.all(slow.stiffness[:3] < 1e5)
        assert slow.least.damping_ratio >= 0.05
        previous = slow.stiffness


def test_the_model_joint_damping_is_given_back_as_far_as_the_sampled_loop_takes(main_arm):
    """Step 4b on the xArm7 at 500 Hz with a one-period delay, whose file gives its joints
    2-10 N·m·s/rad: with joint_damping_compensation empty and derived gains in a
    simulation, c_j = min(1, 0.1 M_jj / (B_j (T + delay))), M_jj the joint's lightest
    inertia over the design postures (from MultibodyPlant's mass matrix here) and B_j
    the URDF's <dynamics damping> (read from its text here); the wrist's shares are
    below 1, and full compensation is refused (the check finds its late negative damper
    unstable). None for a real arm and with explicit gains; the paper's scenario keeps
    eq. (12) (0); a value given is kept. gains.yaml says which."""
    import re
    from tjhic_drake.models import example_robot_data_dir
    from tjhic_drake.run.gains import task_postures

    T = 0.002
    xarm7 = MAIN.parent.parent / "scripts" / "studies" / "rates_variants_xarm7.scenario.yaml"

    def scenario_with(compensation):
        return load_scenario(xarm7, "xarm7", json.dumps({
            "controller": {"control_period": T,
                           "atjcm": {"joint_damping_compensation": compensation}},
            "station": {"actuation_delay": T}}))

    urdf = (example_robot_data_dir() / "robots" / "xarm_description" / "urdf" /
            "xarm7.urdf").read_text()
    B_file = np.array([float(b) for b in re.findall(r'damping="([^"]+)"', urdf)])
    assert B_file.shape == (7,) and B_file.max() == 10.0
    scenario = scenario_with([])
    arm = scenario.arm_model()
    R_WC = task_frame(scenario, arm)
    resolved = resolve_gains(scenario, arm, R_WC)
    postures, _ = task_postures(scenario, arm, R_WC)
    context = arm.plant.CreateDefaultContext()
    lightest = np.full(7, np.inf)
    for q in postures:
        arm.plant.SetPositions(context, q)
        lightest = np.minimum(lightest, np.diag(arm.plant.CalcMassMatrix(context)))
    expected = np.minimum(1.0, 0.1 * lightest / (B_file * 2 * T))
    assert np.sum(expected < 1.0) >= 3                       # the wrist's, at least
    np.testing.assert_allclose(resolved.controller.atjcm.joint_damping_compensation,
                               expected, rtol=1e-9)
    assert resolved.derived.least.damping_ratio >= 0.05
    assert "joint_damping_compensation: [" in resolved.as_yaml()
    with pytest.raises(ConfigurationError, match="least damping ratio"):
        resolve_gains(scenario_with([1.0]), arm, R_WC)

    _, arm, R_WC = main_arm
    unset = "{controller: {atjcm: {joint_damping_compensation: []}}}"
    for text, real_arm, gains, expected in (
            (unset, True, "derived", [0.0]), (unset, False, "explicit", [0.0]),
            ("{}", False, "derived", [0.0]),
            ("{controller: {atjcm: {joint_damping_compensation: [0.5]}}}", True,
             "derived", [0.5])):
        scenario = with_rate(text)
        scenario.controller.gains = gains
        resolved = resolve_gains(scenario, arm, R_WC, real_arm=real_arm)
        np.testing.assert_array_equal(np.broadcast_to(
            resolved.controller.atjcm.joint_damping_compensation, (7,)),
            np.broadcast_to(expected, (7,)))


def test_a_rate_the_rule_cannot_make_stable_is_refused_with_the_slowest_that_works(
        main_arm):
    """The Panda at 4 ms with a delay of one period, asked for a least damping ratio of
    0.2: refused on controller.control_period, naming a slowest rate (the delay kept at
    one period); the rule, backing off as it must, gives a loop at least that damped at
    that rate and not one plant step slower (checked here by deriving both)."""
    rule = {"min_damping_ratio": 0.2}

    def panda(T):
        return load_scenario(MAIN, "panda", json.dumps({
            "controller": {"control_period": T, "gain_rule": rule},
            "station": {"actuation_delay": T}}))
    scenario = panda(0.004)
    arm = scenario.arm_model()
    R_WC = task_frame(scenario, arm)
    with pytest.raises(ConfigurationError) as error:
        resolve_gains(scenario, arm, R_WC)
    message = str(error.value)
    assert error.value.field == "controller.control_period"
    assert "0.004" in message and "slowest rate that works" in message
    period = float(message.split("(control_period: ")[1].split(",")[0].split(")")[0])
    assert 0.001 <= period < 0.004
    assert f"with actuation_delay {period:g}" in message
    assert resolve_gains(panda(period), arm, R_WC).derived.least.damping_ratio >= 0.2
    with pytest.raises(ConfigurationError):
        resolve_gains(panda(round(period + 0.001, 6)), arm, R_WC)


def test_a_design_the_check_refuses_backs_off_along_the_normal(main_arm):
    """The Panda at 125 Hz with no delay and F_d = −10 N: the first design's loop has a
    mode at ζ < 0.05 on a surface of the range (step 6); the rule lowers the normal's target stiffness,
    every other target kept, until the loop passes, and says so."""
    scenario = load_scenario(MAIN, "panda", "{controller: {control_period: 0.008}, "
                             "desired_force: -10}")
    arm = scenario.arm_model()
    R_WC = task_frame(scenario, arm)
    derived = resolve_gains(scenario, arm, R_WC).derived
    assert "along the surface normal" in derived.backed_off
    assert derived.least.damping_ratio >= scenario.controller.gain_rule.min_damping_ratio
    first = load_scenario(MAIN, "panda", "{controller: {control_period: 0.008, gain_rule: "
                          "{min_damping_ratio: -1.0}}, desired_force: -10}")   # no back-off
    before = resolve_gains(first, arm, R_WC).derived
    assert before.backed_off == ""
    assert before.least.damping_ratio < 0.05
    assert derived.stiffness[2] < before.stiffness[2]        # z: the normal


def test_a_delay_of_many_periods_is_refused(main_arm):
    """Six periods of delay: no mode can be damped to ζ_min 0.3 (ω_max = 0), at any rate
    with the delay that many periods; the line says so and what to change."""
    _, arm, R_WC = main_arm
    assert fastest_dampable_mode(6.0, 1.0, 0.3, 2.0) == 0.0
    with pytest.raises(ConfigurationError, match="no rate works") as error:
        resolve_gains(with_rate("{controller: {control_period: 0.001}, station: "
                                "{actuation_delay: 0.006}}"), arm, R_WC)
    assert error.value.field == "controller.control_period"
    assert "station.actuation_delay" in str(error.value)


def test_gains_the_scenario_gives_are_kept(main_arm):
    """With gains: derived, a K_v and a σ the scenario gives are used as they are and
    the rest derived around them; gains: explicit fills the paper's §III.2 gains in."""
    _, arm, R_WC = main_arm
    given = resolve_gains(with_rate(
        "{controller: {atjcm: {K_v: [1, 2, 3, 4, 5, 6, 7], sigma: [40, 40, 40, 50, 50, "
        "50, 80]}}}"), arm, R_WC)
    assert given.controller.atjcm.K_v == [1, 2, 3, 4, 5, 6, 7]
    assert given.controller.atjcm.sigma == [40, 40, 40, 50, 50, 50, 80]
    np.testing.assert_allclose(
        0.5 * np.array(given.controller.atjcm.K_p) * [40, 40, 40, 50, 50, 50, 80],
        given.derived.stiffness, rtol=1e-12)
    explicit = resolve_gains(with_rate("{controller: {gains: explicit}}"), arm, R_WC)
    assert explicit.derived is None
    assert explicit.controller.atjcm.K_p == [650.0, 650.0, 650.0, 450.0, 450.0, 450.0,
                                             50.0]


def test_the_check_covers_the_whole_range_of_surfaces_not_only_its_ends(monkeypatch):
    """The Panda at 4 ms with a delay of one period and F_d = −10 N. Checked on the
    range's two ends alone (the rule before checked_surfaces), its gains passed, ζ above
    0.05 on 1 and 100 kN/m, yet the loop's least ζ is below 0 between (its runs on 10
    and 30 kN/m oscillated at 7 Hz, growing). The rule's gains keep every surface of a
    grid seven times finer than its own (21 per decade) at ζ ≥ its bound, less 0.01
    for the points between its own. Independently of the rule's model, the simulated
    closed loop (tjhic_drake.analysis.closed_loop_modes: the station and the controller
    linearized about their contact equilibrium) on 16 kN/m has a mode below ζ = 0 with
    the ends-only gains (−0.013 at 8.3 Hz when written) and none below 0.04 with the
    rule's (0.064 at 7.6 Hz)."""
    import json

    from tjhic_drake.analysis import closed_loop_modes
    from tjhic_drake.run.scenario import apply_overrides
    from tjhic_drake.controller import gain_rule

    # (the HICM's contact damping schedule off: it lowers B_d on the range's soft end,
    # where the ends-only check then backs off; the mode this test is about is on
    # 10-30 kN/m, above the schedule's knee)
    scenario = load_scenario(MAIN, "panda", "{controller: {control_period: 0.004, "
                             "hicm: {force_damping_below: 0}}, "
                             "station: {actuation_delay: 0.004}, desired_force: -10}")
    arm = scenario.arm_model()
    R_WC = task_frame(scenario, arm)
    assert gain_rule.checked_surfaces([1e3, 1e5]) == pytest.approx(
        np.geomspace(1e3, 1e5, 7))
    calls = []
    original = gain_rule.check_sampled_loop

    def spy(*args, **kwargs):
        calls.append((args, kwargs))
        return original(*args, **kwargs)

    def least_on_a_fine_grid(derived) -> float:
        args, kwargs = calls[-1]                 # the last check: the design returned
        kwargs = dict(kwargs, contact_range=list(np.geomspace(1e3, 1e5, 43)),
                      D=np.asarray(derived.atjcm.task_damping_matrix))
        return min(c.damping_ratio for c in original(*args, **kwargs)
                   if c.contact_stiffness > 0)

    monkeypatch.setattr(gain_rule, "check_sampled_loop", spy)
    with monkeypatch.context() as ends_only:
        ends_only.setattr(gain_rule, "checked_surfaces", lambda r: list(r))
        before = resolve_gains(scenario, arm, R_WC).derived
        assert before.backed_off == ""
        assert min(c.damping_ratio for c in before.checks) >= 0.05
        assert least_on_a_fine_grid(before) < 0.0
    calls.clear()
    derived = resolve_gains(scenario, arm, R_WC).derived
    assert derived.least.damping_ratio >= 0.05
    assert least_on_a_fine_grid(derived) >= 0.04

    def simulated_least(gains) -> float:
        on_16 = apply_overrides(scenario, "{surface: {stiffness: 16000}, "
                                "visualization: {enabled: false}}")
        a = gains.atjcm                        # these gains as the scenario's own
        on_16 = apply_overrides(on_16, json.dumps({"controller": {
            "gains": "explicit", "atjcm": {
                "K_p": a.K_p, "sigma": a.sigma, "K_v": a.K_v,
                "task_damping_matrix": a.task_damping_matrix}}}))
        analysis = closed_loop_modes(on_16, settle_time=2.0)
        assert analysis.step_check < 1e-3                  # the linearization is smooth
        return min(m.damping_ratio for m in analysis.nontrivial())

    import tjhic_drake.run.gains as gains
    with monkeypatch.context() as bypass:   # (explicit gains this close to ζ = 0 could
        bypass.setattr(gains, "check_explicit_gains",   # be refused by the run)
                       lambda *a, **k: None)
        assert simulated_least(before) < 0.0
    assert simulated_least(derived) >= 0.04


def test_explicit_gains_the_sampled_loop_cannot_hold_are_refused(tmp_path, monkeypatch):
    """The paper's gains (gains: explicit) at 4 ms: the rule's model of the sampled loop
    has a growing mode (ζ < 0), so the run is refused on controller.atjcm before it
    starts; the same gains at 1 ms are not. The simulation agrees, with the refusal
    bypassed: 3 s at 4 ms saturate the torque over half the time and the pad strays
    over 3 times farther than at 1 ms, which never saturates (the closed loop itself,
    not the model)."""
    import io

    import tjhic_drake.run.gains as gains
    from tjhic_drake.run.execute import execute_run

    text = ("{controller: {gains: explicit, control_period: %g}, simulation_duration: 3.0,"
            " visualization: {enabled: false}, figures: []}")
    runs = {}
    for T, refused in ((0.004, True), (0.001, False)):
        scenario = load_scenario(MAIN, "simulation_surface_cleaning", text % T)
        arm = scenario.arm_model()
        R_WC = task_frame(scenario, arm)
        explicit = dc.replace(scenario.controller,
                              atjcm=scenario.controller.atjcm.with_paper_gains())
        least = gains.explicit_gains_check(scenario, arm, R_WC, explicit)
        assert (least.damping_ratio < 0) == refused, least
        if refused:
            with pytest.raises(ConfigurationError) as caught:
                resolve_gains(scenario, arm, R_WC)
            assert caught.value.field == "controller.atjcm"
            assert "unstable at control_period 0.004 s" in str(caught.value)
            assert "on task axis" in str(caught.value)
            assert "controller.gains: derived" in str(caught.value)
            # the axis it names is the one to soften: a quarter of its stiffness holds
            axis = "xyzαβγ".index(str(caught.value).split("on task axis ")[1][0])
            sigma = list(explicit.atjcm.sigma)
            sigma[axis] /= 4
            softer = dc.replace(explicit, atjcm=dc.replace(explicit.atjcm, sigma=sigma))
            assert gains.explicit_gains_check(scenario, arm, R_WC, softer).damping_ratio > 0.05
        else:
            resolve_gains(scenario, arm, R_WC)
        with monkeypatch.context() as patch:
            patch.setattr(gains, "check_explicit_gains", lambda *a, **k: None)
            runs[T] = execute_run(scenario, tmp_path / f"T{T}", progress=False,
                                  stream=io.StringIO())
    assert runs[0.004]["torque_saturated_fraction"] > 0.5
    assert runs[0.001]["torque_saturated_fraction"] == 0.0
    assert runs[0.004]["position_error_max_m"] > 3 * runs[0.001]["position_error_max_m"]


def test_the_check_sees_the_hicm_s_contact_damping_on_each_surface(main_arm):
    """The HICM lowers B_d on the normal on surfaces softer than
    controller.hicm.force_damping_below (hicm.py, "Contact damping schedule"), so the
    rule's check must model that damper there: on 3 kN/m its least mode equals the one
    computed with the schedule off and B_force written by hand as B_force · 3 / 8 on
    the force axis, and differs from Table 1's; on 20 kN/m it is Table 1's."""
    from tjhic_drake.run.gains import explicit_gains_check

    _, arm, R_WC = main_arm
    derived = resolve_gains(with_rate("{}"), arm, R_WC).controller

    def least(K, below, B_z):
        scenario = with_rate(json.dumps({"surface": {"stiffness": K}}))
        controller = dc.replace(scenario.controller, atjcm=derived.atjcm)
        B_force = list(controller.hicm.B_force)
        B_force[2] = B_z
        controller = dc.replace(controller, hicm=dc.replace(
            controller.hicm, force_damping_below=below, B_force=B_force))
        case = explicit_gains_check(scenario, arm, R_WC, controller)
        return case.damping_ratio, case.frequency

    scheduled = least(3000.0, 8000.0, 450.0)
    assert scheduled == pytest.approx(least(3000.0, 0.0, 450.0 * 3 / 8), rel=1e-12)
    assert scheduled != pytest.approx(least(3000.0, 0.0, 450.0), rel=1e-6)
    assert least(20000.0, 8000.0, 450.0) == least(20000.0, 0.0, 450.0)


@pytest.mark.parametrize("T, delay", [(0.002, 0.002), (0.004, 0.004)])
def test_the_contact_damping_schedule_s_knee_is_capped_for_the_rate(main_arm, T, delay):
    """The schedule's pole below / B_d is kept a decade slower than the fastest mode the
    sampled loop can damp: the resolved force_damping_below is min(the scenario's,
    B_force ω_max / 10), with ω_max the rule's own (its DerivedGains), for derived and
    explicit gains alike; a lower value the scenario gives is kept."""
    _, arm, R_WC = main_arm
    text = {"controller": {"control_period": T}, "station": {"actuation_delay": delay}}
    resolved = resolve_gains(with_rate(json.dumps(text)), arm, R_WC)
    expected = min(8000.0, 450.0 * resolved.derived.omega_max / 10.0)
    assert resolved.controller.hicm.force_damping_below == pytest.approx(expected,
                                                                         rel=1e-12)
    assert "force_damping_below" in resolved.as_yaml()
    explicit = resolve_gains(with_rate(json.dumps({**text, "controller": {
        **text["controller"], "gains": "explicit",
        "atjcm": dc.asdict(resolved.controller.atjcm)}})), arm, R_WC)
    assert explicit.controller.hicm.force_damping_below == pytest.approx(expected,
                                                                         rel=1e-12)
    lower = resolve_gains(with_rate(json.dumps({**text, "controller": {
        **text["controller"], "gains": "explicit",
        "atjcm": dc.asdict(resolved.controller.atjcm),
        "hicm": {"force_damping_below": 1000.0}}})), arm, R_WC)
    assert lower.controller.hicm.force_damping_below == min(1000.0, expected)
