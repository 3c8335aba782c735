"""The advertised arm formats besides URDF, each built here and run past first contact:
an SDF arm whose visuals include a <mesh> (REDIESTRO's file with one visual made an STL
mesh), and a fixed-base MJCF arm (REDIESTRO written as MJCF from its own plant: a body
with no joint under <worldbody>, which Drake's parser welds to the world itself). The
MJCF arm's mass matrix is checked against the SDF's, and the runs against each other."""

import io
import re
from pathlib import Path

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import RevoluteJoint

from tjhic_drake.models import MODELS_DIR
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import execute_run
from tjhic_drake.run.scenario import load_scenario

SDF = MODELS_DIR / "rediestro" / "rediestro.sdf"
NAME = "experiment_surface_cleaning"          # the pad 5 cm above the table


def rediestro_plant() -> MultibodyPlant:
    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(str(SDF))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("link0"))
    plant.Finalize()
    return plant


def _pose(X: RigidTransform) -> str:
    q = X.rotation().ToQuaternion()
    p = X.translation()
    return f'pos="{p[0]:.12g} {p[1]:.12g} {p[2]:.12g}" quat="{q.w():.15g} {q.x():.15g} ' \
           f'{q.y():.15g} {q.z():.15g}"'


def rediestro_as_mjcf() -> str:
    """REDIESTRO's chain as MJCF: each link a body nested in its parent at the joint's
    pose, its hinge on the joint's axis, its inertia about its centre of mass, the
    joints' damping, limits, effort limits (motors' ctrlrange) and reflected rotor
    inertia (armature), a box on each link to see it."""
    plant = rediestro_plant()
    context = plant.CreateDefaultContext()
    joints = [plant.get_joint(j) for j in plant.GetJointIndices()
              if isinstance(plant.get_joint(j), RevoluteJoint)]
    body = plant.GetBodyByName("link0")
    M0 = body.CalcSpatialInertiaInBodyFrame(context)
    text = ['<mujoco model="rediestro_mjcf"><compiler angle="radian"/><worldbody>',
            f'<body name="link0"><inertial pos="{" ".join(map(str, M0.get_com()))}" '
            f'mass="{M0.get_mass()}" diaginertia="0.0196623 0.0196623 0.019602"/>'
            '<geom type="cylinder" size="0.06 0.066" pos="0 0 0.066"/>']
    actuators = []
    for joint in joints:
        child = joint.child_body()
        X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
        X_CM = joint.frame_on_child().GetFixedPoseInBodyFrame()
        axis = X_CM.rotation() @ joint.revolute_axis()
        M = child.CalcSpatialInertiaInBodyFrame(context)
        com = M.get_com()
        I = M.Shift(com).CalcRotationalInertia().CopyToFullMatrix3()   # about the com
        actuator = plant.get_joint_actuator(
            [a for a in plant.GetJointActuatorIndices()
             if plant.get_joint_actuator(a).joint().index() == joint.index()][0])
        lower, upper = joint.position_lower_limits()[0], joint.position_upper_limits()[0]
        text.append(
            f'<body name="{child.name()}" {_pose(X_PF @ X_CM.inverse())}>'
            f'<joint name="{joint.name()}" type="hinge" pos="{" ".join(map(str, X_CM.translation()))}" '
            f'axis="{" ".join(map(str, axis))}" range="{lower} {upper}" limited="true" '
            f'damping="{joint.default_damping_vector()[0]}" '
            f'armature="{actuator.default_reflected_inertia()}"/>'
            f'<inertial pos="{" ".join(map(str, com))}" mass="{M.get_mass()}" '
            f'fullinertia="{I[0, 0]} {I[1, 1]} {I[2, 2]} {I[0, 1]} {I[0, 2]} {I[1, 2]}"/>'
            f'<geom type="box" size="0.03 0.03 0.03"/>')
        actuators.append(f'<motor name="{joint.name()}_motor" joint="{joint.name()}" '
                         f'ctrlrange="{-actuator.effort_limit()} {actuator.effort_limit()}" '
                         'ctrllimited="true"/>')
    text.append("</body>" * (len(joints) + 1))
    text.append("</worldbody><actuator>" + "".join(actuators) + "</actuator></mujoco>")
    return "\n".join(text)


