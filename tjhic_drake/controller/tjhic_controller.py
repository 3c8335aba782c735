"""The TJ-HIC controller: the paper's Fig. 1 as one Drake Diagram named "TJ-HIC".

::

    estimated_state ──▶ FKM ─┬─ kinematics (q, q̇, X, Z, J) ──────────────────────▶ ATJCM
                             ├─ X, z ──▶ CTGM ─┬─ X_d, Ẋ_d, Ẍ_d, F_d, S ──▶ HICM      ▲ ▲
                             └─ X, Ẋ ──────────┼───────────────────────────▶ HICM      │ │
    measured_wrench (F_e) ─────────────────────┼───────────────────────────▶ HICM ─X_r─┘ │
                                               └─ Z_d ───────────────────────────────────┘
    ATJCM ── τ ──▶ torque_saturation ──▶ actuation

The controller sees only what a real arm's driver gives: the joint state and the wrist
sensor's wrench (the station's ports). Inside are the paper's four modules, each its own
LeafSystem named as in the paper (so ``GetGraphvizString()`` reads like Fig. 1), and
Drake's Saturation at the actuators' effort limits. It runs unchanged on any arm with
n ≥ 6 joints and r = n − 6 additional tasks (none for a 6-joint arm).

Ports::

    estimated_state (2n), measured_wrench (6: F_e, paper order [f; τ], in W about E)
        ──▶ TJ-HIC ──▶ actuation (n, saturated)

and, for loggers and monitors (read-only views of the modules' outputs): tau_command
(n, before saturation), X (12), Xdot (6), z (r), sigma_min (1), sigma_min_e (1), X_d
(12), Xdot_d (6),
F_d (6), S (6), z_d (r), X_r (12), y_err (n). tau_command, y_err and X_r are those of
one tick of the ATJCM: X_r is the reference the held torque was computed from (the
HICM's own output is one period ahead of it, see the timeline below).

Timeline of one control tick (period T, a multiple of the plant's step h; for T = h):

1. The plant steps from t_k to t_k + h with the torque held since the last tick, and
   samples its outputs (the weld's reaction force over that step); in the same phase the
   CTGM writes the desired values of t_k + h. (Both are unrestricted updates.)
2. Then, seeing the new state q(t_k + h): the FKM computes the kinematics; the HICM
   integrates eq. (5) over the next period with the sensor's new F_e; the ATJCM computes
   τ from q(t_k + h) and the HICM's reference X_r, and holds it. (Discrete updates,
   simultaneous among themselves.)

So the torque applied over [t, t + T) is a function of the state at t, with no
computational latency: an ideal sampled controller with zero-order hold. The ATJCM uses
the reference X_r the HICM holds at that tick (computed from the previous tick's
inputs), as in any cascade of sampled loops. Loggers sample at the start of a tick.
"""

import dataclasses as dc
import typing

from pydrake.math import RotationMatrix
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Saturation

from tjhic_drake.controller.additional_tasks import AdditionalTask, PostureTask
from tjhic_drake.controller.arm_model import ArmModel, ControllerModelConfig
from tjhic_drake.controller.atjcm import AtjcmConfig, AugmentedTransposeJacobianController
from tjhic_drake.controller.ctgm import CartesianTrajectoryGenerator, TaskConfig
from tjhic_drake.controller.fkm import ForwardKinematicsModule
from tjhic_drake.controller.gain_rule import GainRuleConfig
from tjhic_drake.controller.hicm import HicmConfig, HybridImpedanceModule
from tjhic_drake.baselines.baseline_config import (
    CartesianImpedanceConfig,
    OperationalSpaceConfig,
    RaibertCraigConfig,
)
from tjhic_drake.errors import config_error
from tjhic_drake.validation import require_one_of, require_positive

#: The controllers a scenario may put in the slot (ControllerConfig.kind).
KINDS = ("tjhic", "raibert_craig", "osc", "impedance")
#: Where the ATJCM's gains come from (ControllerConfig.gains).
GAIN_SOURCES = ("derived", "explicit")


