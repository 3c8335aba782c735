"""The baseline controllers (tjhic_drake/baselines), each tested like a paper module:
its law against an independent computation from MultibodyPlant calls made here, and
each run past first contact in the controller's slot."""

import io

import dataclasses as dc

import numpy as np
import pytest
from pydrake.math import RotationMatrix
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import DiagramBuilder

from tjhic_drake.baselines.baseline_config import (
    CartesianImpedanceConfig,
    OperationalSpaceConfig,
    RaibertCraigConfig,
    resolve_targets,
)
from tjhic_drake.baselines.cartesian_impedance import CartesianImpedanceController
from tjhic_drake.baselines.operational_space import OperationalSpaceController
from tjhic_drake.baselines.raibert_craig import RaibertCraigController
from tjhic_drake.controller.fkm import ForwardKinematicsModule
from tjhic_drake.errors import ConfigurationError
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import execute_run, task_frame
from tjhic_drake.run.gains import resolve_gains
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.task_space import orientation_error

MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"
S = np.array([1.0, 1.0, 0.0, 1.0, 1.0, 1.0])
F_D = np.array([0.0, 0.0, -20.0, 0.0, 0.0, 0.0])
F_E = np.array([0.3, -0.2, -14.0, 0.01, 0.0, -0.02])


@pytest.fixture(scope="module")
def setup():
    """(the main scenario, with its controller's gains resolved as a run resolves them:
    derived for 1 kHz; the controller's model of the arm)."""
    scenario = load_scenario(MAIN, "simulation_surface_cleaning")
    arm = scenario.arm_model()
    controller = resolve_gains(scenario, arm, task_frame(scenario, arm)).controller
    return dc.replace(scenario, controller=controller), arm


def law_at(setup, law, seed=0):
    """The law on FKM at a random state near the start, with a plan 2 mm and a few mrad
    off it; returns (the law's τ, its ArmState, its Plan, its gains) and the plant
    quantities computed here: (M, c, g, J, J̇q̇, q, v)."""
    scenario, arm = setup
    builder = DiagramBuilder()
    fkm = builder.AddSystem(ForwardKinematicsModule(
        arm.plant, arm.end_effector_frame, scenario.controller.additional_tasks, arm.context,
        compiled=False))
    law = builder.AddSystem(law)
    builder.Connect(fkm.GetOutputPort("kinematics"), law.GetInputPort("kinematics"))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    rng = np.random.default_rng(seed)
    q = np.array(scenario.initial_position) + rng.uniform(-0.1, 0.1, 7)
    v = rng.uniform(-0.3, 0.3, 7)
    fkm.GetInputPort("state").FixValue(fkm.GetMyContextFromRoot(context),
                                       np.concatenate((q, v)))
    X = fkm.GetOutputPort("X").Eval(fkm.GetMyContextFromRoot(context))
    X_d = X.copy()
    X_d[:3] += [0.002, -0.001, 0.003]
    law_context = law.GetMyContextFromRoot(context)
    for name, value in (("X_d", X_d), ("Xdot_d", [0.01, 0.0, 0.0, 0.0, 0.0, 0.02]),
                        ("Xddot_d", [0.1, 0.0, 0.0, 0.0, 0.0, 0.0]), ("F_d", F_D),
                        ("S", S), ("z_d", [0.01]), ("F_e", F_E)):
        law.GetInputPort(name).FixValue(law_context, np.asarray(value, dtype=float))
    state, plan = law.arm_state(law_context), law.plan(law_context)
    gains = law.initialize_gains(state, plan)
    plant_context = arm.context.Clone()
    arm.plant.SetPositionsAndVelocities(plant_context, np.concatenate((q, v)))
    W = arm.plant.world_frame()
    J_V = arm.plant.CalcJacobianSpatialVelocity(plant_context, JacobianWrtVariable.kV,
                                                arm.end_effector_frame, np.zeros(3), W, W)
    bias = arm.plant.CalcBiasSpatialAcceleration(plant_context, JacobianWrtVariable.kV,
                                                 arm.end_effector_frame, np.zeros(3), W, W)
    plant = dict(M=arm.plant.CalcMassMatrix(plant_context),
                 c=arm.plant.CalcBiasTerm(plant_context),
                 g=-arm.plant.CalcGravityGeneralizedForces(plant_context),
                 J=np.vstack((J_V[3:], J_V[:3])),
                 Jdot_v=np.concatenate((bias.translational(), bias.rotational())),
                 q=q, v=v, X=X, X_d=X_d)
    return law, state, plan, gains, plant


