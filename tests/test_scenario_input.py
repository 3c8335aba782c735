"""Every bad input is one line and exit 2, by class (issue: reliability, second pass).

Classes: scenario files that are missing, folders, not text, not YAML, not a scenario,
too large or alias bombs; --scenario_text likewise; unknown scenario names; unknown
model names and model files Drake cannot use; non-finite numbers in any field (every
float of a fully populated scenario is tried); physical limits (joint limits, a log that
cannot fit, periods shorter than the plant's step). Also the repeat promise of the
README (a run's scenario.yaml runs again as it is) and the YAML round trip of every
field.
"""

import copy
import dataclasses as dc
import io
import math
import subprocess
import sys

import numpy as np
import pytest
import yaml
from pydrake.common.yaml import yaml_dump_typed

from tjhic_drake.errors import MAX_MESSAGE_CHARS, ConfigurationError
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.execute import execute_run, run_script
from tjhic_drake.run.scenario import (
    MAX_FIGURES,
    MAX_SCENARIO_BYTES,
    MAX_YAML_NODES,
    Scenario,
    dump_scenario,
    load_scenario,
)
from tjhic_drake.run.signal_log import load_log

MAIN = "simulation_surface_cleaning"
MAIN_FILE = DIAGRAMS_DIR / f"{MAIN}.scenario.yaml"


def run_cli(capsys, tmp_path, *argv):
    """The main script's entry point in-process: (exit status, stdout, stderr)."""
    with pytest.raises(SystemExit) as exit_info:
        run_script(MAIN, "test", MAIN, ["--out", str(tmp_path / "out"), *argv])
    out, err = capsys.readouterr()
    return exit_info.value.code, out, err


def assert_one_line(code, err, *words):
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ") and "Traceback" not in err
    assert len(lines[0]) <= MAX_MESSAGE_CHARS + 40
    for word in words:
        assert word in lines[0], (word, lines[0])


def _alias_bomb() -> str:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    for i in range(1, 9):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]")
    return "\n".join(lines) + "\n"


# (case, file content (None: no file; "DIR": a folder), words the line must name)
FILE_CASES = [
    ("missing file", None, ["--scenario_file", "no such file"]),
    ("a folder", "DIR", ["--scenario_file", "is a folder"]),
    ("binary", b"\x89PNG\r\n\x1a\n\x00\xff\xfe", ["--scenario_file", "not a text"]),
    ("YAML syntax", "a: [1,\n", ["--scenario_file", "not valid YAML", "line 2"]),
    ("tab indentation", "a:\n\tb: 1\n", ["--scenario_file", "not valid YAML"]),
    ("two documents", "a: 1\n---\nb: 2\n", ["--scenario_file", "not valid YAML"]),
    ("not a mapping", "- 1\n- 2\n", ["--scenario_file", "not a scenario"]),
    ("a scalar", "hello\n", ["--scenario_file", "not a scenario"]),
    ("empty", "", ["--scenario_file", "not a scenario"]),
    ("too large", "x: " + "1" * (MAX_SCENARIO_BYTES + 10) + "\n",
     ["--scenario_file", "bytes", "at most"]),
    ("alias bomb", _alias_bomb(), ["--scenario_file", f"{MAX_YAML_NODES:,}"]),
    ("recursive alias", "a: &a [*a]\n", ["--scenario_file"]),
    ("nested 5000 deep", "a: " + "[" * 5000 + "]" * 5000 + "\n",
     ["--scenario_file", "nests deeper"]),
    ("named scenario not a mapping", "only: 3\n", ["--scenario_name", "not a scenario"]),
    ("unknown field", "only: {desierd_force: -20}\n", ["desierd_force"]),
]


@pytest.mark.parametrize("case,content,words", FILE_CASES, ids=[c[0] for c in FILE_CASES])
def test_bad_scenario_file_is_one_line(case, content, words, capsys, tmp_path):
    path = tmp_path / "scenario.yaml"
    if content == "DIR":
        path.mkdir()
    elif isinstance(content, bytes):
        path.write_bytes(content)
    elif content is not None:
        path.write_text(content)
    code, out, err = run_cli(capsys, tmp_path, "--scenario_file", str(path))
    assert_one_line(code, err, *words)
    assert not (tmp_path / "out" / "metrics.json").exists()