@dc.dataclass
class ControllerConfig:
    """The TJ-HIC controller (scenario field ``controller``).

    Attributes:
        kind: which controller fills the slot: ``tjhic`` (the paper's, the default),
            or a baseline (tjhic_drake/baselines; docs/comparison.md):
            ``raibert_craig``, ``osc``, ``impedance``, each configured by its own
            section below (its defaults when absent).
        control_period: s, period T of the sampled controller (CTGM, HICM and ATJCM
            updates); a whole multiple of the plant's time step. With ``gains:
            derived`` the ATJCM's gains follow it (docs/rates.md).
        gains: ``derived`` (the default): the ATJCM's gains that ``atjcm`` leaves empty
            come from the gain rule (gain_rule.py) for the arm, this control period and
            the station's transport delay (station.actuation_delay), over the postures
            the task takes; a rate the rule cannot make stable is refused, naming the
            slowest rate that works. ``explicit``: ``atjcm`` as given, the paper's
            experimental gains (§III.2) where it is empty.
        gain_rule: the rule's targets and margins (GainRuleConfig).
        hicm: desired impedance (Table 1).
        atjcm: potential and gains of the inner loop (empty gains: see ``gains``).
        additional_tasks: the r = n − 6 secondary tasks (default: the paper's posture task
            q2 = 0).
        controller_model: how the controller's model of the arm differs from the truth.
        raibert_craig, osc, impedance: the baselines' sections (only the one of
            ``kind`` may be given).
    """

    kind: str = "tjhic"
    control_period: float = 0.001
    gains: str = "derived"
    gain_rule: GainRuleConfig = dc.field(default_factory=GainRuleConfig)
    hicm: HicmConfig = dc.field(default_factory=HicmConfig)
    atjcm: AtjcmConfig = dc.field(default_factory=AtjcmConfig)
    additional_tasks: typing.List[AdditionalTask] = dc.field(
        default_factory=lambda: [PostureTask(joint=2, target=0.0)])
    controller_model: ControllerModelConfig = dc.field(
        default_factory=ControllerModelConfig)
    raibert_craig: typing.Optional[RaibertCraigConfig] = None
    osc: typing.Optional[OperationalSpaceConfig] = None
    impedance: typing.Optional[CartesianImpedanceConfig] = None

    def validate(self, field: str) -> None:
        """Checks every field but the multiple of the plant step (Scenario.validate)."""
        require_one_of(f"{field}.kind", self.kind, KINDS)
        for kind in KINDS[1:]:
            section = getattr(self, kind)
            if section is None:
                continue
            if kind != self.kind:
                raise config_error(f"{field}.{kind}", "(a section)", (
                    f"configures the '{kind}' controller, but {field}.kind is "
                    f"'{self.kind}': set {field}.kind: {kind}, or remove the section"))
            section.validate(f"{field}.{kind}")
        require_positive(f"{field}.control_period", self.control_period, "s", 0.001)
        require_one_of(f"{field}.gains", self.gains, GAIN_SOURCES)
        self.gain_rule.validate(f"{field}.gain_rule")
        self.hicm.validate(f"{field}.hicm")
        self.atjcm.validate(f"{field}.atjcm")
        for i, task in enumerate(self.additional_tasks):
            task.validate(f"{field}.additional_tasks[{i}]")
        self.controller_model.validate(f"{field}.controller_model")


#: The diagnostic outputs: exported name → (module, its output port).
DIAGNOSTICS = {
    "tau_command": ("ATJCM", "tau"), "y_err": ("ATJCM", "y_err"),
    "X": ("FKM", "X"), "Xdot": ("FKM", "Xdot"), "z": ("FKM", "z"),
    "sigma_min": ("FKM", "sigma_min"), "sigma_min_e": ("FKM", "sigma_min_e"),
    "X_d": ("CTGM", "X_d"), "Xdot_d": ("CTGM", "Xdot_d"), "F_d": ("CTGM", "F_d"),
    "S": ("CTGM", "S"), "z_d": ("CTGM", "z_d"), "X_r": ("ATJCM", "X_r_used"),
}


