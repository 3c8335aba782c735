"""A coverage path (``task.path: raster`` or ``spiral``): lanes over a rectangle, or a
spiral over a disc, of the surface's own coordinates (tjhic_drake.surface_geometry),
which the CTGM follows as waypoints on the surface.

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

The spiral. An Archimedean spiral r = b θ from ``center`` out to ``radius`` (in
surface coordinates), b = d / 2π with d = radius / ⌈radius / spacing⌉ (so its turns
are at most ``spacing`` apart and it ends a whole number of turns out, at the edge),
then one more turn round the edge at r = radius, so every point of the disc is within
d / 2 of the path (the last spiral turn alone leaves the edge up to d from it). It has
no corner: the pad starts at the centre, where its approach along the normal lands,
and never stops (the spiral's curvature radius at its start, b / 2, 3 mm at d 4 cm, is
met while the speed still rises: 0.1 m/s² at 0.5 s). The spacing must be within the
pad's shorter side (the turns run every way under it); its area, for
coverage_fraction, is the disc.

Timing (a raster's and a spiral's). Until ``align_time`` every axis is
position-controlled (the path's own selection: S = 1) and F_d is 0
(TaskConfig.coverage_force_knots, unless force_breakpoints are given): the pad moves to
``hover`` m above the path's start (a raster's first lane's, a spiral's centre) along
its normal, facing it. From align_time on the task's S holds (the normal
force-controlled): F_d ramps to desired_force over force_ramp_time while X_d goes down
the normal to the surface over DESCENT_S (which the force axis does not follow, eq. 5a),
and the pad comes down along the normal at F_d / B_d (eq. 2) and lands at rest. It
holds there until ``start_time`` (the static window of the metrics), then runs the
whole path at ``speed`` along its arc length, with a minimum-jerk rise of its speed over the first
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

#: What TaskConfig.path may name; the coverage paths among them.
PATHS = ("waypoints", "raster", "spiral")
COVERAGE_PATHS = ("raster", "spiral")
#: s, the rise (and fall) of the raster's speed.
RAMP_S = 1.0
#: s, X_d's way down the normal from the hover point to the surface.
DESCENT_S = 1.0
#: m, the smallest spacing between passes, and between a path's dense points (the pad
#: is 0.15-0.2 m wide: finer is no use, and costs a point every micrometre).
MIN_SPACING = 0.005
MIN_POINT_SPACING = 0.001
#: The most dense points a coverage path may have (2 × 10⁵: a 2 × 2 m raster at the
#: smallest spacings has 8 × 10⁵; at the defaults a 0.2 × 0.2 m one has 1,100).
MAX_PATH_POINTS = 200_000


@dc.dataclass
class CoverageConfig:
    """What every coverage path has (RasterConfig, SpiralConfig; module docstring).

    Attributes:
        center: [u, v], m, the area's centre in surface coordinates (a shape's crown, a
            plane's table centre, at [0, 0]).
        spacing: m, the largest distance between two neighbouring passes (lanes, or
            turns of a spiral); at most the pad's side across them (a coverage needs
            it narrower on a curved surface: the pad presses a patch √(2 R δ) wide).
        speed: m/s, the speed along the whole path (after a 1 s rise, before a 1 s
            fall: speed_profile).
        start_time: s, when the path starts: the pad is over its start at
            TaskConfig.align_time, presses from then (module docstring, "Timing"), and
            holds until this time; leave it time to land and settle (5 cm at 15 N /
            450 N·s/m takes 1.5 s).
        point_spacing: m, the spacing of the path's dense points (surface
            coordinates).
        hover: m, how far above the path's start, along its normal, the pad goes
            before it presses (module docstring, "Timing").
    """

    #: the field that sets the area's extent (a raster's size, a spiral's radius)
    EXTENT: typing.ClassVar[str] = ""

    center: typing.List[float] = dc.field(default_factory=lambda: [0.0, 0.0])
    spacing: float = 0.04
    speed: float = 0.04
    start_time: float = 10.0
    point_spacing: float = 0.005
    hover: float = 0.05

    def validate(self, field: str, align_time: float) -> None:
        require_vector(f"{field}.center", self.center, 2)
        require_positive(f"{field}.spacing", self.spacing, "m", 0.04)
        require_positive(f"{field}.speed", self.speed, "m/s", 0.04)
        require_positive(f"{field}.point_spacing", self.point_spacing, "m", 0.005)
        require_positive(f"{field}.start_time", self.start_time, "s", 10.0)
        require_positive(f"{field}.hover", self.hover, "m", 0.05)
        if self.spacing < MIN_SPACING:
            raise config_error(f"{field}.spacing", self.spacing, f"is below "
                               f"{MIN_SPACING:g} m: passes that close under a pad "
                               "0.15 m wide press the same strip again; give at least "
                               f"{MIN_SPACING:g} m (e.g. 0.04)")
        if not MIN_POINT_SPACING <= self.point_spacing <= self.spacing / 2:
            raise config_error(f"{field}.point_spacing", self.point_spacing,
                               f"must be within [{MIN_POINT_SPACING:g}, spacing / 2 = "
                               f"{self.spacing / 2:g}] m: the path is straight between "
                               "its points, so points further apart than half the "
                               "spacing cut its turns short (e.g. 0.005)")
        if self.start_time < align_time + DESCENT_S:
            raise config_error(f"{field}.start_time", self.start_time,
                               f"must be >= task.align_time + {DESCENT_S:g} s "
                               f"({align_time + DESCENT_S:g} s): the pad is over the "
                               "path's start at align_time and presses from then")
        points = self.area() / (self.spacing * self.point_spacing)
        if points > MAX_PATH_POINTS:
            raise config_error(f"{field}.point_spacing", self.point_spacing,
                               f"gives the path about {points:.2g} points (its area "
                               "over spacing and point_spacing; at most "
                               f"{MAX_PATH_POINTS:.0e}): make the area smaller or the "
                               "spacings wider")

    def area(self) -> float:
        """m², the area asked for, in surface coordinates."""
        raise NotImplementedError

    def path(self) -> np.ndarray:
        """The path in surface coordinates, (M, 2) points (u, v), start to end."""
        raise NotImplementedError

    def half_extent(self) -> tuple:
        """(a / 2, b / 2): the half sides of the area's bounding box along u, v."""
        raise NotImplementedError

    def contains(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Whether each (u, v) lies in the area asked for (coverage_fraction's)."""
        raise NotImplementedError

    def farthest_from_origin(self) -> float:
        """m, the largest distance in (u, v) of the area's points from (0, 0), the
        crown's coordinates."""
        raise NotImplementedError

    def far(self) -> tuple:
        """(max |u|, max |v|) over the area's bounding box."""
        (hu, hv), (u0, v0) = self.half_extent(), self.center
        return abs(u0) + hu, abs(v0) + hv

    def design_points(self) -> tuple:
        """(u, v) arrays: the area's centre, the middles of its bounding box's edges
        and its corners (the gain rule's design postures, run/gains.py)."""
        (hu, hv), (u0, v0) = self.half_extent(), self.center
        u, v = np.meshgrid(u0 + np.array([-hu, 0.0, hu]), v0 + np.array([-hv, 0.0, hv]))
        return u.ravel(), v.ravel()


@dc.dataclass
class RasterConfig(CoverageConfig):
    """A raster over the surface (scenario field ``task.raster``; module docstring):
    CoverageConfig's fields, and

    Attributes:
        size: [a, b], m, the rectangle's extent along u and v.
        lanes_along: "u" or "v", the coordinate the lanes run along.
    """

    EXTENT: typing.ClassVar[str] = "size"

    size: typing.List[float] = dc.field(default_factory=lambda: [0.2, 0.2])
    lanes_along: str = "u"

    def validate(self, field: str, align_time: float) -> None:
        require_vector(f"{field}.size", self.size, 2, positive=True)
        require_one_of(f"{field}.lanes_along", self.lanes_along, ("u", "v"))
        super().validate(field, align_time)
        along = self.size[0] if self.lanes_along == "u" else self.size[1]
        if along <= 2 * self.turn_reach() + self.point_spacing:
            raise config_error(f"{field}.size", self.size, f"is {along:g} m along its "
                               f"lanes ({self.lanes_along}), no more than the half "
                               f"circles' diameter (the lanes' actual spacing, "
                               f"{2 * self.turn_reach():g} m) and a point: its lanes "
                               "would have no length; make it longer along its lanes, "
                               "or lay the lanes the other way (lanes_along)")

    def area(self) -> float:
        return self.size[0] * self.size[1]

    def half_extent(self) -> tuple:
        return self.size[0] / 2, self.size[1] / 2

    def contains(self, u, v):
        (hu, hv), (u0, v0) = self.half_extent(), self.center
        return (np.abs(np.asarray(u) - u0) <= hu + 1e-12) & \
            (np.abs(np.asarray(v) - v0) <= hv + 1e-12)

    def farthest_from_origin(self) -> float:
        return math.hypot(*self.far())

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


@dc.dataclass
class SpiralConfig(CoverageConfig):
    """A spiral over a disc of the surface (scenario field ``task.spiral``; module
    docstring, "The spiral"): CoverageConfig's fields, and

    Attributes:
        radius: m, the disc's radius in surface coordinates, about ``center``.
    """

    EXTENT: typing.ClassVar[str] = "radius"

    radius: float = 0.1

    def validate(self, field: str, align_time: float) -> None:
        require_positive(f"{field}.radius", self.radius, "m", 0.1)
        super().validate(field, align_time)
        if self.radius < 2 * self.point_spacing:
            raise config_error(f"{field}.radius", self.radius, "is less than two of "
                               f"its points' spacing ({self.point_spacing:g} m): the "
                               "spiral would be a point; give a radius of at least "
                               f"{2 * self.point_spacing:g} m (e.g. 0.1)")

    def area(self) -> float:
        return math.pi * self.radius ** 2

    def half_extent(self) -> tuple:
        return self.radius, self.radius

    def contains(self, u, v):
        u0, v0 = self.center
        return np.hypot(np.asarray(u) - u0, np.asarray(v) - v0) <= self.radius + 1e-12

    def farthest_from_origin(self) -> float:
        return math.hypot(*self.center) + self.radius

    def design_points(self) -> tuple:
        """(u, v) arrays: the disc's centre and eight points round its edge, 45° apart
        (its bounding box's corners lie off the disc, and off a sphere for a disc of
        more than R / √2)."""
        phi = np.arange(8) * math.pi / 4
        u0, v0 = self.center
        return (u0 + np.concatenate(([0.0], self.radius * np.cos(phi))),
                v0 + np.concatenate(([0.0], self.radius * np.sin(phi))))

    def path(self) -> np.ndarray:
        """The spiral in surface coordinates, (M, 2) points (u, v), about ``point_spacing``
        apart along it: r = b θ from the centre, b = d / 2π (d the actual spacing, at
        most ``spacing``, that ends a whole number of turns at ``radius``), then one
        turn round the edge at r = radius (module docstring)."""
        turns = math.ceil(self.radius / self.spacing - 1e-9)
        b = self.radius / (2 * math.pi * turns)
        theta_end = 2 * math.pi * turns
        # the spiral's arc length, s(θ) = b/2 (θ √(1+θ²) + asinh θ), then the circle
        fine = np.linspace(0.0, theta_end, 200 * turns + 1)
        s_fine = 0.5 * b * (fine * np.sqrt(1 + fine * fine) + np.arcsinh(fine))
        length = s_fine[-1]
        count = max(2, math.ceil(length / self.point_spacing) + 1)
        theta = np.interp(np.linspace(0.0, length, count), s_fine, fine)
        r = b * theta
        circle = np.linspace(0.0, 2 * math.pi, max(3, math.ceil(
            2 * math.pi * self.radius / self.point_spacing) + 1))[1:] + theta_end
        theta = np.concatenate((theta, circle))
        r = np.concatenate((r, np.full(circle.size, self.radius)))
        return np.stack((r * np.cos(theta), r * np.sin(theta)), axis=1) + \
            np.asarray(self.center, dtype=float)


class CoveragePlan(typing.NamedTuple):
    """A coverage path as the CTGM takes it: ``times`` and ``positions`` (W) of its
    macro waypoints (over the path's start at align_time, on it DESCENT_S later, held
    until start_time, then the path's end), and ``pieces``: the path's segment by the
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


def plan_coverage(coverage: CoverageConfig, geometry, align_time: float) -> CoveragePlan:
    """The CoveragePlan of ``coverage`` (a raster or a spiral) on ``geometry`` (a
    SurfaceGeometry)."""
    uv = coverage.path()
    P, n, _ = geometry.points(uv[:, 0], uv[:, 1])
    arc = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))))
    T, sigma = speed_profile(float(arc[-1]), coverage.speed)
    grid = np.linspace(0.0, T, 20001)
    t0 = coverage.start_time
    times = t0 + np.interp(arc, sigma(grid), grid)       # when each point is reached
    times[0], times[-1] = t0, t0 + T
    keep = np.concatenate(([True], np.diff(times) > 1e-9))   # strictly increasing
    keep[-1] = True
    macro = [align_time, align_time + DESCENT_S, t0, t0 + T]
    return CoveragePlan(macro, [P[0] + coverage.hover * n[0], P[0], P[0], P[-1]],
                        {t0: (times[keep], P[keep])}, t0 + T)


#: degrees: how far from the crown's normal a coverage path on a sphere may reach.
SPHERE_MAX_POLAR_DEG = 60.0
#: degrees: how far around a cylinder, from its crown line, a coverage path may reach.
CYLINDER_MAX_ARC_DEG = 90.0


def check_task_on_surface(task, surface, controller_kind: str, pad_size) -> None:
    """The task's moving frame and coverage path against the surface and the pad (a
    ConfigurationError naming the field): a raster or a spiral needs a plane, sphere or
    cylinder (in whose coordinates it is laid) and must lie on it, its spacing within
    the pad's side across its passes (a raster's lanes; any side for a spiral, whose
    turns run every way); the model's normal needs such a shape too; both need TJ-HIC
    (controller.kind tjhic), whose CTGM and HICM take the surface."""
    moving, coverage = task.frame == "surface_normal", task.path in COVERAGE_PATHS
    if not (moving or coverage):
        return
    if controller_kind != "tjhic":
        field, value = ("task.frame", task.frame) if moving else ("task.path", task.path)
        raise config_error(field, value, f"needs controller.kind tjhic (not "
                           f"{controller_kind}): its CTGM and HICM follow the surface")
    if surface.shape == "mesh":
        if coverage:
            raise config_error("task.path", task.path, "needs surface.shape plane, "
                               f"sphere or cylinder, in whose coordinates the {task.path} "
                               "is laid (a mesh has none)")
        if moving and task.normal_from == "model":
            raise config_error("task.normal_from", task.normal_from, "needs surface.shape "
                               "plane, sphere or cylinder (a mesh's normals are not "
                               "modelled here): use normal_from: force")
    if not coverage:
        return
    c, name = task.coverage(), f"task.{task.path}"
    # the pad's sides lie along the surface's x and y: u, v are x, y but on a cylinder
    # along y, whose u is y and v runs around it along x
    swapped = surface.shape == "cylinder" and surface.cylinder_axis == "y"
    if isinstance(c, RasterConfig):
        across_u = c.lanes_along == "v"            # the lanes are spaced along u
        side = float(pad_size[0 if across_u != swapped else 1])
        where = "the pad's side across the lanes"
    else:
        side, where = float(min(pad_size[:2])), "the pad's shorter side"
    if c.spacing > side:
        raise config_error(f"{name}.spacing", c.spacing,
                           f"is wider than {where} ({side:g} m): the passes would leave "
                           f"strips between them unpressed; set it to at most {side:g} m "
                           "(narrower for a curved surface, whose pressed patch is "
                           "narrower than the pad)")
    size_field, size = f"{name}.{c.EXTENT}", getattr(c, c.EXTENT)
    u_far, v_far = c.far()
    half = np.asarray(pad_size[:2], dtype=float) / 2
    if surface.shape == "sphere":
        def polar(d):            # degrees from the crown of a point d from it in (u, v)
            return math.degrees(math.asin(min(1.0, d / surface.radius)))
        reach = polar(c.farthest_from_origin())
        if polar(math.hypot(*c.center)) > SPHERE_MAX_POLAR_DEG:   # the centre is off
            size_field, size = f"{name}.center", c.center
        if reach > SPHERE_MAX_POLAR_DEG:
            raise config_error(size_field, size, f"reaches {reach:.0f}° from the "
                               f"sphere's crown (radius {surface.radius:g} m; at most "
                               f"{SPHERE_MAX_POLAR_DEG:g}°): the {task.path} is larger "
                               "than the surface; make it smaller or move its center")
    elif surface.shape == "cylinder":
        arc = math.degrees(v_far / surface.radius)
        if math.degrees(abs(c.center[1]) / surface.radius) > CYLINDER_MAX_ARC_DEG:
            size_field, size = f"{name}.center", c.center
        if arc > CYLINDER_MAX_ARC_DEG:
            raise config_error(size_field, size, f"reaches {arc:.0f}° around the "
                               f"cylinder from its crown line (v is the arc length, "
                               f"radius {surface.radius:g} m; at most "
                               f"{CYLINDER_MAX_ARC_DEG:g}°): the {task.path} is larger "
                               "than the surface")
        along = half[1 if swapped else 0]
        if u_far + along > surface.cylinder_length / 2:
            raise config_error(size_field, size, f"runs the pad's face past the "
                               f"cylinder's end (u reaches {u_far:g} m, the face "
                               f"±{along:g} m, the cylinder ±"
                               f"{surface.cylinder_length / 2:g} m): the {task.path} is "
                               "larger than the surface")
    elif surface.compliant == "surface":
        layer = np.asarray(surface.layer_size, dtype=float) / 2
        if u_far + half[0] > layer[0] or v_far + half[1] > layer[1]:
            raise config_error(size_field, size, f"runs the pad's face "
                               f"(±{half[0]:g}, ±{half[1]:g} m) off the compliant layer "
                               f"(±{layer[0]:g}, ±{layer[1]:g} m): the {task.path} is "
                               "larger than the surface")