TEXT_CASES = [
    ("YAML syntax", "{a: [1,", ["--scenario_text", "not valid YAML", "column"]),
    ("not a mapping", "[1, 2]", ["--scenario_text", "not a scenario"]),
    ("too large", "{x: " + "1" * (MAX_SCENARIO_BYTES + 10) + "}", ["--scenario_text", "bytes"]),
    ("alias bomb", _alias_bomb(), ["--scenario_text", "YAML nodes"]),
    ("wrong type", "{simulation_duration: [1, 2]}", ["simulation_duration"]),
    ("unknown tag", "{controller: {additional_tasks: [!NoSuchTask {joint: 2}]}}",
     ["NoSuchTask"]),
]


@pytest.mark.parametrize("case,text,words", TEXT_CASES, ids=[c[0] for c in TEXT_CASES])
def test_bad_scenario_text_is_one_line(case, text, words, capsys, tmp_path):
    code, out, err = run_cli(capsys, tmp_path, "--scenario_text", text)
    assert_one_line(code, err, *words)


MODEL_CASES = [
    ("unknown robot model", "{station: {robot_model: iiwa}}",
     ["station.robot_model", "rediestro"]),
    ("missing directive file", "{directives: [{add_directives: {file: "
     "'package://tjhic_drake/nothing.dmd.yaml'}}]}", ["directives", "does not exist"]),
    ("unknown package", "{directives: [{add_model: {name: arm, file: "
     "'package://no_such_package/arm.urdf'}}]}", ["directives", "no_such_package"]),
    ("a model file that does not parse", "{directives: [{add_model: {name: arm, file: "
     "'package://tjhic_drake/package.xml'}}]}", ["directives"]),
    ("weld to a frame that is not there", "{directives: [{add_directives: {file: "
     "'package://tjhic_drake/surface_cleaning.dmd.yaml'}}, {add_weld: {parent: world, "
     "child: 'nothing::base'}}]}", ["directives"]),
    ("unknown frame", "{station: {end_effector_frame: 'eraser_pad::tip'}}",
     ["station.end_effector_frame", "no such frame"]),
]


@pytest.mark.parametrize("case,text,words", MODEL_CASES, ids=[c[0] for c in MODEL_CASES])
def test_models_drake_cannot_use_are_one_line(case, text, words, capsys, tmp_path):
    code, out, err = run_cli(capsys, tmp_path, "--scenario_text", text)
    assert_one_line(code, err, *words)


