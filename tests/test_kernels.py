"""The compiled per-tick kernels (tjhic_drake/kernels.py) against Drake's own math, one
kernel at a time, over random inputs (the serial chain's kinematics: test_serial_chain.py).

Each is compared with an independent computation: Drake's RotationMatrix, AngleAxis,
RollPitchYaw and SpatialForce, a central finite difference, or numpy's linear algebra.
Tolerances are a few ulps of the quantities involved (1e-12 on unit-size numbers), or
the finite difference's truncation error where one is used.
"""

import numpy as np
import pytest
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialForce

from tjhic_drake import kernels

RNG = np.random.default_rng(20261217)


def random_rotation() -> RotationMatrix:
    return RotationMatrix(RollPitchYaw(RNG.uniform(-np.pi, np.pi, 3)))


def pose12(R: RotationMatrix, p) -> np.ndarray:
    """[p; n; s; a], R column by column (tjhic_drake.task_space)."""
    return np.concatenate((p, R.matrix().T.reshape(-1)))


@pytest.mark.parametrize("angle", [0.0, 1e-7, 1e-3, 0.5, 2.0, 3.1])
def test_rotation_exp_is_drake_s_angle_axis_rotation(angle):
    """exp([θ k]×) = RotationMatrix(AngleAxis(θ, k)), on both sides of the series'
    switch at θ = 1e-4."""
    for _ in range(20):
        k = RNG.normal(size=3)
        k /= np.linalg.norm(k)
        expected = RotationMatrix(AngleAxis(angle, k)).matrix()
        np.testing.assert_allclose(kernels.rotation_exp(angle * k), expected, atol=1e-14)


@pytest.mark.parametrize("scale", [1e-6, 0.3, 2.5])
def test_left_jacobian_is_the_derivative_of_drake_s_exponential(scale):
    """d/dt exp([w]×) = [J_l(w) ẇ]× exp([w]×): J_l(w) ẇ against the angular velocity
    of Drake's R(t) = RotationMatrix(AngleAxis(w(t))), by a central difference
    (h = 1e-6: error O(h²) ≈ 1e-12)."""
    h = 1e-6
    for _ in range(20):
        w, w_dot = scale * RNG.normal(size=3), RNG.normal(size=3)

        def R(t):
            v = w + t * w_dot
            angle = np.linalg.norm(v)
            return RotationMatrix(AngleAxis(angle, v / angle)).matrix()

        R_dot = (R(h) - R(-h)) / (2 * h)
        skew = R_dot @ R(0.0).T
        omega = np.array((skew[2, 1], skew[0, 2], skew[1, 0]))
        np.testing.assert_allclose(kernels.left_jacobian(w) @ w_dot, omega, atol=1e-7)


def test_orientation_error_is_sin_theta_k_of_drake_s_relative_rotation():
    """e_o(R_d, R) = sin θ k, θ k the angle-axis of R_d Rᵀ (Drake's ToAngleAxis)."""
    for _ in range(50):
        R, R_d = random_rotation(), random_rotation()
        out = np.zeros(6)
        kernels.orientation_error(pose12(R_d, np.zeros(3)), pose12(R, np.zeros(3)), out, 3)
        aa = (R_d @ R.inverse()).ToAngleAxis()
        np.testing.assert_allclose(out[3:], np.sin(aa.angle()) * aa.axis(), atol=1e-12)
        assert not out[:3].any()


def test_compose_reference_composes_with_drake_s_rotations():
    """p_r = p_d + Δ_p, R_r = exp([Δ_o]×) R_d (Drake's product of RotationMatrix), and
    ω_r the angular velocity of that product when Δ_o and R_d move (central
    difference of Drake's rotations)."""
    h = 1e-6
    for _ in range(20):
        delta, delta_dot = RNG.normal(size=6) * 0.5, RNG.normal(size=6)
        R_d, p_d = random_rotation(), RNG.normal(size=3)
        xdot_d = RNG.normal(size=6)
        X_r, Xdot_r = np.empty(12), np.empty(6)
        kernels.compose_reference(delta, delta_dot, pose12(R_d, p_d), xdot_d, X_r, Xdot_r)

        def R_r(t):
            v = delta[3:] + t * delta_dot[3:]
            E = RotationMatrix(AngleAxis(np.linalg.norm(v), v / np.linalg.norm(v)))
            w = xdot_d[3:] * t             # R_d(t) = exp([ω_d t]×) R_d
            turn = np.linalg.norm(w)
            Rd_t = (RotationMatrix(AngleAxis(turn, w / turn)) if turn else
                    RotationMatrix()) @ R_d
            return (E @ Rd_t).matrix()

        np.testing.assert_allclose(X_r, pose12(RotationMatrix(R_r(0.0)), p_d + delta[:3]),
                                   atol=1e-12)
        np.testing.assert_allclose(Xdot_r[:3], xdot_d[:3] + delta_dot[:3], atol=1e-14)
        skew = (R_r(h) - R_r(-h)) / (2 * h) @ R_r(0.0).T
        np.testing.assert_allclose(Xdot_r[3:], (skew[2, 1], skew[0, 2], skew[1, 0]),
                                   atol=1e-7)


