"""A 7R arm described by a standard Denavit-Hartenberg table kept as data.

This module holds the data schema of ``models/rediestro/rediestro.yaml`` (dataclasses
read with pydrake's ``yaml_load_typed``), its validation, the writer of the SDFormat model
file, and small numpy helpers (forward kinematics, geometric Jacobian, dimensionally
homogeneous Jacobian, condition numbers, Newton inverse kinematics of the augmented task).
It is a model-design tool (``tools/rediestro``, module ``rediestro.dh_robot``), not part
of the installed ``tjhic_drake`` package, which loads only the generated SDFormat file.

Convention (standard, "distal" DH; Craig calls it the "classic" form)::

    X_D(i-1)Di = Rz(θᵢ) · Tz(dᵢ) · Tx(aᵢ) · Rx(αᵢ),      θᵢ = qᵢ + θ_offsetᵢ,  i = 1..7

so joint i turns about the z axis of DH frame i-1, through the origin of DH frame i-1.

Frames (monogram notation, as in Drake):

- B  base frame = DH frame 0 = the body frame of ``link0``. The scene welds ``link0`` to
  the world W at the origin, so there B = W (base z up).
- Dᵢ DH frame i (i = 0..7); D0 = B.
- Lᵢ body frame of ``link{i}``: for i >= 1 it is D(i-1) turned by θᵢ about its z axis, so
  joint i's axis is the z axis of Lᵢ through Lᵢ's origin, and X_LᵢDᵢ = Tz(dᵢ)·Tx(aᵢ)·Rx(αᵢ)
  is constant. L0 = B.
- F  flange frame = DH frame 7 (SDFormat ``<frame name="flange">``): z along joint 7's axis,
  pointing out of the flange; a tool mounts along +z of F.
- P  operation point (tool centre point), fixed in F at ``p_FP``.

Spatial vectors and Jacobians are ordered [angular; linear], as in Drake:
``J_V_BP = [J_ω; J_v]`` (6 × 7), with V_BP = J_V_BP · q̇ the spatial velocity of the frame
that is fixed to link 7 and has its origin at P, measured and expressed in B.

The dimensionally homogeneous Jacobian divides the linear rows by a characteristic length
L (Angeles; Ranjbaran, Angeles, González-Palacios & Patel 1995)::

    J_h = [J_ω; J_v / L]        κ(J_h) = σ_max / σ_min,  κ = 1 ⇔ isotropic

The augmented Jacobian of the paper's task Y = [X; q₂] (Shah & Patel 2005, eq. 11 and
eqs. 15-17) is made homogeneous the same way: J_aug = [J_v / L; J_ω; e₂ᵀ] (7 × 7). Row order
does not change singular values.

(No ``from __future__ import annotations`` here: pydrake's ``yaml_load_typed`` reads the
dataclass field types at run time and does not resolve string annotations.)
"""

import dataclasses as dc
import math
from pathlib import Path
from typing import Sequence, TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydrake.math import RotationMatrix

NUM_JOINTS = 7
"""Number of revolute joints (7R)."""

FloatArray: TypeAlias = NDArray[np.float64]


class DhRobotDataError(ValueError):
    """The robot data is missing a field, has a wrong shape, or a value out of range.

    The message names the offending field (e.g. ``joints[3].effort_limit``), the value found,
    and what would be valid.
    """


class DhIkError(RuntimeError):
    """The Newton iteration of the augmented inverse kinematics did not converge."""


# ----------------------------------------------------------------------------------------
# Data schema (read with pydrake.common.yaml.yaml_load_typed).
# ----------------------------------------------------------------------------------------


@dc.dataclass
class DhRow:
    """One row of the standard DH table: X_D(i-1)Di = Rz(θ)·Tz(d)·Tx(a)·Rx(α), θ = q + θ_offset."""

    a: float = math.nan
    """Link length aᵢ (m): distance from axis i to axis i+1 along xᵢ (common normal). >= 0."""

    d: float = math.nan
    """Link offset dᵢ (m): displacement along z(i-1) (joint i's axis) from x(i-1) to xᵢ."""

    alpha: float = math.nan
    """Twist αᵢ (rad): angle from z(i-1) to zᵢ about xᵢ."""

    theta_offset: float = math.nan
    """Joint offset (rad): θᵢ = qᵢ + theta_offset, so q = 0 need not be θ = 0."""


