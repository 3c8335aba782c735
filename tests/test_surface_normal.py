"""The moving task frame (task.frame surface_normal), the raster and their metrics
(issue 25: curved surfaces cleaned with a coverage path), each against an independent
computation: the shapes' closed forms, the fixed-frame HICM, the wrench's statics,
the raster's own geometry."""

import io
import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from tjhic_drake.controller.coverage_path import RasterConfig, SpiralConfig, plan_coverage
from tjhic_drake.controller.ctgm import (
    DESIRED,
    DESIRED_SIZE,
    CartesianTrajectoryGenerator,
    TaskConfig,
)
from tjhic_drake.controller.hicm import HicmConfig, HybridImpedanceModule
from tjhic_drake.controller.surface_frame import SurfaceNormalFrame, aligned_frame
from tjhic_drake.errors import ConfigurationError
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.metrics import METRICS, RunRecord, coverage_map
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.surface_geometry import SurfaceGeometry
from tjhic_drake.task_space import pose_vector

MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"
#: a table frame tilted and moved off W's origin, so no test leans on W = T
X_WT = RigidTransform(RollPitchYaw(0.2, -0.1, 0.3), [0.4, -0.2, 0.1])


def _main(text: str):
    return load_scenario(MAIN, "simulation_surface_cleaning", text)


# --- the surface's geometry ------------------------------------------------------------

@pytest.mark.parametrize("shape", ["sphere", "cylinder_x", "cylinder_y"])
def test_the_surface_points_lie_on_the_shape_with_their_normals(shape):
    """Points at the surface coordinates are a radius from the centre (or the axis) and
    their normals are the radial directions, also what normal_at finds from a point
    5 cm off the surface along them (the closest point's normal)."""
    kind, _, axis = shape.partition("_")
    geometry = SurfaceGeometry(kind, X_WT, 0.3, [0.05, -0.02], axis or "x")
    u, v = np.meshgrid(np.linspace(-0.15, 0.15, 7), np.linspace(-0.12, 0.12, 5))
    P, n, _ = geometry.points(u, v)
    centre = X_WT @ np.array([0.05, -0.02, -0.3])
    d = P - centre
    if kind == "cylinder":
        a = X_WT.rotation().matrix()[:, 0 if axis == "x" else 1]
        d = d - np.outer(d @ a, a)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 0.3, atol=1e-12)
    np.testing.assert_allclose(n, d / 0.3, atol=1e-12)
    off = np.array([geometry.normal_at(p + 0.05 * m) for p, m in zip(P, n)])
    np.testing.assert_allclose(off, n, atol=1e-12)


def test_the_sphere_s_area_elements_sum_to_a_cap_s_area():
    """The area elements over the disk u² + v² ≤ ρ² sum to the spherical cap's area
    2 π R (R − √(R² − ρ²)) (a closed form), within 0.5 % on a 1 mm grid."""
    R, rho, h = 0.3, 0.12, 0.001
    geometry = SurfaceGeometry("sphere", X_WT, R)
    g = np.arange(-rho, rho + h / 2, h)
    u, v = np.meshgrid(g, g)
    inside = u ** 2 + v ** 2 <= rho ** 2
    _, _, dA = geometry.points(u[inside], v[inside])
    cap = 2 * math.pi * R * (R - math.sqrt(R * R - rho * rho))
    assert abs(dA.sum() * h * h / cap - 1) < 5e-3


def test_the_aligned_frame_is_the_smallest_rotation_onto_the_normal():
    """R(n₀ → n) R_WC₀ has z = n, is a rotation, and turns C₀ by the angle between
    n₀ and n (no more: it is the smallest)."""
    R_WC0 = X_WT.rotation().matrix()
    for n in (np.array([0.3, -0.2, 0.9]), np.array([-0.7, 0.1, 0.2]), R_WC0[:, 2],
              -R_WC0[:, 2]):
        n = n / np.linalg.norm(n)
        R = aligned_frame(R_WC0, n)
        np.testing.assert_allclose(R[:, 2], n, atol=1e-12)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        angle = RotationMatrix(R @ R_WC0.T).ToAngleAxis().angle()
        assert abs(angle - math.acos(np.clip(R_WC0[:, 2] @ n, -1, 1))) < 1e-9


# --- the raster --------------------------------------------------------------------------

