"""What a run writes to its output folder, besides the log and metrics: the resolved
scenario and the diagrams' pictures, each written whole or not at all (OutputWriter)."""

import typing
import shutil
import subprocess
from pathlib import Path

from pydrake.systems.framework import Diagram

from tjhic_drake.run.output_folder import OutputWriter
from tjhic_drake.run.scenario import dump_scenario

if typing.TYPE_CHECKING:
    from tjhic_drake.run.scenario import Scenario


def write_scenario(scenario: "Scenario", writer: OutputWriter) -> "Path | None":
    """scenario.yaml: the fully resolved scenario, to repeat the run exactly."""
    return writer.write("scenario.yaml", lambda tmp: dump_scenario(scenario, tmp))


def write_graphviz(system, writer: OutputWriter, name: str) -> list[Path]:
    """<name>.dot (every level of nesting), and <name>.svg when Graphviz's ``dot`` is
    installed."""
    text = system.GetGraphvizString()
    dot = writer.write(f"{name}.dot", lambda tmp: tmp.write_text(text))
    written = [dot] if dot else []
    if dot and shutil.which("dot"):
        def render(tmp: Path) -> None:
            subprocess.run(["dot", "-Tsvg", str(dot), "-o", str(tmp)], check=True,
                           capture_output=True, timeout=120)
        svg = writer.write(f"{name}.svg", render)
        if svg:
            written.append(svg)
    return written


def write_diagrams(diagram: Diagram, controller: Diagram, writer: OutputWriter
                   ) -> list[Path]:
    """diagram.dot/.svg, the whole run (station, controller, loggers, monitors, nested),
    and controller.dot/.svg, the controller alone (the paper's Fig. 1)."""
    return write_graphviz(diagram, writer, "diagram") + write_graphviz(
        controller, writer, "controller")
