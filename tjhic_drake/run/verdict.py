"""The run's verdict: did a run that ran do what a force-controlled cleaning run must?

A run can complete (no watchdog, no fault) and still be broken: the Jaco with a sideways
tool frame chattered between 0 and −67 N, never settled and was saturated 91 % of the
time, under every watchdog threshold. So every run ends with a verdict on these rules
(scenario field ``verdict``, VerdictConfig), written to metrics.json as ``verdict``
("passed" or "failed"), ``verdict_reasons`` and ``warnings``, and printed on the
console's last lines; a failed verdict exits 1 like an aborted run:

* **status**: a run that did not complete has failed (the reason is its status's);
* **metrics**: a run whose metrics could not be computed (metrics.json's
  ``metrics_error``) has failed: nothing else could be judged;
* **saturation**: the torque was saturated (applied ≠ commanded) in more than
  ``max_saturated_fraction`` of the samples;
* **settling**: the pad touched the surface, the run went on for ``settle_allowance``
  after it, and the normal force had not settled within ±5 % of F_d by then
  (metrics.force_settle_time_s, the time after which it stays in the band, or
  force_settle_hold_time_s, after which it stays there through the first hold);
* **no contact**: a run that commands a force, lasting at least ``settle_allowance``,
  in which the pad never touched the surface (the reference stopped at the travel
  limit, or the surface is elsewhere);
* **chatter**: contact was lost and regained more than ``max_contact_losses`` times
  while F_d held its final value (metrics.contact_losses);

and a **warning** (not a failure) names every joint whose peak |τ| passed
``torque_headroom`` of its effort limit.
"""

import dataclasses as dc
import typing

import numpy as np

from tjhic_drake.validation import require_nonnegative, require_range


@dc.dataclass
class VerdictConfig:
    """The rules of the run's verdict (scenario field ``verdict``; module docstring).

    Attributes:
        max_saturated_fraction: the largest share of samples with a saturated torque.
        settle_allowance: s after first contact by which the force must have settled,
            for a run that lasts that long (the paper's runs settle 0.56-3.2 s after
            contact).
        max_contact_losses: how many times contact may be lost (and regained) while F_d
            is held before the run counts as chattering.
        torque_headroom: the share of a joint's effort limit above which its peak
            torque is warned of.
    """

    max_saturated_fraction: float = 0.05
    settle_allowance: float = 10.0
    max_contact_losses: int = 2
    torque_headroom: float = 0.9

    def validate(self, field: str) -> None:
        require_range(f"{field}.max_saturated_fraction", self.max_saturated_fraction,
                      0.0, 1.0)
        require_nonnegative(f"{field}.settle_allowance", self.settle_allowance, "s")
        require_nonnegative(f"{field}.max_contact_losses", self.max_contact_losses)
        require_range(f"{field}.torque_headroom", self.torque_headroom, 0.0, 1.0)


class Verdict(typing.NamedTuple):
    passed: bool
    reasons: typing.List[str]
    warnings: typing.List[str]
    #: max over the joints of peak |τ_j| / effort limit_j (None: no limits known)
    torque_peak_fraction: "float | None" = None

    def as_metrics(self) -> dict:
        return {"verdict": "passed" if self.passed else "failed",
                "verdict_reasons": self.reasons, "warnings": self.warnings,
                "torque_peak_fraction": self.torque_peak_fraction}

    def summary(self) -> str:
        """The console's last lines."""
        lines = ["verdict: passed" if self.passed else
                 f"verdict: failed ({'; '.join(self.reasons)})"]
        lines += [f"warning: {w}" for w in self.warnings]
        return "\n".join(lines)


def judge(metrics: dict, tau_applied: np.ndarray, effort_limits: "np.ndarray | None",
          config: VerdictConfig) -> Verdict:
    """The verdict of a run from its ``metrics`` (compute_metrics), the applied torques
    it logged (samples × n) and the arm's effort limits (None: no torque warnings)."""
    reasons, warnings = [], []
    if "metrics_error" in metrics:     # nothing below can be judged
        reasons.append(f"its metrics could not be computed ({metrics['metrics_error']})")
    if metrics.get("status") != "completed":
        reason = metrics.get("reason") or ""
        reasons.append(f"the run {metrics.get('status')}" + (f": {reason}" if reason else ""))
    saturated = metrics.get("torque_saturated_fraction")
    if saturated is not None and saturated > config.max_saturated_fraction:
        reasons.append(f"the torque was saturated {100 * saturated:.0f} % of the time "
                       f"(more than verdict.max_saturated_fraction = "
                       f"{100 * config.max_saturated_fraction:g} %)")
    contact, end = metrics.get("contact_time_s"), metrics.get("sim_time_s")
    # settled: for the rest of the run, or for the first hold (a raster's pad may pass
    # the ±5 % band for a moment at a lane's end, long after it settled)
    settles = [metrics.get(key) for key in ("force_settle_time_s",
                                            "force_settle_hold_time_s")]
    settle = min((t for t in settles if t is not None), default=None)
    if (metrics.get("desired_force_N") is not None and contact is not None
            and end is not None and end - contact >= config.settle_allowance
            and (settle is None or settle - contact > config.settle_allowance)):
        reasons.append(f"the force never settled within ±5 % of F_d in the "
                       f"{config.settle_allowance:g} s after first contact (at "
                       f"{contact:.2f} s; verdict.settle_allowance)")
    if (metrics.get("desired_force_N") is not None and contact is None
            and end is not None and end >= config.settle_allowance):
        reasons.append(f"the pad never touched the surface in the {end:.3g} s run while "
                       f"F_d = {metrics['desired_force_N']:g} N was commanded (is the "
                       f"surface under the pad, within controller.hicm.force_travel_limit?)")
    losses = metrics.get("contact_losses")
    if losses is not None and losses > config.max_contact_losses:
        reasons.append(f"the contact chattered: lost and regained {losses} times while "
                       f"F_d was held (more than verdict.max_contact_losses = "
                       f"{config.max_contact_losses})")
    fraction = None
    if effort_limits is not None and tau_applied.size:
        peaks = np.max(np.abs(tau_applied), axis=0)
        limited = np.asarray(effort_limits) > 0
        if limited.any():
            fraction = float(np.max(peaks[limited] / np.asarray(effort_limits)[limited]))
        for j, (peak, limit) in enumerate(zip(peaks, effort_limits)):
            if limit > 0 and peak > config.torque_headroom * limit:
                warnings.append(f"joint {j + 1}'s peak torque {peak:.3g} N·m is "
                                f"{100 * peak / limit:.0f} % of its effort limit "
                                f"{limit:.3g} N·m")
    return Verdict(not reasons, reasons, warnings, fraction)