def test_wrist_wrench_is_drake_s_spatial_force_rotated_and_shifted():
    """F_e = (F_S rotated by R_WS = R_WB R_BS, shifted from S to E) + (m g at C, shifted
    to E), with Drake's SpatialForce.Rotate and Shift; the paper's order [f; τ]."""
    for _ in range(50):
        R_WB, R_BS = random_rotation(), random_rotation()
        f_S, tau_S = RNG.normal(size=3), RNG.normal(size=3)
        p_SE_B, p_EC_B = RNG.normal(size=3) * 0.1, RNG.normal(size=3) * 0.1
        weight = np.array((0.0, 0.0, -9.81 * RNG.uniform(0.1, 2.0)))
        F_e = np.empty(6)
        kernels.wrist_wrench(R_WB.matrix(), R_BS.matrix(), f_S, tau_S, p_SE_B, p_EC_B,
                             weight, F_e)
        R_WS = R_WB @ R_BS
        arm = SpatialForce(tau_S, f_S).Rotate(R_WS).Shift(R_WB @ p_SE_B)   # S → E, in W
        gravity = SpatialForce(np.zeros(3), weight).Shift(-(R_WB @ p_EC_B))  # C → E
        total = arm.get_coeffs() + gravity.get_coeffs()                  # [τ; f]
        np.testing.assert_allclose(F_e, np.concatenate((total[3:], total[:3])), atol=1e-12)


def test_transpose_jacobian_torque_is_equation_12_in_numpy():
    """τ = Jᵀ (∇U + D (Ẏ_r − J q̇)) − K_v q̇ − τ_g, with and without D (empty: none)."""
    n = 7
    for D in (np.zeros((0, 0)), RNG.normal(size=(n, n))):
        J, wrench, v = RNG.normal(size=(n, n)), RNG.normal(size=n), RNG.normal(size=n)
        K_v, tau_g, Ydot_r = RNG.uniform(0, 5, n), RNG.normal(size=n), RNG.normal(size=n)
        tau = np.empty(n)
        assert kernels.transpose_jacobian_torque(J, wrench, v, K_v, tau_g, Ydot_r, D, tau)
        damping = D @ (Ydot_r - J @ v) if D.size else 0.0
        np.testing.assert_allclose(tau, J.T @ (wrench + damping) - K_v * v - tau_g,
                                   atol=1e-12)


def test_within_safety_limits_is_every_limit_in_numpy():
    """The safety layer's compiled fast path against the five limits written with numpy
    (hardware.safety_layer's docstring), on commands and states placed on both sides of
    each limit one at a time, and a NaN in each input."""
    n = 7
    torque, rate, velocity, force = RNG.uniform(5, 50, n), 0.8, RNG.uniform(1, 3, n), 60.0
    lower, upper = -RNG.uniform(1, 3, n), RNG.uniform(1, 3, n)

    def numpy_within(tau, previous, x, wrench):
        q, v = x[:n], x[n:]
        return bool(np.all(np.abs(tau) <= torque) and np.all(np.abs(tau - previous) <= rate)
                    and np.all((q >= lower) & (q <= upper)) and np.all(np.abs(v) <= velocity)
                    and np.linalg.norm(wrench[:3]) <= force)

    cases = 0
    for _ in range(200):
        tau = RNG.uniform(-0.9, 0.9, n) * torque
        previous = tau + RNG.uniform(-0.9, 0.9, n) * rate
        x = np.concatenate((RNG.uniform(0.1, 0.9, n) * (upper - lower) + lower,
                            RNG.uniform(-0.9, 0.9, n) * velocity))
        wrench = np.concatenate((RNG.normal(size=3) * 20, RNG.normal(size=3)))
        j, which = RNG.integers(n), RNG.integers(6)
        if which == 0:
            tau[j] = np.sign(RNG.normal()) * torque[j] * RNG.uniform(0.95, 1.05)
        elif which == 1:
            previous[j] = tau[j] + rate * RNG.uniform(0.95, 1.05)
        elif which == 2:
            x[j] = upper[j] * RNG.uniform(0.95, 1.05)
        elif which == 3:
            x[n + j] = -velocity[j] * RNG.uniform(0.95, 1.05)
        elif which == 4:
            wrench[:3] *= force * RNG.uniform(0.95, 1.05) / np.linalg.norm(wrench[:3])
        else:
            (tau, previous, x, wrench)[RNG.integers(4)][0] = np.nan
        expected = numpy_within(tau, previous, x, wrench)
        assert kernels.within_safety_limits(tau, previous, x, wrench, torque, rate, lower,
                                            upper, velocity, force) == expected
        cases += not expected
    assert 50 < cases < 150                 # both outcomes were met, many times


