"""The scene of a scenario, added to a MultibodyPlant before it is finalized: the arm of
``scenario.arm`` (mounted, its locked joints welded, its actuators added), then the
scenario's ``directives``.

Shared by the station (the simulated plant) and the controller's model of the arm, so
both see the same arm. With ``arm`` null, the directives are the whole scene, as in the
REDIESTRO scenarios.

What the station does to an arm (tjhic_drake.arms.ArmConfig):

1. parses its model file, made usable by Drake (tjhic_drake.arms.model_file), as the
   model instance ``station.robot_model``;
2. welds ``arm.base_link`` to the world at ``arm.base_pose``;
3. adds the eraser pad (models/eraser_pad) and welds its ``pad_mount`` frame to
   ``arm.mount_link`` at ``arm.mount_offset``: that weld is the wrist sensor;
4. replaces each of ``arm.locked_joints`` by a weld at the joint's default position
   (clamped to its limits);
5. when the arm has no actuators, adds one per remaining joint, its effort limit from
   ``arm.effort_limits`` or else the model file's.
"""

import functools

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    ModelInstanceIndex,
    PrismaticJoint,
    RevoluteJoint,
    WeldJoint,
)

from tjhic_drake.arms.arm_config import ArmConfig
from tjhic_drake.arms.model_file import effort_limits_in_file, locate, prepared_model
from tjhic_drake.errors import ConfigurationError, config_error, shorten
from tjhic_drake.models import MODELS_DIR, process_directives

#: The tool: the wrist sensor's tool side and the eraser pad.
PAD_FILE = MODELS_DIR / "eraser_pad" / "eraser_pad.sdf"
PAD_MODEL = "eraser_pad"


@functools.lru_cache(maxsize=1)
def pad_box_size() -> np.ndarray:
    """(w, l, h), m, of the eraser pad's compliant collision box (PAD_FILE): what the
    run's checks need of the pad before a station is built
    (tjhic_drake.run.checks.check_surface_carries_the_task)."""
    from pydrake.geometry import Box, SceneGraph

    plant, scene_graph = MultibodyPlant(0.0), SceneGraph()
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    (pad,) = Parser(plant).AddModels(str(PAD_FILE))
    (geometry,) = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("pad", pad))
    shape = scene_graph.model_inspector().GetShape(geometry)
    assert isinstance(shape, Box), "the pad's collision geometry is a box"
    return np.array(shape.size(), dtype=float)


def add_scene(plant: MultibodyPlant, parser: Parser, directives: list,
              arm: "ArmConfig | None", robot_model: str) -> None:
    """Adds the scene (module docstring) to ``plant`` (not finalized)."""
    if arm is not None:
        add_arm(plant, parser, arm, robot_model)
    process_directives(directives, plant, parser)


def add_arm(plant: MultibodyPlant, parser: Parser, arm: ArmConfig,
            robot_model: str) -> ModelInstanceIndex:
    """Steps 1-5 of the module docstring; the arm's model instance."""
    arm = arm.resolved()
    source = locate(arm.model, parser.package_map(), "arm.model")
    model_file = prepared_model(source, parser.package_map(), arm.keep_collision,
                                arm.locked_joints, "arm.model")
    robot = _parse_arm(parser, model_file, source, robot_model)
    base = _find_link(plant, robot, arm.base_link or _root_link(plant, robot),
                      "arm.base_link")
    _weld_base(plant, base, arm)
    (pad,) = parser.AddModels(str(PAD_FILE))
    plant.RenameModelInstance(pad, PAD_MODEL)
    plant.WeldFrames(_find_mount(plant, robot, arm.mount_link),
                     plant.GetFrameByName("pad_mount", pad),
                     arm.mount_offset.GetDeterministicValue())
    for i, name in enumerate(arm.locked_joints):
        _lock_joint(plant, robot, name, f"arm.locked_joints[{i}]")
    _actuate(plant, robot, arm, source)
    return robot


def _parse_arm(parser: Parser, model_file, source, robot_model: str) -> ModelInstanceIndex:
    try:
        instances = parser.AddModels(str(model_file))
    except RuntimeError as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise ConfigurationError("arm.model", shorten(
            f"arm.model = '{source}': Drake cannot parse it: "
            f"{first.replace(str(model_file), source.name)}", 400)) from None
    if len(instances) != 1:
        raise config_error("arm.model", str(source), f"holds {len(instances)} models; "
                           "give a file of one arm")
    parser.plant().RenameModelInstance(instances[0], robot_model)
    return instances[0]


def _welded_to_world(plant: MultibodyPlant, body) -> bool:
    """Whether the parser already welded ``body`` to the world (Drake's MJCF parser does
    so with every body under <worldbody> that has no joint: "world_welds_to_<body>")."""
    return any(plant.get_joint(j).child_body().index() == body.index()
               and plant.get_joint(j).parent_body().index() == plant.world_body().index()
               for j in plant.GetJointIndices())