def test_osc_realizes_the_commanded_task_acceleration(setup):
    """Khatib's law: with τ applied, the task acceleration J M⁻¹ (τ − c − g + K_v q̇) + J̇q̇
    (MultibodyPlant's M, c, g, J, J̇q̇) is Ω a + Λ⁻¹ F_f, a = Ẍ_d + K_p e + K_d ė on the
    motion axes: the decoupling that defines OSC (the posture's torque adds none)."""
    scenario, arm = setup
    config = OperationalSpaceConfig()
    targets = resolve_targets(config.targets, scenario.controller)
    law, state, plan, gains, p = law_at(setup, OperationalSpaceController(
        arm, config, targets, 1, 0.001, RotationMatrix()))
    integral = np.array([0.0, 0.0, 0.4, 0.0, 0.0, 0.0])
    tau, states = law.law(state, plan, gains, {"force_integral": integral})
    M, J = p["M"], p["J"]
    acceleration = J @ np.linalg.solve(M, tau - p["c"] - p["g"] + targets.joint_damping
                                       * p["v"]) + p["Jdot_v"]
    e = np.concatenate((p["X_d"][:3] - p["X"][:3], orientation_error(p["X_d"], p["X"])))
    e_dot = plan.Xdot_d - J @ p["v"]
    a = S * (plan.Xddot_d + gains["K_p"] * e + gains["K_d"] * e_dot)
    # The integral advances by T (F_d − F_e) on the force axis in contact (|F_e| > 0.5 N).
    integral_next = integral + (1 - S) * (F_D - F_E) * 0.001
    np.testing.assert_allclose(states["force_integral"], integral_next, atol=1e-15)
    F_f = (1 - S) * (F_D + 0.5 * (F_D - F_E) + 2.0 * integral_next
                     - targets.force_damping * (J @ p["v"]))
    Lambda = np.linalg.inv(J @ np.linalg.solve(M, J.T))
    np.testing.assert_allclose(acceleration, a + np.linalg.solve(Lambda, F_f),
                               rtol=1e-7, atol=1e-7)
    # The gains: K_p = K_t / Λ_ii, K_d = d / Λ_ii at the posture (TJ-HIC's K_t and the
    # diagonal of its task damping).
    atjcm = scenario.controller.atjcm
    K_t = 0.5 * np.array(atjcm.K_p[:6]) * atjcm.sigma[:6]
    np.testing.assert_allclose(gains["K_p"], K_t / np.diag(Lambda), rtol=1e-9)
    np.testing.assert_allclose(gains["K_d"], np.diag(
        np.array(atjcm.task_damping_matrix))[:6] / np.diag(Lambda), rtol=1e-9)


@pytest.mark.parametrize("with_force_feedback", [False, True])
def test_impedance_is_a_spring_damper_wrench_through_the_transpose_jacobian(
        setup, with_force_feedback):
    """τ − c − g + K_v q̇ = J_eᵀ F + N τ_posture with F = Ω (K e + D Ω ė) + Ω̄ (F_d +
    K_f (F_d − F_e) + K_f,i ∫(F_d − F_e) − B_d Ẋ), D TJ-HIC's whole task damping
    matrix: the wrench recovered from τ (least squares on J_eᵀ, the posture's part
    removed by N, whose torque gives no task acceleration) is the closed form's; the
    force feedback (the comparison's 0.5 and 2 /s) only with the option on."""
    scenario, arm = setup
    config = CartesianImpedanceConfig(force_gain=[0.5] * 6, force_integral=[2.0] * 6) \
        if with_force_feedback else CartesianImpedanceConfig()
    targets = resolve_targets(config.targets, scenario.controller)
    law, state, plan, gains, p = law_at(setup, CartesianImpedanceController(
        arm, targets, 1, 0.001, RotationMatrix(), config), seed=1)
    integral = np.array([0.0, 0.0, 0.4, 0.0, 0.0, 0.0])
    tau, states = law.law(state, plan, gains, {"force_integral": integral})
    M, J = p["M"], p["J"]
    e = np.concatenate((p["X_d"][:3] - p["X"][:3], orientation_error(p["X_d"], p["X"])))
    Xdot = J @ p["v"]
    D = np.array(scenario.controller.atjcm.task_damping_matrix)[:6, :6]
    force = F_D - targets.force_damping * Xdot
    if with_force_feedback:
        integral = integral + (1 - S) * (F_D - F_E) * 0.001
        force = force + 0.5 * (F_D - F_E) + 2.0 * integral
    np.testing.assert_allclose(states["force_integral"], integral, atol=1e-15)
    F = S * (gains["K"] * e + D @ (S * (plan.Xdot_d - Xdot))) + (1 - S) * force
    rest = tau - p["c"] - p["g"] + targets.joint_damping * p["v"] - J.T @ F
    # What is left is a null-space torque: it produces no task acceleration.
    np.testing.assert_allclose(J @ np.linalg.solve(M, rest), 0.0, atol=1e-9)
    assert np.linalg.norm(rest) > 1e-3                       # the posture task is there
    np.testing.assert_allclose(gains["K"], 0.5 * np.array(
        scenario.controller.atjcm.K_p[:6]) * scenario.controller.atjcm.sigma[:6])


