"""HICM (eqs. 1-5) against closed-form solutions of its impedance model."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from tjhic_drake.controller.ctgm import DESIRED, DESIRED_SIZE
from tjhic_drake.controller.hicm import HicmConfig, HybridImpedanceModule
from tjhic_drake.task_space import pose_parts, pose_vector, rotation_exp, rotation_log

T = 0.001
Z = 2  # the force-controlled axis in these tests
S_SURFACE = np.array([1.0, 1.0, 0.0, 1.0, 1.0, 1.0])
X0 = RigidTransform(RollPitchYaw(np.pi, 0.1, -0.2), [0.5, 0.1, 0.4])


def make_dut(config=HicmConfig(), period=T):
    dut = HybridImpedanceModule(config, period)
    context = dut.CreateDefaultContext()
    return dut, context


def fix_inputs(dut, context, X_d=X0, Xdot_d=np.zeros(6), Xddot_d=np.zeros(6),
               F_d=np.zeros(6), F_e=np.zeros(6), S=S_SURFACE, X=X0, Xdot=np.zeros(6)):
    # X, Xdot: the measured pose and velocity, as the FKM provides them (read at
    # initialization only).
    # X_d_next, Xdot_d_next: the CTGM's values one period ahead, which the HICM composes
    # its held reference with; equal to X_d, Xdot_d while those stand still.
    # The CTGM's signals arrive in one port, "desired" (ctgm.DESIRED_SIGNALS).
    desired = np.zeros(DESIRED_SIZE)
    for name, value in dict(X_d=pose_vector(X_d), Xdot_d=Xdot_d, Xddot_d=Xddot_d, F_d=F_d,
                            S=S, X_d_next=pose_vector(X_d), Xdot_d_next=Xdot_d).items():
        desired[DESIRED[name]] = value
    values = dict(desired=desired, F_e=F_e, X=pose_vector(X), Xdot=Xdot)
    for name, value in values.items():
        dut.GetInputPort(name).FixValue(context, value)


def set_desired(dut, context, name, value):
    """Changes one of the CTGM's signals in the HICM's fixed ``desired`` input."""
    desired = dut.GetInputPort("desired").Eval(context).copy()
    desired[DESIRED[name]] = value
    dut.GetInputPort("desired").FixValue(context, desired)


def step(dut, context):
    """One periodic update of the HICM, advancing time by its period."""
    context.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(context))
    context.SetTime(context.get_time() + dut.control_period)


def test_port_sizes():
    dut, _ = make_dut()
    sizes = {dut.get_input_port(i).get_name(): dut.get_input_port(i).size()
             for i in range(dut.num_input_ports())}
    assert sizes == dict(desired=60, F_e=6, X=12, Xdot=6)
    assert [dut.get_output_port(i).size() for i in range(dut.num_output_ports())] == [12, 6, 3]


def test_initialization_is_eq_5b():
    """X_r(0) = X(0), Ẋ_r(0) = Ẋ(0), even when X_d(0) differs from X(0)."""
    dut, context = make_dut()
    X = RigidTransform(RollPitchYaw(3.0, 0.2, -0.1), [0.45, 0.12, 0.41])
    Xdot = np.array([0.01, -0.02, 0.03, 0.1, -0.2, 0.05])
    fix_inputs(dut, context, X=X, Xdot=Xdot, Xdot_d=np.full(6, 0.3))
    dut.ExecuteInitializationEvents(context)
    p_r, R_r = pose_parts(dut.GetOutputPort("X_r").Eval(context))
    np.testing.assert_allclose(p_r, X.translation(), atol=1e-12)
    np.testing.assert_allclose(R_r, X.rotation().matrix(), atol=1e-12)
    np.testing.assert_allclose(dut.GetOutputPort("Xdot_r").Eval(context), Xdot, atol=1e-12)


def test_free_space_force_axis_approaches_at_F_d_over_B_d():
    """Eq. (2): F_e = 0, constant F_d on a force axis → ẋ_r → F_d / B_d, and the whole
    response equals the closed-form solution at the sample times (exact ZOH)."""
    M, B, F_d = 5.0, 450.0, -20.0
    dut, context = make_dut()
    F = np.zeros(6)
    F[Z] = F_d
    fix_inputs(dut, context, F_d=F)
    dut.ExecuteInitializationEvents(context)
    z0 = X0.translation()[Z]
    for k in range(1, 501):
        step(dut, context)
        t = k * T
        z_exact = z0 + F_d / B * (t - M / B * (1.0 - np.exp(-B * t / M)))
        zdot_exact = F_d / B * (1.0 - np.exp(-B * t / M))
        assert dut.GetOutputPort("X_r").Eval(context)[Z] == pytest.approx(z_exact, abs=1e-12)
        assert dut.GetOutputPort("Xdot_r").Eval(context)[Z] == pytest.approx(
            zdot_exact, abs=1e-12)
    assert zdot_exact == pytest.approx(F_d / B, rel=1e-12)  # 0.5 s ≫ M / B = 11 ms
    # The position axes did not move.
    np.testing.assert_allclose(dut.GetOutputPort("X_r").Eval(context)[[0, 1]],
                               X0.translation()[[0, 1]], atol=1e-15)


def spring_contact_force(z_r: float, surface: float, K_c: float) -> float:
    """F_e = −K_c (surface − z_r) below the surface (pressing down gives F_e < 0)."""
    return -K_c * (surface - z_r) if z_r < surface else 0.0


@pytest.mark.parametrize("period", [0.001, 0.0001])
def test_force_loop_on_a_spring_settles_at_F_d_like_the_analytic_second_order(period):
    """Closed loop with a spring environment (Table 1: M = 5, B = 450, K_c = 10000): zero
    steady-state force error, and the force follows the continuous second-order system
    M ẍ + B ẋ + K_c x = F_d (ω_n = √(K_c/M), ζ = B / (2√(K_c M))) to 1 % of F_d."""
    M, B, K_c, F_d = 5.0, 450.0, 10000.0, -20.0
    surface = X0.translation()[Z]  # contact starts at rest on the surface
    dut, context = make_dut(period=period)
    F = np.zeros(6)
    F[Z] = F_d
    fix_inputs(dut, context, F_d=F)
    dut.ExecuteInitializationEvents(context)
    omega = np.sqrt(K_c / M)
    zeta = B / (2.0 * np.sqrt(K_c * M))
    assert zeta > 1.0  # 1.006: overdamped, two real poles
    s1 = -omega * (zeta - np.sqrt(zeta**2 - 1.0))
    s2 = -omega * (zeta + np.sqrt(zeta**2 - 1.0))
    worst = 0.0
    steps = int(round(1.0 / period))
    for k in range(steps):
        z_r = dut.GetOutputPort("X_r").Eval(context)[Z]
        F_e = spring_contact_force(z_r, surface, K_c)
        t = k * period
        # x(t) − x_∞ for x(0) = 0, ẋ(0) = 0, x_∞ = F_d / K_c; F_e = K_c x.
        F_exact = F_d * (1.0 + (s2 * np.exp(s1 * t) - s1 * np.exp(s2 * t)) / (s1 - s2))
        worst = max(worst, abs(F_e - F_exact))
        fe = np.zeros(6)
        fe[Z] = F_e
        dut.GetInputPort("F_e").FixValue(context, fe)
        step(dut, context)
    assert worst < 0.01 * abs(F_d), worst
    assert F_e == pytest.approx(F_d, abs=1e-6)  # settled: no steady-state error


def test_position_axis_step_follows_the_impedance():
    """Eq. (3) with F_e = 0: after a step in X_d, X_r − X_d decays as the underdamped
    M ë + B ė + K e = 0 of Table 1's position row; exact at the sample times. The same
    holds for an orientation axis, on the angle of R_r R_dᵀ."""
    M, B, K = 477.0, 1100.0, 1100.0
    step_p = np.array([0.01, -0.02, 0.0])
    step_R = RotationMatrix.MakeXRotation(0.05)
    X_d = RigidTransform(step_R @ X0.rotation(), X0.translation() + step_p)
    dut, context = make_dut()
    fix_inputs(dut, context, X_d=X_d)
    dut.ExecuteInitializationEvents(context)
    omega = np.sqrt(K / M)
    zeta = B / (2.0 * np.sqrt(K * M))
    omega_d = omega * np.sqrt(1.0 - zeta**2)
    for k in range(1, 3001):
        step(dut, context)
        t = k * T
        decay = np.exp(-zeta * omega * t) * (np.cos(omega_d * t)
                                             + zeta * omega / omega_d * np.sin(omega_d * t))
        p_r, R_r = pose_parts(dut.GetOutputPort("X_r").Eval(context))
        np.testing.assert_allclose(p_r - X_d.translation(), -step_p * decay, atol=1e-12)
        deviation = rotation_log(R_r @ X_d.rotation().matrix().T)
        np.testing.assert_allclose(deviation, [-0.05 * decay, 0.0, 0.0], atol=1e-12)


def free_space_z(t, z0, F_d, M, B, v0=0.0):
    """Eq. (2)'s closed form on one axis: M z̈ + B ż = F_d from z(0) = z0, ż(0) = v0."""
    decay = np.exp(-B * t / M)
    v_inf = F_d / B
    return (z0 + v_inf * t + (v0 - v_inf) * M / B * (1.0 - decay),
            v_inf + (v0 - v_inf) * decay)