def add_plan_and_limits(builder: DiagramBuilder, arm: ArmModel, config: ControllerConfig,
                        task: TaskConfig, desired_force: float,
                        R_WC: RotationMatrix = RotationMatrix(),
                        posed_model: bool = False) -> tuple:
    """What every controller in the slot shares (TJ-HIC, the baselines, gravity
    compensation): the paper's FKM on the controller's model, fed by the exported input
    ``estimated_state`` (``posed_model``: its model Context posed at every state, for a
    law that evaluates the dynamics there; else the compiled chain where it applies);
    the CTGM's plan, started from the FKM's pose; and Drake's Saturation at the effort
    limits, exported as ``actuation``. Returns (FKM, CTGM, saturation); the caller
    connects its torque to the saturation's input."""
    fkm = builder.AddNamedSystem("FKM", ForwardKinematicsModule(
        arm.plant, arm.end_effector_frame, config.additional_tasks, arm.context,
        compiled=not posed_model))
    ctgm = builder.AddNamedSystem("CTGM", CartesianTrajectoryGenerator(
        task, desired_force, [t.target for t in config.additional_tasks],
        config.control_period, R_WC))
    saturation = builder.AddNamedSystem(
        "torque_saturation", Saturation(-arm.effort_limits, arm.effort_limits))
    builder.ExportInput(fkm.GetInputPort("state"), "estimated_state")
    for name in ("X", "z"):
        builder.Connect(fkm.GetOutputPort(name), ctgm.GetInputPort(name))
    builder.ExportOutput(saturation.get_output_port(), "actuation")
    return fkm, ctgm, saturation


def make_tjhic_controller(arm: ArmModel, config: ControllerConfig, task: TaskConfig,
                          desired_force: float,
                          R_WC: RotationMatrix = RotationMatrix()) -> Diagram:
    """The TJ-HIC controller for ``arm`` (module docstring: ports and timeline).

    Args:
        arm: the controller's model of the arm (tjhic_drake.controller.make_arm_model).
        config: gains (every ATJCM gain given: a scenario's, resolved by
            tjhic_drake.run.gains.resolve_gains), impedance, additional tasks, control
            period (validated).
        task: the CTGM's desired path, force profile and selection (validated).
        desired_force: N, F_d along task.force_direction.
        R_WC: orientation in W of the task frame C in which S, F_d, the impedance and
            the waypoints' offsets are expressed (task.frame, resolved by the caller:
            the surface's frame, or W).
    """
    if not config.atjcm.complete:
        raise ValueError("make_tjhic_controller needs every ATJCM gain (K_p, sigma, K_v): "
                         "resolve a scenario's with tjhic_drake.run.gains.resolve_gains, "
                         "or give them")
    T = config.control_period
    builder = DiagramBuilder()
    fkm, ctgm, saturation = add_plan_and_limits(builder, arm, config, task, desired_force,
                                                R_WC)
    hicm = builder.AddNamedSystem("HICM", HybridImpedanceModule(config.hicm, T, R_WC))
    atjcm = builder.AddNamedSystem("ATJCM", AugmentedTransposeJacobianController(
        arm.plant, config.atjcm, T, controller_context=arm.context))
    builder.ExportInput(hicm.GetInputPort("F_e"), "measured_wrench")
    builder.Connect(fkm.GetOutputPort("kinematics"), atjcm.GetInputPort("kinematics"))
    for name in ("X", "Xdot"):
        builder.Connect(fkm.GetOutputPort(name), hicm.GetInputPort(name))
    for name in ("X_d", "Xdot_d", "Xddot_d", "F_d", "S", "X_d_next", "Xdot_d_next"):
        builder.Connect(ctgm.GetOutputPort(name), hicm.GetInputPort(name))
    builder.Connect(ctgm.GetOutputPort("z_d"), atjcm.GetInputPort("z_d"))
    builder.Connect(hicm.GetOutputPort("X_r"), atjcm.GetInputPort("X_r"))
    builder.Connect(hicm.GetOutputPort("Xdot_r"), atjcm.GetInputPort("Xdot_r"))
    builder.Connect(atjcm.GetOutputPort("tau"), saturation.get_input_port())
    systems = {"FKM": fkm, "CTGM": ctgm, "HICM": hicm, "ATJCM": atjcm}
    for exported, (module, port) in DIAGNOSTICS.items():
        builder.ExportOutput(systems[module].GetOutputPort(port), exported)
    diagram = builder.Build()
    diagram.set_name("TJ-HIC")
    return diagram
