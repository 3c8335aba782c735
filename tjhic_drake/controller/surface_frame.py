"""The moving task frame (``task.frame: surface_normal``): the constraint frame C of the
HICM and the CTGM, its z along the surface's outward normal under the pad, updated each
tick (not in the paper, whose C is fixed: the issue of real surfaces).

Frames: W world, E the pad's face centre (the tool centre point), C₀ the nominal task
frame (the surface's own, TaskConfig.frame "surface"), C the moving one.
"""

import math

import numpy as np

from tjhic_drake.leaf_system import PythonLeafSystem
from tjhic_drake.task_space import POSE_DIM, TASK_DIM, smallest_rotation

#: What TaskConfig.normal_from may name.
NORMAL_SOURCES = ("model", "force")
#: s, the time constant of the low-pass filter on the centre of pressure.
PRESSURE_CENTRE_FILTER_S = 0.01
#: s, the time constant of the low-pass filter on the pad's tracking error, p − p_d,
#: under which the model's normal is taken (SurfaceNormalFrame, ``model``): measured
#: on REDIESTRO's sphere raster and the Panda's cylinder, 0 rang the Panda, 0.01 held
#: both, and the sphere's RMS rose with it beyond (0.250, 0.273, 0.312, 0.355 N at
#: 0.01, 0.02, 0.04, 0.1 s; 0.243 N at 0).
TRACKING_FILTER_S = 0.01


def aligned_frame(R_WC0: np.ndarray, n_W: np.ndarray) -> np.ndarray:
    """R_WC: C₀ turned by the smallest rotation that takes its z axis onto n_W
    (task_space.smallest_rotation)."""
    return smallest_rotation(R_WC0[:, 2], n_W) @ R_WC0


