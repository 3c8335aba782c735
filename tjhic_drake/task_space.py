"""Task-space conventions shared by the paper's modules, and the small math they need.

Ordering. Every task-space 6-vector is in the paper's order, translation first:

    X-like  [x, y, z, α, β, γ]       position (m), then orientation (rad)
    Ẋ-like  [v_x, v_y, v_z, ω_x, ω_y, ω_z]   (m/s, rad/s), expressed in W
    F-like  [f_x, f_y, f_z, τ_x, τ_y, τ_z]   (N, N·m), expressed in W, moment about E

This is the reverse of Drake's spatial vectors ([angular; translational]); the FKM and the
sensor convert at the boundary (:func:`paper_order`) and nothing else sees Drake's order.

Poses on vector ports. A pose X_WE travels as a 12-vector ``[p_WE (3); R_WE (9)]`` with R
stored column by column, i.e. the paper's R = [n s a]: ``x[3:6] = n``, ``x[6:9] = s``,
``x[9:12] = a`` (:func:`pose_vector`, :func:`pose_parts`).

Orientation error (paper §II.1.3, "equivalent angle-axis", Luh, Walker and Paul 1980):

    e_o(R_d, R) = ½ (n × n_d + s × s_d + a × a_d) = sin θ · k

with θ, k the angle and axis of R_d Rᵀ (expressed in W), computed as written by
:func:`orientation_error` from two 12-vector poses. e_o is bounded (|e_o| = sin θ ≤ 1), equals the rotation vector θ k to second
order, and vanishes again at θ = π: a controller driven by it has no restoring torque at a
180° error. Start the desired trajectory at the measured pose (the CTGM's default) and the
error stays small.

SO(3). The helpers on rotations live here, and only here: :func:`rotation_exp`,
:func:`rotation_log`, :func:`left_jacobian`, :func:`smallest_rotation` (and
:func:`orientation_error` above); the
per-tick ones are compiled in tjhic_drake.kernels.
"""


import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from tjhic_drake import kernels

#: Number of task-space coordinates of an end-effector pose (m in the paper).
TASK_DIM = 6
#: Their names, in order: position along x, y, z, then the orientation error about them.
TASK_AXES = ("x", "y", "z", "α", "β", "γ")
#: The size of a pose on a vector port: [p (3); R (9)] (module docstring).
POSE_DIM = 12


def paper_order(drake_spatial: np.ndarray) -> np.ndarray:
    """Drake's [angular (3); translational (3)] rows → the paper's [translational; angular]."""
    return np.concatenate((drake_spatial[3:6], drake_spatial[0:3]))


def pose_vector(X: RigidTransform) -> np.ndarray:
    """X_WE → the 12-vector [p; n; s; a] (module docstring)."""
    out = np.empty(POSE_DIM)
    out[:3] = X.translation()
    out[3:] = X.rotation().matrix().reshape(9, order="F")
    return out


def pose_parts(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The 12-vector [p; n; s; a] → (p (3,), R (3, 3))."""
    return x[:3], x[3:12].reshape(3, 3, order="F")


def rigid_transform(x: np.ndarray) -> RigidTransform:
    """The 12-vector [p; n; s; a] → RigidTransform."""
    p, R = pose_parts(x)
    return RigidTransform(RotationMatrix(R), p)


def orientation_error(x_d: np.ndarray, x: np.ndarray) -> np.ndarray:
    """e_o(R_d, R) = ½ (n × n_d + s × s_d + a × a_d) = sin θ · k for two 12-vector poses
    (desired x_d, current x), as the paper writes it, on the columns n, s, a stored in
    x[3:12] (compiled: tjhic_drake.kernels.orientation_error)."""
    out = np.empty(3)
    kernels.orientation_error(np.asarray(x_d, dtype=float), np.asarray(x, dtype=float),
                              out, 0)
    return out


def rotation_exp(w: np.ndarray) -> np.ndarray:
    """exp([w]×): the rotation by angle |w| about w / |w| (Rodrigues, compiled:
    tjhic_drake.kernels.rotation_exp, which the HICM's tick uses too)."""
    return kernels.rotation_exp(np.asarray(w, dtype=float))


def smallest_rotation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The rotation by the smallest angle that takes the unit vector a onto the unit
    vector b: rotation_exp of atan2(|a × b|, a · b) about a × b; I when they agree, and
    a half turn about an axis perpendicular to a when b = −a."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    axis = np.cross(a, b)
    sin = float(np.linalg.norm(axis))
    if sin < 1e-12:
        if float(a @ b) > 0.0:
            return np.eye(3)
        axis = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        return rotation_exp(np.pi * axis / np.linalg.norm(axis))
    return rotation_exp(np.arctan2(sin, float(a @ b)) / sin * axis)


def left_jacobian(phi: np.ndarray) -> np.ndarray:
    """J_l(φ) of SO(3): d/dt exp([φ]×) = [J_l(φ) φ̇]× exp([φ]×) (compiled:
    tjhic_drake.kernels.left_jacobian, which the HICM's tick uses too)."""
    return kernels.left_jacobian(np.asarray(phi, dtype=float))


def rotation_log(R: np.ndarray) -> np.ndarray:
    """The rotation vector θ k of R (θ in [0, π]); inverse of :func:`rotation_exp`."""
    angle_axis = RotationMatrix(R).ToAngleAxis()
    return angle_axis.angle() * angle_axis.axis()
