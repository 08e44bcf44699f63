"""Hostile input: every mutated copy of a shipped scenario, and every bad flag,
either loads (and builds) or stops with exit code 2 and one line naming the
field or flag; never another exception."""

import dataclasses
import math
import os
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydrake.common.yaml import yaml_load_typed

from diagrams.__main__ import main
from diagrams.running.run import KINDS
from diagrams.loading.scenario_io import (ScenarioError, load_scenario, parse_set, scenario_ids,
                                          scenario_path)
from diagrams.loading.yaml_files import TAG_KEY, yaml_data, yaml_text
from diagrams.sweeps.sweep_file import SWEEP_DIR

SCHEMAS = {k: v.schema for k, v in KINDS.items()}
WRONG_TYPES = ["eight", "", [1, 2], [], {"a": 1}, {}, True, None, 5, 5.5, "1e30"]
MUTATIONS = ["type", "non_finite", "sign", "zero", "scale", "length", "unknown", "remove",
             "duplicate", "tag"]
WRONG_TAGS = ["!NoSuchClass", "!Rannc", "!Adaptive", "!TipOverSpec", None]  # None: no tag


def nodes(tree, path=()):
    """Every (path, value) below the root of a YAML tree (tags are not nodes:
    the mutation "tag" changes them)."""
    items = tree.items() if isinstance(tree, dict) else (
        enumerate(tree) if isinstance(tree, list) else ())
    for key, value in items:
        if key == TAG_KEY:
            continue
        yield path + (key,), value
        yield from nodes(value, path + (key,))


def parent_of(tree, path):
    for key in path[:-1]:
        tree = tree[key]
    return tree


@st.composite
def mutated_scenarios(draw):
    """(YAML text, what was done) of one shipped scenario with one mutation."""
    name = draw(st.sampled_from(scenario_ids()))
    tree = yaml_data(scenario_path(name).read_text())
    path, value = draw(st.sampled_from(list(nodes(tree))))
    parent, key = parent_of(tree, path), path[-1]
    mutation = draw(st.sampled_from(MUTATIONS))
    numbers = [i for i, v in enumerate(value) if isinstance(v, (int, float))
               and not isinstance(v, bool)] if isinstance(value, list) else []
    if mutation == "type":
        parent[key] = draw(st.sampled_from(WRONG_TYPES))
    elif mutation == "non_finite":
        bad = draw(st.sampled_from([math.nan, math.inf, -math.inf]))
        if numbers:
            value[draw(st.sampled_from(numbers))] = bad
        else:
            parent[key] = bad
    elif mutation in ("sign", "zero", "scale"):
        factors = {"sign": [-1], "zero": [0], "scale": [1e12, 1e-12]}[mutation]
        factor = draw(st.sampled_from(factors))
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            parent[key] = value * factor
        elif numbers:
            i = draw(st.sampled_from(numbers))
            value[i] = value[i] * factor
    elif mutation == "length":
        if isinstance(value, list) and value:
            if draw(st.booleans()):
                value.append(value[-1])
            else:
                value.pop()
        else:
            parent[key] = [value]
    elif mutation == "unknown":
        target = value if isinstance(value, dict) else parent
        if isinstance(target, dict):
            target["no_such_field"] = 1.0
    elif mutation == "remove":
        parent.pop(key)
    elif mutation == "tag" and isinstance(value, dict):  # another tag, or none, or a new one
        tag = draw(st.sampled_from(WRONG_TAGS))
        if tag is None:
            value.pop(TAG_KEY, None)
        else:
            value[TAG_KEY] = tag
    text = yaml_text(tree)
    if mutation == "duplicate":  # YAML keeps the last of a key given twice
        lines = text.splitlines(keepends=True)
        keys = [i for i, line in enumerate(lines) if re.match(r"^\s*[A-Za-z_]\w*:", line)]
        i = draw(st.sampled_from(keys))
        lines.insert(i, lines[i].split(":")[0] + ": 1.0\n")
        text = "".join(lines)
    return text, f"{name}: {mutation} at {'.'.join(map(str, path))}"


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_scenarios())
def test_mutated_scenarios_load_or_stop_with_one_line(tmp_path_factory, case):
    text, what = case
    out = tmp_path_factory.getbasetemp() / "mutations"
    out.mkdir(exist_ok=True)
    path = out / "mutated.yaml"
    path.write_text(text)
    try:
        _, scenario = load_scenario(str(path), SCHEMAS)
    except ScenarioError as e:
        message = str(e)
        assert "\n" not in message and "field '" in message, (what, message)
        return
    # Accepted: it must build (a diagram nobody simulates here).
    try:
        KINDS[scenario.kind].build(scenario)
    except ScenarioError as e:
        assert "\n" not in str(e) and "field '" in str(e), (what, str(e))


