"""Command-line conventions shared by the diagram scripts.

Every script takes ``--scenario_file``, ``--scenario_name`` and ``--scenario_text`` (YAML
overriding fields, as in Drake's hardware_sim example), ``--out DIR`` and ``--debug``.
A bad scenario or model stops the script before anything runs, with one line on stderr
that names the field (or file), the bad value and what would be valid, and exit status
2; ``--debug`` adds the traceback.
"""

import argparse
import sys
import textwrap
import traceback
import typing
from pathlib import Path

from tjhic_drake.errors import TjhicDrakeError, shorten
from tjhic_drake.models import data_dir

#: --help's line width
HELP_WIDTH = 88
#: The folder holding the diagram scripts and their scenario files.
DIAGRAMS_DIR = data_dir("diagrams")


def docstring_summary(doc: str) -> str:
    """A script docstring's first paragraph, as one line (its first line alone can stop
    mid-sentence)."""
    paragraph = (doc or "").strip().split("\n\n")[0]
    return " ".join(line.strip() for line in paragraph.splitlines())


def scenario_fields_help() -> str:
    """The scenario's top-level fields with their one-line meanings, from Scenario's
    docstring (its Attributes), for --help's epilog."""
    import re

    from tjhic_drake.run.scenario import Scenario

    text = Scenario.__doc__.split("Attributes:")[1]
    entries = re.findall(r"^ {8}(\w+): (.*?)(?=^ {8}\w+: |\Z)", text, flags=re.M | re.S)
    width = max(len(name) for name, _ in entries)
    lines = textwrap.wrap(
        "scenario fields (YAML; --scenario_text overrides any of them, nested, e.g. "
        "\"{controller: {control_period: 0.002}}\"; a misspelled one is refused with "
        "the valid names; docs/own_arm.md, docs/rates.md):", HELP_WIDTH)
    for name, meaning in entries:
        first = " ".join(meaning.split()).split(". ")[0].rstrip(".")
        lines += textwrap.wrap(first, HELP_WIDTH, initial_indent=f"  {name:<{width}}  ",
                               subsequent_indent=" " * (width + 4))
    return "\n".join(lines)


