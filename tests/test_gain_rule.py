"""The gain rule (controller/gain_rule.py) against MultibodyPlant calls made here."""

import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable

from conftest import six_joint_arm
from tjhic_drake.controller import ArmModel
from tjhic_drake.controller.gain_rule import derive_atjcm_gains

Q = np.array([0.3, -0.4, 0.8, 0.2, 0.6, -0.3])


def test_the_rule_on_a_six_joint_arm():
    """On a 6R arm (r = 0) at a posture: Λ is J^{-T} M J^{-1} with M and J from the plant;
    the task damping is 2 ζ √(k Λ_ii), with the contact in parallel on the force axis
    plus the force loop's share K_t K_c B_d / (M_d² ω⁴ + B_d² ω²); the explicit damping
    reported is (Jᵀ D J + K_v)_jj T / M_jj; K_p σ / 2 is the stiffness asked for."""
    plant, tool = six_joint_arm()
    arm = ArmModel(plant, plant.CreateDefaultContext(), tool, np.full(6, 100.0))
    K_t = np.array([3000.0, 3000.0, 5000.0, 200.0, 200.0, 100.0])
    sigma = np.full(6, 20.0)
    zeta = np.array([0.1, 0.1, 0.3, 0.1, 0.1, 0.1])
    K_c, M_d, B_d = 20000.0, 5.0, 450.0
    K_v = np.full(6, 0.5)
    dut = derive_atjcm_gains(arm, Q, [], K_t, sigma, zeta, (2,), K_c, (M_d, B_d),
                             joint_damping=K_v)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, Q)
    J_V = plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, tool,
                                            np.zeros(3), plant.world_frame(),
                                            plant.world_frame())
    J = np.vstack((J_V[3:], J_V[:3]))                 # paper order [v; ω]
    J_inv = np.linalg.inv(J)
    Lambda = J_inv.T @ plant.CalcMassMatrix(context) @ J_inv
    np.testing.assert_allclose(dut.task_inertia, np.diag(Lambda), rtol=1e-9)
    k = K_t.copy()
    k[2] += K_c
    d = 2 * zeta * np.sqrt(k * np.diag(Lambda))
    w2 = k[2] / Lambda[2, 2]
    d[2] += K_t[2] * K_c * B_d / (M_d**2 * w2**2 + B_d**2 * w2)
    np.testing.assert_allclose(dut.task_damping, d, rtol=1e-9)
    np.testing.assert_allclose(dut.atjcm.task_damping, d, rtol=1e-9)
    np.testing.assert_allclose(dut.atjcm.K_v, K_v)
    np.testing.assert_allclose(
        dut.explicit_damping,
        (np.diag(J.T @ np.diag(d) @ J) + K_v) * 0.001 / np.diag(plant.CalcMassMatrix(context)),
        rtol=1e-9)
    np.testing.assert_allclose(0.5 * np.array(dut.atjcm.K_p) * sigma, K_t, rtol=1e-12)


def test_rediestro_s_task_damping_is_the_rule_s(arm):
    """The main scenario's task damping is the rule's at the contact posture (ζ 0.5 on
    the force axis up to 100 kN/m, 0.15 elsewhere: docs/contact.md), rounded to 1 (the
    closed loop it gives is checked by the modal analysis, docs/contact.md)."""
    from tjhic_drake.run.cli import DIAGRAMS_DIR
    from tjhic_drake.run.scenario import load_scenario

    scenario = load_scenario(DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml",
                             "simulation_surface_cleaning")
    contact = load_scenario(DIAGRAMS_DIR / "experiment_force_regulation.scenario.yaml")
    atjcm = scenario.controller.atjcm
    sigma = np.array(atjcm.sigma)
    zeta = np.full(7, 0.15)
    zeta[2] = 0.5
    dut = derive_atjcm_gains(arm, np.array(contact.initial_position),
                             scenario.controller.additional_tasks,
                             0.5 * np.array(atjcm.K_p) * sigma, sigma, zeta, (2,), 1e5,
                             joint_damping=atjcm.K_v)
    np.testing.assert_allclose(atjcm.task_damping, dut.task_damping, atol=0.5)


def test_the_cap_and_the_derived_joint_damping():
    """A target stiffness faster than the loop samples is capped at Λ_ii (0.7 / T)²
    (less the contact on a force axis), the others kept; ω_i T reported with the
    contact; K_v, when not given, is 2 · 0.02 · √(K_q,jj M_jj) with K_q = Jᵀ diag(K_t) J
    (Λ, J and M from the plant here)."""
    plant, tool = six_joint_arm()
    arm = ArmModel(plant, plant.CreateDefaultContext(), tool, np.full(6, 100.0))
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, Q)
    J_V = plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, tool,
                                            np.zeros(3), plant.world_frame(),
                                            plant.world_frame())
    J = np.vstack((J_V[3:], J_V[:3]))
    M = plant.CalcMassMatrix(context)
    Lambda = np.diag(np.linalg.inv(J @ np.linalg.solve(M, J.T)))
    T, K_c = 0.001, 2e4
    ceiling = Lambda * (0.7 / T) ** 2
    ceiling[2] -= K_c
    target = np.array([0.5, 0.5, 2.0, 0.5, 0.5, 2.0]) * ceiling  # axes 2, 5 too fast
    dut = derive_atjcm_gains(arm, Q, [], target, np.full(6, 20.0), 0.2, (2,), K_c,
                             control_period=T)
    np.testing.assert_array_equal(dut.capped, [False, False, True, False, False, True])
    np.testing.assert_allclose(dut.stiffness, np.minimum(target, ceiling), rtol=1e-9)
    np.testing.assert_allclose(dut.omega_T[[2, 5]], 0.7, rtol=1e-9)
    np.testing.assert_allclose(0.5 * np.array(dut.atjcm.K_p) * 20.0, dut.stiffness,
                               rtol=1e-12)
    K_q = np.diag(J.T @ np.diag(dut.stiffness) @ J)
    np.testing.assert_allclose(dut.atjcm.K_v, 2 * 0.02 * np.sqrt(K_q * np.diag(M)),
                               rtol=1e-9)
    assert dut.sigma_min == pytest.approx(np.linalg.svd(J, compute_uv=False)[-1])
