"""The checks of a scenario that need the arm's model, made once it is parsed and before
anything is built or runs.

Loading a scenario has already checked every field on its own (tjhic_drake.run.scenario);
what is left needs the model: names of models, frames and bodies, joint counts (every
per-joint or per-task list has one entry per joint or task coordinate), joint limits,
the desired path against the arm's start and reach, and the rank of the augmented
Jacobian at the start. They run on the controller's model of the arm, which is built
from the same model directives as the station. Each failure is a ConfigurationError
naming the field.
"""

import math
import typing

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from tjhic_drake.arms.scene import pad_box_size
from tjhic_drake.controller import ArmModel
from tjhic_drake.controller.additional_tasks import FramePositionTask, PostureTask
from tjhic_drake.controller.atjcm import PAPER_GAINS
from tjhic_drake.controller.ctgm import facing_orientation
from tjhic_drake.controller.fkm import ForwardKinematicsModule
from tjhic_drake.arms.arm_config import MOUNT_TOLERANCE_DEG
from tjhic_drake.errors import ConfigurationError, config_error
from tjhic_drake.models import find_body, find_frame, find_model_instance, find_weld_joint
from tjhic_drake.station.contact_model import check_surface_carries
from tjhic_drake.station.surface_shapes import mesh_file, read_closed_obj
from tjhic_drake.task_space import TASK_DIM, pose_parts, rotation_log

if typing.TYPE_CHECKING:
    from tjhic_drake.run.scenario import Scenario

#: How far the first waypoint may be from the arm's start pose.
START_POSITION_TOLERANCE = 1e-3   # m
START_ORIENTATION_TOLERANCE = 1e-2  # rad
#: Smallest acceptable σ_min of the augmented Jacobian at the start.
MIN_START_SIGMA = 1e-3


def check_scenario_against_arm(scenario: "Scenario", arm: ArmModel,
                               R_WC: RotationMatrix = RotationMatrix()) -> None:
    """Every model-dependent rule of the module docstring, for the task frame R_WC;
    raises ConfigurationError."""
    check_surface_carries_the_task(scenario)
    n = _check_arm(scenario, arm)
    q0 = _check_initial_position(scenario, arm, n)
    _check_per_joint_lists(scenario, arm, n)
    _check_mount(scenario, arm, q0, R_WC)
    _check_start(scenario, arm, q0, R_WC)


def check_joint_lists(scenario: "Scenario", arm: ArmModel) -> None:
    """The per-joint lists alone (K_p, sigma, K_v, the task damping, the additional
    tasks' joints and frames) against ``arm``'s joints: what a study checks of each
    point before any runs (tjhic_drake.studies.study_config), with one model per arm."""
    _check_per_joint_lists(scenario, arm, arm.num_joints)


def check_surface_carries_the_task(scenario: "Scenario") -> None:
    """The pad on the scenario's surface carries the task's largest |F_d| (the force
    profile's, or F_d) within the range of its force law
    (station.contact_model.check_surface_carries: the compliant side, pad or surface
    layer, no deeper than 80 % of its half thickness); a ConfigurationError on the
    stiffness field otherwise. A rule between the station's surface and the run's task,
    so it is checked here, not by make_station."""
    largest = scenario.task.max_force_between(0.0, np.inf, scenario.desired_force)
    check_surface_carries(scenario.surface, pad_box_size(), largest)


