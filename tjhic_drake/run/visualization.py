"""Meshcat visualization of a run, and its recording as a self-contained HTML file.

The recording uses Drake's own machinery: MeshcatVisualizer (illustration geometry, from
the station's ``query_object`` port) draws into a Meshcat, and ``Meshcat.StartRecording``
stores every frame into an animation, which ``Meshcat.StaticHtml`` embeds, with the
viewer itself, in one file that plays in a browser with no server and no network. The
contact force is tjhic_drake.run.force_arrow's arrow, from the pad's face into the
table and drawn over it, with a legend on the page (Drake's ContactVisualizer draws it up
through the wrist, where the arm hides it). The camera starts framed on the scene's
bodies (the arm and the table), not on the whole floor, and the floor grid and the
world frame's axes are hidden.
"""

import dataclasses as dc
from pathlib import Path

import numpy as np
from pydrake.geometry import (
    Meshcat,
    MeshcatParams,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Role,
)
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort

from tjhic_drake.errors import ConfigurationError
from tjhic_drake.run.force_arrow import ForceArrow, with_legend

#: The direction the camera looks at the scene from (front-right, above), W.
CAMERA_DIRECTION = np.array([1.2, -1.6, 0.9]) / np.linalg.norm([1.2, -1.6, 0.9])


@dc.dataclass
class Visualization:
    """The Meshcat and the visualizers drawing into it."""

    meshcat: Meshcat
    illustration: MeshcatVisualizer
    contact: "ForceArrow | None"
    options: object

    def start_recording(self, live: bool = False) -> None:
        """Records from now on (frames at the visualization's publish rate), without
        updating the live view while recording (faster; the HTML has it all), unless
        ``live``: a live run's page shows the arm as it goes."""
        if self.options.record:
            self.meshcat.StartRecording(
                frames_per_second=1.0 / self.options.publish_period,
                set_visualizations_while_recording=live)

    def write_html(self, path: "str | Path") -> Path:
        """Stops the recording (if any), publishes it, writes the self-contained page."""
        path = Path(path)
        if self.options.record:
            self.meshcat.StopRecording()
            self.meshcat.PublishRecording()
        page = self.meshcat.StaticHtml()
        path.write_text(with_legend(page) if self.contact is not None else page)
        release_meshcat(self.meshcat, self.options.port)
        return path


#: Meshcats of finished runs, per requested port (0: any), to be reused
_FREE_MESHCATS: "dict[int, list[Meshcat]]" = {}


def acquire_meshcat(port: int = 0) -> Meshcat:
    """A Meshcat on ``port`` (0: the first free one from 7000): a finished run's,
    emptied, if this process has one, else a new one. Each Meshcat serves on a port of
    its own, so a process that made one per run took a new port for every run."""
    free = _FREE_MESHCATS.get(port)
    if free:
        return free.pop()
    try:
        return Meshcat(MeshcatParams(port=port or None))
    except RuntimeError as e:
        if not port:
            raise
        raise ConfigurationError("visualization.port", (
            f"visualization.port = {port}: Meshcat cannot serve on it ({e} another "
            "program, or another run, has it); give another with --meshcat_port PORT "
            "(or visualization.port), or 0 for the first free one from 7000")) from None


def release_meshcat(meshcat: Meshcat, port: int = 0) -> None:
    """``meshcat``'s run is finished (its page written): empty it for the next run."""
    meshcat.DeleteRecording()
    meshcat.Delete()
    meshcat.DeleteAddedControls()
    _FREE_MESHCATS.setdefault(port, []).append(meshcat)


def camera_pose(plant: MultibodyPlant) -> tuple[np.ndarray, np.ndarray]:
    """(camera position, target) in W framing every body of ``plant`` at its default
    pose: the target is the centre of the bodies' bounding box, the camera 2.7 times its
    half-diagonal (at least 0.5 m) away along CAMERA_DIRECTION."""
    context = plant.CreateDefaultContext()
    points = np.array([plant.EvalBodyPoseInWorld(context, plant.get_body(BodyIndex(i)))
                       .translation() for i in range(1, plant.num_bodies())])  # 0: world
    low, high = points.min(axis=0), points.max(axis=0)
    target = 0.5 * (low + high)
    radius = max(0.5, 0.5 * float(np.linalg.norm(high - low)))
    return target + 2.7 * radius * CAMERA_DIRECTION, target


def scene_meshcat(plant: MultibodyPlant, port: int = 0) -> Meshcat:
    """A Meshcat for a run's scene (acquire_meshcat): the camera framed on ``plant``'s
    bodies (camera_pose), the floor grid hidden (the table is the floor here)."""
    meshcat = acquire_meshcat(port)
    camera, target = camera_pose(plant)
    meshcat.SetCameraPose(camera, target)
    meshcat.SetProperty("/Grid", "visible", False)
    return meshcat


def add_visualization(builder: DiagramBuilder, station: Diagram, options,
                      pad_pose: OutputPort, contact_force: OutputPort
                      ) -> "Visualization | None":
    """Adds the visualizers for ``options`` (scenario.VisualizationOptions) on the
    station's ports, or nothing when they are disabled; the force arrow
    (``options.show_contact``) from ``pad_pose`` (the FKM's X) along ``contact_force``
    (f_contact, N in W)."""
    if not options.enabled:
        return None
    meshcat = scene_meshcat(station.GetSubsystemByName("plant"), options.port)
    illustration = MeshcatVisualizer.AddToBuilder(
        builder, station.GetOutputPort("query_object"), meshcat,
        MeshcatVisualizerParams(role=Role.kIllustration,
                                publish_period=options.publish_period))
    contact = None
    if options.show_contact:
        contact = builder.AddNamedSystem("force_arrow", ForceArrow(
            meshcat, options.publish_period))
        builder.Connect(pad_pose, contact.GetInputPort("X"))
        builder.Connect(contact_force, contact.GetInputPort("f_contact"))
    return Visualization(meshcat, illustration, contact, options)
