"""The recorded Meshcat page of a run is real: it loads in headless Chromium, the robot
is in the scene, the contact forces are drawn, and the animation spans the run."""

import io
import json

import numpy as np
import pytest

from meshcat_browser import inspect_meshcat_recording, screenshot_at
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import execute_run
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.run.visualization import camera_pose
from tjhic_drake.station import make_station

DURATION = 4.0  # s; the sliding experiment touches the table at about 2 s


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """A short run of the sliding experiment (contact at about 2 s) with Meshcat on."""
    name = "experiment_surface_cleaning"
    scenario = load_scenario(DIAGRAMS_DIR / f"{name}.scenario.yaml", name,
                             f"{{simulation_duration: {DURATION}}}")
    out = tmp_path_factory.mktemp("recording")
    metrics = execute_run(scenario, out, progress=False, stream=io.StringIO())
    assert metrics["status"] == "completed"
    assert metrics["contact_time_s"] < DURATION - 1.0
    return out / "recording.html", scenario


def test_recording_plays_the_run_in_a_browser(recording):
    html, scenario = recording
    robot = "/drake/visualizer/rediestro"
    expected = [robot] + [f"{robot}/link{i}" for i in range(8)] + [
        "/drake/visualizer/eraser_pad/pad", "/drake/visualizer/table/table_top"]
    report = inspect_meshcat_recording(html, expected, timeout_s=60)
    assert report["scene_loaded"], report
    assert report["console_errors"] == [], report["console_errors"]
    missing = [path for path, found in report["found_paths"].items() if not found]
    assert missing == [], missing
    # The camera is framed on the scene (visualization.camera_pose), not Meshcat's
    # default (0, −3, 1) m looking at the origin: the page shows it where it was set, and
    # both the arm's base and the table's centre are within 30° of the view axis.
    camera, target = camera_pose(make_station(scenario.station_scenario()).GetSubsystemByName("plant"))
    np.testing.assert_allclose(report["camera_position"], camera, atol=1e-3)
    np.testing.assert_allclose(report["camera_target"], target, atol=1e-3)
    axis = (target - camera) / np.linalg.norm(target - camera)
    for point in ([0.0, 0.0, 0.0], [0.45, 0.0, 0.07]):
        ray = (np.asarray(point) - camera) / np.linalg.norm(np.asarray(point) - camera)
        assert np.degrees(np.arccos(ray @ axis)) < 30.0, point
    # The animation is the last thing the page sets, but for the camera's target.
    assert [c for c in report["commands"] if c != "set_target"][-1] == "set_animation"
    # One clip per moving object; the animation covers the whole run, to one frame.
    frame = scenario.visualization.publish_period
    assert report["animation_duration_s"] == pytest.approx(DURATION, abs=1.5 * frame)
    animated = set(report["animated_paths"])
    assert {f"{robot}/link{i}" for i in range(1, 8)} <= animated
    assert "/contact_force" in animated, animated
    # The arm really moves in the recording (it descended about 5 cm to the table).
    motion = report["animation_motion"]["/drake/visualizer/eraser_pad/pad"]
    assert 0.02 < motion["translation_m"] < 0.10, motion


@pytest.mark.parametrize("arm", ["panda", "ur5"])
def test_another_arm_s_recording_shows_its_visual_meshes(arm, tmp_path):
    """The shipped Panda's and UR5's recordings (1 s, the pad still in the air) load
    in the browser with every link of the published model drawn from its visual mesh
    (.dae), none missing, no console error."""
    scenario = load_scenario(DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml",
                             arm, "{simulation_duration: 1.0}")
    metrics = execute_run(scenario, tmp_path, progress=False, stream=io.StringIO())
    assert metrics["status"] == "completed"
    plant = make_station(scenario.station_scenario()).GetSubsystemByName("plant")
    robot = plant.GetModelInstanceByName(arm)
    links = [plant.get_body(b).name() for b in plant.GetBodyIndices(robot)
             if plant.GetVisualGeometriesForBody(plant.get_body(b))]
    assert len(links) >= 7
    expected = [f"/drake/visualizer/{arm}/{link}" for link in links]
    report = inspect_meshcat_recording(tmp_path / "recording.html", expected, timeout_s=90)
    assert report["scene_loaded"], report
    assert report["console_errors"] == [], report["console_errors"]
    missing = [path for path, found in report["found_paths"].items() if not found]
    assert missing == [], missing