def _check_arm(scenario: "Scenario", arm: ArmModel) -> int:
    plant, station = arm.plant, scenario.station
    robot = find_model_instance(plant, station.robot_model, "station.robot_model")
    n = plant.num_velocities(robot)
    if plant.num_velocities() != n:
        raise config_error("directives", station.robot_model,
                           f"the scene has {plant.num_velocities()} degrees of freedom but "
                           f"the arm only {n}: weld every other model (the tool, the table)")
    if plant.num_positions() != n:
        raise config_error("station.robot_model", station.robot_model,
                           "must be welded to the world: its base is floating "
                           f"({plant.num_positions()} positions, {n} velocities); add an "
                           "add_weld directive from world to its base link")
    if n < TASK_DIM:
        raise config_error("station.robot_model", station.robot_model,
                           f"has {n} joints: the task space has 6 coordinates, so TJ-HIC "
                           "needs an arm with n >= 6")
    B = plant.MakeActuationMatrix()
    if B.shape != (n, n) or not np.array_equal(B, np.eye(n)):
        raise config_error("station.robot_model", station.robot_model,
                           f"must have one actuator per joint, in joint order ({B.shape[1]} "
                           f"actuators for {n} joints)")
    for field in ("pad_body", "table_body"):
        find_body(plant, getattr(station, field), f"station.{field}")
    sensor_frame = find_frame(plant, station.sensor_child_frame, "station.sensor_child_frame")
    tool = find_weld_joint(plant, sensor_frame).child_body()
    if arm.end_effector_frame.body().index() != tool.index():
        raise config_error("station.end_effector_frame", station.end_effector_frame,
                           f"must be on the tool the wrist sensor carries ("
                           f"'{tool.scoped_name().get_full()}')")
    return n


def _check_initial_position(scenario: "Scenario", arm: ArmModel, n: int) -> np.ndarray:
    plant = arm.plant
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    given = bool(scenario.initial_position)
    q0 = (np.asarray(scenario.initial_position, dtype=float) if given
          else plant.GetDefaultPositions())
    if q0.shape != (n,):
        raise config_error("initial_position", scenario.initial_position,
                           f"must be {n} finite joint angles in rad (one per joint of "
                           f"'{scenario.station.robot_model}')")
    outside = np.flatnonzero((q0 < lower) | (q0 > upper))
    if outside.size:
        j = int(outside[0])
        raise config_error("initial_position", scenario.initial_position,
                           f"joint {j + 1} is at {q0[j]:.4f} rad, outside its limits "
                           f"[{lower[j]:.4f}, {upper[j]:.4f}] rad")
    if scenario.watchdog.enabled:
        # a start on a limit: the watchdog would stop the run at t = 0
        tolerance = scenario.watchdog.joint_limit_tolerance
        at = np.flatnonzero((q0 <= lower + tolerance) | (q0 >= upper - tolerance))
        if at.size:
            j = int(at[0])
            where = "has" if given else "is empty, so the model's default posture, which has"
            raise config_error(
                "initial_position", scenario.initial_position,
                f"{where} joint {j + 1} at {q0[j]:.4f} rad, on its limit "
                f"[{lower[j]:.4f}, {upper[j]:.4f}] rad (within "
                f"watchdog.joint_limit_tolerance = {tolerance:g}): the watchdog would "
                "stop the run at t = 0; start away from the limits "
                "(scripts/find_start_posture.py)")
    return q0


def check_additional_task_count(scenario: "Scenario", n: int) -> None:
    """controller.additional_tasks holds n − 6 tasks for an n-joint arm (eq. 11); a
    ConfigurationError naming the field otherwise (scripts/find_start_posture.py checks
    it too)."""
    tasks = scenario.controller.additional_tasks
    if len(tasks) != n - TASK_DIM:
        example = ", ".join(["!PostureTask {joint: J, target: 0.0}"] * (n - TASK_DIM))
        raise config_error(
            "controller.additional_tasks", tasks,
            f"must hold n − 6 = {n - TASK_DIM} task(s) for this {n}-joint arm so that the "
            "augmented Jacobian is square (eq. 11)" + (
                f": name the redundant joint(s), e.g. [{example}] (J a joint number; "
                "REDIESTRO's scenarios hold q2 = 0)" if n > TASK_DIM else ": set []"))


