"""A misspelled field is one line naming its whole path and the section's valid names, in
every input path: --scenario_text, a scenario file, a study's overrides. Walks every
section of the scenario's schema (nested sections, list items, tagged variants)."""

import subprocess
import sys
import typing

import pytest
import yaml

from tjhic_drake.errors import ConfigurationError
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.scenario import Scenario, load_scenario
from tjhic_drake.validation import _schema_fields

MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"
NAME = "simulation_surface_cleaning"
WRONG = "zz_misspelled"


def sections(schema, path=(), tag=None):
    """(path, the section's schema, its tag) of every section below ``schema``: its
    fields that are sections, through Optional, lists (one item) and tagged unions."""
    fields = _schema_fields(schema)
    yield path, schema, tag
    for name, kind in fields.items():
        for sub, variant_tag in _section_types(kind):
            index = (0,) if typing.get_origin(kind) in (list, typing.List) else ()
            yield from sections(sub, path + (name,) + index, variant_tag)


def _ours(kind) -> bool:
    """A section this project's scenario defines, or Drake's plant and directives (not
    Drake's Transform and its random variants)."""
    return _schema_fields(kind) is not None and kind.__module__.startswith(
        ("tjhic_drake", "pydrake.multibody"))


def _section_types(kind):
    origin, args = typing.get_origin(kind), typing.get_args(kind)
    if origin in (list, typing.List) and args:
        yield from _section_types(args[0])
    elif origin is typing.Union:
        options = [a for a in args if a is not type(None) and _ours(a)]
        tagged = sum(1 for a in args if a is not type(None)) > 1
        for a in options:
            yield a, (f"!{a.__name__}" if tagged else None)
    elif _ours(kind):
        yield kind, None


SECTIONS = [(p, s, t) for p, s, t in sections(Scenario)]


def nest(path, leaf):
    """The YAML data that puts ``leaf`` at ``path`` (a list index makes a one-item list)."""
    for key in reversed(path):
        leaf = [leaf] if isinstance(key, int) else {key: leaf}
    return leaf


def dotted(path) -> str:
    out = ""
    for key in path:
        out += f"[{key}]" if isinstance(key, int) else (f".{key}" if out else key)
    return out


def test_the_walk_covers_the_scenario_s_sections():
    names = {dotted(p) for p, _, _ in SECTIONS}
    for section in ("", "controller", "controller.atjcm", "controller.gain_rule",
                    "controller.additional_tasks[0]", "controller.osc.targets",
                    "station.force_sensor", "surface", "task.waypoints[0]", "figures[0]",
                    "watchdog", "hardware.safety", "plant_config"):
        assert section in names, section
    assert len(SECTIONS) > 25


@pytest.mark.parametrize("path,schema,tag", SECTIONS, ids=[dotted(p) or "top" for p, _, _
                                                            in SECTIONS])
def test_a_misspelled_field_in_every_section_names_its_path(path, schema, tag):
    """In --scenario_text: the error's field is the misspelled one's whole path, and it
    lists the section's own field names."""
    leaf = {WRONG: 1}
    text = yaml.safe_dump(nest(path, leaf), default_flow_style=True)
    if tag:   # a tagged variant (!PostureTask ...): the tag goes before its mapping
        text = text.replace("{" + WRONG, f"{tag} {{" + WRONG)
    with pytest.raises(ConfigurationError) as error:
        load_scenario(MAIN, NAME, text)
    expected = f"{dotted(path)}.{WRONG}" if path else WRONG
    assert error.value.field == expected
    message = str(error.value)
    assert "is not a field" in message
    assert all(name in message for name in _schema_fields(schema))


NUMBER_FIELDS = [(path + (name,), tag) for path, schema, tag in SECTIONS
                 if schema.__module__.startswith("tjhic_drake")
                 for name, kind in _schema_fields(schema).items() if kind is float]


@pytest.mark.parametrize("path,tag", NUMBER_FIELDS,
                         ids=[dotted(p) for p, _ in NUMBER_FIELDS])
def test_a_word_for_a_number_in_every_section_names_its_path(path, tag):
    """A word where a number goes (every float field of this project's sections): one
    error naming the field's whole path, "must be a number" (Drake's reader alone says
    "could not convert string to float" and names none)."""
    text = yaml.safe_dump(nest(path, "abc"), default_flow_style=True)
    if tag:
        text = text.replace("{" + path[-1], f"{tag} {{" + path[-1], 1)
    with pytest.raises(ConfigurationError) as error:
        load_scenario(MAIN, NAME, text)
    assert error.value.field == dotted(path), str(error.value)
    assert "must be a number" in str(error.value)


@pytest.mark.parametrize("text, field, says", [
    ("{task: {path: raster, raster: [0.1, 0.1]}}", "task.raster", "section"),
    ("{task: {path: spiral, spiral: null}}", "task.spiral", "section"),
    ("{task: {path: raster, raster: {size: abc}}}", "task.raster.size", "list"),
    ("{task: {path: raster, raster: {size: [[0.1, 0.1], 0.1]}}}", "task.raster.size[0]",
     "number"),
    ("{surface: {compliant: surface, materials: [3]}}", "surface.materials[0]",
     "section"),
])
def test_a_value_of_the_wrong_shape_names_its_path(text, field, says):
    with pytest.raises(ConfigurationError) as error:
        load_scenario(MAIN, NAME, text)
    assert error.value.field == field and says in str(error.value), str(error.value)


def test_a_misspelled_field_in_a_scenario_file_and_in_a_study(tmp_path):
    """A scenario file: the same line, exit 2 from a diagram script. A study's
    overrides: refused when the study loads, naming the field."""
    bad = tmp_path / "bad.scenario.yaml"
    bad.write_text((MAIN.read_text()).replace("simulation_duration: 150.0",
                                              "simulation_duration: 150.0\n  simulation_duraton: 3", 1))
    with pytest.raises(ConfigurationError,
                       match="simulation_duraton.*did you mean simulation_duration"):
        load_scenario(bad, NAME)
    run = subprocess.run([sys.executable, str(DIAGRAMS_DIR / f"{NAME}.py"),
                          "--scenario_file", str(bad), "--scenario_name", NAME,
                          "--out", str(tmp_path / "out")], capture_output=True, text=True)
    assert run.returncode == 2
    assert run.stderr.strip().count("\n") == 0 and "simulation_duraton" in run.stderr
    from tjhic_drake.studies.study_config import load_study

    study = tmp_path / "s.study.yaml"
    study.write_text(f"base: {{scenario_file: {MAIN}, scenario_name: {NAME}, overrides: "
                     "{controller: {control_rate: 500}}}\ngrid: {desired_force: [-10.0]}\n")
    with pytest.raises(ConfigurationError, match=r"controller\.control_rate.*control_period"):
        load_study(study)
