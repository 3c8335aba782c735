"""The per-tick arithmetic of the paper's modules and of the wrist sensor, compiled with
numba: on vectors of 3 to 12 numbers, interpreted numpy spends its time in call
overhead, and inside the closed loop (between the plant's C++ steps) every interpreted
operation costs several times what it costs alone. Each kernel is the formula of its
caller's docstring, written out; the callers (the LeafSystems) keep the Drake calls,
the ports and the state. docs/performance.md has the measurements. No kernel uses
numpy's linear algebra (``@``, ``np.dot``): numba implements it through SciPy's BLAS,
which is not a dependency.

Conventions as in tjhic_drake.task_space: 6-vectors in the paper's order [lin; ang],
poses as 12-vectors [p; n; s; a] (the rotation's columns).
"""

import math

import numba
import numpy as np

_jit = numba.njit(cache=True, nogil=True)


@_jit
def _skew_series(w, a, b):
    """I + a [w]× + b [w]×² for a 3-vector w ([w]×² = w wᵀ − |w|² I)."""
    x, y, z = w[0], w[1], w[2]
    M = np.empty((3, 3))
    M[0, 0] = 1.0 - b * (y * y + z * z)
    M[0, 1] = b * x * y - a * z
    M[0, 2] = b * x * z + a * y
    M[1, 0] = b * x * y + a * z
    M[1, 1] = 1.0 - b * (x * x + z * z)
    M[1, 2] = b * y * z - a * x
    M[2, 0] = b * x * z - a * y
    M[2, 1] = b * y * z + a * x
    M[2, 2] = 1.0 - b * (x * x + y * y)
    return M


@_jit
def rotation_exp(w):
    """exp([w]×) = I + (sin θ / θ) [w]× + ((1 − cos θ) / θ²) [w]×², θ = |w| (Rodrigues;
    series below θ = 1e-4)."""
    t2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    if t2 < 1e-8:
        return _skew_series(w, 1.0 - t2 / 6.0 + t2 * t2 / 120.0,
                            0.5 - t2 / 24.0 + t2 * t2 / 720.0)
    t = math.sqrt(t2)
    return _skew_series(w, math.sin(t) / t, (1.0 - math.cos(t)) / t2)


@_jit
def left_jacobian(w):
    """SO(3)'s left Jacobian J_l(w): d/dt exp([w]×) = [J_l(w) ẇ]× exp([w]×), i.e.
    J_l = I + (1 − cos θ)/θ² [w]× + (θ − sin θ)/θ³ [w]×², θ = |w| (series below 1e-4)."""
    t2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    if t2 < 1e-8:
        return _skew_series(w, 0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0)
    t = math.sqrt(t2)
    return _skew_series(w, (1.0 - math.cos(t)) / t2, (t - math.sin(t)) / (t2 * t))


@_jit
def compose_reference(delta, delta_dot, x_d, xdot_d, X_r, Xdot_r):
    """The HICM's reference from its deviation (in W) and a desired pose and velocity:

        p_r = p_d + Δ_p,   R_r = exp([Δ_o]×) R_d,   ṗ_r = ṗ_d + Δ̇_p,
        ω_r = J_l(Δ_o) Δ̇_o + exp([Δ_o]×) ω_d

    (rotation_exp, left_jacobian). Writes X_r (12) and Xdot_r (6)."""
    E = rotation_exp(delta[3:6])
    J = left_jacobian(delta[3:6])
    for i in range(3):
        X_r[i] = x_d[i] + delta[i]
        Xdot_r[i] = xdot_d[i] + delta_dot[i]
    for col in range(3):
        k = 3 + 3 * col
        for row in range(3):
            X_r[k + row] = (E[row, 0] * x_d[k] + E[row, 1] * x_d[k + 1]
                            + E[row, 2] * x_d[k + 2])
    for row in range(3):
        Xdot_r[3 + row] = (J[row, 0] * delta_dot[3] + J[row, 1] * delta_dot[4]
                           + J[row, 2] * delta_dot[5] + E[row, 0] * xdot_d[3]
                           + E[row, 1] * xdot_d[4] + E[row, 2] * xdot_d[5])