def _check_per_joint_lists(scenario: "Scenario", arm: ArmModel, n: int) -> None:
    controller = scenario.controller
    tasks = controller.additional_tasks
    check_additional_task_count(scenario, n)
    for i, task in enumerate(tasks):
        field = f"controller.additional_tasks[{i}]"
        if isinstance(task, PostureTask) and not 1 <= task.joint <= n:
            raise config_error(f"{field}.joint", task.joint,
                               f"must be a joint number from 1 to {n}")
        if isinstance(task, FramePositionTask):
            find_frame(arm.plant, task.frame, f"{field}.frame")
    for name in ("K_p", "sigma", "K_v"):
        value = getattr(controller.atjcm, name)
        if value and len(value) != n:
            what = ("one per joint" if name == "K_v" else
                    f"x y z, three orientation, then {n - TASK_DIM} additional task(s)")
            raise config_error(f"controller.atjcm.{name}", value,
                               f"must have {n} entries ({what}), or be empty")
    share = controller.atjcm.joint_damping_compensation
    if len(share) not in (0, 1, n):
        raise config_error("controller.atjcm.joint_damping_compensation", share,
                           f"must have 1 entry (every joint) or {n} (one per joint), or "
                           "be empty (the gain rule's, with gains: derived)")
    damping = controller.atjcm.task_damping
    if damping and len(damping) != n:
        raise config_error("controller.atjcm.task_damping", damping,
                           f"must be empty or have {n} entries (x y z, three orientation, "
                           f"then {n - TASK_DIM} additional task(s))")
    matrix = controller.atjcm.task_damping_matrix
    if matrix and len(matrix) != n:
        raise config_error("controller.atjcm.task_damping_matrix", f"{len(matrix)} rows",
                           f"must be {n} x {n} (x y z, three orientation, then "
                           f"{n - TASK_DIM} additional task(s)), or empty")
    rule = controller.gain_rule
    for name in ("stiffness", "force_bound", "stiffness_priority"):
        value = getattr(rule, name)
        if value and len(value) != n:
            raise config_error(f"controller.gain_rule.{name}", value,
                               f"must have {n} entries (x y z, three orientation, then "
                               f"{n - TASK_DIM} additional task(s)), or be empty")
    if controller.gains == "explicit" and n != len(PAPER_GAINS["K_p"]):
        missing = [name for name in PAPER_GAINS if not getattr(controller.atjcm, name)]
        if missing:
            raise config_error(f"controller.atjcm.{missing[0]}", [],
                               f"is empty, and with controller.gains: explicit the "
                               f"paper's gains fill it only for a 7-joint arm (this one "
                               f"has {n}): give it, or set controller.gains: derived")
    per_joint = (("hardware.safety", scenario.hardware.safety,
                  ("torque_limit", "velocity_limit"), f"have {n} entries"),
                 ("station.joint_friction", scenario.station.joint_friction,
                  ("coulomb", "viscous"), f"{n} numbers >= 0"))
    for where, section, names, what in per_joint:
        for name in names:
            value = getattr(section, name)
            if value and len(value) != n:
                raise config_error(f"{where}.{name}", value,
                                   f"must be empty or {what}, one per joint")


def flange_axis(plant, context, tool_frame) -> "np.ndarray | None":
    """The unit axis, in ``tool_frame``, of the last joint that moves the tool (the
    flange's axis: a revolute joint's axis or a prismatic joint's direction), signed to
    point out of the wrist: from that joint towards the tool, or, where the tool sits
    beside the axis rather than along it (less than 1 mm along it: the Unitree Z1's pad
    on link06), away from the joint before it. None where neither tells a side. The
    tool is rigidly attached past that joint, so the axis in its frame, and each
    distance along it, do not depend on the posture."""
    parent_joint = {plant.get_joint(j).child_body().index(): plant.get_joint(j)
                    for j in plant.GetJointIndices()}

    def moving_joint_above(body):
        while body.index() in parent_joint:
            joint = parent_joint[body.index()]
            if joint.num_velocities() > 0:
                return joint
            body = joint.parent_body()
        return None

    joint = moving_joint_above(tool_frame.body())
    if joint is None:
        return None
    if joint.type_name() == "revolute":
        axis_F = joint.revolute_axis()
    elif joint.type_name() == "prismatic":
        axis_F = joint.translation_axis()
    else:
        return None
    X_EF = plant.CalcRelativeTransform(context, tool_frame, joint.frame_on_child())
    axis = X_EF.rotation() @ np.asarray(axis_F, dtype=float)
    axis /= np.linalg.norm(axis)
    along = float(axis @ -X_EF.translation())   # the joint → tool vector, along the axis
    if abs(along) < 1e-3:
        before = moving_joint_above(joint.parent_body())
        if before is None:
            return None
        p_before = plant.CalcRelativeTransform(context, tool_frame,
                                               before.frame_on_child()).translation()
        along = float(axis @ (X_EF.translation() - p_before))   # previous → last joint
        if abs(along) < 1e-3:
            return None
    return axis * np.sign(along)


