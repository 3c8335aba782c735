"""What a run writes to its output folder, besides the log and metrics."""

import shutil
import subprocess
from pathlib import Path

from pydrake.systems.framework import Diagram

from tjhic_drake.run.scenario import dump_scenario


def write_scenario(scenario, out_dir: Path) -> Path:
    """scenario.yaml: the fully resolved scenario, to repeat the run exactly."""
    path = Path(out_dir) / "scenario.yaml"
    dump_scenario(scenario, path)
    return path


def write_graphviz(system, out_dir: Path, name: str) -> list[Path]:
    """<name>.dot (every level of nesting), and <name>.svg when Graphviz's ``dot`` is
    installed."""
    dot = Path(out_dir) / f"{name}.dot"
    dot.write_text(system.GetGraphvizString())
    written = [dot]
    if shutil.which("dot"):
        svg = dot.with_suffix(".svg")
        subprocess.run(["dot", "-Tsvg", str(dot), "-o", str(svg)], check=False,
                       capture_output=True)
        if svg.exists():
            written.append(svg)
    return written


def write_diagrams(diagram: Diagram, controller: Diagram, out_dir: Path) -> list[Path]:
    """diagram.dot/.svg, the whole run (station, controller, loggers, monitors, nested),
    and controller.dot/.svg, the controller alone (the paper's Fig. 1)."""
    return write_graphviz(diagram, out_dir, "diagram") + write_graphviz(
        controller, out_dir, "controller")
