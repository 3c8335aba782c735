"""Tests of tests/meshcat_browser.py: it opens Meshcat.StaticHtml() pages in headless
Chromium and reports what really loaded.

The pages come from a pad pressing a table (PressRig): one written after a 2 s
recording at 32 fps, one written WITHOUT recording (a single forced publish), one
with a corrupt command, and the recording again after ``SetCameraPose``.
These tests FAIL -- never skip -- if chromium/chromedriver are missing; install
the Debian packages `chromium` and `chromium-driver` (.ci/run does).
"""

import base64
import re

import numpy as np
import pytest
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams

from meshcat_browser import (BrowserUnavailable, find_chromedriver, find_chromium,
                             inspect_meshcat_recording, start_chromium)
from tjhic_drake.run.scenario import Scenario
from tjhic_drake.station.contact_model import SurfaceConfig
from tjhic_drake.station.press_rig import PressRig

FPS = 32
DURATION_S = 2.0
# The clip's duration is the time of its last key frame (frame k at k/FPS), so
# it can differ from the recorded duration by at most one frame; measured: 2.0
# exactly (65 key frames, 0 ... 64/32 s).
DURATION_TOLERANCE_S = 1.0 / FPS
TABLE = "/drake/visualizer/table"
PAD = "/drake/visualizer/eraser_pad"
MISSING = "/drake/visualizer/rediestro"  # not in the press-rig scene
CAMERA_IN_WORLD = [2.0, 1.0, 1.5]  # m, Drake's z-up world frame
TARGET_IN_WORLD = [0.3, 0.0, 0.2]


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    """{"recorded", "static", "corrupt", "camera"}: paths of StaticHtml pages."""
    directory = tmp_path_factory.mktemp("meshcat_pages")
    meshcat = Meshcat()
    rig = PressRig(SurfaceConfig(), Scenario().plant_config)
    MeshcatVisualizer.AddToBuilder(rig.builder, rig.scene_graph, meshcat,
                                   MeshcatVisualizerParams(publish_period=1 / FPS))
    rig.build()
    rig.diagram.ForcedPublish(rig.diagram.CreateDefaultContext())
    static = directory / "static.html"
    static.write_text(meshcat.StaticHtml())
    meshcat.StartRecording(frames_per_second=FPS, set_visualizations_while_recording=False)
    rig.press(10.0, duration=DURATION_S)
    meshcat.StopRecording()
    meshcat.PublishRecording()
    recorded = directory / "recorded.html"
    recorded.write_text(meshcat.StaticHtml())
    # The recording with its first msgpack command replaced by garbage.
    text = recorded.read_text()
    match = re.search(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)',
                      text)
    garbage = base64.b64encode(b"\xc1" * 16).decode()  # 0xc1: never-used msgpack byte
    corrupt = directory / "corrupt.html"
    corrupt.write_text(text[:match.start(1)] + garbage + text[match.end(1):])
    meshcat.SetCameraPose(camera_in_world=CAMERA_IN_WORLD, target_in_world=TARGET_IN_WORLD)
    camera = directory / "camera.html"
    camera.write_text(meshcat.StaticHtml())
    return {"recorded": recorded, "static": static, "corrupt": corrupt, "camera": camera}


class _Reports:
    """Inspects each page at most once, in one shared browser, lazily -- so a
    missing browser raises inside the test (FAILED with the apt hint), not in
    fixture setup, and is never skipped."""

    def __init__(self, pages):
        self.pages = pages
        self.browser = None
        self.cache = {}

    def __call__(self, name):
        if name not in self.cache:
            if self.browser is None:
                self.browser = start_chromium()
            self.cache[name] = inspect_meshcat_recording(
                self.pages[name], [TABLE, PAD, MISSING], timeout_s=30, browser=self.browser)
        return self.cache[name]

    def close(self):
        if self.browser is not None:
            self.browser.quit()


@pytest.fixture(scope="module")
def report(pages):
    reports = _Reports(pages)
    yield reports
    reports.close()


def test_browser_binaries_are_installed():
    assert find_chromium() is not None, \
        "chromium not found: apt-get install -y chromium chromium-driver"
    assert find_chromedriver() is not None, \
        "chromedriver not found: apt-get install -y chromium chromium-driver"


def test_missing_chromedriver_is_a_clear_error():
    with pytest.raises(BrowserUnavailable, match="chromium-driver"):
        with start_chromium(chromedriver="/nonexistent/chromedriver"):
            pass


def test_recorded_scene_loads_in_chromium(report):
    r = report("recorded")
    assert r["scene_loaded"], r
    assert r["settled"] and r["commands_handled"] == r["commands_issued"] > 0, r
    assert r["console_errors"] == [], r["console_errors"]
    assert r["webgl"]["version"].startswith("WebGL") and not r["webgl"]["lost"], r["webgl"]


def test_recorded_scene_contains_the_models(report):
    r = report("recorded")
    assert r["found_paths"][TABLE] and r["found_paths"][PAD], r["found_paths"]
    assert r["path_meshes"][PAD] >= 1 and r["path_meshes"][TABLE] >= 1, r["path_meshes"]


def test_missing_path_is_reported_missing(report):
    r = report("recorded")
    assert r["found_paths"][MISSING] is False, r["found_paths"]
    assert r["path_meshes"][MISSING] == 0


def test_animation_spans_the_recorded_duration(report):
    r = report("recorded")
    assert r["commands"][-1] == "set_animation", r["commands"]
    assert r["animation_clips"] >= 1, r
    assert abs(r["animation_duration_s"] - DURATION_S) <= DURATION_TOLERANCE_S, r
    for duration in r["clip_durations_s"]:
        assert abs(duration - DURATION_S) <= DURATION_TOLERANCE_S, r["clip_durations_s"]
    assert PAD + "/pad" in r["animated_paths"], r["animated_paths"]
    # The pad sinks ~2.3 mm into the table during the press: the clip moves it.
    assert r["animation_motion"][PAD + "/pad"]["translation_m"] > 1e-4, r["animation_motion"]


def test_page_without_recording_has_no_animation(report):
    r = report("static")
    assert r["scene_loaded"], r
    assert r["found_paths"][TABLE] and r["found_paths"][PAD], r["found_paths"]
    assert "set_animation" not in r["commands"], r["commands"]
    assert r["animation_clips"] == 0 and r["animation_duration_s"] == 0, r


def test_corrupt_command_is_reported_not_loaded(report):
    r = report("corrupt")
    assert r["settled"], r
    assert not r["scene_loaded"], r
    assert r["console_errors"], r


def test_camera_set_in_python_is_the_viewer_camera(report):
    r = report("camera")
    assert r["scene_loaded"], r
    assert r["camera_position"] == pytest.approx(CAMERA_IN_WORLD, abs=1e-3), r
    assert r["camera_target"] == pytest.approx(TARGET_IN_WORLD, abs=1e-3), r


def test_page_without_camera_pose_has_the_default_camera(report):
    # Measured: Drake's page puts the camera at (0, -3, 1) m looking at the origin.
    for name in ("static", "recorded"):
        r = report(name)
        assert r["scene_loaded"], r
        position, target = np.array(r["camera_position"]), np.array(r["camera_target"])
        assert np.all(np.isfinite(position)) and np.all(np.isfinite(target)), r
        assert np.linalg.norm(position - CAMERA_IN_WORLD) > 0.1, r["camera_position"]
        assert np.linalg.norm(target - TARGET_IN_WORLD) > 0.1, r["camera_target"]
    assert report("static")["camera_position"] == report("recorded")["camera_position"]
    assert report("static")["camera_target"] == report("recorded")["camera_target"]
