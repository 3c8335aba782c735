"""CTGM, the Cartesian Trajectory Generation Module (paper §II.1.2).

Frames: W world, E end-effector. Task-space order and the 12-vector pose: task_space.py.
"""

import bisect
import dataclasses as dc
import itertools
import math
import typing

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.trajectories import PiecewisePolynomial, PiecewisePose

from tjhic_drake.controller.coverage_path import (
    COVERAGE_PATHS,
    PATHS,
    RasterConfig,
    SpiralConfig,
    plan_coverage,
)
from tjhic_drake.controller.surface_frame import NORMAL_SOURCES
from tjhic_drake.errors import config_error
from tjhic_drake.leaf_system import PythonLeafSystem
from tjhic_drake.task_space import (
    POSE_DIM,
    TASK_DIM,
    paper_order,
    rigid_transform,
    smallest_rotation,
)
from tjhic_drake.validation import (
    require_increasing,
    require_nonnegative,
    require_one_of,
    require_positive,
    require_unit_vector,
    require_vector,
)

#: The task frames TaskConfig.frame may name.
TASK_FRAMES = ("surface", "world", "surface_normal")


@dc.dataclass
class Waypoint:
    """One pose of the desired end-effector path, reached at ``time`` (at rest).

    Attributes:
        time: s since the start of the run.
        position: p_WE, m, in W. None: the start position plus ``offset``.
        offset: m, expressed in the task frame C (TaskConfig.frame), added to the start
            position when ``position`` is None: [0.15, 0, 0] slides 15 cm along the
            surface's x axis, whatever its tilt.
        rpy_deg: orientation R_WE as roll-pitch-yaw angles in degrees (Drake's
            RollPitchYaw: R = Rz(yaw) Ry(pitch) Rx(roll)). None: the start orientation,
            turned to face the surface (TaskConfig.align_time).

    "Start" is the end-effector pose measured at initialization, so a path whose first
    waypoint is ``{time: 0}`` cannot jump at start (the paper's warning, §II.1.2).
    """

    time: float = 0.0
    position: typing.Optional[list[float]] = None
    offset: typing.List[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    rpy_deg: typing.Optional[list[float]] = None


def _require_changes(name: str, changes: list, size: int, what: str) -> list:
    """A live session's changes (TaskConfig's force_changes, target_changes,
    selection_changes): entries of ``size`` finite numbers ``what``, their times (the
    first number) increasing strictly from a time after the start."""
    points = [require_vector(f"{name}[{i}]", point, size, what=f"numbers {what}")
              for i, point in enumerate(changes)]
    if points and not points[0][0] > 0:
        raise config_error(f"{name}[0][0]", points[0][0], "must be > 0 s: a change "
                           "comes after the start (the task's own holds before it)")
    if points:
        require_increasing(f"{name}[*][0]", [point[0] for point in points], points[0][0])
    return points


@dc.dataclass
class SelectionSegment:
    """S from ``start_time`` until the next segment: the 6 diagonal entries of the
    selection matrix on the axes x y z α β γ of the task frame C (1 = position-controlled,
    0 = force-controlled)."""

    start_time: float = 0.0
    S: typing.List[float] = dc.field(default_factory=lambda: [1.0, 1.0, 0.0, 1.0, 1.0, 1.0])


@dc.dataclass
class TaskConfig:
    """What the end-effector must do (scenario field ``task``).

    Attributes:
        waypoints: the desired path; the first one must be at time 0. Between waypoints
            the pose moves on a straight line with quaternion (slerp) interpolation of the
            orientation, timed by a minimum-jerk profile, so velocity and acceleration are
            continuous and zero at every waypoint. After the last one it holds.
        frame: the task (constraint) frame C in which S, F_d, the desired impedance and
            the waypoints' offsets are expressed, as the paper defines its trajectories in
            the constraint frame: "surface" (default), the surface's own frame (z its
            outward normal; tilted with surface.tilt_deg), "world", or
            "surface_normal": the surface's frame turned each tick so that its z is the
            outward normal under the pad (controller.surface_frame.SurfaceNormalFrame,
            from ``normal_from``), the pad's desired orientation turned with it.
        normal_from: with frame "surface_normal", where the normal comes from: "model"
            (the surface's known geometry, at its point closest to the pad) or "force"
            (the measured wrench's centre of pressure, for a surface whose normals are
            not known).
        normal_gain: 1/(m·s), with normal_from "force": the estimator's gain g (its time
            constant on a sphere of radius R is 1 / (g R)).
        path: "waypoints" (default: ``waypoints``), "raster" or "spiral": a coverage
            path over the surface (``raster`` or ``spiral``; controller.coverage_path),
            which replaces every waypoint but the first.
        raster: the raster, with path "raster".
        spiral: the spiral, with path "spiral".
        face_surface: when the pad does not face the surface at the start (its E z axis
            not along −n, e.g. on a tilted surface), turn it, about E and by the smallest
            rotation, over [0, align_time]; every waypoint but the first with no rpy_deg
            then has that orientation, and must come at or after align_time. False: such
            waypoints keep the start orientation.
        align_time: s, see face_surface.
        force_direction: unit vector n in C along which F_d acts (the surface normal,
            [0, 0, 1] in the surface's frame).
        force_ramp_time: s; 0 means F_d = desired_force from t = 0 (the paper), T > 0 a
            linear ramp from 0 to desired_force over [0, T].
        force_breakpoints: [[t, F], ...] (s, N), a piecewise-linear F_d(t) instead;
            its last value must equal the scenario's desired_force.
        force_changes: [[t, F], ...] (s, N), changes made to F_d while the run ran
            (a live session's F_d slider writes them: tjhic_drake.run.live): from the
            first one's time on, F_d(t) is piecewise linear through these instead of
            the profile above (which desired_force, and so the gains, still describe).
        force_changes_rate: N/s; 0 (default): F_d linear between the force changes'
            knots. > 0 (a live session writes its live.force_rate here): each segment
            between two different values is a ramp at this rate from its first knot,
            held at its second, which is the same line when the knots lie on such
            ramps, as a live session's do (checked), but evaluated from the ramp's start
            alone: a change made during a ramp cuts the ramp's end knot away, and the
            replay then evaluates bit for bit the ramp the live run evaluated.
        target_changes: [[t_start, t_end, dx, dy, dyaw], ...] (s, s, m, m, degrees),
            changes made to the target while the run ran (a live session's target
            sliders): from t_start the desired pose moves, by a minimum-jerk segment
            ending at t_end, from where it is to the path's last pose shifted by
            (dx, dy) along the task frame's x and y and turned by dyaw about the
            surface normal; the path's later waypoints are left out.
        selection_changes: [[t, mode], ...] (s, 0 or 1), switches made while the run
            ran (a live session's toggle): from t on, the translational axes along the
            force direction are force-controlled (mode 0: S = 0 there) or
            position-controlled (mode 1: S = 1, and F_d drops out there, eq. 5a), the
            other axes as the selection has them. The HICM's deviation carries over
            each switch, so the reference does not jump.
        selection: S(t) by segments (approach, then slide, ...), the first at time 0.
    """

    waypoints: typing.List[Waypoint] = dc.field(default_factory=lambda: [Waypoint()])
    frame: str = "surface"
    normal_from: str = "model"
    normal_gain: float = 20.0
    path: str = "waypoints"
    raster: RasterConfig = dc.field(default_factory=RasterConfig)
    spiral: SpiralConfig = dc.field(default_factory=SpiralConfig)
    face_surface: bool = True
    align_time: float = 4.0
    force_direction: typing.List[float] = dc.field(default_factory=lambda: [0.0, 0.0, 1.0])
    force_ramp_time: float = 0.0
    # list[list[float]], not typing.List[typing.List[float]]: Drake's yaml_load_typed
    # cannot instantiate the nested typing.List (the YAML round trip of every field:
    # tests/test_scenario_input.py).
    force_breakpoints: list[list[float]] = dc.field(default_factory=list)
    force_changes: list[list[float]] = dc.field(default_factory=list)
    force_changes_rate: float = 0.0
    target_changes: list[list[float]] = dc.field(default_factory=list)
    selection_changes: list[list[float]] = dc.field(default_factory=list)
    selection: typing.List[SelectionSegment] = dc.field(
        default_factory=lambda: [SelectionSegment()])

    def validate(self, field: str, desired_force: float) -> None:
        """Checks every field (called once, when the scenario loads)."""
        if not self.waypoints:
            raise config_error(f"{field}.waypoints", [], "needs at least one waypoint")
        require_increasing(f"{field}.waypoints[*].time", [w.time for w in self.waypoints])
        for i, w in enumerate(self.waypoints):
            for name in ("position", "offset", "rpy_deg"):
                value = getattr(w, name)
                if value is not None:
                    require_vector(f"{field}.waypoints[{i}].{name}", value, 3)
        require_one_of(f"{field}.frame", self.frame, TASK_FRAMES)
        require_positive(f"{field}.align_time", self.align_time, "s", 4.0)
        require_one_of(f"{field}.normal_from", self.normal_from, NORMAL_SOURCES)
        require_positive(f"{field}.normal_gain", self.normal_gain, "1/(m·s)", 20.0)
        require_one_of(f"{field}.path", self.path, PATHS)
        for name, default in (("raster", RasterConfig()), ("spiral", SpiralConfig())):
            if self.path != name and getattr(self, name) != default:
                raise config_error(f"{field}.{name}", dc.asdict(getattr(self, name)),
                                   f"is set but {field}.path is {self.path!r}, which "
                                   f"ignores it: set {field}.path: {name}, or leave the "
                                   f"{name} out")
        if self.frame != "surface_normal" and (self.normal_from, self.normal_gain) != (
                "model", 20.0):
            name, value = (("normal_from", self.normal_from)
                           if self.normal_from != "model"
                           else ("normal_gain", self.normal_gain))
            raise config_error(f"{field}.{name}", value, "applies to the moving task "
                               f"frame only, as normal_from and normal_gain do: set "
                               f"{field}.frame: surface_normal, or leave it out")
        if self.path in COVERAGE_PATHS:
            self.coverage().validate(f"{field}.{self.path}", self.align_time)
            if len(self.waypoints) > 1 or self.target_changes:
                raise config_error(f"{field}.path", self.path, "replaces the waypoints "
                                   "after the first: give task.waypoints only the start "
                                   "(and no target_changes), or path: waypoints")
            if len(self.selection) > 1 or self.selection_changes:
                raise config_error(f"{field}.path", self.path, "sets the selection "
                                   "itself (every axis in position until align_time, "
                                   "then task.selection[0].S): give task.selection one "
                                   "segment and no selection_changes")
        if self.frame == "surface_normal" and not np.array_equal(self.force_direction,
                                                                 [0.0, 0.0, 1.0]):
            raise config_error(f"{field}.force_direction", self.force_direction,
                               "must be [0, 0, 1] with frame surface_normal: the force "
                               "acts along the normal the frame follows")
        require_unit_vector(f"{field}.force_direction", self.force_direction,
                            "the surface normal in the task frame")
        require_nonnegative(f"{field}.force_ramp_time", self.force_ramp_time, "s")
        if self.force_breakpoints:
            name = f"{field}.force_breakpoints"
            points = [require_vector(f"{name}[{i}]", point, 2, what="numbers [t, F]")
                      for i, point in enumerate(self.force_breakpoints)]
            require_increasing(f"{name}[*][0]", [t for t, _ in points])
            if points[-1][1] != desired_force:
                raise config_error(name, self.force_breakpoints,
                                   f"must end at desired_force = {desired_force} N")
        changes = _require_changes(f"{field}.force_changes", self.force_changes, 2,
                                   "[t, F]")
        require_nonnegative(f"{field}.force_changes_rate", self.force_changes_rate, "N/s")
        for i in range(len(changes) - 1) if self.force_changes_rate > 0 else ():
            (t0, f0), (t1, f1) = changes[i], changes[i + 1]
            slope = abs(f1 - f0) / (t1 - t0)
            if f1 != f0 and abs(slope - self.force_changes_rate) > \
                    1e-6 * self.force_changes_rate:
                raise config_error(
                    f"{field}.force_changes_rate", self.force_changes_rate,
                    f"is not the slope of force_changes[{i}] to [{i + 1}] ({slope:g} "
                    "N/s): with a rate, every ramp between two knots must be at that "
                    "rate; set it to 0 for F_d linear between the knots")
        for i, point in enumerate(_require_changes(
                f"{field}.target_changes", self.target_changes, 5,
                "[t_start, t_end, dx, dy, dyaw]")):
            if not point[1] >= point[0]:
                raise config_error(f"{field}.target_changes[{i}][1]", point[1],
                                   f"must be >= its t_start {point[0]} s")
        for i, (_, mode) in enumerate(_require_changes(
                f"{field}.selection_changes", self.selection_changes, 2, "[t, mode]")):
            if mode not in (0.0, 1.0):
                raise config_error(f"{field}.selection_changes[{i}][1]", mode, "must be 0 "
                                   "(force control along the normal) or 1 (position)")
        if not self.selection:
            raise config_error(f"{field}.selection", [], "needs a first segment with "
                               "start_time 0")
        require_increasing(f"{field}.selection[*].start_time",
                           [segment.start_time for segment in self.selection])
        n = np.asarray(self.force_direction, dtype=float)
        for i, segment in enumerate(self.selection):
            S = require_vector(f"{field}.selection[{i}].S", segment.S, TASK_DIM)
            if not np.all((S == 0) | (S == 1)):
                raise config_error(f"{field}.selection[{i}].S", segment.S,
                                   "must be the 6 diagonal entries of S, each 1 "
                                   "(position-controlled) or 0 (force-controlled)")
            end = (self.selection[i + 1].start_time if i + 1 < len(self.selection)
                   else np.inf)
            dropped = [axis for axis in range(3) if S[axis] == 1 and n[axis] != 0]
            if dropped and self.max_force_between(segment.start_time, end,
                                                  desired_force) > 0:
                raise config_error(
                    f"{field}.selection[{i}].S", segment.S,
                    f"controls axis {'xyz'[dropped[0]]} in position while "
                    f"{field}.force_direction = {self.force_direction} asks for force "
                    "along it: that part of F_d would be dropped. Set S to 0 on the axes "
                    "of the force direction, or give a force direction along the "
                    "force-controlled axes")

    def force_profile(self, desired_force: float,
                      changes: "typing.Sequence | None" = None) -> typing.Tuple[list, list]:
        """(times, values): the knots of the piecewise-linear F_d(t) along the force
        direction, N (constant after the last): the profile's knots before the first
        of the force changes (``changes``, default force_changes), then the changes'."""
        changes = self.force_changes if changes is None else changes
        if self.force_breakpoints:
            times = [t for t, _ in self.force_breakpoints]
            values = [f for _, f in self.force_breakpoints]
        elif self.path in COVERAGE_PATHS:
            times, values = self.coverage_force_knots(desired_force)
        elif self.force_ramp_time > 0:
            times, values = [0.0, self.force_ramp_time], [0.0, desired_force]
        else:
            times, values = [0.0], [desired_force]
        if changes:
            first = changes[0][0]
            kept = [i for i, t in enumerate(times) if t < first]
            times = [times[i] for i in kept] + [t for t, _ in changes]
            values = [values[i] for i in kept] + [f for _, f in changes]
        return times, values

    def coverage(self) -> "RasterConfig | SpiralConfig | None":
        """The coverage path's configuration (``raster`` or ``spiral``, as ``path``
        names), or None for path "waypoints"."""
        return getattr(self, self.path) if self.path in COVERAGE_PATHS else None

    def coverage_force_knots(self, desired_force: float) -> tuple[list, list]:
        """A coverage path's F_d (with no force_breakpoints): 0 until align_time, while the pad
        moves over the path's start, then a ramp to desired_force over
        force_ramp_time (at least one control period's worth, 1 ms), so that the pad
        lands at rest (controller.coverage_path)."""
        ramp = max(self.force_ramp_time, 1e-3)
        return ([0.0, self.align_time, self.align_time + ramp],
                [0.0, 0.0, desired_force])

    def max_force_between(self, start: float, end: float, desired_force: float) -> float:
        """max |F_d(t)| over [start, end): the profile is piecewise linear, so its
        breakpoints inside and the interval's ends bound it."""
        times, values = self.force_profile(desired_force)
        if len(times) == 1:
            return abs(desired_force)
        times, values = np.asarray(times, dtype=float), np.asarray(values, dtype=float)
        inside = np.concatenate((times[(start <= times) & (times < end)], [start, end if
                                 np.isfinite(end) else max(times[-1], start)]))
        # one interpolation of every point (one per point, each converting the lists,
        # took 101 s for 33,000 breakpoints)
        return float(np.max(np.abs(np.interp(inside, times, values))))


#: rad: a pad whose pressing axis is within this of −n faces the surface already.
FACING_TOLERANCE = 1e-6


class ForceProfile:
    """F_d(t) along the force direction, N: the task's profile (desired_force, a ramp
    or force_breakpoints: Drake's first-order hold, its last value after its end), and
    from the first of the force changes on (``changes``, default the task's
    force_changes: a live session's F_d slider, tjhic_drake.run.live) the changes alone:
    a first-order hold through them, or with task.force_changes_rate ramps at that rate
    from each knot, clamped at the next. A live run and the replay of the scenario.yaml
    it writes evaluate the same arithmetic at the same times, so they agree bit for
    bit."""

    def __init__(self, task: TaskConfig, desired_force: float,
                 changes: "typing.Sequence | None" = None):
        self._constant = desired_force
        if task.force_breakpoints:
            points = np.asarray(task.force_breakpoints, dtype=float)
            self._base = PiecewisePolynomial.FirstOrderHold(points[:, 0],
                                                            points[:, 1][None, :])
        elif task.path in COVERAGE_PATHS:
            times, values = task.coverage_force_knots(desired_force)
            self._base = PiecewisePolynomial.FirstOrderHold(times, [values])
        elif task.force_ramp_time > 0:
            self._base = PiecewisePolynomial.FirstOrderHold(
                [0.0, task.force_ramp_time], [[0.0, desired_force]])
        else:
            self._base = None
        if self._base is not None:
            self._base_end = self._base.end_time()
            self._base_last = float(self._base.value(self._base_end)[0, 0])
        changes = np.asarray(task.force_changes if changes is None else changes,
                             dtype=float).reshape(-1, 2)
        self._from = changes[0, 0] if len(changes) else math.inf
        self._changes_end = changes[-1, 0] if len(changes) else math.inf
        self._last_change = changes[-1, 1] if len(changes) else None
        self._rate = task.force_changes_rate
        self._knot_times, self._knot_values = changes[:, 0].tolist(), changes[:, 1].tolist()
        self._changes = (PiecewisePolynomial.FirstOrderHold(changes[:, 0],
                                                            changes[:, 1][None, :])
                         if len(changes) > 1 and self._rate == 0 else None)
        #: s, after which F_d no longer changes (0: never changes)
        self.end_time = max([0.0] + ([self._base_end] if self._base is not None else [])
                            + ([self._changes_end] if len(changes) else []))

    def value(self, t: float) -> float:
        """F_d(t), N. From a hold's last knot on, that knot's value itself: not the
        hold's last segment evaluated at its end (a + (b − a)/Δt·Δt, which may miss b by
        an ulp), for a live run holds its changes so far, whose last segment its replay
        then holds flat from that same value (a CI run differed by 1.8e-15 N there)."""
        if t >= self._from:
            if t >= self._changes_end:          # (one change: its time is both)
                return self._last_change
            if self._changes is None:           # ramps at task.force_changes_rate
                i = bisect.bisect_right(self._knot_times, t) - 1
                f0, f1 = self._knot_values[i], self._knot_values[i + 1]
                if f1 == f0:
                    return f0
                f = f0 + math.copysign(self._rate, f1 - f0) * (t - self._knot_times[i])
                return min(f, f1) if f1 > f0 else max(f, f1)
            return self._changes.value(t)[0, 0]
        if self._base is None:
            return self._constant
        if t >= self._base_end:
            return self._base_last
        return self._base.value(t)[0, 0]


def facing_orientation(R_WE: RotationMatrix, n_W: np.ndarray) -> RotationMatrix:
    """R_WE turned by the smallest rotation that puts E's z axis (the pad face's outward
    normal, which points into the surface when pressing) along −n_W; R_WE itself (the
    same object) when it is within FACING_TOLERANCE already."""
    a = R_WE.col(2)
    b = -np.asarray(n_W, dtype=float)
    if math.atan2(np.linalg.norm(np.cross(a, b)), float(a @ b)) < FACING_TOLERANCE:
        return R_WE
    return RotationMatrix(smallest_rotation(a, b)) @ R_WE


def min_jerk(tau: np.ndarray) -> tuple[float, float, float]:
    """s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on [0, 1] and its first two derivatives."""
    t2 = tau * tau
    return (t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2),
            30.0 * t2 * (1.0 - tau) ** 2,
            60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau))


