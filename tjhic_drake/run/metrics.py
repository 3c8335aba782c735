"""metrics.json: what a run achieved, computed from its log.

Definitions (all errors in the paper's convention):

* ``contact_time_s`` — first time the true contact force (ContactResults) exceeds
  CONTACT_THRESHOLD_N; None if the pad never touched.
* hold phase — from max(first contact, the time F_d reaches its final value) to the end.
* ``force_settle_time_s`` — the first time in the hold phase after which
  |f − F_d| ≤ 5 % |F_d| for the rest of it, f the true normal contact force (signed as
  F_e) along the force direction n = R_WC n_C (the surface's normal). None if it never
  settles.
* ``force_error_steady_max_N`` / ``_rms_N`` — |f − F_d| in steady state: from
  ``steady_state_start_s`` = max(t_c + 3 (t_s − t_c), t_s + 1 s) to the end, t_c the
  first contact and t_s the settle time: once the transient has had twice as long again
  as it took to enter the 5 % band, and at least a second. (Right at t_s the error is
  5 % of F_d by definition, 1 N at 20 N, which says nothing about the plateau the
  paper's ±0.05 N refers to.)
* ``force_error_moving_rms_N`` — RMS of f − F_d while in contact and while the desired
  pose moves (the sliding segment of a cleaning task); None if it never moves in contact.
* ``position_error_max_m`` — max |p_d − p| (eq. 6) over the position-controlled
  translational axes (S = 1) of the task frame C (the surface's plane, for a surface
  task) and the whole run; ``tracking_error_max_m`` the same for p_r − p (how well the
  inner loop tracks the HICM's reference).
* ``orientation_error_max_rad`` — max over the run and the three components, in C, of
  the equivalent angle-axis error e_o(R_d, R).
* ``posture_error_max_rad`` — max |z − z_d| of the additional tasks.
* ``force_settle_after_contact_s`` — force_settle_time_s − contact_time_s.
* ``force_error_static_max_N`` — max |f − F_d| from 1 s after settling until the desired
  pose starts to move (or the end): the held force before any sliding (the steady
  window above runs on into a slide). None if it never settled or that window is empty.
* ``torque_peak_Nm`` — the largest |τ| any joint was given (applied, after saturation).
* ``sigma_min_min`` / ``sigma_min_e_min`` — the smallest σ_min of the augmented Jacobian
  and of J_e over the run (the FKM's, in mixed units).
* ``end_effector_z_min_m`` — the lowest height of E in W over the run;
  ``lateral_travel_max_m`` — the farthest E went from its start in W's x-y plane (the
  robustness campaign's edge case: does the pad stay near the table once it slides off).

The force metrics use the true contact force, not the sensor, so a noisy or biased
sensor is judged by what the arm really did to the surface; ``sensor_force_error_*``
give the same on the sensor's reading.
"""

import json

import numpy as np

from tjhic_drake.task_space import orientation_error

CONTACT_THRESHOLD_N = 0.05
SETTLE_BAND = 0.05


def _first_index_staying_within(error: np.ndarray, band: float):
    """Index after which |error| ≤ band for good, or None."""
    outside = np.flatnonzero(np.abs(error) > band)
    if outside.size == 0:
        return 0
    last = outside[-1] + 1
    return last if last < error.size else None


