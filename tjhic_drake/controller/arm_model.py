"""The controller's own model of the arm (paper feature (b): exact dynamics not needed).

The FKM and the ATJCM never look at the simulated plant. They use a second
MultibodyPlant, built from the same model directives (the arm, its tool and the welds;
no scene geometry), whose mass parameters may differ from the truth: the scenario's
``controller.controller_model.mass_scale`` scales the mass and rotational inertia of every
body. Mass parameters live in a Context in Drake, so the mismatch is a Context, held next
to the plant in :class:`ArmModel`.
"""

import dataclasses as dc

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex, Frame, SpatialInertia
from pydrake.systems.framework import Context

from tjhic_drake.arms import ArmConfig, add_scene
from tjhic_drake.models import find_frame, make_parser
from tjhic_drake.validation import require_positive


@dc.dataclass
class ControllerModelConfig:
    """How the controller's model differs from the simulated arm (scenario field
    ``controller.controller_model``).

    Attributes:
        mass_scale: factor on the mass (and rotational inertia) of every moving body in
            the controller's model; 1 is the exact model, 0.8 and 1.2 the paper-claim
            tests of the robustness campaign.
    """

    mass_scale: float = 1.0

    def validate(self, field: str) -> None:
        require_positive(f"{field}.mass_scale", self.mass_scale, example="1.0 (exact)")


@dc.dataclass
class ArmModel:
    """What the controller knows of the arm.

    Attributes:
        plant: a finalized, continuous MultibodyPlant of the scene (geometry
            ignored); its n velocities are the controlled joints, in actuator order.
        context: a Context of ``plant`` holding the model's mass parameters.
        end_effector_frame: the frame E the task is defined at.
        effort_limits: (n,) N·m, the actuators' effort limits (torque saturation).
    """

    plant: MultibodyPlant
    context: Context
    end_effector_frame: Frame
    effort_limits: np.ndarray

    @property
    def num_joints(self) -> int:
        return self.plant.num_velocities()


def model_joint_damping(plant: MultibodyPlant) -> np.ndarray:
    """The model's own viscous joint damping B_j, N·m·s/rad per actuated joint (its
    file's ``damping``; MultibodyPlant applies −B_j q̇ in the plant)."""
    return np.array([float(plant.get_joint_actuator(i).joint().default_damping_vector()[0])
                     for i in plant.GetJointActuatorIndices()])


def make_arm_model(directives: list, end_effector_frame: str,
                   config: ControllerModelConfig, arm: "ArmConfig | None" = None,
                   robot_model: str = "") -> ArmModel:
    """The controller's model of the arm and its tool from ``directives`` (and the arm
    ``arm``, named ``robot_model``, when the directives do not hold it:
    tjhic_drake.arms.add_scene), with the masses of ``config``. A directive Drake cannot
    process, or a frame the model does not have, is a ConfigurationError naming the
    scenario field."""
    plant = MultibodyPlant(time_step=0.0)
    add_scene(plant, make_parser(plant), directives, arm, robot_model)
    plant.Finalize()
    context = plant.CreateDefaultContext()
    if config.mass_scale != 1.0:
        for index in range(1, plant.num_bodies()):  # every body but the world
            body = plant.get_body(BodyIndex(index))
            M = body.CalcSpatialInertiaInBodyFrame(context)
            body.SetSpatialInertiaInBodyFrame(context, SpatialInertia(
                M.get_mass() * config.mass_scale, M.get_com(), M.get_unit_inertia()))
    effort_limits = np.array([plant.get_joint_actuator(index).effort_limit()
                              for index in plant.GetJointActuatorIndices()])
    frame = find_frame(plant, end_effector_frame, "station.end_effector_frame")
    return ArmModel(plant, context, frame, effort_limits)

