"""The reach check's sphere (run.checks.reach_sphere), taken at the start posture as the
check takes it, holds the tool point at every posture, on every shipped arm: the tool
point by MultibodyPlant's forward kinematics at random joint positions never leaves it."""

import numpy as np
import pytest
from tjhic_drake.run.checks import reach_sphere
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.scenario import load_scenario

MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"


@pytest.mark.parametrize("name", ["simulation_surface_cleaning", "panda", "ur5"])
def test_the_tool_point_never_leaves_the_reach_sphere(name):
    """500 random postures within the joint limits (or ±π): |p_tool − centre| ≤ radius
    to 1e-12 m, the sphere taken at the scenario's start; and the bound is not vacuous:
    some posture comes within 40 % of it."""
    scenario = load_scenario(MAIN, name)
    arm = scenario.arm_model()
    plant = arm.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, np.asarray(scenario.initial_position))
    centre, radius = reach_sphere(plant, context, arm.end_effector_frame)
    rng = np.random.default_rng(7)
    low = np.maximum(plant.GetPositionLowerLimits(), -np.pi)
    high = np.minimum(plant.GetPositionUpperLimits(), np.pi)
    farthest = 0.0
    for _ in range(500):
        plant.SetPositions(context, rng.uniform(low, high))
        p = arm.end_effector_frame.CalcPoseInWorld(context).translation()
        distance = float(np.linalg.norm(p - centre))
        assert distance <= radius + 1e-12
        farthest = max(farthest, distance)
    assert farthest > 0.6 * radius
