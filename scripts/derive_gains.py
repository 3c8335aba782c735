"""Derives the ATJCM's gains for a scenario's arm, control period and transport delay by
the gain rule (tjhic_drake/controller/gain_rule.py, docs/rates.md), over the postures
its task takes, and prints what it did and the gains as a ``controller`` block.

    python3 scripts/derive_gains.py diagrams/simulation_surface_cleaning.scenario.yaml \\
        [--scenario_name N] [--scenario_text YAML] [--rates [T ...]]

The gains are those a run of the scenario uses with ``controller.gains: derived`` (the
default; the run writes them to gains.yaml too): change ``controller.control_period``
or ``station.actuation_delay`` with --scenario_text to see them follow. A rate the rule
cannot make stable is refused (one line, exit 2), naming the slowest rate that works.

--rates tabulates the rule over control periods (default 1, 2, 4, 8 ms), each with no
transport delay and with one period of it: the fastest mode the sampled loop can damp,
the stiffness, and the least damping ratio of the rule's check (its linear model of
the sampled loop; scripts/modes.py --rates has the simulated loop's own).
"""

import json

import numpy as np
from tjhic_drake.errors import TjhicDrakeError
from tjhic_drake.run.checks import check_scenario_against_arm
from tjhic_drake.run.cli import docstring_summary, run_main, scenario_tool_parser
from tjhic_drake.run.execute import task_frame
from tjhic_drake.run.gains import resolve_gains
from tjhic_drake.run.scenario import apply_overrides, load_scenario

#: s, the control periods --rates tabulates by default.
RATES = (0.001, 0.002, 0.004, 0.008)


def make_parser():
    parser = scenario_tool_parser(docstring_summary(__doc__))
    parser.add_argument("--rates", type=float, nargs="*", default=None, metavar="T",
                        help="tabulate over these control periods (s; default 0.001 "
                             "0.002 0.004 0.008), with no delay and a delay of one period")
    return parser


def report(scenario, arm, R_WC) -> str:
    """The derivation of ``scenario``'s gains, as printed (module docstring)."""
    gains = resolve_gains(scenario, arm, R_WC)
    d = gains.derived
    if d is None:
        return "# controller.gains is explicit: nothing to derive\n" + gains.as_yaml()
    lines = [f"# control period {d.control_period * 1e3:g} ms, transport delay "
             f"{d.delay * 1e3:g} ms, plant step {scenario.plant_config.time_step * 1e3:g} ms",
             f"# design postures ({len(d.postures)}; the start, then on the surface):"]
    lines += [f"#   {np.round(q, 4).tolist()}" for q in d.postures]
    lines += [f"# fastest mode the sampled loop damps: omega_max = {d.omega_max:.1f} rad/s "
              f"(omega_max T = {d.omega_max * d.control_period:.3f}), zeta there "
              f"{d.zeta_fast:.2f}",
              f"# stiffness K_p sigma / 2: {np.round(d.stiffness, 1).tolist()}"
              + (f"   (lowered from the target: axes {np.flatnonzero(d.capped).tolist()})"
                 if d.capped.any() else ""),
              "# the spring's modes at each posture, rad/s: "
              + "; ".join(str(np.round(m, 1).tolist()) for m in d.modes),
              f"# Rayleigh task damping: alpha {d.alpha:.4g} 1/s, beta {d.beta:.4g} s; "
              f"along the surface normal {d.contact_damping:.4g} N s/m"]
    if d.backed_off:
        lines.append(f"# the first design failed the check; backed off: {d.backed_off}")
    lines += ["# check (the sampled loop's least damping ratio):"]
    for case in d.checks:
        where = "free space" if case.contact_stiffness == 0 else \
            f"{case.contact_stiffness:g} N/m"
        lines.append(f"#   posture {case.posture}, {where}: zeta {case.damping_ratio:.3f} "
                     f"at {case.frequency:.1f} Hz")
    return "\n".join(lines) + "\n" + gains.as_yaml()


def rates_table(scenario, arm, R_WC, periods) -> str:
    lines = [f"{'T (ms)':>7} {'delay (ms)':>10} {'w_max T':>8} {'least zeta':>10} "
             f"{'at (Hz)':>8}  stiffness K_p sigma / 2"]
    for T in periods:
        for delay in (0.0, T):
            case = apply_overrides(scenario, json.dumps({
                "controller": {"control_period": T},
                "station": {"actuation_delay": delay}}))
            try:
                d = resolve_gains(case, arm, R_WC).derived
            except TjhicDrakeError as e:
                lines.append(f"{T * 1e3:>7g} {delay * 1e3:>10g}  refused: {e}")
                continue
            least = d.least
            lines.append(f"{T * 1e3:>7g} {delay * 1e3:>10g} {d.omega_max * T:>8.3f} "
                         f"{least.damping_ratio:>10.3f} {least.frequency:>8.1f}  "
                         f"{np.round(d.stiffness, 0).tolist()}"
                         + (f"  (backed off: {d.backed_off})" if d.backed_off else ""))
    return "\n".join(lines)


def main(args) -> int:
    scenario = load_scenario(args.scenario_file, args.scenario_name, args.scenario_text)
    arm = scenario.arm_model()
    R_WC = task_frame(scenario, arm)
    check_scenario_against_arm(scenario, arm, R_WC)
    if args.rates is not None:
        print(rates_table(scenario, arm, R_WC, args.rates or RATES))
        return 0
    print(report(scenario, arm, R_WC), end="")
    return 0


if __name__ == "__main__":
    run_main(main, make_parser())
