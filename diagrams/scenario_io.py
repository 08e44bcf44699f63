"""Loading scenarios: ids, YAML files, and one-line errors naming the field."""

import dataclasses
import math
from pathlib import Path

from pydrake.common.yaml import yaml_load, yaml_load_typed

from systems.model_error import InvalidModelError, ModelError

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

    Args:
        name: scenario id (a file under diagrams/scenarios) or a .yaml path.
        schemas: dict kind → dataclass with a validate() method.
    Returns:
        (scenario id, validated dataclass instance).
    """
    path = scenario_path(name)
    try:
        raw = yaml_load(filename=str(path))
    except Exception as e:  # Drake's YAML parser: RuntimeError with a long text
        raise ScenarioError(f"{path.name}: not valid YAML: {_first_line(e)}") from None
    if not isinstance(raw, dict) or "kind" not in raw:
        raise ScenarioError(f"{path.name}: field 'kind' is missing (one of {', '.join(schemas)})")
    kind = raw["kind"]
    if kind not in schemas:
        raise ScenarioError(f"{path.name}: field 'kind' is {kind!r}, not one of {', '.join(schemas)}")
    try:
        scenario = yaml_load_typed(schema=schemas[kind], filename=str(path))
    except RuntimeError as e:
        raise ScenarioError(f"{path.name}: {_first_line(e)}") from None
    scenario.validate()
    return path.stem, scenario


def _first_line(error):
    text = str(error).strip().splitlines()
    return text[0] if text else type(error).__name__


@dataclasses.dataclass
class Payload:
    """A point mass welded to the end effector (plant side only)."""

    # m_p (kg, ≥ 0); 0: no payload.
    mass: float = 0.0
    # Its position from the end-effector frame's origin, in that frame (m).
    offset: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])


@dataclasses.dataclass
class ModelErrorConfig:
    """What the simulated plant has and the controllers' nominal models do
    not know (systems.model_error). The defaults change nothing."""

    # A payload at the end effector.
    payload: Payload = dataclasses.field(default_factory=Payload)
    # Factors (> 0) on each arm link's mass and rotational inertia together,
    # one per link in the robot's order (mobile: column, upper arm, forearm;
    # planar: links 1–4); [] leaves every link nominal.
    link_mass_scale: list[float] = dataclasses.field(default_factory=list)
    # Factors (> 0) on each arm link's rotational inertia only; [] nominal.
    link_inertia_scale: list[float] = dataclasses.field(default_factory=list)

    def model_error(self, num_links):
        """The systems.model_error.ModelError; ScenarioError naming the field."""
        error = ModelError(payload_mass=self.payload.mass,
                           payload_offset=tuple(self.payload.offset),
                           link_mass_scale=tuple(self.link_mass_scale),
                           link_inertia_scale=tuple(self.link_inertia_scale))
        try:
            return error.validate(num_links)
        except InvalidModelError as e:
            field = {"payload_mass": "payload.mass", "payload_offset": "payload.offset"}.get(
                e.field, e.field)
            raise ScenarioError(f"field 'model_error.{field}' {e.detail}") from None


def with_duration(scenario, duration):
    """A copy of the scenario with another duration (the --duration flag)."""
    if not (duration > 0 and math.isfinite(duration)):
        raise ScenarioError(f"--duration must be positive, got {duration}")
    return dataclasses.replace(scenario, duration=duration)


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


def require_length(name, value, length):
    if len(value) != length:
        raise ScenarioError(f"field '{name}' must have {length} entries, got {len(value)}")


def require_choice(name, value, choices):
    if value not in choices:
        raise ScenarioError(f"field '{name}' is {value!r}, not one of {', '.join(choices)}")
