"""The paper's modules (CTGM, FKM, HICM, ATJCM), each a LeafSystem, the gain rule, and
the controller's own model of the arm. They are wired into the TJ-HIC Diagram by
tjhic_drake.controller_slot.make_tjhic_controller."""

from tjhic_drake.controller.arm_model import (
    ArmModel,
    ControllerModelConfig,
    make_arm_model,
)

__all__ = ["ArmModel", "ControllerModelConfig", "make_arm_model"]