@dc.dataclass
class JointData:
    """Limits and damping of one revolute joint (all in joint coordinates q, not θ)."""

    position_lower: float = math.nan
    """Lower position limit of qᵢ (rad)."""

    position_upper: float = math.nan
    """Upper position limit of qᵢ (rad); must exceed ``position_lower``."""

    velocity_limit: float = math.nan
    """Symmetric velocity limit |q̇ᵢ| (rad/s); > 0."""

    effort_limit: float = math.nan
    """Symmetric torque limit |τᵢ| (N·m); > 0 (Drake creates an actuator only if non-zero)."""

    damping: float = math.nan
    """Viscous joint damping (N·m·s/rad); >= 0."""

    rotor_inertia: float = 0.0
    """Rotor inertia of the joint's motor (kg·m²), >= 0; with ``gear_ratio`` G Drake adds
    the reflected inertia G² × rotor_inertia to the joint (``drake:rotor_inertia``)."""

    gear_ratio: float = 1.0
    """Gear ratio G of the joint's reducer (> 0; ``drake:gear_ratio``)."""


@dc.dataclass
class LinkInertial:
    """Mass properties of one link, in that link's body frame L."""

    mass: float = math.nan
    """Mass (kg); > 0."""

    p_LLcm: list[float] = dc.field(default_factory=list)
    """Position of the centre of mass Lcm from L's origin, expressed in L (m), [x, y, z]."""

    I_LLcm: list[float] = dc.field(default_factory=list)
    """Rotational inertia about Lcm, expressed in L (kg·m²), [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]."""


@dc.dataclass
class IsotropyData:
    """Where and how well the homogeneous Jacobian J_h = [J_ω; J_v/L] is isotropic."""

    posture: str = ""
    """Name (a key of ``DhRobot.postures``) of the isotropic posture q_iso."""

    characteristic_length: float = math.nan
    """Characteristic length L (m) that makes the Jacobian dimensionally homogeneous; > 0."""

    p_FP: list[float] = dc.field(default_factory=list)
    """Operation point P (tool centre point) in the flange frame F (m), [x, y, z]."""

    condition_number: float = math.nan
    """κ(J_h) at q_iso, L and P, as achieved by the design search (1 = isotropic)."""


@dc.dataclass
class TaskGeometry:
    """The surface-cleaning task the design was checked on (base frame B = world W)."""

    table_top_height: float = math.nan
    """Height of the (horizontal) table top above the base frame (m)."""

    start_posture: str = ""
    """Name (a key of ``DhRobot.postures``) of the start posture, with q₂ = 0."""

    p_WP_start: list[float] = dc.field(default_factory=list)
    """Tool point P at the start posture, in W (m): above the table by ``descent_length``."""

    rpy_WF: list[float] = dc.field(default_factory=list)
    """Constant flange orientation along the path, roll-pitch-yaw (rad) of R_WF (pad down)."""

    descent_length: float = math.nan
    """P descends vertically by this much (m) from p_WP_start to the table top."""

    slide_direction_W: list[float] = dc.field(default_factory=list)
    """Unit horizontal direction of the slide line on the table, in W."""

    slide_half_length: float = math.nan
    """P slides ± this far (m) along ``slide_direction_W`` about the contact point."""


@dc.dataclass
class DhRobot:
    """All data of a 7R arm: DH table, joint limits, mass properties, postures, task."""

    name: str = ""
    """Model name in the SDFormat file."""

    dh_table: list[DhRow] = dc.field(default_factory=list)
    """Seven DH rows, joint 1 (base) first."""

    joints: list[JointData] = dc.field(default_factory=list)
    """Seven joints' limits and damping, joint 1 first."""

    links: list[LinkInertial] = dc.field(default_factory=list)
    """Eight links' mass properties, ``link0`` (the base, welded to the world) first."""

    link_radius: float = math.nan
    """Radius (m) of the visual tubes; joint housings and the mass estimate scale with it."""

    postures: dict[str, list[float]] = dc.field(default_factory=dict)
    """Named joint positions q (rad), 7 values each; must lie within the position limits."""

    isotropy: IsotropyData = dc.field(default_factory=IsotropyData)
    """The isotropy figure of the design."""

    task_geometry: TaskGeometry = dc.field(default_factory=TaskGeometry)
    """The cleaning task the design suits."""

    def dh_array(self) -> FloatArray:
        """The DH table as a (7, 4) array of columns [a, d, alpha, theta_offset]."""
        return np.array(
            [[row.a, row.d, row.alpha, row.theta_offset] for row in self.dh_table],
            dtype=float,
        )

    def posture(self, name: str) -> FloatArray:
        """The named posture as a (7,) array; raises DhRobotDataError for an unknown name."""
        if name not in self.postures:
            raise DhRobotDataError(
                f"postures: no posture named {name!r}; known: {sorted(self.postures)}"
            )
        return np.array(self.postures[name], dtype=float)

    def position_lower(self) -> FloatArray:
        """(7,) lower position limits (rad)."""
        return np.array([j.position_lower for j in self.joints])

    def position_upper(self) -> FloatArray:
        """(7,) upper position limits (rad)."""
        return np.array([j.position_upper for j in self.joints])


