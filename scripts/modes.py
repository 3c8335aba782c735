"""Closed-loop modes of a scenario: station + TJ-HIC linearized about its contact equilibrium.

Prints the table of tjhic_drake.analysis.closed_loop_modes: for each eigenvalue z of the
one-step map over a control period T, its frequency f = |Im s| / 2π and damping ratio
ζ = −Re s / |s| (s = ln z / T), |z|, its gain in the sensed contact force, its amplitude
in the contact force 0.5 s after touch-down ("ring"), the end-effector axes it moves and
the states that dominate its (scaled) eigenvector.

    python3 scripts/modes.py SCENARIO_FILE [--scenario_name N] [--scenario_text YAML]
        [--at T] [--rows N] [--guess_text YAML] [--debug]
    python3 scripts/modes.py SCENARIO_FILE --sweep [--stiffness K ...] [--figure FILE]
    python3 scripts/modes.py SCENARIO_FILE --rates [T ...] [--figure FILE]

--sweep repeats the analysis for surface.stiffness = 1, 2, 3, 5, 10, 20, 30, 50 and
100 kN/m (or --stiffness), each from the same approach (simulated once: the free approach
does not depend on the surface), and prints per stiffness the least damped non-trivial
mode, the force loop (f_n and ζ of its second-order equivalent), the mode that rings
after contact, and every oscillatory mode below ζ = 0.2; --figure writes ζ and f against
the stiffness (log axis).

--rates repeats the analysis at control periods T (default 1, 2, 4 and 8 ms), each with
no transport delay and with a delay of one period (station.actuation_delay; the delay
line is part of the one-step map), and prints per case the least damping ratio of the
simulated loop's non-trivial modes beside the gain rule's prediction (its linear model of
the sampled loop, tjhic_drake.controller.sampled_loop); --figure writes ζ against T.
With the default controller.gains: derived the gains follow each T (docs/rates.md).

--guess_text YAML is for loops that cannot be simulated to their equilibrium (unstable
ones): the scenario with these overrides on top (e.g. "{plant_config: {time_step:
0.001}}") is simulated to its equilibrium instead, and that state is refined as the
fixed point of the scenario's own map (the discrete state must have the same layout).
"""

import argparse
import json
import math
import sys
import time
import typing
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load

from tjhic_drake.analysis import AnalysisError, ClosedLoop, ModalAnalysis, closed_loop_modes
from tjhic_drake.analysis.modes import without_noise
from tjhic_drake.errors import ConfigurationError, config_error
from tjhic_drake.run.cli import run_main
from tjhic_drake.run.scenario import apply_overrides, load_scenario

#: N/m, the sweep's surface stiffnesses.
SWEEP_STIFFNESS = (1e3, 2e3, 3e3, 5e3, 1e4, 2e4, 3e4, 5e4, 1e5)
#: Oscillatory modes below this damping ratio are listed in the sweep.
LOW_DAMPING = 0.2


def make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario_file", type=Path, help="YAML file of named scenarios")
    parser.add_argument("--scenario_name", default=None,
                        help="which scenario of the file (default: its only one)")
    parser.add_argument("--scenario_text", default="{}",
                        help="YAML overriding fields of the scenario, e.g. "
                             "\"{surface: {stiffness: 30000}}\"")
    parser.add_argument("--at", type=float, default=None, metavar="T",
                        help="s, time of the state to analyse (default: 3 s after first "
                             "contact)")
    parser.add_argument("--rows", type=int, default=None,
                        help="print only the N least damped modes")
    parser.add_argument("--guess_text", default=None,
                        help="YAML overrides of the scenario whose settled state seeds "
                             "the equilibrium (for loops that diverge in simulation)")
    parser.add_argument("--sweep", action="store_true",
                        help="sweep surface.stiffness (see the module docstring)")
    parser.add_argument("--stiffness", type=float, nargs="+", default=None, metavar="K",
                        help="N/m, the sweep's stiffnesses (default: 1e3 ... 1e5)")
    parser.add_argument("--rates", type=float, nargs="*", default=None, metavar="T",
                        help="analyse at these control periods (s; default 0.001 0.002 "
                             "0.004 0.008), each with no delay and a delay of one period")
    parser.add_argument("--figure", type=Path, default=None,
                        help="with --sweep or --rates: write the figure to this PNG")
    parser.add_argument("--debug", action="store_true",
                        help="show Python tracebacks of errors")
    return parser


