"""A study, described as data: a base scenario and the points to run from it.

A study file (``*.study.yaml``) holds::

    base:                          # the scenario every point starts from
      scenario_file: diagrams/simulation_surface_cleaning.scenario.yaml
      scenario_name: simulation_surface_cleaning
      overrides: {simulation_duration: 5.0}
    grid:                          # the product of value lists, by dotted field path
      desired_force: [-10.0, -20.0]
      surface.stiffness: [5000.0, 20000.0]
      controller.atjcm.K_p: {scale: [0.5, 1.0, 2.0]}   # factors on the base's value
    points:                        # explicit points, each with a name
    - {name: heavy_model, overrides: {controller: {controller_model: {mass_scale: 1.2}}}}
    random:                        # samples from named distributions
      samples: 20
      seed: 1
      fields:
        surface.stiffness: {log_uniform: [1000.0, 100000.0]}
        desired_force: {uniform: [-40.0, -5.0]}
    cases:                         # optional: named bases, each crossed with the grid
    - name: panda_main             # (column "case"; its tags are columns too)
      scenario_file: diagrams/simulation_surface_cleaning.scenario.yaml
      scenario_name: panda
      overrides: {simulation_duration: 10.0}
      tags: {task: main}
    metrics: [force_error_steady_max_N, position_error_max_m]   # drawn and summarized
    pass_if:                       # criteria on metrics.json, for every point
      status: completed
      force_error_steady_rms_N: {max: 1.0}
    criteria:                      # named sets of criteria: a point's pass_if may name one
      soft: {status: completed, force_error_moving_rms_N: {max: 2.0}}
    pass_if_by: [task, controller.control_period]   # a grid point's set: "main@0.002"
    time_limit: 300                # s of wall time per point
    record: false                  # the Meshcat recording (off unless asked for)

Only ``base`` is required. The points are the grid's product, then the listed points,
then the random samples (any of them, together); with none of them the study is the
base alone. With ``cases``, the grid is crossed with them: each case is a base of its
own (its scenario file and name, the base's by default, and its overrides on top of the
base's), and its name and ``tags`` are columns of its points. A grid value may be
``{scale: [factors]}`` (on the base's value) or ``{of: FIELD, times: [factors]}`` (on
the point's own value of another field, e.g. a delay of 0 and 1 control period). A
listed point's ``pass_if`` (criteria, or the name of a set in ``criteria``) replaces the
study's for the metrics it names; ``pass_if_by`` names the set of a grid point by its
values of the given columns, joined with ``@`` (numbers as %g), where such a set
exists. A scenario file path is relative to the study file's folder, or else to the
working folder.

Every point is resolved here, in the calling process, into the whole scenario as YAML
text (Drake's yaml_dump_typed), validated like any scenario; that text is what a worker
receives, and its SHA-256 is the point's id. A field path that is not a scenario field,
a value of the wrong kind, or an invalid scenario is a ConfigurationError naming the
study's field, before anything runs.
"""

import dataclasses as dc
import hashlib
import itertools
import json
import math
import typing
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from tjhic_drake.errors import ConfigurationError, config_error
from tjhic_drake.run.scenario import (
    Scenario,
    apply_overrides,
    load_scenario,
    parse_scenario_yaml,
    read_scenario_file,
)
from tjhic_drake.studies.results_table import STATUSES

if typing.TYPE_CHECKING:
    from tjhic_drake.run.scenario import Scenario

#: The study file's top-level keys.
STUDY_KEYS = ("base", "cases", "grid", "points", "random", "metrics", "pass_if",
              "pass_if_by", "criteria", "time_limit", "record")
#: what a bad study file's line asks for
STUDY_FILE_FIX = "give the path of a study file, e.g. scripts/studies/smallest.study.yaml"
#: Distributions a random field may be drawn from, and how many parameters each takes.
DISTRIBUTIONS = {"uniform": 2, "log_uniform": 2, "normal": 2, "choice": None}
#: Criteria a metric may be held to.
COMPARISONS = ("max", "min", "equals")


