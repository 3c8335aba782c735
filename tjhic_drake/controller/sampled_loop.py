"""A linear model of the sampled closed loop: the arm at a posture, the ATJCM's spring
and dampers held over each control period, the driver's transport delay, the plant's
own time step, the HICM and the contact. The gain rule (gain_rule.py) sizes the gains
with it, and checks them; the modal analysis of the whole simulated loop
(tjhic_drake.analysis.closed_loop_modes, scripts/modes.py) is what checks it.

The loop, linearized about rest at the posture q (every symbol a deviation from there):

* The arm, as Drake's discrete MultibodyPlant steps it (step h, forces implicit in the
  new velocity, q⁺ = q + h v⁺): with M the mass matrix (reflected rotor inertia
  included), B_j the joints' own damping, and the contact's stiffness and damping in
  joint space K_c = J_pᵀ K J_p, C_c = J_pᵀ C J_p (J_p the translational rows of J_e),

      (M + h (B_j + C_c) + h² K_c) v⁺ = M v − h K_c q + h τ,     q⁺ = q + h v⁺.

  Gravity is left out: the controller's g(q) cancels it (an exact model).
* The contact (none in free space): a spring K_c along the surface normal n with the
  pad's Hunt–Crossley damping d |F_d|, and, with the pad held by stiction, a stiff
  viscous pin c_lat in the surface's plane (Drake's regularized friction).
* The controller at the ticks t_k = k T (T = N h): τ_k = Jᵀ (K_t ỹ + D (Ẏ_r − J q̇)) −
  K_v q̇ (eq. 12 linearized, with the task damping D, n x n), ỹ = [Δ_k; 0] − J q_k, Ẏ_r =
  [Δ̇_k; 0]; held over a period and applied ``delay`` later (station.actuation_delay):
  the plant's step at t_k + j h applies the command of tick k + ⌊(j − d/h) / N⌋.
* The HICM: per task axis, Δ, Δ̇ advanced by the exact zero-order-hold map of
  M_d Δ̈ + B_d Δ̇ + K_d S Δ = −F_e (its position or force row by S; Drake's
  DiscreteTimeApproximation, as the HICM itself), F_e the sensed contact wrench at t_k;
  the ATJCM uses the Δ held from the previous tick (the cascade).

One period of all this is a linear map z_{k+1} = A z_k of the state z = [q; v; Δ; Δ̇;
the commands still in the delay line]; each eigenvalue λ of A is a mode, s = ln λ / T,
its damping ratio ζ = −Re s / |s| (:func:`sampled_modes`). The HICM's Δ and S are on
the axes of the task frame C (R_WC), the rest in W.
"""

import dataclasses as dc
import functools
import math
import typing

import numpy as np
from pydrake.systems.analysis import DiscreteTimeApproximation
from pydrake.systems.primitives import LinearSystem

from tjhic_drake.task_space import TASK_DIM


@dc.dataclass(frozen=True)
class ContactModel:
    """The contact in the linear model (ContactModel() is free space).

    Attributes:
        stiffness: N/m along the normal.
        normal_damping: N·s/m along the normal (Hunt–Crossley: d |F_d|).
        pin_damping: N·s/m in the surface's plane (the pad held by stiction).
        normal: the surface normal in W.
    """

    stiffness: float = 0.0
    normal_damping: float = 0.0
    pin_damping: float = 0.0
    normal: typing.Tuple[float, float, float] = (0.0, 0.0, 1.0)

    @property
    def touching(self) -> bool:
        return self.stiffness > 0.0


#: N·s/m, the in-plane pin of a pad held by stiction: Drake's regularized friction at
#: μ F_n / v_s with the stiction tolerance v_s = 1e-4 m/s, F_n ~ 20 N (it is so stiff
#: that its exact value does not matter: it pins the pad for the arm's modes).
PIN_DAMPING = 1e5


@dc.dataclass
class LoopGains:
    """The ATJCM's linearized gains and the HICM's impedance of the model.

    Attributes:
        stiffness: K_t = K_p σ / 2, n (the potential's slope at ỹ = 0).
        task_damping: D, n x n (zeros for none).
        joint_damping: K_v, n.
        selection: S, 6 (1 position, 0 force).
        hicm: the HICM's five impedance vectors (HicmConfig.arrays()).
    """

    stiffness: np.ndarray
    task_damping: np.ndarray
    joint_damping: np.ndarray
    selection: np.ndarray
    hicm: dict


