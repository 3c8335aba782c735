"""The task (constraint) frame: on a tilted table, S, F_d and the impedance act along the
surface's normal and in its plane, with no change to the scenario but the tilt."""

import io

import numpy as np
import pytest
from pydrake.math import RotationMatrix
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import execute_run, task_frame
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.run.signal_log import load_log
from tjhic_drake.models import find_body
from tjhic_drake.station import make_station
from tjhic_drake.task_space import pose_parts

NAME = "simulation_surface_cleaning"   # contact near 9.3-10.6 s, depending on the tilt
FAST = "{simulation_duration: 12.5, visualization: {enabled: false}, surface: {tilt_deg: %s}}"


@pytest.fixture(scope="module", params=[30.0, -20.0])
def tilted_run(request, tmp_path_factory):
    tilt = request.param
    scenario = load_scenario(DIAGRAMS_DIR / f"{NAME}.scenario.yaml", NAME, FAST % tilt)
    out = tmp_path_factory.mktemp(f"tilt{tilt}")
    metrics = execute_run(scenario, out, progress=False, stream=io.StringIO())
    log, _ = load_log(out / "log.npz")
    return tilt, scenario, metrics, log


def table_frame(station, table_body: str) -> np.ndarray:
    """R_WT of the table body in the built station's plant (its default Context)."""
    plant = station.GetSubsystemByName("plant")
    body = find_body(plant, table_body, "station.table_body")
    return plant.EvalBodyPoseInWorld(plant.CreateDefaultContext(), body).rotation().matrix()


def test_the_task_frame_is_the_tilted_surface_s():
    """The controller's task frame (from its model of the arm and the tilt) is the
    station's table frame as built: W's x rotated by tilt_deg."""
    scenario = load_scenario(DIAGRAMS_DIR / f"{NAME}.scenario.yaml", NAME, FAST % 25.0)
    arm = scenario.arm_model()
    R_WC = task_frame(scenario, arm).matrix()
    np.testing.assert_allclose(
        R_WC, table_frame(make_station(scenario.station_scenario()), scenario.station.table_body), atol=1e-12)
    np.testing.assert_allclose(R_WC, RotationMatrix.MakeXRotation(np.radians(25.0)).matrix(),
                               atol=1e-12)


def test_on_a_tilted_table_the_pad_faces_it_and_presses_along_its_normal(tilted_run):
    """After turning to face the surface (over align_time, 4 s) the pad's face normal is
    −n; the true contact force along n settles at F_d, and the sensor reads it along n
    too; the paper's bounds of the horizontal run hold (Figs. 3-4: position error in the
    surface's plane within ±2e-4 m, q2 within ±1e-3 rad); and the reference's approach
    runs along −n."""
    tilt, scenario, metrics, log = tilted_run
    n = RotationMatrix.MakeXRotation(np.radians(tilt)).matrix()[:, 2]
    assert metrics["status"] == "completed", metrics["reason"]
    assert metrics["contact_time_s"] is not None and metrics["contact_time_s"] < 11.0
    _, R = pose_parts(log["X"][-1])
    assert R[:, 2] @ n == pytest.approx(-1.0, abs=1e-6)
    last = log["t"] > 12.0
    np.testing.assert_allclose(log["f_contact"][last] @ n, scenario.desired_force,
                               atol=0.05)
    np.testing.assert_allclose(log["F_e"][last, :3] @ n, scenario.desired_force, atol=0.05)
    assert metrics["position_error_max_m"] < 2e-4
    assert metrics["posture_error_max_rad"] < 1e-3
    assert metrics["force_settle_time_s"] is not None
    moved = log["X_r"][log["t"] < metrics["contact_time_s"], :3]
    travel = moved[-1] - moved[0]
    assert travel @ n < -0.3
    np.testing.assert_allclose(travel - (travel @ n) * n, 0.0, atol=2e-4)
