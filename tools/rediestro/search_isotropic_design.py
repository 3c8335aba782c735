#!/usr/bin/env python3
"""Search a 7R Denavit-Hartenberg design that is kinematically isotropic and suits the task.

REDIESTRO's real DH table is not public. This design tool builds an honest stand-in on
REDIESTRO's own principle (Angeles, Ranjbaran & Patel, ICRA 1992; Ranjbaran, Angeles,
González-Palacios & Patel, J. Intelligent and Robotic Systems 14, 1995): at one posture
q_iso the dimensionally homogeneous Jacobian

    J_h = [J_ω; J_v / L]          (6 × 7, at the tool centre point P, p_FP = [0, 0, 0.08] m)

is isotropic, J_h J_hᵀ = σ² I₆ (σ² = 7/3), i.e. κ(J_h) = 1, for a characteristic length L
found with the design. The same design must suit the paper's surface-cleaning task with the
posture task q₂ = 0 (Shah & Patel 2005, eqs. 15-17): P descends 0.45 m vertically onto a
horizontal table top, pad facing down, then slides ±0.15 m along a horizontal line, at
constant orientation; along the path the homogeneous augmented Jacobian
[J_v/L; J_ω; e₂ᵀ] (7 × 7) should stay well conditioned (κ ≤ ~10) and the joints >= ~15°
from their limits.

Why the isotropic posture is not the task posture. Isotropy gives J_hᵀJ_h = σ²(I₇ − n nᵀ)
with n the unit null vector. P lies on joint 7's axis, so column 7 of J_h is [e₇; 0] and
n₇² = 1 − 1/σ² = 4/7; if the pad faced down at q_iso (e₇ = −e₁), columns 1 and 7 would give
e₁·e₇ = −1 = −σ² n₁ n₇, hence 1 + ρ²/L² = σ²(1 − n₁²) and ρ = sqrt(7/12)·L = 0.76 L for the
horizontal distance ρ of P from the base axis. Isotropic 7R chains are long compared with L
(this search finds Σ sqrt(a² + d²) ≈ 7-9 L), so a ~1 m arm has L ≈ 0.13-0.16 m and its
pad-down isotropic posture would put P ~0.1 m from the base axis, over the robot's own base,
not over a table in front of it. So the design is isotropic at a folded posture q_iso, and
the task runs at other postures whose conditioning is optimised with the same L.

Method (seeded, so reruns give the same design):

1. Stage 1, random starts: scipy.optimize.least_squares over the DH lengths a, d, the
   twists α, the isotropic joint angles θ_iso and log L, on the isotropy residuals (the
   upper triangle of J_h J_hᵀ / (tr(J_h J_hᵀ)/6) − I₆) and plausibility hinges: each of
   links 1..6 spans sqrt(a² + d²) >= 0.10 m, the chain Σ sqrt(a² + d²) is 0.90..1.20 m,
   shoulder height d₁ 0.15..0.40 m, flange offset d₇ 0.06..0.15 m; a small push towards a
   larger L, then a clean re-solve. Kept if κ(J_h) < 1 + 1e-8.
2. Stage 2, per design: random contact postures θ_c solved for pad down (z_F = −z_B), the
   contact point 0.35..0.65 m in front of the base axis at 0.02..0.35 m height, and q_iso
   within the joint limits (−20°) when the limits are centred on θ_c; from each, a path 20%
   of the real size is tracked by Newton continuation (q₂ held) for a radial and a lateral
   slide and scored by its worst augmented κ.
3. Stage 3, for the best few: one least-squares problem over the design, θ_c and 12 path
   samples: isotropy and all the above, plus the samples' pose, log κ_aug, a hinge at
   κ_aug = 8, joint-limit margins (hinge at 25°), a link radius of clearance above the
   table and the floor; a homotopy grows the path from 40% to its real size, raises the
   isotropy weight from 30 to 3000 (a penalty method), and last presses the worst κ_aug
   harder (hinge at 6, weight 5).
4. The winner's isotropy is polished, it is rounded (lengths to 1 µm, angles to
   1 µrad), turned about z_B so the contact point lies on +x_W with x_F along +x_W
   (R_WF = RotX(π)), the contact point is rounded to the centimetre for the scene,
   θ_offset := θ at the contact posture (q = 0 there: the joint limits are centred on the
   task, and q₂ = 0 is the posture task's home), cleaning_start is solved 0.45 m above it,
   and the whole path is re-solved by Newton continuation from cleaning_start in 1 mm steps.
   Designs with a joint-limit margin < 15°, less than 3 cm of clearance over the table or a
   reach (max |p_BF| over random q) outside 0.8..1.1 m are rejected; the one with the lowest
   worst path κ_aug wins.
5. Mass properties are estimated by formula (aluminium tubes along the DH polyline plus
   actuator masses at the joints); see ``estimate_link_inertials``.

``--write`` rewrites models/rediestro/rediestro.yaml (with its comments) from the result;
then run ``python3 -m rediestro.generate_model`` to regenerate the SDFormat file.
``--evaluate`` only re-checks the YAML as it is (path, figures), e.g. after dropping in a
real DH table and postures.

This script is a design tool (about 5 minutes; ``--cache`` makes re-runs of the
last step take seconds); it is not run by the tests. Run it from the repository root as
``PYTHONPATH=tools python3 -m rediestro.search_isotropic_design`` (tools/rediestro/README.md).
It uses scipy (the ``design`` extra: ``pip install -e ".[design]"``); the tjhic_drake
package does not.
"""

from __future__ import annotations

import argparse
import math
import pickle
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.optimize
from pydrake.math import RollPitchYaw, RotationMatrix

from rediestro.dh_robot import (
    NUM_JOINTS,
    DhIkError,
    DhRobot,
    DhRobotDataError,
    calc_augmented_jacobian,
    calc_homogeneous_jacobian,
    calc_isotropy_condition_number,
    calc_J_V_BP,
    calc_X_BD,
    calc_X_BF,
    condition_number,
    dh_robot_from_yaml_text,
    load_dh_robot,
    singular_values,
    solve_augmented_ik,
)

REPO = Path(__file__).resolve().parents[2]
YAML_PATH = REPO / "models" / "rediestro" / "rediestro.yaml"

P_FP = np.array([0.0, 0.0, 0.08])  # TCP: 0.03 m F/T sensor + 0.05 m eraser pad.
DESCENT = 0.45  # m, vertical approach to the table top.
SLIDE = 0.15  # m, half length of the slide line.
POSTURE_JOINT = 2  # The posture task holds q2 = 0 (Shah & Patel 2005, eq. 15).
LINK_RADIUS = 0.055  # m, visual tube radius (estimate); also used for clearance.
# Joint limits in q (deg), iiwa-like estimate: roll joints ±170°, "pitch" joints ±120°.
LIMITS_DEG = np.array([170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0])
LIMITS = np.radians(LIMITS_DEG)
MARGIN_TARGET = math.radians(25.0)  # Hinge in stage 3 (the goal is >= 15°).
Z_B = np.array([0.0, 0.0, 1.0])
TABLE_FRONT_GAP = 0.15  # m, table front edge = contact point x minus this (final check).

