"""Shared fixtures and helpers: planar runs simulated once per test session,
scenario variants."""

import pytest

from diagrams.planar import BuildPlanarDiagram
from diagrams.run import KINDS
from diagrams.scenario_io import load_scenario, scenario_path
from diagrams.simulate import simulate


def run_planar(name, **overrides):
    """Simulates a planar scenario (with field overrides); returns (arrays, meta)."""
    scenario_id, scenario = load_scenario(name, {k: v.schema for k, v in KINDS.items()})
    for field, value in overrides.items():
        setattr(scenario, field, value)
    scenario.validate()
    return simulate(BuildPlanarDiagram(scenario), scenario, scenario_id, quiet=True)


def variant(tmp_path, name, *changes):
    """A copy of a shipped scenario with (replace, by) text changes; its path."""
    text = scenario_path(name).read_text()
    for replace, by in zip(changes[::2], changes[1::2]):
        assert replace in text
        text = text.replace(replace, by, 1)
    path = tmp_path / "variant.yaml"
    path.write_text(text)
    return str(path)


@pytest.fixture(scope="session")
def planar_nonlinear_run():
    return run_planar("planar_nonlinear")


@pytest.fixture(scope="session")
def planar_adaptive_run():
    return run_planar("planar_adaptive")


@pytest.fixture(scope="session")
def planar_adaptive_damped_run():
    return run_planar("planar_adaptive_damped")