def scenario_name(path: Path, name: typing.Optional[str]) -> str:
    """``name``, or the only scenario of ``path``; ConfigurationError otherwise."""
    if name is not None:
        return name
    try:
        names = list(yaml_load(filename=str(path)) or {})
    except (OSError, RuntimeError, ValueError, yaml.YAMLError) as e:
        raise ConfigurationError("scenario_file", f"scenario_file = '{path}': cannot read "
                                 f"it ({e})") from None
    if len(names) != 1:
        raise config_error("--scenario_name", None, f"{path} holds {len(names)} scenarios "
                           f"({', '.join(names)}); name one")
    return names[0]


def analyse(scenario, at: typing.Optional[float], guess_text: typing.Optional[str],
            start=None, guess_start=None) -> ModalAnalysis:
    """closed_loop_modes of ``scenario``, seeded by the settled state of the scenario
    with ``guess_text`` on top when that is given."""
    if guess_text is None:
        return closed_loop_modes(scenario, t_equilibrium=at, start=start)
    guess_loop = ClosedLoop(apply_overrides(scenario, guess_text))
    state, _ = guess_loop.settle(at, start=guess_start)
    loop = ClosedLoop(scenario)
    if ([s.label for s in loop.states] != [s.label for s in guess_loop.states]
            or loop.T != guess_loop.T):
        raise config_error("--guess_text", guess_text, "changes the layout of the "
                           "discrete state or the control period; only override what "
                           "leaves them alone (the plant step, gains, the surface)")
    return closed_loop_modes(scenario, equilibrium_guess=state, closed_loop=loop)


def _low_damped(analysis: ModalAnalysis) -> str:
    modes = [m for m in analysis.nontrivial()
             if m.oscillatory and m.damping_ratio < LOW_DAMPING]
    return " ".join(f"{m.frequency:.1f}({m.damping_ratio:+.3f})" for m in modes) or "-"


def sweep(scenario, args) -> int:
    stiffnesses = args.stiffness or SWEEP_STIFFNESS
    started = time.perf_counter()
    approach = guess_approach = None
    try:
        if args.guess_text is None:
            approach = ClosedLoop(scenario).approach()
        else:
            guess_approach = ClosedLoop(apply_overrides(scenario, args.guess_text)).approach()
    except AnalysisError as e:
        print(f"the approach could not be simulated ({e}); each case starts from the "
              "scenario's start")
    rows = []
    print(f"{'K (N/m)':>9} {'t_eq':>6} {'min zeta':>9} {'at f':>7} "
          f"{'force loop f_n, zeta':>20} {'arm mode f, zeta':>18} {'rings after contact':>21}"
          f"  oscillatory modes with zeta < {LOW_DAMPING}: f Hz (zeta)")
    for K in stiffnesses:
        case = apply_overrides(scenario, f"{{surface: {{stiffness: {K!r}}}}}")
        try:
            analysis = analyse(case, args.at, args.guess_text, approach, guess_approach)
        except AnalysisError as e:
            rows.append((K, None))
            print(f"{K:>9.0f}  {e}")
            continue
        rows.append((K, analysis))
        least = analysis.least_damped()
        loop, arm, ring = (analysis.force_loop(), analysis.arm_mode(),
                           analysis.ringing_mode())
        loop_text = (f"{loop.natural_frequency:5.2f} Hz {loop.damping_ratio:6.3f}"
                     if loop else "-")
        arm_text = f"{arm.frequency:5.2f} Hz {arm.damping_ratio:+7.4f}" if arm else "-"
        ring_text = (f"{ring.frequency:5.2f} Hz {ring.damping_ratio:+7.4f}" if ring else "-")
        notes = "; ".join(analysis.notes)
        print(f"{K:>9.0f} {analysis.t_equilibrium:6.2f} {least.damping_ratio:+9.4f} "
              f"{least.frequency:7.2f} {loop_text:>20} {arm_text:>18} {ring_text:>21}  "
              f"{_low_damped(analysis)}" + (f"  [{notes}]" if notes else ""))
    print(f"sweep: {len(stiffnesses)} cases in {time.perf_counter() - started:.1f} s")
    if args.figure is not None:
        write_figure(rows, args.figure, _title(scenario, args))
        print(f"wrote {args.figure}")
    return 0 if all(a is not None for _, a in rows) else 1