class _Plan:
    """The resolved desired trajectory (abstract state of the CTGM)."""

    def __init__(self, path: typing.Optional[PiecewisePose], times: np.ndarray,
                 X_start: RigidTransform, z_d: np.ndarray,
                 moving: typing.List[typing.Tuple[float, float]]):
        self.path = path          # linear/slerp pose path in "path time"
        self.times = times        # waypoint times
        self.X_start = X_start    # the only pose when there is a single waypoint
        self.z_d = z_d
        self.moving = moving      # [t_i, t_i+1] of the segments whose ends differ
        self.live = False         # whether F_d comes from a live session's changes
        self.targets = ()         # (t_start, _Plan from there on) of each target change
        self.pieces = {}          # t_i → the dense path of a coverage segment from t_i


class _Sample:
    """X_d, Ẋ_d, Ẍ_d, F_d, S and Z_d at one time."""

    def __init__(self, r: int):
        self.X_d = np.zeros(POSE_DIM)
        self.Xdot_d = np.zeros(TASK_DIM)
        self.Xddot_d = np.zeros(TASK_DIM)
        self.F_d = np.zeros(TASK_DIM)
        self.S = np.zeros(TASK_DIM)
        self.z_d = np.zeros(r)


#: The CTGM's desired signals in the order of its output port ``desired`` (name, size):
#: the sample of the current tick and the pose part of the next one. Z_d, constant,
#: has a port of its own (its size is the number of additional tasks, maybe 0).
DESIRED_SIGNALS = (("X_d", POSE_DIM), ("Xdot_d", TASK_DIM), ("Xddot_d", TASK_DIM),
                   ("F_d", TASK_DIM), ("S", TASK_DIM), ("X_d_next", POSE_DIM),
                   ("Xdot_d_next", TASK_DIM), ("Xddot_d_next", TASK_DIM))
