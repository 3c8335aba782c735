"""metrics.json: what a run achieved, computed from its log, one registered function per
metric (:data:`METRICS`; each function's docstring is that metric's definition).

:func:`compute_metrics` runs every entry of the registry in order, and that order is the
JSON's. A new metric is one decorated function here::

    @metric("my_metric_N", "N", signals=("F_e",), window="the whole run")
    def _my_metric(run: RunRecord):
        # its docstring: what it is, in the paper's convention
        return float(np.max(np.abs(run.log["F_e"][:, 2])))

It reads the log through ``run`` (a :class:`RunRecord`, whose cached properties hold
what several metrics share: the normal force, the force windows, the pose errors) and
returns a number, a string or None (no value: the window is empty, or the log lacks
the signal).

All errors are in the paper's convention. The force metrics use the true contact force
(ContactResults), not the sensor, so a noisy or biased sensor is judged by what the arm
really did to the surface; ``sensor_force_error_*`` give the same on the sensor's
reading. A hardware run, with no ContactResults, uses the sensor's
(``force_source: "sensor"``). Forces are along the surface normal n = R_WC n_C, the task
frame's force direction; position errors are on the task frame's axes.

The force windows (:class:`ForceWindows`):

* first contact t_c: the first sample where |f| > CONTACT_THRESHOLD_N;
* the hold phase: from max(t_c, the time F_d reaches its final value) to the end;
* the settle time t_s: the first time in the hold phase after which |f − F_d| ≤ 5 % |F_d|
  for the rest of it;
* the steady window: from max(t_c + 3 (t_s − t_c), t_s + 1 s) to the end: once the
  transient has had twice as long again as it took to enter the 5 % band, and at least
  a second (right at t_s the error is 5 % of F_d by definition, 1 N at 20 N, which says
  nothing about the plateau the paper's ±0.05 N refers to);
* the first hold: from the hold phase's first sample at which the desired pose is at
  rest (neither moving nor turning) until it next moves or turns (or the end), with a
  settle time of its own, t_h: the first time in it after which |f − F_d| ≤ 5 % |F_d|
  to its end (t_s itself for a run that settles before it moves and stays in the
  band);
* the static window: from t_h + 1 s to the first hold's end: the held force before a
  slide (the steady window runs on into a slide), after any motion before it (a turn
  to face a tilted surface, a raster's move to its first lane);
* the fixed window: from max(t_c + FIXED_WINDOW_AFTER_CONTACT_S, the hold phase's start)
  to the end, the same span for every run whatever its settling: the steady window
  starts where each run's force entered the 5 % band, so a controller that settles
  later is judged on a shorter, later window; compare controllers on this one.
"""

import dataclasses as dc
import functools
import json
import typing

import numpy as np

from tjhic_drake.task_space import orientation_error

CONTACT_THRESHOLD_N = 0.05
SETTLE_BAND = 0.05
#: s after first contact at which the fixed window starts (the rate issue's settle bound)
FIXED_WINDOW_AFTER_CONTACT_S = 2.0


def _first_index_staying_within(error: np.ndarray, band: float):
    """Index after which |error| ≤ band for good, or None."""
    outside = np.flatnonzero(np.abs(error) > band)
    if outside.size == 0:
        return 0
    last = outside[-1] + 1
    return last if last < error.size else None


