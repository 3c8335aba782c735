"""The study scripts run as a user runs them: scripts/study.py in a process of its own,
on one worker (tests/test_study_folder.py, tests/test_study_results_files.py)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "study.py"


def study(tmp_path, forces, name, duration: float = 3.0) -> Path:
    """A study file ``name`` in ``tmp_path``: the surface-cleaning experiment at each of
    ``forces`` (a grid over desired_force), ``duration`` s each, without Meshcat."""
    path = tmp_path / name
    path.write_text(f"""\
base:
  scenario_file: {ROOT / "diagrams" / "experiment_surface_cleaning.scenario.yaml"}
  scenario_name: experiment_surface_cleaning
  overrides: {{simulation_duration: {duration}, visualization: {{enabled: false}}}}
grid:
  desired_force: {forces}
metrics: [contact_time_s]
""")
    return path


def run(*arguments, timeout=600):
    """scripts/study.py with ``arguments``, quiet, on one worker: the finished process."""
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, arguments), "--quiet",
                           "--workers", "1"], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


def one_error(result) -> str:
    """The one "error:" line of a run refused as bad input (exit 2)."""
    errors = [l for l in result.stderr.splitlines() if l.startswith("error:")]
    assert result.returncode == 2 and len(errors) == 1, (result.returncode, result.stderr)
    return errors[0]
