"""The TJ-HIC controller: the paper's modules (CTGM, FKM, HICM, ATJCM), each a
LeafSystem, wired into one Diagram by :func:`make_tjhic_controller`."""

from tjhic_drake.controller.arm_model import (
    ArmModel,
    ControllerModelConfig,
    make_arm_model,
    scenario_arm_model,
)
from tjhic_drake.controller.tjhic_controller import ControllerConfig, make_tjhic_controller

__all__ = ["ArmModel", "ControllerConfig", "ControllerModelConfig", "make_arm_model",
           "make_tjhic_controller", "scenario_arm_model"]
