"""Test helper: opens Drake ``Meshcat.StaticHtml()`` recordings in headless
Chromium and reports what really loaded.

A recording can be written without error yet not play (a command corrupt, a
model missing, the animation short or still); only a browser shows that.  The
page is loaded in Debian's ``chromium`` through Debian's ``chromedriver``,
driven by Selenium with explicit paths (Selenium Manager never runs), and
meshcat's ``viewer`` is read back with JavaScript.  A StaticHtml page (Drake
1.51) creates ``var viewer = new MeshCat.Viewer(...)`` and issues one
``fetch("data:application/octet-binary;base64,...")`` per recorded command,
each resolving asynchronously into ``viewer.handle_command_bytearray``; to know
when all are handled, :data:`_PROBE_JS` runs before the page's scripts.
A missing browser raises :class:`BrowserUnavailable`: tests FAIL, never skip.
"""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

from selenium import webdriver
from selenium.common.exceptions import TimeoutException, WebDriverException
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.support.ui import WebDriverWait

APT_HINT = "apt-get install -y chromium chromium-driver"
# Verified with Debian's chromium 150 and 156, headless, no GPU, no network.  The
# background-networking flags stop Chromium reaching out (and failing against the
# closed network).  WebGL: ANGLE's SwiftShader (software Vulkan) backend gives
# three.js a WebGL 2 context; Chromium's automatic fallback to it is deprecated, so
# it is requested explicitly.  NOT --use-gl=swiftshader (alone): with it no WebGL
# context can be created ("BindToCurrentSequence failed"); MeshCat.Viewer throws.
CHROMIUM_FLAGS = (
    "--headless", "--no-sandbox",  # --no-sandbox: needed as root (CI containers)
    "--disable-gpu", "--disable-dev-shm-usage", "--disable-quic", "--no-first-run",
    "--no-default-browser-check", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--disable-extensions",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--window-size=1280,720",
)


class BrowserUnavailable(RuntimeError):
    """Chromium or chromedriver is missing or could not be started."""


def _find(env_var, names):
    if os.environ.get(env_var):
        return shutil.which(os.environ[env_var])
    search = os.pathsep.join([os.environ.get("PATH", ""), "/usr/bin", "/usr/lib/chromium"])
    return next(filter(None, (shutil.which(name, path=search) for name in names)), None)


def find_chromium() -> str | None:
    """Path of a Chromium/Chrome binary ($CHROMIUM, PATH, /usr/bin), or None."""
    return _find("CHROMIUM", ("chromium", "chromium-browser", "google-chrome"))


def find_chromedriver() -> str | None:
    """Path of chromedriver ($CHROMEDRIVER, PATH, /usr/bin), or None."""
    return _find("CHROMEDRIVER", ("chromedriver",))


def start_chromium(chromium=None, chromedriver=None) -> webdriver.Chrome:
    """A Selenium driver of headless Chromium with :data:`CHROMIUM_FLAGS`; use it
    as ``with start_chromium() as browser:`` (exit quits it).  Raises
    :class:`BrowserUnavailable` naming the Debian packages if a binary is
    missing or the browser does not start."""
    paths = {"chromium": chromium or find_chromium(),
             "chromedriver": chromedriver or find_chromedriver()}
    for name, path in paths.items():
        if not (path and shutil.which(path)):
            raise BrowserUnavailable(f"{name} not found (at {path}; looked in $CHROMIUM/"
                                     f"$CHROMEDRIVER, PATH, /usr/bin): {APT_HINT}")
    options = webdriver.ChromeOptions()
    options.binary_location = paths["chromium"]
    for flag in CHROMIUM_FLAGS:
        options.add_argument(flag)
    try:
        return webdriver.Chrome(options=options,
                                service=Service(executable_path=paths["chromedriver"]))
    except WebDriverException as error:
        raise BrowserUnavailable(
            f"could not start {paths['chromium']} through {paths['chromedriver']} (are "
            f"`chromium` and `chromium-driver` the same version? {APT_HINT}): {error.msg}"
        ) from error