def pose_errors(log: dict, R_WC=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(p_d − p, p_r − p, e_o(R_d, R)), each (N, 3) (p_r − p None when the log has no
    X_r), from a log, expressed in the task frame C (R_WC, a RotationMatrix; default W), whose axes S refers to."""
    e_p = log["X_d"][:, :3] - log["X"][:, :3]
    e_r = log["X_r"][:, :3] - log["X"][:, :3] if "X_r" in log else None
    e_o = np.array([orientation_error(x_d, x)
                    for x_d, x in zip(log["X_d"], log["X"])]).reshape(-1, 3)
    if R_WC is not None:
        R = R_WC.matrix()            # rows e_W → e_C = R_CW e_W, i.e. e_W @ R_WC
        e_p, e_o = e_p @ R, e_o @ R
        e_r = e_r @ R if e_r is not None else None
    return e_p, e_r, e_o


def surface_normal(scenario, R_WC) -> np.ndarray:
    """n in W: the task frame's force direction, R_WC n_C."""
    return R_WC.matrix() @ np.asarray(scenario.task.force_direction, dtype=float)


def force_metrics(t: np.ndarray, f: np.ndarray, f_sensor: np.ndarray,
                  F_d: "np.ndarray | None", moving: "np.ndarray | None") -> dict:
    """The force metrics of the module docstring from the normal force ``f`` (and the
    sensor's ``f_sensor``) against the desired ``F_d`` (None: a controller without a
    force task), samples at ``t``; ``moving``: where the desired pose moves (None:
    it never does). Keys with no value are absent."""
    out = {}
    touching = np.abs(f) > CONTACT_THRESHOLD_N
    if touching.any():
        out["contact_time_s"] = float(t[int(np.argmax(touching))])
    if F_d is None or not touching.any():
        return out
    moving = np.zeros(t.size, dtype=bool) if moving is None else moving
    i_contact = int(np.argmax(touching))
    final = F_d[-1]
    reached = np.flatnonzero(np.abs(F_d - final) > 1e-9)
    i_hold = max(i_contact, int(reached[-1]) + 1 if reached.size else 0)
    if i_hold < t.size:
        error = f[i_hold:] - F_d[i_hold:]
        k = _first_index_staying_within(error, SETTLE_BAND * abs(final))
        if k is not None:
            t_settle = float(t[i_hold + k])
            out["force_settle_time_s"] = t_settle
            t_contact = float(t[i_contact])
            t_steady = min(max(t_contact + 3 * (t_settle - t_contact), t_settle + 1.0),
                           float(t[-1]))
            out["steady_state_start_s"] = t_steady
            s = min(int(np.searchsorted(t, t_steady)), t.size - 1)
            steady = (f - F_d)[s:]
            sensor = (f_sensor - F_d)[s:]
            out["force_error_steady_max_N"] = float(np.max(np.abs(steady)))
            out["force_error_steady_rms_N"] = float(np.sqrt(np.mean(steady**2)))
            out["sensor_force_error_steady_max_N"] = float(np.max(np.abs(sensor)))
            out["sensor_force_error_steady_rms_N"] = float(np.sqrt(np.mean(sensor**2)))
            out["force_settle_after_contact_s"] = t_settle - t_contact
            moves = np.flatnonzero(moving)
            end = t[moves[0]] if moves.size else t[-1] + 1.0
            static = (t >= t_settle + 1.0) & (t < end)
            if static.any():
                out["force_error_static_max_N"] = float(np.max(np.abs((f - F_d)[static])))
    in_motion = touching & moving
    if in_motion.any():
        out["force_error_moving_rms_N"] = float(np.sqrt(np.mean((f - F_d)[in_motion] ** 2)))
    return out


def compute_metrics(log: dict, scenario, status, R_WC) -> dict:
    """The metrics of a run (module docstring) as a JSON-ready dict; R_WC is the task
    frame's orientation (a RotationMatrix): forces are along its normal, position errors
    on its axes."""
    t = log["t"]
    n = surface_normal(scenario, R_WC)
    metrics = {
        "status": status.status,
        "reason": status.reason,
        "sim_time_s": status.sim_time_s,
        "wall_time_s": status.wall_time_s,
        "realtime_factor": status.realtime_factor,
        # None for a controller that controls no force (its log has no F_d)
        "desired_force_N": scenario.desired_force if "F_d" in log else None,
    }
    keys = ("force_source", "contact_time_s", "force_settle_time_s", "steady_state_start_s",
            "force_error_steady_max_N",
            "force_error_steady_rms_N", "force_error_moving_rms_N",
            "sensor_force_error_steady_max_N", "sensor_force_error_steady_rms_N",
            "position_error_max_m", "tracking_error_max_m", "orientation_error_max_rad",
            "posture_error_max_rad", "sigma_min_min", "sigma_min_e_min",
            "torque_saturated_fraction",
            "force_settle_after_contact_s", "force_error_static_max_N",
            "end_effector_z_min_m", "lateral_travel_max_m", "torque_peak_Nm")
    metrics.update({key: None for key in keys})
    if t.size == 0:
        return metrics
    # The true normal force (F_e's sign); a hardware run has no ContactResults and
    # uses the sensor's (run_controller.py: force_source "sensor").
    f = (log["f_contact"] if "f_contact" in log else log["F_e"][:, :3]) @ n
    metrics["force_source"] = "contact" if "f_contact" in log else "sensor"
    f_sensor = log["F_e"][:, :3] @ n
    F_d = log["F_d"][:, :3] @ n if "F_d" in log else None
    moving = np.linalg.norm(log["Xdot_d"][:, :3], axis=1) > 1e-6
    metrics.update(force_metrics(t, f, f_sensor, F_d, moving))
    e_p, e_r, e_o = pose_errors(log, R_WC)
    position_axes = log["S"][:, :3] > 0.5
    if position_axes.any():
        metrics["position_error_max_m"] = float(np.max(np.abs(e_p[position_axes])))
        if e_r is not None:
            metrics["tracking_error_max_m"] = float(np.max(np.abs(e_r[position_axes])))
    metrics["orientation_error_max_rad"] = float(np.max(np.abs(e_o)))
    if log["z"].shape[1]:
        metrics["posture_error_max_rad"] = float(np.max(np.abs(log["z"] - log["z_d"])))
    metrics["sigma_min_min"] = float(np.min(log["sigma_min"]))
    if "sigma_min_e" in log:
        metrics["sigma_min_e_min"] = float(np.min(log["sigma_min_e"]))
    p = log["X"][:, :3]
    metrics["end_effector_z_min_m"] = float(np.min(p[:, 2]))
    metrics["lateral_travel_max_m"] = float(np.max(np.linalg.norm(p[:, :2] - p[0, :2],
                                                                  axis=1)))
    saturated = np.any(np.abs(log["tau_command"] - log["tau_applied"]) > 1e-9, axis=1)
    metrics["torque_saturated_fraction"] = float(np.mean(saturated))
    metrics["torque_peak_Nm"] = float(np.max(np.abs(log["tau_applied"])))
    return metrics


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