# ----------------------------------------------------------------------------------------
# Loading and validation.
# ----------------------------------------------------------------------------------------


def load_dh_robot(path: str | Path) -> DhRobot:
    """Reads and validates a robot YAML file; raises DhRobotDataError on bad data."""
    path = Path(path)
    return dh_robot_from_yaml_text(path.read_text(), source=str(path))


def dh_robot_from_yaml_text(text: str, source: str = "<string>") -> DhRobot:
    """Parses and validates robot YAML text; raises DhRobotDataError on bad data."""
    from pydrake.common.yaml import yaml_load_typed

    try:
        robot = yaml_load_typed(
            schema=DhRobot, data=text, allow_schema_with_no_yaml=False
        )
    except (RuntimeError, ValueError, TypeError, AssertionError) as e:
        raise DhRobotDataError(f"{source}: cannot read as DhRobot: {e}") from e
    validate_dh_robot(robot, source=source)
    return robot


def _fail(source: str, field: str, value: object, valid: str) -> None:
    raise DhRobotDataError(f"{source}: {field} = {value!r} is invalid; {valid}")


def _check_vector(source: str, field: str, value: Sequence[float], n: int) -> None:
    if len(value) != n:
        _fail(source, field, list(value), f"expected {n} numbers, got {len(value)}")
    if not all(math.isfinite(x) for x in value):
        _fail(source, field, list(value), "every entry must be finite")


def _check_number(
    source: str, field: str, value: float, *, low: float | None = None,
    low_inclusive: bool = True,
) -> None:
    if not math.isfinite(value):
        _fail(source, field, value, "expected a finite number")
    if low is not None:
        ok = value >= low if low_inclusive else value > low
        if not ok:
            op = ">=" if low_inclusive else ">"
            _fail(source, field, value, f"expected {op} {low}")