@_jit
def hicm_advance(W, deviation, F_d, Xddot_d, Xdot_d, F_e, limited, travel_limit,
                 R_WC, x_d_next, xdot_d_next, new_deviation, X_r, Xdot_r, M, B, T):
    """One HICM tick: [Δ; Δ̇]⁺ = W [Δ; Δ̇; F_d; Ẍ_d; Ẋ_d; F_e] (eq. 5's exact
    zero-order-hold update, hicm._Mode), the force axes' travel limit (|Δᵢ| ≤ limit and
    Δ̇ᵢ = 0 there, on the ``limited`` axes, when limit > 0), then the reference composed
    with the next desired pose (compose_reference), Δ rotated from C to W by R_WC.

    A translational force axis i with B[i] > 0 (the HICM's contact damping schedule)
    is advanced instead with that damper, by the same exact hold of
    M_i Δ̈ + B_i Δ̇ = u_i (no stiffness: eq. 1), a = B_i / M_i, e = exp(−a T):

        Δ⁺ = Δ + (1 − e) / a · Δ̇ + (T − (1 − e) / a) / B_i · u_i,
        Δ̇⁺ = e Δ̇ + (1 − e) / B_i · u_i,   u_i = F_d − M_i Ẍ_d − B_i Ẋ_d − F_e (in C)."""
    u = np.empty(36)
    u[0:12] = deviation
    u[12:18] = F_d
    u[18:24] = Xddot_d
    u[24:30] = Xdot_d
    u[30:36] = F_e
    for i in range(12):
        total = 0.0
        for j in range(36):
            total += W[i, j] * u[j]
        new_deviation[i] = total
    for i in range(3):
        if B[i] > 0.0:
            f_d = xdd = xd = f_e = 0.0          # the inputs along C's axis i
            for r in range(3):
                f_d += R_WC[r, i] * F_d[r]
                xdd += R_WC[r, i] * Xddot_d[r]
                xd += R_WC[r, i] * Xdot_d[r]
                f_e += R_WC[r, i] * F_e[r]
            u_i = f_d - M[i] * xdd - B[i] * xd - f_e
            a = B[i] / M[i]
            e = math.exp(-a * T)
            new_deviation[i] = (deviation[i] + (1.0 - e) / a * deviation[6 + i]
                                + (T - (1.0 - e) / a) / B[i] * u_i)
            new_deviation[6 + i] = e * deviation[6 + i] + (1.0 - e) / B[i] * u_i
    if travel_limit > 0.0:
        for i in range(6):
            if limited[i] and abs(new_deviation[i]) > travel_limit:
                new_deviation[i] = math.copysign(travel_limit, new_deviation[i])
                new_deviation[6 + i] = 0.0
    delta = np.empty(6)
    delta_dot = np.empty(6)
    for block in range(2):
        for row in range(3):
            delta[3 * block + row] = (R_WC[row, 0] * new_deviation[3 * block]
                                      + R_WC[row, 1] * new_deviation[3 * block + 1]
                                      + R_WC[row, 2] * new_deviation[3 * block + 2])
            delta_dot[3 * block + row] = (
                R_WC[row, 0] * new_deviation[6 + 3 * block]
                + R_WC[row, 1] * new_deviation[7 + 3 * block]
                + R_WC[row, 2] * new_deviation[8 + 3 * block])
    compose_reference(delta, delta_dot, x_d_next, xdot_d_next, X_r, Xdot_r)


@_jit
def damping_factor(stiffness, below, floor):
    """B_d / B_force on a force axis pressing a surface of ``stiffness`` (N/m), the
    HICM's contact damping schedule: min(1, max(floor, stiffness / below)); 1 when
    ``below`` is 0 (no schedule) or the stiffness is not known yet (0)."""
    if below <= 0.0 or stiffness <= 0.0:
        return 1.0
    return min(1.0, max(floor, stiffness / below))