def _mount_fix_rpy(scenario: "Scenario", arm: ArmModel, context, d_E: np.ndarray) -> str:
    """The arm.mount_offset (YAML) whose rotation turns the pad's z axis onto ``d_E``
    (a unit vector in E) by the smallest rotation, its translation kept."""
    plant, E = arm.plant, arm.end_effector_frame
    # in E: the smallest turn of E's z onto d_E (the CTGM's own, onto −n = d_E)
    R_fix = facing_orientation(RotationMatrix(), -np.asarray(d_E, dtype=float))
    M = find_frame(plant, scenario.station.sensor_child_frame, "station.sensor_child_frame")
    R_ME = plant.CalcRelativeTransform(context, M, E).rotation()
    offset = (scenario.arm.mount_offset.GetDeterministicValue() if scenario.arm
              else RigidTransform())
    R_LM = offset.rotation() @ R_ME @ R_fix @ R_ME.inverse()
    rpy = np.round(np.degrees(RollPitchYaw(R_LM).vector()), 1) + 0.0
    p = np.round(offset.translation(), 4) + 0.0
    where = f"translation: {p.tolist()}, " if p.any() else ""
    return f"arm: {{mount_offset: {{{where}rotation: !Rpy {{deg: {rpy.tolist()}}}}}}}"


def check_pad_mount(scenario: "Scenario", arm: ArmModel) -> None:
    """A pad mounted the wrong way round, whatever the posture: its z axis (its face's
    normal, out of the arm) must be within ArmConfig.mount_tolerance_deg of the flange's
    axis (flange_axis): a tool points out along the wrist's last axis, and a frame whose
    z is sideways there (a gripper's end-effector frame with its x along the fingers)
    puts the pad on the wrist's side. The ConfigurationError says by how much and which
    arm.mount_offset fixes it. scripts/find_start_posture.py checks it too."""
    plant, E = arm.plant, arm.end_effector_frame
    context = plant.CreateDefaultContext()
    d_E = flange_axis(plant, context, E)
    if d_E is None:
        return
    tolerance = _mount_tolerance(scenario)
    angle = np.degrees(np.arccos(np.clip(d_E[2], -1.0, 1.0)))
    if angle > tolerance:
        field = "arm.mount_offset" if scenario.arm else "directives"
        raise ConfigurationError(field, (
            f"{field}: the pad's face points {angle:.0f} deg from the flange's axis "
            f"(the wrist's last joint, out to the tool; arm.mount_tolerance_deg "
            f"{tolerance:g}), so it would sit on the wrist's side: "
            f"{_how_to_turn(scenario)} {_mount_fix_rpy(scenario, arm, context, d_E)}, or "
            "raise arm.mount_tolerance_deg for a pad meant to be at an angle"))


def _mount_tolerance(scenario: "Scenario") -> float:
    return scenario.arm.mount_tolerance_deg if scenario.arm else MOUNT_TOLERANCE_DEG


def _how_to_turn(scenario: "Scenario") -> str:
    return ("set" if scenario.arm else
            f"turn the add_weld of {scenario.station.sensor_child_frame} as")


def _check_mount(scenario: "Scenario", arm: ArmModel, q0: np.ndarray,
                 R_WC: RotationMatrix) -> None:
    """check_pad_mount, and with task.face_surface off (the pad then keeps its start
    orientation) the pad's face within ArmConfig.mount_tolerance_deg of the surface's
    inward normal at the start posture (ConfigurationError on initial_position)."""
    check_pad_mount(scenario, arm)
    if scenario.task.face_surface:
        return
    plant, E = arm.plant, arm.end_effector_frame
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q0)
    n_W = R_WC @ np.asarray(scenario.task.force_direction, dtype=float)
    R_WE = plant.CalcRelativeTransform(context, plant.world_frame(), E).rotation()
    d_E = R_WE.inverse() @ -n_W
    angle = np.degrees(np.arccos(np.clip(d_E[2], -1.0, 1.0)))
    tolerance = _mount_tolerance(scenario)
    if angle > tolerance:
        raise ConfigurationError("initial_position", (
            f"initial_position: the pad's face points {angle:.0f} deg from the surface "
            f"at the start (arm.mount_tolerance_deg {tolerance:g}) and task.face_surface "
            f"is false, so it would press edge-first: start facing the surface "
            f"(scripts/find_start_posture.py), set task.face_surface: true, or, for a "
            f"pad mounted wrong, {_how_to_turn(scenario)} "
            f"{_mount_fix_rpy(scenario, arm, context, d_E)}"))