def test_force_axis_ignores_the_desired_motion_through_its_feed_forward():
    """On a force axis the feed-forward −M_d Ẍ_d − B_d Ẋ_d of u cancels X_d's own motion,
    so X_r obeys eq. (1) alone, M_d Ẍ_r + B_d Ẋ_r = F_d − F_e, whatever X_d does: here
    X_d descends along z at 30 mm/s while the reference, from rest, approaches at F_d / B_d
    exactly as if X_d stood still (closed form, 1e-12)."""
    M, B, F_d, speed = 5.0, 450.0, -20.0, -0.03
    dut, context = make_dut()
    F = np.zeros(6)
    F[Z] = F_d
    velocity = np.zeros(6)
    velocity[Z] = speed
    fix_inputs(dut, context, F_d=F, Xdot_d=velocity)
    dut.ExecuteInitializationEvents(context)
    z0 = X0.translation()[Z]
    for k in range(1, 301):
        X_d = RigidTransform(X0.rotation(), X0.translation() + [0.0, 0.0, speed * k * T])
        set_desired(dut, context, "X_d_next", pose_vector(X_d))
        step(dut, context)
        z, zdot = free_space_z(k * T, z0, F_d, M, B)
        assert dut.GetOutputPort("X_r").Eval(context)[Z] == pytest.approx(z, abs=1e-12)
        assert dut.GetOutputPort("Xdot_r").Eval(context)[Z] == pytest.approx(zdot, abs=1e-12)


