"""A coverage path (``task.path: raster``): lanes over a rectangle of the surface's own
coordinates (tjhic_drake.surface_geometry), which the CTGM follows as waypoints on the
surface.

The raster. The rectangle ``size`` [a, b] about ``center`` [u₀, v₀]; lanes along u (or
v, ``lanes_along``), n = ⌈b / spacing⌉ + 1 of them evenly spaced from one edge to the
other (so the actual spacing d = b / (n − 1) is at most ``spacing``), run back and
forth (a boustrophedon), each joined to the next by a half circle of diameter d (in
surface coordinates; the lanes end d / 2 inside the rectangle, so the half circles
reach its edges), so the path has no corner and the pad never
stops on it: a pad that stops sticks (static friction), and each lane's start then
tore it loose again, a jolt that rang the pressed arm (REDIESTRO, at 8 Hz) when the
raster stopped at every lane's end. The pad stays pressed from the first lane to the
last: it approaches the first along the normal (below, "Timing"), and after the last it
holds where it ends, still pressing (no retreat is planned).

Timing. Until ``align_time`` every axis is position-controlled (the raster's own
selection: S = 1) and F_d is 0 (TaskConfig.raster_force_knots, unless
force_breakpoints are given): the pad moves to ``hover`` m above the first lane's
start along its normal, facing it. From align_time on the task's S holds (the normal
force-controlled): F_d ramps to desired_force over force_ramp_time while X_d goes down
the normal to the surface over DESCENT_S (which the force axis does not follow, eq. 5a),
and the pad comes down along the normal at F_d / B_d (eq. 2) and lands at rest. It
holds there until ``start_time`` (the static window of the metrics), then runs the
whole raster at
``speed`` along its arc length, with a minimum-jerk rise of its speed over the first
RAMP_S and fall over the last (speed_profile): the CTGM runs its dense points at the
times this profile reaches them, straight between two (``point_spacing`` apart in
surface coordinates), at the constant speed that joins them.
"""

import dataclasses as dc
import math
import typing

import numpy as np

from tjhic_drake.errors import config_error
from tjhic_drake.validation import require_one_of, require_positive, require_vector

#: What TaskConfig.path may name.
PATHS = ("waypoints", "raster")
#: s, the rise (and fall) of the raster's speed.
RAMP_S = 1.0
#: s, X_d's way down the normal from the hover point to the surface.
DESCENT_S = 1.0


@dc.dataclass
class RasterConfig:
    """A raster over the surface (scenario field ``task.raster``; module docstring).

    Attributes:
        center: [u, v], m, the rectangle's centre in surface coordinates (a shape's
            crown, a plane's table centre, at [0, 0]).
        size: [a, b], m, its extent along u and v.
        spacing: m, the largest distance between two lanes; at most the pad's side
            across them (a raster's coverage needs it narrower: the pad presses a
            patch √(2 R δ) wide on a curved surface).
        lanes_along: "u" or "v", the coordinate the lanes run along.
        speed: m/s, the speed along the whole path (after a 1 s rise, before a 1 s
            fall: speed_profile).
        start_time: s, when the first lane starts: the pad is over the first lane's
            start at TaskConfig.align_time, presses from then (module docstring,
            "Timing"), and holds until this time; leave it time to land and settle
            (5 cm at 15 N / 450 N·s/m takes 1.5 s).
        point_spacing: m, the spacing of the path's dense points (surface
            coordinates).
        hover: m, how far above the first lane's start, along its normal, the pad
            goes before it presses (module docstring, "Timing").
    """

    center: typing.List[float] = dc.field(default_factory=lambda: [0.0, 0.0])
    size: typing.List[float] = dc.field(default_factory=lambda: [0.2, 0.2])
    spacing: float = 0.04
    lanes_along: str = "u"
    speed: float = 0.04
    start_time: float = 10.0
    point_spacing: float = 0.005
    hover: float = 0.05

    def validate(self, field: str, align_time: float) -> None:
        require_vector(f"{field}.center", self.center, 2)
        require_vector(f"{field}.size", self.size, 2, positive=True)
        require_positive(f"{field}.spacing", self.spacing, "m", 0.04)
        require_one_of(f"{field}.lanes_along", self.lanes_along, ("u", "v"))
        require_positive(f"{field}.speed", self.speed, "m/s", 0.04)
        require_positive(f"{field}.point_spacing", self.point_spacing, "m", 0.005)
        require_positive(f"{field}.start_time", self.start_time, "s", 10.0)
        require_positive(f"{field}.hover", self.hover, "m", 0.05)
        if self.start_time < align_time + DESCENT_S:
            raise config_error(f"{field}.start_time", self.start_time,
                               f"must be >= task.align_time + {DESCENT_S:g} s "
                               f"({align_time + DESCENT_S:g} s): the pad is over the "
                               "first lane's start at align_time and presses from then")

    def lane_offsets(self) -> np.ndarray:
        """The lanes' cross coordinates relative to the centre, m."""
        across = self.size[1] if self.lanes_along == "u" else self.size[0]
        count = math.ceil(across / self.spacing - 1e-9) + 1
        return np.linspace(-across / 2, across / 2, count)

    def path(self) -> np.ndarray:
        """The raster in surface coordinates, (M, 2) points (u, v) from the first
        lane's start to the last lane's end: its lanes and the half circles between
        them (module docstring)."""
        along = self.size[0] if self.lanes_along == "u" else self.size[1]
        offsets = self.lane_offsets()
        # the lanes end a turn's radius inside the rectangle, so the half circles
        # reach its edges and no further
        half = max(along / 2 - self.turn_reach(), 0.0)
        a = np.linspace(-half, half, max(2, math.ceil(2 * half / self.point_spacing) + 1))
        parts = []
        for j, offset in enumerate(offsets):
            parts.append(np.stack((a if j % 2 == 0 else a[::-1],
                                   np.full_like(a, offset)), axis=1))
            if j + 1 < len(offsets):                   # the half circle to the next
                r = (offsets[j + 1] - offset) / 2
                end = half if j % 2 == 0 else -half
                count = max(3, math.ceil(math.pi * r / self.point_spacing) + 1)
                phi = np.linspace(-math.pi / 2, math.pi / 2, count)[1:-1]
                parts.append(np.stack((end + math.copysign(r, end) * np.cos(phi),
                                       offset + r + r * np.sin(phi)), axis=1))
        path = np.concatenate(parts)
        if self.lanes_along == "v":
            path = path[:, ::-1]
        return path + np.asarray(self.center, dtype=float)

    def turn_reach(self) -> float:
        """m, the half circles' radius, half the actual spacing: how far inside the
        rectangle's edges the lanes end."""
        offsets = self.lane_offsets()
        return float(offsets[1] - offsets[0]) / 2 if len(offsets) > 1 else 0.0