@dc.dataclass
class Point:
    """One run of a study.

    Attributes:
        id: 12 hex digits of the SHA-256 of ``scenario_yaml``.
        label: the point's name (listed points) or its field values, for people.
        fields: the point's own values, by column name (a field path; ``<path>.scale``
            for a factor; ``name`` for a listed point).
        scenario_yaml: the whole resolved scenario, as yaml_dump_typed writes it.
        pass_if: the criteria it is judged by.
    """

    id: str
    label: str
    fields: dict
    scenario_yaml: str
    pass_if: dict


@dc.dataclass
class Study:
    """A study file, read and expanded (module docstring)."""

    path: Path
    points: typing.List[Point]
    swept: typing.List[str]           # the grid's columns, in order (for the figures)
    metrics: typing.List[str]
    time_limit: float
    text: str                         # the study file as written


def load_study(path: "str | Path") -> Study:
    """Reads, validates and expands a study file (module docstring)."""
    path = Path(path)
    text = read_scenario_file(path, "study file", STUDY_FILE_FIX)
    data = parse_scenario_yaml(text, f"study file {path}")
    unknown = sorted(set(data) - set(STUDY_KEYS))
    if unknown:
        raise ConfigurationError(unknown[0], f"{unknown[0]} (study file {path}): is not a "
                                 f"study field; they are {', '.join(STUDY_KEYS)}")
    base = _base_scenario(data.get("base"), path, bool(data.get("record", False)))
    time_limit = data.get("time_limit", 600.0)
    if not isinstance(time_limit, (int, float)) or isinstance(time_limit, bool) \
            or not 0 < time_limit < math.inf:
        raise config_error("time_limit", time_limit, "must be a positive, finite number of "
                           "seconds (the wall time a point may take)" + _yaml_hint(time_limit))
    metrics = data.get("metrics", []) or []
    if not isinstance(metrics, list) or not all(isinstance(m, str) for m in metrics):
        raise config_error("metrics", metrics, "must be a list of metric names (the keys "
                           "of a run's metrics.json, e.g. force_error_steady_max_N)")
    for i, metric in enumerate(metrics):      # a misspelled one drew no figure, exit 0
        _check_criterion_name(metric, f"metrics[{i}]")
        if metric in TEXT_COLUMNS:            # (drawn after every point had run)
            raise config_error(f"metrics[{i}]", metric, "is text, not a number: a study's "
                               "metrics are drawn over its swept fields; give numeric "
                               "ones, e.g. force_error_steady_max_N")
    columns = _point_columns(data)
    pass_if = _criteria(data.get("pass_if", {}) or {}, "pass_if", columns)
    sets = data.get("criteria", {}) or {}
    if not isinstance(sets, dict):
        raise config_error("criteria", sets, "must map names to sets of criteria")
    sets = {name: _criteria(rules, f"criteria.{name}", columns)
            for name, rules in sets.items()}
    by = data.get("pass_if_by", []) or []
    if not isinstance(by, list) or not all(isinstance(c, str) for c in by):
        raise config_error("pass_if_by", by, "must be a list of column names (grid "
                           "fields, case tags), e.g. [task, controller.control_period]")
    _check_size(data)
    points, swept = [], []
    cases = _cases(data.get("cases"), data.get("base"), path,
                   bool(data.get("record", False))) if data.get("cases") else [(None, {}, base)]
    if data.get("grid") or data.get("cases"):
        for case, tags, case_base in cases:
            grid_points, swept = _grid(data.get("grid") or {}, case_base)
            for label, fields, overrides, criteria in grid_points:
                columns = ({"case": case, **tags} if case is not None else {}) | fields
                chosen = _set_by(by, columns, sets)
                points.append((label, columns, overrides, chosen, case_base))
        if data.get("cases"):
            swept = ["case"] + swept
        _check_sets_by(by, points, sets)
    for i, entry in enumerate(data.get("points", []) or []):
        points.append(_listed(entry, i, sets) + (base,))
    random_points = []
    if data.get("random"):
        drawn = _random(data["random"], base)
        random_points = [(label, fields) for label, fields, _, _ in drawn]
        points += [point + (base,) for point in drawn]
    if not any(data.get(key) for key in ("grid", "cases", "points", "random")):
        points.append(("base", {}, {}, {}, base))
    resolved, seen, arms = [], {}, {}
    for label, fields, overrides, criteria, point_base in points:
        where = _where(label, fields)
        scenario = _apply(point_base, overrides, where)
        _check_joint_lists(scenario, where, arms)
        scenario_yaml = yaml_dump_typed(scenario)
        point_id = hashlib.sha256(scenario_yaml.encode()).hexdigest()[:12]
        if point_id in seen:
            if label is None and fields and random_points and \
                    (label, fields) in random_points:
                continue            # a random draw that repeats one: the same point
            raise ConfigurationError(where, f"{where}: resolves to the same scenario as "
                                     f"{seen[point_id]}; every point must differ")
        seen[point_id] = where
        resolved.append(Point(point_id, label or ", ".join(
            f"{k}={v}" for k, v in fields.items()), fields, scenario_yaml,
            {**pass_if, **criteria}))
    return Study(path, resolved, swept, metrics, float(time_limit), text)


