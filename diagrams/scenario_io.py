"""Loading scenarios: ids, YAML files, and one-line errors naming the field."""

import dataclasses
import math
import typing
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed
from pydrake.systems.analysis import GetIntegrationSchemes


SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"


class ScenarioError(ValueError):
    """A scenario that cannot be run; the message names the field."""


def scenario_ids():
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


def scenario_path(name):
    """The YAML file of a scenario id, or the path itself if it is a file."""
    path = Path(name)
    if path.suffix in (".yaml", ".yml"):
        if not path.is_file():
            raise ScenarioError(f"scenario file {name} does not exist")
        return path
    path = SCENARIO_DIR / f"{name}.yaml"
    if not path.is_file():
        raise ScenarioError(f"unknown scenario {name!r}; known: {', '.join(scenario_ids())}")
    return path


def load_scenario(name, schemas):
    """Loads a scenario id or YAML path into the dataclass its `kind` names.

    Every field is checked before anything is built: YAML syntax, duplicate
    keys, unknown fields, types, non-finite numbers anywhere, then the
    schema's validate().

    Args:
        name: scenario id (a file under diagrams/scenarios) or a .yaml path.
        schemas: dict kind → dataclass with a validate() method.
    Returns:
        (scenario id, validated dataclass instance).
    Raises:
        ScenarioError: one line naming the field and what it must be.
    """
    path = scenario_path(name)
    try:
        raw = yaml.load(path.read_text(), Loader=_UniqueKeyLoader)
    except ScenarioError as e:
        raise ScenarioError(f"{path.name}: {e}") from None
    except yaml.MarkedYAMLError as e:
        where = f" (line {e.problem_mark.line + 1})" if e.problem_mark else ""
        raise ScenarioError(f"{path.name}: not valid YAML: {e.problem}{where}") from None
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as e:
        raise ScenarioError(f"{path.name}: cannot be read: {_first_line(e)}") from None
    if not isinstance(raw, dict) or "kind" not in raw:
        raise ScenarioError(f"{path.name}: field 'kind' is missing (one of {', '.join(schemas)})")
    kind = raw["kind"]
    if not isinstance(kind, str) or kind not in schemas:
        raise ScenarioError(f"{path.name}: field 'kind' is {kind!r}, not one of {', '.join(schemas)}")
    try:
        # Drake's loader drops root keys that start with "_" (YAML anchors).
        require_types({k: v for k, v in raw.items() if not str(k).startswith("_")},
                      schemas[kind])
        scenario = yaml_load_typed(schema=schemas[kind], filename=str(path))
    except ScenarioError as e:
        raise ScenarioError(f"{path.name}: {e}") from None
    except Exception as e:  # anything the typed loader still refuses
        raise ScenarioError(f"{path.name}: {_first_line(e)}") from None
    try:
        scenario.validate()
    except ScenarioError as e:
        raise ScenarioError(f"{path.name}: {e}") from None
    return path.stem, scenario


class _UniqueKeyLoader(yaml.SafeLoader):
    """PyYAML's SafeLoader (the parser under Drake's yaml_load) refusing a key
    given twice in one mapping, where YAML would keep the last silently."""

    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if isinstance(key, typing.Hashable):
                if key in seen:
                    raise ScenarioError(f"field {key!r} is given twice (lines {seen[key]} "
                                        f"and {key_node.start_mark.line + 1})")
                seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep)


def _first_line(error):
    text = str(error).strip().splitlines()
    return text[0] if text else type(error).__name__


def _schema_fields(schema):
    """name → type of a dataclass or of a Drake config class (its __fields__),
    or None for any other type."""
    if dataclasses.is_dataclass(schema):
        return {f.name: f.type for f in dataclasses.fields(schema)}
    fields = getattr(schema, "__fields__", None)
    if fields is not None:
        return {f.name: f.type for f in fields}
    return None