# Runs before the page's scripts (CDP Page.addScriptToEvaluateOnNewDocument): counts
# the command fetches, wraps the viewer's command handlers (by intercepting the
# global `viewer`) and records console errors, uncaught errors, unhandled rejections.
_PROBE_JS = r"""(() => {
  const probe = window.__meshcatProbe = {issued: 0, fetch_failed: 0, handled: 0,
                                         failed: 0, hooked: false, errors: [], commands: []};
  const note = (text) => { if (probe.errors.length < 100) probe.errors.push(String(text)); };
  const why = (e) => (e && e.stack) || e;
  const consoleError = console.error;
  console.error = function (...args) { note(args.map(why).join(" "));
                                       return consoleError.apply(this, args); };
  addEventListener("error", (e) => note("uncaught: " + (why(e.error) || e.message)));
  addEventListener("unhandledrejection", (e) => note("unhandled rejection: " + why(e.reason)));
  const fetch = window.fetch;
  window.fetch = function (resource) {
    const promise = fetch.apply(this, arguments);
    if (String(resource.url || resource).startsWith("data:application/octet-binary")) {
      probe.issued += 1; promise.catch(() => { probe.fetch_failed += 1; });
    }
    return promise;
  };
  let theViewer;
  Object.defineProperty(window, "viewer", {configurable: true, get: () => theViewer, set(v) {
    theViewer = v;
    const bytes = v.handle_command_bytearray, command = v.handle_command;
    v.handle_command_bytearray = function () {
      try { const result = bytes.apply(this, arguments); probe.handled += 1; return result; }
      catch (err) { probe.failed += 1; note("handle_command_bytearray: " + why(err)); throw err; }
    };
    v.handle_command = function (c) { probe.commands.push(c && c.type);
                                      return command.apply(this, arguments); };
    probe.hooked = true;
  }});
})();"""

_SETTLED_JS = r"""const p = window.__meshcatProbe;
return document.readyState === "complete" && !!p && p.hooked &&
       p.handled + p.failed + p.fetch_failed >= p.issued;"""

# arguments[0]: expected paths.  Nodes are looked up through the scene tree's
# `children` maps (SceneNode.find() would CREATE missing ones).  Meshcat's
# three.js scene is y-up: the Scene object is rotated by -90 deg about x, so
# Drake's z-up world is the Scene's local frame; scene.worldToLocal converts.
# The animation is seeked to its start and end to measure how far each animated
# root object moves (world frame), then reset.
_STATE_JS = r"""const v = window.viewer, p = window.__meshcatProbe || {issued: 0, handled: 0,
  failed: 0, fetch_failed: 0, commands: [], errors: ["no probe: the page did not load"]};
const s = {probe: p, webgl: null, found_paths: {}, path_meshes: {}, mesh_count: 0,
           animated_paths: [], clip_durations_s: [], animation_tracks: 0, animation_duration_s: 0,
           animation_motion: {}, camera_position: null, camera_target: null};
if (!v) return s;
try {
  const gl = v.renderer.getContext(), info = gl.getExtension("WEBGL_debug_renderer_info");
  s.webgl = {version: gl.getParameter(gl.VERSION), renderer: gl.getParameter(gl.RENDERER),
             lost: gl.isContextLost()};
  if (info) s.webgl.unmasked_renderer = gl.getParameter(info.UNMASKED_RENDERER_WEBGL);
} catch (err) { s.webgl = {error: String(err)}; }
const meshes = (o) => { let n = 0;
  o.traverse((x) => { if (x.isMesh || x.isLine || x.isPoints) n += 1; }); return n; };
for (const path of arguments[0]) {
  let node = v.scene_tree;
  for (const part of path.split("/").filter((x) => x)) if (node) node = node.children[part];
  s.path_meshes[path] = node ? meshes(node.object) : 0;
  s.found_paths[path] = s.path_meshes[path] > 0;
}
const drake = v.scene_tree.children["drake"];
if (drake) s.mesh_count = meshes(drake.object);
const xyz = (q) => [q.x, q.y, q.z], cam = v.camera;  // target: in the camera's parent frame
cam.updateWorldMatrix(true, false);
s.camera_position = xyz(v.scene.worldToLocal(cam.getWorldPosition(cam.position.clone())));
s.camera_target = xyz(v.scene.worldToLocal(cam.parent.localToWorld(v.controls.target.clone())));
const a = v.animator, actions = a.actions || [];
const pathOf = (o) => { const n = []; for (; o && !o.isScene; o = o.parent) n.unshift(o.name);
                        return "/" + n.join("/"); };
const poses = (t) => { a.seek(t); return actions.map((x) => { const r = x.getRoot();
  r.updateWorldMatrix(true, false); return r.matrixWorld.elements.slice(); }); };
if (actions.length) {
  s.animation_duration_s = Number(a.duration) || 0;
  const start = poses(0), end = poses(a.duration);
  a.reset();
  actions.forEach((x, i) => {
    const path = pathOf(x.getRoot()), e0 = start[i], e1 = end[i];
    s.animated_paths.push(path);
    s.clip_durations_s.push(x.getClip().duration);
    s.animation_tracks += x.getClip().tracks.length;
    let trace = 0;  // of R0^T R1 (column-major 4x4), giving the rotation angle
    for (let r = 0; r < 3; ++r) for (let c = 0; c < 3; ++c) trace += e0[4 * r + c] * e1[4 * r + c];
    s.animation_motion[path] = {
      translation_m: Math.hypot(e1[12] - e0[12], e1[13] - e0[13], e1[14] - e0[14]),
      rotation_rad: Math.acos(Math.max(-1, Math.min(1, (trace - 1) / 2)))};
  });
}
return s;"""


