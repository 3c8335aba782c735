"""The run's verdict (tjhic_drake.run.verdict): each rule against a log built here whose
answer is known, and a broken run that completes ending as a failed verdict, exit 1."""

import json
import subprocess
import sys

import numpy as np
import pytest
from pydrake.math import RotationMatrix

from test_metrics import F_D, T_CONTACT, synthetic_log
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.metrics import compute_metrics
from tjhic_drake.run.scenario import Scenario
from tjhic_drake.run.simulate import RunStatus
from tjhic_drake.run.verdict import VerdictConfig, judge

COMPLETED = RunStatus("completed", "", 10.0, 5.0)


def clean_log() -> dict:
    """test_metrics' synthetic run, its commanded torque the applied one (unsaturated)."""
    log = synthetic_log()
    log["tau_command"] = log["tau_applied"].copy()
    return log


def metrics_of(log, status=COMPLETED):
    return compute_metrics(log, Scenario(), status, RotationMatrix())


def test_a_clean_run_passes_and_each_rule_fails_on_its_own():
    """The synthetic run (touchdown at 2 s, settles, slides) passes; then one fault at a
    time: 10 % of the samples saturated, three dropouts of contact while F_d is held, a
    force that never settles, a pad that never touches, an aborted run."""
    log = clean_log()
    limits = np.full(7, 100.0)
    clean = judge(metrics_of(log), log["tau_applied"], limits, VerdictConfig())
    assert clean.passed and not clean.reasons and not clean.warnings

    saturated = clean_log()
    n = saturated["t"].size
    saturated["tau_command"][: n // 10, 0] += 1.0         # 10 % of samples saturated
    verdict = judge(metrics_of(saturated), saturated["tau_applied"], limits, VerdictConfig())
    assert not verdict.passed and "saturated 10 %" in verdict.reasons[0]

    chatter = clean_log()
    t = chatter["t"]
    for start in (3.0, 4.0, 5.0):                          # three dropouts, 50 ms each
        chatter["f_contact"][(t >= start) & (t < start + 0.05), 2] = 0.0
    m = metrics_of(chatter)
    assert m["contact_losses"] == 3
    verdict = judge(m, chatter["tau_applied"], limits, VerdictConfig())
    assert not verdict.passed and "chattered: lost and regained 3 times" in verdict.reasons[0]
    assert judge(m, chatter["tau_applied"], limits, VerdictConfig(max_contact_losses=3)).passed

    unsettled = clean_log()
    unsettled["f_contact"][t >= T_CONTACT, 2] = 0.5 * F_D   # holds half of F_d
    verdict = judge(metrics_of(unsettled), unsettled["tau_applied"], limits,
                    VerdictConfig(settle_allowance=3.0))
    assert not verdict.passed and "never settled" in verdict.reasons[0]
    # 8 s of contact: not judged on settling with the default allowance of 10 s
    assert judge(metrics_of(unsettled), unsettled["tau_applied"], limits,
                 VerdictConfig()).passed

    untouched = clean_log()
    untouched["f_contact"][:] = 0.0                        # the pad hovers: no contact
    m = metrics_of(untouched)
    assert m["contact_time_s"] is None and m["sim_time_s"] >= 10.0
    verdict = judge(m, untouched["tau_applied"], limits, VerdictConfig())
    assert not verdict.passed and "never touched the surface" in verdict.reasons[0]
    # a run shorter than the allowance is not judged on it
    assert judge(m, untouched["tau_applied"], limits,
                 VerdictConfig(settle_allowance=m["sim_time_s"] + 1.0)).passed

    aborted = judge(metrics_of(log, RunStatus("aborted", "watchdog: x", 3.0, 1.0)),
                    log["tau_applied"], limits, VerdictConfig())
    assert not aborted.passed and aborted.reasons[0] == "the run aborted: watchdog: x"


def test_a_joint_near_its_effort_limit_is_warned_of():
    """Joint 2 peaks at 3.5 N·m (the synthetic log's): warned of with a 3.8 N·m limit
    (92 %), not with 4 N·m (88 %); a warning does not fail the run; the verdict's
    torque_peak_fraction is that peak over its limit."""
    log = clean_log()
    limits = np.full(7, 100.0)
    limits[1] = 3.8
    verdict = judge(metrics_of(log), log["tau_applied"], limits, VerdictConfig())
    assert verdict.passed and verdict.warnings == [
        "joint 2's peak torque 3.5 N·m is 92 % of its effort limit 3.8 N·m"]
    # the ranking figure: the largest peak over its limit, joint 2's 3.5 / 3.8
    assert verdict.torque_peak_fraction == pytest.approx(3.5 / 3.8, rel=1e-3)
    assert verdict.as_metrics()["torque_peak_fraction"] == verdict.torque_peak_fraction
    limits[1] = 4.0
    relaxed = judge(metrics_of(log), log["tau_applied"], limits, VerdictConfig())
    assert not relaxed.warnings
    assert relaxed.torque_peak_fraction == pytest.approx(3.5 / 4.0, rel=1e-3)


@pytest.mark.parametrize("text", ["{verdict: {max_saturated_fraction: 2}}",
                                  "{verdict: {settle_allowance: -1}}"])
def test_bad_verdict_settings_are_refused(text):
    from tjhic_drake.errors import ConfigurationError
    from tjhic_drake.run.scenario import load_scenario

    with pytest.raises(ConfigurationError, match="verdict"):
        load_scenario(DIAGRAMS_DIR / "experiment_force_regulation.scenario.yaml",
                      "experiment_force_regulation", text)


def test_a_run_that_completes_without_settling_fails_its_verdict(tmp_path):
    """The force-regulation experiment stopped 1.2 s after touchdown (it settles 3.2 s
    after), with a settle allowance of 0.5 s: status completed, verdict failed, the
    reason on the console's last line, exit 1. (test_a_clean_run_... checks the rule on a
    log whose settling is known in closed form.)"""
    run = subprocess.run(
        [sys.executable, str(DIAGRAMS_DIR / "experiment_force_regulation.py"),
         "--scenario_text", "{simulation_duration: 8.0, verdict: {settle_allowance: 0.5},"
         " visualization: {enabled: false}}", "--out", str(tmp_path)],
        capture_output=True, text=True)
    assert run.returncode == 1, run.stderr[-2000:]
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["status"] == "completed" and metrics["verdict"] == "failed"
    contact, settle = metrics["contact_time_s"], metrics["force_settle_time_s"]
    assert contact is not None and (settle is None or settle - contact > 0.5)
    last = run.stdout.strip().splitlines()[-1]
    assert last.startswith("verdict: failed (the force never settled")