def validate_dh_robot(robot: DhRobot, source: str = "<robot>") -> None:
    """Checks shapes and ranges of all fields; raises DhRobotDataError naming the field."""
    if not robot.name or not robot.name.replace("_", "").isalnum():
        _fail(source, "name", robot.name, "expected a non-empty identifier")
    if len(robot.dh_table) != NUM_JOINTS:
        _fail(source, "dh_table", f"{len(robot.dh_table)} rows",
              f"a 7R arm needs exactly {NUM_JOINTS} DH rows")
    for i, row in enumerate(robot.dh_table):
        f = f"dh_table[{i}]"
        _check_number(source, f + ".a", row.a, low=0.0)
        _check_number(source, f + ".d", row.d)
        _check_number(source, f + ".alpha", row.alpha)
        _check_number(source, f + ".theta_offset", row.theta_offset)
        if abs(row.alpha) > math.pi or abs(row.theta_offset) > math.pi:
            _fail(source, f, (row.alpha, row.theta_offset),
                  "alpha and theta_offset must lie in [-pi, pi]")
    if len(robot.joints) != NUM_JOINTS:
        _fail(source, "joints", f"{len(robot.joints)} entries",
              f"a 7R arm needs exactly {NUM_JOINTS} joints")
    for i, joint in enumerate(robot.joints):
        f = f"joints[{i}]"
        _check_number(source, f + ".position_lower", joint.position_lower)
        _check_number(source, f + ".position_upper", joint.position_upper)
        if not joint.position_lower < joint.position_upper:
            _fail(source, f + ".position_upper", joint.position_upper,
                  f"must exceed position_lower = {joint.position_lower}")
        _check_number(source, f + ".velocity_limit", joint.velocity_limit,
                      low=0.0, low_inclusive=False)
        _check_number(source, f + ".effort_limit", joint.effort_limit,
                      low=0.0, low_inclusive=False)
        _check_number(source, f + ".damping", joint.damping, low=0.0)
        _check_number(source, f + ".rotor_inertia", joint.rotor_inertia, low=0.0)
        _check_number(source, f + ".gear_ratio", joint.gear_ratio,
                      low=0.0, low_inclusive=False)
    if len(robot.links) != NUM_JOINTS + 1:
        _fail(source, "links", f"{len(robot.links)} entries",
              f"expected {NUM_JOINTS + 1} (link0 .. link{NUM_JOINTS})")
    for i, link in enumerate(robot.links):
        f = f"links[{i}]"
        _check_number(source, f + ".mass", link.mass, low=0.0, low_inclusive=False)
        _check_vector(source, f + ".p_LLcm", link.p_LLcm, 3)
        _check_vector(source, f + ".I_LLcm", link.I_LLcm, 6)
        I = _inertia_matrix(link.I_LLcm)
        eig = np.linalg.eigvalsh(I)
        tol = 1e-12 * max(1.0, float(np.max(np.abs(eig))))
        if eig[0] <= 0.0 or eig[0] + eig[1] < eig[2] - tol:
            _fail(source, f + ".I_LLcm", link.I_LLcm,
                  "principal moments must be positive and satisfy the triangle "
                  f"inequality; got {eig.tolist()}")
    _check_number(source, "link_radius", robot.link_radius, low=0.0,
                  low_inclusive=False)
    lower = robot.position_lower()
    upper = robot.position_upper()
    for name, q in robot.postures.items():
        f = f"postures.{name}"
        _check_vector(source, f, q, NUM_JOINTS)
        q_arr = np.asarray(q)
        bad = np.flatnonzero((q_arr < lower) | (q_arr > upper))
        if bad.size:
            j = int(bad[0])
            _fail(source, f"{f}[{j}]", q[j],
                  f"must lie within [{lower[j]}, {upper[j]}] (joint {j + 1} limits)")
    iso = robot.isotropy
    if iso.posture not in robot.postures:
        _fail(source, "isotropy.posture", iso.posture,
              f"must name one of postures: {sorted(robot.postures)}")
    _check_number(source, "isotropy.characteristic_length", iso.characteristic_length,
                  low=0.0, low_inclusive=False)
    _check_vector(source, "isotropy.p_FP", iso.p_FP, 3)
    _check_number(source, "isotropy.condition_number", iso.condition_number, low=1.0)
    task = robot.task_geometry
    _check_number(source, "task_geometry.table_top_height", task.table_top_height)
    if task.start_posture not in robot.postures:
        _fail(source, "task_geometry.start_posture", task.start_posture,
              f"must name one of postures: {sorted(robot.postures)}")
    _check_vector(source, "task_geometry.p_WP_start", task.p_WP_start, 3)
    _check_vector(source, "task_geometry.rpy_WF", task.rpy_WF, 3)
    _check_number(source, "task_geometry.descent_length", task.descent_length, low=0.0)
    _check_vector(source, "task_geometry.slide_direction_W", task.slide_direction_W, 3)
    u = np.asarray(task.slide_direction_W)
    if abs(np.linalg.norm(u) - 1.0) > 1e-9 or abs(u[2]) > 1e-9:
        _fail(source, "task_geometry.slide_direction_W", task.slide_direction_W,
              "must be a horizontal unit vector (z = 0, norm 1)")
    _check_number(source, "task_geometry.slide_half_length", task.slide_half_length,
                  low=0.0)


def _inertia_matrix(I6: Sequence[float]) -> FloatArray:
    Ixx, Iyy, Izz, Ixy, Ixz, Iyz = I6
    return np.array([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]], dtype=float)


# ----------------------------------------------------------------------------------------
# Kinematics (numpy).
# ----------------------------------------------------------------------------------------

DhLike: TypeAlias = "DhRobot | ArrayLike"


def _as_dh_array(dh: DhLike) -> FloatArray:
    table = dh.dh_array() if isinstance(dh, DhRobot) else np.asarray(dh, dtype=float)
    if table.shape != (NUM_JOINTS, 4):
        raise DhRobotDataError(
            f"DH table has shape {table.shape}; expected ({NUM_JOINTS}, 4) "
            "with columns [a, d, alpha, theta_offset]"
        )
    return table


