"""Tries the main script and the study runner with bad inputs and faults, as a careless
or hostile user would, and prints (or, with --write, puts into docs/robustness.md) what
each one did: the exit status, the first line on stderr, and for the faults what was
left on disk. Two tables: the second pass's (the main script's inputs and endings) and
the third pass's (two writers on one folder, the results table, the model cache,
bounded work, study fields, path fields).

    python3 scripts/try_bad_inputs.py [--write] [--only second|third]

Each case runs the real script in a subprocess (tests/test_scenario_input.py,
tests/test_endings.py, tests/test_one_writer.py, tests/test_study_folder.py,
tests/test_studies.py and tests/test_arm_model_file.py check the same classes with
assertions).
"""

import argparse
import json
import os
import resource
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAIN = ROOT / "diagrams" / "simulation_surface_cleaning.py"
STUDY = ROOT / "scripts" / "study.py"
DOC = ROOT / "docs" / "robustness.md"
BEGIN, END = "<!-- bad inputs: begin -->", "<!-- bad inputs: end -->"
BEGIN_3, END_3 = "<!-- third pass: begin -->", "<!-- third pass: end -->"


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


# -- the third pass: writers, studies, the cache, bounded work, paths ------------------

QUICK = "{simulation_duration: 0.3, visualization: {enabled: false}}"


def _run(command, env=None, timeout=600, cwd=ROOT):
    done = subprocess.run([sys.executable, *map(str, command)], capture_output=True,
                          text=True, timeout=timeout, env=env, cwd=cwd)
    return done.returncode, done.stderr


def _study_file(folder: Path, name: str, grid: "str | None", extra: str = "",
                overrides: str = QUICK) -> Path:
    path = folder / f"{name}.study.yaml"
    path.write_text(f"""base:
  scenario_file: {ROOT / "diagrams" / "experiment_surface_cleaning.scenario.yaml"}
  scenario_name: experiment_surface_cleaning
  overrides: {overrides}
{f"grid: {grid}" if grid is not None else ""}
metrics: [contact_time_s]
{extra}""")
    return path


def _while_running(first, second, ready) -> tuple:
    """Starts ``first`` (a command), waits for ``ready()``, runs ``second`` and returns its
    (exit, stderr); ``first`` is stopped afterwards."""
    process = subprocess.Popen([sys.executable, *map(str, first)], cwd=ROOT,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 300
        while not ready() and time.monotonic() < deadline and process.poll() is None:
            time.sleep(0.1)
        return _run(second)
    finally:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=120)
        except subprocess.TimeoutExpired:
            process.kill()