# Path samples used in stages 2-3 (the final check uses 1 mm steps).
DESCENT_SAMPLES = DESCENT * np.arange(1, 7) / 6.0  # Heights of P above the table top.
SLIDE_SAMPLES = SLIDE * np.array([-1.0, -2.0 / 3.0, -1.0 / 3.0, 1.0 / 3.0, 2.0 / 3.0, 1.0])

# ----------------------------------------------------------------------------------------
# Design and candidate vectors.
# ----------------------------------------------------------------------------------------
# Design x_d (25) = [a1..a6, d1..d7, alpha1..alpha6, theta2..theta6 at q_iso, log L];
# a7 = alpha7 = 0 (flange on joint 7's axis), theta_offset = 0 during the search, and
# theta1 = theta7 = 0 at q_iso: joint 1 turns the whole arm about z_B and joint 7 spins the
# tool about its own axis through P, so neither changes a condition number.
# Candidate = design + theta_c (7, the posture at the table contact point, the centre of
# the slide line) + 12 path samples (theta1, theta3..theta7 each; theta2 = theta_c2, the
# posture task). The slide direction psi (0 = radial, 90° = lateral) is a discrete choice.
N_DESIGN = 25
N_SAMPLES = len(DESCENT_SAMPLES) + len(SLIDE_SAMPLES)
CHAIN_RANGE = (0.90, 1.20)  # m, Σ sqrt(a² + d²) (base-to-flange polyline).
REACH_RANGE = (0.80, 1.10)  # m, max |p_BF| over the joint space (checked at the end).
MIN_SPAN = 0.10  # m, sqrt(a² + d²) of links 1..6.
CONTACT_RHO = (0.35, 0.65)  # m, contact point's distance in front of the base axis.
CONTACT_HEIGHT = (0.02, 0.35)  # m, table top above the base frame.
STAGE2_SCALE = 0.2  # Stage 2 tracks a path this fraction of the real one.


@dataclass
class Design:
    table: np.ndarray  # (7, 4) [a, d, alpha, theta_offset = 0].
    theta_iso: np.ndarray  # (7,)
    L: float


@dataclass
class Candidate:
    design: Design
    theta_c: np.ndarray  # (7,) posture at the contact point.
    psi: float  # slide direction from the radial direction about z_B (rad).
    thetas: np.ndarray  # (12, 7) path samples.
    scale: float = 1.0  # task size as a fraction of the real one (homotopy in stage 3).


def unpack_design(x: np.ndarray) -> Design:
    a = np.append(x[0:6], 0.0)
    d = x[6:13]
    alpha = np.append(x[13:19], 0.0)
    theta_iso = np.concatenate([[0.0], x[19:24], [0.0]])
    table = np.column_stack([a, d, alpha, np.zeros(7)])
    return Design(table=table, theta_iso=theta_iso, L=float(math.exp(x[24])))


def pack_design(design: Design) -> np.ndarray:
    t = design.table
    return np.concatenate(
        [t[:6, 0], t[:, 1], t[:6, 2], design.theta_iso[1:6], [math.log(design.L)]]
    )


def design_bounds() -> tuple[np.ndarray, np.ndarray]:
    lo = np.concatenate([np.zeros(6), [0.15], -0.45 * np.ones(5), [0.06],
                         -math.pi * np.ones(6), -2 * math.pi * np.ones(5),
                         [math.log(0.05)]])
    hi = np.concatenate([0.45 * np.ones(6), [0.40], 0.45 * np.ones(5), [0.15],
                         math.pi * np.ones(6), 2 * math.pi * np.ones(5), [math.log(1.0)]])
    return lo, hi


def pack_candidate(c: Candidate) -> np.ndarray:
    free = np.column_stack([c.thetas[:, 0], c.thetas[:, 2:]])
    return np.concatenate([pack_design(c.design), c.theta_c, free.ravel()])


def unpack_candidate(x: np.ndarray, psi: float, scale: float = 1.0) -> Candidate:
    design = unpack_design(x[:N_DESIGN])
    theta_c = x[N_DESIGN:N_DESIGN + 7]
    free = x[N_DESIGN + 7:].reshape(N_SAMPLES, 6)
    thetas = np.empty((N_SAMPLES, 7))
    thetas[:, 0] = free[:, 0]
    thetas[:, 1] = theta_c[1]
    thetas[:, 2:] = free[:, 1:]
    return Candidate(design=design, theta_c=theta_c, psi=psi, thetas=thetas, scale=scale)


def hinge(x: np.ndarray | float) -> np.ndarray:
    return np.atleast_1d(np.maximum(np.asarray(x, dtype=float), 0.0))


def wrap(angle: np.ndarray | float) -> np.ndarray:
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi


def isotropy_residuals(design: Design) -> np.ndarray:
    """Upper triangle of J_h J_hᵀ / (tr(J_h J_hᵀ)/6) − I₆ (zero ⇔ κ(J_h) = 1)."""
    J = calc_J_V_BP(design.table, design.theta_iso, P_FP)
    J_h = calc_homogeneous_jacobian(J, design.L)
    M = J_h @ J_h.T
    M = M / (np.trace(M) / 6.0)
    return (M - np.eye(6))[np.triu_indices(6)]


def plausibility_residuals(design: Design) -> np.ndarray:
    spans = np.hypot(design.table[:, 0], design.table[:, 1])
    chain = spans.sum()
    return np.concatenate([hinge(MIN_SPAN - spans[:6]), hinge(CHAIN_RANGE[0] - chain),
                           hinge(chain - CHAIN_RANGE[1])])


def design_residuals(design: Design, push_L: float = 0.0) -> np.ndarray:
    """Stage 1: isotropy and plausibility; ``push_L`` > 0 favours a larger L."""
    return np.concatenate([10.0 * isotropy_residuals(design),
                           10.0 * plausibility_residuals(design),
                           [push_L * 0.3 / design.L]])


def isotropy_kappa(design: Design) -> float:
    J = calc_J_V_BP(design.table, design.theta_iso, P_FP)
    return condition_number(calc_homogeneous_jacobian(J, design.L))