def dh_transform(
    a: ArrayLike, d: ArrayLike, alpha: ArrayLike, theta: ArrayLike
) -> FloatArray:
    """X_D(i-1)Di = Rz(θ)·Tz(d)·Tx(a)·Rx(α) as 4 × 4 homogeneous matrices, shape (..., 4, 4).

    The arguments broadcast against each other (scalars give one 4 × 4 matrix).
    """
    a, d, alpha, theta = np.broadcast_arrays(
        *(np.asarray(x, dtype=float) for x in (a, d, alpha, theta))
    )
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    X = np.zeros(theta.shape + (4, 4))
    X[..., 0, 0] = ct
    X[..., 0, 1] = -st * ca
    X[..., 0, 2] = st * sa
    X[..., 0, 3] = a * ct
    X[..., 1, 0] = st
    X[..., 1, 1] = ct * ca
    X[..., 1, 2] = -ct * sa
    X[..., 1, 3] = a * st
    X[..., 2, 1] = sa
    X[..., 2, 2] = ca
    X[..., 2, 3] = d
    X[..., 3, 3] = 1.0
    return X


def calc_X_BD(dh: DhLike, q: ArrayLike) -> FloatArray:
    """Poses X_BDᵢ of DH frames D0..D7 in the base frame B, shape (..., 8, 4, 4).

    ``q`` has shape (..., 7); X_BD[..., 0, :, :] = I (D0 = B).
    """
    table = _as_dh_array(dh)
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (NUM_JOINTS,):
        raise ValueError(f"q has shape {q.shape}; expected (..., {NUM_JOINTS})")
    X_local = dh_transform(table[:, 0], table[:, 1], table[:, 2], q + table[:, 3])
    X_BD = np.empty(q.shape[:-1] + (NUM_JOINTS + 1, 4, 4))
    X_BD[..., 0, :, :] = np.eye(4)
    for i in range(NUM_JOINTS):
        X_BD[..., i + 1, :, :] = X_BD[..., i, :, :] @ X_local[..., i, :, :]
    return X_BD


def calc_X_BF(dh: DhLike, q: ArrayLike) -> FloatArray:
    """Pose X_BF of the flange frame F (= DH frame 7) in B, shape (..., 4, 4)."""
    return calc_X_BD(dh, q)[..., NUM_JOINTS, :, :]


def calc_J_V_BP(dh: DhLike, q: ArrayLike, p_FP: ArrayLike) -> FloatArray:
    """Geometric Jacobian J_V_BP = [J_ω; J_v] (..., 6, 7) of point P fixed in link 7, in B.

    Column i: [z_B(i-1); z_B(i-1) × (p_BP − p_BD(i-1))], i.e. joint i's unit axis and the
    velocity of P for a unit rate of joint i. Order [angular; linear], as Drake's
    ``CalcJacobianSpatialVelocity``.
    """
    X_BD = calc_X_BD(dh, q)
    return _jacobian_from_frames(X_BD, np.asarray(p_FP, dtype=float))


def _jacobian_from_frames(X_BD: FloatArray, p_FP: FloatArray) -> FloatArray:
    X_BF = X_BD[..., NUM_JOINTS, :, :]
    p_BP = X_BF[..., :3, :3] @ p_FP + X_BF[..., :3, 3]  # (..., 3)
    z_B = X_BD[..., :NUM_JOINTS, :3, 2]  # (..., 7, 3): axis of joint i+1 = z of Dᵢ.
    p_B = X_BD[..., :NUM_JOINTS, :3, 3]  # (..., 7, 3): a point on that axis.
    J_w = z_B
    J_v = np.cross(z_B, p_BP[..., None, :] - p_B)
    return np.concatenate([J_w, J_v], axis=-1).swapaxes(-1, -2)  # (..., 6, 7)


def calc_homogeneous_jacobian(J_V_BP: ArrayLike, L: float) -> FloatArray:
    """J_h = [J_ω; J_v / L] (..., 6, 7): dimensionless (linear rows in units of L)."""
    J = np.array(J_V_BP, dtype=float)
    J[..., 3:, :] /= L
    return J


