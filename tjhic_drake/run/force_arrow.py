"""The contact force in the recording: an arrow from the pad's face along the force the
pad exerts on the surface (F_e's sign: into the surface), NEWTONS_PER_METER long, thick
enough to see, with a legend on the page.

Drake's ContactVisualizer draws the hydroelastic force on the pad, from the contact
surface's centroid up through the pad and the wrist, 2 mm thick: the arm hides it (a
new user found a 20 N arrow only by making the arm translucent). This arrow points the
other way, into the table, 16 mm thick, and is drawn over whatever is in front of it
(three.js: no depth test, drawn last), so neither the table top nor the pad hides it.
The world frame's axes at the base, which look like a force, are hidden.

:class:`ForceArrow` draws it during a simulation (a publish event at the visualization's
period, into the recording at the context's time); :func:`draw_arrow` is the drawing,
which the hardware path's replay (tjhic_drake.hardware.replay) shares.
"""

import numpy as np
from pydrake.geometry import Cylinder, Meshcat, MeshcatCone, Rgba
from pydrake.math import RigidTransform, RotationMatrix

from tjhic_drake.leaf_system import PythonLeafSystem
from tjhic_drake.task_space import POSE_DIM

#: N per metre of arrow: 20 N is 0.2 m (Drake's ContactVisualizer's scale).
NEWTONS_PER_METER = 100.0
ARROW_PATH = "/contact_force"
#: the arrow's colour (a red no model here uses), shaft radius and head size (m)
ARROW_RGBA = Rgba(0.95, 0.05, 0.05, 1.0)
SHAFT_RADIUS = 0.008
HEAD_LENGTH, HEAD_RADIUS = 0.035, 0.018
#: below this force (N) the arrow is hidden
VISIBLE_ABOVE = 0.1

LEGEND = (
    '<div id="tjhic-legend" style="position:fixed;left:12px;bottom:12px;z-index:10;'
    'padding:6px 10px;background:rgba(255,255,255,0.85);font:13px sans-serif;'
    'border-radius:4px;color:#222"><span style="color:#f20d0d;font-weight:bold">'
    '&#9632;</span> contact force: the force the pad exerts on the surface (F<sub>e</sub>'
    '), 1 cm per N ({npm:g} N per m), drawn over the table and the pad</div>')


def add_arrow(meshcat: Meshcat) -> None:
    """The arrow's objects (hidden until a force is drawn), the legend's page text is
    :func:`with_legend`'s."""
    meshcat.SetObject(ARROW_PATH + "/shaft", Cylinder(SHAFT_RADIUS, 1.0), ARROW_RGBA)
    meshcat.SetObject(ARROW_PATH + "/head", MeshcatCone(HEAD_LENGTH, HEAD_RADIUS,
                                                        HEAD_RADIUS), ARROW_RGBA)
    for part in ("shaft", "head"):
        # drawn over whatever is in front of it (the pad, the wrist, the table top)
        leaf = f"{ARROW_PATH}/{part}/<object>"
        meshcat.SetProperty(leaf, "material.depthTest", False)
        meshcat.SetProperty(leaf, "renderOrder", 999.0)
    meshcat.SetProperty(ARROW_PATH, "visible", False)
    meshcat.SetProperty("/Axes", "visible", False)


def draw_arrow(meshcat: Meshcat, origin: np.ndarray, force: np.ndarray,
               time: float) -> None:
    """The arrow from ``origin`` (W) along ``force`` (N, W), |f| / NEWTONS_PER_METER long
    with its head included, at ``time`` in the recording; hidden below VISIBLE_ABOVE."""
    magnitude = float(np.linalg.norm(force))
    visible = magnitude > VISIBLE_ABOVE
    meshcat.SetProperty(ARROW_PATH, "visible", visible, time)
    if not visible:
        return
    z = np.asarray(force, dtype=float) / magnitude
    length = magnitude / NEWTONS_PER_METER
    shaft = max(length - HEAD_LENGTH, 1e-4)
    meshcat.SetTransform(ARROW_PATH, RigidTransform(RotationMatrix.MakeFromOneVector(z, 2),
                                                    np.asarray(origin, dtype=float)), time)
    meshcat.SetTransform(ARROW_PATH + "/shaft", RigidTransform([0.0, 0.0, 0.5 * shaft]),
                         time)
    meshcat.SetProperty(ARROW_PATH + "/shaft", "scale", [1.0, 1.0, shaft], time)
    # MeshcatCone's apex is at its origin, opening along +z: turned over, its base
    # meets the shaft's end and its apex is the arrow's tip
    meshcat.SetTransform(ARROW_PATH + "/head", RigidTransform(
        RotationMatrix.MakeXRotation(np.pi), [0.0, 0.0, shaft + HEAD_LENGTH]), time)


def with_legend(html: str) -> str:
    """A Meshcat.StaticHtml page with the arrow's legend in its corner."""
    legend = LEGEND.format(npm=NEWTONS_PER_METER)
    at = html.rfind("</body>")
    return html[:at] + legend + html[at:] if at >= 0 else html + legend


class ForceArrow(PythonLeafSystem):
    """Draws the arrow (module docstring) at ``publish_period`` from the pad's face,
    the position of the end-effector pose X (the FKM's [p; n; s; a]: E is the pad's
    contact face), along the pad's true contact force f_contact.

    Ports::

        X (12), f_contact (3) ──▶ ForceArrow
    """

    def __init__(self, meshcat: Meshcat, publish_period: float):
        super().__init__()
        self._meshcat = meshcat
        self._X = self.DeclareVectorInputPort("X", POSE_DIM)
        self._force = self.DeclareVectorInputPort("f_contact", 3)
        add_arrow(meshcat)
        self.DeclarePeriodicPublishEvent(publish_period, 0.0, self._draw)
        self.DeclareForcedPublishEvent(self._draw)

    def _draw(self, context) -> None:
        draw_arrow(self._meshcat, self._X.Eval(context)[:3], self._force.Eval(context),
                   context.get_time())