def test_time_varying_selection_switches_between_eqs_1_and_3():
    """S_z = 1 for 0.2 s, then 0 until 0.5 s, then 1 again, with F_d = −20 N on z and
    F_e = 0. Position-controlled, the axis ignores F_d and X_r stays at X_d. Force-
    controlled, it approaches at F_d / B_d from rest (eq. 2, with the force row's M, B).
    Position-controlled again, the deviation Δ = z_r − z_d decays from the state the
    force phase left, as M ë + B ė + K e = 0 with the position row's gains. Each phase
    against its closed form at the sample times (1e-12)."""
    F_d = -20.0
    M_f, B_f = 5.0, 450.0
    M, B, K = 477.0, 1100.0, 1100.0
    dut, context = make_dut()
    F = np.zeros(6)
    F[Z] = F_d
    S_position = np.ones(6)
    fix_inputs(dut, context, F_d=F, S=S_position)
    dut.ExecuteInitializationEvents(context)
    z0 = X0.translation()[Z]
    switch_1, switch_2 = 200, 500
    for k in range(1, 1001):
        set_desired(dut, context, "S", S_SURFACE if switch_1 <= k - 1 < switch_2
                    else S_position)
        step(dut, context)
        z_r = dut.GetOutputPort("X_r").Eval(context)[Z]
        zdot_r = dut.GetOutputPort("Xdot_r").Eval(context)[Z]
        if k <= switch_1:
            expected = (z0, 0.0)
        elif k <= switch_2:
            expected = free_space_z((k - switch_1) * T, z0, F_d, M_f, B_f)
        else:
            e0, edot0 = free_space_z((switch_2 - switch_1) * T, z0, F_d, M_f, B_f)
            expected = _damped(e0 - z0, edot0, (k - switch_2) * T, M, B, K)
            expected = (z0 + expected[0], expected[1])
        assert (z_r, zdot_r) == (pytest.approx(expected[0], abs=1e-12),
                                 pytest.approx(expected[1], abs=1e-12)), k
    assert e0 - z0 < -0.01   # the force phase did move the reference (12.8 mm)