def flange_offset() -> str:
    """arm.mount_offset putting the pad at REDIESTRO's flange frame, from link7."""
    plant = rediestro_plant()
    X = plant.CalcRelativeTransform(plant.CreateDefaultContext(),
                                    plant.GetFrameByName("link7"),
                                    plant.GetFrameByName("flange"))
    rpy = np.degrees(RollPitchYaw(X.rotation()).vector())
    return (f"{{translation: {X.translation().tolist()}, rotation: !Rpy {{deg: "
            f"{rpy.tolist()}}}}}")


def scenario_with_arm(model: Path, mount: str):
    text = (f"{{arm: {{model: '{model}', base_link: link0, {mount}}}, "
            "directives: [{add_model: {name: table, file: "
            "'package://tjhic_drake/table/table_plane.sdf'}}, {add_weld: {parent: world, "
            "child: 'table::table_top', X_PC: {translation: [0.45, 0.0, 0.07]}}}], "
            "station: {robot_model: rediestro}, simulation_duration: 3.0, "
            "visualization: {enabled: false}, figures: []}")
    return load_scenario(DIAGRAMS_DIR / f"{NAME}.scenario.yaml", NAME, text)


@pytest.fixture(scope="module")
def shipped_run(tmp_path_factory):
    scenario = load_scenario(DIAGRAMS_DIR / f"{NAME}.scenario.yaml", NAME,
                             "{simulation_duration: 3.0, visualization: {enabled: false}, "
                             "figures: []}")
    return execute_run(scenario, tmp_path_factory.mktemp("shipped"), progress=False,
                       stream=io.StringIO())


def _past_first_contact(metrics, shipped):
    assert metrics["status"] == "completed", metrics["reason"]
    assert metrics["contact_time_s"] == pytest.approx(shipped["contact_time_s"], abs=0.01)
    assert metrics["force_settle_time_s"] is not None
    assert metrics["torque_saturated_fraction"] == 0.0


def test_an_sdf_arm_with_a_mesh_runs_past_first_contact(tmp_path, shipped_run):
    trimesh = pytest.importorskip("trimesh", reason="the arms extra: pip install -e .[arms]")
    trimesh.creation.box(extents=[0.06, 0.06, 0.1]).export(tmp_path / "box.stl")
    text = SDF.read_text()
    text, count = re.subn(r"<geometry><sphere><radius>0.055</radius></sphere></geometry>",
                          "<geometry><mesh><uri>box.stl</uri></mesh></geometry>", text,
                          count=2)
    assert count == 2
    model = tmp_path / "rediestro_with_a_mesh.sdf"
    model.write_text(text)
    scenario = scenario_with_arm(model, "mount_link: flange")
    metrics = execute_run(scenario, tmp_path / "out", progress=False, stream=io.StringIO())
    _past_first_contact(metrics, shipped_run)
    # the same arm (a mesh changes only a drawing): the same force as the shipped file's
    assert metrics["force_error_steady_max_N"] == pytest.approx(
        shipped_run["force_error_steady_max_N"], abs=1e-6)


def test_a_fixed_base_mjcf_arm_runs_past_first_contact(tmp_path, shipped_run):
    model = tmp_path / "rediestro.xml"
    model.write_text(rediestro_as_mjcf())
    mjcf = MultibodyPlant(0.0)
    Parser(mjcf).AddModels(str(model))
    mjcf.Finalize()
    sdf = rediestro_plant()
    rng = np.random.default_rng(3)
    c_mjcf, c_sdf = mjcf.CreateDefaultContext(), sdf.CreateDefaultContext()
    for _ in range(5):                         # the same arm: M(q) to 1e-9
        q = rng.uniform(-1.5, 1.5, 7)
        mjcf.SetPositions(c_mjcf, q)
        sdf.SetPositions(c_sdf, q)
        np.testing.assert_allclose(mjcf.CalcMassMatrix(c_mjcf), sdf.CalcMassMatrix(c_sdf),
                                   atol=1e-9)
    scenario = scenario_with_arm(model, f"mount_link: link7, mount_offset: {flange_offset()}")
    metrics = execute_run(scenario, tmp_path / "out", progress=False, stream=io.StringIO())
    _past_first_contact(metrics, shipped_run)
    assert metrics["force_error_steady_max_N"] == pytest.approx(
        shipped_run["force_error_steady_max_N"], abs=1e-3)
    # a base pose cannot move a base the file fixes: one line on arm.base_pose
    from tjhic_drake.errors import ConfigurationError
    from tjhic_drake.run.scenario import apply_overrides

    with pytest.raises(ConfigurationError, match="arm.base_pose"):
        apply_overrides(scenario, "{arm: {base_pose: {translation: [0, 0, 0.1]}}}"
                        ).arm_model()
