"""Tries the main script with bad inputs and faults, as a careless or hostile user would,
and prints (or, with --write, puts into docs/robustness.md) what each one did: the exit
status, the first line on stderr, and for the faults what was left on disk.

    python3 scripts/try_bad_inputs.py [--write]

Each case runs the real script in a subprocess (tests/test_scenario_input.py and
tests/test_endings.py check the same classes with assertions).
"""

import argparse
import json
import resource
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAIN = ROOT / "diagrams" / "simulation_surface_cleaning.py"
DOC = ROOT / "docs" / "robustness.md"
BEGIN, END = "<!-- bad inputs: begin -->", "<!-- bad inputs: end -->"


def _alias_bomb() -> str:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]" for i in range(1, 9)]
    return "\n".join(lines) + "\n"


def input_cases(folder: Path):
    """(case, arguments) of bad inputs; files they need are made in ``folder``."""
    def file(name, content):
        path = folder / name
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)
        return str(path)

    several = file("several.yaml", "first: {simulation_duration: 1}\n"
                                   "second: {simulation_duration: 2}\n")
    return [
        ("scenario file missing", ["--scenario_file", str(folder / "nothing.yaml")]),
        ("scenario file is a folder", ["--scenario_file", str(folder)]),
        ("scenario file not text", ["--scenario_file", file("b.yaml", b"\x89PNG\x00\xff")]),
        ("YAML syntax error in the file", ["--scenario_file", file("s.yaml", "a: [1,\n")]),
        ("YAML syntax error in --scenario_text", ["--scenario_text", "{a: [1,"]),
        ("file is not a scenario (a list)", ["--scenario_file", file("l.yaml", "- 1\n")]),
        ("file of 2 MB", ["--scenario_file", file("big.yaml", "x: " + "1" * 2_000_000)]),
        ("359-byte alias bomb", ["--scenario_file", file("bomb.yaml", _alias_bomb())]),
        ("unknown --scenario_name", ["--scenario_name", "nope"]),
        ("file of several scenarios, no name", ["--scenario_file", several]),
        ("misspelled field", ["--scenario_text", "{desierd_force: -20}"]),
        ("unknown station.robot_model", ["--scenario_text", "{station: {robot_model: iiwa}}"]),
        ("directive file missing", ["--scenario_text", "{directives: [{add_directives: "
                                    "{file: 'package://tjhic_drake/nothing.dmd.yaml'}}]}"]),
        ("weld to a model not in the scene", [
            "--scenario_text", "{directives: [{add_directives: {file: "
            "'package://tjhic_drake/surface_cleaning.dmd.yaml'}}, {add_weld: {parent: "
            "world, child: 'nothing::base'}}]}"]),
        ("desired_force: .nan", ["--scenario_text", "{desired_force: .nan}"]),
        ("desired_force: -.inf", ["--scenario_text", "{desired_force: -.inf}"]),
        ("publish_period: .inf", ["--scenario_text", "{visualization: {publish_period: .inf}}"]),
        ("waypoint time .nan", ["--scenario_text",
                                "{task: {waypoints: [{time: 0}, {time: .nan}]}}"]),
        ("figure limit .inf", ["--scenario_text",
                               "{figures: [{kind: force, name: f, ylim: [0, .inf]}]}"]),
        ("figure name 'a/b'", ["--scenario_text", "{figures: [{kind: force, name: a/b}]}"]),
        ("initial_position beyond a joint limit", [
            "--scenario_text", "{initial_position: [0, 0, 0, 3.5, 0, 0, 0]}"]),
        ("initial_position on a joint limit", [
            "--scenario_text", "{initial_position: [0, 0, 0, 0, 0, 0, 3.054326]}"]),
        ("the Panda's pad turned 90 deg off its flange", [
            "--scenario_name", "panda", "--scenario_text",
            "{arm: {mount_offset: {rotation: !Rpy {deg: [90, 0, 0]}}}}"]),
        ("the paper's gains at 250 Hz (gains: explicit)", [
            "--scenario_text", "{controller: {gains: explicit, control_period: 0.004}}"]),
        ("visualization.port 80", ["--scenario_text", "{visualization: {port: 80}}"]),
        ("simulation_duration: 1e9", ["--scenario_text", "{simulation_duration: 1e9}"]),
        ("logging period below the plant step", ["--scenario_text",
                                                 "{logging: {period: 0.0005}}"]),
        ("--out is a file", ["--out", file("a_file", "")]),
    ]