class OneLineErrors(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr ("error: ..., see --help")
    and exit status 2, as every other bad input here (argparse prints its usage first)."""

    def error(self, message: str) -> typing.NoReturn:
        print(f"error: {message} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(2)


def _parser(description: str) -> argparse.ArgumentParser:
    """An ArgumentParser with ``description`` wrapped and the scenario's fields as its
    epilog (kept as laid out)."""
    return OneLineErrors(
        description=textwrap.fill(description, HELP_WIDTH), epilog=scenario_fields_help(),
        formatter_class=argparse.RawDescriptionHelpFormatter)


def make_argument_parser(script: str, description: str,
                         scenario_file: typing.Optional[Path] = None
                         ) -> argparse.ArgumentParser:
    """The standard arguments; defaults point at diagrams/<script>.scenario.yaml and
    out/<script>/. ``--scenario_name`` defaults to None: a file holding one scenario
    needs none (see run_script for the script's own file)."""
    parser = _parser(description)
    parser.add_argument(
        "--scenario_file", type=Path,
        default=scenario_file or DIAGRAMS_DIR / f"{script}.scenario.yaml",
        help="YAML file of named scenarios, or a run's scenario.yaml "
             "(default: %(default)s)")
    parser.add_argument("--scenario_name", default=None,
                        help="which scenario of the file to run (needed only when the "
                             "file holds several)")
    parser.add_argument(
        "--scenario_text", default="{}",
        help="YAML overriding fields of the scenario, e.g. "
             "\"{simulation_duration: 20, desired_force: -10}\"")
    parser.add_argument("--out", type=output_folder_argument, default=Path("out") / script,
                        help="output folder; an earlier run's outputs there are "
                             "replaced (default: %(default)s)")
    parser.add_argument("--debug", action="store_true",
                        help="show Python tracebacks of errors")
    parser.add_argument("--live", action="store_true",
                        help="run at real time in Meshcat (its URL is printed), steered "
                             "from the page: F_d, pause, stop (docs/live.md)")
    parser.add_argument("--meshcat_port", type=int, default=None,
                        help="the Meshcat server's TCP port (default: the scenario's "
                             "visualization.port; 0 or none: the first free one from "
                             "7000)")
    return parser


def scenario_tool_parser(description: str) -> argparse.ArgumentParser:
    """The arguments of the tools that read a scenario without running it
    (scripts/derive_gains.py, scripts/find_start_posture.py): the scenario file, its
    name, overrides, and --debug."""
    parser = _parser(description)
    parser.add_argument("scenario_file", type=Path, help="YAML file of named scenarios")
    parser.add_argument("--scenario_name", default=None,
                        help="which scenario of the file (needed only when it holds "
                             "several)")
    parser.add_argument("--scenario_text", default="{}",
                        help="YAML overriding fields of the scenario")
    parser.add_argument("--debug", action="store_true",
                        help="show Python tracebacks of errors")
    return parser


def nonempty_path(text: str) -> Path:
    """An argparse type for a path that may not be empty (``""`` would be the working
    folder), e.g. a study's --out, --summary and --doc."""
    if not text.strip():
        raise argparse.ArgumentTypeError("is empty: give a path, e.g. out/my_study")
    return Path(text).expanduser()         # (a quoted ~ is the home folder, as unquoted)


def output_folder_argument(text: str) -> Path:
    """An argparse type for --out: a folder path, not empty (``--out ""`` would write into
    the working folder and clear its figures), and not inside a study's folder, another
    run's folder or a folder another process writes in, through links too
    (output_folder.enclosing_output; the study's own points are run through
    tjhic_drake.studies, not this argument)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("is empty: give a folder, e.g. --out out/my_run")
    from tjhic_drake.run.output_folder import enclosing_output, enclosing_study

    path = Path(text).expanduser()        # (a quoted ~ is the home folder, as unquoted)
    study = enclosing_study(path)         # a study's folder itself, or one inside it
    inside = (study[0], f"the study folder {study[0]} (its {study[1]})") if study \
        else enclosing_output(path)
    if inside is not None:   # a run into runs/<id> overwrote a study's point, one into a
        raise argparse.ArgumentTypeError(            # run's figures/ mixed two runs
            f"'{text}' is inside {inside[1]}: a run there would replace or mix with its "
            "files; give a run its own folder, e.g. --out out/my_run")
    return path


def floats(text: str) -> list:
    """An argparse type: comma-separated numbers, e.g. ``1e5,1e5,27000``."""
    try:
        return [float(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not comma-separated numbers, "
                                         "e.g. 0.5,0,0.15") from None


def run_main(main: typing.Callable[[argparse.Namespace], int],
             parser: argparse.ArgumentParser,
             argv: typing.Optional[typing.Sequence[str]] = None) -> typing.NoReturn:
    """Parses ``argv`` (default: the command line) and calls ``main(args)``.

    Whatever goes wrong before the run starts is one line on stderr and exit status 2:
    a TjhicDrakeError (bad input, named by its field; its ``exit_status`` 1 for a fault
    of what is on disk, a damaged results table), or any other exception (an input
    that Drake or the YAML reader refused in a way not translated yet), shortened to a
    readable length. ``--debug`` adds the traceback. Ctrl-C before the run starts exits
    130 with nothing written. (A run that has started never raises: it stops cleanly and
    writes its outputs, tjhic_drake.run.execute.)"""
    args = parser.parse_args(argv)
    try:
        code = main(args)
    except TjhicDrakeError as e:
        _print_error(args, shorten(f"error: {e}"))
        sys.exit(e.exit_status)
    except KeyboardInterrupt:
        _print_error(args, "error: interrupted before the run started; nothing was written")
        sys.exit(130)
    except Exception as e:  # noqa: BLE001 -- the promise: one line, exit 2
        _print_error(args, shorten(f"error: {type(e).__name__}: {e}") +
                     " (--debug shows the traceback)")
        sys.exit(2)
    sys.exit(code)


def _print_error(args, line: str) -> None:
    if getattr(args, "debug", False):
        traceback.print_exc()
    print(line, file=sys.stderr, flush=True)