@_jit
def contact_schedule(state, new_state, limited, X, F_e, F_d, R_CW, B_force, below,
                     gain, floor, touch_fraction, touch_min, B):
    """One tick of the HICM's contact damping schedule (hicm.HybridImpedanceModule,
    "Contact damping schedule"), per translational axis i of C with a force to press:

        s = sign(F_d,n),  F_n = s F_e,n,  touch = max(touch_min, touch_fraction |F_d,n|)
        untouched:  F_n ≥ touch            → touched, p_n,0 = p_n, F_n,0 = F_n, k̂ = 0
        touched:    F_n < touch / 2        → contact lost: all 0
                    F_n ≥ |F_d,n| / 2, δ = s (p_n − p_n,0) > 0
                                           → k̂ ← (F_n − F_n,0) / δ (first), else
                                             k̂ + gain ((F_n − F_n,0) / δ − k̂)

    p_n, F_e,n, F_d,n: the pad's position (X[:3]), the measured force and the desired
    one along C's axis i (R_CW rotates W into C). ``state`` and ``new_state`` (12):
    touched (0/1), p_n,0, F_n,0, k̂ per axis; an axis not ``limited`` (position) or
    with F_d,n = 0 is zeroed. B (6) gets B_force,i · damping_factor(k̂, below, floor)
    where that factor is below 1, and 0 elsewhere (hicm_advance's precomputed update)."""
    for i in range(12):
        new_state[i] = state[i]
    for i in range(6):
        B[i] = 0.0
    for i in range(3):
        p = R_CW[i, 0] * X[0] + R_CW[i, 1] * X[1] + R_CW[i, 2] * X[2]
        f = R_CW[i, 0] * F_e[0] + R_CW[i, 1] * F_e[1] + R_CW[i, 2] * F_e[2]
        f_d = R_CW[i, 0] * F_d[0] + R_CW[i, 1] * F_d[1] + R_CW[i, 2] * F_d[2]
        if not limited[i] or f_d == 0.0:
            new_state[i] = new_state[3 + i] = new_state[6 + i] = new_state[9 + i] = 0.0
            continue
        s = 1.0 if f_d > 0.0 else -1.0
        target = abs(f_d)
        touch = max(touch_min, touch_fraction * target)
        pressing = s * f
        if new_state[i] == 0.0:
            if pressing >= touch:
                new_state[i], new_state[3 + i] = 1.0, p
                new_state[6 + i], new_state[9 + i] = pressing, 0.0
        elif pressing < 0.5 * touch:                                # contact lost
            new_state[i] = new_state[3 + i] = new_state[6 + i] = new_state[9 + i] = 0.0
        else:
            depth = s * (p - new_state[3 + i])
            if pressing >= 0.5 * target and depth > 0.0:
                measured = (pressing - new_state[6 + i]) / depth
                k = new_state[9 + i]
                new_state[9 + i] = measured if k == 0.0 else k + gain * (measured - k)
        factor = damping_factor(new_state[9 + i], below, floor)
        if factor < 1.0:
            B[i] = B_force[i] * factor


@_jit
def within_safety_limits(tau, previous, x, wrench, torque_limit, rate_step, lower,
                         upper, velocity_limit, force_limit):
    """Whether a command passes the safety layer's checks (hardware.safety_layer):
    |τ_j| ≤ torque_limit_j, |τ_j − τ_prev,j| ≤ rate_step, lower_j ≤ q_j ≤ upper_j,
    |q̇_j| ≤ velocity_limit_j and |f| ≤ force_limit, x = [q; q̇], f = wrench[:3].
    A NaN anywhere fails (every comparison with it is false)."""
    n = tau.size
    for j in range(n):
        if not (abs(tau[j]) <= torque_limit[j] and abs(tau[j] - previous[j]) <= rate_step
                and lower[j] <= x[j] <= upper[j] and abs(x[n + j]) <= velocity_limit[j]):
            return False
    force = math.sqrt(wrench[0] * wrench[0] + wrench[1] * wrench[1]
                      + wrench[2] * wrench[2])
    return force <= force_limit


@_jit
def orientation_error(x_d, x, out, at):
    """out[at:at + 3] = e_o(R_d, R) = ½ (n × n_d + s × s_d + a × a_d), the equivalent
    angle-axis error of two 12-vector poses (paper §II.1.3; task_space.orientation_error)."""
    ex = ey = ez = 0.0
    for k in (3, 6, 9):
        ux, uy, uz = x[k], x[k + 1], x[k + 2]
        vx, vy, vz = x_d[k], x_d[k + 1], x_d[k + 2]
        ex += uy * vz - uz * vy
        ey += uz * vx - ux * vz
        ez += ux * vy - uy * vx
    out[at], out[at + 1], out[at + 2] = 0.5 * ex, 0.5 * ey, 0.5 * ez


@_jit
def task_error(X_r, z_d, X, z, y_err):
    """ỹ = Y_d − Y (eqs. 9-10): [p_r − p; e_o(R_r, R); z_d − z]."""
    for i in range(3):
        y_err[i] = X_r[i] - X[i]
    orientation_error(X_r, X, y_err, 3)
    for i in range(z.size):
        y_err[6 + i] = z_d[i] - z[i]


@_jit
def saturating_spring(K_p, half_sigma, y_err, out):
    """The paper's ∇U, eq. (14): out = K_p ⊙ tanh(σ ⊙ ỹ / 2) (potentials.PaperPotential)."""
    for i in range(y_err.size):
        out[i] = K_p[i] * math.tanh(half_sigma[i] * y_err[i])
    return out


