"""The gain rule's model of the sampled loop (controller/sampled_loop.py) against closed
forms written out here, and against the modal analysis of the simulated loop."""

import cmath
import json

import numpy as np
import pytest

from tjhic_drake.controller.sampled_loop import (
    fastest_dampable_mode,
    robust_mode_damping,
    scalar_damping_ratios,
)


def zeta_of(eigenvalues) -> float:
    """The least ζ = −Re s / |s|, s = ln λ (T = 1), of the non-zero eigenvalues."""
    ratios = []
    for z in eigenvalues:
        if abs(z) > 1e-12:
            s = cmath.log(complex(z))
            ratios.append(-s.real / abs(s))
    return min(ratios)


@pytest.mark.parametrize("a, b", [(0.04, 0.1), (0.25, 0.5), (0.5, 1.2), (0.9, 0.3)])
def test_one_mode_with_the_plant_stepping_once_per_period(a, b):
    """h = T = 1, no delay: v⁺ = v + u, x⁺ = x + v⁺ (the plant's step), u = −a x − b v,
    so the map is [[1 − a, 1 − b], [−a, 1 − b]]; with a delay of one period the command
    is the previous one: [x; v; u_{k−1}] → [[1, 1, 1], [0, 1, 1], [−a, −b, 0]]."""
    no_delay = np.linalg.eigvals([[1 - a, 1 - b], [-a, 1 - b]])
    assert scalar_damping_ratios(a, b, 0.0, 1.0) == pytest.approx(zeta_of(no_delay),
                                                                  abs=1e-12)
    delayed = np.linalg.eigvals([[1, 1, 1], [0, 1, 1], [-a, -b, 0]])
    assert scalar_damping_ratios(a, b, 1.0, 1.0) == pytest.approx(zeta_of(delayed),
                                                                  abs=1e-12)


def test_one_mode_with_two_plant_steps_per_period_and_half_a_period_of_delay():
    """h = T / 2 and a delay of h: the period's first plant step applies the previous
    command u_{k−1}, its second the new one u_k = −a x_k − b v_k; each step is
    [x; v]⁺ = S [x; v] + p u with S = [[1, h], [0, 1]], p = [h², h]. Over the period,
    in [x; v; u_{k−1}]: [[S² + p (−a, −b), S p], [(−a, −b), 0]]."""
    a, b, h = 0.3, 0.6, 0.5
    S = np.array([[1.0, h], [0.0, 1.0]])
    p = np.array([h * h, h])
    row = np.array([-a, -b])
    A = np.zeros((3, 3))
    A[:2, :2] = S @ S + np.outer(p, row)
    A[:2, 2] = S @ p
    A[2, :2] = row
    assert scalar_damping_ratios(a, b, 0.5, 0.5) == pytest.approx(
        zeta_of(np.linalg.eigvals(A)), abs=1e-12)


def test_the_fastest_dampable_mode_is_where_the_robust_damping_reaches_zeta_min():
    """ω_max T of the rule's step 1: at it the robust damping is ζ_min, a little faster
    it is below (checked on the one-mode map directly, over the five masses)."""
    for delay in (0.0, 1.0):
        omega_T = round(fastest_dampable_mode(delay, 0.125, 0.3, 2.0), 5)
        zeta, reached = robust_mode_damping(omega_T, delay, 0.125, 2.0)
        assert reached == pytest.approx(0.3, abs=2e-3)
        masses = np.geomspace(0.5, 2.0, 5)
        worst = min(scalar_damping_ratios(omega_T ** 2 / m, 2 * zeta * omega_T / m,
                                          delay, 0.125) for m in masses)
        assert worst == pytest.approx(reached, abs=1e-9)
        faster = 1.1 * omega_T
        best = max(min(scalar_damping_ratios(faster ** 2 / m, 2 * z * faster / m, delay,
                                             0.125) for m in masses)
                   for z in np.linspace(0.02, 1.5, 150))
        assert best < 0.3
    # A delay of one period costs two thirds of the bandwidth (docs/rates.md).
    assert fastest_dampable_mode(0.0, 0.125, 0.3, 2.0) == pytest.approx(0.68, abs=0.02)
    assert fastest_dampable_mode(1.0, 0.125, 0.3, 2.0) == pytest.approx(0.227, abs=0.01)


def test_the_rule_s_model_against_the_simulated_loop():
    """REDIESTRO pressing on 10 kN/m at 4 ms with a delay of 4 ms, the gains derived:
    the least damped oscillatory mode of the modal analysis of the simulated loop
    (station + controller, linearized by finite differences) and that of the gain
    rule's linear model at the same posture agree: frequency within 10 %, ζ within
    0.05."""
    from tjhic_drake.analysis import closed_loop_modes
    from tjhic_drake.controller.gain_rule import check_sampled_loop, posture_kinematics
    from tjhic_drake.run.cli import DIAGRAMS_DIR
    from tjhic_drake.run.execute import task_frame
    from tjhic_drake.run.gains import resolve_gains
    from tjhic_drake.run.scenario import load_scenario

    scenario = load_scenario(
        DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml",
        "simulation_surface_cleaning", json.dumps({
            "initial_position": [0.031236702609, 0.0, -0.032745219817, -0.037371016528,
                                 -0.122912115915, 0.136337851652, 0.015794759354],
            "controller": {"control_period": 0.004,
                           "hicm": {"force_travel_limit": 0.1}},
            "station": {"actuation_delay": 0.004}}))
    analysis = closed_loop_modes(scenario)
    simulated = min((m for m in analysis.nontrivial() if m.oscillatory),
                    key=lambda m: m.damping_ratio)
    arm = scenario.arm_model()
    R_WC = task_frame(scenario, arm)
    atjcm = resolve_gains(scenario, arm, R_WC).controller.atjcm
    q = analysis.x[:7]                                   # the plant's q at equilibrium
    kinematics = posture_kinematics(arm, scenario.controller.additional_tasks, q)
    K_t = 0.5 * np.array(atjcm.K_p) * np.array(atjcm.sigma)
    (case,) = check_sampled_loop(
        arm, [kinematics], K_t, D=np.array(atjcm.task_damping_matrix),
        K_v=np.array(atjcm.K_v), T=0.004, delay=0.004, h=0.001,
        hicm=scenario.controller.hicm.arrays(),
        selection=np.array(scenario.task.selection[-1].S, dtype=float),
        contact_range=[1e4], desired_force=-20.0, hunt_crossley_dissipation=10.0,
        first_on_surface=1)  # free space only here: the contact case follows
    (_, on_surface) = check_sampled_loop(
        arm, [kinematics], K_t, D=np.array(atjcm.task_damping_matrix),
        K_v=np.array(atjcm.K_v), T=0.004, delay=0.004, h=0.001,
        hicm=scenario.controller.hicm.arrays(),
        selection=np.array(scenario.task.selection[-1].S, dtype=float),
        contact_range=[1e4], desired_force=-20.0, hunt_crossley_dissipation=10.0)
    assert on_surface.frequency == pytest.approx(simulated.frequency, rel=0.1)
    assert on_surface.damping_ratio == pytest.approx(simulated.damping_ratio, abs=0.05)
    assert case.damping_ratio > 0
