"""Command-line conventions shared by the diagram scripts.

Every script takes ``--scenario_file``, ``--scenario_name`` and ``--scenario_text`` (YAML
overriding fields, as in Drake's hardware_sim example), ``--out DIR`` and ``--debug``.
A bad scenario or model stops the script before anything runs, with one message that
names the field, the bad value and what would be valid; ``--debug`` adds the traceback.
"""

import argparse
import sys
import traceback
import typing
from pathlib import Path

from tjhic_drake.errors import TjhicDrakeError

#: The folder holding the diagram scripts and their scenario files.
DIAGRAMS_DIR = Path(__file__).resolve().parents[2] / "diagrams"


def make_argument_parser(script: str, description: str, scenario_name: str,
                         scenario_file: typing.Optional[Path] = None
                         ) -> argparse.ArgumentParser:
    """The standard arguments; defaults point at diagrams/<script>.scenario.yaml and
    out/<script>/."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument(
        "--scenario_file", type=Path,
        default=scenario_file or DIAGRAMS_DIR / f"{script}.scenario.yaml",
        help="YAML file of named scenarios (default: %(default)s)")
    parser.add_argument("--scenario_name", default=scenario_name,
                        help="which scenario of the file to run (default: %(default)s)")
    parser.add_argument(
        "--scenario_text", default="{}",
        help="YAML overriding fields of the scenario, e.g. "
             "\"{simulation_duration: 20, desired_force: -10}\"")
    parser.add_argument("--out", type=Path, default=Path("out") / script,
                        help="output folder (default: %(default)s)")
    parser.add_argument("--debug", action="store_true",
                        help="show Python tracebacks of errors")
    return parser


def run_main(main: typing.Callable[[argparse.Namespace], int],
             parser: argparse.ArgumentParser,
             argv: typing.Optional[typing.Sequence[str]] = None) -> typing.NoReturn:
    """Parses ``argv`` (default: the command line) and calls ``main(args)``; a
    TjhicDrakeError (bad input) becomes one line on stderr and exit status 2, with the
    traceback only under --debug."""
    args = parser.parse_args(argv)
    try:
        code = main(args)
    except TjhicDrakeError as e:
        if args.debug:
            traceback.print_exc()
        print(f"error: {e}", file=sys.stderr)
        if not args.debug:
            print("(run with --debug for the traceback)", file=sys.stderr)
        sys.exit(2)
    sys.exit(code)


def prepare_output_dir(path: Path) -> Path:
    """Creates ``path`` (and parents) and checks that files can be written in it."""
    from tjhic_drake.errors import ConfigurationError

    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".write_test"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise ConfigurationError(
            "--out", f"--out = '{path}': cannot write there ({e.strerror or e}); give a folder "
            "you can write to, e.g. --out out/my_run") from None
    return path
