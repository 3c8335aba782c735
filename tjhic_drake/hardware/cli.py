"""The command line of the two hardware-path scripts (scripts/serve_station.py,
scripts/run_controller.py): the diagram scripts' arguments, plus ``--lcm URL``; the
main scenario file's ``hardware`` scenario by default (the main task with the link's
one period of delay)."""

import typing

from tjhic_drake.run.cli import DIAGRAMS_DIR, make_argument_parser, run_main
from tjhic_drake.run.scenario import load_scenario
from tjhic_drake.run.simulate import StopSignals

MAIN_FILE = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"
#: the main file's scenario these scripts run when none is named (docs/hardware.md)
DEFAULT_SCENARIO = "hardware"


def hardware_script(script: str, doc: str,
                    function: typing.Callable[..., dict]) -> typing.NoReturn:
    """Parses the command line and runs ``function(scenario, out_dir, lcm_url, stop)``
    (serve_station or run_controller) inside StopSignals: SIGINT and SIGTERM stop it
    cleanly. Exit status 0 completed, 1 stopped early (or a file not written), 2 bad
    input (one line)."""
    parser = make_argument_parser(script, doc.splitlines()[0], MAIN_FILE)
    parser.add_argument("--lcm", default=None, metavar="URL",
                        help="the LCM bus (default: the scenario's hardware.lcm_url, "
                             "else Drake's default, udpm://239.255.76.67:7667?ttl=0)")

    def main(args) -> int:
        name = args.scenario_name
        if name is None and args.scenario_file == MAIN_FILE:
            name = DEFAULT_SCENARIO
        scenario = load_scenario(args.scenario_file, name, args.scenario_text)
        url = args.lcm if args.lcm is not None else scenario.hardware.lcm_url
        with StopSignals(ignore_afterwards=True) as stop:
            metrics = function(scenario, args.out, url, stop)
        return 0 if metrics["status"] == "completed" and not metrics.get(
            "files_not_written") else 1

    run_main(main, parser)