#: s, the control periods --rates analyses by default.
RATES = (0.001, 0.002, 0.004, 0.008)
#: the eigenvalue change on halving the linearization's steps above which a case's
#: modes are not trusted (ModalAnalysis.step_check; its note's threshold)
SMOOTH = 1e-3


def rates(scenario, args) -> int:
    """The --rates table (module docstring); 0 if every case was analysed."""
    from tjhic_drake.run.execute import task_frame
    from tjhic_drake.run.gains import resolve_gains

    periods = args.rates or RATES
    arm = scenario.arm_model()
    R_WC = task_frame(scenario, arm)
    started = time.perf_counter()
    rows = []
    failed = 0
    print(f"{'T (ms)':>7} {'delay (ms)':>10} {'least zeta':>10} {'at f (Hz)':>9} "
          f"{'rule predicts':>13} {'at f (Hz)':>9}  least damped mode's states")
    for T in periods:
        for delay in (0.0, T):
            case = apply_overrides(scenario, json.dumps({
                "controller": {"control_period": T}, "station": {"actuation_delay": delay}}))
            try:
                derived = resolve_gains(case, arm, R_WC).derived
                analysis = closed_loop_modes(case)
            except (AnalysisError, ConfigurationError) as e:
                rows.append((T, delay, None, None))
                failed += 1
                print(f"{T * 1e3:>7g} {delay * 1e3:>10g}  {e}")
                continue
            least = analysis.least_damped()
            predicted = derived.least if derived is not None else None
            smooth = not analysis.step_check > SMOOTH
            rows.append((T, delay, least if smooth else None, predicted))
            states = ", ".join(f"{label} {100 * share:.0f}%"
                               for label, share in least.dominant[:3])
            if not smooth:
                states = (f"unreliable: the map is not smooth there (its eigenvalues "
                          f"move by {analysis.step_check:.1e} when the steps are halved); "
                          + states)
            print(f"{T * 1e3:>7g} {delay * 1e3:>10g} {least.damping_ratio:>10.4f} "
                  f"{least.frequency:>9.2f} "
                  + (f"{predicted.damping_ratio:>13.4f} {predicted.frequency:>9.2f}"
                     if predicted else f"{'-':>13} {'-':>9}") + f"  {states}", flush=True)
    print(f"rates: {len(rows)} cases in {time.perf_counter() - started:.1f} s")
    if args.figure is not None:
        write_rates_figure(rows, args.figure, f"{args.scenario_file.name}: "
                           f"h = {scenario.plant_config.time_step * 1e3:g} ms, "
                           f"surface {scenario.surface.stiffness:g} N/m, gains derived "
                           "at each T and delay")
        print(f"wrote {args.figure}")
    return 0 if not failed else 1


