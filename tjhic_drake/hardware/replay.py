"""The recording of a hardware-path run, drawn after it from its log: the scene (the arm,
its pad, the table) at the logged joint positions q(t), and the logged force as the
simulation's recording draws it (tjhic_drake.run.force_arrow: an arrow from the pad's
face, 100 N per metre, into the table and drawn over it, with its legend).

The loop itself draws nothing (a Meshcat frame costs milliseconds, the control period
is one): the controller records what it measured (q from the status, the sensor's F_e),
the served station what was true (its plant's q and the pad's contact force). The file
is self-contained, as a simulation run's recording.html is (Meshcat.StaticHtml).
"""

import typing

from pathlib import Path

import numpy as np
from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.geometry import SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from tjhic_drake.arms import add_scene
from tjhic_drake.models import find_frame, make_parser
from tjhic_drake.run.force_arrow import add_arrow, draw_arrow, with_legend
from tjhic_drake.run.visualization import release_meshcat, scene_meshcat
from tjhic_drake.station.make_station import placed_table_directives

if typing.TYPE_CHECKING:
    from tjhic_drake.run.scenario import Scenario


def write_replay(scenario: "Scenario", t: np.ndarray, q: np.ndarray, force: np.ndarray,
                 path: "str | Path") -> Path:
    """Writes ``path``, the recording of ``scenario``'s scene at the positions ``q``
    (samples × joints, at times ``t``) with the force ``force`` (samples × 3, N, in W)
    drawn from the pad; frames at scenario.visualization.publish_period."""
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
    meshcat = scene_meshcat(plant, options.port)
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
    face = find_frame(plant, scenario.station.end_effector_frame, "station.end_effector_frame")
    add_arrow(meshcat)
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
        p_face = face.CalcPoseInWorld(plant_context).translation()
        draw_arrow(meshcat, p_face, np.asarray(force[i], dtype=float), float(time))
    meshcat.StopRecording()
    meshcat.PublishRecording()
    path = Path(path)
    path.write_text(with_legend(meshcat.StaticHtml()))
    release_meshcat(meshcat, options.port)
    return path