def raster_points(raster: RasterConfig, geometry) -> np.ndarray:
    """Every point of the raster's path on the surface, (N, 3) in W."""
    uv = raster.path()
    return geometry.points(uv[:, 0], uv[:, 1])[0]


class CoveragePlan(typing.NamedTuple):
    """A raster as the CTGM takes it: ``times`` and ``positions`` (W) of its macro
    waypoints (over the first lane's start at align_time, on it DESCENT_S later, held
    until start_time, then the last lane's end), and ``pieces``: the raster's segment by the
    time it starts, its dense points (the times they are reached, positions) (module
    docstring, "Timing")."""

    times: list
    positions: list
    pieces: dict
    end_time: float


def speed_profile(length: float, speed: float, ramp: float = RAMP_S) -> tuple:
    """(T, σ(t)): the duration and the arc length run by time t of a path of
    ``length`` at ``speed``, its speed rising over ``ramp`` s as the minimum-jerk s(τ),
    τ = t / ramp, and falling alike at the end: T = length / speed + ramp (a rise
    covers speed · ramp / 2); on a path shorter than speed · ramp the ramp shortens
    to length / speed, and the speed just rises and falls."""
    ramp = min(ramp, length / speed)
    T = length / speed + ramp

    def rise(t):                       # ∫₀ᵗ speed s(t / ramp) dt, for t in [0, ramp]
        x = np.clip(t / ramp, 0.0, 1.0)
        return speed * ramp * x ** 4 * (2.5 - 3 * x + x * x)

    def sigma(t):
        t = np.clip(np.asarray(t, dtype=float), 0.0, T)
        return np.where(t <= ramp, rise(t),
                        np.where(t < T - ramp, speed * (t - ramp / 2),
                                 length - rise(T - t)))
    return T, sigma


def plan_raster(raster: RasterConfig, geometry, align_time: float) -> CoveragePlan:
    """The CoveragePlan of ``raster`` on ``geometry`` (a SurfaceGeometry)."""
    uv = raster.path()
    P, n, _ = geometry.points(uv[:, 0], uv[:, 1])
    arc = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))))
    T, sigma = speed_profile(float(arc[-1]), raster.speed)
    grid = np.linspace(0.0, T, 20001)
    t0 = raster.start_time
    times = t0 + np.interp(arc, sigma(grid), grid)       # when each point is reached
    times[0], times[-1] = t0, t0 + T
    keep = np.concatenate(([True], np.diff(times) > 1e-9))   # strictly increasing
    keep[-1] = True
    macro = [align_time, align_time + DESCENT_S, t0, t0 + T]
    return CoveragePlan(macro, [P[0] + raster.hover * n[0], P[0], P[0], P[-1]],
                        {t0: (times[keep], P[keep])}, t0 + T)