def inspect_meshcat_recording(html_path, expected_paths=(), timeout_s: float = 30.0,
                              browser: webdriver.Chrome | None = None) -> dict:
    """Opens a ``Meshcat.StaticHtml()`` page in headless Chromium and reports on it.

    Waits (up to ``timeout_s``) until every command the page issued is handled.
    ``expected_paths`` (e.g. ``"/drake/visualizer/rediestro/link3"``) count as
    found if the scene node exists and holds a mesh (or line/points).  Pass
    ``browser`` (from :func:`start_chromium`) to reuse one.  Returns a dict:

    * ``scene_loaded`` -- settled, WebGL context alive, every command (at least
      one) handled without error, and ``/drake`` holds meshes;
    * ``settled`` (all commands finished in time), ``elapsed_s``, ``found_paths``
      {path: bool}, ``path_meshes`` {path: count}, ``mesh_count`` (``/drake``);
    * ``commands`` (handled types in order), ``commands_issued``, ``commands_handled``;
    * ``animation_clips``, ``animation_duration_s`` (the longest clip),
      ``clip_durations_s``, ``animated_paths`` (clip roots), ``animation_tracks``;
    * ``animation_motion`` -- {animated path: {"translation_m", "rotation_rad"}},
      each animated object's change from the clip's start to its end;
    * ``camera_position`` / ``camera_target`` -- [x, y, z] of ``viewer.camera``
      and its orbit-controls target, in Drake's z-up world frame (m);
    * ``webgl`` {version, renderer, unmasked_renderer, lost}; ``console_errors``
      (console.error, uncaught errors, unhandled promise rejections).
    """
    html_path = Path(html_path).resolve(strict=True)  # FileNotFoundError if missing
    if browser is None:
        with start_chromium() as own:
            return inspect_meshcat_recording(html_path, expected_paths, timeout_s, own)
    script = browser.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument",
                                     {"source": _PROBE_JS})["identifier"]
    browser.set_page_load_timeout(timeout_s)
    start = time.monotonic()
    try:
        browser.get(html_path.as_uri())
        WebDriverWait(browser, max(0.0, start + timeout_s - time.monotonic()),
                      poll_frequency=0.05).until(lambda b: b.execute_script(_SETTLED_JS))
        settled = True
    except TimeoutException:
        settled = False
    finally:
        browser.execute_cdp_cmd("Page.removeScriptToEvaluateOnNewDocument",
                                {"identifier": script})
    elapsed = time.monotonic() - start
    state = browser.execute_script(_STATE_JS, [str(p) for p in expected_paths])
    probe, webgl = state.pop("probe"), state["webgl"] or {}
    commands_ok = (probe["failed"] == probe["fetch_failed"] == 0
                   and probe["handled"] == probe["issued"] > 0)
    return {"scene_loaded": bool(settled and "version" in webgl and not webgl["lost"]
                                 and commands_ok and state["mesh_count"] > 0),
            "settled": settled, "elapsed_s": elapsed, "commands": probe["commands"],
            "commands_issued": probe["issued"], "commands_handled": probe["handled"],
            "console_errors": probe["errors"],
            "animation_clips": len(state["animated_paths"]), **state}


# Seeks the recording's animation to arguments[0] s, pauses it there and renders one
# frame (three.js draws on the next animation frame; this draws now).
_SEEK_JS = r"""const v = window.viewer, a = v.animator;
a.seek(arguments[0]); if (a.pause) a.pause();
v.renderer.render(v.scene, v.camera); return a.duration;"""