def plant_step(M: np.ndarray, K_q: np.ndarray, C_q: np.ndarray, h: float
               ) -> typing.Tuple[np.ndarray, np.ndarray]:
    """(A, B) of one step of Drake's discrete plant, linearized: [q; v]⁺ = A [q; v] +
    B τ with (M + h C_q + h² K_q) v⁺ = M v − h K_q q + h τ, q⁺ = q + h v⁺."""
    n = M.shape[0]
    inverse = np.linalg.inv(M + h * C_q + h * h * K_q)
    A_v = np.hstack((-h * inverse @ K_q, inverse @ M))
    B_v = h * inverse
    A_q = np.hstack((np.eye(n), np.zeros((n, n)))) + h * A_v
    return np.vstack((A_q, A_v)), np.vstack((h * B_v, B_v))


@functools.lru_cache(maxsize=256)
def _axis_map(M: float, B: float, K: float, T: float) -> typing.Tuple[tuple, tuple]:
    A = np.array(((0.0, 1.0), (-K / M, -B / M)))
    discrete = DiscreteTimeApproximation(
        LinearSystem(A, np.array(((0.0,), (1.0 / M,))), np.zeros((1, 2)),
                     np.zeros((1, 1))), T)
    return tuple(map(tuple, discrete.A())), tuple(discrete.B()[:, 0])


def hicm_map(hicm: dict, selection: np.ndarray, T: float
             ) -> typing.Tuple[np.ndarray, np.ndarray]:
    """(Φ (12 x 12), Γ (12 x 6)) of the HICM's exact zero-order-hold update of [Δ; Δ̇]
    under the input −F_e, per axis with its row of Table 1 by S."""
    Phi, Gamma = np.zeros((12, 12)), np.zeros((12, TASK_DIM))
    for i in range(TASK_DIM):
        if selection[i] > 0.5:
            M, B, K = hicm["M_position"][i], hicm["B_position"][i], hicm["K_position"][i]
        else:
            M, B, K = hicm["M_force"][i], hicm["B_force"][i], 0.0
        A_i, B_i = _axis_map(float(M), float(B), float(K), float(T))
        Phi[np.ix_((i, 6 + i), (i, 6 + i))] = A_i
        Gamma[(i, 6 + i), i] = B_i
    return Phi, Gamma


