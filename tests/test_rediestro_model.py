"""Tests of the REDIESTRO stand-in: data (rediestro.yaml), generated model (rediestro.sdf),
the numpy kinematics of rediestro.dh_robot (tools/rediestro/dh_robot.py, importable through
pytest's ``pythonpath = ["tools"]``), and the isotropy figure in the README.

Frames: B = base (DH frame 0 = body frame of link0, welded to the world here), F = flange
(DH frame 7), P = tool centre point, fixed in F at isotropy.p_FP.
"""

import logging
import re
from pathlib import Path

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, JointActuatorIndex
from pydrake.systems.framework import DiagramBuilder

from rediestro.dh_robot import (
    DhRobot,
    DhRobotDataError,
    calc_homogeneous_jacobian,
    calc_isotropy_condition_number,
    calc_J_V_BP,
    calc_X_BF,
    condition_number,
    dh_robot_from_yaml_text,
    load_dh_robot,
    make_sdf_text,
    solve_augmented_ik,
)

MODEL_DIR = Path(__file__).resolve().parents[1] / "models" / "rediestro"
YAML_PATH = MODEL_DIR / "rediestro.yaml"
SDF_PATH = MODEL_DIR / "rediestro.sdf"
README_PATH = MODEL_DIR / "README.md"

KINEMATICS_TOL = 1e-9  # m, rad: DH data vs. Drake's parsed SDFormat chain.
FIGURE_TOL = 1e-4  # The README and YAML state the isotropy figure to 4 and 6 decimals.
ISOTROPY_LINE = re.compile(
    r"^Isotropy: condition number (\d+\.\d{4}) at characteristic length "
    r"L = (\d+\.\d{4}) m$", re.MULTILINE)


@pytest.fixture(scope="module")
def robot() -> DhRobot:
    return load_dh_robot(YAML_PATH)


def _parse(sdf_text: str) -> MultibodyPlant:
    """Parses model text into a finalized continuous plant with link0 welded to the world."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    Parser(plant).AddModelsFromString(sdf_text, "sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("link0"))
    plant.Finalize()
    return plant


@pytest.fixture(scope="module")
def plant() -> MultibodyPlant:
    return _parse(SDF_PATH.read_text())


def _X_BF_by_elementary_transforms(table: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Independent DH forward kinematics: X = Π Rz(q + θ_offset)·Tz(d)·Tx(a)·Rx(α)."""
    def rot(axis: int, angle: float) -> np.ndarray:
        c, s = np.cos(angle), np.sin(angle)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        X = np.eye(4)
        X[i, i], X[i, j], X[j, i], X[j, j] = c, -s, s, c
        return X

    def trans(axis: int, length: float) -> np.ndarray:
        X = np.eye(4)
        X[axis, 3] = length
        return X

    X = np.eye(4)
    for (a, d, alpha, offset), qi in zip(table, q, strict=True):
        X = X @ rot(2, qi + offset) @ trans(2, d) @ trans(0, a) @ rot(0, alpha)
    return X