@_jit
def transpose_jacobian_torque(J, wrench, v, K_v, tau_g, Ydot_r, D, tau):
    """τ = Jᵀ (∇U + D (Ẏ_r − J q̇)) − K_v q̇ − τ_g (eq. 12, with the optional task
    damping D, n x n; empty: none), τ_g Drake's gravity generalized force
    (g(q) = −τ_g). Returns whether every entry of τ is finite."""
    n = v.size
    w = wrench.copy()
    if D.size:
        rate = np.empty(n)                      # Ẏ_r − J q̇
        for i in range(n):
            Jv = 0.0
            for j in range(n):
                Jv += J[i, j] * v[j]
            rate[i] = Ydot_r[i] - Jv
        for i in range(n):
            for j in range(n):
                if D[i, j] != 0.0:
                    w[i] += D[i, j] * rate[j]
    finite = True
    for j in range(n):
        total = 0.0
        for i in range(n):
            total += J[i, j] * w[i]
        tau[j] = total - K_v[j] * v[j] - tau_g[j]
        finite = finite and math.isfinite(tau[j])
    return finite


@_jit
def end_effector_kinematics(M, J_V_WE, v, X, J_aug, Xdot):
    """The FKM's X = [p; n; s; a] from X_WE as a 3x4 [R | p] (eq. 7), the rows
    [J_v; J_ω] of J_aug from Drake's spatial-velocity Jacobian [J_ω; J_v], and
    Ẋ = J_e q̇."""
    for i in range(3):
        X[i] = M[i, 3]
        for col in range(3):
            X[3 + 3 * col + i] = M[i, col]
    n = v.size
    for j in range(n):
        for i in range(3):
            J_aug[i, j] = J_V_WE[3 + i, j]
            J_aug[3 + i, j] = J_V_WE[i, j]
    for i in range(6):
        total = 0.0
        for j in range(n):
            total += J_aug[i, j] * v[j]
        Xdot[i] = total


@_jit
def _matvec3(M, x):
    """M x for a 3x3 M (written out: numba's ``@`` needs SciPy's BLAS)."""
    out = np.empty(3)
    for i in range(3):
        out[i] = M[i, 0] * x[0] + M[i, 1] * x[1] + M[i, 2] * x[2]
    return out


@_jit
def wrist_wrench(R_WB, R_BS, f_S, tau_S, p_SE_B, p_EC_B, weight, F_e):
    """The wrist sensor's F_e about E in W from the weld's reaction (arm on tool, at S,
    in S) and the tool's weight at its centre of mass C: SpatialForce.Rotate by R_WS =
    R_WB R_BS, Shift from S to E (τ_E = τ_S − p_SE × f), plus m g shifted from C to E
    (wrist_force_sensor.WristForceSensor). A zero reaction force (the plant has not
    stepped yet) reads zero, not −m g."""
    if f_S[0] == 0.0 and f_S[1] == 0.0 and f_S[2] == 0.0:
        F_e[:] = 0.0
        return
    R = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            R[i, j] = R_WB[i, 0] * R_BS[0, j] + R_WB[i, 1] * R_BS[1, j] + R_WB[i, 2] * R_BS[2, j]
    f = _matvec3(R, f_S)
    t = _matvec3(R, tau_S)
    p = _matvec3(R_WB, p_SE_B)
    c = _matvec3(R_WB, p_EC_B)
    F_e[0] = f[0] + weight[0]
    F_e[1] = f[1] + weight[1]
    F_e[2] = f[2] + weight[2]
    F_e[3] = t[0] - (p[1] * f[2] - p[2] * f[1]) + (c[1] * weight[2] - c[2] * weight[1])
    F_e[4] = t[1] - (p[2] * f[0] - p[0] * f[2]) + (c[2] * weight[0] - c[0] * weight[2])
    F_e[5] = t[2] - (p[0] * f[1] - p[1] * f[0]) + (c[0] * weight[1] - c[1] * weight[0])


@_jit
def _compose(A, B, out):
    """out = A B for 4x4 homogeneous transforms (written out, no BLAS)."""
    for i in range(3):
        for j in range(4):
            total = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]
            out[i, j] = total + (A[i, 3] if j == 3 else 0.0)
    out[3, 0] = out[3, 1] = out[3, 2] = 0.0
    out[3, 3] = 1.0