def write_rates_figure(rows, path: Path, title: str) -> None:
    """The least damping ratio against the control period, with and without a delay of
    one period: the simulated loop's (markers and lines) and the rule's prediction
    (open markers); a case whose map is not smooth at the equilibrium (its modes
    unreliable) is left out and named under the axes."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.2), dpi=120)
    ax = fig.subplots()
    for with_delay, color, name in ((False, "tab:blue", "no delay"),
                                    (True, "tab:red", "delay of one period")):
        chosen = [r for r in rows if (r[1] > 0) == with_delay and r[2] is not None]
        T = [1e3 * r[0] for r in chosen]
        ax.plot(T, [r[2].damping_ratio for r in chosen], "o-", color=color,
                label=f"simulated loop, {name}")
        ax.plot(T, [r[3].damping_ratio for r in chosen if r[3] is not None], "s",
                mfc="none", color=color, label=f"gain rule's model, {name}")
    ax.axhline(0.0, color="k", lw=0.8)
    left_out = [f"T = {1e3 * r[0]:g} ms, delay {1e3 * r[1]:g} ms" for r in rows
                if r[2] is None]
    if left_out:
        ax.text(0.01, 0.01, "not smooth at the equilibrium (modes unreliable), left "
                "out: " + "; ".join(left_out), transform=ax.transAxes, fontsize=7,
                va="bottom")
    ax.set_xscale("log", base=2)
    ax.set_xticks([1e3 * T for T in sorted({r[0] for r in rows})])
    ax.set_xticklabels([f"{1e3 * T:g}" for T in sorted({r[0] for r in rows})])
    ax.set_xlabel("control period T (ms)")
    ax.set_ylabel("least damping ratio ζ of the sampled closed loop")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    ax.set_title(title, fontsize=8)
    fig.tight_layout()
    fig.savefig(path)


def _title(scenario, args) -> str:
    atjcm = scenario.controller.atjcm
    return (f"{args.scenario_file.name} {args.scenario_text if args.scenario_text != '{}' else ''}"
            f"\nh = {scenario.plant_config.time_step * 1e3:g} ms, "
            f"T = {scenario.controller.control_period * 1e3:g} ms, "
            f"K_v = {atjcm.K_v}, mu = {scenario.surface.mu_static:g}")


def write_figure(rows, path: Path, title: str) -> None:
    """ζ (symlog) and frequency against the surface stiffness (log), for the least
    damped mode, the force loop and the mode that rings after contact, over the damping
    ratios of all oscillatory modes (grey)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 4.2), dpi=120)
    axes = fig.subplots(1, 2)
    series = {"least damped": ([], [], []), "force loop": ([], [], []),
              "arm mode": ([], [], []), "rings after contact": ([], [], [])}
    for K, analysis in rows:
        if analysis is None:
            continue
        for m in analysis.nontrivial():
            if m.oscillatory:
                axes[0].plot(K, m.damping_ratio, ".", color="0.75", ms=4)
                axes[1].plot(K, m.frequency, ".", color="0.75", ms=4)
        least, loop, arm, ring = (analysis.least_damped(), analysis.force_loop(),
                                  analysis.arm_mode(), analysis.ringing_mode())
        for name, value in (
                ("least damped", least and (least.damping_ratio, least.frequency)),
                ("force loop", loop and (loop.damping_ratio, loop.natural_frequency)),
                ("arm mode", arm and (arm.damping_ratio, arm.frequency)),
                ("rings after contact", ring and (ring.damping_ratio, ring.frequency))):
            if value:
                series[name][0].append(K)
                series[name][1].append(value[0])
                series[name][2].append(value[1])
    styles = {"least damped": "o-", "force loop": "s-", "arm mode": "d-",
              "rings after contact": "^:"}
    for name, (K, zeta, f) in series.items():
        if K:
            axes[0].plot(K, zeta, styles[name], label=name)
            axes[1].plot(K, f, styles[name], label=name + (" (f_n)" if name == "force loop" else ""))
    axes[0].axhline(LOW_DAMPING, color="tab:orange", lw=0.8, ls="--")
    axes[0].axhline(0.0, color="tab:red", lw=0.8)
    axes[0].set_yscale("symlog", linthresh=1e-2)
    axes[0].set_ylabel("damping ratio ζ")
    axes[1].set_ylabel("frequency (Hz)")
    axes[1].set_yscale("log")
    axes[1].set_ylim(0.05, 1000.0)
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xlabel("surface stiffness (N/m)")
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=8)
    fig.tight_layout()
    fig.savefig(path)


def main(args) -> int:
    name = scenario_name(args.scenario_file, args.scenario_name)
    scenario = without_noise(load_scenario(args.scenario_file, name, args.scenario_text))
    if args.sweep and args.rates is not None:
        raise config_error("--rates", args.rates, "and --sweep are two analyses: give one")
    if args.figure is not None:
        if not args.sweep and args.rates is None:
            raise config_error("--figure", str(args.figure), "needs --sweep or --rates")
        if not args.figure.parent.is_dir():
            raise config_error("--figure", str(args.figure),
                               "its folder does not exist; give a path in an existing one")
    if args.stiffness is not None and not all(k > 0 and math.isfinite(k)
                                              for k in args.stiffness):
        raise config_error("--stiffness", args.stiffness, "must be stiffnesses > 0 in N/m")
    if args.rates is not None and not all(T > 0 and math.isfinite(T) for T in args.rates):
        raise config_error("--rates", args.rates, "must be control periods > 0 in s")
    if args.sweep:
        return sweep(scenario, args)
    if args.rates is not None:
        return rates(scenario, args)
    started = time.perf_counter()
    try:
        analysis = analyse(scenario, args.at, args.guess_text)
    except AnalysisError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(analysis.table(args.rows))
    timings = ", ".join(f"{k} {v:.1f} s" for k, v in analysis.timings.items())
    print(f"analysis in {time.perf_counter() - started:.1f} s ({timings})")
    return 0


if __name__ == "__main__":
    run_main(main, make_parser())