def require_types(value, schema, field=""):
    """Checks raw YAML data against a schema (a dataclass, a Drake config
    class, list[T], dict[str, T], float, int, str or bool) with the
    conversions Drake's typed loader makes; ScenarioError naming the first
    field that does not fit."""
    what = f"field '{field}'" if field else "the scenario"
    origin, args = typing.get_origin(schema), typing.get_args(schema)
    if schema in (float, int):
        if not _converts(value, schema):
            kind = "a number" if schema is float else "an integer"
            raise ScenarioError(f"{what} must be {kind}, got {_shown(value)}")
    elif schema is str:
        if not isinstance(value, str):
            raise ScenarioError(f"{what} must be a string, got {_shown(value)}")
    elif schema is bool:
        if not (isinstance(value, bool) or value in ("true", "false")):
            raise ScenarioError(f"{what} must be true or false, got {_shown(value)}")
    elif origin is list:
        if not isinstance(value, list):
            raise ScenarioError(f"{what} must be a list, got {_shown(value)}")
        for i, item in enumerate(value):
            require_types(item, args[0], f"{field}[{i}]")
    elif origin is dict:
        if not isinstance(value, dict):
            raise ScenarioError(f"{what} must be a mapping, got {_shown(value)}")
        for key, item in value.items():
            if not isinstance(key, str):
                raise ScenarioError(f"{what} has a key {key!r} that is not a string")
            require_types(item, args[1], f"{field}.{key}" if field else key)
    else:
        fields = _schema_fields(schema)
        if fields is None:
            return  # no other types in the schemas; the typed loader decides
        if not isinstance(value, dict):
            raise ScenarioError(f"{what} must be a mapping of {schema.__name__} fields "
                                f"({', '.join(fields)}), got {_shown(value)}")
        for key, item in value.items():
            sub = f"{field}.{key}" if field else str(key)
            if key not in fields:
                raise ScenarioError(f"field '{sub}' is unknown; {schema.__name__} has "
                                    f"{', '.join(fields)}")
            require_types(item, fields[key], sub)


def _converts(value, schema):
    """Whether Drake's typed loader turns this YAML scalar into a float (int)."""
    if isinstance(value, bool):
        return False
    if isinstance(value, int):
        return True
    if isinstance(value, float):
        return schema is float or value.is_integer()
    if isinstance(value, str):
        try:
            schema(value)
        except ValueError:
            return False
        return True
    return False


def _shown(value):
    """A short rendering of a YAML value for a one-line message."""
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def require_finite(value, field=""):
    """Walks a loaded scenario (dataclasses, Drake config classes, lists,
    dicts); ScenarioError naming the first non-finite number by its dotted
    path, e.g. 'path.start[1]'."""
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ScenarioError(f"field '{field}' must be finite, got {value}")
    elif isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            require_finite(item, f"{field}[{i}]")
    elif isinstance(value, dict):
        for key, item in value.items():
            require_finite(item, f"{field}.{key}" if field else str(key))
    else:
        for name in _schema_fields(type(value)) or ():
            require_finite(getattr(value, name), f"{field}.{name}" if field else name)


def with_duration(scenario, duration):
    """A copy of the scenario with another duration (the --duration flag),
    validated."""
    if not (duration > 0 and math.isfinite(duration)):
        raise ScenarioError(f"--duration must be positive, got {duration}")
    scenario = dataclasses.replace(scenario, duration=duration)
    try:
        scenario.validate()
    except ScenarioError as e:
        raise ScenarioError(f"--duration {duration:g}: {e}") from None
    return scenario


def require_run_fields(scenario):
    """Checks what every scenario has: finite numbers everywhere, the run's
    times (a control period shorter than the run), the joint-speed limit and
    the simulator config (an integration scheme Drake knows)."""
    require_finite(scenario)
    require_positive("duration", scenario.duration)
    require_positive("control_period", scenario.control_period)
    if not scenario.control_period < scenario.duration:
        raise ScenarioError(f"field 'control_period' must be shorter than duration = "
                            f"{scenario.duration:g} s, got {scenario.control_period:g}")
    require_positive("log_period", scenario.log_period)
    require_positive("max_joint_speed", scenario.max_joint_speed)
    config = scenario.simulator_config
    require_choice("simulator_config.integration_scheme", config.integration_scheme,
                   GetIntegrationSchemes())
    require_positive("simulator_config.accuracy", config.accuracy)
    require_positive("simulator_config.max_step_size", config.max_step_size)
    require_nonnegative("simulator_config.target_realtime_rate", config.target_realtime_rate)
    if config.start_time != 0.0:
        raise ScenarioError(f"field 'simulator_config.start_time' must be 0 (runs start at "
                            f"t = 0), got {config.start_time:g}")


# Checks used by the scenarios' validate() methods. Each raises ScenarioError
# with the field's name.

def require_positive(name, value):
    values = value if isinstance(value, (list, tuple)) else [value]
    for v in values:
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ScenarioError(f"field '{name}' must be positive, got {value}")


def require_nonnegative(name, value):
    values = value if isinstance(value, (list, tuple)) else [value]
    for v in values:
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
            raise ScenarioError(f"field '{name}' must be non-negative, got {value}")


def require_at_most(name, value, bound):
    if not value <= bound:
        raise ScenarioError(f"field '{name}' must be at most {bound:g}, got {value}")


def require_length(name, value, length):
    if len(value) != length:
        raise ScenarioError(f"field '{name}' must have {length} entries, got {len(value)}")


def require_choice(name, value, choices):
    if value not in choices:
        raise ScenarioError(f"field '{name}' is {value!r}, not one of {', '.join(choices)}")