def _damped(e0, edot0, t, M, B, K):
    """(e, ė) of M ë + B ė + K e = 0 from (e0, ė0), underdamped."""
    omega = np.sqrt(K / M)
    zeta = B / (2.0 * np.sqrt(K * M))
    assert zeta < 1.0
    sigma, omega_d = zeta * omega, omega * np.sqrt(1.0 - zeta**2)
    c1, c2 = e0, (edot0 + sigma * e0) / omega_d
    decay = np.exp(-sigma * t)
    cos, sin = np.cos(omega_d * t), np.sin(omega_d * t)
    e = decay * (c1 * cos + c2 * sin)
    edot = decay * ((-sigma * c1 + omega_d * c2) * cos + (-sigma * c2 - omega_d * c1) * sin)
    return e, edot


def test_force_travel_limit_stops_the_reference_when_there_is_no_contact():
    """In free space the force axis reference moves at F_d / B_d without end (eq. 2);
    with force_travel_limit L it stops at X_d − L (at rest) and stays there."""
    F = np.zeros(6)
    F[Z] = -20.0
    ends = {}
    for limit in (0.0, 0.05):
        dut, context = make_dut(HicmConfig(force_travel_limit=limit))
        fix_inputs(dut, context, F_d=F)
        dut.ExecuteInitializationEvents(context)
        for _ in range(3000):  # 3 s at 44 mm/s would be 0.13 m
            step(dut, context)
        ends[limit] = (dut.GetOutputPort("X_r").Eval(context)[Z] - X0.translation()[Z],
                       dut.GetOutputPort("Xdot_r").Eval(context)[Z])
    assert ends[0.0][0] == pytest.approx(-20.0 / 450.0 * 3.0, abs=2e-3)
    assert ends[0.05] == (pytest.approx(-0.05, abs=1e-15), 0.0)


def test_task_frame_axes_are_the_surface_s():
    """With the task frame C tilted 20° about x and S = [1 1 0 1 1 1] on C's axes, F_d
    along C's z: in free space X_r approaches along R_WC z at F_d / B_d (eq. 2's closed
    form, now on C's z), and does not move along C's x and y."""
    M, B, F_d = 5.0, 450.0, -20.0
    R_WC = RotationMatrix.MakeXRotation(np.radians(20.0))
    dut = HybridImpedanceModule(HicmConfig(), T, R_WC=R_WC)
    context = dut.CreateDefaultContext()
    F = np.zeros(6)
    F[:3] = F_d * R_WC.matrix()[:, 2]                        # F_d in W, along n = C z
    fix_inputs(dut, context, F_d=F)
    dut.ExecuteInitializationEvents(context)
    for _ in range(300):
        step(dut, context)
    p_r_C = R_WC.matrix().T @ (dut.GetOutputPort("X_r").Eval(context)[:3]
                               - X0.translation())
    z, _ = free_space_z(300 * T, 0.0, F_d, M, B)
    np.testing.assert_allclose(p_r_C, [0.0, 0.0, z], atol=1e-12)