def test_contact_schedule_is_the_estimator_written_out_in_numpy():
    """The HICM's contact damping schedule (kernels.contact_schedule) against its rule
    written with numpy (hicm.HybridImpedanceModule, "Contact damping schedule"), along
    a press, a hold, a release and a press again on a tilted frame C, with the force
    along C's axes 0 and 2 and axis 1 a position axis."""
    R_CW = random_rotation().matrix()
    B_force = np.array([30.0, 30.0, 40.0, 1.0, 1.0, 1.0])
    limited = np.array([True, False, True, False, False, False])
    below, gain, floor, fraction, minimum = 8000.0, 0.05, 0.1, 0.05, 0.5
    F_d_C = np.array([-20.0, 0.0, 15.0])
    k_true = np.array([3000.0, 0.0, 12000.0])

    def numpy_rule(state, p, F):
        state = state.copy()
        B = np.zeros(6)
        for i in range(3):
            s = np.sign(F_d_C[i])
            if not limited[i] or s == 0:
                state[[i, 3 + i, 6 + i, 9 + i]] = 0.0
                continue
            touch = max(minimum, fraction * abs(F_d_C[i]))
            pressing = s * F[i]
            if state[i] == 0:
                if pressing >= touch:
                    state[[i, 3 + i, 6 + i, 9 + i]] = 1.0, p[i], pressing, 0.0
            elif pressing < 0.5 * touch:
                state[[i, 3 + i, 6 + i, 9 + i]] = 0.0
            else:
                depth = s * (p[i] - state[3 + i])
                if pressing >= 0.5 * abs(F_d_C[i]) and depth > 0:
                    measured = (pressing - state[6 + i]) / depth
                    k = state[9 + i]
                    state[9 + i] = measured if k == 0 else k + gain * (measured - k)
            factor = 1.0 if state[9 + i] <= 0 else min(1.0, max(floor, state[9 + i] / below))
            if factor < 1.0:
                B[i] = B_force[i] * factor
        return state, B

    state = np.zeros(12)
    surface = np.array([0.01, 0.0, -0.02])      # where each axis' surface begins, in C
    depths = np.concatenate((np.linspace(-2e-3, 8e-3, 60), np.full(40, 8e-3),
                             np.linspace(8e-3, -2e-3, 30), np.linspace(-2e-3, 5e-3, 40)))
    scheduled = 0
    for d in depths:
        s = np.sign(F_d_C)
        p_C = surface + s * d
        F_C = s * k_true * max(d, 0.0) + RNG.normal(size=3) * 0.05
        X = np.concatenate((R_CW.T @ p_C, np.zeros(9)))
        F_e = np.concatenate((R_CW.T @ F_C, np.zeros(3)))
        F_d = np.concatenate((R_CW.T @ F_d_C, np.zeros(3)))
        expected_state, expected_B = numpy_rule(state, p_C, F_C)
        new_state, B = np.empty(12), np.empty(6)
        kernels.contact_schedule(state, new_state, limited, X, F_e, F_d, R_CW, B_force,
                                 below, gain, floor, fraction, minimum, B)
        np.testing.assert_allclose(new_state, expected_state, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(B, expected_B, rtol=1e-9, atol=1e-12)
        state = new_state
        scheduled += B[0] > 0
    assert scheduled > 50                    # the soft axis was scheduled on the way