def one_period_map(M: np.ndarray, J: np.ndarray, gains: LoopGains, T: float,
                   delay: float, h: float, contact: ContactModel = ContactModel(),
                   joint_damping_model: "np.ndarray | None" = None,
                   R_WC: "np.ndarray | None" = None) -> np.ndarray:
    """A of the module docstring, over one control period T (a whole multiple of the
    plant step h; ``delay`` a whole number of plant steps). ``joint_damping_model``:
    the arm's own joint damping B_j (N·m·s/rad, n; default none); ``R_WC``: the task
    frame C in which the HICM's Δ and S live (default W)."""
    n = M.shape[0]
    N = int(round(T / h))
    delay_steps = int(round(delay / h))
    n_hat = np.asarray(contact.normal, dtype=float)
    plane = np.eye(3) - np.outer(n_hat, n_hat)
    K_contact = contact.stiffness * np.outer(n_hat, n_hat)
    C_contact = contact.normal_damping * np.outer(n_hat, n_hat) \
        + (contact.pin_damping * plane if contact.touching else 0.0 * plane)
    J_p = J[:3]
    B_j = np.zeros(n) if joint_damping_model is None else np.asarray(joint_damping_model)
    A_h, B_h = plant_step(M, J_p.T @ K_contact @ J_p,
                          J_p.T @ C_contact @ J_p + np.diag(B_j), h)
    # Past commands the delay line still holds when period k starts.
    held = -(-(delay_steps + N - 1) // N) if delay_steps else 0
    size = 2 * n + 12 + held * n
    x, d = slice(0, 2 * n), slice(2 * n, 2 * n + 12)

    def past(j: int) -> slice:                          # u_{k−j}, j ≥ 1
        start = 2 * n + 12 + (j - 1) * n
        return slice(start, start + n)

    K_t, D = np.diag(gains.stiffness), gains.task_damping
    R = np.eye(3) if R_WC is None else np.asarray(R_WC, dtype=float)
    R6 = np.kron(np.eye(2), R)                          # C → W on [p; orientation]
    E = np.zeros((n, TASK_DIM))                         # Δ (in C) → ỹ (in W)
    E[:TASK_DIM, :TASK_DIM] = R6
    command = np.zeros((n, size))                       # u_k as a map of z_k
    command[:, x] = np.hstack((-J.T @ K_t @ J, -(J.T @ D @ J + np.diag(gains.joint_damping))))
    command[:, d] = np.hstack((J.T @ K_t @ E, J.T @ D @ E))

    def issued(j: int) -> np.ndarray:                   # u_{k−j}
        if j == 0:
            return command
        row = np.zeros((n, size))
        row[:, past(j)] = np.eye(n)
        return row

    state = np.zeros((2 * n, size))
    state[:, x] = np.eye(2 * n)
    for j in range(N):
        state = A_h @ state + B_h @ issued(-((j - delay_steps) // N))
    A = np.zeros((size, size))
    A[x] = state
    Phi, Gamma = hicm_map(gains.hicm, gains.selection, T)
    sensed = np.zeros((TASK_DIM, 2 * n))                # F_e (on the surface) of x
    sensed[:3, :n] = K_contact @ J_p
    sensed[:3, n:] = C_contact @ J_p
    A[d, d] = Phi
    A[d, x] = -Gamma @ R6.T @ sensed
    for j in range(1, held + 1):
        A[past(j)] = issued(j - 1)
    return A


@dc.dataclass(frozen=True)
class SampledModes:
    """The modes of a one-period map: s = ln λ / T (1/s), frequency |Im s| / 2π (Hz),
    ζ = −Re s / |s|; deadbeat (λ = 0) and pure-integrator (λ = 1) modes left out."""

    s: np.ndarray
    frequency: np.ndarray
    damping_ratio: np.ndarray

    @property
    def least(self) -> typing.Tuple[float, float]:
        """(ζ, f Hz) of the least damped mode; (1, 0) with none."""
        if not self.damping_ratio.size:
            return 1.0, 0.0
        i = int(np.argmin(self.damping_ratio))
        return float(self.damping_ratio[i]), float(self.frequency[i])


def _modes(z: np.ndarray, T: float) -> typing.Tuple[np.ndarray, SampledModes]:
    """The indices of the eigenvalues ``z`` that are modes (deadbeat and pure-integrator
    ones left out), and those modes (SampledModes)."""
    kept = np.flatnonzero((np.abs(z) > 1e-9) & (np.abs(z - 1.0) > 1e-10))
    s = np.log(z[kept].astype(complex)) / T
    return kept, SampledModes(s, np.abs(s.imag) / (2 * math.pi), -s.real / np.abs(s))


def sampled_modes(A: np.ndarray, T: float) -> SampledModes:
    """The modes of the map A over a period T (SampledModes)."""
    return _modes(np.linalg.eigvals(A), T)[1]


def least_mode_shape(A: np.ndarray, T: float, J: np.ndarray) -> typing.Tuple[int, int]:
    """(the joint, the task coordinate) that move most in the least damped mode of the
    map A (as sampled_modes picks it): the largest |δq_j| of its eigenvector, and the
    largest |δy_i| of δy = J δq (task order x y z α β γ, then the additional tasks);
    (−1, −1) for a mode the joints take no part in (the HICM's alone)."""
    z, w = np.linalg.eig(A)
    kept, modes = _modes(z, T)
    if not kept.size:
        return -1, -1
    vector = w[:, kept[int(np.argmin(modes.damping_ratio))]]
    dq = vector[:J.shape[1]]
    if np.linalg.norm(dq) < 1e-9 * np.linalg.norm(vector):
        return -1, -1
    return int(np.argmax(np.abs(dq))), int(np.argmax(np.abs(J @ dq)))


def scalar_damping_ratios(a, b, delay_T: float, step_T: float, a_physical=0.0,
                          b_physical=0.0) -> np.ndarray:
    """The least sampled ζ of one coordinate of mass m in the loop of the module
    docstring, for arrays (broadcast) of its normalized gains: the controller's spring
    k and damper c, held over T and applied ``delay_T`` periods later, a = k T² / m,
    b = c T / m; a spring K and damper C of the plant itself (the contact), implicit in
    the plant's step of ``step_T`` periods, a_physical = K T² / m, b_physical = C T / m.
    (A mode of the controller's spring alone at ω with damping ratio ζ has a = (ω T)²,
    b = 2 ζ ω T.) The map is one_period_map's, for one coordinate: [x; v; the commands
    still in the delay line]."""
    a, b, a_p, b_p = np.broadcast_arrays(*(np.asarray(v, dtype=float)
                                           for v in (a, b, a_physical, b_physical)))
    shape = a.shape
    a, b, a_p, b_p = a.ravel(), b.ravel(), a_p.ravel(), b_p.ravel()
    count = a.size
    N = int(round(1.0 / step_T))
    h = 1.0 / N
    delay_steps = int(round(delay_T / step_T))
    held = -(-(delay_steps + N - 1) // N) if delay_steps else 0
    # plant_step for unit mass, batched: (1 + h b_p + h² a_p) v⁺ = v − h a_p x + h u.
    inverse = 1.0 / (1.0 + h * b_p + h * h * a_p)
    A_h = np.zeros((count, 2, 2))
    A_h[:, 1, 0], A_h[:, 1, 1] = -h * a_p * inverse, inverse
    A_h[:, 0, 0], A_h[:, 0, 1] = 1.0 + h * A_h[:, 1, 0], h * A_h[:, 1, 1]
    B_h = np.zeros((count, 2, 1))
    B_h[:, 1, 0] = h * inverse
    B_h[:, 0, 0] = h * B_h[:, 1, 0]
    size = 2 + held
    now = np.zeros((count, 1, size))                    # u_k as a row of the map
    now[:, 0, 0], now[:, 0, 1] = -a, -b

    def issued(j: int) -> np.ndarray:                   # u_{k−j}
        if j == 0:
            return now
        row = np.zeros((count, 1, size))
        row[:, 0, 1 + j] = 1.0
        return row

    state = np.zeros((count, 2, size))
    state[:, :, :2] = np.eye(2)
    for j in range(N):
        state = A_h @ state + B_h @ issued(-((j - delay_steps) // N))
    A = np.zeros((count, size, size))
    A[:, :2] = state
    for j in range(1, held + 1):
        A[:, 1 + j] = issued(j - 1)[:, 0]
    z = np.linalg.eigvals(A)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.log(z.astype(complex))
        ratio = np.where(np.abs(z) > 1e-9, -s.real / np.abs(s), 1.0)
    return ratio.min(axis=1).reshape(shape)


def _masses(mass_uncertainty: float) -> np.ndarray:
    """Apparent masses from 1/μ to μ times the nominal (five, geometric)."""
    return np.geomspace(1.0 / mass_uncertainty, mass_uncertainty, 5)[:, None]


@functools.lru_cache(maxsize=1024)
def robust_mode_damping(omega_T: float, delay_T: float, step_T: float,
                        mass_uncertainty: float) -> typing.Tuple[float, float]:
    """(ζ, its sampled ζ): the continuous damping ratio of a mode of the controller's
    spring at ω T that maximizes its least sampled damping ratio over apparent masses
    from 1/μ to μ times the nominal (μ = ``mass_uncertainty``: a and b scale by 1/m),
    and that least ratio."""
    masses = _masses(mass_uncertainty)
    zetas = np.linspace(0.02, 1.5, 75)[None, :]
    worst = scalar_damping_ratios(omega_T ** 2 / masses, 2 * zetas * omega_T / masses,
                                  delay_T, step_T).min(axis=0)
    i = int(np.argmax(worst))
    return float(zetas[0, i]), float(worst[i])


@functools.lru_cache(maxsize=256)
def fastest_dampable_mode(delay_T: float, step_T: float, zeta_min: float,
                          mass_uncertainty: float) -> float:
    """ω_max T: the fastest mode (in rad per period) whose robust sampled damping
    (robust_mode_damping) still reaches ``zeta_min``; by bisection (30 ms; cached: a
    run asks for it for the schedule's knee and again in the rule)."""
    low, high = 0.005, 2.0
    if robust_mode_damping(low, delay_T, step_T, mass_uncertainty)[1] < zeta_min:
        return 0.0
    for _ in range(24):
        mid = 0.5 * (low + high)
        if robust_mode_damping(round(mid, 5), delay_T, step_T,
                               mass_uncertainty)[1] >= zeta_min:
            low = mid
        else:
            high = mid
    return low
