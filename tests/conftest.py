"""Shared fixtures: the project's scene and the controller's model of REDIESTRO."""

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import ModelDirectives
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame, RevoluteJoint, SpatialInertia, UnitInertia

from tjhic_drake.controller import ControllerModelConfig, make_arm_model
from tjhic_drake.models import MODELS_DIR

SCENE_FILE = MODELS_DIR / "surface_cleaning.dmd.yaml"

#: The modules whose tests time real processes against the wall clock (real-time loops,
#: deadlines, watchdogs, signals sent after a delay, worker clusters of their own):
#: marked ``serial`` here, as are such tests in other modules, one by one (the
#: two-process hardware tests, the studies on a Dask cluster). The README's test
#: command runs the rest on two processes (pytest-xdist), then these alone, so that no
#: other test competes with them for the machine's two cores.
SERIAL_MODULES = {
    "test_live": "a session at real time, steered from Chromium within 0.5 s",
    "test_slurm": "a Slurm cluster of two one-core jobs",
    "test_watchdog": "the simulation's wall-clock watchdog",
    "test_endings": "signals sent while a run writes",
    "test_one_writer": "two writers at once",
}


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.module.__name__ in SERIAL_MODULES:
            item.add_marker(pytest.mark.serial)


def scene_directives():
    """The model directives of the surface-cleaning scene."""
    return yaml_load_typed(schema=ModelDirectives, filename=str(SCENE_FILE)).directives


@pytest.fixture(scope="session")
def arm():
    """The controller's exact model of the arm and its tool (ArmModel)."""
    return make_arm_model(scene_directives(), "eraser_pad::pad_contact",
                          ControllerModelConfig())


@pytest.fixture(scope="session")
def controller_model(arm):
    """(plant, context) of the controller's exact model of the arm and its tool."""
    return arm.plant, arm.context


def random_positions(plant, rng, count):
    """``count`` joint vectors drawn uniformly inside the position limits (±π if none)."""
    lower = np.maximum(plant.GetPositionLowerLimits(), -np.pi)
    upper = np.minimum(plant.GetPositionUpperLimits(), np.pi)
    return [rng.uniform(lower, upper) for _ in range(count)]


def six_joint_arm(time_step: float = 0.0):
    """A 6R arm built here, not REDIESTRO (axes z y y x y x, 1 kg links 0.3 m apart, base
    welded to the world, one actuator per joint with a 100 N·m limit), finalized, and its
    tool frame "tool" 0.1 m beyond the last joint: (plant, tool frame)."""
    plant = MultibodyPlant(time_step)
    parent = plant.world_body()
    axes = ([0, 0, 1], [0, 1, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0])
    for i, axis in enumerate(axes):
        body = plant.AddRigidBody(f"b{i}", SpatialInertia(
            1.0, np.zeros(3), UnitInertia.SolidCube(0.1)))
        X_PJ = RigidTransform(RollPitchYaw(0.1 * i, -0.2, 0.3), [0.05, 0.02, 0.3])
        frame = plant.AddFrame(FixedOffsetFrame(f"f{i}", parent.body_frame(), X_PJ))
        joint = plant.AddJoint(RevoluteJoint(f"j{i}", frame, body.body_frame(), axis))
        plant.AddJointActuator(f"a{i}", joint, effort_limit=100.0)
        parent = body
    tool = plant.AddFrame(FixedOffsetFrame("tool", parent.body_frame(),
                                           RigidTransform([0.0, 0.0, 0.1])))
    plant.Finalize()
    return plant, tool