def test_orientation_is_composed_while_R_d_turns():
    """R_d turns at ω_d = 0.5 rad/s about a fixed axis while a constant moment τ_e acts
    on the (position-controlled) orientation axes. The reference is R_r = exp([Δ_o]×) R_d
    with Δ_o the closed-form step response of M Δ̈ + B Δ̇ + K Δ = −τ_e; and its reported
    angular velocity is that of R_r: integrating Ṙ = [ω_r]× R from R_r(0) with the
    HICM's own Ẋ_r (T = 0.1 ms, trapezoidal) lands on the reported R_r after 2 s to
    1e-6 rad (adding Δ̇_o to ω_d instead is off by 2.3e-4 rad)."""
    M, B, K = 477.0, 1100.0, 1100.0
    period, steps = 1e-4, 20000
    omega_d = 0.5 * np.array([0.0, 0.6, 0.8])
    tau_e = np.array([0.0, 0.0, 0.0, 0.4, -0.3, 0.2])         # N·m, F_e's moment rows
    dut = HybridImpedanceModule(HicmConfig(), period)
    context = dut.CreateDefaultContext()
    Xdot_d = np.concatenate((np.zeros(3), omega_d))
    fix_inputs(dut, context, Xdot_d=Xdot_d, F_e=tau_e, Xdot=Xdot_d)
    dut.ExecuteInitializationEvents(context)

    def R_d_at(t):
        return rotation_exp(omega_d * t) @ X0.rotation().matrix()

    R_int = pose_parts(dut.GetOutputPort("X_r").Eval(context))[1]
    omega_prev = dut.GetOutputPort("Xdot_r").Eval(context)[3:]
    for k in range(1, steps + 1):
        set_desired(dut, context, "X_d_next", pose_vector(RigidTransform(
            RotationMatrix(R_d_at(k * period)), X0.translation())))
        step(dut, context)
        omega = dut.GetOutputPort("Xdot_r").Eval(context)[3:]
        R_int = rotation_exp(0.5 * period * (omega + omega_prev)) @ R_int
        omega_prev = omega
    t = steps * period
    omega_n, zeta = np.sqrt(K / M), B / (2.0 * np.sqrt(K * M))
    omega_dd = omega_n * np.sqrt(1.0 - zeta**2)
    decay = np.exp(-zeta * omega_n * t) * (np.cos(omega_dd * t)
                                           + zeta * omega_n / omega_dd * np.sin(omega_dd * t))
    delta = -tau_e[3:] / K * (1.0 - decay)
    R_r = pose_parts(dut.GetOutputPort("X_r").Eval(context))[1]
    np.testing.assert_allclose(R_r, rotation_exp(delta) @ R_d_at(t), atol=1e-9)
    assert np.linalg.norm(rotation_log(R_int @ R_r.T)) < 1e-6
    assert np.linalg.norm(delta) > 2e-4          # the deviation is not negligible


@pytest.mark.parametrize("scale", [0.0, 1e-6, 1e-3, 0.5, 2.5])
def test_left_jacobian_is_the_derivative_of_exp(scale):
    """d/dt exp([w + t ẇ]×) at t = 0 equals [J_l(w) ẇ]× exp([w]×): against a central
    difference of Drake's AngleAxis (h = 1e-6, to 1e-8), across and inside the series
    branch (|w| < 1e-4)."""
    from pydrake.common.eigen_geometry import AngleAxis

    from tjhic_drake.task_space import left_jacobian

    def exp(v):
        angle = np.linalg.norm(v)
        return np.eye(3) if angle == 0 else RotationMatrix(
            AngleAxis(angle, v / angle)).matrix()

    rng = np.random.default_rng(7)
    for _ in range(5):
        w, w_dot = scale * rng.normal(size=3), rng.normal(size=3)
        h = 1e-6
        derivative = (exp(w + h * w_dot) - exp(w - h * w_dot)) / (2 * h)
        omega = left_jacobian(w) @ w_dot
        skew = np.array(((0, -omega[2], omega[1]), (omega[2], 0, -omega[0]),
                         (-omega[1], omega[0], 0)))
        np.testing.assert_allclose(derivative, skew @ exp(w), atol=1e-8)


def _press_on_spring(config, K_c, F_d, seconds, period=T, surface_moves_away_at=None):
    """The force axis pressing on a spring surface at rest under the pad, with the
    measured pose following the reference (a stiff inner loop): X = X_r each tick.
    Returns the HICM, its context and the (t, F_e) history."""
    surface = X0.translation()[Z]
    dut, context = make_dut(config, period)
    F = np.zeros(6)
    F[Z] = F_d
    fix_inputs(dut, context, F_d=F)
    dut.ExecuteInitializationEvents(context)
    history = []
    for k in range(int(round(seconds / period))):
        t = k * period
        X_r = dut.GetOutputPort("X_r").Eval(context)
        top = surface if surface_moves_away_at is None or t < surface_moves_away_at \
            else surface - 1.0
        fe = np.zeros(6)
        fe[Z] = spring_contact_force(X_r[Z], top, K_c)
        dut.GetInputPort("F_e").FixValue(context, fe)
        dut.GetInputPort("X").FixValue(context, X_r)
        history.append((t, fe[Z]))
        step(dut, context)
    return dut, context, np.array(history)