def _check_start(scenario: "Scenario", arm: ArmModel, q0: np.ndarray, R_WC: RotationMatrix) -> None:
    """The first waypoint must be the arm's start pose (the paper's warning, §II.1.2);
    every waypoint must be within the arm's reach; the augmented Jacobian must have full
    rank at the start; when the pad must turn to face the surface, no waypoint may come
    while it turns."""
    plant = arm.plant
    n = plant.num_velocities()
    fkm = ForwardKinematicsModule(plant, arm.end_effector_frame,
                                  scenario.controller.additional_tasks)
    fkm_context = fkm.CreateDefaultContext()
    fkm.GetInputPort("state").FixValue(fkm_context, np.concatenate((q0, np.zeros(n))))
    p_start, R_start = pose_parts(fkm.GetOutputPort("X").Eval(fkm_context))
    sigma = fkm.GetOutputPort("sigma_min").Eval(fkm_context)[0]
    if sigma < MIN_START_SIGMA:
        raise config_error(
            "controller.additional_tasks", scenario.controller.additional_tasks,
            f"make the augmented Jacobian [J_e; J_c] singular at the start posture "
            f"(σ_min = {sigma:.2e} < {MIN_START_SIGMA}): configuration control needs it "
            "full rank (eq. 11); choose another task or another initial_position")
    first = scenario.task.waypoints[0]
    if first.position is not None:
        gap = np.linalg.norm(np.asarray(first.position) - p_start)
        if gap > START_POSITION_TOLERANCE:
            raise config_error(
                "task.waypoints[0].position", first.position,
                f"is {1000 * gap:.1f} mm from where the arm starts "
                f"({np.round(p_start, 4).tolist()} m, the forward kinematics of "
                "initial_position): the arm would jump at start (paper §II.1.2). Leave "
                "position out of the first waypoint to start where the arm is")
    if first.rpy_deg is not None:
        R = RotationMatrix(RollPitchYaw(np.radians(first.rpy_deg))).matrix()
        angle = np.linalg.norm(rotation_log(R @ R_start.T))
        if angle > START_ORIENTATION_TOLERANCE:
            rpy = np.degrees(RollPitchYaw(RotationMatrix(R_start)).vector())
            raise config_error(
                "task.waypoints[0].rpy_deg", first.rpy_deg,
                f"is {angle:.3f} rad from the arm's start orientation (rpy "
                f"{np.round(rpy, 2).tolist()} deg): the arm would jump at start. Leave "
                "rpy_deg out of the first waypoint to start where the arm is")
    task = scenario.task
    n_W = R_WC @ np.asarray(task.force_direction, dtype=float)
    R_WE = RotationMatrix(R_start)
    if task.face_surface and facing_orientation(R_WE, n_W) is not R_WE:
        for i, w in enumerate(task.waypoints[1:], start=1):
            if w.time < task.align_time:
                raise config_error(
                    f"task.waypoints[{i}].time", w.time,
                    f"comes before task.align_time = {task.align_time} s, while the pad "
                    "turns to face the surface (it does not at the start): move the "
                    "waypoint later, shorten align_time, or set task.face_surface: false")
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q0)
    # p_WE of each waypoint (its position, or the start plus its offset in C)
    points = [np.asarray(w.position, dtype=float) if w.position is not None
              else p_start + R_WC @ np.asarray(w.offset, dtype=float)
              for w in task.waypoints]
    _check_surface_under_the_path(scenario, plant, context, points)
    coverage = None
    if task.coverage() is not None:
        from tjhic_drake.controller.coverage_path import plan_coverage
        from tjhic_drake.surface_geometry import SurfaceGeometry

        geometry = SurfaceGeometry.from_scenario(scenario, plant)
        coverage = plan_coverage(task.coverage(), geometry, task.align_time)
    sphere = reach_sphere(plant, context, arm.end_effector_frame)
    if sphere is None:
        if coverage is not None:
            _check_coverage_ends_in_the_run(scenario, coverage)
        return
    centre, radius = sphere
    for i, (w, p) in enumerate(zip(task.waypoints, points)):
        distance = np.linalg.norm(p - centre)
        if distance > radius:
            raise config_error(
                f"task.waypoints[{i}]", {k: v for k, v in vars(w).items() if v is not None},
                f"puts the end-effector at {np.round(p, 3).tolist()} m, "
                f"{distance:.3f} m from the arm's first joint: beyond its reach "
                f"({radius:.3f} m at most)")
    if coverage is not None:
        _check_coverage_in_reach(scenario, geometry, coverage, centre, radius)
        _check_coverage_ends_in_the_run(scenario, coverage)