def calc_augmented_jacobian(
    J_V_BP: ArrayLike, L: float, posture_joint: int = 2
) -> FloatArray:
    """Homogeneous augmented Jacobian [J_v / L; J_ω; e_kᵀ] (..., 7, 7) of the task [X; q_k].

    ``posture_joint`` is the 1-based index k of the joint held by the posture task
    (Shah & Patel 2005, eqs. 15-17: φ(q) = q₂, ∂φ/∂q = e₂ᵀ).
    """
    J = np.asarray(J_V_BP, dtype=float)
    e_k = np.zeros(J.shape[:-2] + (1, NUM_JOINTS))
    e_k[..., 0, posture_joint - 1] = 1.0
    return np.concatenate([J[..., 3:, :] / L, J[..., :3, :], e_k], axis=-2)


def singular_values(M: ArrayLike) -> FloatArray:
    """Singular values (..., k), largest first."""
    return np.linalg.svd(np.asarray(M, dtype=float), compute_uv=False)


def condition_number(M: ArrayLike) -> float | FloatArray:
    """2-norm condition number σ_max / σ_min (inf if singular); batched over leading axes."""
    s = singular_values(M)
    with np.errstate(divide="ignore"):
        kappa = np.where(s[..., -1] > 0.0, s[..., 0] / s[..., -1], np.inf)
    return float(kappa) if kappa.ndim == 0 else kappa


def calc_isotropy_condition_number(robot: DhRobot) -> float:
    """κ([J_ω; J_v/L]) at the data's isotropic posture, L and operation point."""
    iso = robot.isotropy
    J = calc_J_V_BP(robot, robot.posture(iso.posture), iso.p_FP)
    return condition_number(calc_homogeneous_jacobian(J, iso.characteristic_length))


def solve_augmented_ik(
    dh: DhLike,
    p_FP: ArrayLike,
    p_BP_desired: ArrayLike,
    R_BF_desired: ArrayLike,
    q_guess: ArrayLike,
    *,
    posture_joint: int = 2,
    posture_value: float = 0.0,
    tolerance: float = 1e-12,
    max_iterations: int = 50,
) -> FloatArray:
    """Newton iteration on the square augmented task [p_BP; R_BF; q_k] = desired.

    Solves J_aug Δq = [p_err; θk_err; q_k,err] with J_aug = [J_v; J_ω; e_kᵀ] (7 × 7), starting
    at ``q_guess``. Raises DhIkError if the residual (m, rad) does not drop below
    ``tolerance`` within ``max_iterations``.
    """
    q = np.array(q_guess, dtype=float).reshape(NUM_JOINTS)
    p_BP_desired = np.asarray(p_BP_desired, dtype=float)
    R_BF_desired = np.asarray(R_BF_desired, dtype=float)
    p_FP = np.asarray(p_FP, dtype=float)
    k = posture_joint - 1
    error = math.inf
    for _ in range(max_iterations):
        X_BF = calc_X_BF(dh, q)
        p_BP = X_BF[:3, :3] @ p_FP + X_BF[:3, 3]
        # θk_err: the angle-axis vector, in B, of the rotation from F to the desired F.
        angle_axis = RotationMatrix(R_BF_desired @ X_BF[:3, :3].T).ToAngleAxis()
        residual = np.concatenate(
            [
                p_BP_desired - p_BP,
                angle_axis.angle() * angle_axis.axis(),
                [posture_value - q[k]],
            ]
        )
        error = float(np.max(np.abs(residual)))
        if error < tolerance:
            return q
        J = calc_J_V_BP(dh, q, p_FP)
        J_aug = np.vstack([J[3:], J[:3], np.eye(NUM_JOINTS)[k]])
        q = q + np.linalg.solve(J_aug, residual)
    raise DhIkError(
        f"augmented IK did not converge in {max_iterations} iterations "
        f"(residual {error:.3e} >= {tolerance:.1e})"
    )


# ----------------------------------------------------------------------------------------
# SDFormat writer.
# ----------------------------------------------------------------------------------------

_SHELL_RGBA = "0.93 0.55 0.14 1"  # Orange links.
_JOINT_RGBA = "0.30 0.31 0.33 1"  # Dark grey joint housings.
_BASE_RGBA = "0.20 0.20 0.22 1"
_MIN_VISUAL_LENGTH = 1e-6  # m; shorter segments get no cylinder.


def _num(x: float) -> str:
    """Shortest text that reads back as the same double (and '0' for ±0)."""
    x = float(x)
    return "0" if x == 0.0 else repr(x)


def _nums(xs: Sequence[float]) -> str:
    return " ".join(_num(x) for x in xs)


