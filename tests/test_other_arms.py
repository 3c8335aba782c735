"""TJ-HIC on arms that are not REDIESTRO: the Franka Panda (7 joints) and the UR5 (6),
from example-robot-data's published models (the "arms" extra, which the README's test
command installs), mounted by the station as the scenario says (tjhic_drake/arms).

The mounting is checked against MultibodyPlant calls and the model files' own numbers
(read here with an XML parser); the runs against the issue's targets and the physics
(the wrist sensor's reading is the contact force at equilibrium).
"""

import io
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from pydrake.geometry import Role
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.tree import JacobianWrtVariable

from tjhic_drake.arms.arm_config import SHIPPED_ARMS
from tjhic_drake.controller_slot import make_tjhic_controller
from tjhic_drake.controller.fkm import ForwardKinematicsModule
from tjhic_drake.models import example_robot_data_dir
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import execute_run, task_frame
from tjhic_drake.run.gains import resolve_gains
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.run.signal_log import load_log
from tjhic_drake.station import make_station

MAIN_FILE = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"
SLIDE_FILE = DIAGRAMS_DIR / "experiment_surface_cleaning.scenario.yaml"
QUIET = "visualization: {enabled: false}"
ARMS = ("panda", "ur5")
JOINTS = {"panda": 7, "ur5": 6}


def urdf_effort_limits(arm: str) -> list:
    """The effort limits of the arm's revolute joints, in file order, as its URDF writes
    them."""
    path = example_robot_data_dir() / SHIPPED_ARMS[arm].file.split(
        "example-robot-data/", 1)[1]
    root = ET.parse(path).getroot()
    return [float(j.find("limit").get("effort")) for j in root.iter("joint")
            if j.get("type") == "revolute"]


@pytest.mark.parametrize("arm", ARMS)
def test_the_station_mounts_the_arm_as_the_scenario_says(arm):
    """Base at arm.base_pose, the pad's mount at mount_link · mount_offset, the locked
    joints welded (n = 7 and 6 controlled joints), one actuator per joint with the URDF's
    effort limit, no collision geometry on the arm but its visual meshes kept."""
    X_WB = RigidTransform(RollPitchYaw(0.0, 0.0, np.radians(30)), [0.1, -0.2, 0.05])
    X_LM = RigidTransform(RollPitchYaw(0.0, 0.0, np.radians(45)), [0.0, 0.0, 0.01])
    text = ("{arm: {base_pose: {translation: [0.1, -0.2, 0.05], rotation: !Rpy "
            "{deg: [0, 0, 30]}}, mount_offset: {translation: [0, 0, 0.01], rotation: "
            "!Rpy {deg: [0, 0, 45]}}}, " + QUIET + "}")
    scenario = load_scenario(MAIN_FILE, arm, text)
    station = make_station(scenario.station_scenario())
    plant = station.GetSubsystemByName("plant")
    context = plant.CreateDefaultContext()
    robot = plant.GetModelInstanceByName(arm)
    preset = SHIPPED_ARMS[arm]
    base = plant.GetBodyByName(preset.base_link, robot)
    assert plant.EvalBodyPoseInWorld(context, base).IsNearlyEqualTo(X_WB, 1e-12)
    plant.SetPositions(context, robot, np.random.default_rng(0).uniform(
        -1, 1, JOINTS[arm]))
    X_WL = plant.GetBodyByName(preset.mount_link, robot).body_frame().CalcPoseInWorld(
        context)
    X_WM = plant.GetFrameByName("pad_mount").CalcPoseInWorld(context)
    assert X_WM.IsNearlyEqualTo(X_WL @ X_LM, 1e-12)
    assert plant.num_velocities(robot) == plant.num_positions(robot) == JOINTS[arm]
    assert plant.num_velocities() == JOINTS[arm]          # everything else welded
    for name in preset.locked_joints:
        assert plant.GetJointByName(name, robot).num_velocities() == 0
    limits = [plant.get_joint_actuator(i).effort_limit()
              for i in plant.GetJointActuatorIndices(robot)]
    assert limits == urdf_effort_limits(arm)
    np.testing.assert_array_equal(plant.MakeActuationMatrix(), np.eye(JOINTS[arm]))
    inspector = station.GetSubsystemByName("scene_graph").model_inspector()
    arm_bodies = [plant.get_body(b) for b in plant.GetBodyIndices(robot)]
    proximity = sum(len(plant.GetCollisionGeometriesForBody(b)) for b in arm_bodies)
    visual = sum(len(inspector.GetGeometries(plant.GetBodyFrameIdOrThrow(b.index()),
                                             Role.kIllustration)) for b in arm_bodies)
    assert proximity == 0
    assert visual >= JOINTS[arm]