def _check_coverage_ends_in_the_run(scenario, coverage) -> None:
    """A coverage path that ends after the run does (simulation_duration) is refused:
    the run would stop part-way, or before it starts, and its metrics would judge
    what did run."""
    task = scenario.task
    if coverage.end_time > scenario.simulation_duration:
        raise config_error(
            "simulation_duration", scenario.simulation_duration,
            f"ends the run before the {task.path} does (it runs "
            f"{task.coverage().start_time:g}-{coverage.end_time:.1f} s at "
            f"task.{task.path}.speed = {task.coverage().speed:g} m/s): set it to at "
            f"least {math.ceil(coverage.end_time + 1.0):g} s, or make the path "
            "shorter or faster")


def _check_coverage_in_reach(scenario, geometry, coverage, centre, radius) -> None:
    """Every point of a coverage path (task.raster or task.spiral, on the surface
    placed as the station places it, and the hover point above its start) within the
    arm's reach sphere, or a ConfigurationError naming its center (its size or
    radius, or its hover, when the center itself is within reach)."""
    task = scenario.task
    c, name = task.coverage(), f"task.{task.path}"
    hover_point = coverage.positions[0]
    (_, points), = coverage.pieces.values()
    distance = np.linalg.norm(points - centre, axis=1)
    far = int(np.argmax(distance))
    if distance[far] > radius:
        middle = geometry.points([c.center[0]], [c.center[1]])[0][0]
        inside = np.linalg.norm(middle - centre) <= radius
        field, value = ((f"{name}.{c.EXTENT}", getattr(c, c.EXTENT)) if inside
                        else (f"{name}.center", c.center))
        raise config_error(
            field, value,
            f"puts the {task.path}'s point {np.round(points[far], 3).tolist()} m "
            f"{distance[far]:.3f} m from the arm's first joint: beyond its reach "
            f"({radius:.3f} m at most); move it (or the surface) nearer, or make "
            "it smaller")
    if np.linalg.norm(hover_point - centre) > radius:
        raise config_error(
            f"{name}.hover", c.hover,
            f"puts the point above the {task.path}'s start "
            f"{np.round(hover_point, 3).tolist()} m "
            f"{np.linalg.norm(hover_point - centre):.3f} m from the arm's first joint: "
            f"beyond its reach ({radius:.3f} m at most); make it smaller (e.g. 0.05)")