def first_error_line(stderr: str) -> str:
    lines = [line for line in stderr.splitlines() if line.startswith("error:")]
    text = lines[0] if lines else (stderr.strip().splitlines() or [""])[-1]
    return text if len(text) <= 160 else text[:157] + "..."


def try_input(arguments, out: Path) -> tuple:
    done = subprocess.run([sys.executable, str(MAIN), "--out", str(out), *arguments],
                          capture_output=True, text=True, timeout=600)
    lines = len(done.stderr.strip().splitlines())
    return done.returncode, lines, first_error_line(done.stderr)


def on_disk(out: Path) -> str:
    """What a stopped run left: metrics' status and which files load."""
    try:
        metrics = json.loads((out / "metrics.json").read_text(),
                             parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
    except (OSError, ValueError) as e:
        return f"no valid metrics.json ({type(e).__name__})"
    partial = [p.name for p in out.rglob(".*") if p.is_file()]
    missing = ", ".join(metrics["files_not_written"]) or "none"
    return (f"metrics.json {metrics['status']} ({metrics['reason'] or 'no reason'}), "
            f"{len(metrics['files'])} files, not written: {missing}, "
            f"temporary files left: {len(partial)}")


def try_fault(case: str, out: Path) -> tuple:
    text = "{simulation_duration: 2}" if case == "full disk" else "{simulation_duration: 60}"
    def limit_files():   # a full disk, as a file-size limit: writes past it fail (EFBIG)
        resource.setrlimit(resource.RLIMIT_FSIZE, (400_000, 400_000))

    process = subprocess.Popen([sys.executable, str(MAIN), "--out", str(out),
                                "--scenario_text", text], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True,
                               preexec_fn=limit_files if case == "full disk" else None)
    if case != "full disk":
        for line in process.stdout:          # until the run has advanced: its progress
            if line.lstrip().startswith("t ="):
                break
        process.send_signal(signal.SIGTERM if case == "SIGTERM" else signal.SIGINT)
        while case == "second signals while writing" and process.poll() is None:
            time.sleep(0.02)
            process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=600)
    errors = [line for line in stderr.splitlines() if line.startswith("error:")]
    return process.returncode, len(errors), on_disk(out) + (
        f"; stderr: {errors[0][:120]}" if errors else "")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true",
                        help="replace the table in docs/robustness.md")
    args = parser.parse_args()
    rows = ["| case | exit | stderr lines | what it printed, or left on disk |",
            "|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for i, (case, arguments) in enumerate(input_cases(folder)):
            code, lines, text = try_input(arguments, folder / f"out{i}")
            text = text.replace(str(folder), "<tmp>")
            rows.append(f"| {case} | {code} | {lines} | `{text.replace('|', '/')}` |")
            print(rows[-1], flush=True)
        for case in ("SIGTERM", "second signals while writing", "full disk"):
            code, lines, text = try_fault(case, folder / case.replace(" ", "_"))
            text = text.replace(str(folder), "<tmp>")
            rows.append(f"| {case} | {code} | {lines} error line(s) | {text.replace('|', '/')} |")
            print(rows[-1], flush=True)
    if args.write:
        doc = DOC.read_text()
        start, end = doc.index(BEGIN) + len(BEGIN), doc.index(END)
        DOC.write_text(doc[:start] + "\n" + "\n".join(rows) + "\n" + doc[end:])
        print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