def _check_joint_lists(scenario, where: str, arms: dict) -> None:
    """A point's per-joint lists against its arm (run.checks.check_joint_lists), as a
    run checks them at load: a grid over K_p lists of the wrong length ran every point
    to a failed row. The arm's model (0.1 s) is built once per distinct arm, in
    ``arms``."""
    from tjhic_drake.run.checks import check_joint_lists

    key = repr((scenario.directives, scenario.station.end_effector_frame,
                scenario.controller.controller_model, scenario.arm,
                scenario.station.robot_model))
    try:
        if key not in arms:
            arms[key] = scenario.arm_model()
        check_joint_lists(scenario, arms[key])
    except ConfigurationError as e:
        raise ConfigurationError(e.field, f"{where}: {e}") from None


def study_base(path: "str | Path") -> dict:
    """The ``base`` of a study file, its scenario file made absolute: for a study built
    on another's scenario (the tests, the benchmark and the controller comparison use
    the robustness campaign's window)."""
    path = Path(path)
    base = dict(parse_scenario_yaml(read_scenario_file(path, "study file", STUDY_FILE_FIX),
                                    f"study file {path}")["base"])
    file = Path(str(base["scenario_file"]))
    if not file.is_absolute() and (path.parent / file).exists():
        base["scenario_file"] = str((path.parent / file).resolve())
    return base


def _cases(cases, base, path: Path, record: bool) -> list:
    """[(name, tags, base scenario)] of a study's ``cases`` (module docstring)."""
    if not isinstance(cases, list) or not cases:
        raise config_error("cases", cases, "must be a list of {name: NAME, scenario_file: "
                           "FILE, scenario_name: NAME, overrides: {...}, tags: {...}}")
    base = base if isinstance(base, dict) else {}
    out, names = [], set()
    for i, case in enumerate(cases):
        field = f"cases[{i}]"
        if not isinstance(case, dict) or not isinstance(case.get("name"), str):
            raise config_error(field, case, "must be {name: NAME, ...} (name required)")
        unknown = sorted(set(case) - {"name", "scenario_file", "scenario_name",
                                      "overrides", "tags"})
        if unknown:
            raise config_error(f"{field}.{unknown[0]}", case[unknown[0]], "is not a field "
                               "of a case (name, scenario_file, scenario_name, "
                               "overrides, tags)")
        if case["name"] in names:
            raise config_error(f"{field}.name", case["name"], "names two cases")
        names.add(case["name"])
        tags = case.get("tags", {}) or {}
        if not isinstance(tags, dict) or "case" in tags:
            raise config_error(f"{field}.tags", tags, "must map column names (not "
                               "'case') to values")
        overrides = case.get("overrides", {}) or {}
        if not isinstance(overrides, dict):
            raise config_error(f"{field}.overrides", overrides, "must be a mapping of "
                               "scenario fields")
        spec = {"scenario_file": case.get("scenario_file", base.get("scenario_file")),
                "scenario_name": case.get("scenario_name", base.get("scenario_name")),
                "overrides": _merge(base.get("overrides", {}) or {}, overrides)}
        try:
            scenario = _base_scenario(spec, path, record)
        except ConfigurationError as e:
            raise ConfigurationError(e.field, f"{field} ({case['name']}): {e}") from None
        out.append((case["name"], tags, scenario))
    return out