def _not_dask_listener() -> int:
    """A TCP port that accepts connections and never answers (not a Dask scheduler)."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    accepted = []
    threading.Thread(target=lambda: [accepted.append(server.accept())
                                     for _ in range(8)], daemon=True).start()
    return server.getsockname()[1]


def third_pass_cases(folder: Path):
    """(class, case, callable → (exit, stderr text)) of the third pass."""
    main_out, study_out = folder / "run", folder / "study"
    a = _study_file(folder, "a", "{desired_force: [-10.0, -20.0, -30.0]}",
                    overrides="{simulation_duration: 3.0, visualization: {enabled: false}}")
    b = _study_file(folder, "b", "{desired_force: [-15.0]}")
    user = folder / "user_folder"
    user.mkdir()
    (user / "notes.txt").write_text("mine")
    (folder / "loop_a.urdf").symlink_to(folder / "loop_b.urdf")
    (folder / "loop_b.urdf").symlink_to(folder / "loop_a.urdf")
    # hold_home's scenario with 15,000 waypoints as {time: t} (too long for an argument)
    waypoints = folder / "waypoints.scenario.yaml"
    waypoints.write_text((ROOT / "diagrams" / "hold_home.scenario.yaml").read_text() +
                         "  task: {waypoints: [" + ", ".join(
                             f"{{time: {0.001 * i:g}}}" for i in range(15000)) + "]}\n")
    listener = _not_dask_listener()
    quiet = ["--quiet", "--workers", "1"]

    def cache_env(**changes):
        env = dict(os.environ, **changes)
        return {k: v for k, v in env.items() if v is not None}

    ur5 = ["--scenario_name", "ur5", "--scenario_text",
           "{simulation_duration: 0.2, visualization: {enabled: false}, "
           "arm: {keep_collision: true}, plant_config: {contact_model: "
           "hydroelastic_with_fallback}}"]
    cache = folder / "cache"

    def corrupt_cache():
        _run([MAIN, "--out", folder / "ur5_a", *ur5], env=cache_env(TJHIC_DRAKE_CACHE=str(cache)))
        obj = sorted(cache.rglob("*.obj"))[0]
        good = obj.read_bytes()
        obj.write_text("garbage")
        code, stderr = _run([MAIN, "--out", folder / "ur5_b", *ur5],
                            env=cache_env(TJHIC_DRAKE_CACHE=str(cache)))
        return code, stderr + f"\nrebuilt: the OBJ is whole again: {obj.read_bytes() == good}"

    return [
        ("one writer", "two main runs into one --out", lambda: _while_running(
            [MAIN, "--out", main_out, "--scenario_text",
             "{simulation_duration: 30, visualization: {enabled: false}}"],
            [MAIN, "--out", main_out, "--scenario_text", QUICK],
            lambda: (main_out / "scenario.yaml").exists())),
        ("one writer", "two study runners on one --out", lambda: _while_running(
            [STUDY, a, "--out", study_out, *quiet], [STUDY, a, "--out", study_out, *quiet],
            lambda: (study_out / "study_identity.json").exists())),
        ("one writer", "another study into a study's folder",
         lambda: _run([STUDY, b, "--out", study_out, *quiet])),
        ("one writer", "a study's --out at a user's folder",
         lambda: _run([STUDY, b, "--out", user, *quiet])),
        ("one writer", "--out \"\" (main script)",
         lambda: _run([MAIN, "--out", "", "--scenario_text", QUICK])),
        ("one writer", "--out \"\" (study)", lambda: _run([STUDY, b, "--out", "", *quiet])),
        ("results table", "results.parquet that disagrees with results.csv", lambda: (
            _run([STUDY, _study_file(folder, "two", "{desired_force: [-10.0, -20.0]}"),
                  "--out", folder / "table", *quiet]),
            _drop_parquet_row(folder / "table"),
            _run([STUDY, "--summary", folder / "table"]))[2]),
        ("results table", "results.csv cut to 12 bytes (--summary)", lambda: (
            _cut(folder / "table" / "results.csv", 12),
            _run([STUDY, "--summary", folder / "table"]))[1]),
        ("one writer", "a main run into a study's folder", lambda: _run(
            [MAIN, "--out", folder / "table", "--scenario_text", QUICK])),
        ("one writer", "a main run into one of a study's runs/<id>", lambda: _run(
            [MAIN, "--out", next((folder / "table" / "runs").iterdir()), "--scenario_text",
             QUICK])),
        ("one writer", "a study folder whose study_identity.json is not JSON", lambda: (
            (folder / "table" / "study_identity.json").write_text("not json {"),
            _run([STUDY, _study_file(folder, "two", "{desired_force: [-10.0, -20.0]}"),
                  "--out", folder / "table", *quiet]))[1]),
        ("cache", "a corrupted cached OBJ (ur5, keep_collision)", corrupt_cache),
        ("cache", "TJHIC_DRAKE_CACHE that cannot be written", lambda: _run(
            [MAIN, "--out", folder / "ur5_c", *ur5],
            env=cache_env(TJHIC_DRAKE_CACHE="/proc/no_cache_here"))),
        ("cache", "HOME empty, no XDG_CACHE_HOME", lambda: _run(
            [MAIN, "--out", folder / "ur5_d", *ur5],
            env=cache_env(HOME="", XDG_CACHE_HOME=None, TJHIC_DRAKE_CACHE=None))),
        ("bounded work", "a 10⁶-point grid", lambda: _run([STUDY, _study_file(
            folder, "huge", "{desired_force: " + str([-1.0 - i for i in range(1000)]) +
            ", surface.stiffness: " + str([1000.0 + i for i in range(1000)]) + "}"),
            "--out", folder / "huge", *quiet])),
        ("bounded work", "random.samples: 1000000000", lambda: _run([STUDY, _study_file(
            folder, "samples", None, "random: {samples: 1000000000, seed: 1, fields: "
            "{desired_force: {uniform: [-40.0, -5.0]}}}\n"), "--out", folder / "samples",
            *quiet])),
        ("bounded work", "--workers 1000", lambda: _run(
            [STUDY, b, "--out", folder / "many", "--quiet", "--workers", "1000"])),
        ("bounded work", "--scheduler at a listener that is not Dask", lambda: _run(
            [STUDY, b, "--out", folder / "sched", "--quiet", "--scheduler",
             f"tcp://127.0.0.1:{listener}"])),
        ("study fields", "pass_if with a misspelled metric", lambda: _run([STUDY, _study_file(
            folder, "pass_if", "{desired_force: [-10.0]}", "pass_if: {contact_tiem_s: "
            "{max: 2}}\n"), "--out", folder / "pass_if", *quiet])),
        ("study fields", "pass_if with a string bound {max: a}", lambda: _run([
            STUDY, _study_file(folder, "bound", "{desired_force: [-10.0]}", "pass_if: "
                               "{position_error_max_m: {max: a}}\n"), "--out",
            folder / "bound", *quiet])),
        ("study fields", "pass_if_by naming a set criteria lacks", lambda: _run([
            STUDY, _study_file(folder, "by", "{desired_force: [-10.0]}", "pass_if_by: "
                               "[desired_force]\ncriteria: {x: {status: completed}}\n"),
            "--out", folder / "by", *quiet])),
        ("study fields", "--doc at a folder (checked before the run)", lambda: _run([
            STUDY, b, "--out", folder / "docdir", "--doc", folder, *quiet])),
        ("study fields", "grid: {}", lambda: _run([STUDY, _study_file(
            folder, "empty_grid", "{}"), "--out", folder / "empty_grid", *quiet])),
        ("study fields", "a grid over controller.kind [tjhic, osc]", lambda: (
            lambda done: (done[0], done[1] + "\n" + _summary_line(folder / "kinds")))(_run([
                STUDY, _study_file(folder, "kinds", "{controller.kind: [tjhic, osc]}"),
                "--out", folder / "kinds", *quiet]))),
        ("study fields", "--doc with a point named <img src=x onerror=alert(1)>|", lambda: (
            lambda done: (done[0], done[1] + "\n" + _doc_cell(folder / "doc.md")))(_run([
                STUDY, _study_file(folder, "doc", None, "points: [{name: '<img src=x "
                                   "onerror=alert(1)>|'}]\n"), "--out", folder / "doc",
                "--doc", _doc_file(folder / "doc.md"), *quiet]))),
        ("inputs", "a baseline target of the wrong length", lambda: _run([
            MAIN, "--out", folder / "never", "--scenario_text", "{controller: {kind: "
            "impedance, impedance: {targets: {posture_stiffness: [1, 2, 3]}}}, "
            "simulation_duration: 0.2}"])),
        ("inputs", "15,000 waypoints (the scenario.yaml a run writes: 120k YAML nodes)",
         lambda: _run([ROOT / "diagrams" / "hold_home.py", "--out", folder / "never",
                       "--scenario_file", waypoints])),
        ("inputs", "a folder as arm.model", lambda: _run([
            MAIN, "--out", folder / "never", "--scenario_text",
            f"{{arm: {{model: '{ROOT / 'models' / 'rediestro'}'}}}}"])),
        ("inputs", "a symbolic-link loop as arm.model", lambda: _run([
            MAIN, "--out", folder / "never", "--scenario_text",
            f"{{arm: {{model: '{folder / 'loop_a.urdf'}'}}}}"])),
        ("inputs", "a symbolic-link loop as --out", lambda: _run([
            MAIN, "--out", folder / "loop_a.urdf", "--scenario_text", QUICK])),
        # the adversarial pass after the table above (68 cases, 24 found bad)
        ("one writer", "a main run through a link to a study's runs/<id>", lambda: (
            (folder / "link_to_point").symlink_to(next((folder / "kinds" / "runs").iterdir())),
            _run([MAIN, "--out", folder / "link_to_point", "--scenario_text", QUICK]))[1]),
        ("one writer", "a main run into another run's figures/", lambda: (
            _run([MAIN, "--out", folder / "r0", "--scenario_text", QUICK]),
            _run([MAIN, "--out", folder / "r0" / "figures", "--scenario_text", QUICK]))[1]),
        ("one writer", "a study inside another study's runs/", lambda: _run(
            [STUDY, b, "--out", folder / "kinds" / "runs" / "nested", *quiet])),
        ("one writer", "--overwrite of a study whose runs/ holds a study", lambda: (
            (folder / "kinds" / "runs" / "nested").mkdir(),
            (folder / "kinds" / "runs" / "nested" / "study_identity.json").write_text(
                '{"identity": "x", "points": 1}'),
            _run([STUDY, b, "--out", folder / "kinds", "--overwrite", *quiet]))[2]),
        ("results table", "results.csv with a row twice (a resume)", lambda: (
            _duplicate_first_row(folder / "kinds"),
            _run([STUDY, _study_file(folder, "kinds", "{controller.kind: [tjhic, osc]}"),
                  "--out", folder / "kinds", *quiet]))[1]),
        ("results table", "results.csv without its status column (--summary)", lambda: (
            _drop_column(folder / "doc", "status"),
            _run([STUDY, "--summary", folder / "doc"]))[1]),
        ("cache", "TJHIC_DRAKE_CACHE relative (relcache)", lambda: (
            lambda done: (done[0], done[1] + f"\nconverted into {folder / 'relcache'}: "
                          f"{any((folder / 'relcache').rglob('*.obj'))}"))(_run(
                [MAIN, "--out", folder / "ur5_e", *ur5],
                env=cache_env(TJHIC_DRAKE_CACHE="relcache"), cwd=folder))),
        ("study fields", "metrics: [status] (text)", lambda: _run([STUDY, _study_file(
            folder, "text_metric", "{desired_force: [-10.0]}", "metrics: [status]\n"),
            "--out", folder / "text_metric", *quiet])),
        ("study fields", "pass_if on a grid column (controller.kind equals osc)", lambda: (
            lambda done: (done[0], done[1] + "\n" + _passed_line(folder / "by_kind")))(
                _run([STUDY, _study_file(folder, "by_kind", "{controller.kind: [tjhic, osc]}",
                                         "pass_if: {controller.kind: {equals: osc}}\n"),
                      "--out", folder / "by_kind", *quiet]))),
        ("study fields", "--doc whose studies/ is a file", lambda: (
            (folder / "docs_here").mkdir(), (folder / "docs_here" / "studies").write_text(""),
            _run([STUDY, b, "--out", folder / "doc_studies", "--doc",
                  folder / "docs_here" / "d.md", *quiet]))[2]),
        ("inputs", "--out '~/run' (a quoted ~)", lambda: (
            lambda done: (done[0], done[1] + f"\nwritten in HOME: "
                          f"{(folder / 'home' / 'run' / 'metrics.json').exists()}, a '~' "
                          f"folder made: {(folder / '~').exists()}"))(_run(
                [MAIN, "--out", "~/run", "--scenario_text", QUICK],
                env=cache_env(HOME=str(folder / "home")), cwd=folder))),
    ]


def _duplicate_first_row(study_out: Path) -> None:
    csv = study_out / "results.csv"
    lines = csv.read_text().splitlines()
    csv.write_text("\n".join(lines + [lines[1]]) + "\n")


def _drop_column(study_out: Path, column: str) -> None:
    import pandas as pd

    csv = study_out / "results.csv"
    pd.read_csv(csv).drop(columns=column).to_csv(csv, index=False)


def _cut(path: Path, size: int) -> None:
    path.write_bytes(path.read_bytes()[:size])


def _drop_parquet_row(study_out: Path) -> None:
    import pandas as pd

    table = pd.read_parquet(study_out / "results.parquet")
    table.iloc[:-1].to_parquet(study_out / "results.parquet")


def _summary_line(out: Path) -> str:
    import pandas as pd

    table = pd.read_csv(out / "results.csv")
    return "doc rows: " + ", ".join(f"{kind} {status}" for kind, status in
                                    zip(table["controller.kind"], table["status"]))


def _passed_line(out: Path) -> str:
    import pandas as pd

    table = pd.read_csv(out / "results.csv")
    return "passed: " + ", ".join(f"{kind} {passed}" for kind, passed in
                                  zip(table["controller.kind"], table["passed"]))


def _doc_file(path: Path) -> Path:
    path.write_text("# doc\n\n<!-- doc: begin -->\n<!-- doc: end -->\n")
    return path


def _doc_cell(path: Path) -> str:
    rows = [line for line in path.read_text().splitlines() if line.startswith("| ")]
    cells = rows[-1].split(" | ") if rows else []
    return f"doc cell: {cells[0].lstrip('| ')}" if cells else "doc: no table"


def third_pass_rows(folder: Path) -> list:
    rows = ["| class | case | exit | stderr lines | what it printed |", "|---|---|---|---|---|"]
    for kind, case, attempt in third_pass_cases(folder):
        start = time.perf_counter()
        code, stderr = attempt()
        wall = time.perf_counter() - start
        lines = [line for line in stderr.strip().splitlines() if line.strip()]
        errors = [line for line in lines if line.startswith(("error:", "warning:", "doc",
                                                             "rebuilt"))]
        text = (errors or lines or ["(nothing)"])[0]
        text = text if len(text) <= 200 else text[:197] + "..."
        text = text.replace(str(folder), "<tmp>").replace("|", "/")
        rows.append(f"| {kind} | {case} | {code} | {len(lines)} | `{text}` ({wall:.0f} s) |")
        print(rows[-1], flush=True)
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true",
                        help="replace the tables in docs/robustness.md")
    parser.add_argument("--only", choices=["second", "third"],
                        help="only this pass's table")
    args = parser.parse_args()
    tables = {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        if args.only != "third":
            tables[(BEGIN, END)] = second_pass_rows(folder / "second")
        if args.only != "second":
            (folder / "third").mkdir()
            tables[(BEGIN_3, END_3)] = third_pass_rows(folder / "third")
    if args.write:
        doc = DOC.read_text()
        for (begin, end), rows in tables.items():
            start, stop = doc.index(begin) + len(begin), doc.index(end)
            doc = doc[:start] + "\n" + "\n".join(rows) + "\n" + doc[stop:]
        DOC.write_text(doc)
        print(f"wrote {DOC}")
    return 0


def second_pass_rows(folder: Path) -> list:
    folder.mkdir()
    rows = ["| case | exit | stderr lines | what it printed, or left on disk |",
            "|---|---|---|---|"]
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
    return rows


if __name__ == "__main__":
    sys.exit(main())