def test_a_file_of_several_scenarios_needs_a_name_and_lists_them(capsys, tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text("first: {simulation_duration: 1}\nsecond: {simulation_duration: 2}\n")
    code, out, err = run_cli(capsys, tmp_path, "--scenario_file", str(path))
    assert_one_line(code, err, "--scenario_name", "first", "second")
    code, out, err = run_cli(capsys, tmp_path, "--scenario_file", str(path),
                             "--scenario_name", "third")
    assert_one_line(code, err, "'third'", "first", "second")
    # a single scenario needs no name
    single = tmp_path / "one.yaml"
    one = MAIN_FILE.with_name("experiment_force_regulation.scenario.yaml")
    single.write_text(one.read_text())
    assert load_scenario(single).simulation_duration == \
        load_scenario(one, "experiment_force_regulation").simulation_duration


def test_physical_limits_are_refused_at_load(capsys, tmp_path):
    code, out, err = run_cli(capsys, tmp_path, "--scenario_text",
                             "{initial_position: [0, 0, 0, 3.5, 0, 0, 0]}")
    assert_one_line(code, err, "initial_position", "joint 4", "outside its limits")
    for field, text in (
            ("logging.period", "{logging: {period: 0.0005}}"),
            ("watchdog.period", "{watchdog: {period: 0.0002}}"),
            ("visualization.publish_period", "{visualization: {publish_period: 0.0001}}")):
        code, out, err = run_cli(capsys, tmp_path, "--scenario_text", text)
        assert_one_line(code, err, field, "plant_config.time_step")


def test_a_log_that_cannot_fit_is_refused_with_its_size(capsys, tmp_path):
    """1e9 s at 10 ms: 1e11 samples of ~100 values, about 80 TB; the estimate in the
    message is checked against duration / period × values × 8."""
    code, out, err = run_cli(capsys, tmp_path, "--scenario_text",
                             "{simulation_duration: 1e9, visualization: {enabled: false}}")
    assert_one_line(code, err, "simulation_duration", "100,000,000,001 samples", "TB")
    values = int(err.split(" samples of ")[1].split(" values")[0])
    terabytes = float(err.split(" values (")[1].split(" TB")[0])
    assert terabytes == pytest.approx((1e9 / 0.01 + 1) * values * 8 / 1e12, rel=1e-2)
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


# -- non-finite numbers, in every field ------------------------------------------------


def full_scenario() -> Scenario:
    """The main scenario with every optional list filled in, so that every field of the
    schema holds a value (what the NaN sweep and the round trip walk over)."""
    text = """{
      task: {waypoints: [{time: 0}, {time: 5, offset: [0, 0.1, 0], rpy_deg: [180, 0, 0]},
                         {time: 8, position: [0.5, 0.1, 0.3]}],
             force_breakpoints: [[0, 0], [1, -10], [2, -20]],
             selection: [{start_time: 0, S: [1, 1, 0, 1, 1, 1]},
                         {start_time: 3, S: [1, 1, 0, 1, 1, 1]}]},
      station: {joint_friction: {coulomb: [1, 1, 1, 1, 1, 1, 1],
                                 viscous: [1, 1, 1, 1, 1, 1, 1]}},
      controller: {atjcm: {K_p: [650, 650, 650, 450, 450, 450, 50],
                           sigma: [8, 8, 8, 15, 22, 22, 22], K_v: [35, 35, 35, 25, 20, 15, 5],
                           task_damping_matrix: [[9, 0, 0, 0, 0, 0, 0], [0, 9, 0, 0, 0, 0, 0],
                             [0, 0, 9, 0, 0, 0, 0], [0, 0, 0, 9, 0, 0, 0], [0, 0, 0, 0, 9, 0, 0],
                             [0, 0, 0, 0, 0, 9, 0], [0, 0, 0, 0, 0, 0, 9]]},
                   gain_rule: {stiffness: [1e5, 1e5, 1e5, 2.7e4, 2.7e4, 2.7e4, 2e4],
                               force_bound: [4000, 4000, 4000, 900, 900, 900, 400]}},
      figures: [{kind: force, name: f, title: t, ylim: [-25, 0]}],
    }"""
    return load_scenario(MAIN_FILE, MAIN, text)


def float_fields(value, path=""):
    """(path, setter) of every float of ``value``: dataclasses, Drake's serializable
    types, lists."""
    if isinstance(value, bool):
        return
    if dc.is_dataclass(value):
        names = [f.name for f in dc.fields(value)]
    elif hasattr(type(value), "__fields__"):
        names = [f.name for f in type(value).__fields__]
    elif isinstance(value, list):
        for i, item in enumerate(value):
            if isinstance(item, float):
                yield f"{path}[{i}]", (value, i)
            else:
                yield from float_fields(item, f"{path}[{i}]")
        return
    else:
        return
    for name in names:
        item = getattr(value, name)
        child = f"{path}.{name}" if path else name
        if isinstance(item, float):
            yield child, (value, name)
        else:
            yield from float_fields(item, child)


def _set(target, key, number):
    if isinstance(key, int):
        target[key] = number
    else:
        setattr(target, key, number)


def test_every_float_field_refuses_nan_and_infinity_naming_it():
    base = full_scenario()
    paths = [path for path, _ in float_fields(base)]
    assert len(paths) > 150                         # every gain, limit, time, ...
    assert "task.force_breakpoints[1][1]" in paths
    assert "plant_config.penetration_allowance" in paths
    assert "controller.atjcm.task_damping_matrix[6][6]" in paths
    assert "station.actuation_delay" in paths
    for i, (path, _) in enumerate(float_fields(base)):
        scenario = copy.deepcopy(base)
        target, key = dict(float_fields(scenario))[path]
        _set(target, key, [math.nan, math.inf, -math.inf][i % 3])
        text = yaml_dump_typed(scenario)
        with pytest.raises(ConfigurationError) as error:
            load_scenario(None, None, text)
        assert error.value.field == path, (path, str(error.value))
        assert "finite" in str(error.value)


def test_metrics_json_is_strict_with_undefined_values_as_null():
    from tjhic_drake.run.metrics import metrics_json
    import json
    text = metrics_json({"status": "aborted", "a": math.nan, "b": [1.0, -math.inf],
                         "c": 2.5})
    data = json.loads(text, parse_constant=lambda c: pytest.fail(f"{c} in metrics.json"))
    assert data["a"] is None and data["b"] == [1.0, None] and data["c"] == 2.5
    assert set(data["undefined"]) == {"a", "b[1]"}


# -- the YAML round trip of every field, and the repeat promise -----------------------


def test_every_field_round_trips_through_yaml(tmp_path):
    scenario = full_scenario()
    assert scenario.task.force_breakpoints == [[0.0, 0.0], [1.0, -10.0], [2.0, -20.0]]
    path = tmp_path / "scenario.yaml"
    dump_scenario(scenario, path)
    again = load_scenario(path)
    assert yaml_dump_typed(again) == yaml_dump_typed(scenario)
    for (p1, (t1, k1)), (p2, (t2, k2)) in zip(float_fields(scenario), float_fields(again)):
        assert p1 == p2
        a = t1[k1] if isinstance(k1, int) else getattr(t1, k1)
        b = t2[k2] if isinstance(k2, int) else getattr(t2, k2)
        assert a == b, p1
    # every field that is a dataclass of ours compares equal as a whole
    for field in dc.fields(Scenario):
        value = getattr(scenario, field.name)
        if dc.is_dataclass(value):
            assert getattr(again, field.name) == value, field.name


def test_a_runs_scenario_yaml_repeats_the_run(capsys, tmp_path):
    """The README's promise: --scenario_file out/<script>/scenario.yaml repeats the run
    (no --scenario_name), sample for sample."""
    text = "{simulation_duration: 0.4, visualization: {enabled: false}}"
    first = tmp_path / "first"
    execute_run(load_scenario(MAIN_FILE, MAIN, text), first, progress=False,
                stream=io.StringIO())
    with pytest.raises(SystemExit) as exit_info:
        run_script(MAIN, "test", MAIN, ["--scenario_file", str(first / "scenario.yaml"),
                                        "--out", str(tmp_path / "again")])
    assert exit_info.value.code == 0, capsys.readouterr().err
    log1, _ = load_log(first / "log.npz")
    log2, _ = load_log(tmp_path / "again" / "log.npz")
    assert log1.keys() == log2.keys()
    for name in log1:
        np.testing.assert_array_equal(log1[name], log2[name], err_msg=name)


@pytest.mark.parametrize("limit", ["MAX_YAML_NODES", "MAX_SCENARIO_BYTES"])
def test_what_a_run_writes_it_accepts_back(limit, monkeypatch, tmp_path):
    """A compact input (waypoints as ``{time: t}``) that is written out 3-4 times larger
    (every field of each waypoint) is refused at load, naming task.waypoints, instead of
    running and writing a scenario.yaml no load accepts (33,000 waypoints wrote 1.47 MB).
    The count the line suggests loads, and its written form loads back. The limit is
    lowered here (the rule is the same) so that the test parses thousands of nodes, not
    hundreds of thousands."""
    from tjhic_drake.run import scenario as scenario_module

    base = load_scenario(MAIN_FILE, MAIN)
    written = len(yaml_dump_typed(base).encode())
    # a limit the base fits with room for about 400 waypoints, in bytes or in nodes
    monkeypatch.setattr(scenario_module, limit, written + 400 * 60 if limit ==
                        "MAX_SCENARIO_BYTES" else 6_000)

    def waypoints(n):
        return "{task: {waypoints: [" + ", ".join(f"{{time: {0.01 * i:g}}}"
                                                for i in range(n)) + "]}}"

    text = waypoints(1500)
    size = (len(text.encode()) if limit == "MAX_SCENARIO_BYTES" else
            scenario_module._count_nodes(yaml.compose(text), "text"))
    assert size < getattr(scenario_module, limit)        # the input itself fits
    with pytest.raises(ConfigurationError) as refused:
        load_scenario(MAIN_FILE, MAIN, text)
    message = str(refused.value)
    assert refused.value.field == "task.waypoints" and "1,500 entries" in message
    suggested = int(message.split("give at most about ")[1].split(" ")[0].replace(",", ""))
    assert 0 < suggested < 1500
    accepted = load_scenario(MAIN_FILE, MAIN, waypoints(suggested))
    path = tmp_path / "scenario.yaml"
    dump_scenario(accepted, path)
    again = load_scenario(path)
    assert len(again.task.waypoints) == suggested
    assert yaml_dump_typed(again) == yaml_dump_typed(accepted)


def test_a_baseline_target_of_the_wrong_length_is_bad_input_and_leaves_no_folder(tmp_path):
    """impedance targets with three posture stiffnesses on a 7-joint arm (one additional
    task): exit 2 naming the field (it ran, and aborted on a numpy broadcasting error),
    and the --out it would have made is not left behind empty."""
    out = tmp_path / "never"
    done = subprocess.run(
        [sys.executable, str(DIAGRAMS_DIR / "simulation_surface_cleaning.py"), "--out",
         str(out), "--scenario_text", "{controller: {kind: impedance, impedance: {targets: "
         "{posture_stiffness: [1, 2, 3]}}}, simulation_duration: 0.2}"],
        capture_output=True, text=True, timeout=300)
    assert done.returncode == 2
    errors = [l for l in done.stderr.splitlines() if l.startswith("error:")]
    assert len(errors) == 1 and "controller.impedance.targets.posture_stiffness" in errors[0]
    assert "must hold 1 numbers" in errors[0]
    assert not out.exists()


def test_arm_model_paths_a_folder_and_a_relative_file(tmp_path, monkeypatch):
    """A folder given as arm.model says it is one (and what is in it); a relative file is
    made absolute at load, so the scenario.yaml a run writes repeats from any folder."""
    from tjhic_drake.errors import ConfigurationError
    from tjhic_drake.models import MODELS_DIR
    from tjhic_drake.run.scenario import apply_overrides, load_scenario

    main = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"
    scenario = load_scenario(main, "panda")
    folder = MODELS_DIR / "rediestro"
    with pytest.raises(ConfigurationError, match=r"arm.model = .*is a folder.*rediestro.sdf"):
        apply_overrides(scenario, f"{{arm: {{model: '{folder}'}}}}").arm_model()
    monkeypatch.chdir(MODELS_DIR)
    relative = apply_overrides(scenario, "{arm: {model: rediestro/rediestro.sdf, "
                                         "base_link: link0, mount_link: flange}}")
    assert relative.arm.model == str(MODELS_DIR / "rediestro" / "rediestro.sdf")


def _broken_path(folder, kind: str, suffix: str):
    """(path, the words its error must hold) of a path that exists as a name but not as
    a file: a loop of two symbolic links, a link to nothing, or a path through a file."""
    if kind == "loop":
        (folder / f"loop_a{suffix}").symlink_to(folder / f"loop_b{suffix}")
        (folder / f"loop_b{suffix}").symlink_to(folder / f"loop_a{suffix}")
        return folder / f"loop_a{suffix}", "loop of symbolic links"
    if kind == "dangling link":
        (folder / f"dangling{suffix}").symlink_to(folder / f"nothing{suffix}")
        return folder / f"dangling{suffix}", "symbolic link to"
    (folder / "a_file").write_text("")
    return folder / "a_file" / f"arm{suffix}", "a file where its path needs a folder"


@pytest.mark.parametrize("kind", ["loop", "dangling link", "through a file"])
@pytest.mark.parametrize("field", ["--scenario_file", "arm.model", "--out", "mesh"])
def test_broken_paths_name_their_own_field(field, kind, capsys, tmp_path):
    """A symbolic-link loop gave "no such file" for --scenario_file, "File exists" for
    --out, and a raw RuntimeError blaming the directives for arm.model (Path.resolve
    raises on a loop). Each path field now names itself and says what is wrong."""
    suffix = {"--scenario_file": ".yaml", "arm.model": ".urdf", "--out": "",
              "mesh": ".stl"}[field]
    path, words = _broken_path(tmp_path, kind, suffix)
    if field == "mesh":         # a mesh of an arm's model file
        from pydrake.multibody.parsing import PackageMap

        from tjhic_drake.arms.model_file import prepared_model

        urdf = tmp_path / "arm.urdf"
        urdf.write_text(f'<robot name="r"><link name="a"><visual><geometry><mesh '
                        f'filename="{path}"/></geometry></visual></link></robot>')
        with pytest.raises(ConfigurationError) as refused:
            prepared_model(urdf, PackageMap(), False, [], "arm.model")
        assert refused.value.field == "arm.model", refused.value
        assert f"its mesh '{path}'" in str(refused.value) and words in str(refused.value)
        return
    if field == "--scenario_file":
        argv = ["--scenario_file", str(path)]
    elif field == "arm.model":
        argv = ["--scenario_text", f"{{arm: {{model: '{path}'}}}}"]
    else:
        argv = ["--scenario_text", "{simulation_duration: 0.1}"]
    with pytest.raises(SystemExit) as exit_info:
        run_script(MAIN, "test", MAIN, ["--out", str(path if field == "--out" else
                                                     tmp_path / "out"), *argv])
    assert_one_line(exit_info.value.code, capsys.readouterr().err, f"{field} = ", words)


def test_keep_collision_needs_the_fallback_contact_model(capsys, tmp_path):
    """arm.keep_collision with strict hydroelastic contact was accepted, and the ur5 run
    aborted at 0.2 s ("a contact surface between a pair of geometries without
    hydroelastic representation"): one line at load naming both fields. With the
    fallback model the run completes past its first contact query."""
    code, _, err = run_cli(capsys, tmp_path, "--scenario_name", "ur5", "--scenario_text",
                           "{arm: {keep_collision: true}}")
    assert_one_line(code, err, "arm.keep_collision", "hydroelastic_with_fallback")
    scenario = load_scenario(MAIN_FILE, "ur5", "{arm: {keep_collision: true}, plant_config: "
                             "{contact_model: hydroelastic_with_fallback}, "
                             "simulation_duration: 0.3, visualization: {enabled: false}}")
    metrics = execute_run(scenario, tmp_path / "kept", progress=False, stream=io.StringIO())
    assert metrics["status"] == "completed", metrics["reason"]


def test_long_lists_are_bounded_or_linear(capsys, tmp_path):
    """3000 figures drew for 250 s after the run, deaf to SIGTERM: refused at load,
    naming figures. 33,000 force breakpoints (within the load limits) took 101 s to
    build, one interpolation per breakpoint over the whole list: now one vectorized
    interpolation, and the run builds; the CTGM's per-tick segment lookup bisects."""
    figures = ", ".join(f"{{kind: force, name: f{i}}}" for i in range(MAX_FIGURES + 1))
    code, _, err = run_cli(capsys, tmp_path, "--scenario_text", f"{{figures: [{figures}]}}")
    assert_one_line(code, err, "figures", f"more than {MAX_FIGURES}")
    from tjhic_drake.controller.ctgm import TaskConfig

    n = 5000
    task = TaskConfig(force_breakpoints=[[1e-3 * i, -10.0 - i % 7] for i in range(n - 1)]
                      + [[1e-3 * (n - 1), -20.0]])
    times, values = task.force_profile(-20.0)
    for start, end in ((0.0, math.inf), (1.2345, 2.5), (4.0, 4.0005)):
        inside = [t for t in times if start <= t < end] + [start, end if
                                                            math.isfinite(end) else times[-1]]
        expected = max(abs(float(np.interp(t, times, values))) for t in inside)
        assert task.max_force_between(start, end, -20.0) == expected


def test_a_scenario_named_like_a_field_is_read_by_its_name(tmp_path):
    """A file whose one scenario is called ``arm`` (a field's name), asked for by
    --scenario_name: read as that scenario, not as bare fields with an odd arm."""
    from tjhic_drake.run.scenario import load_scenario

    path = tmp_path / "named.yaml"
    path.write_text("arm:\n  simulation_duration: 0.3\n  desired_force: -12.0\n"
                    "  directives:\n  - add_directives: {file: "
                    "'package://tjhic_drake/surface_cleaning.dmd.yaml'}\n"
                    "  station: {robot_model: rediestro}\n")
    scenario = load_scenario(path, "arm")
    assert scenario.simulation_duration == 0.3 and scenario.desired_force == -12.0
    assert scenario.arm is None


def test_the_scenario_reader_reads_what_drake_s_yaml_load_reads(tmp_path):
    """parse_scenario_yaml reads a valid text once with libyaml; it must give exactly
    Drake's yaml_load (Python's reader) on every shipped scenario and study, on a
    tagged mapping and on private root keys, and a text libyaml refuses still gets
    the Python reader's line and column."""
    from pathlib import Path

    from pydrake.common.yaml import yaml_load

    from tjhic_drake.run.scenario import parse_scenario_yaml

    root = Path(__file__).resolve().parents[1]
    files = sorted(root.glob("diagrams/*.yaml")) + sorted(root.glob("scripts/studies/*.yaml"))
    assert len(files) >= 8
    texts = [f.read_text() for f in files] + [
        yaml_dump_typed(full_scenario()),
        "_template: &t {a: 1.0}\nscenario: {x: *t, y: !Gaussian {mean: 2.0, std: 4.0}}\n"]
    for text in texts:
        assert parse_scenario_yaml(text, "text") == yaml_load(data=text)
    with pytest.raises(ConfigurationError) as error:
        parse_scenario_yaml("a: 1\n b: [2\n", "--scenario_text")
    # (libyaml says "not allowed in this context"; the messages are Python's reader's)
    assert "line 2, column 3: mapping values are not allowed here" in str(error.value)