class SurfaceNormalFrame(PythonLeafSystem):
    """The moving task frame: two frames turned from the nominal C₀ by the smallest
    rotation R(n₀ → n) that takes its normal n₀ = R_WC₀ ẑ onto a normal n, so their x
    and y stay as near C₀'s as they can:

    * R_WC = R(n₀ → n_c) R_WC₀, the task frame C of the HICM, which puts S, F_d and the
      impedance on its axes: n_c the normal at the contact;
    * R_WF = R(n₀ → n̂) R_WC₀, with which the CTGM turns the pad's desired orientation
      (R_d = R(n₀ → n̂) R_d,plan), so the pad faces n̂, the surface's outward normal
      under the pad's centre.

    They come from one of (TaskConfig.normal_from):

    * ``model``: the known geometry: n̂ = n_c, the normal at the surface's point closest
      to p_d + ē (SurfaceGeometry.normal_at), each tick: p_d the pad's desired centre
      (the CTGM's X_d) and ē its tracking error p_WE − p_d through a first-order
      low-pass of 10 ms (TRACKING_FILTER_S). A complementary filter: where the pad is
      (it trails X_d by 5-6 mm at 50 mm/s, the friction against the HICM's position
      stiffness; under p_d alone the pad faced a normal 1° off the one under it on
      R 0.3 m, 2° on R 0.15 m, and REDIESTRO's force error grew 0.15 → 0.41 N RMS), but
      without the measured position's fastest part. At p_WE itself the normal under a
      pad displaced by e turns by e / R: the position feeds back into the orientation
      the wrist is asked to hold, with the gain K_o / R (orientation stiffness over the
      radius), and the Panda's wrist rang so on the 0.15 m cylinder's crown from the
      landing on, joint 5's torque swinging between ±12 N·m (its limit) from one 10 ms
      log sample to the next (lateral force ±7 N; docs/surfaces.md);
    * ``force``: the measured wrench, for a surface whose normals are not known.

      The contact's normal n_c. A flat face pressed on a convex surface touches it
      where their normals agree, so the contact force, friction taken out, is along
      the face's own normal: n_c = −ẑ_E, which the kinematics give (in Drake's
      hydroelastic model too, whose rigid pad carries the traction along its face's
      normal). That is what the friction-corrected force direction would measure, but
      read without the force: sticking friction, whose direction no measured
      velocity tells, cannot tilt it. The force axis then presses along the contact's
      own normal; a frame tilted from it by θ would put sin θ of the friction's stiff
      stick into the force loop (a REDIESTRO raster that did so, with 1.5° of tilt,
      rang at 8 Hz at every lane's end, to 89 N).

      The normal under the centre, n̂. The force's direction says nothing of it;
      where the pad presses does: the centre of pressure, from the measured moment
      about E,

          r_E = (−M_y / F_n, M_x / F_n, 0),   F_n = F · ẑ_E,

      M and F the wrench on the surface (F_e), in E, F_n the pressing force. It is
      exact whatever the friction: friction acts in the face's plane, at points of that
      plane, so its moment about E is along ẑ_E alone and M_x, M_y are the normal
      pressure's. The estimate turns away from the centre of pressure,

          n̂ ← normalize(n̂ − g T r_W),   r_W = R_WE r̄_E,

      r̄ the centre of pressure through a first-order low-pass
      (PRESSURE_CENTRE_FILTER_S), g = TaskConfig.normal_gain (1/(m·s)), while the pad
      presses with at least half of |F_d|; held otherwise. With the pad facing n̂, the
      pressure centres on the face once n̂ is the normal under its centre: on a sphere
      of radius R a tilt θ moves the centre by R θ, so the estimate converges with the
      time constant 1 / (g R), and lags a normal turning at ω by ω / (g R).

    State: n̂ (3), r̄ (3) (for ``model``: ē instead of r̄); the outputs R_WC and R_WF
    (9 each, column by column).

    Ports::

        X (12: the FKM's pose of E), F_e (6: the measured wrench, on the surface, about
        E, in W), X_d (12: the CTGM's desired pose of E, for the model)
            ──▶ SurfaceNormalFrame ──▶ R_WC (9: the HICM's), R_WF (9: the CTGM's)

    (X and F_e are read for ``force``, X and X_d for ``model``: a port the source does
    not read may be left unconnected.)
    """

    def __init__(self, R_WC0: np.ndarray, source: str, geometry=None,
                 gain: float = 20.0, press_force: float = 1.0,
                 control_period: float = 0.001):
        """
        Args:
            R_WC0: the nominal task frame (3 x 3).
            source: "model" or "force".
            geometry: a SurfaceGeometry (needed for "model").
            gain: g, 1/(m·s), for "force".
            press_force: N, the pressing force from which "force" updates (|F_d| / 2).
            control_period: T, s.
        """
        super().__init__()
        assert source in NORMAL_SOURCES and (source == "force" or geometry is not None)
        self._R_WC0 = np.array(R_WC0, dtype=float)
        self._source, self._geometry = source, geometry
        self._step = gain * control_period
        self._press = press_force
        self._filter = min(1.0, control_period / PRESSURE_CENTRE_FILTER_S)
        self._tracking_filter = min(1.0, control_period / TRACKING_FILTER_S)
        self._X = self.DeclareVectorInputPort("X", POSE_DIM)
        self._F_e = self.DeclareVectorInputPort("F_e", TASK_DIM)
        self._X_d = self.DeclareVectorInputPort("X_d", POSE_DIM)
        self._state = self.DeclareDiscreteState(np.concatenate((self._R_WC0[:, 2],
                                                                np.zeros(3))))
        self._frame = self.DeclareDiscreteState(self._R_WC0.reshape(9, order="F"))
        self._facing = self.DeclareDiscreteState(self._R_WC0.reshape(9, order="F"))
        self.DeclareStateOutputPort("R_WC", self._frame)
        self.DeclareStateOutputPort("R_WF", self._facing)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclarePeriodicDiscreteUpdateEvent(control_period, 0.0, self._update)

    def normal(self, context) -> np.ndarray:
        """n̂ in W."""
        return context.get_discrete_state(self._state).value()[:3].copy()

    def _initialize(self, context, discrete_state) -> None:
        X = self._X.Eval(context)
        if self._source == "model":        # ē starts at the error itself: n̂ at p_WE
            n = self._geometry.normal_at(X[:3])
            self._write(discrete_state, n, n, X[:3] - self._X_d.Eval(context)[:3])
        else:
            self._write(discrete_state, self._R_WC0[:, 2], -X[9:12], np.zeros(3))

    def _update(self, context, discrete_state) -> None:
        X = self._X.Eval(context)
        if self._source == "model":
            p_d = self._X_d.Eval(context)[:3]
            e = context.get_discrete_state(self._state).value()[3:]
            e = e + self._tracking_filter * (X[:3] - p_d - e)
            n = self._geometry.normal_at(p_d + e)
            self._write(discrete_state, n, n, e)
            return
        state = context.get_discrete_state(self._state).value()
        n, r = state[:3], state[3:]
        F_e = self._F_e.Eval(context)
        R_WE = X[3:12].reshape(3, 3, order="F")
        F_E, M_E = R_WE.T @ F_e[:3], R_WE.T @ F_e[3:]
        if F_E[2] >= self._press:                      # pressing: n̂ turns
            r = r + self._filter * (np.array((-M_E[1] / F_E[2], M_E[0] / F_E[2], 0.0))
                                    - r)
            n = n - self._step * (R_WE @ r)
            n = n / math.sqrt(float(n @ n))
        self._write(discrete_state, n, -R_WE[:, 2], r)

    def _write(self, discrete_state, n: np.ndarray, n_c: np.ndarray,
               r: np.ndarray) -> None:
        """Holds n̂, r̄ (the model's: ē) and the frames of n̂ (R_WF) and n_c (R_WC;
        the same one when n_c is n̂, the model's)."""
        discrete_state.set_value(self._state, np.concatenate((n, r)))
        facing = aligned_frame(self._R_WC0, n).reshape(9, order="F")
        discrete_state.set_value(self._facing, facing)
        discrete_state.set_value(self._frame, facing if n_c is n else aligned_frame(
            self._R_WC0, n_c).reshape(9, order="F"))
