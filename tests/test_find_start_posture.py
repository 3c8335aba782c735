"""scripts/find_start_posture.py: a nominal outside the joint limits is no dead end, the
posture it prints puts the pad's face centre at the point facing down (MultibodyPlant's
forward kinematics), the additional task's target is the joint's value there, and a
point beyond the arm's reach is called unreachable."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml

from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "scripts" / "find_start_posture.py"
MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"


def run(*args):
    return subprocess.run([sys.executable, str(SCRIPT), str(MAIN), "--scenario_name",
                           "panda", *args], capture_output=True, text=True)


def test_a_nominal_outside_the_limits_still_finds_the_posture():
    point = np.array([0.5, 0.0, 0.15])
    done = run("--point", "0.5,0,0.15", "--nominal", "3,3,3,3,3,3,3")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    (line,) = [l for l in lines if l.startswith("initial_position:")]
    q0 = np.array(yaml.safe_load(line)["initial_position"])
    arm = load_scenario(MAIN, "panda").arm_model()
    plant = arm.plant
    context = plant.CreateDefaultContext()
    assert np.all(q0 >= plant.GetPositionLowerLimits() - 1e-9)
    assert np.all(q0 <= plant.GetPositionUpperLimits() + 1e-9)
    plant.SetPositions(context, q0)
    X_WE = arm.end_effector_frame.CalcPoseInWorld(context)
    np.testing.assert_allclose(X_WE.translation(), point, atol=1e-5)
    assert X_WE.rotation().matrix()[:, 2] @ [0, 0, -1] > np.cos(1e-3)   # facing down
    block = "\n".join(lines[lines.index("controller:"):])
    (task,) = yaml.load(block, Loader=_TaggedLoader)["controller"]["additional_tasks"]
    assert task["joint"] == 3 and abs(task["target"] - q0[2]) < 1e-8


def test_a_point_beyond_reach_is_unreachable_and_exit_1():
    done = run("--point", "3,0,0.15")
    assert done.returncode == 1 and done.stderr.count("\n") == 1
    assert "is unreachable" in done.stderr and "beyond its reach" in done.stderr


class _TaggedLoader(yaml.SafeLoader):
    """Reads Drake's !PostureTask mappings as plain mappings."""


_TaggedLoader.add_multi_constructor(
    "!", lambda loader, tag, node: loader.construct_mapping(node))
