"""Running a scenario end to end: load, build, simulate, save, plot, summarise."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from diagrams.planar import BuildPlanarDiagram, PlanarScenario
from diagrams.plots import plot_planar
from diagrams.scenario_io import load_scenario, with_duration
from diagrams.simulate import save_results, simulate


@dataclass(frozen=True)
class ScenarioKind:
    """What a scenario family needs: its schema, builder and figures."""

    schema: type
    build: object  # scenario → built diagram (see diagrams.simulate.simulate)
    plot: object  # (arrays, meta, out_dir, stem) → list of figure paths


KINDS = {
    "planar": ScenarioKind(PlanarScenario, BuildPlanarDiagram, plot_planar),
}


def run_scenario(name, out_dir="out", duration=None, plots=True, quiet=False):
    """Runs one scenario id or YAML file.

    Returns (scenario id, arrays, meta, results path, figure paths).
    """
    scenario_id, scenario = load_scenario(name, {k: v.schema for k, v in KINDS.items()})
    if duration is not None:
        scenario = with_duration(scenario, duration)
    kind = KINDS[scenario.kind]
    arrays, meta = simulate(kind.build(scenario), scenario, scenario_id, quiet=quiet)
    out_dir = Path(out_dir)
    results_path = out_dir / f"{scenario_id}.npz"
    save_results(results_path, arrays, meta)
    figures = kind.plot(arrays, meta, out_dir, scenario_id) if plots else []
    return scenario_id, arrays, meta, results_path, figures


def summary_lines(scenario_id, arrays, meta):
    """A one-screen summary: status, speed, task errors."""
    lines = [f"{scenario_id}: simulated {meta['simulated_time']:.3f} s in "
             f"{meta['wall_time']:.2f} s (real-time factor {meta['real_time_factor']:.1f})"]
    for event in meta["events"]:
        lines.append(f"  {event['type']}: {event['message']}")
    e = arrays["task_error"]
    if len(e):
        final = np.abs(e[-1])
        peak = np.abs(e).max(axis=0)
        lines.append("  task error |x − x_d|   final " + " ".join(f"{v:9.2e}" for v in final))
        lines.append("                         peak  " + " ".join(f"{v:9.2e}" for v in peak))
    return lines