def pose_errors(log: dict, R_WC=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(p_d − p, p_r − p, e_o(R_d, R)), each (N, 3) (p_r − p None when the log has no
    X_r), from a log, expressed in the task frame C (R_WC, a RotationMatrix; default
    W; the moving task frame's own at each sample when the log has it, task_frame),
    whose axes S refers to."""
    e_p = log["X_d"][:, :3] - log["X"][:, :3]
    e_r = log["X_r"][:, :3] - log["X"][:, :3] if "X_r" in log else None
    e_o = np.array([orientation_error(x_d, x)
                    for x_d, x in zip(log["X_d"], log["X"])]).reshape(-1, 3)
    if "task_frame" in log:          # the moving task frame's, sample by sample
        R = log["task_frame"].reshape(-1, 3, 3).transpose(0, 2, 1)   # (N, 3, 3) R_WC
        e_p, e_o = np.einsum("ni,nij->nj", e_p, R), np.einsum("ni,nij->nj", e_o, R)
        e_r = np.einsum("ni,nij->nj", e_r, R) if e_r is not None else None
    elif R_WC is not None:
        R = R_WC.matrix()            # rows e_W → e_C = R_CW e_W, i.e. e_W @ R_WC
        e_p, e_o = e_p @ R, e_o @ R
        e_r = e_r @ R if e_r is not None else None
    return e_p, e_r, e_o


def surface_normal(scenario, R_WC) -> np.ndarray:
    """n in W: the task frame's force direction, R_WC n_C (``scenario``: a Scenario,
    untyped here: the scenario module imports the figures, which import this one)."""
    return R_WC.matrix() @ np.asarray(scenario.task.force_direction, dtype=float)


@dc.dataclass(frozen=True)
class ForceWindows:
    """The sample indices of the module docstring's force windows (None where a window
    does not exist: no contact, no force task, never settled)."""

    contact: typing.Optional[int] = None           # first contact
    hold: typing.Optional[int] = None              # the hold phase's first sample
    settle: typing.Optional[int] = None            # t_s
    steady: typing.Optional[int] = None            # the steady window's first sample
    t_steady: typing.Optional[float] = None
    static: typing.Optional[np.ndarray] = None     # mask of the static window


def force_windows(t: np.ndarray, f: np.ndarray,
                  F_d: "np.ndarray | None") -> ForceWindows:
    """The force windows of the normal force ``f`` against ``F_d`` (None: no force
    task), samples at ``t`` (module docstring)."""
    touching = np.abs(f) > CONTACT_THRESHOLD_N
    if not touching.any():
        return ForceWindows()
    i_contact = int(np.argmax(touching))
    if F_d is None:
        return ForceWindows(i_contact)
    final = F_d[-1]
    reached = np.flatnonzero(np.abs(F_d - final) > 1e-9)
    i_hold = max(i_contact, int(reached[-1]) + 1 if reached.size else 0)
    if i_hold >= t.size:
        return ForceWindows(i_contact)
    k = _first_index_staying_within(f[i_hold:] - F_d[i_hold:], SETTLE_BAND * abs(final))
    if k is None:
        return ForceWindows(i_contact, i_hold)
    t_settle, t_contact = float(t[i_hold + k]), float(t[i_contact])
    t_steady = min(max(t_contact + 3 * (t_settle - t_contact), t_settle + 1.0),
                   float(t[-1]))
    steady = min(int(np.searchsorted(t, t_steady)), t.size - 1)
    return ForceWindows(i_contact, i_hold, i_hold + k, steady, t_steady, None)


class RunRecord:
    """A run's log as the metrics read it: the log and, computed once, what several
    metrics share. Built from a whole run (:meth:`from_run`) or from the force signals
    alone (the station server's metrics: ``log`` None)."""

    def __init__(self, t: np.ndarray, f: np.ndarray, f_sensor: np.ndarray,
                 F_d: "np.ndarray | None", moving: "np.ndarray | None",
                 log: "dict | None" = None, scenario=None, status=None, R_WC=None,
                 normal: "np.ndarray | None" = None, force_source: "str | None" = None,
                 surface=None, normals: "np.ndarray | None" = None):
        self.t, self.f, self.f_sensor, self.F_d = t, f, f_sensor, F_d
        self.moving = np.zeros(t.size, dtype=bool) if moving is None else moving
        self.log, self.scenario, self.status, self.R_WC = log, scenario, status, R_WC
        self.normal, self.force_source = normal, force_source
        #: the surface's geometry (SurfaceGeometry; None: unknown, a mesh), and its
        #: normal under the pad at each sample (N, 3)
        self.surface, self.normals = surface, normals

    @classmethod
    def from_run(cls, log: dict, scenario, status, R_WC, surface=None) -> "RunRecord":
        t = log["t"]
        n = surface_normal(scenario, R_WC)
        # The true normal force (F_e's sign); a hardware run has no ContactResults and
        # uses the sensor's (run_controller.py).
        contact = "f_contact" in log
        wrench = log["f_contact"] if contact else log["F_e"][:, :3]
        normals = None
        if surface is not None and t.size:
            normals = np.array([surface.normal_at(p) for p in log["X"][:, :3]])
        if normals is not None and scenario.task.frame == "surface_normal":
            # along the normal under the pad, sample by sample (the moving task frame)
            f = np.einsum("ij,ij->i", wrench, normals)
            f_sensor = np.einsum("ij,ij->i", log["F_e"][:, :3], normals)
        else:
            f, f_sensor = wrench @ n, log["F_e"][:, :3] @ n
        F_d = log["F_d"][:, :3] @ n if "F_d" in log else None    # (the CTGM's, along C₀)
        moving = np.linalg.norm(log["Xdot_d"][:, :3], axis=1) > 1e-6
        return cls(t, f, f_sensor, F_d, moving, log, scenario, status, R_WC, n,
                   "contact" if contact else "sensor", surface, normals)

    @functools.cached_property
    def windows(self) -> ForceWindows:
        return force_windows(self.t, self.f, self.F_d)

    @functools.cached_property
    def first_hold(self):
        """The first hold's (start, end, settle) sample indices (_first_hold)."""
        return _first_hold(self)

    @functools.cached_property
    def pose_errors(self):
        return pose_errors(self.log, self.R_WC)

    @functools.cached_property
    def position_axes(self) -> np.ndarray:
        return self.log["S"][:, :3] > 0.5

    def steady(self, signal: np.ndarray) -> "np.ndarray | None":
        """signal − F_d over the steady window, or None."""
        w = self.windows
        return None if w.steady is None else (signal - self.F_d)[w.steady:]


def _max_abs(error: "np.ndarray | None"):
    return None if error is None else float(np.max(np.abs(error)))


def _rms(error: "np.ndarray | None"):
    return None if error is None else float(np.sqrt(np.mean(error ** 2)))


@dc.dataclass(frozen=True)
class Metric:
    """One entry of metrics.json: its name, unit ("" for none), the log's signals it
    reads, the window it is taken over, and the function that computes it (whose
    docstring defines it)."""

    name: str
    unit: str
    signals: typing.Tuple[str, ...]
    window: str
    compute: typing.Callable[[RunRecord], object]

    @property
    def definition(self) -> str:
        return " ".join((self.compute.__doc__ or "").split())


#: Every metric, in metrics.json's order.
METRICS: typing.Dict[str, Metric] = {}

#: The windows of the metrics that need only the force signals (force_metrics).
FORCE_WINDOWS = ("first contact", "settling", "steady", "static", "sliding in contact",
                 "hold phase")


def metric(name: str, unit: str, signals: typing.Sequence[str] = (),
           window: str = "the whole run"):
    """Registers the decorated function as the metric ``name`` (module docstring)."""
    def register(compute):
        assert name not in METRICS, f"metric {name} registered twice"
        METRICS[name] = Metric(name, unit, tuple(signals), window, compute)
        return compute
    return register


def _status_metric(name: str, unit: str, attribute: str, definition: str) -> None:
    """Registers the metric ``name``: the run's RunStatus ``attribute``."""
    def compute(run):
        return getattr(run.status, attribute)
    compute.__doc__ = definition
    metric(name, unit, window="the run's end")(compute)


for _entry in (
        ("status", "", "status", "completed, aborted (the watchdog, a fault) or stopped."),
        ("reason", "", "reason", 'Why the run did not complete ("" if it did).'),
        ("sim_time_s", "s", "sim_time_s", "Simulated time reached."),
        ("wall_time_s", "s", "wall_time_s", "Wall-clock time of the simulation."),
        ("realtime_factor", "", "realtime_factor", "Simulated time over wall time.")):
    _status_metric(*_entry)


@metric("desired_force_N", "N", signals=("F_d",), window="the scenario")
def _desired_force(run):
    """The scenario's F_d; None for a controller that controls no force (its log has no
    F_d)."""
    return run.scenario.desired_force if "F_d" in run.log else None


@metric("force_source", "", signals=("f_contact", "F_e"), window="the whole run")
def _force_source(run):
    """"contact" (the true force, from ContactResults) or "sensor" (a hardware run)."""
    return run.force_source


@metric("contact_time_s", "s", signals=("f_contact",), window="first contact")
def _contact_time(run):
    """The first time the normal contact force exceeds CONTACT_THRESHOLD_N; None if the
    pad never touched."""
    w = run.windows
    return None if w.contact is None else float(run.t[w.contact])


@metric("force_settle_time_s", "s", signals=("f_contact", "F_d"), window="settling")
def _settle_time(run):
    """t_s (module docstring); None if it never settles."""
    w = run.windows
    return None if w.settle is None else float(run.t[w.settle])


@metric("steady_state_start_s", "s", signals=("f_contact", "F_d"), window="steady")
def _steady_start(run):
    """The steady window's start (module docstring)."""
    return run.windows.t_steady


@metric("force_error_steady_max_N", "N", signals=("f_contact", "F_d"), window="steady")
def _steady_max(run):
    """max |f − F_d| over the steady window."""
    return _max_abs(run.steady(run.f))


@metric("force_error_steady_rms_N", "N", signals=("f_contact", "F_d"), window="steady")
def _steady_rms(run):
    """RMS of f − F_d over the steady window."""
    return _rms(run.steady(run.f))


@metric("force_error_moving_rms_N", "N", signals=("f_contact", "F_d", "Xdot_d"),
        window="sliding in contact")
def _moving_rms(run):
    """RMS of f − F_d while in contact and while the desired pose moves (the sliding
    segment of a cleaning task); None if it never moves in contact."""
    return _rms(_sliding_error(run))


def _sliding_error(run) -> "np.ndarray | None":
    """f − F_d while in contact and while the desired pose moves; None if it never
    moves in contact (or has no F_d)."""
    if run.F_d is None:
        return None
    in_motion = (np.abs(run.f) > CONTACT_THRESHOLD_N) & run.moving
    return (run.f - run.F_d)[in_motion] if in_motion.any() else None


@metric("force_error_moving_max_N", "N", signals=("f_contact", "F_d", "Xdot_d"),
        window="sliding in contact")
def _moving_max(run):
    """max |f − F_d| while in contact and while the desired pose moves (the window of
    force_error_moving_rms_N): the peak of a slide, e.g. where it crosses a seam
    between two materials (docs/surfaces.md); None if it never moves in contact."""
    return _max_abs(_sliding_error(run))


@metric("force_error_after_contact_max_N", "N", signals=("f_contact", "F_d"),
        window="fixed")
def _fixed_window_max(run):
    """max |f − F_d| over the fixed window (module docstring): from 2 s after first
    contact to the end, the same for every controller; None for a run that ends before."""
    w = run.windows
    if w.hold is None:
        return None
    start = max(w.hold, int(np.searchsorted(
        run.t, run.t[w.contact] + FIXED_WINDOW_AFTER_CONTACT_S)))
    return None if start >= run.t.size else _max_abs((run.f - run.F_d)[start:])


@metric("sensor_force_error_steady_max_N", "N", signals=("F_e", "F_d"), window="steady")
def _sensor_steady_max(run):
    """max |F_e,n − F_d| over the steady window, on the sensor's reading."""
    return _max_abs(run.steady(run.f_sensor))


@metric("sensor_force_error_steady_rms_N", "N", signals=("F_e", "F_d"), window="steady")
def _sensor_steady_rms(run):
    """RMS of F_e,n − F_d over the steady window, on the sensor's reading."""
    return _rms(run.steady(run.f_sensor))


@metric("position_error_max_m", "m", signals=("X_d", "X", "S"))
def _position_error(run):
    """max |p_d − p| (eq. 6) over the position-controlled translational axes (S = 1) of
    the task frame C (the surface's plane, for a surface task)."""
    axes = run.position_axes
    return float(np.max(np.abs(run.pose_errors[0][axes]))) if axes.any() else None


@metric("tracking_error_max_m", "m", signals=("X_r", "X", "S"))
def _tracking_error(run):
    """max |p_r − p| on the same axes: how well the inner loop tracks the HICM's
    reference."""
    axes, e_r = run.position_axes, run.pose_errors[1]
    return float(np.max(np.abs(e_r[axes]))) if axes.any() and e_r is not None else None


@metric("orientation_error_max_rad", "rad", signals=("X_d", "X"))
def _orientation_error(run):
    """max over the run and the three components, in C, of the equivalent angle-axis
    error e_o(R_d, R)."""
    return float(np.max(np.abs(run.pose_errors[2])))


@metric("posture_error_max_rad", "rad", signals=("z", "z_d"))
def _posture_error(run):
    """max |z − z_d| of the additional tasks; None without any."""
    z = run.log["z"]
    return float(np.max(np.abs(z - run.log["z_d"]))) if z.shape[1] else None


@metric("sigma_min_min", "", signals=("sigma_min",))
def _sigma_min(run):
    """The smallest σ_min of the augmented Jacobian over the run (the FKM's, in mixed
    units)."""
    return float(np.min(run.log["sigma_min"]))


@metric("sigma_min_e_min", "", signals=("sigma_min_e",))
def _sigma_min_e(run):
    """The smallest σ_min of J_e over the run."""
    return float(np.min(run.log["sigma_min_e"])) if "sigma_min_e" in run.log else None


@metric("torque_saturated_fraction", "", signals=("tau_command", "tau_applied"))
def _saturated(run):
    """The fraction of samples at which some joint's torque was saturated (applied ≠
    commanded)."""
    log = run.log
    saturated = np.any(np.abs(log["tau_command"] - log["tau_applied"]) > 1e-9, axis=1)
    return float(np.mean(saturated))


@metric("force_settle_after_contact_s", "s", signals=("f_contact", "F_d"),
        window="settling")
def _settle_after_contact(run):
    """t_s − t_c."""
    w = run.windows
    return None if w.settle is None else float(run.t[w.settle]) - float(run.t[w.contact])


@metric("force_error_static_max_N", "N", signals=("f_contact", "F_d", "Xdot_d"),
        window="static")
def _static_max(run):
    """max |f − F_d| over the static window (module docstring); None if it never
    settled or that window is empty."""
    window = _static_window(run)
    return None if window is None else float(np.max(np.abs((run.f - run.F_d)[window])))


def _static_window(run) -> "slice | None":
    """The static window's samples (module docstring), or None if the force never
    settled in the first hold or the window is empty."""
    hold = run.first_hold
    if hold is None:
        return None
    start, end, settle = hold
    if settle is None:
        return None
    start = int(np.searchsorted(run.t, run.t[settle] + 1.0))
    return slice(start, end) if start < end else None


def _first_hold(run) -> "tuple[int, int, int | None] | None":
    """(start, end, settle) sample indices of the first hold (module docstring, the
    static window): the desired pose at rest (neither moving nor turning) from the
    hold phase on, until it next moves; ``settle`` the first sample in it after which
    |f − F_d| ≤ 5 % |F_d| to its end (None if none). None without a hold phase or any
    sample at rest in it."""
    w = run.windows
    if w.hold is None:
        return None
    still = ~run.moving
    if run.log is not None and "Xdot_d" in run.log:    # nor turning
        still &= np.linalg.norm(run.log["Xdot_d"][:, 3:], axis=1) <= 1e-6
    rest = np.flatnonzero(still[w.hold:])
    if not rest.size:
        return None
    start = w.hold + rest[0]
    moves = np.flatnonzero(~still[start:])
    end = start + moves[0] if moves.size else run.t.size
    k = _first_index_staying_within((run.f - run.F_d)[start:end],
                                    SETTLE_BAND * abs(run.F_d[-1]))
    return start, end, None if k is None else start + k


@metric("force_settle_hold_time_s", "s", signals=("f_contact", "F_d", "Xdot_d"),
        window="static")
def _settle_hold(run):
    """The settle time of the first hold (module docstring, the static window): the
    first time in it after which |f − F_d| ≤ 5 % |F_d| until the pose next moves; the
    same as force_settle_time_s for a run that settles before it moves and stays in the
    band (a raster's pad passing the band for a moment at a lane's end moves
    force_settle_time_s to after it, not this); None if it does not settle there."""
    hold = run.first_hold
    return None if hold is None or hold[2] is None else float(run.t[hold[2]])


@metric("contact_losses", "", signals=("f_contact", "F_d"), window="hold phase")
def _contact_losses(run):
    """How many times contact was lost (|f| back to CONTACT_THRESHOLD_N or below) after
    first contact, while F_d held its final value: the run verdict's chatter; None
    without contact or a force task."""
    w = run.windows
    if w.hold is None:
        return None
    touching = np.abs(run.f[w.hold:]) > CONTACT_THRESHOLD_N
    return int(np.count_nonzero(touching[:-1] & ~touching[1:]))


@metric("contact_stiffness_estimate_N_per_m", "N/m", signals=("contact_stiffness",),
        window="steady, the HICM's estimate")
def _contact_stiffness(run):
    """The median over the steady window of the HICM's estimate k̂ of the surface's
    stiffness along the force direction (its contact damping schedule, hicm.py: force
    against penetration since touchdown); None where there is none (another kind of
    controller, no contact, no steady window). Not one of force_metrics' (FORCE_WINDOWS):
    it reads the log, not the force alone."""
    if "contact_stiffness" not in run.log:
        return None
    n_C = np.abs(np.asarray(run.scenario.task.force_direction, dtype=float))
    w = run.windows
    if w.steady is None:
        return None
    k = run.log["contact_stiffness"][w.steady:, int(np.argmax(n_C))]
    if not np.any(k > 0):
        return None
    return float(np.median(k[k > 0]))


#: The band of F_d within which the pad counts as cleaning (coverage_fraction).
COVERAGE_FORCE_BAND = 0.10
#: m, the grid on which coverage_fraction samples the raster's rectangle.
COVERAGE_GRID_M = 0.002
#: s, the log's samples coverage_fraction reads are at least this far apart.
COVERAGE_SAMPLE_S = 0.005


def _cleaning(run) -> "np.ndarray | None":
    """Samples at which the pad presses at a force within COVERAGE_FORCE_BAND of F_d
    (what cleans: the coverage's band), or None without a force task."""
    if run.F_d is None:
        return None
    return ((np.abs(run.F_d) > 0)
            & (np.abs(run.f - run.F_d) <= COVERAGE_FORCE_BAND * np.abs(run.F_d)))


def _normal_errors(run, mask) -> "float | None":
    """The largest angle, degrees, between the pad's face normal (−z_E) and the
    surface's outward normal at its point closest to the pad's centre, over ``mask``
    (None without the geometry or any sample)."""
    if run.normals is None or mask is None or not np.any(mask):
        return None
    pad_normal = -run.log["X"][mask, 9:12]
    cos = np.clip(np.einsum("ij,ij->i", pad_normal, run.normals[mask]), -1.0, 1.0)
    return float(np.degrees(np.max(np.arccos(cos))))


@metric("normal_error_moving_max_deg", "deg", signals=("X", "f_contact", "F_d",
                                                       "Xdot_d"),
        window="sliding, pressing within ±10 % of F_d")
def _normal_error_moving(run):
    """The largest angle between the pad's face normal (−z_E) and the surface's outward
    normal at its point closest to the pad's centre (the surface's geometry), while
    the desired pose moves and the pad presses within ±10 % of F_d (the raster's
    cleaning, coverage_fraction's band); None without the geometry (a mesh) or such a
    sample."""
    cleaning = _cleaning(run)
    return _normal_errors(run, None if cleaning is None else cleaning & run.moving)


@metric("normal_error_static_max_deg", "deg", signals=("X", "f_contact", "F_d",
                                                       "Xdot_d"),
        window="static")
def _normal_error_static(run):
    """The same angle's largest value over the static window (the hold before a slide
    or a raster); None without the geometry or that window."""
    window = _static_window(run)
    if window is None:
        return None
    mask = np.zeros(run.t.size, dtype=bool)
    mask[window] = True
    return _normal_errors(run, mask)


def coverage_map(run, grid: float = COVERAGE_GRID_M) -> "dict | None":
    """The coverage path's area (task.raster's rectangle, task.spiral's disc) in
    surface coordinates, sampled every ``grid`` m over its bounding box: u, v (the
    grid's axes), the area element, ``inside`` (whether a grid point lies in the area
    asked for), and ``covered``: whether the
    pad ever pressed that point of the surface at a force within COVERAGE_FORCE_BAND of
    F_d. A point is pressed when it lies within the pad's face (its sides from the
    pad's model) and on the pad's side of the face's plane (z_E points into the
    surface: (P − p_E) · z_E ≤ 0), i.e. inside the contact patch, where the pressed pad
    overlaps the undeformed surface. None without a coverage path, the geometry or a
    force task."""
    task = run.scenario.task if run.scenario is not None else None
    coverage = task.coverage() if task is not None else None
    if coverage is None or run.surface is None or run.F_d is None:
        return None
    from tjhic_drake.arms.scene import pad_box_size

    (hu, hv), (u0, v0) = coverage.half_extent(), coverage.center
    u = u0 + np.linspace(-hu, hu, max(2, round(2 * hu / grid) + 1))
    v = v0 + np.linspace(-hv, hv, max(2, round(2 * hv / grid) + 1))
    U, V = np.meshgrid(u, v, indexing="ij")
    inside = coverage.contains(U, V)
    P, _, dA = run.surface.points(U, V)
    half = pad_box_size()[:2] / 2
    band = _cleaning(run)
    covered = np.zeros(P.shape[0], dtype=bool)
    last = -np.inf
    for k in np.flatnonzero(band):
        if run.t[k] - last < COVERAGE_SAMPLE_S:
            continue
        last = run.t[k]
        x = run.log["X"][k]
        R_WE = x[3:12].reshape(3, 3, order="F")
        d = (P - x[:3]) @ R_WE                       # the points in E
        covered |= ((np.abs(d[:, 0]) <= half[0]) & (np.abs(d[:, 1]) <= half[1])
                    & (d[:, 2] <= 0.0))
    return dict(u=u, v=v, dA=dA.reshape(U.shape), inside=inside,
                covered=covered.reshape(U.shape) & inside)


@metric("coverage_fraction", "", signals=("X", "f_contact", "F_d"),
        window="the whole run")
def _coverage(run):
    """The area of the coverage path's area asked for (task.raster's rectangle,
    task.spiral's disc) that the pad pressed at a force within ±10 % of F_d, over that
    area, both on the surface (coverage_map); None without a coverage path."""
    cover = coverage_map(run)
    if cover is None:
        return None
    return float(np.sum(cover["dA"] * cover["covered"])
                 / np.sum(cover["dA"] * cover["inside"]))


@metric("end_effector_z_min_m", "m", signals=("X",))
def _depth(run):
    """The lowest coordinate of E along the surface normal n (from W's origin, n · p):
    on a level table its lowest height in W, on a tilted one its depth along the tilted
    normal (the robustness campaign's edge case: does the pad stay near the surface
    once it slides off)."""
    return float(np.min(run.log["X"][:, :3] @ run.normal))


@metric("lateral_travel_max_m", "m", signals=("X",))
def _lateral_travel(run):
    """The farthest E went from its start in the surface's plane (the displacement's
    part normal to n removed)."""
    d = run.log["X"][:, :3] - run.log["X"][0, :3]
    d = d - np.outer(d @ run.normal, run.normal)
    return float(np.max(np.linalg.norm(d, axis=1)))


@metric("torque_peak_Nm", "N·m", signals=("tau_applied",))
def _torque_peak(run):
    """The largest |τ| any joint was given (applied, after saturation). On a task that
    presses gently this is mostly the arm's gravity load, the same for every point; to
    rank points by how near they came to the actuators' limits, use the verdict's
    torque_peak_fraction (the peak over the limit, joint by joint)."""
    return float(np.max(np.abs(run.log["tau_applied"])))


#: The windows of the metrics that need no log sample (the rest are None for a run
#: that stopped before its first).
_NO_SAMPLES = ("the run's end", "the scenario")


def force_metrics(t: np.ndarray, f: np.ndarray, f_sensor: np.ndarray,
                  F_d: "np.ndarray | None", moving: "np.ndarray | None") -> dict:
    """The force metrics (those of FORCE_WINDOWS) from the normal force ``f`` (and the
    sensor's ``f_sensor``) against the desired ``F_d`` (None: a controller without a
    force task), samples at ``t``; ``moving``: where the desired pose moves (None: it
    never does). Keys with no value are absent."""
    run = RunRecord(t, f, f_sensor, F_d, moving)
    values = {m.name: m.compute(run) for m in METRICS.values() if m.window in FORCE_WINDOWS}
    return {name: value for name, value in values.items() if value is not None}


def compute_metrics(log: dict, scenario, status, R_WC, surface=None) -> dict:
    """The metrics of a run (:data:`METRICS`) as a JSON-ready dict; R_WC is the task
    frame's orientation (a RotationMatrix): forces are along its normal, position errors
    on its axes; with the moving task frame (task.frame surface_normal) forces are
    along the normal of ``surface`` (a SurfaceGeometry) under the pad instead."""
    run = RunRecord.from_run(log, scenario, status, R_WC, surface)
    empty = log["t"].size == 0
    return {m.name: None if empty and m.window not in _NO_SAMPLES else m.compute(run)
            for m in METRICS.values()}


def metrics_json(metrics: dict) -> str:
    """metrics.json's text: strict JSON (no NaN or Infinity tokens). A value that is not
    a finite number (a run that diverged) is written as null, and ``undefined`` says
    which and why."""
    undefined = {}

    def clean(key, value):
        if isinstance(value, float) and not np.isfinite(value):
            undefined[key] = f"was {value} (not a finite number: the run diverged)"
            return None
        if isinstance(value, dict):
            return {k: clean(f"{key}.{k}", v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [clean(f"{key}[{i}]", v) for i, v in enumerate(value)]
        return value

    cleaned = {key: clean(key, value) for key, value in metrics.items()}
    if undefined:
        cleaned["undefined"] = undefined
    return json.dumps(cleaned, indent=2, allow_nan=False) + "\n"
