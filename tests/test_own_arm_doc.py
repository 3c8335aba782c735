"""docs/own_arm.md, followed as written: its scenario and its commands, read from the
page, on the xArm7 of example-robot-data, and the result run past first contact."""

import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "own_arm.md"


def blocks(kind: str) -> list:
    """The page's fenced code blocks of ``kind`` (yaml, sh), in order."""
    return re.findall(rf"```{kind}\n(.*?)```", DOC.read_text(), flags=re.S)


def run_step(command: str, scenario: Path, *extra) -> str:
    """One of the page's commands, run from the checkout on our copy of the scenario;
    its stdout."""
    argv = shlex.split(command)
    assert argv[0] == "python3"
    argv = [sys.executable] + [str(scenario) if a == "my_arm.scenario.yaml" else a
                               for a in argv[1:]] + list(extra)
    done = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


def test_the_page_s_steps_bring_the_xarm7_past_first_contact(tmp_path):
    (scenario_text,) = blocks("yaml")
    install, posture_step, gains_step, run_command = (b.strip() for b in blocks("sh"))
    assert 'pip install -e ".[arms]"' in install        # the README's test command has it
    scenario = tmp_path / "my_arm.scenario.yaml"
    scenario.write_text(scenario_text)

    # Step 3: paste the printed initial_position.
    printed = run_step(posture_step, scenario)
    (line,) = [l for l in printed.splitlines() if l.startswith("initial_position:")]
    q0 = yaml.safe_load(line)["initial_position"]
    assert len(q0) == 7
    scenario_text = re.sub(r"^  initial_position: .*$", "  " + line, scenario_text,
                           flags=re.M)
    scenario.write_text(scenario_text)

    # Step 4: the gains the run will derive, printed as a controller block.
    printed = run_step(gains_step, scenario)
    block = yaml.safe_load(printed[printed.index("controller:"):])["controller"]
    assert len(block["atjcm"]["K_p"]) == 7 and len(block["atjcm"]["K_v"]) == 7
    assert len(block["atjcm"]["task_damping_matrix"]) == 7

    # Step 5, shortened to 6 s (contact near 3.9 s), without Meshcat.
    out = tmp_path / "out"
    run_step(run_command, scenario, "--out", str(out), "--scenario_text",
             "{simulation_duration: 6.0, visualization: {enabled: false}}")
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "completed", metrics["reason"]
    assert metrics["contact_time_s"] is not None and metrics["contact_time_s"] < 5.0
    assert metrics["force_settle_time_s"] is not None
    assert metrics["torque_saturated_fraction"] == 0.0
    assert metrics["position_error_max_m"] < 0.5e-3
    # The run used the gains step 4 printed.
    used = yaml.safe_load((out / "gains.yaml").read_text())["controller"]["atjcm"]
    np.testing.assert_allclose(used["K_p"], block["atjcm"]["K_p"], rtol=1e-5)
    np.testing.assert_allclose(used["sigma"], block["atjcm"]["sigma"], rtol=1e-5)