@_jit
def serial_chain_kinematics(q, v, position_index, velocity_index, prismatic,
                            X_LF, axis_F, X_ML, X_LE, mass, com_L, gravity,
                            X, J_aug, Xdot, tau_g):
    """The FKM's X, J_e, Ẋ (as end_effector_kinematics) and Drake's gravity generalized
    forces τ_g(q) (the ATJCM's g(q) = −τ_g), for a serial chain of n one-dof joints
    (tjhic_drake.controller.serial_chain, which builds the arrays from the plant).

    Link i (the body joint i moves, with whatever is welded to it) is posed as
    X_WLi = X_WL(i−1) X_LF,i X_FM,i(q) X_ML,i (X_WL(−1) = I): X_FM is a rotation by q about
    the joint's unit axis (Rodrigues) or a translation q along it. With the joint's axis
    a_i and origin o_i in W, the end-effector E at p_E: a revolute joint's Jacobian
    column is [a_i × (p_E − o_i); a_i], a prismatic one's [a_i; 0]. Gravity: with m_k and
    c_k the mass and centre of mass of link k, τ_g,i = a_i · Σ_{k ≥ i} m_k (c_k − o_i) × g
    (revolute) or a_i · Σ_{k ≥ i} m_k g (prismatic)."""
    n = q.size
    T = np.eye(4)
    F = np.empty((4, 4))
    M = np.empty((4, 4))
    J = np.eye(4)                                      # X_FM of joint i
    joint_axis = np.empty((n, 3))
    joint_origin = np.empty((n, 3))
    link_com = np.empty((n, 3))
    for i in range(n):
        _compose(T, X_LF[i], F)                       # X_WF of joint i
        for r in range(3):
            joint_axis[i, r] = (F[r, 0] * axis_F[i, 0] + F[r, 1] * axis_F[i, 1]
                                + F[r, 2] * axis_F[i, 2])
            joint_origin[i, r] = F[r, 3]
        qi = q[position_index[i]]
        if prismatic[i]:
            for r in range(3):
                for c in range(3):
                    J[r, c] = 1.0 if r == c else 0.0
                J[r, 3] = axis_F[i, r] * qi
        else:
            R = rotation_exp(axis_F[i] * qi)
            for r in range(3):
                for c in range(3):
                    J[r, c] = R[r, c]
                J[r, 3] = 0.0
        _compose(F, J, M)                              # X_WM
        _compose(M, X_ML[i], T)                        # X_WL of link i
        for r in range(3):
            link_com[i, r] = (T[r, 0] * com_L[i, 0] + T[r, 1] * com_L[i, 1]
                              + T[r, 2] * com_L[i, 2] + T[r, 3])
    E = np.empty((4, 4))
    _compose(T, X_LE, E)
    for r in range(3):
        X[r] = E[r, 3]
        for c in range(3):
            X[3 + 3 * c + r] = E[r, c]
    for row in range(6):
        for col in range(J_aug.shape[1]):
            J_aug[row, col] = 0.0
    # Gravity: the mass and first moment of links i..n−1, accumulated from the tip.
    total_mass = 0.0
    moment = np.zeros(3)
    for i in range(n - 1, -1, -1):
        total_mass += mass[i]
        for r in range(3):
            moment[r] += mass[i] * link_com[i, r]
        a0, a1, a2 = joint_axis[i, 0], joint_axis[i, 1], joint_axis[i, 2]
        j = velocity_index[i]
        if prismatic[i]:
            J_aug[0, j], J_aug[1, j], J_aug[2, j] = a0, a1, a2
            tau_g[j] = total_mass * (a0 * gravity[0] + a1 * gravity[1] + a2 * gravity[2])
        else:
            d0 = E[0, 3] - joint_origin[i, 0]
            d1 = E[1, 3] - joint_origin[i, 1]
            d2 = E[2, 3] - joint_origin[i, 2]
            J_aug[0, j] = a1 * d2 - a2 * d1
            J_aug[1, j] = a2 * d0 - a0 * d2
            J_aug[2, j] = a0 * d1 - a1 * d0
            J_aug[3, j], J_aug[4, j], J_aug[5, j] = a0, a1, a2
            # (S − M o) × g, S the first moment, M the mass of links i..n−1
            s0 = moment[0] - total_mass * joint_origin[i, 0]
            s1 = moment[1] - total_mass * joint_origin[i, 1]
            s2 = moment[2] - total_mass * joint_origin[i, 2]
            c0 = s1 * gravity[2] - s2 * gravity[1]
            c1 = s2 * gravity[0] - s0 * gravity[2]
            c2 = s0 * gravity[1] - s1 * gravity[0]
            tau_g[j] = a0 * c0 + a1 * c1 + a2 * c2
    for row in range(6):
        total = 0.0
        for col in range(v.size):
            total += J_aug[row, col] * v[col]
        Xdot[row] = total
