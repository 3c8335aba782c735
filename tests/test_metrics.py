"""metrics.py on a log built here, whose answers are known in closed form: a force that
touches down at 2 s and decays exponentially onto F_d, a pad that then slides along y."""

import numpy as np
import pytest
from pydrake.math import RotationMatrix

from tjhic_drake.run.metrics import compute_metrics
from tjhic_drake.run.scenario import Scenario
from tjhic_drake.run.simulate import RunStatus

T_CONTACT, TAU, F_D = 2.0, 0.1, -20.0      # s, s, N
T_SLIDE = 6.0                              # s: the desired pose moves from here on


def synthetic_log():
    t = np.arange(0.0, 10.0, 0.001)
    n = t.size
    f = np.where(t < T_CONTACT, 0.0, F_D * (1 - np.exp(-(t - T_CONTACT) / TAU)))
    f = f + np.where(t >= T_SLIDE, 0.3 * np.sin(7 * t), 0.0)   # ripple while sliding
    y = np.where(t < T_SLIDE, 0.0, 0.1 * (t - T_SLIDE) / 4.0)
    X = np.zeros((n, 12))
    X[:, 1], X[:, 2] = y, np.where(t < T_CONTACT, 0.3 - 0.1 * t, 0.1)
    X[:, 3], X[:, 7], X[:, 11] = 1.0, 1.0, 1.0                # R = I
    Xdot_d = np.zeros((n, 6))
    Xdot_d[t >= T_SLIDE, 1] = 0.025
    f_contact = np.zeros((n, 3))
    f_contact[:, 2] = f
    F_d = np.zeros((n, 6))
    F_d[:, 2] = F_D
    return {"t": t, "f_contact": f_contact, "F_e": np.hstack((f_contact, np.zeros((n, 3)))),
            "F_d": F_d, "X": X, "X_d": X.copy(), "Xdot_d": Xdot_d,
            "S": np.tile([1, 1, 0, 1, 1, 1], (n, 1)), "z": np.zeros((n, 1)),
            "z_d": np.zeros((n, 1)), "sigma_min": np.full((n, 1), 0.2),
            "tau_command": np.zeros((n, 7)),
            "tau_applied": np.outer(np.sin(t), [0.0, -3.5, 1.0, 0, 0, 0, 0])}


def test_the_held_force_and_the_end_effector_s_extent():
    """Settling into ±5 % of F_d takes τ ln 20 after contact; the static error, from 1 s
    after settling to the slide, is the exponential's value 1 s after settling,
    0.05 |F_d| e^(−1/τ); the lowest height and the lateral travel are the path's."""
    log = synthetic_log()
    metrics = compute_metrics(log, Scenario(), RunStatus("completed", "", 10.0, 5.0),
                              RotationMatrix())
    t_settle = T_CONTACT + TAU * np.log(20.0)
    assert metrics["force_settle_after_contact_s"] == pytest.approx(TAU * np.log(20.0),
                                                                    abs=2e-3)
    assert metrics["force_error_static_max_N"] == pytest.approx(
        abs(F_D) * np.exp(-(t_settle + 1.0 - T_CONTACT) / TAU), rel=0.02)
    assert metrics["end_effector_z_min_m"] == pytest.approx(0.1)
    assert metrics["lateral_travel_max_m"] == pytest.approx(0.1 * (10.0 - 0.001 - T_SLIDE) / 4,
                                                            rel=1e-6)
    assert metrics["force_error_moving_rms_N"] == pytest.approx(0.3 / np.sqrt(2), rel=0.02)
    # the slide's peak: the ripple's amplitude (a sine's RMS is it over √2)
    assert metrics["force_error_moving_max_N"] == pytest.approx(0.3, rel=0.01)
    assert metrics["torque_peak_Nm"] == pytest.approx(3.5)
    # the fixed window, 2 s after contact to the end: the exponential's value there, or
    # the sliding ripple's 0.3 N peak, whichever is larger
    assert metrics["force_error_after_contact_max_N"] == pytest.approx(
        max(abs(F_D) * np.exp(-2.0 / TAU), 0.3), rel=0.01)


def test_depth_and_travel_are_taken_along_a_tilted_surface_s_normal():
    """On a surface tilted by θ about x, a pad that slides in the surface's plane at a
    constant distance d from it (along n = R_x(θ) e_z) has n · p = d at every sample and
    travels the slide's length in that plane: the closed form, where W's z and x-y
    would see the path climb."""
    theta, d, length = np.radians(20.0), 0.05, 0.1
    R_WC = RotationMatrix.MakeXRotation(theta)
    n, along = R_WC.matrix()[:, 2], R_WC.matrix()[:, 1]
    log = synthetic_log()
    t = log["t"]
    s = np.clip((t - T_SLIDE) / 4.0, 0.0, 1.0) * length
    log["X"][:, :3] = d * n + np.outer(s, along)
    log["X_d"] = log["X"].copy()
    metrics = compute_metrics(log, Scenario(), RunStatus("completed", "", 10.0, 5.0), R_WC)
    assert metrics["end_effector_z_min_m"] == pytest.approx(d, abs=1e-12)
    assert metrics["lateral_travel_max_m"] == pytest.approx(s.max(), abs=1e-12)
    # W's z would have reported the start's height, d cos θ, not the depth
    assert abs(np.min(log["X"][:, 2]) - d) > 1e-3


def test_every_metric_is_registered_once_with_its_definition_and_unit():
    """compute_metrics' keys are the registry's, in its order; each metric has a
    definition (its docstring); a metric added to the registry appears in the output
    with the value its function computes from the log."""
    from tjhic_drake.run import metrics as m
    log = synthetic_log()
    status = RunStatus("completed", "", 10.0, 5.0)
    assert list(compute_metrics(log, Scenario(), status, RotationMatrix())) == list(m.METRICS)
    assert all(entry.definition for entry in m.METRICS.values())

    @m.metric("test_peak_sensor_force_N", "N", signals=("F_e",))
    def _peak(run):
        """The largest |F_e,z|."""
        return float(np.max(np.abs(run.log["F_e"][:, 2])))
    try:
        out = compute_metrics(log, Scenario(), status, RotationMatrix())
        assert out["test_peak_sensor_force_N"] == pytest.approx(
            np.max(np.abs(log["f_contact"][:, 2])), rel=1e-12)
        with pytest.raises(AssertionError, match="registered twice"):
            m.metric("test_peak_sensor_force_N", "N")(_peak)
    finally:
        del m.METRICS["test_peak_sensor_force_N"]