def _weld_base(plant: MultibodyPlant, base, arm: ArmConfig) -> None:
    """The base link welded to the world at arm.base_pose, unless the model file did it
    (an MJCF arm): then its pose is the file's, and a base_pose is refused."""
    X_WB = arm.base_pose.GetDeterministicValue()
    if not _welded_to_world(plant, base):
        plant.WeldFrames(plant.world_frame(), base.body_frame(), X_WB)
        return
    if not X_WB.IsExactlyIdentity():
        raise config_error("arm.base_pose", "(a pose)", (
            f"cannot place {base.name()}: the model file already fixes it to the world (an "
            "MJCF body with no joint, which Drake's parser welds where the file puts "
            "it); leave base_pose out and set the pose in the file"))


def _root_link(plant: MultibodyPlant, robot: ModelInstanceIndex) -> str:
    """The name of the arm's one link that is no joint's child (a weld from the world,
    which the MJCF parser makes, does not count)."""
    world = plant.world_body().index()
    children = {plant.get_joint(j).child_body().index() for j in plant.GetJointIndices(robot)
                if plant.get_joint(j).parent_body().index() != world}
    roots = [plant.get_body(b).name() for b in plant.GetBodyIndices(robot)
             if b not in children]
    if len(roots) != 1:
        raise config_error("arm.base_link", "", f"must be given: the model has "
                           f"{len(roots)} root links ({', '.join(roots)})")
    return roots[0]


def _find_link(plant: MultibodyPlant, robot: ModelInstanceIndex, name: str, field: str):
    if name and plant.HasBodyNamed(name, robot):
        return plant.GetBodyByName(name, robot)
    names = sorted(plant.get_body(b).name() for b in plant.GetBodyIndices(robot))
    raise config_error(field, name, f"is no link of the arm; its links are "
                       f"{', '.join(names)}")


def _find_mount(plant: MultibodyPlant, robot: ModelInstanceIndex, name: str):
    """The frame ``name`` of the arm: a link's, or a frame of its model (REDIESTRO's
    ``flange``)."""
    if name and plant.HasBodyNamed(name, robot):
        return plant.GetBodyByName(name, robot).body_frame()
    if name and plant.HasFrameNamed(name, robot):
        return plant.GetFrameByName(name, robot)
    return _find_link(plant, robot, name, "arm.mount_link").body_frame()


def _lock_joint(plant: MultibodyPlant, robot: ModelInstanceIndex, name: str,
                field: str) -> None:
    if not plant.HasJointNamed(name, robot):
        names = sorted(plant.get_joint(j).name() for j in plant.GetJointIndices(robot)
                       if plant.get_joint(j).num_velocities() > 0)
        raise config_error(field, name, f"is no joint of the arm; its joints are "
                           f"{', '.join(names)}")
    joint = plant.GetJointByName(name, robot)
    if not isinstance(joint, (RevoluteJoint, PrismaticJoint)):
        raise config_error(field, name, f"is a {joint.type_name()} joint; only revolute "
                           "and prismatic joints can be locked")
    q = float(np.clip(joint.default_positions()[0], joint.position_lower_limits()[0],
                      joint.position_upper_limits()[0]))
    axis = joint.revolute_axis() if isinstance(joint, RevoluteJoint) else \
        joint.translation_axis()
    X_FM = (RigidTransform(AngleAxis(q, axis), np.zeros(3))
            if isinstance(joint, RevoluteJoint) else RigidTransform(q * axis))
    for actuator in _actuators(plant, robot):
        if actuator.joint().index() == joint.index():
            plant.RemoveJointActuator(actuator)
    parent, child = joint.frame_on_parent(), joint.frame_on_child()
    plant.RemoveJoint(joint)
    plant.AddJoint(WeldJoint(name, parent, child, X_FM))


def _actuators(plant: MultibodyPlant, robot: ModelInstanceIndex) -> list:
    """The arm's actuators (before Finalize, when the per-instance query is empty)."""
    return [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()
            if plant.get_joint_actuator(i).model_instance() == robot]


def _actuate(plant: MultibodyPlant, robot: ModelInstanceIndex, arm: ArmConfig,
             source) -> None:
    """Step 5: the effort limits of ``arm.effort_limits`` (or the model file's) on the
    arm's actuators, which are added, one per joint, if the model has none."""
    joints = [plant.get_joint(j) for j in plant.GetJointIndices(robot)
              if plant.get_joint(j).num_velocities() > 0]
    actuators = _actuators(plant, robot)
    if arm.effort_limits:
        if len(arm.effort_limits) != len(joints):
            raise config_error("arm.effort_limits", arm.effort_limits,
                               f"must have {len(joints)} entries, one per joint of the arm "
                               f"({', '.join(j.name() for j in joints)})")
        limits = dict(zip((j.name() for j in joints), arm.effort_limits))
    elif actuators:
        limits = {a.joint().name(): a.effort_limit() for a in actuators
                  if np.isfinite(a.effort_limit()) and a.effort_limit() > 0}
    else:
        limits = effort_limits_in_file(source)
    missing = [j.name() for j in joints if j.name() not in limits]
    if missing:
        raise config_error("arm.effort_limits", arm.effort_limits, f"must be given: the "
                           f"model gives no effort limit for {', '.join(missing)}; give "
                           f"{len(joints)} limits in N·m, one per joint")
    if actuators:
        for actuator in actuators:
            actuator.set_effort_limit(limits[actuator.joint().name()])
    else:
        for joint in joints:
            plant.AddJointActuator(f"{joint.name()}_actuator", joint, limits[joint.name()])