def screenshot_at(html_path, times_s, timeout_s: float = 60.0,
                  browser: webdriver.Chrome | None = None) -> list:
    """Opens a ``Meshcat.StaticHtml()`` recording (as :func:`inspect_meshcat_recording`
    does, waiting until every command is handled) and returns, for each time in
    ``times_s``, a screenshot of the page with the animation at that time: an
    (height, width, 3) uint8 RGB array (the window's 1280 x 720)."""
    import io as _io

    import numpy as np
    from PIL import Image

    html_path = Path(html_path).resolve(strict=True)
    if browser is None:
        with start_chromium() as own:
            return screenshot_at(html_path, times_s, timeout_s, own)
    report = inspect_meshcat_recording(html_path, (), timeout_s, browser)
    if not report["scene_loaded"]:
        raise RuntimeError(f"the recording did not load: {report}")
    shots = []
    for t in times_s:
        browser.execute_script(_SEEK_JS, float(t))
        time.sleep(0.2)                     # let the page draw its own frame too
        browser.execute_script(_SEEK_JS, float(t))
        png = browser.get_screenshot_as_png()
        shots.append(np.asarray(Image.open(_io.BytesIO(png)).convert("RGB")))
    return shots


# -- a live Meshcat page (a server's, not a recording): its panel's controls ---------

_FIND_CONTROL_JS = """
for (const li of document.querySelectorAll("li.cr")) {
  const label = li.querySelector("span.property-name");
  if (label && label.textContent.trim() === arguments[0]) return li;
}
return null;"""


def _control(browser, name: str):
    """The ``li`` of the panel's control labelled ``name`` (dat.gui's layout, as Drake's
    Meshcat 1.51 serves it: ``li.cr`` with a ``span.property-name``), found in one
    script so that a redraw cannot come between the search and its result."""
    item = browser.execute_script(_FIND_CONTROL_JS, name)
    if item is None:
        raise LookupError(f"no control {name!r} in the page's panel")
    return item


def open_live_page(browser, url: str, controls=(), timeout_s: float = 30.0,
                   render: bool = False) -> None:
    """Loads a Meshcat server's page, opens its panel, and waits until every control
    named in ``controls`` is there. Unless ``render``, the viewer's WebGL drawing is
    switched off (``viewer.render``): in headless Chromium's software renderer, on two
    cores shared with a real-time simulation, drawing the scene at each of the server's
    updates kept the page's script thread busy (a bare ``return 1`` took 0.5-0.7 s and
    the simulation fell behind real time); the panel's controls, what the tests use, are
    plain DOM and keep working."""
    from selenium.webdriver.common.by import By

    browser.get(url)
    if not render:
        browser.execute_script("if (window.viewer) window.viewer.render = function () {};")
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            for name in controls:
                _control(browser, name)
            break
        except LookupError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.1)
    for close in browser.find_elements(By.CSS_SELECTOR, "div.close-button"):
        if close.get_attribute("textContent").strip() == "Open Controls":
            close.click()


def _again(action, tries: int = 50):
    """``action()``, found anew when the panel was redrawn under it (the page redraws
    a control when the server changes it)."""
    from selenium.common.exceptions import StaleElementReferenceException

    for attempt in range(tries):
        try:
            return action()
        except (StaleElementReferenceException, LookupError):
            if attempt == tries - 1:
                raise
            time.sleep(0.02)


def type_slider(browser, name: str, value: float) -> None:
    """Types ``value`` into the slider's number box and presses Enter: real keyboard
    input events, which the page sends to the server as a user's would."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    def type_it():
        box = _control(browser, name).find_element(By.CSS_SELECTOR, "input[type=text]")
        box.click()
        box.send_keys(Keys.CONTROL, "a")
        box.send_keys(f"{value:g}", Keys.ENTER)
    _again(type_it)


def slider_value(browser, name: str) -> float:
    """The number the page shows in the slider's box."""
    from selenium.webdriver.common.by import By

    return _again(lambda: float(_control(browser, name).find_element(
        By.CSS_SELECTOR, "input[type=text]").get_attribute("value")))


def click_button(browser, name: str) -> None:
    """Clicks the panel's button labelled ``name``."""
    _again(lambda: _control(browser, name).click())