def contact_frame(table: np.ndarray, theta_c: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(p_BP, R_BF at the contact posture, radial unit r̂, lateral unit t̂)."""
    X_BF = calc_X_BF(table, theta_c)
    p_c = X_BF[:3, :3] @ P_FP + X_BF[:3, 3]
    r_hat = np.array([p_c[0], p_c[1], 0.0])
    r_hat /= max(np.linalg.norm(r_hat), 1e-9)
    return p_c, X_BF[:3, :3], r_hat, np.cross(Z_B, r_hat)


def slide_unit(r_hat: np.ndarray, t_hat: np.ndarray, psi: float) -> np.ndarray:
    return math.cos(psi) * r_hat + math.sin(psi) * t_hat


def contact_residuals(design: Design, theta_c: np.ndarray) -> np.ndarray:
    """Pad down at the contact posture, contact point placement, q_iso within limits."""
    p_c, R_c, _, _ = contact_frame(design.table, theta_c)
    rho = math.hypot(p_c[0], p_c[1])
    q_iso = wrap(design.theta_iso[1:6] - theta_c[1:6])
    return np.concatenate([
        100.0 * (R_c[:, 2] + Z_B),
        100.0 * hinge(CONTACT_RHO[0] - rho), 100.0 * hinge(rho - CONTACT_RHO[1]),
        100.0 * hinge(CONTACT_HEIGHT[0] - p_c[2]),
        100.0 * hinge(p_c[2] - CONTACT_HEIGHT[1]),
        100.0 * hinge(np.abs(q_iso) - (LIMITS[1:6] - math.radians(20.0))),
    ])


def sample_targets(p_c: np.ndarray, u: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """(12, 3) targets: the descent samples (top last), then the slide samples."""
    down = [p_c + scale * h * Z_B for h in DESCENT_SAMPLES]
    slide = [p_c + scale * s * u for s in SLIDE_SAMPLES]
    return np.array(down + slide)


def polyline_points(X_BD: np.ndarray, table: np.ndarray) -> np.ndarray:
    """(..., 14, 3) vertices of the links' DH polylines: corners and DH-frame origins."""
    o = X_BD[..., :, :3, 3]  # (..., 8, 3)
    z = X_BD[..., :, :3, 2]
    corners = o[..., :7, :] + table[:, 1][:, None] * z[..., :7, :]
    return np.concatenate([corners, o[..., 1:, :]], axis=-2)


def clearance_residuals(X_BD: np.ndarray, table: np.ndarray, p_c: np.ndarray,
                        r_hat: np.ndarray, link_radius: float) -> np.ndarray:
    """Arm vertices over the table stay a link radius + 1 cm above it; all above the floor."""
    pts = polyline_points(X_BD, table)
    over_table = pts @ r_hat > (p_c @ r_hat - 0.30)
    r_clear = (hinge(p_c[2] + link_radius + 0.01 - pts[..., 2]) * over_table).ravel()
    r_floor = hinge(0.05 - pts[..., 2:, 2]).ravel()
    return np.concatenate([r_clear, r_floor])


def path_residuals(c: Candidate, kappa_hinge: tuple[float, float] = (8.0, 0.5)
                   ) -> np.ndarray:
    """Pose, conditioning, joint-margin and clearance residuals of the 12 path samples."""
    table, L = c.design.table, c.design.L
    p_c, R_c, r_hat, t_hat = contact_frame(table, c.theta_c)
    targets = sample_targets(p_c, slide_unit(r_hat, t_hat, c.psi), c.scale)
    X_BD = calc_X_BD(table, c.thetas)  # (12, 8, 4, 4)
    R_BF = X_BD[:, 7, :3, :3]
    p_BP = R_BF @ P_FP + X_BD[:, 7, :3, 3]
    all_thetas = np.vstack([c.thetas, c.theta_c])
    J = calc_J_V_BP(table, all_thetas, P_FP)
    kappa = condition_number(calc_augmented_jacobian(J, L, POSTURE_JOINT))
    q = c.thetas - c.theta_c
    return np.concatenate([
        100.0 * (p_BP - targets).ravel(),
        100.0 * (R_BF - R_c).ravel(),
        np.log(kappa),
        kappa_hinge[1] * hinge(kappa - kappa_hinge[0]),
        100.0 * hinge(np.abs(q) - (LIMITS - MARGIN_TARGET)).ravel(),
        100.0 * clearance_residuals(np.concatenate([X_BD, calc_X_BD(table, c.theta_c)[None]]),
                                   table, p_c, r_hat, LINK_RADIUS),
        0.05 * np.diff(c.thetas[:6], axis=0).ravel(),
        0.05 * np.diff(c.thetas[6:], axis=0).ravel(),
    ])


def candidate_residuals(c: Candidate, w_iso: float = 30.0,
                        kappa_hinge: tuple[float, float] = (8.0, 0.5)) -> np.ndarray:
    return np.concatenate([
        w_iso * isotropy_residuals(c.design),
        100.0 * plausibility_residuals(c.design),
        contact_residuals(c.design, c.theta_c),
        path_residuals(c, kappa_hinge),
    ])


# ----------------------------------------------------------------------------------------
# Path tracking.
# ----------------------------------------------------------------------------------------


def line(p0: np.ndarray, p1: np.ndarray, step: float) -> np.ndarray:
    """Points from p0 (excluded) to p1 (included) no more than ``step`` apart."""
    n = max(1, int(math.ceil(np.linalg.norm(p1 - p0) / step)))
    s = np.arange(1, n + 1) / n
    return p0 + s[:, None] * (p1 - p0)


def track(table: np.ndarray, q: np.ndarray, targets: np.ndarray, R_BF: np.ndarray,
          posture_value: float, p_FP: np.ndarray = P_FP) -> np.ndarray:
    """Newton continuation of the augmented task through ``targets`` (K, 3); (K, 7)."""
    qs = []
    for p in targets:
        q = solve_augmented_ik(table, p_FP, p, R_BF, q, posture_joint=POSTURE_JOINT,
                               posture_value=posture_value, tolerance=1e-11,
                               max_iterations=30)
        qs.append(q)
    return np.array(qs)


def track_samples(table: np.ndarray, q0: np.ndarray, p0: np.ndarray, direction: np.ndarray,
                  distances: np.ndarray, R_BF: np.ndarray, posture_value: float,
                  step: float = 0.005) -> list[np.ndarray]:
    """Continuation from (q0, p0) along p0 + s·direction; configurations at ``distances``."""
    out = []
    q = q0
    prev = 0.0
    for s in distances:
        q = track(table, q, line(p0 + prev * direction, p0 + s * direction, step), R_BF,
                  posture_value)[-1]
        out.append(q)
        prev = s
    return out


def samples_by_continuation(design: Design, theta_c: np.ndarray, psi: float,
                            scale: float = 1.0) -> np.ndarray | None:
    """Path sample configurations (12, 7) by 5 mm continuation from theta_c, or None."""
    p_c, R_c, r_hat, t_hat = contact_frame(design.table, theta_c)
    u = slide_unit(r_hat, t_hat, psi)
    args = (R_c, theta_c[1])
    plus = SLIDE_SAMPLES[SLIDE_SAMPLES > 0]
    minus = -SLIDE_SAMPLES[SLIDE_SAMPLES < 0][::-1]
    try:
        down = track_samples(design.table, theta_c, p_c, Z_B, scale * DESCENT_SAMPLES,
                             *args)
        right = track_samples(design.table, theta_c, p_c, u, scale * plus, *args)
        left = track_samples(design.table, theta_c, p_c, -u, scale * minus, *args)
    except (DhIkError, np.linalg.LinAlgError):
        return None
    return np.array(down + left[::-1] + right)


# ----------------------------------------------------------------------------------------
# Evaluation of a finished robot (the data as it will be written).
# ----------------------------------------------------------------------------------------


@dataclass
class PathReport:
    q_path: np.ndarray  # (N, 7) along the path, start first.
    s_path: np.ndarray  # (N,) arc length (m).
    n_descent: int  # index of the contact point (end of the descent).
    kappa: np.ndarray  # (N,) κ([J_v/L; J_ω; e₂ᵀ]).
    sigma_min_si: np.ndarray  # (N,) σ_min of the unscaled [J_v; J_ω; e₂ᵀ].
    sigma_max_si: np.ndarray  # (N,) σ_max of the unscaled [J_v; J_ω; e₂ᵀ].
    margin: np.ndarray  # (N,) min over joints of the distance to a limit (rad).
    margin_joint: np.ndarray  # (N,) the joint (1-based) with that smallest margin.
    min_clearance: float  # min height above the table top of an arm vertex over the table.
    max_step: float  # largest joint step between consecutive path points (rad).


def path_points(p_start: np.ndarray, descent: float, u: np.ndarray, half: float,
                step: float = 0.001) -> tuple[np.ndarray, np.ndarray, int]:
    """The task path: start → down to contact → +half·u → −half·u → contact."""
    p_c = p_start - descent * Z_B
    legs = [(p_start, p_c), (p_c, p_c + half * u), (p_c + half * u, p_c - half * u),
            (p_c - half * u, p_c)]
    pts = [p_start[None]]
    for a, b in legs:
        pts.append(line(a, b, step))
    n_descent = len(pts[1])
    pts = np.concatenate(pts)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    return pts, s, n_descent


def evaluate_path(robot: DhRobot, step: float = 0.001) -> PathReport:
    """Newton continuation from cleaning_start along the task path (``step`` apart)."""
    task = robot.task_geometry
    table = robot.dh_array()
    L = robot.isotropy.characteristic_length
    p_FP = np.asarray(robot.isotropy.p_FP)
    q0 = robot.posture(task.start_posture)
    R_WF = RotationMatrix(RollPitchYaw(task.rpy_WF)).matrix()
    pts, s, n_descent = path_points(np.asarray(task.p_WP_start), task.descent_length,
                                    np.asarray(task.slide_direction_W),
                                    task.slide_half_length, step)
    q_path = np.vstack([q0, track(table, q0, pts[1:], R_WF, 0.0, p_FP)])
    J = calc_J_V_BP(table, q_path, p_FP)
    J_aug_h = calc_augmented_jacobian(J, L, POSTURE_JOINT)
    sv_si = singular_values(calc_augmented_jacobian(J, 1.0, POSTURE_JOINT))
    lower, upper = robot.position_lower(), robot.position_upper()
    margins = np.minimum(q_path - lower, upper - q_path)
    X_BD = calc_X_BD(table, q_path)
    pts_arm = polyline_points(X_BD, table)
    # Over the table: beyond its front edge, TABLE_FRONT_GAP in front of the contact point.
    over = pts_arm[..., 0] > (task.p_WP_start[0] - TABLE_FRONT_GAP)
    clearance = np.where(over, pts_arm[..., 2] - task.table_top_height, np.inf)
    return PathReport(
        q_path=q_path, s_path=s, n_descent=n_descent, kappa=condition_number(J_aug_h),
        sigma_min_si=sv_si[:, -1], sigma_max_si=sv_si[:, 0], margin=margins.min(axis=1),
        margin_joint=margins.argmin(axis=1) + 1, min_clearance=float(clearance.min()),
        max_step=float(np.abs(np.diff(q_path, axis=0)).max()))


def estimate_reach(table: np.ndarray, rng: np.random.Generator, n: int = 20000) -> float:
    """Largest |p_BF| (base origin to flange) over random joint positions (m)."""
    q = rng.uniform(-LIMITS, LIMITS, size=(n, 7))
    return float(np.linalg.norm(calc_X_BF(table, q)[:, :3, 3], axis=1).max())


# ----------------------------------------------------------------------------------------
# Mass properties by formula.
# ----------------------------------------------------------------------------------------

ALUMINIUM_DENSITY = 2700.0  # kg/m³.
TUBE_WALL = 0.005  # m, tube wall thickness (estimate).
SHELL_ALLOWANCE = 1.5  # × tube mass: covers, cabling, flanges, bolts (estimate).
# Actuator (motor + harmonic drive + brake + encoder + driver) of joint i, carried on link
# i-1 at the origin of DH frame i-1 (estimate, in line with 7-kg-payload arms).
ACTUATOR_MASS = np.array([3.0, 3.0, 2.3, 2.3, 1.6, 1.1, 1.1])
FLANGE_MASS = 0.3  # kg, flange plate of link 7 (estimate).
BASE_MASS = 4.0  # kg, link0: pedestal + joint-1 actuator (estimate).


def _tube_inertia(m: float, r_o: float, r_i: float, length: float) -> np.ndarray:
    """Hollow cylinder along its own z, about its centre."""
    I_ax = 0.5 * m * (r_o**2 + r_i**2)
    I_tr = m * (3.0 * (r_o**2 + r_i**2) + length**2) / 12.0
    return np.diag([I_tr, I_tr, I_ax])


def _axis_to(u: np.ndarray) -> np.ndarray:
    """A rotation whose z column is u (the inertias it turns are symmetric about z, so
    the choice of x does not matter)."""
    return RotationMatrix.MakeFromOneVector(u, 2).matrix()


def estimate_link_inertials(table: np.ndarray, r: float) -> list[dict]:
    """Masses, COMs and inertias (about COM, in Lᵢ) of link0..link7 from the DH table.

    Link i (i >= 1) = aluminium tubes of outer radius r and wall TUBE_WALL along the DH
    polyline (0,0,0) → (0,0,dᵢ) → (aᵢ,0,dᵢ), times SHELL_ALLOWANCE, plus the actuator of
    joint i+1 (a solid cylinder of radius r, length 2.4 r, along z_Dᵢ at Dᵢ's origin); link 7
    carries the flange plate instead. Link 0 is BASE_MASS as a solid cylinder.
    """
    out = []
    h0 = 0.04 + 2.4 * r
    R0 = 1.8 * r
    I0 = np.diag([BASE_MASS * (3 * R0**2 + h0**2) / 12] * 2 + [0.5 * BASE_MASS * R0**2])
    out.append(dict(mass=BASE_MASS, p=np.array([0.0, 0.0, h0 / 2]), I=I0))
    r_i = r - TUBE_WALL
    area = math.pi * (r**2 - r_i**2)
    for i in range(NUM_JOINTS):
        a, d, alpha, _ = table[i]
        parts = []  # (mass, centre, inertia about centre in L).
        if abs(d) > 1e-9:
            m = ALUMINIUM_DENSITY * area * abs(d) * SHELL_ALLOWANCE
            parts.append((m, np.array([0.0, 0.0, d / 2]), _tube_inertia(m, r, r_i, abs(d))))
        if abs(a) > 1e-9:
            m = ALUMINIUM_DENSITY * area * a * SHELL_ALLOWANCE
            R = _axis_to(np.array([1.0, 0.0, 0.0]))
            parts.append((m, np.array([a / 2, 0.0, d]),
                          R @ _tube_inertia(m, r, r_i, a) @ R.T))
        R = _axis_to(np.array([0.0, -math.sin(alpha), math.cos(alpha)]))  # z_Dᵢ in Lᵢ.
        if i < NUM_JOINTS - 1:
            m = ACTUATOR_MASS[i + 1]
            length = 2.4 * r
            I = np.diag([m * (3 * r**2 + length**2) / 12] * 2 + [0.5 * m * r**2])
        else:
            m = FLANGE_MASS
            I = np.diag([m * (3 * (0.8 * r)**2 + 0.012**2) / 12] * 2
                        + [0.5 * m * (0.8 * r)**2])
        parts.append((m, np.array([a, 0.0, d]), R @ I @ R.T))
        mass = sum(p[0] for p in parts)
        com = sum(p[0] * p[1] for p in parts) / mass
        I_com = np.zeros((3, 3))
        for m, c, I in parts:
            dc = c - com
            I_com += I + m * (dc @ dc * np.eye(3) - np.outer(dc, dc))
        out.append(dict(mass=mass, p=com, I=I_com))
    return out


# ----------------------------------------------------------------------------------------
# Search.
# ----------------------------------------------------------------------------------------


def random_design(rng: np.random.Generator) -> np.ndarray:
    lo, hi = design_bounds()
    x = np.empty(N_DESIGN)
    x[0:6] = rng.uniform(0.0, 0.3, 6)
    x[6] = rng.uniform(0.15, 0.35)
    x[7:12] = rng.uniform(-0.3, 0.3, 5)
    x[12] = rng.uniform(0.06, 0.12)
    x[13:19] = rng.choice([-1.0, 1.0], 6) * rng.uniform(0.3, 2.8, 6)
    x[19:24] = rng.uniform(-math.pi, math.pi, 5)
    x[24] = math.log(rng.uniform(0.1, 0.3))
    return np.clip(x, lo + 1e-9, hi - 1e-9)


def stage1(rng: np.random.Generator, n_starts: int) -> list[np.ndarray]:
    """Isotropic, plausible designs from random starts (pushed towards a larger L)."""
    lo, hi = design_bounds()
    found = []
    for _ in range(n_starts):
        x = random_design(rng)
        for push in (0.0, 0.05, 0.0):
            x = scipy.optimize.least_squares(
                lambda x: design_residuals(unpack_design(x), push), x, bounds=(lo, hi),
                xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=1000).x
        if isotropy_kappa(unpack_design(x)) < 1.0 + 1e-8 and not np.any(
                plausibility_residuals(unpack_design(x)) > 1e-9):
            found.append(x)
    return found


def score(c: Candidate) -> tuple[float, float]:
    """(worst κ_aug over samples and contact, smallest joint margin in rad)."""
    J = calc_J_V_BP(c.design.table, np.vstack([c.thetas, c.theta_c]), P_FP)
    kappa = condition_number(calc_augmented_jacobian(J, c.design.L, POSTURE_JOINT))
    margin = float(np.min(LIMITS - np.abs(c.thetas - c.theta_c)))
    return float(np.max(kappa)), margin


def stage2(x: np.ndarray, rng: np.random.Generator, n_starts: int,
           scale: float = STAGE2_SCALE) -> list[tuple[float, Candidate]]:
    """Task placements for a design: contact posture, slide direction, samples.

    The path is tracked at ``scale`` times its real size (stage 3 grows it to 1); returns
    (worst κ_aug, candidate) for every placement that tracks.
    """
    design = unpack_design(x)
    out = []
    for _ in range(n_starts):
        theta0 = rng.uniform(-math.pi, math.pi, 7)
        res = scipy.optimize.least_squares(
            lambda th: contact_residuals(design, th), theta0, max_nfev=300)
        if np.max(np.abs(contact_residuals(design, res.x))) > 1e-6:
            continue
        theta_c = res.x
        for psi in (0.0, math.pi / 2):
            thetas = samples_by_continuation(design, theta_c, psi, scale)
            if thetas is None:
                continue
            c = Candidate(design=design, theta_c=theta_c, psi=psi, thetas=thetas,
                          scale=scale)
            worst, margin = score(c)
            if margin >= math.radians(10.0):
                out.append((worst, c))
    return out


# (task scale, isotropy weight, (κ_aug hinge threshold, hinge weight), max_nfev)
STAGE3_SCHEDULE = (
    (0.4, 30.0, (8.0, 0.5), 150),
    (0.6, 30.0, (8.0, 0.5), 150),
    (0.8, 30.0, (8.0, 0.5), 150),
    (1.0, 30.0, (8.0, 0.5), 150),
    (1.0, 300.0, (8.0, 0.5), 150),
    (1.0, 3000.0, (8.0, 0.5), 150),
    (1.0, 3000.0, (6.0, 5.0), 200),  # Then press the worst κ_aug down harder.
)


def stage3(c: Candidate, schedule: tuple = STAGE3_SCHEDULE) -> Candidate:
    """Joint least squares over design, contact posture and path samples.

    A homotopy: each solve grows the path (task scale), stiffens the isotropy (weight) or
    presses the worst κ_aug, starting from the previous solution, so the end is isotropic
    and on the full path.
    """
    lo_d, hi_d = design_bounds()
    for scale, w_iso, kappa_hinge, max_nfev in schedule:
        x0 = pack_candidate(c)
        n_rest = len(x0) - N_DESIGN
        lo = np.concatenate([lo_d, -4 * math.pi * np.ones(n_rest)])
        hi = np.concatenate([hi_d, 4 * math.pi * np.ones(n_rest)])
        res = scipy.optimize.least_squares(
            lambda x: candidate_residuals(unpack_candidate(x, c.psi, scale), w_iso,
                                          kappa_hinge),
            np.clip(x0, lo + 1e-12, hi - 1e-12), bounds=(lo, hi), xtol=1e-13, ftol=1e-13,
            gtol=1e-13, max_nfev=max_nfev)
        c = unpack_candidate(res.x, c.psi, scale)
    return c


def polish_isotropy(design: Design) -> Design:
    """Drive κ(J_h) to 1 from a nearly isotropic design (small changes of all variables)."""
    lo, hi = design_bounds()
    x0 = np.clip(pack_design(design), lo, hi)
    res = scipy.optimize.least_squares(
        lambda x: np.concatenate([isotropy_residuals(unpack_design(x)), 1e-6 * (x - x0)]),
        x0, bounds=(lo, hi), xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=2000)
    return unpack_design(res.x)


@dataclass
class Result:
    table: np.ndarray  # (7, 4), θ_offset = contact posture's θ (rounded): q_contact ≈ 0.
    L: float
    kappa_iso: float
    q_iso: np.ndarray
    q_contact: np.ndarray
    q_start: np.ndarray
    p_WP_start: np.ndarray
    table_top_height: float
    slide_direction: np.ndarray
    p_WP_iso: np.ndarray
    R_WF_iso: np.ndarray


def finish(c: Candidate) -> Result:
    """Round the data and put the task in the world frame.

    The isotropy is polished (tiny changes of all design variables), then lengths and L
    are rounded to 1 µm and angles to 1 µrad. The arm is turned about z_B so the contact
    point lies on +x_W, with x_F along +x_W there (R_WF = RotX(π)); the contact point is
    rounded to the centimetre;
    θ_offset := θ at the contact posture, so q = 0 there and the limits are centred on the
    task; q_iso, the table-contact posture and cleaning_start follow.
    """
    design = polish_isotropy(c.design)
    table = np.round(design.table, 6)
    L = round(design.L, 6)
    # Re-solve the contact posture on the rounded table (same pose, same q2).
    p_c, R_c, r_hat, t_hat = contact_frame(c.design.table, c.theta_c)
    u = slide_unit(r_hat, t_hat, c.psi)
    theta_c = track(table, c.theta_c, line(p_c, p_c, 1.0), R_c, c.theta_c[1])[-1]
    # Turn about z_B: contact point onto +x_W, then x_F onto +x_W.
    azimuth = math.atan2(p_c[1], p_c[0])
    theta_c[0] -= azimuth
    u = RotationMatrix.MakeZRotation(-azimuth).matrix() @ u
    x_F = calc_X_BF(table, theta_c)[:3, 0]
    theta_c[6] += math.atan2(x_F[1], x_F[0])  # Turning θ₇ by δ turns x_F by −δ about z_W.
    p_iso_c, _, _, _ = contact_frame(table, theta_c)
    R_WF = np.diag([1.0, -1.0, -1.0])
    h = round(float(p_iso_c[2]), 2)
    p_contact = np.array([round(float(p_iso_c[0]), 2), 0.0, h])
    u = np.array([round(float(u[0]), 9), round(float(u[1]), 9), 0.0])
    u /= np.linalg.norm(u)
    # Contact posture at the rounded point with the exact orientation; fold into offsets.
    theta_c = track(table, theta_c, line(p_iso_c, p_contact, 0.002), R_WF, theta_c[1])[-1]
    table[:, 3] = np.round(wrap(theta_c), 6)
    q_contact = track(table, wrap(theta_c - table[:, 3]), p_contact[None], R_WF, 0.0)[-1]
    q_contact[1] = 0.0
    q_iso = np.zeros(7)
    q_iso[1:6] = np.round(wrap(design.theta_iso[1:6] - table[1:6, 3]), 9)
    J = calc_J_V_BP(table, q_iso, P_FP)
    kappa_iso = condition_number(calc_homogeneous_jacobian(J, L))
    X_iso = calc_X_BF(table, q_iso)
    p_start = p_contact + DESCENT * Z_B
    q_start = track(table, q_contact, line(p_contact, p_start, 0.002), R_WF, 0.0)[-1]
    q_start[1] = 0.0
    return Result(table=table, L=L, kappa_iso=kappa_iso, q_iso=q_iso,
                  q_contact=np.round(q_contact, 12), q_start=np.round(q_start, 12),
                  p_WP_start=p_start, table_top_height=h, slide_direction=u,
                  p_WP_iso=X_iso[:3, :3] @ P_FP + X_iso[:3, 3], R_WF_iso=X_iso[:3, :3])


# ----------------------------------------------------------------------------------------
# YAML writer and report.
# ----------------------------------------------------------------------------------------

VELOCITY_LIMITS_DEG = np.array([98.0, 98.0, 100.0, 130.0, 140.0, 180.0, 180.0])
EFFORT_LIMITS = np.array([176.0, 176.0, 110.0, 110.0, 110.0, 40.0, 40.0])
DAMPING = 0.5
ROTOR_INERTIA = np.array([2.0e-5, 2.0e-5, 1.2e-5, 1.2e-5, 6.0e-6, 4.0e-6, 4.0e-6])
GEAR_RATIO = np.array([160.0, 160.0, 160.0, 160.0, 160.0, 120.0, 120.0])


def _f(x: float, nd: int = 6) -> str:
    v = round(float(x), nd)
    return ("%." + str(nd) + "f") % (0.0 if v == 0 else v)


def _vec(xs, nd: int = 6) -> str:
    return "[" + ", ".join(_f(x, nd) for x in xs) + "]"


def _qvec(q: np.ndarray) -> str:
    return "[" + ", ".join("0.0" if v == 0 else repr(round(float(v), 12)) for v in q) + "]"


@dataclass
class Figures:
    """Numbers quoted in the YAML comments (filled in after the path check)."""

    kappa_min: float = 0.0
    kappa_max: float = 0.0
    sigma_min_si: float = 0.0
    margin_deg: float = 0.0
    reach: float = 0.0


def render_yaml(res: Result, inertials: list[dict], link_radius: float,
                fig: Figures) -> str:
    t = res.table
    lines: list[str] = []
    w = lines.append
    w("# REDIESTRO stand-in: all robot data (read by rediestro.dh_robot.load_dh_robot,")
    w("# tools/rediestro/dh_robot.py).")
    w("#")
    w("# Written by `python3 -m rediestro.search_isotropic_design --write`; after editing,")
    w("# run `python3 -m rediestro.generate_model` (both with PYTHONPATH=tools, from the")
    w("# repository root) to regenerate rediestro.sdf (the tests check it).")
    w("# Where each number came from is marked SOURCE: search | formula | estimate.")
    w("#")
    w("# Units: SI (m, rad, kg, s); degrees only in comments.")
    w("# Frames: B = base = DH frame 0 = link0's frame (the scene welds it to the world W at")
    w("# the origin, z up, so B = W); Di = DH frame i; F = flange = DH frame 7; P = tool")
    w("# centre point, fixed in F at isotropy.p_FP.")
    w("name: rediestro")
    w("")
    w("# Standard (distal) Denavit-Hartenberg table, joint 1 first:")
    w("#   X_D(i-1)Di = Rz(theta_i) * Tz(d_i) * Tx(a_i) * Rx(alpha_i),")
    w("#   theta_i = q_i + theta_offset_i.")
    w("# Joint i turns about z of D(i-1), through D(i-1)'s origin. a_i >= 0 is the common")
    w("# normal of axes i and i+1 (along x_i), d_i the offset along z(i-1), alpha_i the twist")
    w("# from z(i-1) to z_i about x_i. a_7 = alpha_7 = 0: the flange F = D7 lies on joint 7's")
    w("# axis with z_F along it, d_7 from D6 to the flange face.")
    w("# SOURCE: search (tools/rediestro/search_isotropic_design.py) for a, d, alpha;")
    w("# lengths to 1 um, angles to 1 urad. A STAND-IN: REDIESTRO's real table (Shah,")
    w("# M.E.Sc. thesis, UWO 2004) is not public. theta_offset = the joint angles at the")
    w("# table-contact posture, so q = 0 there (limits centred on the task, q2 = 0 the")
    w("# posture task's home); theta_offset_1 puts the contact point on +x_W,")
    w("# theta_offset_7 puts x_F on +x_W.")
    w("dh_table:")
    for i in range(7):
        a, d, al, off = t[i]
        w(f"  - {{a: {_f(a)}, d: {_f(d)}, alpha: {_f(al)}, theta_offset: {_f(off)}}}"
          f"  # {i + 1}: alpha {math.degrees(al):8.3f} deg, offset {math.degrees(off):8.3f} deg")
    w("")
    w("# Joint data (in q). SOURCE: estimate, after the KUKA LBR iiwa 7 R800 data sheet:")
    w("#   position limits +-170/120/170/120/170/120/175 deg,")
    w("#   velocity limits 98/98/100/130/140/180/180 deg/s,")
    w("#   effort limits 176/176/110/110/110/40/40 N m;")
    w(f"#   damping {DAMPING} N m s/rad for every joint (estimate, small).")
    w("# Actuators (SOURCE: estimate, typical of harmonic-drive research arms): frameless motor")
    w("# rotor inertias 2.0e-5 (joints 1-2), 1.2e-5 (3-4), 6e-6 (5), 4e-6 (6-7) kg m^2 behind")
    w("# 160:1 (joints 1-5) and 120:1 (6-7) reducers, i.e. reflected inertias G^2 J_rotor of")
    w("# 0.51, 0.51, 0.31, 0.31, 0.15, 0.058, 0.058 kg m^2. Without them the wrist (link7 and")
    w("# the tool: 3e-3 kg m^2 about joint 7) would be unrealistically light, and no 1 kHz")
    w("# controller with the paper's gains could be stable on it.")
    vel = np.radians(VELOCITY_LIMITS_DEG)
    w("joints:")
    for i in range(7):
        w(f"  - {{position_lower: {_f(-LIMITS[i])}, position_upper: {_f(LIMITS[i])},"
          f" velocity_limit: {_f(vel[i], 4)}, effort_limit: {EFFORT_LIMITS[i]:.1f},"
          f" damping: {DAMPING}, rotor_inertia: {ROTOR_INERTIA[i]:.1e},"
          f" gear_ratio: {GEAR_RATIO[i]:.0f}}}  # joint {i + 1}")
    w("")
    total = sum(x["mass"] for x in inertials)
    moving = total - inertials[0]["mass"]
    w("# Mass properties of link0..link7, in each link's body frame L_i (L_i = D(i-1) turned")
    w("# by theta_i about z; L_0 = B). SOURCE: formula (estimate_link_inertials in the search")
    w(f"# script) on estimates: aluminium tubes of outer radius link_radius, wall"
      f" {TUBE_WALL * 1000:.0f} mm, x{SHELL_ALLOWANCE}")
    w("# for covers and cabling, along each link's DH polyline, plus the actuator of joint")
    w(f"# i+1 (motor, harmonic drive, brake: {', '.join(f'{m:.1f}' for m in ACTUATOR_MASS[1:])}"
      " kg for joints 2..7)")
    w(f"# as a solid cylinder at D_i's origin; link7 carries a {FLANGE_MASS} kg flange plate;"
      f" link0 (the welded")
    w(f"# base) is {BASE_MASS} kg. Total {total:.2f} kg, of which moving links 1..7"
      f" {moving:.2f} kg.")
    w("# p_LLcm: centre of mass in L (m); I_LLcm: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the")
    w("# centre of mass, expressed in L (kg m^2).")
    w("links:")
    for i, x in enumerate(inertials):
        I = x["I"]
        w(f"  - mass: {_f(x['mass'], 4)}  # link{i}")
        w(f"    p_LLcm: {_vec(x['p'], 6)}")
        w(f"    I_LLcm: {_vec([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]], 7)}")
    w("")
    w("# Radius of the visual tubes (m). SOURCE: estimate (a ~1 m arm, ~7 kg payload).")
    w(f"link_radius: {_f(link_radius, 3)}")
    w("")
    w("# Named postures q (rad).")
    w("#   isotropic: kappa([J_omega; J_v/L]) = 1 here; q1 = q7 = 0 (they do not change it).")
    w("#     SOURCE: search.")
    w("#   table_contact: P at the contact point (centre of the slide line) on the table top,")
    w("#     pad down, q2 = 0; q = 0 up to the 1 urad rounding of theta_offset. SOURCE: Newton.")
    w("#   cleaning_start: P 0.45 m above the contact point, pad down (R_WF = RotX(pi)),")
    w("#     q2 = 0. SOURCE: Newton continuation from table_contact (1e-12 rad).")
    w("postures:")
    w(f"  isotropic: {_qvec(res.q_iso)}")
    w(f"  table_contact: {_qvec(res.q_contact)}")
    w(f"  cleaning_start: {_qvec(res.q_start)}")
    w("")
    w("# Isotropy of J_h = [J_omega; J_v / L] (6x7) at P. SOURCE: search; condition_number")
    w("# is recomputed from this file by tests/test_rediestro_model.py.")
    w("isotropy:")
    w("  posture: isotropic")
    w(f"  characteristic_length: {_f(res.L)}  # L (m), found with the design.")
    w("  p_FP: [0.0, 0.0, 0.08]  # P: 0.03 m wrist F/T sensor + 0.05 m eraser pad, along +z_F.")
    w(f"  condition_number: {res.kappa_iso:.6f}")
    w("")
    u = res.slide_direction
    w("# The cleaning task the design suits (W = B). SOURCE: chosen with the design (search);")
    w("# numbers rounded to the cm. Contact point = p_WP_start - descent_length * z_W.")
    w("# Along the path (Newton from cleaning_start in 1 mm steps, q2 = 0, R_WF constant):")
    w(f"#   kappa([J_v/L; J_omega; e2^T]) {fig.kappa_min:.2f}..{fig.kappa_max:.2f};"
      f" sigma_min of [J_v; J_omega; e2^T] (SI) >= {fig.sigma_min_si:.3f};")
    w(f"#   joint-limit margin >= {fig.margin_deg:.1f} deg.")
    w("task_geometry:")
    w(f"  table_top_height: {_f(res.table_top_height, 3)}  # m above the base frame.")
    w("  start_posture: cleaning_start")
    w(f"  p_WP_start: {_vec(res.p_WP_start, 3)}  # 0.45 m above the contact point.")
    w("  rpy_WF: [3.141592653589793, 0.0, 0.0]  # R_WF = RotX(pi): pad down, x_F = x_W.")
    w(f"  descent_length: {DESCENT}")
    w(f"  slide_direction_W: {_vec(u, 9)}")
    w(f"  slide_half_length: {SLIDE}  # P slides +-0.15 m about the contact point.")
    return "\n".join(lines) + "\n"


def print_report(robot: DhRobot, report: PathReport, reach: float) -> None:
    table = robot.dh_array()
    print("DH table (standard): a [m], d [m], alpha [deg], theta_offset [deg]")
    for i, (a, d, al, off) in enumerate(table):
        print(f"  joint {i + 1}: a = {a:8.4f}  d = {d:8.4f}  alpha = {math.degrees(al):9.3f}"
              f"  theta_offset = {math.degrees(off):9.3f}")
    spans = np.hypot(table[:, 0], table[:, 1])
    print(f"chain length sum sqrt(a^2+d^2) = {spans.sum():.3f} m;"
          f" max |p_BF| over random q = {reach:.3f} m")
    iso = robot.isotropy
    kappa = calc_isotropy_condition_number(robot)
    print(f"Isotropy: condition number {kappa:.4f} at characteristic length"
          f" L = {iso.characteristic_length:.4f} m   (kappa - 1 = {kappa - 1:.1e})")
    q_iso = robot.posture(iso.posture)
    J = calc_J_V_BP(table, q_iso, iso.p_FP)
    J_h = calc_homogeneous_jacobian(J, iso.characteristic_length)
    print(f"  singular values of J_h: {np.round(singular_values(J_h), 6)}"
          f" (isotropic: sqrt(7/3) = {math.sqrt(7 / 3):.6f})")
    X_iso = calc_X_BF(table, q_iso)
    print(f"  q_iso [deg] = {np.round(np.degrees(q_iso), 2).tolist()}")
    print(f"  p_WP at q_iso = {np.round(X_iso[:3, :3] @ iso.p_FP + X_iso[:3, 3], 4).tolist()},"
          f" z_F = {np.round(X_iso[:3, 2], 3).tolist()}")
    task = robot.task_geometry
    q0 = robot.posture(task.start_posture)
    print(f"table top height {task.table_top_height:.3f} m; p_WP_start = {task.p_WP_start};"
          f" slide along {task.slide_direction_W} by +-{task.slide_half_length} m")
    print(f"cleaning_start q [rad] = {np.round(q0, 4).tolist()}")
    print(f"               q [deg] = {np.round(np.degrees(q0), 2).tolist()}")
    k = report.kappa
    nd = report.n_descent
    print(f"path: {len(k)} points, 1 mm apart; kappa([J_v/L; J_w; e2^T]) {k.min():.3f}.."
          f"{k.max():.3f} (start {k[0]:.3f}, contact {k[nd]:.3f},"
          f" descent max {k[:nd + 1].max():.3f}, slide max {k[nd:].max():.3f})")
    print(f"  SI [J_v; J_w; e2^T]: sigma_min >= {report.sigma_min_si.min():.4f},"
          f" sigma_max <= {report.sigma_max_si.max():.4f}")
    i = int(np.argmin(report.margin))
    print(f"  joint-limit margin >= {math.degrees(report.margin.min()):.2f} deg"
          f" (joint {report.margin_joint[i]} at s = {report.s_path[i]:.3f} m);"
          f" min arm clearance above the table {report.min_clearance:.3f} m;"
          f" largest joint step per mm {report.max_step:.4f} rad")
    q_range = np.degrees(report.q_path.max(axis=0) - report.q_path.min(axis=0))
    print(f"  joint travel along the path [deg]: {np.round(q_range, 1).tolist()}")
    total = sum(link.mass for link in robot.links)
    print(f"mass: total {total:.2f} kg, moving links 1..7 {total - robot.links[0].mass:.2f} kg")


def build_robot(res: Result, link_radius: float, fig: Figures) -> tuple[DhRobot, str]:
    """The DhRobot and YAML text for a finished result."""
    inertials = estimate_link_inertials(res.table, link_radius)
    text = render_yaml(res, inertials, link_radius, fig)
    return dh_robot_from_yaml_text(text), text


def search(args: argparse.Namespace, rng: np.random.Generator, t0: float
           ) -> list[Candidate]:
    """Stages 1-3: refined candidates, best stage-2 score first."""
    found = stage1(rng, args.starts)
    print(f"stage 1: {len(found)} of {args.starts} starts are isotropic and plausible"
          f" ({time.time() - t0:.0f} s); L = {[round(unpack_design(x).L, 3) for x in found]}")
    candidates = []
    for x in found:
        placements = stage2(x, rng, args.placements)
        if placements:
            candidates.append(min(placements, key=lambda p: p[0]))
    candidates.sort(key=lambda s: s[0])
    print(f"stage 2: {len(candidates)} designs track a {STAGE2_SCALE:.0%} path; worst kappa:"
          f" {[round(s[0], 2) for s in candidates[:2 * args.finalists]]}"
          f" ({time.time() - t0:.0f} s)")
    refined = []
    for _, c in candidates[:args.finalists]:
        refined.append(stage3(c))
        worst, margin = score(refined[-1])
        print(f"stage 3: samples' worst kappa {worst:.2f}, margin"
              f" {math.degrees(margin):.1f} deg, kappa_iso"
              f" {isotropy_kappa(refined[-1].design):.7f} ({time.time() - t0:.0f} s)")
    return refined


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--write", action="store_true",
                        help="rewrite models/rediestro/rediestro.yaml from the result")
    parser.add_argument("--evaluate", action="store_true",
                        help="only evaluate the YAML as it is (path check, figures)")
    parser.add_argument("--seed", type=int, default=2,
                        help="the committed design is seed 2 with the other defaults")
    parser.add_argument("--starts", type=int, default=60, help="random starts in stage 1")
    parser.add_argument("--placements", type=int, default=12,
                        help="random contact postures per design in stage 2")
    parser.add_argument("--finalists", type=int, default=4,
                        help="stage-2 candidates refined in stage 3")
    parser.add_argument("--cache", type=Path, default=None,
                        help="pickle of the stage-3 results: loaded if it exists, else"
                        " written (to re-run the final steps quickly)")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    if args.evaluate:
        robot = load_dh_robot(YAML_PATH)
        print_report(robot, evaluate_path(robot), estimate_reach(robot.dh_array(), rng))
        return 0
    t0 = time.time()
    if args.cache is not None and args.cache.exists():
        with open(args.cache, "rb") as f:
            refined = pickle.load(f)
        print(f"loaded {len(refined)} stage-3 candidates from {args.cache}")
    else:
        refined = search(args, rng, t0)
        if args.cache is not None:
            with open(args.cache, "wb") as f:
                pickle.dump(refined, f)
    finals = []
    for c3 in refined:
        try:
            res = finish(c3)
            robot, _ = build_robot(res, LINK_RADIUS, Figures())
            report = evaluate_path(robot)
        except (DhIkError, DhRobotDataError, np.linalg.LinAlgError) as e:
            print(f"  finalist lost in the final check: {e}")
            continue
        reach = estimate_reach(res.table, rng)
        ok = (report.margin.min() >= math.radians(15.0) and report.min_clearance >= 0.03
              and report.max_step < 0.02 and REACH_RANGE[0] <= reach <= REACH_RANGE[1])
        print(f"  finalist: kappa_iso {res.kappa_iso:.7f}, L {res.L:.4f}, path kappa"
              f" {report.kappa.min():.2f}..{report.kappa.max():.2f}, margin"
              f" {math.degrees(report.margin.min()):.1f} deg, clearance"
              f" {report.min_clearance:.3f} m, step {report.max_step:.4f}, reach {reach:.3f} m"
              f" {'ok' if ok else 'REJECTED'}")
        if ok:
            finals.append((float(report.kappa.max()), res, report, reach))
    if not finals:
        print("no finalist met the targets; try more --starts or another --seed",
              file=sys.stderr)
        return 1
    finals.sort(key=lambda f: f[0])
    _, res, report, reach = finals[0]
    fig = Figures(kappa_min=float(report.kappa.min()), kappa_max=float(report.kappa.max()),
                  sigma_min_si=float(report.sigma_min_si.min()),
                  margin_deg=math.degrees(report.margin.min()), reach=reach)
    robot, text = build_robot(res, LINK_RADIUS, fig)
    print(f"--- chosen design ({time.time() - t0:.0f} s) ---")
    print_report(robot, report, reach)
    if args.write:
        YAML_PATH.write_text(text)
        print(f"wrote {YAML_PATH}; now run `PYTHONPATH=tools python3 -m"
              " rediestro.generate_model`")
    return 0


if __name__ == "__main__":
    sys.exit(main())