def _check_sets_by(by: list, points: list, sets: dict) -> None:
    """pass_if_by names columns the grid points have, and at least one grid point's name
    in them names a criteria set (a point whose name names none is judged by pass_if
    alone, as documented; but when none does, a misspelled column or set applied no
    criteria at all, exit 0)."""
    if not by:
        return
    columns = set().union(*(set(fields) for _, fields, _, _, _ in points))
    for i, column in enumerate(by):
        if column not in columns:
            raise config_error(f"pass_if_by[{i}]", column, "is no column of the grid's "
                               f"points; they are {', '.join(sorted(columns))}")
    if points and not any(chosen for _, _, _, chosen, _ in points):
        fields = points[0][1]
        raise config_error("pass_if_by", by, f"names no criteria set for any point (for "
                           f"{_where(None, fields)}: '{_set_name(by, fields)}'; criteria has "
                           f"{', '.join(sorted(sets)) or 'no sets'})")


def _set_name(columns: list, values: dict) -> str:
    """The name of a grid point's criteria set: its ``values`` of ``columns`` joined
    with "@" (module docstring), floats as %g."""
    return "@".join(f"{v:g}" if isinstance(v, float) else str(v)
                    for v in (values.get(column) for column in columns))


def _set_by(columns: list, values: dict, sets: dict) -> dict:
    """The criteria set ``_set_name`` names, or {} if there is none of that name."""
    return sets.get(_set_name(columns, values), {}) if columns else {}


def _base_scenario(base, path: Path, record: bool):
    unknown = sorted(set(base) - {"scenario_file", "scenario_name", "overrides"}) \
        if isinstance(base, dict) else []
    if unknown:                 # (first: a misspelled scenario_file is named as such)
        raise config_error(f"base.{unknown[0]}", base[unknown[0]], "is not a field of "
                           "base (scenario_file, scenario_name, overrides)")
    if not isinstance(base, dict) or "scenario_file" not in base:
        raise config_error("base", base, "must give the base scenario: {scenario_file: "
                           "FILE, scenario_name: NAME, overrides: {...}}")
    file = Path(str(base["scenario_file"]))
    if not file.is_absolute() and (path.parent / file).exists():
        file = path.parent / file
    overrides = base.get("overrides", {}) or {}
    if not isinstance(overrides, dict):
        raise config_error("base.overrides", overrides, "must be a mapping of scenario "
                           "fields")
    scenario = load_scenario(file, base.get("scenario_name"), json.dumps(overrides),
                             file_field="base.scenario_file")
    return apply_overrides(scenario, json.dumps({"visualization": {
        "enabled": record, "record": record}}))


#: the most points a study may hold: each is resolved (about 56 ms and 3 kB) before any
#: runs, and run for its simulated time; past this, split the study
MAX_STUDY_POINTS = 20_000