def _rpy_z_to(direction: FloatArray) -> tuple[float, float, float]:
    """Roll-pitch-yaw of a rotation whose z axis is ``direction`` (for cylinders).

    Closed form, roll = 0. Drake's RollPitchYaw(RotationMatrix.MakeFromOneVector(u, 2))
    picks another x axis (same cylinder, other angles), which would change the file text.
    """
    u = direction / np.linalg.norm(direction)
    # Rz(yaw)·Ry(pitch) applied to z = [cos(yaw) sin(pitch), sin(yaw) sin(pitch), cos(pitch)].
    pitch = math.acos(float(np.clip(u[2], -1.0, 1.0)))
    yaw = math.atan2(u[1], u[0]) if math.hypot(u[0], u[1]) > 1e-12 else 0.0
    return 0.0, pitch, yaw


def _visual_cylinder(
    name: str, p_start: FloatArray, p_end: FloatArray, radius: float, rgba: str
) -> str:
    direction = p_end - p_start
    length = float(np.linalg.norm(direction))
    centre = (p_start + p_end) / 2.0
    rpy = _rpy_z_to(direction)
    return (
        f'      <visual name="{name}">\n'
        f"        <pose>{_nums(np.round(centre, 12))} {_nums(np.round(rpy, 12))}</pose>\n"
        f"        <geometry><cylinder><radius>{_num(round(radius, 12))}</radius>"
        f"<length>{_num(round(length, 12))}</length></cylinder></geometry>\n"
        f"        <material><diffuse>{rgba}</diffuse></material>\n"
        f"      </visual>\n"
    )


def _visual_sphere(name: str, p: FloatArray, radius: float, rgba: str) -> str:
    return (
        f'      <visual name="{name}">\n'
        f"        <pose>{_nums(np.round(p, 12))} 0 0 0</pose>\n"
        f"        <geometry><sphere><radius>{_num(round(radius, 12))}</radius>"
        f"</sphere></geometry>\n"
        f"        <material><diffuse>{rgba}</diffuse></material>\n"
        f"      </visual>\n"
    )


def _link_visuals(robot: DhRobot, i: int) -> str:
    """Visuals of link i in its body frame Lᵢ, derived from the DH table.

    Link i (i >= 1) is drawn as the polyline Lᵢ origin → (0, 0, dᵢ) → (aᵢ, 0, dᵢ) = Dᵢ origin
    (tubes of radius r, spheres at the corners) plus the housing of joint i+1, a cylinder
    along zᵢ at Dᵢ's origin (the motor driving joint i+1 rides on link i). Link 0 (the base)
    carries a pedestal and joint 1's housing; link 7 ends in a flange disc whose outer face
    is the flange frame F.
    """
    r = robot.link_radius
    housing_radius = 1.15 * r
    housing_length = 2.4 * r
    out = []
    if i == 0:
        out.append(_visual_cylinder("pedestal", np.array([0.0, 0.0, 0.0]),
                                    np.array([0.0, 0.0, 0.04]), 1.8 * r, _BASE_RGBA))
        out.append(_visual_cylinder("housing_joint1", np.array([0.0, 0.0, 0.04]),
                                    np.array([0.0, 0.0, 0.04 + housing_length]),
                                    housing_radius, _JOINT_RGBA))
        return "".join(out)
    row = robot.dh_table[i - 1]
    p0 = np.zeros(3)
    p1 = np.array([0.0, 0.0, row.d])
    p2 = np.array([row.a, 0.0, row.d])
    z_distal = np.array([0.0, -math.sin(row.alpha), math.cos(row.alpha)])  # z_Dᵢ in Lᵢ.
    if abs(row.d) > _MIN_VISUAL_LENGTH:
        out.append(_visual_cylinder("tube_d", p0, p1, r, _SHELL_RGBA))
    if abs(row.a) > _MIN_VISUAL_LENGTH:
        out.append(_visual_sphere("elbow", p1, r, _SHELL_RGBA))
        out.append(_visual_cylinder("tube_a", p1, p2, r, _SHELL_RGBA))
    if i < NUM_JOINTS:
        out.append(_visual_cylinder(
            f"housing_joint{i + 1}", p2 - 0.5 * housing_length * z_distal,
            p2 + 0.5 * housing_length * z_distal, housing_radius, _JOINT_RGBA))
    else:
        out.append(_visual_cylinder("flange_disc", p2 - 0.012 * z_distal, p2,
                                    0.8 * r, _JOINT_RGBA))
    return "".join(out)


