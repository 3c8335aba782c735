"""The arm of a scenario: REDIESTRO, the shipped Panda and UR5, or any model file
(ArmConfig), and how the station mounts it (add_scene)."""

from tjhic_drake.arms.arm_config import SHIPPED_ARMS, ArmConfig
from tjhic_drake.arms.scene import add_scene

__all__ = ["ArmConfig", "SHIPPED_ARMS", "add_scene"]