def _check_size(data: dict) -> None:
    """The number of points the study file asks for, counted from its axes' lengths
    before any point is resolved (a 10⁶-point grid resolved for 16 hours with no output,
    10¹² raised a MemoryError): refused past MAX_STUDY_POINTS, naming the field."""
    if "grid" in data and data["grid"] in ({}, None, []):
        raise config_error("grid", data["grid"], "is empty: give fields and their values, "
                           "e.g. {surface.stiffness: [5000.0, 20000.0]}, or leave grid out")
    grid = data.get("grid") or {}
    size = 1
    if isinstance(grid, dict):
        for values in grid.values():
            if isinstance(values, dict):
                values = values.get("scale", values.get("times", []))
            size *= len(values) if isinstance(values, list) else 1
    cases = data.get("cases") or []
    points = data.get("points") or []
    random = data.get("random") or {}
    samples = random.get("samples", 0) if isinstance(random, dict) else 0
    parts = {"grid": size * (len(cases) if isinstance(cases, list) and cases else 1)
             if grid or cases else 0,
             "points": len(points) if isinstance(points, list) else 0,
             "random.samples": samples if isinstance(samples, int)
             and not isinstance(samples, bool) else 0}
    total = sum(parts.values())
    if total > MAX_STUDY_POINTS:
        crossed = isinstance(cases, list) and len(cases) > 1 and grid
        asked = [name for name, count in parts.items() if count]
        field = ("random.samples" if parts["random.samples"] > MAX_STUDY_POINTS
                 else "cases x grid" if crossed else asked[0] if len(asked) == 1
                 else " + ".join(asked))
        sizes = (f" ({len(cases)} cases x {size:,} grid points)" if crossed else
                 f" ({', '.join(f'{name} {parts[name]:,}' for name in asked)})"
                 if len(asked) > 1 else "")
        raise ConfigurationError(field, (
            f"{field}: the study asks for {total:,} points{sizes}, more than "
            f"{MAX_STUDY_POINTS:,}"
            f" (resolving them alone would take about {total * 0.056 / 3600:.1f} h, before "
            "any runs); split it into studies of fewer points"))


def _grid(grid, base) -> tuple[list, list]:
    if not isinstance(grid, dict):
        raise config_error("grid", grid, "must map field paths to lists of values, e.g. "
                           "{surface.stiffness: [5000.0, 20000.0]}")
    axes, columns = [], []
    for path, values in grid.items():
        field = f"grid.{path}"
        _check_path(path, field)
        if isinstance(values, dict) and set(values) == {"scale"}:
            factors = values["scale"]
            if not _is_number_list(factors) or not factors:
                raise config_error(f"{field}.scale", factors, "must be a list of numbers "
                                   "(factors on the base scenario's value)")
            current = _get(base, path)
            axes.append([(f"{path}.scale", f, _set({}, path, _scaled(current, f, field)))
                         for f in factors])
            columns.append(f"{path}.scale")
        elif isinstance(values, dict) and set(values) == {"of", "times"}:
            of, factors = values["of"], values["times"]
            if not isinstance(of, str):
                raise config_error(f"{field}.of", of, "must name a field path")
            _check_path(of, f"{field}.of")
            if not _is_number_list(factors) or not factors:
                raise config_error(f"{field}.times", factors, "must be a list of numbers "
                                   f"(factors on the point's value of {of})")
            axes.append([(f"{path}.times", f, ("of", path, of, f)) for f in factors])
            columns.append(f"{path}.times")
        elif isinstance(values, list) and values:
            axes.append([(path, v, _set({}, path, v)) for v in values])
            columns.append(path)
        else:
            raise config_error(field, values, "must be a non-empty list of values, "
                               "{scale: [factors]} or {of: FIELD, times: [factors]}")
    points = []
    for combination in itertools.product(*axes):
        fields, overrides, relative = {}, {}, []
        for column, value, override in combination:
            fields[column] = value
            if isinstance(override, tuple):
                relative.append(override)
            else:
                overrides = _merge(overrides, override)
        for _, path, of, factor in relative:
            current = _lookup(overrides, of)
            if current is None:
                current = _get(base, of)
            overrides = _merge(overrides, _set({}, path, _scaled(
                current, factor, f"grid.{path}.times")))
        points.append((None, fields, overrides, {}))
    return points, columns


