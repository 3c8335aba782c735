"""The scenario field ``controller``: which controller fills the slot, and the fields
every kind shares (TJ-HIC's sections, which the baselines are tuned from), plus one
optional section per registered kind that has one (registry.CONTROLLERS).
"""

import dataclasses as dc
import typing

from tjhic_drake.controller.additional_tasks import AdditionalTask
from tjhic_drake.controller.arm_model import ControllerModelConfig
from tjhic_drake.controller.atjcm import AtjcmConfig
from tjhic_drake.controller.gain_rule import GainRuleConfig
from tjhic_drake.controller.hicm import HicmConfig
from tjhic_drake.controller_slot.registry import CONTROLLERS, ControllerKind
from tjhic_drake.errors import config_error
from tjhic_drake.validation import require_one_of, require_positive

#: Where the ATJCM's gains come from (ControllerConfig.gains).
GAIN_SOURCES = ("derived", "explicit")


@dc.dataclass
class _SlotFields:
    """The controller in the slot (scenario field ``controller``).

    Attributes:
        kind: which controller fills the slot (registry.CONTROLLERS): ``tjhic`` (the
            paper's, the default), a baseline (tjhic_drake/baselines; docs/comparison.md):
            ``raibert_craig``, ``osc``, ``impedance``, each configured by its own
            section (its defaults when absent), or ``gravity_compensation`` (the
            station's simplest client, diagrams/hold_home.py).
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
        additional_tasks: the r = n − 6 secondary tasks (none by default: an arm of more
            than six joints names its own; REDIESTRO's scenarios give the paper's
            posture task q2 = 0).
        controller_model: how the controller's model of the arm differs from the truth.
        raibert_craig, osc, impedance (one per registered kind with a section): that
            kind's section; only the one of ``kind`` may be given.
    """

    kind: str = next(iter(CONTROLLERS))
    control_period: float = 0.001
    gains: str = "derived"
    gain_rule: GainRuleConfig = dc.field(default_factory=GainRuleConfig)
    hicm: HicmConfig = dc.field(default_factory=HicmConfig)
    atjcm: AtjcmConfig = dc.field(default_factory=AtjcmConfig)
    additional_tasks: typing.List[AdditionalTask] = dc.field(default_factory=list)
    controller_model: ControllerModelConfig = dc.field(
        default_factory=ControllerModelConfig)

    def validate(self, field: str) -> None:
        """Checks every field but the multiple of the plant step (Scenario.validate)."""
        require_one_of(f"{field}.kind", self.kind, tuple(CONTROLLERS))
        shared = {f.name for f in dc.fields(_SlotFields)}
        for kind in (f.name for f in dc.fields(self) if f.name not in shared):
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


def make_controller_config(controllers: typing.Mapping[str, ControllerKind]) -> type:
    """The dataclass of the ``controller`` field for the kinds ``controllers``: the
    slot's own fields, and one optional field per kind with a section, named as the
    kind."""
    config = dc.make_dataclass(
        "ControllerConfig",
        [(kind, typing.Optional[entry.section], dc.field(default=None))
         for kind, entry in controllers.items() if entry.section],
        bases=(_SlotFields,))
    config.__module__ = __name__
    config.__doc__ = _SlotFields.__doc__
    return config


#: The scenario's ``controller`` field, for the registry's kinds.
ControllerConfig = make_controller_config(CONTROLLERS)