#: degrees: how far from the crown's normal a raster on a sphere may reach.
SPHERE_MAX_POLAR_DEG = 60.0
#: degrees: how far around a cylinder, from its crown line, a raster may reach.
CYLINDER_MAX_ARC_DEG = 90.0


def check_task_on_surface(task, surface, controller_kind: str, pad_size) -> None:
    """The task's moving frame and raster against the surface and the pad (a
    ConfigurationError naming the field): a raster needs a plane, sphere or cylinder
    (whose coordinates it is laid in) and must lie on it, its spacing within the pad's
    side across its lanes; the model's normal needs such a shape too; both need
    TJ-HIC (controller.kind tjhic), whose CTGM and HICM take the surface."""
    moving, raster = task.frame == "surface_normal", task.path == "raster"
    if not (moving or raster):
        return
    if controller_kind != "tjhic":
        field, value = ("task.frame", task.frame) if moving else ("task.path", task.path)
        raise config_error(field, value, f"needs controller.kind tjhic (not "
                           f"{controller_kind}): its CTGM and HICM follow the surface")
    if surface.shape == "mesh":
        if raster:
            raise config_error("task.path", task.path, "needs surface.shape plane, "
                               "sphere or cylinder, in whose coordinates the raster is "
                               "laid (a mesh has none)")
        if moving and task.normal_from == "model":
            raise config_error("task.normal_from", task.normal_from, "needs surface.shape "
                               "plane, sphere or cylinder (a mesh's normals are not "
                               "modelled here): use normal_from: force")
    if not raster:
        return
    r = task.raster
    across_u = r.lanes_along == "v"            # the lanes are spaced along u
    # the pad's sides lie along the surface's x and y: u, v are x, y but on a cylinder
    # along y, whose u is y and v runs around it along x
    swapped = surface.shape == "cylinder" and surface.cylinder_axis == "y"
    side = float(pad_size[0 if across_u != swapped else 1])
    if r.spacing > side:
        raise config_error("task.raster.spacing", r.spacing,
                           f"is wider than the pad's side across the lanes ({side:g} m): "
                           "the lanes would leave strips between them unpressed; set "
                           f"it to at most {side:g} m (narrower for a curved surface, "
                           "whose pressed patch is narrower than the pad)")
    (a, b), (u0, v0) = r.size, r.center
    u_far, v_far = abs(u0) + a / 2, abs(v0) + b / 2
    half = np.asarray(pad_size[:2], dtype=float) / 2
    if surface.shape == "sphere":
        reach = math.degrees(math.asin(min(1.0, math.hypot(u_far, v_far)
                                           / surface.radius)))
        if reach > SPHERE_MAX_POLAR_DEG:
            raise config_error("task.raster.size", r.size, f"reaches {reach:.0f}° from "
                               f"the sphere's crown (radius {surface.radius:g} m; at "
                               f"most {SPHERE_MAX_POLAR_DEG:g}°): the raster is larger "
                               "than the surface; make it smaller or move its center")
    elif surface.shape == "cylinder":
        arc = math.degrees(v_far / surface.radius)
        if arc > CYLINDER_MAX_ARC_DEG:
            raise config_error("task.raster.size", r.size, f"reaches {arc:.0f}° around "
                               f"the cylinder from its crown line (v is the arc length, "
                               f"radius {surface.radius:g} m; at most "
                               f"{CYLINDER_MAX_ARC_DEG:g}°): the raster is larger than "
                               "the surface")
        along = half[1 if swapped else 0]
        if u_far + along > surface.cylinder_length / 2:
            raise config_error("task.raster.size", r.size, f"runs the pad's face past "
                               f"the cylinder's end (u reaches {u_far:g} m, the face "
                               f"±{along:g} m, the cylinder ±"
                               f"{surface.cylinder_length / 2:g} m): the raster is "
                               "larger than the surface")
    elif surface.compliant == "surface":
        size = np.asarray(surface.layer_size, dtype=float) / 2
        if u_far + half[0] > size[0] or v_far + half[1] > size[1]:
            raise config_error("task.raster.size", r.size, f"runs the pad's face "
                               f"(±{half[0]:g}, ±{half[1]:g} m) off the compliant layer "
                               f"(±{size[0]:g}, ±{size[1]:g} m): the raster is larger "
                               "than the surface")
