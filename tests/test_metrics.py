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
    assert metrics["torque_peak_Nm"] == pytest.approx(3.5)