def _lookup(tree: dict, path: str):
    """The value at the dotted ``path`` of nested mappings, None if absent."""
    node = tree
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            return None
        node = node[key]
    return node


def _listed(entry, i: int, sets: dict):
    field = f"points[{i}]"
    if not isinstance(entry, dict) or not isinstance(entry.get("name"), str):
        raise config_error(field, entry, "must be {name: NAME, overrides: {...}, pass_if: "
                           "{...}} (name required)")
    unknown = sorted(set(entry) - {"name", "overrides", "pass_if", "what"})
    if unknown:
        raise config_error(f"{field}.{unknown[0]}", entry[unknown[0]], "is not a field of "
                           "a point (name, what, overrides, pass_if)")
    overrides = entry.get("overrides", {}) or {}
    if not isinstance(overrides, dict):
        raise config_error(f"{field}.overrides", overrides, "must be a mapping of "
                           "scenario fields")
    criteria = entry.get("pass_if", {}) or {}
    if isinstance(criteria, str):
        if criteria not in sets:
            raise config_error(f"{field}.pass_if", criteria, "names no set of criteria; "
                               f"the study's criteria are {', '.join(sets) or 'none'}")
        criteria = sets[criteria]
    criteria = _criteria(criteria, f"{field}.pass_if")
    return entry["name"], {"name": entry["name"], "what": entry.get("what", "")}, \
        overrides, criteria


def _random(spec, base) -> list:
    if not isinstance(spec, dict) or set(spec) - {"samples", "seed", "fields"}:
        raise config_error("random", spec, "must be {samples: N, seed: S, fields: "
                           "{path: {uniform: [low, high]}, ...}}")
    samples, seed = spec.get("samples"), spec.get("seed", 0)
    if not isinstance(samples, int) or isinstance(samples, bool) or samples < 1:
        raise config_error("random.samples", samples, "must be a whole number >= 1")
    if not isinstance(seed, int) or isinstance(seed, bool):
        raise config_error("random.seed", seed, "must be a whole number")
    fields = spec.get("fields") or {}
    if not isinstance(fields, dict) or not fields:
        raise config_error("random.fields", fields, "must map field paths to "
                           "distributions, e.g. {desired_force: {uniform: [-40, -5]}}")
    for path, distribution in fields.items():
        field = f"random.fields.{path}"
        _check_path(path, field)
        if not isinstance(distribution, dict) or len(distribution) != 1 \
                or next(iter(distribution)) not in DISTRIBUTIONS:
            raise config_error(field, distribution, "must be one of {uniform: [low, "
                               "high]}, {log_uniform: [low, high]}, {normal: [mean, "
                               "std]}, {choice: [values]}")
        kind, parameters = next(iter(distribution.items()))
        count = DISTRIBUTIONS[kind]
        if not isinstance(parameters, list) or not parameters or (
                count is not None and (len(parameters) != count
                                       or not _is_number_list(parameters))):
            raise config_error(f"{field}.{kind}", parameters,
                               "must be a non-empty list of values" if count is None else
                               f"must be {count} numbers")
        if kind == "log_uniform" and min(parameters) <= 0:
            raise config_error(f"{field}.{kind}", parameters, "must be positive")
        if count is not None and not all(math.isfinite(v) for v in parameters):
            raise config_error(f"{field}.{kind}", parameters, "must be finite numbers")
        if kind in ("uniform", "log_uniform") and not parameters[0] < parameters[1]:
            raise config_error(f"{field}.{kind}", parameters, "must be [low, high] with low "
                               "< high")
        if kind == "normal" and not parameters[1] >= 0:
            raise config_error(f"{field}.{kind}", parameters, "must be [mean, std] with std "
                               ">= 0")
    rng = np.random.default_rng(seed)
    points = []
    for _ in range(samples):
        values, overrides = {}, {}
        for path, distribution in fields.items():
            kind, p = next(iter(distribution.items()))
            if kind == "uniform":
                value = float(rng.uniform(p[0], p[1]))
            elif kind == "log_uniform":
                value = float(np.exp(rng.uniform(np.log(p[0]), np.log(p[1]))))
            elif kind == "normal":
                value = float(rng.normal(p[0], p[1]))
            else:
                value = p[int(rng.integers(len(p)))]
            values[path] = value
            overrides = _merge(overrides, _set({}, path, value))
        points.append((None, values, overrides, {}))
    return points