def test_raibert_craig_resolves_rates_and_servos_the_joints(setup):
    """The commanded joint rate q̇_cmd = (q_cmd − q_cmd,0) / T gives, through J (the
    plant's), the resolved-rate task velocity on the position axes, Ẋ_d + K_ik e, and on
    the force axis the admittance (F_d − F_e)(1 + k_i T) / B_d, to the damped
    pseudo-inverse's λ²; τ is the joint PD on (q_cmd, q̇_cmd) plus g(q)."""
    scenario, arm = setup
    config = RaibertCraigConfig(pseudo_inverse_damping=1e-4)
    B_d = np.array(scenario.controller.hicm.B_force)
    law, state, plan, gains, p = law_at(setup, RaibertCraigController(
        arm, config, B_d, 1, 0.001, RotationMatrix()), seed=2)
    q_cmd0 = p["q"] + 0.001
    tau, states = law.law(state, plan, gains, {"q_cmd": q_cmd0,
                                               "force_integral": np.zeros(6)})
    qdot_cmd = (states["q_cmd"] - q_cmd0) / 0.001
    e = np.concatenate((p["X_d"][:3] - p["X"][:3], orientation_error(p["X_d"], p["X"])))
    v_cmd = S * (plan.Xdot_d + 20.0 * e) + (1 - S) * (F_D - F_E) * (1 + 2.0 * 0.001) / B_d
    np.testing.assert_allclose(p["J"] @ qdot_cmd, v_cmd, atol=1e-6)
    M = np.diag(p["M"])
    np.testing.assert_allclose(gains["K_q"], M * 120.0 ** 2)
    np.testing.assert_allclose(tau, gains["K_q"] * (states["q_cmd"] - p["q"])
                               + gains["D_q"] * (qdot_cmd - p["v"]) + p["g"], rtol=1e-9)


@pytest.mark.parametrize("kind", ["raibert_craig", "osc", "impedance"])
def test_each_kind_runs_past_first_contact(kind, tmp_path):
    """The sliding experiment's first 6 s (contact near 1-2 s) with each kind in the
    slot: it completes, touches the table and holds the force within 5 % of F_d."""
    scenario = load_scenario(DIAGRAMS_DIR / "experiment_surface_cleaning.scenario.yaml",
                             "experiment_surface_cleaning",
                             f"{{controller: {{kind: {kind}}}, simulation_duration: 6.0, "
                             "visualization: {enabled: false}}")
    metrics = execute_run(scenario, tmp_path, progress=False, stream=io.StringIO())
    assert metrics["status"] == "completed", metrics["reason"]
    assert metrics["contact_time_s"] is not None and metrics["contact_time_s"] < 4.0
    from tjhic_drake.run.signal_log import load_log
    log, _ = load_log(tmp_path / "log.npz")
    last = log["t"] > 5.5
    assert np.mean(log["f_contact"][last, 2]) == pytest.approx(-20.0, rel=0.05)
    assert "X_r" not in log                         # no HICM in a baseline


@pytest.mark.parametrize("text,words", [
    ("{controller: {kind: pid}}", ["controller.kind", "pid", "tjhic"]),
    ("{controller: {osc: {force_gain: [1, 1, 1, 1, 1, 1]}}}",
     ["controller.osc", "kind is 'tjhic'", "kind: osc"]),
    ("{controller: {kind: impedance, raibert_craig: {ik_gain: [1, 1, 1, 1, 1, 1]}}}",
     ["controller.raibert_craig", "kind is 'impedance'"]),
    ("{controller: {kind: osc, osc: {force_gain: [1, 1]}}}", ["controller.osc.force_gain"]),
])
def test_a_bad_kind_or_section_is_one_named_line(text, words):
    with pytest.raises(ConfigurationError) as error:
        load_scenario(MAIN, "simulation_surface_cleaning", text)
    for word in words:
        assert word in str(error.value), (word, str(error.value))
