"""The recording of a hardware-path run, drawn after it from its log: the scene (the arm,
its pad, the table) at the logged joint positions q(t), and the logged wrist force as an
arrow from the pad (100 N per metre, as the simulation's ContactVisualizer draws it).

The loop itself draws nothing (a Meshcat frame costs milliseconds, the control period
is one): the controller records what it measured (q from the status, the sensor's F_e),
the served station what was true (its plant's q and the pad's contact force). The file
is self-contained, as a simulation run's recording.html is (Meshcat.StaticHtml).
"""

import typing

from pathlib import Path

import numpy as np
from pydrake.geometry import Cylinder, MeshcatVisualizer, MeshcatVisualizerParams, Rgba, Role
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from tjhic_drake.arms import add_scene
from tjhic_drake.models import find_body, make_parser
from tjhic_drake.run.visualization import camera_pose
from tjhic_drake.station.make_station import placed_table_directives

if typing.TYPE_CHECKING:
    from tjhic_drake.run.scenario import Scenario

#: N per metre of arrow, as the simulation's ContactVisualizer draws contact forces.
NEWTONS_PER_METER = 100.0
ARROW_PATH = "/wrist_force"


def write_replay(scenario: "Scenario", t: np.ndarray, q: np.ndarray, force: np.ndarray,
                 path: "str | Path") -> Path:
    """Writes ``path``, the recording of ``scenario``'s scene at the positions ``q``
    (samples × joints, at times ``t``) with the force ``force`` (samples × 3, N, in W)
    drawn from the pad; frames at scenario.visualization.publish_period."""
    from pydrake.geometry import Meshcat

    builder = DiagramBuilder()
    scene_graph = builder.AddSystem(SceneGraph())
    plant = MultibodyPlant(0.0)
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    parser = make_parser(plant)
    table = scenario.station.table_body.rpartition("::")[0]
    add_scene(plant, parser, placed_table_directives(
        scenario.directives, table, scenario.surface, parser.package_map()),
        scenario.arm, scenario.station.robot_model)
    plant.Finalize()
    to_pose = builder.AddSystem(MultibodyPositionToGeometryPose(
        plant, input_multibody_state=False))
    builder.Connect(to_pose.get_output_port(),
                    scene_graph.get_source_pose_port(plant.get_source_id()))
    options = scenario.visualization
    meshcat = Meshcat()
    camera, target = camera_pose(plant)
    meshcat.SetCameraPose(camera, target)
    meshcat.SetProperty("/Grid", "visible", False)
    visualizer = MeshcatVisualizer.AddToBuilder(
        builder, scene_graph.get_query_output_port(), meshcat,
        MeshcatVisualizerParams(role=Role.kIllustration,
                                publish_period=options.publish_period))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    q_input = to_pose.get_input_port()
    pose_context = to_pose.GetMyContextFromRoot(context)
    visualizer_context = visualizer.GetMyContextFromRoot(context)
    plant_context = plant.CreateDefaultContext()
    pad = find_body(plant, scenario.station.pad_body, "station.pad_body")
    meshcat.SetObject(ARROW_PATH + "/shaft", Cylinder(0.004, 1.0), Rgba(1.0, 0.3, 0.1, 1.0))
    fps = 1.0 / options.publish_period
    meshcat.StartRecording(frames_per_second=fps, set_visualizations_while_recording=False)
    t = np.asarray(t, dtype=float)
    frames = np.arange(t[0], t[-1] + 1e-12, options.publish_period) if t.size else []
    for time in frames:
        i = min(int(np.searchsorted(t, time)), t.size - 1)
        context.SetTime(float(time))
        q_input.FixValue(pose_context, q[i])
        visualizer.ForcedPublish(visualizer_context)
        plant.SetPositions(plant_context, q[i])
        p_pad = plant.EvalBodyPoseInWorld(plant_context, pad).translation()
        _set_arrow(meshcat, p_pad, np.asarray(force[i], dtype=float), float(time))
    meshcat.StopRecording()
    meshcat.PublishRecording()
    path = Path(path)
    path.write_text(meshcat.StaticHtml())
    return path


def _set_arrow(meshcat, origin: np.ndarray, force: np.ndarray, time: float) -> None:
    """The arrow (a unit cylinder along its z, scaled to |f| / NEWTONS_PER_METER) from
    ``origin`` along ``force``; hidden below 0.1 N."""
    magnitude = float(np.linalg.norm(force))
    visible = magnitude > 0.1
    meshcat.SetProperty(ARROW_PATH, "visible", visible, time)
    if not visible:
        return
    length = magnitude / NEWTONS_PER_METER
    z = force / magnitude
    R = RotationMatrix.MakeFromOneVector(z, 2)
    meshcat.SetTransform(ARROW_PATH, RigidTransform(R, origin + 0.5 * length * z), time)
    meshcat.SetProperty(ARROW_PATH + "/shaft", "scale", [1.0, 1.0, length], time)