def _arrow_pixels(image: np.ndarray) -> np.ndarray:
    """The pixels of the force arrow's red (force_arrow.ARROW_RGBA, lit: R high, G and B
    low and alike; the arm's shaded orange has G well above B), outside the legend's
    corner."""
    rgb = image.astype(int)
    red = ((rgb[..., 0] > 140) & (rgb[..., 1] < 70) & (rgb[..., 2] < 70)
           & (np.abs(rgb[..., 1] - rgb[..., 2]) < 30))
    red[int(0.85 * red.shape[0]):, : red.shape[1] // 2] = False      # the legend
    return np.argwhere(red)


def test_the_contact_force_arrow_shows_in_the_recording(recording):
    """Screenshots of the page in Chromium: before contact no pixel has the arrow's
    colour; at the end (F_e over 5 N on the ramp, from the log) at least 100 do,
    they make a vertical stroke (the force is along the table's normal) longer than it
    is wide, below the pad, and the legend names the scale."""
    html, scenario = recording
    log = np.load(html.parent / "log.npz")
    t_contact = json.loads((html.parent / "metrics.json").read_text())["contact_time_s"]
    before, after = screenshot_at(html, [0.5 * t_contact, DURATION - 0.1])
    assert _arrow_pixels(before).size == 0
    pixels = _arrow_pixels(after)
    assert len(pixels) >= 100, len(pixels)
    rows, columns = pixels[:, 0], pixels[:, 1]
    assert np.ptp(rows) > 2 * np.ptp(columns) > 0          # a vertical stroke
    force = np.linalg.norm(log["f_contact"][-1])
    assert force > 5.0                                       # an arrow of over 5 cm
    page = html.read_text()
    assert "contact force: the force the pad exerts on the surface" in page
    assert "1 cm per N" in page


def test_runs_in_one_process_reuse_one_meshcat_and_its_port(tmp_path):
    """Two runs one after the other in this process: the second serves on the first's
    port (visualization.port 0: Drake's first free one from 7000), and its recording is
    its own: it loads with the arm, the pad and the arrow, and its animation spans its
    0.8 s, not the first run's 0.5 s."""
    from tjhic_drake.run import visualization

    name = "simulation_surface_cleaning"
    ports, pages = [], []
    original = visualization.acquire_meshcat

    def spy(port=0):
        meshcat = original(port)
        ports.append(meshcat.port())
        return meshcat

    visualization.acquire_meshcat = spy
    try:
        for duration in (0.5, 0.8):
            scenario = load_scenario(DIAGRAMS_DIR / f"{name}.scenario.yaml", name,
                                     f"{{simulation_duration: {duration}}}")
            out = tmp_path / str(duration)
            execute_run(scenario, out, progress=False, stream=io.StringIO())
            pages.append(out / "recording.html")
    finally:
        visualization.acquire_meshcat = original
    assert len(ports) == 2 and ports[0] == ports[1]
    robot = "/drake/visualizer/rediestro"
    for page, duration in zip(pages, (0.5, 0.8)):
        report = inspect_meshcat_recording(
            page, [f"{robot}/link1", "/drake/visualizer/eraser_pad/pad",
                   "/contact_force/shaft"], timeout_s=60)
        assert report["scene_loaded"] and all(report["found_paths"].values()), report
        assert report["animation_duration_s"] == pytest.approx(duration, abs=1.5 / 32)


def test_a_bad_meshcat_port_is_refused():
    from tjhic_drake.errors import ConfigurationError

    with pytest.raises(ConfigurationError, match="visualization.port"):
        load_scenario(DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml",
                      "simulation_surface_cleaning", "{visualization: {port: 80}}")


def test_a_surface_s_material_strips_are_drawn_in_the_recording(tmp_path):
    """A compliant surface of two strips: the recording, loaded in Chromium, draws every
    visual geometry the plant has on the table body (its top and the two strips'
    coloured skins), one mesh each."""
    scenario = load_scenario(
        DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml",
        "simulation_surface_cleaning", "{simulation_duration: 0.2, surface: {compliant: "
        "surface, materials: [{start: 0.1, stiffness: 30000.0}]}}")
    metrics = execute_run(scenario, tmp_path, progress=False, stream=io.StringIO())
    assert metrics["status"] == "completed"
    plant = make_station(scenario.station_scenario()).GetSubsystemByName("plant")
    visuals = plant.GetVisualGeometriesForBody(plant.GetBodyByName("table_top"))
    assert len(visuals) == 3
    path = "/drake/visualizer/table/table_top"
    report = inspect_meshcat_recording(tmp_path / "recording.html", [path], timeout_s=60)
    assert report["scene_loaded"], report
    assert report["console_errors"] == [], report["console_errors"]
    assert report["path_meshes"][path] == len(visuals), report["path_meshes"]