def test_the_raster_s_lanes_span_the_patch_no_wider_apart_than_the_spacing():
    """Its lanes span the patch, no further apart than the spacing, joined by half
    circles of the actual spacing's diameter that reach the patch's edges: a path with
    no corner, its points no further apart than point_spacing."""
    raster = RasterConfig(size=[0.2, 0.17], spacing=0.05)
    offsets = raster.lane_offsets()
    assert offsets[0] == -0.085 and offsets[-1] == 0.085
    assert np.max(np.diff(offsets)) <= 0.05 + 1e-12 and len(offsets) == 5
    path = raster.path()
    r = raster.turn_reach()
    assert r == pytest.approx(0.17 / 4 / 2)                 # half the spacing
    np.testing.assert_allclose(path[0], [-0.1 + r, -0.085])
    np.testing.assert_allclose(path[-1], [0.1 - r, 0.085])  # 5 lanes: an odd one ends at +u
    steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
    assert steps.max() <= 0.005 + 1e-12
    d = np.diff(path, axis=0) / steps[:, None]
    turn = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", d[:-1], d[1:]), -1, 1)))
    assert turn.max() < 20.0                                # no corner
    assert abs(np.abs(path[:, 0]).max() - 0.1) < 1e-3        # the turns reach the edges


@pytest.mark.parametrize("radius, spacing", [(0.1, 0.05), (0.115, 0.04), (0.07, 0.03)])
def test_the_spiral_covers_its_disc_within_half_its_spacing(radius, spacing):
    """The spiral starts at the disc's centre and ends on its edge, its radius never
    decreasing; its turns cross a ray from the centre no further apart than the spacing;
    and every point of the disc (a 1 mm grid) lies within half the actual spacing of it
    (plus half a point's spacing, its chords), measured by brute force."""
    spiral = SpiralConfig(center=[0.02, -0.01], radius=radius, spacing=spacing)
    path = spiral.path() - np.array(spiral.center)
    r = np.hypot(path[:, 0], path[:, 1])
    assert r[0] == 0.0 and abs(r[-1] - radius) < 1e-12
    assert np.all(np.diff(r) >= -1e-12)
    steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
    assert steps.max() <= spiral.point_spacing + 1e-12
    # the turns' crossings of the ray θ = 0 (the spiral's angle wraps there)
    angle = np.unwrap(np.arctan2(path[:, 1], path[:, 0]))
    crossings = [np.interp(2 * math.pi * k, angle, r)
                 for k in range(1, int(angle[-1] // (2 * math.pi)) + 1)]
    gaps = np.diff([0.0] + crossings)
    turns = math.ceil(radius / spacing - 1e-9)
    d = radius / turns
    assert np.all(gaps <= spacing + 1e-9) and np.allclose(gaps[:turns], d, atol=1e-6)
    g = np.arange(-radius, radius + 1e-9, 0.001)
    U, V = np.meshgrid(g, g)
    inside = np.hypot(U, V) <= radius
    grid = np.stack((U[inside], V[inside]), axis=1)
    nearest = np.min(np.linalg.norm(grid[:, None, :] - path[None, ::2, :], axis=2), axis=1)
    assert nearest.max() <= d / 2 + spiral.point_spacing + 1e-9, nearest.max()


def _ctgm(task: TaskConfig, geometry, force: float = -15.0):
    task.validate("task", force)
    return CartesianTrajectoryGenerator(task, force, (), 0.001, geometry.X_WT.rotation(),
                                        geometry)


def test_the_ctgm_runs_the_raster_on_the_sphere_at_its_speed():
    """The CTGM's desired positions along a raster on a sphere stay on it (within the
    sagitta of the chords between its points, 5 mm apart in u, v), start and end at the
    raster's own ends, and move at raster.speed (within 1 %) from the end of its speed's
    rise to the start of its fall, never faster: the speed integrates to the path's
    length."""
    geometry = SurfaceGeometry("sphere", X_WT, 0.3)
    task = TaskConfig(path="raster", raster=RasterConfig(size=[0.2, 0.1], spacing=0.05,
                                                        speed=0.05, start_time=6.0))
    ctgm = _ctgm(task, geometry)
    X_start = RigidTransform(RotationMatrix.MakeXRotation(math.pi) @ X_WT.rotation(),
                             X_WT @ np.array([0.0, 0.0, 0.05]))
    plan = ctgm.resolve_plan(X_start, np.zeros(0))
    coverage = plan_coverage(task.raster, geometry, task.align_time)
    (start, (_, points)), = coverage.pieces.items()
    dt = 0.001
    t = np.arange(start, coverage.end_time + dt / 2, dt)
    samples = [ctgm.evaluate(plan, ti) for ti in t]
    p = np.array([s.X_d[:3] for s in samples])
    radius = np.linalg.norm(p - X_WT @ np.array([0.0, 0.0, -0.3]), axis=1)
    chord = np.max(np.linalg.norm(np.diff(points, axis=0), axis=1))
    assert chord < 0.006
    assert np.max(np.abs(radius - 0.3)) < chord ** 2 / (8 * 0.3) + 1e-9   # the sagitta
    np.testing.assert_allclose(p[0], points[0], atol=1e-12)
    np.testing.assert_allclose(ctgm.evaluate(plan, coverage.end_time).X_d[:3], points[-1],
                               atol=1e-12)
    speed = np.array([np.linalg.norm(s.Xdot_d[:3]) for s in samples])
    cruise = (t > start + 1.0 + 0.05) & (t < coverage.end_time - 1.0 - 0.05)
    np.testing.assert_allclose(speed[cruise], 0.05, rtol=0.01)
    assert speed.max() < 0.05 * 1.01
    length = np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1))
    assert abs(np.trapezoid(speed, t) / length - 1) < 0.01


def test_a_raster_lands_at_rest_with_f_d_held_at_zero_until_align_time():
    """The F_d the CTGM evaluates for a raster: 0 until align_time (4 s), then the
    linear ramp to −15 N over force_ramp_time (1 s), then −15 N (to 1e-12)."""
    from tjhic_drake.controller.ctgm import ForceProfile

    task = TaskConfig(path="raster", force_ramp_time=1.0)
    task.validate("task", -15.0)
    profile = ForceProfile(task, -15.0)
    for t in (0.0, 2.0, 4.0, 4.25, 4.5, 5.0, 9.0):
        expected = -15.0 * min(max(t - 4.0, 0.0), 1.0)
        assert abs(profile.value(t) - expected) < 1e-12, (t, profile.value(t))


# --- the HICM in a moving frame ----------------------------------------------------------

def _hicm_outputs(hicm, inputs: dict, ticks: int, frame=None) -> list:
    builder = DiagramBuilder()
    system = builder.AddSystem(hicm)
    for name, value in inputs.items():
        builder.Connect(builder.AddSystem(ConstantVectorSource(value)).get_output_port(),
                        system.GetInputPort(name))
    if frame is not None:
        builder.Connect(builder.AddSystem(ConstantVectorSource(
            frame.reshape(9, order="F"))).get_output_port(),
            system.GetInputPort("task_frame"))
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    out = []
    for k in range(1, ticks + 1):
        simulator.AdvanceTo(k * 0.001)
        out.append(system.GetOutputPort("X_r").Eval(system.GetMyContextFromRoot(
            simulator.get_context())).copy())
    return out


def _hicm_inputs(R_WC0: np.ndarray, rng) -> dict:
    X = pose_vector(RigidTransform(RotationMatrix(R_WC0) @ RotationMatrix.MakeXRotation(
        math.pi), [0.3, 0.1, 0.2]))
    desired = np.zeros(DESIRED_SIZE)
    X_d = X.copy()
    X_d[:3] += rng.normal(0, 0.01, 3)
    for name in ("X_d", "X_d_next"):
        desired[DESIRED[name]] = X_d
    for name in ("Xdot_d", "Xdot_d_next"):
        desired[DESIRED[name]] = rng.normal(0, 0.01, 6)
    desired[DESIRED["F_d"]][:3] = -15.0 * R_WC0[:, 2]      # along C₀'s normal, as the CTGM
    desired[DESIRED["S"]] = [1, 1, 0, 1, 1, 1]
    F_e = np.concatenate((rng.normal(0, 3, 3), rng.normal(0, 0.3, 3)))
    return {"desired": desired, "F_e": F_e, "X": X, "Xdot": np.zeros(6)}


@pytest.mark.parametrize("turned", [False, True])
def test_the_moving_frame_hicm_is_the_fixed_frame_hicm_of_the_frame_it_is_given(turned):
    """Given a constant frame R, the moving-frame HICM's X_r equals, tick for tick, that
    of the fixed-frame HICM built on R with F_d on R's normal (to 1e-12 m): with R =
    C₀ and with R turned 20° from it."""
    rng = np.random.default_rng(3)
    R_WC0 = X_WT.rotation().matrix()
    R = aligned_frame(R_WC0, RotationMatrix.MakeYRotation(0.35).matrix() @ R_WC0[:, 2]) \
        if turned else R_WC0
    config = HicmConfig(force_damping_below=0.0)
    inputs = _hicm_inputs(R_WC0, rng)
    moving = _hicm_outputs(HybridImpedanceModule(config, 0.001, RotationMatrix(R_WC0),
                                                 moving_frame=True), inputs, 300, R)
    fixed_inputs = dict(inputs, desired=inputs["desired"].copy())
    fixed_inputs["desired"][DESIRED["F_d"]][:3] = -15.0 * R[:, 2]
    fixed = _hicm_outputs(HybridImpedanceModule(config, 0.001, RotationMatrix(R)),
                          fixed_inputs, 300)
    np.testing.assert_allclose(np.array(moving), np.array(fixed), atol=1e-12)


# --- the normal from the wrench ----------------------------------------------------------

def _frame_ticks(estimator, X: np.ndarray, F_e: np.ndarray, ticks: int,
                 X_d: "np.ndarray | None" = None):
    builder = DiagramBuilder()
    system = builder.AddSystem(estimator)
    for name, value in (("X", X), ("F_e", F_e), ("X_d", X if X_d is None else X_d)):
        builder.Connect(builder.AddSystem(ConstantVectorSource(value)).get_output_port(),
                        system.GetInputPort(name))
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    simulator.AdvanceTo((ticks - 0.5) * 0.001)          # ticks at 0, 1, ..., ticks − 1 ms
    return system, system.GetMyContextFromRoot(simulator.get_context())


@pytest.mark.parametrize("friction", [0.0, 0.6])
def test_the_force_estimate_turns_away_from_the_centre_of_pressure(friction):
    """A pad facing down presses 15 N at a point r of its face (the moment r × F about
    E), with friction μ F_n in the face's plane or none: the estimate recovers r and
    turns the normal away from it at g |r̄| rad/s (statics; friction leaves it
    unchanged, to 1e-9)."""
    R_WC0 = np.eye(3)
    R_WE = RotationMatrix.MakeXRotation(math.pi).matrix()        # z_E down, into it
    X = np.concatenate(([0.1, 0.0, 0.3], R_WE.reshape(9, order="F")))
    r_W = np.array([0.02, -0.01, 0.0])                            # in the face's plane
    F = np.array([0.0, 0.0, -15.0]) + friction * 15.0 * np.array([0.6, 0.8, 0.0])
    F_e = np.concatenate((F, np.cross(r_W, F)))
    gain, ticks = 20.0, 200
    estimator = SurfaceNormalFrame(R_WC0, "force", None, gain, 7.5, 0.001)
    system, context = _frame_ticks(estimator, X, F_e, ticks)
    state = context.get_discrete_state(0).value()
    np.testing.assert_allclose(R_WE @ state[3:], r_W, atol=1e-9)   # filtered, converged
    n = system.normal(context)
    tilt = math.acos(n[2])
    # the integral of g |r̄(t)| over the ticks, r̄ rising by the filter's exact recursion
    alpha = 0.001 / 0.01
    weights = 1 - (1 - alpha) ** np.arange(1, ticks + 1)
    expected = gain * 0.001 * np.linalg.norm(r_W) * weights.sum()
    # (r̄ stays fixed in W while n̂ tilts: the small-angle sum holds to θ² / 2)
    assert abs(tilt / expected - 1) < expected ** 2 / 2, (tilt, expected)
    np.testing.assert_allclose(n[:2] / np.linalg.norm(n[:2]), -r_W[:2] / np.linalg.norm(
        r_W[:2]), atol=1e-9)


def test_the_model_estimate_is_the_normal_under_the_desired_centre_and_the_slow_error():
    """On a cylinder along T's y, R 0.15 m, the pad's desired centre p_d at (0.05, 0.1,
    0.02) in T and its measured one 3 cm further along x: both frames' z are the radial
    direction from the axis, (x, 0, z + 0.15) / |·| in T (the axis 0.15 m below the
    crown), turned into W, at p_d + ē, ē the tracking error through its low-pass
    (surface_frame's docstring): at initialization the error itself (the measured
    centre), and from ē = 0 after k ticks e (1 − (1 − T / τ)^k)."""
    from tjhic_drake.controller.surface_frame import TRACKING_FILTER_S

    geometry = SurfaceGeometry("cylinder", X_WT, 0.15, [0.0, 0.0], "y")
    p_d_T, error = np.array([0.05, 0.1, 0.02]), 0.03
    X_d = np.concatenate((X_WT @ p_d_T, np.eye(3).reshape(9)))
    X = np.concatenate((X_WT @ (p_d_T + [error, 0.0, 0.0]), np.eye(3).reshape(9)))
    R_WT = X_WT.rotation().matrix()

    def radial(x):
        return R_WT @ (np.array([x, 0.0, 0.02 + 0.15]) / math.hypot(x, 0.17))

    frame = SurfaceNormalFrame(R_WT, "model", geometry)
    system, context = _frame_ticks(frame, X, np.zeros(6), 1, X_d)
    for port in ("R_WC", "R_WF"):                     # initialized: at the measured one
        R = system.GetOutputPort(port).Eval(context).reshape(3, 3, order="F")
        np.testing.assert_allclose(R[:, 2], radial(0.05 + error), atol=1e-12)
    builder = DiagramBuilder()
    frame = builder.AddSystem(SurfaceNormalFrame(R_WT, "model", geometry))
    for name, value in (("X", X), ("F_e", np.zeros(6)), ("X_d", X_d)):
        builder.Connect(builder.AddSystem(ConstantVectorSource(value)).get_output_port(),
                        frame.GetInputPort(name))
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    own = frame.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    state = own.get_discrete_state(0).value().copy()
    state[3:] = 0.0                                   # ē = 0: then it rises to e
    own.SetDiscreteState(0, state)
    k = 5
    simulator.AdvanceTo((k - 0.5) * 0.001)            # k ticks, at 0, 1, ..., k − 1 ms
    filtered = error * (1 - (1 - 0.001 / TRACKING_FILTER_S) ** k)
    for port in ("R_WC", "R_WF"):
        R = frame.GetOutputPort(port).Eval(own).reshape(3, 3, order="F")
        np.testing.assert_allclose(R[:, 2], radial(0.05 + filtered), atol=1e-12)


# --- the metrics --------------------------------------------------------------------------

def _sweep_log(geometry, lane_v: float):
    """A pad pressing 0.1 mm into a plane, swept once along u at v = lane_v, facing it
    (a synthetic log: t, X)."""
    t = np.arange(0.0, 4.0, 0.001)
    u = -0.2 + 0.1 * t
    P, n, _ = geometry.points(u, np.full_like(u, lane_v))
    R_WE = (RotationMatrix(geometry.X_WT.rotation().matrix())
            @ RotationMatrix.MakeXRotation(math.pi)).matrix()
    X = np.concatenate((P - 1e-4 * n, np.tile(R_WE.reshape(9, order="F"), (t.size, 1))),
                       axis=1)
    return t, X


def test_coverage_is_the_area_the_pad_s_face_swept_while_pressing():
    """One pass of the pad's 0.15 m side across a 0.2 × 0.3 plane patch presses half
    its width (0.15 / 0.3) over its length: coverage 0.5 (the grid's 2 mm)."""
    geometry = SurfaceGeometry("plane", X_WT)
    t, X = _sweep_log(geometry, 0.0)
    task = TaskConfig(path="raster", raster=RasterConfig(size=[0.2, 0.3]))

    class Scenario:
        pass
    scenario = Scenario()
    scenario.task = task
    f = np.full(t.size, -15.0)
    run = RunRecord(t, f, f, f.copy(), None, {"X": X, "t": t}, scenario, surface=geometry)
    cover = coverage_map(run)
    fraction = np.sum(cover["dA"] * cover["covered"]) / np.sum(cover["dA"])
    assert abs(fraction - 0.5) < 0.002 / 0.3 + 1e-9, fraction
    run.f = np.where(t < 2.0, -15.0, -13.0)              # out of the ±10 % band after 2 s
    cover = coverage_map(run)                             # (the face then ends at u 0.1)
    assert not cover["covered"][cover["u"] > 0.1 + 0.002].any()
    assert cover["covered"][cover["u"] < 0.1 - 0.002].any(axis=1).all()


def test_a_spiral_s_coverage_is_over_its_disc():
    """The same pass over a spiral's disc of radius 0.1 m: the pad's 0.15 m side
    presses the band |v| ≤ 0.075 of it, whose share of the disc is
    2 (h √(ρ² − h²) + ρ² asin(h / ρ)) / (π ρ²) (within the 2 mm grid's 1 %); grid points
    outside the disc count neither way."""
    geometry = SurfaceGeometry("plane", X_WT)
    t, X = _sweep_log(geometry, 0.0)

    class Scenario:
        task = TaskConfig(path="spiral", spiral=SpiralConfig(radius=0.1))
    f = np.full(t.size, -15.0)
    run = RunRecord(t, f, f, f.copy(), None, {"X": X, "t": t}, Scenario(), surface=geometry)
    rho, h = 0.1, 0.075
    expected = 2 * (h * math.sqrt(rho ** 2 - h ** 2) + rho ** 2 * math.asin(h / rho)) \
        / (math.pi * rho ** 2)
    fraction = METRICS["coverage_fraction"].compute(run)
    assert abs(fraction - expected) < 0.01, (fraction, expected)
    cover = coverage_map(run)
    U, V = np.meshgrid(cover["u"], cover["v"], indexing="ij")
    assert not cover["covered"][np.hypot(U, V) > rho + 1e-9].any()


def test_the_normal_error_is_the_pad_s_tilt_from_the_normal():
    """A pad tilted 3° from the sphere's normal at its crown: both normal errors (the
    hold's, the slide's) are 3° (to 1e-9)."""
    geometry = SurfaceGeometry("sphere", X_WT, 0.3)
    t, X = _sweep_log(SurfaceGeometry("plane", X_WT), 0.0)
    X[:, :3] = geometry.points(np.zeros(t.size), np.zeros(t.size))[0]
    R = (RotationMatrix(X_WT.rotation().matrix()) @ RotationMatrix.MakeXRotation(
        math.pi + math.radians(3.0))).matrix()
    X[:, 3:] = R.reshape(9, order="F")
    from tjhic_drake.run.metrics import METRICS
    f = np.full(t.size, -15.0)
    normals = np.array([geometry.normal_at(p) for p in X[:, :3]])
    run = RunRecord(t, f, f, f.copy(), None, {"X": X, "t": t}, None, surface=geometry,
                    normals=normals)
    assert abs(METRICS["normal_error_static_max_deg"].compute(run) - 3.0) < 1e-9
    assert METRICS["normal_error_moving_max_deg"].compute(run) is None   # never moves
    run.moving = t > 2.0
    assert abs(METRICS["normal_error_moving_max_deg"].compute(run) - 3.0) < 1e-9


# --- bad input -----------------------------------------------------------------------------

SPHERE = "surface: {compliant: surface, shape: sphere, crown: [-0.15, 0.0]}"
CYLINDER = ("surface: {compliant: surface, shape: cylinder, radius: 0.15, "
            "cylinder_axis: x, crown: [-0.15, 0.0]}")


@pytest.mark.parametrize("override, field, says", [
    (SPHERE + ", task: {path: raster, raster: {spacing: 0.16}}", "task.raster.spacing",
     "0.15 m"),
    (SPHERE + ", task: {path: raster, raster: {size: [0.6, 0.6]}}", "task.raster.size",
     "larger than the surface"),
    (CYLINDER + ", task: {path: raster, raster: {size: [0.2, 0.5], lanes_along: u}}",
     "task.raster.size", "around the cylinder"),
    (CYLINDER + ", task: {path: raster, raster: {size: [0.5, 0.1]}}", "task.raster.size",
     "past the cylinder's end"),
    ("surface: {compliant: surface}, task: {path: raster, raster: {size: [0.5, 0.2]}}",
     "task.raster.size", "compliant layer"),
    (SPHERE + ", task: {frame: surface_normal}, controller: {kind: osc}", "task.frame",
     "tjhic"),
    (SPHERE + ", task: {frame: surface_normal, force_direction: [1.0, 0.0, 0.0]}",
     "task.force_direction", "[0, 0, 1]"),
    (SPHERE + ", task: {path: raster, raster: {start_time: 2.0}}",
     "task.raster.start_time", "align_time"),
    (SPHERE + ", task: {path: raster, raster: {lanes_along: w}}",
     "task.raster.lanes_along", "u"),
    (SPHERE + ", task: {frame: surface_normal, normal_from: guess}", "task.normal_from",
     "model"),
    (SPHERE + ", task: {path: raster, waypoints: [{time: 0.0}, {time: 5.0}]}",
     "task.path", "waypoints"),
    (SPHERE + ", task: {raster: {spacing: 0.03}}", "task.raster", "path: raster"),
    (SPHERE + ", task: {normal_from: force}", "task.normal_from", "surface_normal"),
    (SPHERE + ", task: {path: spiral, spiral: {spacing: 0.16}}", "task.spiral.spacing",
     "shorter side"),
    (SPHERE + ", task: {path: spiral, spiral: {radius: 0.3}}", "task.spiral.radius",
     "larger than the surface"),
    (CYLINDER + ", task: {path: spiral, spiral: {radius: 0.25}}", "task.spiral.radius",
     "around the cylinder"),
    (SPHERE + ", task: {path: spiral, spiral: {radius: -0.1}}", "task.spiral.radius",
     "positive"),
    (SPHERE + ", task: {spiral: {radius: 0.05}}", "task.spiral", "path: spiral"),
    (SPHERE + ", task: {path: spiral, raster: {spacing: 0.03}}", "task.raster",
     "path: raster"),
    (SPHERE + ", task: {path: spiral, spiral: {center: [5.0, 5.0]}}",
     "task.spiral.center", "larger than the surface"),
    (SPHERE + ", task: {normal_gain: 5.0}", "task.normal_gain", "surface_normal"),
    (SPHERE + ", task: {path: raster, raster: {spacing: 1.0e-9}}", "task.raster.spacing",
     "below"),
    (SPHERE + ", task: {path: spiral, spiral: {point_spacing: 1.0e-9}}",
     "task.spiral.point_spacing", "within"),
    (SPHERE + ", task: {path: spiral, spiral: {point_spacing: 0.2}}",
     "task.spiral.point_spacing", "spacing / 2"),
    (SPHERE + ", task: {path: raster, raster: {size: [0.02, 0.1], spacing: 0.05}}",
     "task.raster.size", "no length"),
    (SPHERE + ", task: {path: spiral, spiral: {radius: 1.0e-6}}", "task.spiral.radius",
     "a point"),
    ("surface: {compliant: surface, layer_size: [8.0, 8.0]}, task: {path: raster, "
     "raster: {size: [7.0, 7.0], spacing: 0.005, point_spacing: 0.001}}",
     "task.raster.point_spacing", "points"),
])
def test_a_bad_raster_or_moving_frame_is_refused_naming_its_field(override, field, says):
    with pytest.raises(ConfigurationError) as raised:
        _main("{" + override + "}")
    message = str(raised.value)
    assert message.startswith(field) and says in message, message


def test_a_mesh_takes_no_raster_nor_a_model_normal(tmp_path):
    from tests.test_compliant_surface import _box_obj
    mesh = _box_obj(tmp_path / "box.obj")
    base = f"surface: {{shape: mesh, mesh: {mesh}}}"
    for task, field in (("{path: raster}", "task.path"),
                        ("{frame: surface_normal}", "task.normal_from")):
        with pytest.raises(ConfigurationError) as raised:
            _main("{" + base + ", task: " + task + "}")
        assert str(raised.value).startswith(field), str(raised.value)


def test_a_raster_the_arm_cannot_reach_is_refused_naming_its_center():
    """A raster 3 m off on a plane: beyond REDIESTRO's reach sphere (the sum of its
    links' lengths), refused before anything runs, naming task.raster.center."""
    from tjhic_drake.run.checks import check_scenario_against_arm
    from tjhic_drake.run.execute import task_frame

    scenario = _main("{surface: {compliant: surface, layer_size: [8.0, 8.0]}, task: "
                     "{path: raster, raster: {center: [3.0, 0.0]}}}")
    arm = scenario.arm_model()
    with pytest.raises(ConfigurationError) as raised:
        check_scenario_against_arm(scenario, arm, task_frame(scenario, arm))
    message = str(raised.value)
    assert message.startswith("task.raster.center") and "reach" in message, message


@pytest.mark.parametrize("override, field, says", [
    ("{simulation_duration: 20.0, surface: {compliant: surface}, task: {path: spiral, "
     "spiral: {radius: 0.1}}}", "simulation_duration", "before the spiral"),
    ("{surface: {compliant: surface, layer_size: [12.0, 12.0]}, task: {path: raster, "
     "raster: {size: [5.0, 5.0], spacing: 0.1, point_spacing: 0.01}}}",
     "task.raster.size", "reach"),
    ("{surface: {compliant: surface}, task: {path: spiral, spiral: {hover: 3.0}}}",
     "task.spiral.hover", "reach"),
])
def test_a_path_the_run_or_the_arm_cannot_carry_is_refused_naming_its_field(
        override, field, says):
    """Refused before anything runs (the run's checks against the arm): a path that
    ends after the run (simulation_duration), one whose far side is beyond REDIESTRO's
    reach sphere while its centre is not (its size), a hover point beyond it."""
    from tjhic_drake.run.checks import check_scenario_against_arm
    from tjhic_drake.run.execute import task_frame

    scenario = _main(override)
    arm = scenario.arm_model()
    with pytest.raises(ConfigurationError) as raised:
        check_scenario_against_arm(scenario, arm, task_frame(scenario, arm))
    message = str(raised.value)
    assert message.startswith(field) and says in message, message


def test_the_ctgm_turns_the_desired_orientation_with_the_pad_s_frame():
    """With frame surface_normal and the pad's frame R_WF a constant 12° from C₀, X_d's
    orientation is R_WF R_WC₀ᵀ times the plan's (to 1e-12) from align_time on, and
    before it is turned by s(t / align_time) of that angle (minimum jerk, to 1e-9):
    the CTGM's own evaluate() of the plan, turned, is the independent side."""
    R_WC0 = X_WT.rotation()
    task = TaskConfig(frame="surface_normal", align_time=2.0)
    task.validate("task", -15.0)
    ctgm = CartesianTrajectoryGenerator(task, -15.0, (), 0.001, R_WC0)
    turn = RotationMatrix.MakeYRotation(math.radians(12.0))
    R_WF = turn @ R_WC0
    X0 = pose_vector(RigidTransform(R_WC0 @ RotationMatrix.MakeXRotation(math.pi),
                                    [0.3, 0.1, 0.2]))
    builder = DiagramBuilder()
    system = builder.AddSystem(ctgm)
    for name, value in (("X", X0), ("z", np.zeros(0)),
                        ("task_frame", R_WF.matrix().reshape(9, order="F"))):
        builder.Connect(builder.AddSystem(ConstantVectorSource(value)).get_output_port(),
                        system.GetInputPort(name))
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    R_start = RotationMatrix(X0[3:].reshape(3, 3, order="F"))
    plan = ctgm.resolve_plan(RigidTransform(R_start, X0[:3]), np.zeros(0))
    for t in (0.5, 1.0, 3.0):
        simulator.AdvanceTo(t)
        context = system.GetMyContextFromRoot(simulator.get_context())
        X_d = system.GetOutputPort("desired").Eval(context)[DESIRED["X_d"]]
        t_d = context.get_time()
        R_plan = ctgm.evaluate(plan, t_d).X_d[3:].reshape(3, 3, order="F")
        R_d = X_d[3:].reshape(3, 3, order="F")
        angle = RotationMatrix(R_d @ R_plan.T).ToAngleAxis().angle()
        tau = min(t_d / 2.0, 1.0)
        expected = math.radians(12.0) * tau ** 3 * (10 - 15 * tau + 6 * tau * tau)
        assert abs(angle - expected) < 1e-9, (t, angle, expected)
    np.testing.assert_allclose(R_d, turn.matrix() @ R_plan, atol=1e-12)


@pytest.mark.parametrize("name, path", [("surfaces_curved", "raster"),
                                        ("surfaces_curved_variants", None),
                                        ("surfaces_spiral", "spiral"),
                                        ("surfaces_curved_arms", None)])
def test_every_point_of_the_curved_studies_is_a_coverage_its_arm_and_shape_carry(name,
                                                                                  path):
    """docs/surfaces.md's curved studies: every point resolves to a raster (or a
    spiral) in the moving frame that passes the run's checks before it runs (its shape
    carries the force, the path lies on it within the arm's reach, on each arm's own
    model)."""
    from pydrake.common.yaml import yaml_load_typed

    from tjhic_drake.run.checks import (
        check_scenario_against_arm,
        check_surface_carries_the_task,
    )
    from tjhic_drake.run.execute import task_frame
    from tjhic_drake.run.scenario import Scenario
    from tjhic_drake.studies.study_config import load_study

    study = load_study(MAIN.parent.parent / "scripts" / "studies" / f"{name}.study.yaml")
    assert len(study.points) >= 4
    for point in study.points:
        scenario = yaml_load_typed(schema=Scenario, data=point.scenario_yaml)
        assert scenario.task.path in ((path,) if path else ("raster", "spiral"))
        assert scenario.task.frame == "surface_normal"
        check_surface_carries_the_task(scenario)
        arm = scenario.arm_model()
        check_scenario_against_arm(scenario, arm, task_frame(scenario, arm))


def test_position_errors_are_on_the_moving_frame_s_axes_sample_by_sample():
    """With a logged task_frame, p_d − p is expressed on each sample's own C axes:
    R_WC(t)ᵀ (p_d − p), computed here by matrix products one sample at a time."""
    from tjhic_drake.run.metrics import pose_errors

    rng = np.random.default_rng(5)
    N = 7
    frames = [RotationMatrix(RollPitchYaw(rng.normal(0, 0.4, 3))).matrix()
              for _ in range(N)]
    X = np.tile(pose_vector(RigidTransform()), (N, 1))
    X_d = X.copy()
    X_d[:, :3] += rng.normal(0, 0.01, (N, 3))
    log = {"X": X, "X_d": X_d,
           "task_frame": np.array([R.reshape(9, order="F") for R in frames])}
    e_p, _, _ = pose_errors(log, RotationMatrix())
    for k in range(N):
        np.testing.assert_allclose(e_p[k], frames[k].T @ (X_d[k, :3] - X[k, :3]),
                                   atol=1e-15)


def test_a_plane_in_the_moving_frame_runs_as_in_the_fixed_one(tmp_path):
    """The whole diagram, end to end: the main task on the plane for 13 s (contact near
    10.7 s) with task.frame surface_normal (normal from the model, whose frame on a
    plane is C₀ itself) and with the fixed surface frame. The moving frame is logged,
    equal to the surface's frame, and the two runs' contact forces agree to 1e-6 N
    (the same update in another order of floating-point operations)."""
    from tjhic_drake.run.execute import execute_run
    from tjhic_drake.run.signal_log import load_log

    logs = {}
    for frame in ("surface", "surface_normal"):
        scenario = _main("{simulation_duration: 13.0, visualization: {enabled: false}, "
                         f"task: {{frame: {frame}}}}}")
        out = tmp_path / frame
        metrics = execute_run(scenario, out, progress=False, stream=io.StringIO())
        assert metrics["status"] == "completed" and metrics["contact_time_s"] < 11.5
        logs[frame], _ = load_log(out / "log.npz")
    moving = logs["surface_normal"]
    assert "task_frame" not in logs["surface"]
    R_WT = moving["task_frame"][0].reshape(3, 3, order="F")
    np.testing.assert_allclose(moving["task_frame"], np.tile(moving["task_frame"][0],
                                                             (moving["t"].size, 1)),
                               atol=1e-15)
    np.testing.assert_allclose(R_WT[:, 2], [0.0, 0.0, 1.0], atol=1e-12)  # the table's
    np.testing.assert_allclose(moving["f_contact"], logs["surface"]["f_contact"],
                               atol=1e-6)


@pytest.mark.parametrize("axis, side", [("x", 0.15), ("y", 0.20)])
def test_the_spacing_is_held_to_the_pad_s_side_across_the_lanes(axis, side):
    """Lanes along a cylinder's axis are spaced around it: across the pad's 0.15 m side
    when the axis is x, its 0.20 m side when it is y (the pad's sides along the surface's
    x and y). A spacing a millimetre under that side passes, one over it is refused
    naming task.raster.spacing and the side."""
    base = ("{surface: {compliant: surface, shape: cylinder, radius: 0.15, "
            f"cylinder_axis: {axis}, crown: [-0.15, 0.0]}}, task: {{path: raster, "
            "raster: {size: [0.3, 0.2], spacing: SPACING}}}")
    _main(base.replace("SPACING", f"{side - 0.001}"))
    with pytest.raises(ConfigurationError) as raised:
        _main(base.replace("SPACING", f"{side + 0.001}"))
    message = str(raised.value)
    assert message.startswith("task.raster.spacing") and f"({side:g} m)" in message, \
        message
