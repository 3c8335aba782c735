"""docs/own_arm.md, followed as written: its scenarios and its commands, read from the
page, on the xArm7 (7 joints) and the Kinova Jaco2 (6 joints) of example-robot-data,
and each result run past first contact; the Jaco2's page also shows the mount check's
refusal, which the test meets by leaving the page's mount_offset out."""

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
    assert argv[0] == ".venv/bin/python"            # the venv step 1 installed into
    argv = [sys.executable] + [str(scenario) if a.endswith(".scenario.yaml") else a
                               for a in argv[1:]] + list(extra)
    done = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


def test_the_page_s_steps_bring_the_xarm7_past_first_contact(tmp_path):
    scenario_text = blocks("yaml")[0]
    install, posture_step, gains_step, run_command = (b.strip() for b in blocks("sh")[:4])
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


def test_the_page_s_steps_bring_the_six_joint_jaco2_past_first_contact(tmp_path):
    """The Jaco2's section: without the page's mount_offset the scripts refuse the
    mount with the line the page quotes (exit 2); with it, the posture step's output
    pasted, the run touches down, settles and holds the force within 0.05 N and the
    pad within 0.5 mm, unsaturated, with no additional task (r = 0)."""
    scenario_text = blocks("yaml")[1]
    posture_step, gains_step, run_command = blocks("sh")[4].strip().splitlines()
    scenario = tmp_path / "jaco2.scenario.yaml"
    unmounted = re.sub(r"^    mount_offset: .*\n", "", scenario_text, flags=re.M)
    assert unmounted != scenario_text
    scenario.write_text(unmounted)
    argv = [sys.executable] + shlex.split(posture_step)[1:]
    argv = [str(scenario) if a.endswith(".scenario.yaml") else a for a in argv]
    refused = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert refused.returncode == 2
    (line,) = [l for l in refused.stderr.splitlines() if l.startswith("error:")]
    quoted = re.search(r"```\n(error: arm.mount_offset.*?)\n```", DOC.read_text(),
                       flags=re.S).group(1)
    assert line == quoted
    scenario.write_text(scenario_text)

    printed = run_step(posture_step, scenario)
    (line,) = [l for l in printed.splitlines() if l.startswith("initial_position:")]
    assert len(yaml.safe_load(line)["initial_position"]) == 6
    assert "additional_tasks" not in printed
    scenario.write_text(re.sub(r"^  initial_position: .*$", "  " + line, scenario_text,
                               flags=re.M))
    printed = run_step(gains_step, scenario)
    block = yaml.safe_load(printed[printed.index("controller:"):])["controller"]
    assert len(block["atjcm"]["K_p"]) == 6
    out = tmp_path / "out"
    run_step(run_command, scenario, "--out", str(out), "--scenario_text",
             "{visualization: {enabled: false}}")
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "completed" and metrics["verdict"] == "passed", metrics
    assert metrics["contact_time_s"] < 6.0
    assert metrics["force_error_steady_max_N"] < 0.05
    assert metrics["position_error_max_m"] < 0.5e-3
    assert metrics["torque_saturated_fraction"] == 0.0
