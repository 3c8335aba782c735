"""--help of every diagram script and scenario tool: a whole first paragraph of its
docstring (not its first line, which stopped mid-sentence), and every top-level
scenario field, named with its meaning, as the Scenario dataclass declares them."""

import dataclasses as dc
import subprocess
import sys
from pathlib import Path

import pytest

from tjhic_drake.run.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "diagrams").glob("*.py")) + [
    "scripts/derive_gains.py", "scripts/find_start_posture.py"]


@pytest.mark.parametrize("script", SCRIPTS)
def test_help_lists_every_scenario_field_and_a_whole_description(script):
    result = subprocess.run([sys.executable, script, "--help"], cwd=ROOT,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    text = result.stdout
    epilog = text[text.index("scenario fields"):]
    for field in dc.fields(Scenario):
        assert f"\n  {field.name} " in epilog, field.name
    description = text.split("\n\n")[1]
    assert description.rstrip().endswith((".", ")")), description
    assert max(len(line) for line in text.splitlines()) <= 100