def test_a_six_joint_arm_has_no_additional_task():
    """On the UR5, r = 0: the FKM's z and the CTGM's z_d are empty, and the augmented
    Jacobian is J_e itself, MultibodyPlant's Jacobian of E in the paper's [v; ω] order."""
    scenario = load_scenario(MAIN_FILE, "ur5", "{" + QUIET + "}")
    arm = scenario.arm_model()
    assert scenario.controller.additional_tasks == []
    fkm = ForwardKinematicsModule(arm.plant, arm.end_effector_frame, [])
    fkm_context = fkm.CreateDefaultContext()
    q = np.array(scenario.initial_position) + np.random.default_rng(1).uniform(-0.3, 0.3, 6)
    fkm.GetInputPort("state").FixValue(fkm_context, np.concatenate((q, np.zeros(6))))
    assert fkm.GetOutputPort("z").Eval(fkm_context).shape == (0,)
    J_aug = fkm.GetOutputPort("kinematics").Eval(fkm_context).J_aug
    context = arm.plant.CreateDefaultContext()
    arm.plant.SetPositions(context, q)
    J_V = arm.plant.CalcJacobianSpatialVelocity(
        context, JacobianWrtVariable.kV, arm.end_effector_frame, np.zeros(3),
        arm.plant.world_frame(), arm.plant.world_frame())
    np.testing.assert_allclose(J_aug, np.vstack((J_V[3:], J_V[:3])), atol=1e-12)
    config = resolve_gains(scenario, arm, task_frame(scenario, arm)).controller
    controller = make_tjhic_controller(arm, config, scenario.task, scenario.desired_force)
    assert controller.GetOutputPort("z_d").size() == 0
    assert controller.GetOutputPort("z").size() == 0
    assert controller.GetOutputPort("actuation").size() == 6


# (file, scenario name, overrides): the main task shortened to 10 s (contact near 3.9 s);
# the slide shortened to its first segment at twice the paper's speed (0.15 m in 15 s).
RUNS = {
    ("main", arm): (MAIN_FILE, arm, "{simulation_duration: 10.0, " + QUIET + "}")
    for arm in ARMS
} | {
    ("slide", arm): (SLIDE_FILE, arm,
                     "{simulation_duration: 24.0, task: {waypoints: [{time: 0.0}, "
                     "{time: 7.0}, {time: 22.0, offset: [0.0, 0.15, 0.0]}]}, "
                     + QUIET + "}")
    for arm in ARMS
}
_DONE = {}


def _run(key, tmp_path_factory):
    """RUNS[key], run once per test session: (key, scenario, metrics, log)."""
    if key not in _DONE:
        file, name, text = RUNS[key]
        scenario = load_scenario(file, name, text)
        out = tmp_path_factory.mktemp("-".join(key))
        metrics = execute_run(scenario, out, progress=False, stream=io.StringIO())
        log, _ = load_log(out / "log.npz")
        _DONE[key] = key, scenario, metrics, log
    return _DONE[key]


@pytest.fixture(scope="module", params=sorted(RUNS), ids=lambda k: f"{k[0]}-{k[1]}")
def run(request, tmp_path_factory):
    return _run(request.param, tmp_path_factory)


@pytest.fixture(scope="module", params=[("main", arm) for arm in ARMS],
                ids=lambda k: f"{k[0]}-{k[1]}")