def _contact_state(dut, context):
    estimate = dut.contact_estimate(context)
    return estimate["touched"], estimate["p0"], estimate["F0"], estimate["k"]


def test_the_contact_damping_schedule_reads_the_spring_and_lowers_B_d_in_proportion():
    """On a linear spring of 3 kN/m the estimate (force against penetration since
    touchdown) is the spring's stiffness to 1e-9; B_d becomes B_force · k̂ / 8 kN/m, and
    one update is then the exact zero-order hold of M Δ̈ + B_d Δ̇ = u with that damper
    (Drake's DiscreteTimeApproximation); the force still settles at F_d exactly, faster
    than with Table 1's B_d (the slow pole k / B_d)."""
    from pydrake.systems.analysis import DiscreteTimeApproximation
    from pydrake.systems.primitives import LinearSystem

    from tjhic_drake.controller.hicm import force_damping_factor

    M, B, K_c, F_d = 5.0, 450.0, 3000.0, -30.0
    config = HicmConfig()
    dut, context, history = _press_on_spring(config, K_c, F_d, 1.5)
    touched, _, _, k = _contact_state(dut, context)
    assert touched[Z] == 1.0 and k[Z] == pytest.approx(K_c, rel=1e-9)
    B_c = B * force_damping_factor(k[Z], config.force_damping_below)
    assert B_c == pytest.approx(B * K_c / 8000.0, rel=1e-9)

    # one update against the exact hold of (M, B_c), from this state and input
    deviation = context.get_discrete_state(0).value().copy()
    F_e = dut.GetInputPort("F_e").Eval(context)[Z]
    u = F_d - F_e
    A = np.array(((0.0, 1.0), (0.0, -B_c / M)))
    hold = DiscreteTimeApproximation(LinearSystem(
        A, np.array(((0.0,), (1.0 / M,))), np.zeros((1, 2)), np.zeros((1, 1))), T)
    expected = hold.A() @ deviation[[Z, 6 + Z]] + hold.B()[:, 0] * u
    step(dut, context)
    np.testing.assert_allclose(context.get_discrete_state(0).value()[[Z, 6 + Z]],
                               expected, rtol=1e-9, atol=1e-15)

    # settles at F_d, within 1 % sooner than Table 1's damper does
    def within_one_percent(h):
        outside = np.nonzero(np.abs(h[:, 1] - F_d) > 0.01 * abs(F_d))[0]
        return h[outside[-1] + 1, 0]
    _, _, table_1 = _press_on_spring(HicmConfig(force_damping_below=0.0), K_c, F_d, 1.5)
    assert history[-1, 1] == pytest.approx(F_d, abs=1e-4)
    assert within_one_percent(history) < 0.6 * within_one_percent(table_1)


def test_on_a_surface_stiffer_than_the_schedule_s_knee_the_update_is_table_1_s_exactly():
    """On 20 kN/m (above force_damping_below) the estimate is made, but B_d stays
    B_force: every update equals the unscheduled HICM's bit for bit."""
    scheduled, c1, h1 = _press_on_spring(HicmConfig(), 20000.0, -20.0, 0.5)
    _, c2, h2 = _press_on_spring(HicmConfig(force_damping_below=0.0), 20000.0, -20.0, 0.5)
    assert _contact_state(scheduled, c1)[3][Z] == pytest.approx(20000.0, rel=1e-9)
    assert np.array_equal(h1, h2)
    assert np.array_equal(c1.get_discrete_state(0).value(), c2.get_discrete_state(0).value())


def test_contact_lost_forgets_the_estimate_and_gives_back_table_1_s_damper():
    """When the surface drops away (F_e = 0) the estimate is forgotten and the free-space
    approach is eq. (2)'s with Table 1's B_d again: the reference's speed returns to
    F_d / B_force."""
    dut, context, _ = _press_on_spring(HicmConfig(), 3000.0, -30.0, 2.0,
                                       surface_moves_away_at=1.0)
    touched, p0, F0, k = _contact_state(dut, context)
    assert touched[Z] == 0.0 and k[Z] == 0.0 and p0[Z] == 0.0 and F0[Z] == 0.0
    assert dut.GetOutputPort("Xdot_r").Eval(context)[Z] == pytest.approx(-30.0 / 450.0,
                                                                         rel=1e-9)
