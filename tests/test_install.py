"""A non-editable install (the wheel, `pip install .`) runs the main job from another
working folder: the wheel carries models/ and diagrams/ inside the package (setup.py),
and tjhic_drake.models.data_dir finds them there."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_the_wheel_runs_the_main_job_from_another_folder(tmp_path):
    """Built with pip (wheel), installed without the source tree (--target), run from
    an empty folder: the package, its models and its scenario files are the installed
    ones, and the main job (0.3 s of it) completes with its outputs."""
    source, wheels = tmp_path / "source", tmp_path / "wheels"
    site, elsewhere = tmp_path / "site", tmp_path / "work"
    elsewhere.mkdir()
    # Built from a copy of what the wheel is made of, so that the build leaves nothing
    # in the working tree.
    source.mkdir()
    for name in ("pyproject.toml", "setup.py", "README.md"):
        shutil.copy(ROOT / name, source / name)
    for name in ("tjhic_drake", "models", "diagrams"):
        shutil.copytree(ROOT / name, source / name,
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    pip = [sys.executable, "-m", "pip", "-q", "--disable-pip-version-check"]
    subprocess.run(pip + ["wheel", "--no-deps", "-w", str(wheels), str(source)], check=True)
    (wheel,) = wheels.glob("tjhic_drake-*.whl")
    subprocess.run(pip + ["install", "--no-deps", "--target", str(site), str(wheel)],
                   check=True)
    env = {**os.environ, "PYTHONPATH": str(site)}
    where = subprocess.run(
        [sys.executable, "-c", "import tjhic_drake.models as m, tjhic_drake.run.cli as c;"
         "print(m.__file__); print(m.MODELS_DIR); print(c.DIAGRAMS_DIR)"],
        cwd=elsewhere, env=env, capture_output=True, text=True, check=True)
    module, models, diagrams = (Path(line) for line in where.stdout.split())
    for path in (module, models, diagrams):
        assert site in path.parents, (path, site)
    assert (models / "package.xml").is_file()
    script = diagrams / "simulation_surface_cleaning.py"
    run = subprocess.run(
        [sys.executable, str(script), "--scenario_text", "{simulation_duration: 0.3}",
         "--out", "out"], cwd=elsewhere, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    metrics = json.loads((elsewhere / "out" / "metrics.json").read_text())
    assert metrics["status"] == "completed" and metrics["files_not_written"] == {}
    assert (elsewhere / "out" / "recording.html").stat().st_size > 10_000