def main_run(request, tmp_path_factory):
    return _run(request.param, tmp_path_factory)


def test_the_issue_s_targets(run):
    """Main task: steady force error ≤ 0.05 N, x, y error ≤ 0.5 mm, torques within the
    arm's limits throughout (nothing saturated); sliding: RMS force error ≤ 0.5 N while
    sliding, position error ≤ 20 mm. σ_min and the additional task's error reported."""
    (kind, arm), scenario, metrics, log = run
    assert metrics["status"] == "completed", metrics["reason"]
    assert metrics["contact_time_s"] is not None
    limits = scenario.arm_model().effort_limits
    assert np.all(np.abs(log["tau_command"]) <= limits)
    assert metrics["torque_saturated_fraction"] == 0.0
    assert 0.05 < metrics["sigma_min_min"] < 1.0
    if arm == "panda":
        assert metrics["posture_error_max_rad"] < 1e-3
    else:
        assert metrics["posture_error_max_rad"] is None        # r = 0: no task
    if kind == "main":
        assert metrics["force_error_steady_max_N"] <= 0.05
        assert metrics["position_error_max_m"] <= 0.5e-3
    else:
        assert metrics["force_error_moving_rms_N"] <= 0.5
        assert metrics["position_error_max_m"] <= 0.020
        # It did slide: 0.15 m, less at most the friction's pull on Table 1's soft
        # position impedance, μ_s |F_d| / K_position (7-9 mm), within the 20 mm target.
        y = log["X"][:, 1]
        assert y[-1] - y[0] == pytest.approx(0.15, abs=0.020)


def test_the_wrist_sensor_reads_the_contact_force(main_run):
    """At equilibrium in contact the (weight-compensated) wrist reading is the pad's
    contact force (statics of the pad; the Panda's locked fingers remove joints, which
    renumbers the plant's reaction forces): within 1 % over the last second."""
    _, scenario, metrics, log = main_run
    last = log["t"] > log["t"][-1] - 1.0
    sensed = log["F_e"][last, :3].mean(axis=0)
    true = log["f_contact"][last].mean(axis=0)
    assert true[2] == pytest.approx(scenario.desired_force, rel=0.01)
    np.testing.assert_allclose(sensed, true, atol=0.01 * abs(true[2]))


def _ur5_urdf_without_effort_limits(folder):
    """example-robot-data's UR5 with its transmissions and effort limits taken out."""
    path = example_robot_data_dir() / SHIPPED_ARMS["ur5"].file.split(
        "example-robot-data/", 1)[1]
    root = ET.parse(path).getroot()
    for transmission in root.findall("transmission"):
        root.remove(transmission)
    for limit in root.iter("limit"):
        limit.attrib.pop("effort", None)
    target = folder / "ur5_no_limits.urdf"
    ET.ElementTree(root).write(target)
    return target