def _point_columns(data: dict) -> tuple:
    """The columns a study's points add to the table, as its file names them: the grid's
    fields, the random draw's, the cases' tags and ``case`` (a criterion may compare
    them, with text too: controller.kind equals osc)."""
    columns = []
    if isinstance(data.get("grid"), dict):
        columns += [str(k) for k in data["grid"]]
    if isinstance(data.get("random"), dict) and isinstance(data["random"].get("fields"),
                                                             dict):
        columns += [str(k) for k in data["random"]["fields"]]
    if isinstance(data.get("cases"), list):
        columns.append("case")
        for case in data["cases"]:
            if isinstance(case, dict) and isinstance(case.get("tags"), dict):
                columns += [str(k) for k in case["tags"]]
    return tuple(columns)


def _criteria(criteria, field: str, columns: tuple = ()) -> dict:
    """{metric: {max|min|equals: value}} (or ``status: completed``), checked; ``columns``:
    the points' own columns (_point_columns), which may be named too, with any value."""
    if not isinstance(criteria, dict):
        raise config_error(field, criteria, "must map metric names to {max: value}, "
                           "{min: value} or {equals: value}")
    checked = {}
    for metric, rule in criteria.items():
        if metric == "status" and not isinstance(rule, dict):
            rule = {"equals": rule}
        if not isinstance(rule, dict) or len(rule) != 1 or \
                next(iter(rule)) not in COMPARISONS:
            raise config_error(f"{field}.{metric}", rule, "must be {max: value}, {min: "
                               "value} or {equals: value}")
        if metric not in columns:
            _check_criterion_name(metric, f"{field}.{metric}")
        (comparison, value), = rule.items()
        if metric == "status" and (comparison != "equals" or value not in STATUSES):
            raise config_error(f"{field}.status", rule, "must be one of "
                               f"{', '.join(STATUSES)} (a point's status)")
        number = isinstance(value, (int, float)) and not isinstance(value, bool) and \
            math.isfinite(value)
        if comparison in ("max", "min") and not number:
            raise config_error(f"{field}.{metric}.{comparison}", value, "must be a finite "
                               "number" + _yaml_hint(value))
        if comparison == "equals" and metric not in TEXT_COLUMNS + columns and not number:
            raise config_error(f"{field}.{metric}.equals", value, f"must be a finite number "
                               f"({metric} is a number)" + _yaml_hint(value))
        checked[metric] = rule
    return checked


#: the columns a criterion may compare with text (every other is a number)
TEXT_COLUMNS = ("status", "verdict", "files_not_written", "reason")


def _yaml_hint(value) -> str:
    """The note for a number YAML 1.1 read as text (1e-9: no dot, so not a float)."""
    if isinstance(value, str):
        try:
            float(value)
        except ValueError:
            return ""
        return f" (YAML reads {value} as text: write it with a dot, e.g. 1.0e-9)"
    return ""


#: the columns a criterion may name besides the metrics registry's: the runner's own and
#: what a run's metrics.json adds to the registry's (its verdict)
ROW_COLUMNS = ("status", "reason", "wall_s", "cpu_s", "verdict", "torque_peak_fraction",
               "files_not_written")