def _random_q(robot: DhRobot, rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(robot.position_lower(), robot.position_upper())


class TestParsing:
    """The committed SDFormat file parses in Drake without any warning."""

    def test_no_warnings(self, caplog: pytest.LogCaptureFixture) -> None:
        caplog.set_level(logging.WARNING, logger="drake")
        dut = _parse(SDF_PATH.read_text())
        assert dut.num_positions() == 7
        warnings = [r for r in caplog.records if r.levelno >= logging.WARNING]
        assert warnings == [], [r.getMessage() for r in warnings]

    def test_warning_capture_works(self, caplog: pytest.LogCaptureFixture) -> None:
        # Proves the check above can fail: Drake warns about an unsupported element, and
        # the warning reaches the "drake" Python logger that caplog watches.
        caplog.set_level(logging.WARNING, logger="drake")
        bad = SDF_PATH.read_text().replace(
            '<link name="link3">', '<link name="link3">\n      <self_collide>true</self_collide>')
        assert bad != SDF_PATH.read_text()
        _parse(bad)
        messages = [r.getMessage() for r in caplog.records
                    if r.levelno >= logging.WARNING and r.name == "drake"]
        assert any("self_collide" in m for m in messages), messages

    def test_up_to_date(self, robot: DhRobot) -> None:
        dut = make_sdf_text(robot)
        assert dut == SDF_PATH.read_text(), (
            "models/rediestro/rediestro.sdf is out of date with rediestro.yaml; run "
            "`PYTHONPATH=tools python3 -m rediestro.generate_model`")


class TestModel:
    """Joints, limits, actuators, mass and geometry of the parsed plant equal the data."""

    @pytest.fixture
    def dut(self, plant: MultibodyPlant) -> MultibodyPlant:
        return plant

    def test_joints_and_limits(self, dut: MultibodyPlant, robot: DhRobot) -> None:
        assert dut.num_joints() == 8  # 7 revolute + the weld of link0.
        assert dut.num_actuators() == 7
        for i, data in enumerate(robot.joints):
            joint = dut.GetJointByName(f"joint{i + 1}")
            assert joint.type_name() == "revolute"
            assert joint.parent_body().name() == f"link{i}"
            assert joint.child_body().name() == f"link{i + 1}"
            assert joint.position_lower_limits()[0] == data.position_lower
            assert joint.position_upper_limits()[0] == data.position_upper
            assert joint.velocity_lower_limits()[0] == -data.velocity_limit
            assert joint.velocity_upper_limits()[0] == data.velocity_limit
            assert joint.default_damping() == data.damping
            actuator = dut.get_joint_actuator(JointActuatorIndex(i))
            assert actuator.joint().name() == f"joint{i + 1}"
            assert actuator.effort_limit() == data.effort_limit
            assert actuator.default_rotor_inertia() == data.rotor_inertia
            assert actuator.default_gear_ratio() == data.gear_ratio

    def test_reflected_inertia_is_in_the_mass_matrix(self, dut: MultibodyPlant,
                                                     robot: DhRobot) -> None:
        """M(q)ᵢᵢ with the actuators = M(q)ᵢᵢ of the bare links + G² J_rotor (Drake's
        reflected inertia), compared against a copy of the model without rotors."""
        bare_text = re.sub(r"<drake:rotor_inertia>[^<]*</drake:rotor_inertia>", "",
                           make_sdf_text(robot))
        bare = _parse(bare_text)
        q = _random_q(robot, np.random.default_rng(3))
        M = []
        for plant in (dut, bare):
            context = plant.CreateDefaultContext()
            plant.SetPositions(context, q)
            M.append(plant.CalcMassMatrix(context))
        reflected = np.array([j.gear_ratio**2 * j.rotor_inertia for j in robot.joints])
        np.testing.assert_allclose(M[0] - M[1], np.diag(reflected), atol=1e-12)
        assert reflected[6] > 10 * M[1][6, 6]  # the wrist is actuator-dominated

    def test_mass_properties(self, dut: MultibodyPlant, robot: DhRobot) -> None:
        for i, link in enumerate(robot.links):
            body = dut.GetBodyByName(f"link{i}")
            assert body.default_mass() == pytest.approx(link.mass, rel=1e-12)
            assert body.default_com() == pytest.approx(link.p_LLcm, abs=1e-12)
        total = sum(link.mass for link in robot.links)
        assert 20.0 < total < 30.0  # A ~25 kg research arm.

    def test_visual_but_no_collision_geometry(self, dut: MultibodyPlant) -> None:
        for i in range(8):
            body = dut.GetBodyByName(f"link{i}")
            assert dut.GetCollisionGeometriesForBody(body) == []
            assert len(dut.GetVisualGeometriesForBody(body)) >= 2


class TestKinematics:
    """dh_robot's numpy kinematics and the data's DH table match Drake's parsed model."""

    @pytest.fixture
    def dut(self, robot: DhRobot) -> DhRobot:
        return robot

    def test_flange_pose(self, dut: DhRobot, plant: MultibodyPlant) -> None:
        context = plant.CreateDefaultContext()
        frame_B = plant.GetFrameByName("link0")
        frame_F = plant.GetFrameByName("flange")
        rng = np.random.default_rng(20051367)
        table = dut.dh_array()
        for _ in range(20):
            q = _random_q(dut, rng)
            plant.SetPositions(context, q)
            X_BF_drake = plant.CalcRelativeTransform(context, frame_B, frame_F).GetAsMatrix4()
            X_BF_test = _X_BF_by_elementary_transforms(table, q)
            np.testing.assert_allclose(X_BF_test, X_BF_drake, rtol=0, atol=KINEMATICS_TOL)
            np.testing.assert_allclose(calc_X_BF(dut, q), X_BF_drake, rtol=0,
                                       atol=KINEMATICS_TOL)

    def test_jacobian(self, dut: DhRobot, plant: MultibodyPlant) -> None:
        context = plant.CreateDefaultContext()
        frame_B = plant.GetFrameByName("link0")
        frame_F = plant.GetFrameByName("flange")
        p_FP = np.asarray(dut.isotropy.p_FP)
        rng = np.random.default_rng(1367)
        for _ in range(10):
            q = _random_q(dut, rng)
            plant.SetPositions(context, q)
            # Drake's spatial Jacobian is [angular; linear], as dh_robot's J_V_BP.
            J_V_BP_drake = plant.CalcJacobianSpatialVelocity(
                context, JacobianWrtVariable.kV, frame_F, p_FP, frame_B, frame_B)
            np.testing.assert_allclose(calc_J_V_BP(dut, q, p_FP), J_V_BP_drake, rtol=0,
                                       atol=KINEMATICS_TOL)

    def test_jacobian_by_finite_differences(self, dut: DhRobot) -> None:
        rng = np.random.default_rng(7)
        p_FP = np.asarray(dut.isotropy.p_FP)
        q = _random_q(dut, rng)
        h = 1e-6
        J = calc_J_V_BP(dut, q, p_FP)
        for i in range(7):
            dq = np.zeros(7)
            dq[i] = h
            X_plus, X_minus = calc_X_BF(dut, q + dq), calc_X_BF(dut, q - dq)
            p_plus = X_plus[:3, :3] @ p_FP + X_plus[:3, 3]
            p_minus = X_minus[:3, :3] @ p_FP + X_minus[:3, 3]
            np.testing.assert_allclose((p_plus - p_minus) / (2 * h), J[3:, i], atol=1e-8)


class TestFigures:
    """The isotropy and task figures recomputed from the data match what is stated."""

    @pytest.fixture
    def dut(self, robot: DhRobot) -> DhRobot:
        return robot

    def test_isotropy_figure(self, dut: DhRobot, plant: MultibodyPlant) -> None:
        iso = dut.isotropy
        # Recomputed with Drake's Jacobian (independent of dh_robot's kinematics).
        context = plant.CreateDefaultContext()
        plant.SetPositions(context, dut.posture(iso.posture))
        frame_B = plant.GetFrameByName("link0")
        J_V_BP = plant.CalcJacobianSpatialVelocity(
            context, JacobianWrtVariable.kV, plant.GetFrameByName("flange"),
            np.asarray(iso.p_FP), frame_B, frame_B)
        kappa = condition_number(calc_homogeneous_jacobian(J_V_BP,
                                                           iso.characteristic_length))
        assert calc_isotropy_condition_number(dut) == pytest.approx(kappa, abs=1e-9)
        assert kappa == pytest.approx(iso.condition_number, abs=FIGURE_TOL)
        matches = ISOTROPY_LINE.findall(README_PATH.read_text())
        assert len(matches) == 1, "README must state the isotropy line exactly once"
        kappa_readme, L_readme = (float(x) for x in matches[0])
        assert kappa == pytest.approx(kappa_readme, abs=FIGURE_TOL)
        assert iso.characteristic_length == pytest.approx(L_readme, abs=FIGURE_TOL)

    def test_cleaning_start(self, dut: DhRobot) -> None:
        task = dut.task_geometry
        q0 = dut.posture(task.start_posture)
        assert q0[1] == 0.0  # The posture task holds q2 = 0.
        X_BF = calc_X_BF(dut, q0)
        p_BP = X_BF[:3, :3] @ np.asarray(dut.isotropy.p_FP) + X_BF[:3, 3]
        np.testing.assert_allclose(p_BP, task.p_WP_start, atol=1e-9)
        np.testing.assert_allclose(X_BF[:3, :3], np.diag([1.0, -1.0, -1.0]), atol=1e-9)
        assert p_BP[2] - task.descent_length == pytest.approx(task.table_top_height,
                                                             abs=1e-12)

    def test_descent_connects_contact_and_start(self, dut: DhRobot) -> None:
        # Newton continuation (q2 = 0, pad down) from table_contact up the descent line
        # reaches cleaning_start: both postures lie on one branch of the path.
        task = dut.task_geometry
        p_WP_start = np.asarray(task.p_WP_start)
        R_WF = np.diag([1.0, -1.0, -1.0])
        q = dut.posture("table_contact")
        for s in np.linspace(1.0, 0.0, 46):  # 1 cm steps, contact to start.
            q = solve_augmented_ik(dut, dut.isotropy.p_FP,
                                   p_WP_start - s * task.descent_length * np.array([0, 0, 1]),
                                   R_WF, q, tolerance=1e-12)
        np.testing.assert_allclose(q, dut.posture(task.start_posture), atol=1e-9)


class TestBadData:
    """Bad data raises DhRobotDataError naming the field."""

    @pytest.fixture
    def text(self) -> str:
        return YAML_PATH.read_text()

    def test_negative_effort_limit(self, text: str) -> None:
        lines = text.splitlines()
        i = next(k for k, line in enumerate(lines) if "# joint 3" in line
                 and "effort_limit" in line)
        lines[i] = re.sub(r"effort_limit: [0-9.]+", "effort_limit: -110.0", lines[i])
        with pytest.raises(DhRobotDataError, match=r"joints\[2\]\.effort_limit.*> 0"):
            dh_robot_from_yaml_text("\n".join(lines))

    def test_wrong_number_of_joints(self, text: str) -> None:
        lines = text.splitlines()
        i = next(k for k, line in enumerate(lines) if line.startswith("  - {a:"))
        del lines[i]
        with pytest.raises(DhRobotDataError, match=r"dh_table.*6 rows.*exactly 7"):
            dh_robot_from_yaml_text("\n".join(lines))

    def test_unknown_field(self, text: str) -> None:
        with pytest.raises(DhRobotDataError, match="unknown|missing"):
            dh_robot_from_yaml_text(text.replace("link_radius:", "link_radius_typo:"))

    def test_posture_outside_limits(self, text: str) -> None:
        bad = re.sub(r"cleaning_start: \[[^,]+,", "cleaning_start: [4.0,", text)
        with pytest.raises(DhRobotDataError, match=r"postures\.cleaning_start\[0\]"):
            dh_robot_from_yaml_text(bad)