def _check_surface_under_the_path(scenario: "Scenario", plant, context,
                                  points: list) -> None:
    """With a surface the station builds itself (a compliant layer, a sphere, a
    cylinder, a mesh: the table's own geometry is then out of the pad's contact), the
    pad must have it under its face at every waypoint (``points``: their p_WE; the
    path is straight between them, so the waypoints bound it), its sides along the
    surface's x and y:

    * a layer: the pad's face within ``surface.layer_size``;
    * a sphere: its crown under the face (with the constant task frame the pad presses
      the crown; the moving one, task.frame surface_normal, turns the pad to face it
      anywhere);
    * a cylinder: its crown line under the face (with the constant task frame), and
      the face along the axis within its length;
    * a mesh: the face's centre within the mesh's extent in x and y.

    The surface frame is the table body's, placed as the station places it
    (surface.height_offset, tilt_deg)."""
    surface = scenario.surface
    if surface.compliant == "pad" and surface.shape == "plane":
        return
    X_TW = surface.placed_pose(find_body(plant, scenario.station.table_body,
                                         "station.table_body").EvalPoseInWorld(context)
                               ).inverse()
    half = pad_box_size()[:2] / 2
    mesh_extent = None
    if surface.shape == "mesh":         # its vertices' x, y on the table, read once
        xy = read_closed_obj(mesh_file(surface))[:, :2] * surface.mesh_scale
        mesh_extent = (xy.min(axis=0) + surface.crown, xy.max(axis=0) + surface.crown)
    for i, p_W in enumerate(points):
        x, y = (X_TW @ p_W)[:2]
        where = (f"task.waypoints[{i}] puts the pad's centre at ({x:.3f}, {y:.3f}) m of "
                 "the surface frame")
        problem = _off_the_surface(surface, x, y, half, mesh_extent,
                                   scenario.task.frame == "surface_normal")
        if problem:
            field, what = problem
            raise config_error(field, getattr(surface, field.split(".")[1]),
                               f"{what}: {where}; the pad would press nothing there "
                               "(move the surface, or the path)")


def _off_the_surface(surface, x: float, y: float, half: np.ndarray, mesh_extent=None,
                     follows_normal: bool = False):
    """(field, what is wrong) when the pad's face at (x, y) of the surface frame does
    not have the surface under it, or None (_check_surface_under_the_path;
    ``mesh_extent``: a mesh's (low, high) x, y on the table; ``follows_normal``: the
    moving task frame turns the pad to face a sphere or a cylinder anywhere, so the
    crown need not be under it)."""
    if surface.shape == "plane":
        size = np.asarray(surface.layer_size) / 2
        if abs(x) + half[0] > size[0] or abs(y) + half[1] > size[1]:
            return ("surface.layer_size", f"the pad's face (±{half[0]:g}, ±{half[1]:g} m) "
                    f"leaves the compliant layer (±{size[0]:g}, ±{size[1]:g} m)")
        return None
    dx, dy = x - surface.crown[0], y - surface.crown[1]
    if surface.shape == "sphere" and not follows_normal and (
            abs(dx) > half[0] or abs(dy) > half[1]):
        return ("surface.crown", "the sphere's crown is not under the pad's face (the "
                "task frame is constant, so the pad presses the crown)")
    if surface.shape == "cylinder":
        across, along = (dy, dx) if surface.cylinder_axis == "x" else (dx, dy)
        half_across, half_along = (half[1], half[0]) if surface.cylinder_axis == "x" \
            else (half[0], half[1])
        if abs(across) > half_across and not follows_normal:
            return ("surface.crown", "the cylinder's crown line is not under the pad's "
                    "face")
        if abs(along) + half_along > surface.cylinder_length / 2:
            return ("surface.cylinder_length", "the pad's face runs past the cylinder's "
                    "end")
    if surface.shape == "mesh":
        low, high = mesh_extent
        if not (low[0] <= x <= high[0] and low[1] <= y <= high[1]):
            return ("surface.crown", f"the mesh spans x {low[0]:.3f}..{high[0]:.3f}, y "
                    f"{low[1]:.3f}..{high[1]:.3f} m, not the pad's centre")
    return None


def reach_sphere(plant, context, tool_frame) -> "tuple[np.ndarray, float] | None":
    """(centre, radius) of a sphere the tool point can never leave, for any chain of
    revolute joints on a fixed base: centred on the origin of the first joint (on its
    axis, so fixed), radius the sum of the distances between the origins of the
    following joints and the tool point, which the links keep fixed (the triangle
    inequality). None for a chain with another kind of joint (a prismatic one changes
    those distances). Centred on the second joint instead, it held only where that joint
    sits on the first one's axis (not on a UR's offset shoulder)."""
    joints = [plant.get_joint(i) for i in plant.GetJointIndices()
              if plant.get_joint(i).num_velocities() > 0]
    if any(j.type_name() != "revolute" for j in joints):
        return None
    points = [j.frame_on_child().CalcPoseInWorld(context).translation() for j in joints]
    points.append(tool_frame.CalcPoseInWorld(context).translation())
    radius = sum(np.linalg.norm(b - a) for a, b in zip(points, points[1:]))
    return points[0], float(radius)