def _check_criterion_name(name: str, field: str) -> None:
    """A criterion names a column the table will have (a misspelled one would fail every
    point, after all of them had run)."""
    import difflib

    from tjhic_drake.run.metrics import METRICS

    known = list(METRICS) + list(ROW_COLUMNS)
    if name not in known:
        close = difflib.get_close_matches(name, known, n=3)
        raise ConfigurationError(field, (
            f"{field}: '{name}' is no metric nor column of the results table"
            + (f"; did you mean {', '.join(close)}?" if close else
               "; the metrics are tjhic_drake/run/metrics.py's")))


def passes(row: dict, criteria: dict) -> tuple[bool, list]:
    """(whether ``row`` meets every criterion, the names of those it fails). A metric
    the run did not produce (None, or missing) fails its criterion."""
    failed = []
    for metric, rule in criteria.items():
        (comparison, bound), = rule.items()
        value = row.get(metric)
        if value is None or (isinstance(value, float) and np.isnan(value)):
            ok = False
        elif comparison == "max":
            ok = value <= bound
        elif comparison == "min":
            ok = value >= bound
        else:
            ok = value == bound
        if not ok:
            failed.append(metric)
    return not failed, failed


def _where(label, fields) -> str:
    if label:
        return f"points[{label}]"
    return "point {" + ", ".join(f"{k}: {v}" for k, v in fields.items()) + "}"


def _apply(base, overrides: dict, where: str):
    if not overrides:
        return base
    try:
        return apply_overrides(base, json.dumps(overrides))
    except ConfigurationError as e:
        raise ConfigurationError(e.field, f"{where}: {e}") from None


def _check_path(path: str, field: str) -> None:
    """The dotted ``path`` must name a field of Scenario (through nested dataclasses and
    Drake's schema classes); the error lists the fields there are."""
    node = Scenario
    walked = []
    for key in path.split("."):
        names = _field_names(node)
        if names is None:
            return                      # below a list or a mapping: Drake checks it
        if key not in names:
            where = ".".join(walked) or "the scenario"
            raise ConfigurationError(field, f"{field}: '{key}' is not a field of {where}; "
                                     f"its fields are {', '.join(sorted(names))}")
        walked.append(key)
        node = names[key]


def _field_names(node) -> "dict | None":
    """{name: type} of a dataclass or a Drake schema class, None for anything else."""
    if dc.is_dataclass(node):
        hints = typing.get_type_hints(node)
        return {f.name: _unwrap(hints.get(f.name)) for f in dc.fields(node)}
    fields = getattr(node, "__fields__", None)
    if fields:
        return {f.name: _unwrap(f.type) for f in fields}
    return None


def _unwrap(kind):
    """The type inside Optional[...]; None for lists and other containers."""
    args = typing.get_args(kind)
    if typing.get_origin(kind) is typing.Union:
        inner = [a for a in args if a is not type(None)]
        return inner[0] if len(inner) == 1 else None
    return None if typing.get_origin(kind) is not None else kind


def _get(scenario: "Scenario", path: str):
    node = scenario
    for key in path.split("."):
        node = getattr(node, key)
    return node


def _scaled(value, factor: float, field: str):
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value) * factor
    if _is_number_list(value):
        return [float(v) * factor for v in value]
    raise config_error(f"{field}.scale", factor, "needs a number or a list of numbers "
                       f"in the base scenario, which has {value!r} there")


def _is_number_list(value) -> bool:
    return isinstance(value, list) and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)


def _set(tree: dict, path: str, value) -> dict:
    """``tree`` with ``value`` at the dotted ``path`` (nested mappings)."""
    keys = path.split(".")
    node = tree
    for key in keys[:-1]:
        node = node.setdefault(key, {})
    node[keys[-1]] = value
    return tree


def _merge(a: dict, b: dict) -> dict:
    """``a`` and ``b`` merged, nested mappings key by key."""
    merged = dict(a)
    for key, value in b.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _merge(merged[key], value)
        else:
            merged[key] = value
    return merged