def _inertial_xml(link: LinkInertial) -> str:
    Ixx, Iyy, Izz, Ixy, Ixz, Iyz = link.I_LLcm
    return (
        "      <inertial>\n"
        f"        <pose>{_nums(link.p_LLcm)} 0 0 0</pose>\n"
        f"        <mass>{_num(link.mass)}</mass>\n"
        f"        <inertia><ixx>{_num(Ixx)}</ixx><iyy>{_num(Iyy)}</iyy>"
        f"<izz>{_num(Izz)}</izz><ixy>{_num(Ixy)}</ixy><ixz>{_num(Ixz)}</ixz>"
        f"<iyz>{_num(Iyz)}</iyz></inertia>\n"
        "      </inertial>\n"
    )


GENERATOR = "tools/rediestro/generate_model.py"
"""The script that writes the committed SDFormat file (named in the file's header)."""


def make_sdf_text(robot: DhRobot) -> str:
    """SDFormat 1.9 text of the arm, generated from the data (deterministic).

    Bodies ``link0``..``link7``; revolute joints ``joint1``..``joint7`` with limits, effort,
    velocity and damping from the data; frames ``dh1``..``dh6`` (DH frames 1..6) and
    ``flange`` (DH frame 7) written exactly as the DH table (one translation and a single
    x rotation each; link i+1 sits on ``dh{i}`` turned by θ_offset about z), so the
    SDFormat chain reproduces the DH forward kinematics to rounding. Visual geometry only:
    the arm has no collision geometry (contact is modelled only on the tool pad and table).
    """
    validate_dh_robot(robot)
    lines: list[str] = []
    lines.append('<?xml version="1.0"?>\n')
    lines.append(
        f"<!-- GENERATED by {GENERATOR} from {robot.name}.yaml: do not edit by hand. -->\n"
    )
    lines.append(
        "<!-- Standard DH: X_D(i-1)Di = Rz(q_i + theta_offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i).\n"
        "     link_i's frame = DH frame i-1 turned by theta_i about z (joint i's axis);\n"
        "     frame dh_i = DH frame i; frame flange = DH frame 7 (tool along +z).\n"
        "     Visual geometry only: no collision geometry on the arm. -->\n"
    )
    lines.append('<sdf version="1.9">\n')
    lines.append(f'  <model name="{robot.name}">\n')
    for i in range(NUM_JOINTS + 1):
        lines.append(f'    <link name="link{i}">\n')
        if i >= 1:
            parent_frame = "link0" if i == 1 else f"dh{i - 1}"
            offset = robot.dh_table[i - 1].theta_offset
            lines.append(
                f'      <pose relative_to="{parent_frame}">0 0 0 0 0 {_num(offset)}</pose>\n'
            )
        lines.append(_inertial_xml(robot.links[i]))
        lines.append(_link_visuals(robot, i))
        lines.append("    </link>\n")
        if i >= 1:
            joint = robot.joints[i - 1]
            lines.append(
                f'    <joint name="joint{i}" type="revolute">\n'
                f"      <parent>link{i - 1}</parent>\n"
                f"      <child>link{i}</child>\n"
                "      <axis>\n"
                "        <xyz>0 0 1</xyz>\n"
                f"        <limit><lower>{_num(joint.position_lower)}</lower>"
                f"<upper>{_num(joint.position_upper)}</upper>"
                f"<effort>{_num(joint.effort_limit)}</effort>"
                f"<velocity>{_num(joint.velocity_limit)}</velocity></limit>\n"
                f"        <dynamics><damping>{_num(joint.damping)}</damping></dynamics>\n"
                "      </axis>\n"
                f"      <drake:rotor_inertia>{_num(joint.rotor_inertia)}</drake:rotor_inertia>\n"
                f"      <drake:gear_ratio>{_num(joint.gear_ratio)}</drake:gear_ratio>\n"
                "    </joint>\n"
            )
            row = robot.dh_table[i - 1]
            frame_name = "flange" if i == NUM_JOINTS else f"dh{i}"
            lines.append(
                f'    <frame name="{frame_name}" attached_to="link{i}">\n'
                f'      <pose relative_to="link{i}">{_num(row.a)} 0 {_num(row.d)} '
                f"{_num(row.alpha)} 0 0</pose>\n"
                "    </frame>\n"
            )
    lines.append("  </model>\n")
    lines.append("</sdf>\n")
    return "".join(lines)