#: name -> its slice of ``desired``
DESIRED = {name: slice(end - size, end) for (name, size), end in zip(
    DESIRED_SIGNALS, itertools.accumulate(size for _, size in DESIRED_SIGNALS))}
DESIRED_SIZE = sum(size for _, size in DESIRED_SIGNALS)
#: The pose part of a sample, and where it is in ``desired`` for this tick and the next:
#: two contiguous blocks of the same layout.
_POSE = ("X_d", "Xdot_d", "Xddot_d")
_POSE_NOW = slice(DESIRED["X_d"].start, DESIRED["Xddot_d"].stop)
_POSE_NEXT = slice(DESIRED["X_d_next"].start, DESIRED["Xddot_d_next"].stop)
_SAMPLED = ("X_d", "Xdot_d", "Xddot_d", "F_d", "S")


def _within(intervals, t: float, margin: float) -> bool:
    """Whether t lies in some [a, b + margin] of ``intervals``, which are in time order
    and do not overlap (a path's moving segments): only the last one starting at or
    before t can hold it, found by bisection (a scan of 11,000 waypoints' segments ran
    every tick)."""
    i = bisect.bisect_right(intervals, (t, math.inf)) - 1
    return i >= 0 and t <= intervals[i][1] + margin


class CartesianTrajectoryGenerator(PythonLeafSystem):
    """CTGM: desired pose, velocity and acceleration X_d, Ẋ_d, Ẍ_d, the desired force
    F_d(t), the selection S(t), and the additional tasks' references Z_d (§II.1.2).

    Path. Waypoints (TaskConfig) are joined by Drake's PiecewisePose.MakeLinear (straight
    lines, slerp of the orientation quaternions), traversed with a minimum-jerk time
    scaling per segment: on [t_i, t_i+1], with Δ = t_i+1 − t_i and τ = (t − t_i)/Δ,

        X_d(t) = P(t_i + Δ s(τ)),   Ẋ_d = P'(·) s'(τ),   Ẍ_d = P'(·) s''(τ) / Δ,

    s(τ) = 10τ³ − 15τ⁴ + 6τ⁵. P' is constant on a segment, so velocity and acceleration
    are continuous everywhere and zero at each waypoint.

    Coverage path (TaskConfig.path "raster" or "spiral", controller.coverage_path).
    It is one segment of its own, timed by its dense points (straight between two a few mm
    apart on the surface, each reached at the time the raster's speed profile gives):
    Ẋ_d is the constant velocity between two points, and Ẍ_d is left at 0 (the turn at
    a point, |v|² / R, is 8 mm/s² at 50 mm/s on R 0.3 m; Ẍ_d enters only the force
    axis' u, eq. 5a, along which the path does not move).

    Moving task frame (TaskConfig.frame "surface_normal"). The desired orientation
    turns with the normal under the pad: R_d = R_WF R_WC₀ᵀ R_d,plan each tick, with
    R_WF on the input ``task_frame`` (controller.surface_frame.SurfaceNormalFrame), so
    the pad faces it.

    Task frame. Offsets and the force direction n are given in the task frame C
    (R_WC); the outputs are in W. When the pad does not face the surface at the start,
    the path first turns it, about E, by the smallest rotation that puts E's z along
    −n_W = −R_WC n, over [0, align_time] (facing_orientation).

    Force and selection. F_d(t) = f(t) [R_WC n; 0] (in W) with f constant
    (desired_force), a ramp, or piecewise linear (Drake's
    PiecewisePolynomial.FirstOrderHold); S(t) piecewise constant, on C's axes.

    Start. Waypoints without a position or orientation take them from the end-effector
    pose measured at initialization (the FKM's X), and additional tasks with target None
    hold their measured start value (the FKM's z): both are resolved by an
    initialization event, so a run started from any state begins exactly where the arm
    is. X and z are read only then.

    Sampling. The CTGM is a sampled system at the control period T: its outputs are its
    state (read at the cost of a copy). At each tick t_k it writes the sample for
    t_k + T, in the same phase as the plant's step from t_k to t_k + T (an unrestricted
    update), so the controller, which then samples the arm at t_k + T, finds the desired
    values of that same instant. While the path holds still and F_d and S are constant
    (most of a surface-cleaning task) there is nothing to write and the update returns
    at once. :meth:`evaluate` gives the sample at any time.

    One tick ahead. It also outputs X_d_next and Xdot_d_next, the desired pose and
    velocity one control period after X_d and Ẋ_d (written in the same update): the
    HICM composes with them the reference the ATJCM will use at the next tick, and holds
    it in its state, so no output of either is computed by a callback.

    One port. The sample is one state group and one output port, ``desired``
    (DESIRED_SIGNALS: X_d, Ẋ_d, Ẍ_d, F_d, S, then X_d, Ẋ_d, Ẍ_d one tick ahead), which the
    HICM reads once per tick (seven port evaluations were 10 % of the controller's
    time); a Drake Demultiplexer gives each signal its own port for the loggers and the
    baselines (controller_slot.contract.add_plan_and_limits). Z_d, constant, is its
    own port.

    Ports::

        X (12), z (r) (FKM) ──▶ CTGM ──▶ desired (60), z_d (r)
    """

    def __init__(self, task: TaskConfig, desired_force: float,
                 additional_task_targets: typing.Sequence[typing.Optional[float]] = (),
                 control_period: float = 0.001,
                 R_WC: RotationMatrix = RotationMatrix(), surface=None):
        """
        Args:
            task: the path, force profile and selection (validated).
            desired_force: N, the final F_d along task.force_direction.
            additional_task_targets: Z_d of each additional task (None: hold the start).
            control_period: T, s.
            R_WC: the task frame C's orientation in W (TaskConfig.frame, resolved; with
                frame "surface_normal", the nominal frame C₀).
            surface: the surface's SurfaceGeometry, for a coverage path (task.path).
        """
        super().__init__()
        assert control_period > 0
        self._task = task
        self._R_WC = R_WC
        coverage = task.coverage()
        self._coverage = (plan_coverage(coverage, surface, task.align_time)
                          if coverage is not None else None)
        self._moving_frame = task.frame == "surface_normal"
        self._targets = list(additional_task_targets)
        self._T = control_period
        r = len(self._targets)
        self._r = r
        n = np.asarray(task.force_direction, dtype=float)
        self._force = ForceProfile(task, desired_force)
        self._force_changing = ([(0.0, self._force.end_time)]
                                if self._force.end_time > 0 else [])
        self._desired_force = desired_force
        self._n_W = R_WC @ n                                    # the surface normal in W
        self._force_direction = np.concatenate((self._n_W, np.zeros(3)))
        self._selection_times = [s.start_time for s in task.selection]
        self._selection_values = [np.asarray(s.S, dtype=float) for s in task.selection]
        if coverage is not None:        # position control until the pad is over it
            self._selection_times = [0.0, task.align_time]
            self._selection_values = [np.ones(TASK_DIM), self._selection_values[0]]
        #: the translational axes of C along the force direction (a switch's axes)
        self._normal_axes = np.flatnonzero(np.abs(n) > 0)
        self._switch_times = [change[0] for change in task.selection_changes]
        # After this time nothing the CTGM outputs can change.
        self._static_after = max([task.waypoints[-1].time, self._selection_times[-1],
                                  task.align_time]
                                 + [end for _, end in self._force_changing]
                                 + [change[1] for change in task.target_changes]
                                 + self._switch_times
                                 + ([self._coverage.end_time] if self._coverage else []))

        self._X = self.DeclareVectorInputPort("X", POSE_DIM)
        self._z = self.DeclareVectorInputPort("z", r)
        # Live force changes (a live session's F_d slider, tjhic_drake.run.live): read
        # each tick when connected, else never (whether it is: at initialization).
        self._changes = self.DeclareAbstractInputPort("force_changes",
                                                      AbstractValue.Make(()))
        self._target_changes = self.DeclareAbstractInputPort("target_changes",
                                                             AbstractValue.Make(()))
        self._selection_changes = self.DeclareAbstractInputPort("selection_changes",
                                                                AbstractValue.Make(()))
        self._live_profiles, self._live_plans = {}, {}
        # The moving task frame's R_WC (9, column by column; frame "surface_normal"):
        # the pad's desired orientation turns with it each tick.
        self._frame = (self.DeclareVectorInputPort("task_frame", 9)
                       if self._moving_frame else None)
        # ... and the plan's own pose one period ahead, unturned (_write_turned)
        self._plan_next = (self.DeclareDiscreteState(_POSE_NEXT.stop - _POSE_NEXT.start)
                           if self._moving_frame else None)
        # The measured start (X, z) is numeric state, in the Context. The plan is a pure
        # function of it (and of the task, fixed at construction), made once per start
        # and never modified: it is memoized by the start's value, so two Contexts with
        # the same start share one immutable plan and two with different starts each get
        # their own. Not a cache entry: this System's periodic unrestricted update
        # invalidates every state-dependent cache entry each tick, and rebuilding the
        # plan each tick cost 45 µs of the controller's 208 (scripts/benchmark.py
        # --quick --baseline, C − A: 253.5 against 208.6 µs); not abstract state, which
        # every unrestricted update would deep-copy.
        self._start = self.DeclareDiscreteState(POSE_DIM + r + 1)   # X, z, live (0 | 1)
        self._plans = {}
        # One state group and one port for what the HICM reads each tick (DESIRED): one
        # port evaluation instead of seven, the sample written in place.
        self._desired = self.DeclareDiscreteState(DESIRED_SIZE)
        self._z_d = self.DeclareDiscreteState(r)
        self.DeclareStateOutputPort("desired", self._desired)
        self.DeclareStateOutputPort("z_d", self._z_d)
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize)
        self.DeclarePeriodicUnrestrictedUpdateEvent(control_period, 0.0, self._update)

    @property
    def control_period(self) -> float:
        return self._T

    def resolve_plan(self, X_start: RigidTransform, z_start: np.ndarray) -> _Plan:
        """The desired path and references for an arm that starts at X_start, z_start."""
        R_start = X_start.rotation()
        R_face = (facing_orientation(R_start, self._n_W) if self._task.face_surface
                  else R_start)
        times, poses = [], []
        for i, w in enumerate(self._task.waypoints):
            p = (np.asarray(w.position, dtype=float) if w.position is not None
                 else X_start.translation() + self._R_WC @ np.asarray(w.offset, dtype=float))
            R = (RotationMatrix(RollPitchYaw(np.radians(w.rpy_deg)))
                 if w.rpy_deg is not None else R_start if i == 0 else R_face)
            times.append(w.time)
            poses.append(RigidTransform(R, p))
        pieces = {}
        if self._coverage is not None:   # a coverage path: the start, then its waypoints
            times, poses = times[:1], poses[:1]
            for t, p in zip(self._coverage.times, self._coverage.positions):
                times.append(t)
                poses.append(RigidTransform(R_face, p))
            for t, (dense_times, points) in self._coverage.pieces.items():
                pieces[t] = PiecewisePose.MakeLinear(      # timed: evaluated at t itself
                    dense_times, [RigidTransform(R_face, p) for p in points])
        align = self._task.align_time
        if R_face is not R_start and align not in times:
            # Turn the pad to face the surface over [0, align_time], about E.
            i = bisect.bisect(times, align)
            times.insert(i, align)
            poses.insert(i, RigidTransform(R_face, poses[i - 1].translation()))
        times = np.array(times)
        path = PiecewisePose.MakeLinear(times, poses) if len(poses) > 1 else None
        moving = [(times[i], times[i + 1]) for i in range(len(poses) - 1)
                  if not poses[i].IsExactlyEqualTo(poses[i + 1])]
        z_d = np.array([z_start[i] if target is None else target
                        for i, target in enumerate(self._targets)])
        plan = _Plan(path, times, poses[0], z_d, moving)
        plan.pieces = pieces
        return plan

    def with_targets(self, base: _Plan, changes) -> _Plan:
        """``base`` with the target changes ``changes`` (TaskConfig.target_changes):
        each a minimum-jerk segment from the desired pose at its t_start (under the
        plan so far) to the base path's last pose shifted by (dx, dy) along C's x, y
        and turned by dyaw about the normal, held after its t_end. The same arithmetic
        for a live run and for its replay, so the poses agree bit for bit."""
        if not changes:
            return base
        plan = _Plan(base.path, base.times, base.X_start, base.z_d, [])
        plan.live = base.live
        end = base.path.GetPose(base.times[-1]) if base.path is not None else base.X_start
        first = changes[0][0]
        moving = [segment for segment in base.moving if segment[0] < first]
        targets = []
        sample = _Sample(self._r)
        for t_start, t_end, dx, dy, dyaw in changes:
            plan.targets = tuple(targets)
            self._evaluate_pose(plan, t_start, sample)
            X_from = rigid_transform(sample.X_d)
            X_to = RigidTransform(
                RotationMatrix(AngleAxis(math.radians(dyaw), self._n_W)) @ end.rotation(),
                end.translation() + self._R_WC @ np.array([dx, dy, 0.0]))
            if t_end > t_start and not X_from.IsExactlyEqualTo(X_to):
                times = np.array([t_start, t_end])
                sub = _Plan(PiecewisePose.MakeLinear(times, [X_from, X_to]), times,
                            X_from, base.z_d, [(t_start, t_end)])
                moving.append((t_start, t_end))
            else:
                sub = _Plan(None, np.array([t_start]), X_to, base.z_d, [])
                moving.append((t_start, t_start))
            targets.append((t_start, sub))
        plan.targets, plan.moving = tuple(targets), moving
        return plan

    def evaluate(self, plan: _Plan, t: float, sample: "_Sample | None" = None) -> _Sample:
        """The desired values at time ``t`` for ``plan``."""
        if sample is None:
            sample = _Sample(self._r)
        self._evaluate_pose(plan, t, sample)
        self._evaluate_force(t, sample)
        sample.S[:] = self._selection_at(t)
        sample.z_d[:] = plan.z_d
        return sample

    def _evaluate_pose(self, plan: _Plan, t: float, sample: _Sample) -> None:
        if plan.targets and t >= plan.targets[0][0]:       # a target change's segment
            plan = plan.targets[bisect.bisect_right(
                [start for start, _ in plan.targets], t) - 1][1]
        times = plan.times
        if plan.path is None or t >= times[-1]:
            X = plan.path.GetPose(times[-1]) if plan.path is not None else plan.X_start
            sample.Xdot_d[:] = 0.0
            sample.Xddot_d[:] = 0.0
        else:
            i = int(np.searchsorted(times, t, side="right")) - 1
            piece = plan.pieces.get(times[i]) if plan.pieces else None
            if piece is not None:          # a coverage segment, timed by its own points
                X = piece.GetPose(t)
                sample.Xdot_d[:] = paper_order(piece.GetVelocity(t))
                sample.Xddot_d[:] = 0.0
            else:
                duration = times[i + 1] - times[i]
                s, s_dot, s_ddot = min_jerk((t - times[i]) / duration)
                t_path = times[i] + duration * s
                X = plan.path.GetPose(t_path)
                V = paper_order(plan.path.GetVelocity(t_path))  # P' on this segment
                sample.Xdot_d[:] = V * s_dot
                sample.Xddot_d[:] = V * (s_ddot / duration)
        M = X.GetAsMatrix34()
        sample.X_d[:3] = M[:, 3]
        sample.X_d[3:] = M[:, :3].reshape(9, order="F")

    def _evaluate_force(self, t: float, sample: _Sample,
                        force: "ForceProfile | None" = None) -> None:
        force = self._force if force is None else force
        sample.F_d[:] = force.value(t) * self._force_direction

    def _evaluate_live_force(self, changes, t: float, sample: _Sample) -> None:
        """F_d at ``t`` through the profile with a live session's ``changes`` (a tuple
        of (t, F), replaced whole at each change: memoized by identity, the tuple kept
        so that its id stays its own)."""
        if not changes:
            self._evaluate_force(t, sample)
            return
        entry = self._live_profiles.get(id(changes))
        if entry is None or entry[0] is not changes:
            if len(self._live_profiles) > 16:
                self._live_profiles.clear()
            entry = self._live_profiles[id(changes)] = (changes, ForceProfile(
                self._task, self._desired_force, changes))
        self._evaluate_force(t, sample, entry[1])

    def _selection_at(self, t: float, changes=None) -> np.ndarray:
        """S(t): the selection's segment at t, its normal axes switched by the last of
        the selection changes (``changes``, default the task's) at or before t."""
        S = self._selection_values[bisect.bisect_right(self._selection_times, t) - 1]
        changes = self._task.selection_changes if changes is None else changes
        if changes:
            i = bisect.bisect_right([change[0] for change in changes], t) - 1
            if i >= 0:
                S = S.copy()
                S[self._normal_axes] = changes[i][1]
        return S

    def _write(self, discrete_state, sample: _Sample, names) -> None:
        desired = discrete_state.get_mutable_value(self._desired)
        for name in names:
            desired[DESIRED[name]] = getattr(sample, name.removesuffix("_next"))

    def plan(self, context) -> _Plan:
        """The desired path and references for the start recorded in ``context``
        (memoized by the start's value: the constructor's comment)."""
        start = context.get_discrete_state(self._start).value()
        key = start.tobytes()
        plan = self._plans.get(key)
        if plan is None:
            if len(self._plans) > 16:
                self._plans.clear()
            plan = self.resolve_plan(rigid_transform(start[:POSE_DIM]),
                                     start[POSE_DIM:-1])
            plan.live = bool(start[-1])
            if not plan.live and self._task.target_changes:   # a live session's replay
                plan = self.with_targets(plan, tuple(
                    tuple(change) for change in self._task.target_changes))
            self._plans[key] = plan
        return plan

    def _live_plan(self, context, plan: _Plan) -> _Plan:
        """``plan`` with the live session's target changes (its input target_changes,
        a tuple replaced whole at each change: memoized by identity)."""
        changes = self._target_changes.Eval(context)
        if not changes:
            return plan
        entry = self._live_plans.get(id(changes))
        if entry is None or entry[0] is not changes or entry[1] is not plan:
            if len(self._live_plans) > 16:
                self._live_plans.clear()
            entry = self._live_plans[id(changes)] = (changes, plan,
                                                     self.with_targets(plan, changes))
        return entry[2]

    def _initialize(self, context, state) -> None:
        X, z = self._X.Eval(context), self._z.Eval(context)
        live = all(port.HasValue(context) for port in (
            self._changes, self._target_changes, self._selection_changes))
        discrete_state = state.get_mutable_discrete_state()
        discrete_state.set_value(self._start, np.concatenate((X, z, [float(live)])))
        plan = self.resolve_plan(rigid_transform(X), z)
        if not live and self._task.target_changes:
            plan = self.with_targets(plan, tuple(
                tuple(change) for change in self._task.target_changes))
        t = context.get_time()
        sample = self.evaluate(plan, t)
        if live:
            self._evaluate_live_force(self._changes.Eval(context), t, sample)
        self._write(discrete_state, sample, _SAMPLED)
        discrete_state.set_value(self._z_d, sample.z_d)
        self._write_next(discrete_state, plan, t + self._T)
        if self._moving_frame:
            self._write_turned(context, discrete_state, plan, t)

    def _write_turned(self, context, discrete_state, plan: _Plan, t: float,
                      now: "np.ndarray | None" = None) -> None:
        """The pose samples at t and t + T, turned with the moving task frame (frame
        "surface_normal"): R_d = R(n₀ → n̂) R_d,plan, ω_d and its rate turned alike,
        R(n₀ → n̂) = R_WF R_WC₀ᵀ (surface_frame.SurfaceNormalFrame). The frame's own
        turning rate is left out of ω_d: the HICM composes R_r with R_d exactly, and
        ω_d enters only the reported ω_r. Over [0, align_time] the turn comes in by the
        minimum-jerk s(t / align_time) of its angle (as the plan's own turn to face the
        surface), so a pad that starts over a tilted part of the surface is not asked
        to turn at once (the model's normal under it at t = 0 is 19° off on a sphere of
        0.3 m, 0.1 m from its crown).

        The plan is evaluated once a tick: ``now``, the plan's own (unturned) sample at
        t, is the one held a tick ago for t + T (state ``plan_next``; evaluated here at
        initialization, None)."""
        turn = (self._frame.Eval(context).reshape(3, 3, order="F")
                @ self._R_WC.matrix().T)
        align = self._task.align_time
        angle_axis = RotationMatrix(turn).ToAngleAxis() if t < align else None
        if now is None:
            now = self._pose_sample(plan, t)
        after = self._pose_sample(plan, t + self._T)
        discrete_state.set_value(self._plan_next, after)
        desired = discrete_state.get_mutable_value(self._desired)
        for t_sample, sample, block in ((t, now, _POSE_NOW), (t + self._T, after,
                                                               _POSE_NEXT)):
            R_turn = turn
            if t_sample < align:            # the turn comes in over align_time
                R_turn = AngleAxis(min_jerk(t_sample / align)[0] * angle_axis.angle(),
                                   angle_axis.axis()).rotation()
            turned = sample.copy()
            turned[3:12] = (R_turn @ sample[3:12].reshape(3, 3, order="F")).reshape(
                9, order="F")
            turned[15:18] = R_turn @ sample[15:18]          # ω_d
            turned[21:24] = R_turn @ sample[21:24]          # its rate
            desired[block] = turned

    def _pose_sample(self, plan: _Plan, t: float) -> np.ndarray:
        """[X_d; Ẋ_d; Ẍ_d] of ``plan`` at ``t`` (24: a pose block of ``desired``)."""
        sample = _Sample(self._r)
        self._evaluate_pose(plan, t, sample)
        return np.concatenate((sample.X_d, sample.Xdot_d, sample.Xddot_d))

    def _write_next(self, discrete_state, plan: _Plan, t: float) -> None:
        """The pose sample one period ahead of the current one (X_d_next, Xdot_d_next,
        Xddot_d_next): what the HICM composes its next reference with."""
        sample = _Sample(self._r)
        self._evaluate_pose(plan, t, sample)
        self._write(discrete_state, sample, [name + "_next" for name in _POSE])

    def _update(self, context, state) -> None:
        """Writes the sample for the next tick, only the parts that change: its pose is
        the one written a tick ago one period ahead (X_d_next, ...), and the pose one
        period after it is evaluated anew."""
        discrete_state = state.get_mutable_discrete_state()
        T = self._T
        t_next = context.get_time() + T
        plan = self.plan(context)
        if plan.live:
            plan = self._live_plan(context, plan)
        if self._moving_frame:             # the pose turns with the frame every tick
            self._write_turned(context, discrete_state, plan, t_next,
                               context.get_discrete_state(self._plan_next).value())
        if t_next > self._static_after + 2 * T and not plan.live:
            return
        if not self._moving_frame:
            if _within(plan.moving, t_next, T):
                desired = discrete_state.get_mutable_value(self._desired)
                desired[_POSE_NOW] = desired[_POSE_NEXT]
            if _within(plan.moving, t_next + T, T):
                self._write_next(discrete_state, plan, t_next + T)
        if plan.live:                   # F_d as the live session has it (every tick)
            sample = _Sample(self._r)
            self._evaluate_live_force(self._changes.Eval(context), t_next, sample)
            self._write(discrete_state, sample, ("F_d",))
        elif _within(self._force_changing, t_next, self._T):
            sample = _Sample(self._r)
            self._evaluate_force(t_next, sample)
            self._write(discrete_state, sample, ("F_d",))
        # S: at the selection's own switches (as before); from a live session's first
        # switch on, every tick (its times need not fall on the tick grid, and a window
        # (t − T, t] can miss a time by a rounding), the same rule live and in a replay
        switches = (self._selection_changes.Eval(context) if plan.live
                    else self._task.selection_changes)
        if (switches and t_next >= switches[0][0] - T) or any(
                t_next - T < start <= t_next for start in self._selection_times):
            discrete_state.get_mutable_value(self._desired)[DESIRED["S"]] = \
                self._selection_at(t_next, switches)