def alias_bomb(levels=6):
    """A flow list of 10**levels values through aliases, a few dozen characters."""
    items = [f"&a0 [{', '.join(['1'] * 10)}]"] + [
        f"&a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, levels)]
    return f"[{', '.join(items)}]"


# Hostile YAML values (of --set, of a sweep's vary) whatever the field.
HOSTILE_VALUES = [
    "eight", "''", "[1, 2]", "[]", "{a: 1}", "{}", "true", "null", "5", "5.5", ".nan", ".inf",
    "-.inf", "-1", "0", "-0.5", "1.0e12", "10000000000", "100000000000000000000", "1.0e300",
    "-1.0e300", "!Rannc 5", "!Adaptive [1]", "!NoSuchClass {}", "&a [*a]",
    "[" * 40 + "]" * 40, "[" * 20000 + "]" * 20000, alias_bomb(), "[" + "0, " * 200000 + "0]",
]


def dotted(path):
    return ".".join(str(key) for key in path)


def derived_values(value):
    """Values near a field's own: its negation, a list one longer or shorter,
    a NaN inside."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return [yaml_text(-value, flow=True).strip().removesuffix("\n...").strip()]
    if isinstance(value, list) and value:
        return [yaml_text(value + value[-1:], flow=True).strip(),
                yaml_text(value[:-1], flow=True).strip(),
                yaml_text([math.nan] + value[1:], flow=True).strip()]
    return []


@st.composite
def hostile_sets(draw):
    """(scenario id, PATH=VALUE) with a hostile value at a field of a shipped
    scenario (or a path it does not have)."""
    name = draw(st.sampled_from(scenario_ids()))
    tree = yaml_data(scenario_path(name).read_text())
    paths = [(p, v) for p, v in nodes(tree) if p != ("kind",)]
    path, value = draw(st.sampled_from(paths + [(("no_such", "field"), None)]))
    text = draw(st.sampled_from(HOSTILE_VALUES + derived_values(value)))
    return name, f"{dotted(path)}={text}"


def assert_one_line_naming_the_field(err, what):
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), (what, err[:300])
    assert "--set " in lines[0] or "field '" in lines[0], (what, lines[0][:300])
    assert "Traceback" not in err


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(hostile_sets())
def test_hostile_set_values_run_or_stop_with_one_line(tmp_path, capsys, case):
    name, setting = case
    code = run_main([name, "--set", setting, "--duration", "0.01", "--no-plots",
                     "--out", str(tmp_path)])
    err = capsys.readouterr().err
    if code == 2:
        assert_one_line_naming_the_field(err, setting[:200])
    else:
        assert code in (0, 1), (setting[:200], code, err[:300])  # a valid run


@st.composite
def hostile_sweeps(draw):
    """(sweep YAML text, what was done): a shipped sweep with one field set
    to a hostile value, or one of its vary lists given one more such value."""
    name = draw(st.sampled_from(scenario_ids(SWEEP_DIR)))
    tree = yaml_data((SWEEP_DIR / f"{name}.yaml").read_text())
    tree["duration"] = 0.01
    path, value = draw(st.sampled_from(list(nodes(tree))))
    text = draw(st.sampled_from(HOSTILE_VALUES + derived_values(value)))
    parent, key = parent_of(tree, path), path[-1]
    if path[0] == "vary" and len(path) == 2 and draw(st.booleans()):
        parent[key] = value + ["__HOSTILE__"]  # one more point of the grid
    else:
        parent[key] = "__HOSTILE__"
    return (yaml_text(tree).replace("__HOSTILE__", text, 1),
            f"{name}: {dotted(path)} = {text[:80]}")


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(hostile_sweeps())
def test_hostile_sweep_files_load_or_stop_with_one_line(tmp_path_factory, case):
    """What `python -m diagrams sweep` checks before any worker starts (exit 2
    on ScenarioError): the file, then every run's scenario."""
    from diagrams.sweeps.sweep_file import load_sweep, sweep_runs
    text, what = case
    path = tmp_path_factory.getbasetemp() / "hostile_sweep.yaml"
    path.write_text(text)
    try:
        runs = sweep_runs(*load_sweep(str(path)))
    except ScenarioError as e:
        assert_one_line_naming_the_field(f"error: {e}", what)
        return
    for run in runs:  # accepted: every run's scenario loads as a worker loads it
        yaml_load_typed(schema=SCHEMAS[run.kind], data=run.text)


@pytest.mark.parametrize("argv, flag", [
    (["planar_adaptive", "--duration", "x"], "--duration"),
    (["planar_adaptive", "--duration", "nan"], "--duration"),
    (["planar_adaptive", "--duration", "-1"], "--duration"),
    (["planar_adaptive", "--duration", "1e-9"], "--duration"),  # shorter than a control period
    (["planar_adaptive", "--bogus"], "--bogus"),
    ([], "scenario"),
    (["no_such_scenario"], "no_such_scenario"),
    (["missing.yaml"], "missing.yaml"),
    (["reproduce", "--meshcat"], "--meshcat"),
])
def test_bad_flags_stop_with_one_line(capsys, argv, flag):
    assert run_main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "\n" not in err and flag in err


def run_main(argv):
    """main()'s exit code, also when argparse exits."""
    try:
        return main(argv)
    except SystemExit as e:
        return e.code


def test_bad_out_paths_stop_before_the_run(tmp_path, capsys):
    a_file = tmp_path / "a_file"
    a_file.write_text("not a folder")
    (tmp_path / "taken" / "planar_adaptive.npz").mkdir(parents=True)
    for out, reason in [(a_file, "is a file, not a folder"),
                        (a_file / "sub", "Not a directory"),
                        (tmp_path / "taken", "is a folder")]:
        assert main(["planar_adaptive", "--no-plots", "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("error: --out: ") and reason in err and "\n" not in err
    assert list((tmp_path / "taken").iterdir()) == [tmp_path / "taken" / "planar_adaptive.npz"]


def changed(name, old, new):
    """A shipped scenario's text with one change."""
    text = scenario_path(name).read_text()
    assert old in text
    return text.replace(old, new, 1)


EXTRA_TASK = "  - kind: joint_angle\n    index: 2\n    gain: [4.0]\n    reference_offset: [0.0]\n"


@pytest.mark.parametrize("text, expected", [
    # The examples, each refused with the field's name and what it must be.
    (changed("planar_adaptive", "duration: 8.0", 'duration: "eight"'),
     "field 'duration' must be a number, got 'eight'"),
    (changed("planar_adaptive", "gain: [5.0, 5.0]", "gain: 5.0"),
     "field 'tasks[0].gain' must be a list, got 5.0"),
    (changed("planar_adaptive", "kind: planar", "kind: [planar]"), "field 'kind' is ['planar']"),
    (changed("planar_adaptive", "duration: 8.0", "duration: 8.0\nduration: 9.0"),
     "field 'duration' is given twice (lines 4 and 5)"),
    (changed("planar_adaptive", "duration: 8.0", "duration: 8.0\ncontrol_period: 9.0"),
     "field 'control_period' must be shorter than duration = 8 s, got 9"),
    (changed("planar_adaptive", "reference_radius: 1.0", "reference_radius: -1.0"),
     "field 'tasks[0].reference_radius' must be non-negative"),
    (changed("planar_adaptive", "reference_rate: 0.25", "reference_rate: .nan"),
     "field 'tasks[0].reference_rate' must be finite, got nan"),
    (changed("planar_adaptive", "index: 1", "index: 1\n    damping_start_time: .nan"),
     "field 'tasks[2].damping_start_time' must be finite"),
    (changed("planar_adaptive", "duration: 8.0",
             "duration: 8.0\nsimulator_config: {target_realtime_rate: -1}"),
     "field 'simulator_config.target_realtime_rate' must be non-negative"),
    (changed("planar_adaptive", "duration: 8.0",
             "duration: 8.0\nsimulator_config: {integration_scheme: rk9}"),
     "field 'simulator_config.integration_scheme' is 'rk9', not one of"),
    (changed("planar_adaptive", "duration: 8.0", "duration: 8.0\nq0: [0.8727, .inf, -1.6, 0.85]"),
     "field 'q0[1]' must be finite, got inf"),
    (changed("planar_adaptive", "index: 4", "index: 1"),
     "field 'tasks[2]' (joint_angle 1) repeats tasks[1]"),
    (scenario_path("planar_adaptive").read_text() + EXTRA_TASK,
     "field 'tasks' has 5 task rows, more than the arm's 4 joints"),
    (changed("mm_egpm_fuzzy_nn", "num_hidden: 200", "num_hidden: 1000000000000"),
     "field 'controller.num_hidden' must be at most 10000"),
    (changed("mm_egpm_fuzzy_nn", "num_hidden: 200", "num_hidden: many"),
     "field 'controller.num_hidden' must be an integer, got 'many'"),
    (changed("mm_egpm_fuzzy_nn", "seed: 0", "seed: -1"),
     "field 'controller.seed' must be non-negative"),
    (changed("mm_egpm_fuzzy_nn", "- !TipOverSpec {}", "- [1, 2]"),
     "field 'objectives[1]' must be one of !ManipulabilitySpec, !TipOverSpec, "
     "!JointLimitsSpec, !ObstacleDistanceSpec, !JointAngleSpec (a tagged mapping, e.g. "
     "!ManipulabilitySpec {}), got a list"),
    # What a build refused, checked at load (issue 29 item 1).
    (changed("mm_egpm_fuzzy_nn", "- !TipOverSpec {}", "- !ManipulabilitySpec {w1_safe: 0.2}"),
     "field 'objectives[1]' repeats objectives[0] (manipulability); the objectives' names "
     "must be distinct"),
    (changed("mm_dls_gpm", "K_N: 0.0", "K_N: 0.0\n  objective: joint_limits"),
     "field 'controller.objective': 'joint_limits' is not one of the objectives "
     "(manipulability, tip_over)"),
    # Every size that allocates has a bound (item 2).
    (changed("mm_dls_gpm", "duration: 20.0",
             "duration: 20.0\nmodel_error: {control_delay: 10000000000}"),
     "field 'model_error.control_delay' must be at most 10000 periods, got 10000000000"),
    (changed("mm_dls_gpm", "duration: 20.0",
             "duration: 20.0\nmodel_error: {control_delay: -1}"),
     "field 'model_error.control_delay' must be non-negative"),
    (changed("planar_adaptive", "duration: 8.0", "duration: 8.0\ncontrol_period: 1e-12"),
     "field 'control_period' gives 8e+12 control steps in duration = 8 s, more than 1000000"),
    (changed("planar_adaptive", "duration: 8.0", "duration: 8.0\nlog_period: 1e-9"),
     "field 'log_period' gives 8e+09 log samples in duration = 8 s, more than 1000000"),
    (changed("planar_adaptive", "duration: 8.0",
             "duration: 8.0\nsimulator_config: {max_step_size: 1e-9}"),
     "field 'simulator_config.max_step_size' gives 8e+09 integrator steps"),
    (changed("planar_adaptive", "duration: 8.0", "duration: 1e7\ncontrol_period: 10.0"),
     "field 'log_period' gives 1e+09 log samples"),
    (changed("planar_adaptive", "duration: 8.0", "duration: 8.0\nmodel_error: "
             "{sensor_noise: {position_std: 0.001, seed: 100000000000000000000}}"),
     "field 'model_error.sensor_noise.seed' must be at most 2**63 - 1"),
    # YAML depth, aliases and tags (items 3, 5).
    (changed("planar_adaptive", "duration: 8.0", "duration: 8.0\nq0: &a [1, *a]"),
     "case.yaml: field 'q0[1]' is an alias of a value that holds it (a recursive anchor"),
    (changed("planar_adaptive", "duration: 8.0", "duration: 8.0\n" + "\n".join(
        f"x{i}: &x{i} [" + ", ".join([f"*x{i - 1}" if i else "1"] * 10) + "]"
        for i in range(10))), "case.yaml: field 'x4' expands to more than 100000 values"),
    (changed("planar_adaptive", "controller: !Adaptive", "controller: !Adaptive 5\nx:"),
     "case.yaml: field 'controller': the tag !Adaptive (line 6) must mark a mapping, e.g. "
     "!Adaptive {}, got '5'"),
    (changed("planar_adaptive", "gain: [5.0, 5.0]", "gain: !Adaptive [5.0, 5.0]"),
     "case.yaml: field 'tasks[0].gain': the tag !Adaptive"),
    (changed("mm_egpm_fuzzy_nn", "duration: 20.0", "duration: 20.0\npath: {speed: .nan}"),
     "field 'path.speed' must be finite"),
    (changed("mm_egpm_fuzzy_nn", "duration: 20.0", "duration: 20.0\nrobot: 3"),
     "field 'robot' must be a mapping"),
    (changed("mm_egpm_fuzzy_nn", "duration: 20.0",
             f"duration: 20.0\nrobot: {{urdf: {scenario_path('mm_open_loop')}}}"),
     "field 'robot.urdf': "),
])
def test_hostile_examples_are_named(tmp_path, text, expected):
    path = tmp_path / "case.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(str(path), SCHEMAS)
    assert expected in str(info.value) and "\n" not in str(info.value), str(info.value)


@pytest.mark.parametrize("value, expected", [
    ("[" * 20000 + "]" * 20000, "field 'q0' is nested deeper than 32 levels (line 5)"),
    ("\n" + "".join("  " * i + "-\n" for i in range(1, 40)), "field 'q0' is nested deeper"),
    ("[" + "0, " * 400000 + "0]", "the text has 1200"),
    ("[" + "0, " * 100000 + "0]", "field 'q0' expands to more than 100000 values"),
], ids=["flow", "block", "long text", "long list"])
def test_deep_or_huge_yaml_is_one_line(tmp_path, value, expected):
    path = tmp_path / "case.yaml"
    path.write_text(changed("planar_adaptive", "duration: 8.0", "duration: 8.0\nq0: " + value))
    with pytest.raises(ScenarioError) as info:
        load_scenario(str(path), SCHEMAS)
    message = str(info.value)
    assert message.startswith("case.yaml: ") and expected in message and "\n" not in message, \
        message[:200]


def test_anything_a_build_raises_is_one_line_exit_2(tmp_path, capsys, monkeypatch):
    """A refusal the load checks lack (here a builder of our own raising what
    Drake raised for a delay of 1e10 periods): one line, exit 2, nothing written."""
    def refuse(scenario, meshcat=None):
        raise RuntimeError("DeclareDiscreteState(): condition 'num_state_variables >= 0' "
                           "failed.\n(more lines)")

    monkeypatch.setitem(KINDS, "planar", dataclasses.replace(KINDS["planar"], build=refuse))
    assert main(["planar_adaptive", "--no-plots", "--out", str(tmp_path)]) == 2
    assert capsys.readouterr().err == (
        "error: planar_adaptive: the diagram cannot be built: RuntimeError: "
        "DeclareDiscreteState(): condition 'num_state_variables >= 0' failed.\n")
    assert not list(tmp_path.iterdir())


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_out_folder_stops_before_the_run(tmp_path, capsys):
    out = tmp_path / "read_only"
    out.mkdir()
    out.chmod(0o555)
    assert main(["planar_adaptive", "--no-plots", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"error: --out: cannot write in {out}: Permission denied"


@pytest.mark.parametrize("objectives, message", [
    ("[!ManipulabilitySpec {w1_safe: -0.1}, !TipOverSpec {}]",
     "field 'objectives[0].w1_safe' must be positive"),
    ("[!ObstacleDistanceSpec {d_safe: 0.2}, !TipOverSpec {}]",
     "field 'objectives[0]': !ObstacleDistanceSpec is not available on this robot (one of "
     "!ManipulabilitySpec, !TipOverSpec, !JointLimitsSpec)"),
    ("[!JointLimitsSpec {gain: 1.0}, !TipOverSpec {}]",
     "field 'objectives[0].gain' is unknown; JointLimitsSpec has no fields"),
    ("[!Manipulability {w1_safe: 0.1}, !TipOverSpec {}]",
     "field 'objectives[0]' has the tag !Manipulability, not one of !ManipulabilitySpec, "
     "!TipOverSpec, !JointLimitsSpec, !ObstacleDistanceSpec"),
    ("[{name: manipulability, params: {w1_safe: 0.1}}, !TipOverSpec {}]",  # the old form
     "field 'objectives[0].name' is unknown; ManipulabilitySpec (the choice without a tag"),
])
def test_objective_parameters_are_checked_before_building(objectives, message, monkeypatch):
    import diagrams.builders.mobile_robot as mobile_robot  # where the builders make models

    def no_build(*args, **kwargs):
        raise AssertionError("built before the scenario was checked")

    monkeypatch.setattr(mobile_robot, "MobileManipulatorModel", no_build)
    with pytest.raises(ScenarioError, match=re.escape(message)):
        load_scenario("mm_egpm_fuzzy_nn", {k: v.schema for k, v in KINDS.items()},
                      overrides=[parse_set(f"objectives={objectives}")])


@pytest.mark.parametrize("name, old, new, expected", [
    # A tag that is none of the field's classes.
    ("mm_dls_gpm", "controller: !DlsGpm", "controller: !Pid",
     "field 'controller' has the tag !Pid, not one of !Rannc, !DlsGpm, !MultiPriority"),
    ("planar_adaptive", "controller: !Adaptive", "controller: !Rannc",
     "field 'controller' has the tag !Rannc, not one of !Adaptive, !Nonlinear"),
    # A field the tagged class does not have.
    ("mm_dls_gpm", "  alpha: 0.1", "  num_hidden: 200",
     "field 'controller.num_hidden' is unknown; DlsGpm has alpha, K_D, K_P, delta, "
     "lambda_max, K_N"),
    ("planar_nonlinear", "  initial_estimate_scale: 1.0", "  Gamma: [1.0]",
     "field 'controller.Gamma' is unknown; Nonlinear has initial_estimate_scale, K, k1"),
    # Untagged: the first class of the choice (Drake's rule), named as such.
    ("mm_dls_gpm", "controller: !DlsGpm", "controller:",
     "field 'controller.alpha' is unknown; Rannc (the choice without a tag, of !Rannc, "
     "!DlsGpm, !MultiPriority, !HierarchicalQp) has"),
    # The old string form, a tag where there is no choice, a tag on a list.
    ("mm_dls_gpm", "controller: !DlsGpm", "controller: dls_gpm\ndls:",
     "field 'controller' must be one of !Rannc, !DlsGpm, !MultiPriority, !HierarchicalQp "
     "(a tagged mapping, e.g. !Rannc {}), got 'dls_gpm'"),
    ("planar_adaptive", "resolver: recursive", "resolver: recursive\nsimulator_config: !Fast {}",
     "field 'simulator_config' takes no tag, got !Fast"),
    ("mm_dls_gpm", "controller: !DlsGpm", "controller: !DlsGpm [1, 2]\nx:",
     "field 'controller': the tag !DlsGpm (line 7) must mark a mapping, e.g. !DlsGpm {}, "
     "got a list"),
    # A bad value inside a tagged block is named by its path.
    ("mm_dls_gpm", "K_P: [25.0, 25.0, 25.0]", "K_P: [25.0, -25.0, 25.0]",
     "field 'controller.K_P' must be positive"),
    ("planar_adaptive", "initial_estimate_scale: 0.5", "initial_estimate_scale: .nan",
     "field 'controller.initial_estimate_scale' must be finite, got nan"),
])
def test_tagged_controller_errors_name_the_field_and_the_tags(tmp_path, name, old, new,
                                                              expected):
    path = tmp_path / "case.yaml"
    path.write_text(changed(name, old, new))
    with pytest.raises(ScenarioError) as info:
        load_scenario(str(path), SCHEMAS)
    assert expected in str(info.value) and "\n" not in str(info.value), str(info.value)