# (case, --scenario_text on the Panda's main scenario (a callable of the tmp folder),
#  words the one-line message must contain)
BAD_ARMS = [
    ("missing model file", lambda d: "{arm: {model: /no/such/arm.urdf}}",
     ["arm.model", "no such file"]),
    ("unknown shipped arm", lambda d: "{arm: {model: kuka}}",
     ["arm.model", "neither a shipped arm"]),
    ("model file not XML", lambda d: (d / "bad.urdf").write_text("<robot><link")
     and f"{{arm: {{model: {d / 'bad.urdf'}}}}}", ["arm.model", "not valid XML"]),
    ("model file Drake cannot parse",
     lambda d: (d / "broken.urdf").write_text(
         '<robot name="x"><joint name="j" type="revolute"><parent link="a"/>'
         '<child link="b"/></joint></robot>')
     and f"{{arm: {{model: {d / 'broken.urdf'}}}}}", ["arm.model", "Drake cannot parse"]),
    ("mount link not in the arm", lambda d: "{arm: {mount_link: panda_link99}}",
     ["arm.mount_link", "panda_link99", "its links are"]),
    ("base link not in the arm", lambda d: "{arm: {base_link: base}}",
     ["arm.base_link", "its links are"]),
    ("end-effector frame not in the scene",
     lambda d: "{station: {end_effector_frame: 'eraser_pad::tip'}}",
     ["station.end_effector_frame", "no such frame"]),
    ("locked joint not in the arm", lambda d: "{arm: {locked_joints: [panda_joint9]}}",
     ["arm.locked_joints[0]", "panda_joint9", "its joints are"]),
    ("too few joints left",
     lambda d: "{arm: {locked_joints: [panda_finger_joint1, panda_finger_joint2, "
               "panda_joint6, panda_joint7]}, initial_position: [0, 0, 0, -2, 0]}",
     ["5 joints", "n >= 6"]),
    ("no effort limits and none given",
     lambda d: f"{{arm: {{model: {_ur5_urdf_without_effort_limits(d)}, base_link: "
               "base_link, mount_link: tool0}, station: {robot_model: ur5}, "
               "controller: {additional_tasks: []}}",
     ["arm.effort_limits", "must be given", "shoulder_pan_joint"]),
    ("effort limits of the wrong size", lambda d: "{arm: {effort_limits: [80, 80]}}",
     ["arm.effort_limits", "7 entries"]),
]


@pytest.mark.parametrize("case,text,words", BAD_ARMS, ids=[c[0] for c in BAD_ARMS])
def test_a_bad_arm_is_one_named_line_before_anything_runs(case, text, words, capsys,
                                                          tmp_path):
    from tjhic_drake.run.execute import run_script

    out_dir = tmp_path / "out"
    with pytest.raises(SystemExit) as exit_info:
        run_script("simulation_surface_cleaning", "test", "panda",
                   ["--scenario_text", text(tmp_path), "--out", str(out_dir)])
    out, err = capsys.readouterr()
    assert exit_info.value.code == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    for word in words:
        assert word in lines[0], (word, lines[0])
    assert not (out_dir / "metrics.json").exists()
    assert "t = " not in out                               # nothing ran


def test_rediestro_by_name_is_the_arm_of_the_directives(arm):
    """``arm: {model: rediestro}`` with the table alone in the directives builds the same
    arm as the REDIESTRO scenarios' directives: the same pose of E and mass matrix at
    random postures (MultibodyPlant calls on both models)."""
    scenario = load_scenario(MAIN_FILE, "panda", "{arm: {model: rediestro}, station: "
                             "{robot_model: rediestro}, initial_position: [], "
                             "controller: {additional_tasks: [!PostureTask {joint: 2}]}}")
    by_name = scenario.arm_model()
    rng = np.random.default_rng(2)
    for _ in range(5):
        q = rng.uniform(-1.0, 1.0, 7)
        poses, masses = [], []
        for model in (by_name, arm):
            context = model.context.Clone()
            model.plant.SetPositions(context, q)
            poses.append(model.end_effector_frame.CalcPoseInWorld(context))
            masses.append(model.plant.CalcMassMatrix(context))
        assert poses[0].IsNearlyEqualTo(poses[1], 1e-12)
        np.testing.assert_allclose(masses[0], masses[1], atol=1e-12)
    np.testing.assert_array_equal(by_name.effort_limits, arm.effort_limits)


def test_a_new_arm_needs_its_own_model_name():
    """A shipped arm under another shipped arm's name is refused, one line; an arm the
    scenario names no model instance for is named after itself (the Panda's ports are
    panda.*, a model file's after its name)."""
    with pytest.raises(Exception, match="station.robot_model.*names the shipped arm "
                                        "'rediestro', but arm.model is 'panda'"):
        load_scenario(MAIN_FILE, "panda", "{station: {robot_model: rediestro}}")
    unnamed = load_scenario(MAIN_FILE, "panda", "{station: {robot_model: ''}}")
    assert unnamed.station.robot_model == "panda"
    from tjhic_drake.arms import ArmConfig
    assert ArmConfig(model="my-arms/xarm7 v2.urdf").instance_name() == "xarm7_v2"
