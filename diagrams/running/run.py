"""Running a scenario end to end: load, build, simulate, save, plot, summarise."""

import copy
import dataclasses as dc
from pathlib import Path

import numpy as np

from diagrams.running.bounds import build_checked
from diagrams.builders.arm_task_space import BuildArmTaskSpaceDiagram, arm_path
from diagrams.configs.arm_task_space import ArmTaskSpaceScenario
from diagrams.builders.mobile import BuildMobileOpenLoopDiagram, mobile_path
from diagrams.configs.mobile import MobileOpenLoopScenario
from diagrams.builders.mobile_control import BuildMobileControlDiagram
from diagrams.configs.mobile_control import MobileControlScenario
from diagrams.builders.planar import BuildPlanarDiagram, planar_path
from diagrams.configs.planar import PlanarScenario
from diagrams.builders.planar_task_space import BuildPlanarTaskSpaceDiagram
from diagrams.configs.planar_task_space import PlanarTaskSpaceScenario
from diagrams.report.plots import (plot_arm_task_space, plot_mobile_control, plot_mobile_open_loop, plot_planar,
                                   plot_planar_task_space)
from diagrams.loading.scenario_io import ScenarioError, load_scenario, with_duration
from diagrams.running.simulate import (ResultsError, SimulationError, check_results_path,
                                       save_results, simulate)
from diagrams.builders.visualization import (ACTUAL_COLOR, draw_path, save_replay, shared_meshcat,
                                             write_diagram_picture)


@dc.dataclass(frozen=True)
class ScenarioKind:
    """What a scenario family needs: its schema, builder and figures."""

    schema: type
    build: object  # (scenario, meshcat=None) → diagrams.running.simulate.BuiltDiagram
    plot: object  # (arrays, meta, out_dir, stem) → list of figure paths
    path: object = None  # arrays → the robot's path (T, 3), drawn in Meshcat at the end


@dc.dataclass(frozen=True)
class RunResult:
    """One run of `run_scenario`: what it measured and what it wrote."""

    scenario_id: str
    arrays: dict  # results keys → arrays (the results file's; README "Results file")
    meta: dict  # scenario YAML, versions, timing, events, warnings, metrics, info
    results_path: Path  # the results file (.npz)
    figures: list = dc.field(default_factory=list)  # figure paths; [] without plots

    @property
    def completed(self):
        """True when the run reached its duration without an event."""
        return self.meta["completed"]

    @property
    def events(self):
        """The event that stopped the run, if any (a list of at most one dict)."""
        return self.meta["events"]

    @property
    def metrics(self):
        """Figures of merit from every control step (diagrams.running.metrics)."""
        return self.meta["metrics"]


class RunInterrupted(Exception):
    """A run stopped by SIGINT or SIGTERM; its results file is written.

    Attributes: meta (the run's, with the `interrupted` event) and results (path).
    """

    def __init__(self, scenario_id, meta, results):
        (event,) = meta["events"]
        super().__init__(f"{scenario_id}: interrupted: {event['message']}; results: {results}")
        self.meta, self.results = meta, results


KINDS = {
    "planar": ScenarioKind(PlanarScenario, BuildPlanarDiagram, plot_planar, planar_path),
    "mobile_open_loop": ScenarioKind(MobileOpenLoopScenario, BuildMobileOpenLoopDiagram,
                                     plot_mobile_open_loop, mobile_path),
    "mobile_control": ScenarioKind(MobileControlScenario, BuildMobileControlDiagram,
                                   plot_mobile_control, mobile_path),
    "planar_task_space": ScenarioKind(PlanarTaskSpaceScenario, BuildPlanarTaskSpaceDiagram,
                                      plot_planar_task_space, planar_path),
    "arm_task_space": ScenarioKind(ArmTaskSpaceScenario, BuildArmTaskSpaceDiagram,
                                   plot_arm_task_space, arm_path),
}
SCHEMAS = {k: v.schema for k, v in KINDS.items()}


def build(scenario, meshcat=None, **options):
    """The BuiltDiagram of a scenario by the builder of its kind (KINDS), the
    options its keyword arguments (systems of one's own, export)."""
    kind = getattr(scenario, "kind", None)
    if kind not in KINDS:
        raise ScenarioError(f"build: the scenario's field 'kind' is {kind!r}, not one of "
                            f"{', '.join(KINDS)}")
    return KINDS[kind].build(scenario, meshcat, **options)


def run_scenario(name, out_dir="out", duration=None, plots=True, quiet=False, meshcat=False,
                 overrides=()):
    """Runs one scenario id or YAML file, with overrides (scenario_io.Override,
    the --set flags) applied; writes the results file, the figures, a picture
    of the Diagram and, with meshcat, a replay HTML.

    With meshcat the run is shown live in Meshcat at real time (the scenario's
    simulator_config.target_realtime_rate, if set, wins).

    Returns a RunResult.
    Raises ScenarioError for a bad scenario or output folder (before anything
    is built) or a scenario the builder refuses, ResultsError when the
    results file cannot be written after the run, RunInterrupted after
    saving a run stopped by a signal, SimulationError after saving a run in
    which a system raised.
    """
    scenario_id, scenario = load_scenario(name, SCHEMAS, overrides)
    if duration is not None:
        scenario = with_duration(scenario, duration)
    kind = KINDS[scenario.kind]
    out_dir = Path(out_dir)
    results_path = out_dir / f"{scenario_id}.npz"
    try:
        check_results_path(results_path)
    except ResultsError as e:
        raise ScenarioError(f"--out: {e}") from None
    viewer = None
    if meshcat:
        viewer = shared_meshcat()
        if scenario.simulator_config.target_realtime_rate == 0.0:
            config = copy.copy(scenario.simulator_config)  # the scenario itself is kept
            config.target_realtime_rate = 1.0
            scenario = dc.replace(scenario, simulator_config=config)
    built = build_checked(kind.build, scenario, scenario_id, meshcat=viewer)
    write_diagram_picture(built.diagram, out_dir / f"{scenario_id}_diagram")
    try:
        arrays, meta = simulate(built, scenario_id, quiet=quiet)
    except SimulationError as e:  # saved, then raised
        save_results(results_path, e.arrays, e.meta)
        e.results_path = results_path
        raise
    save_results(results_path, arrays, meta)
    if any(event["type"] == "interrupted" for event in meta["events"]):
        raise RunInterrupted(scenario_id, meta, results_path)
    figures = []
    if plots and len(arrays["t"]) > 1:  # a run stopped at its start has nothing to draw
        figures = kind.plot(arrays, meta, out_dir, scenario_id)
    if viewer:
        if kind.path is not None:  # the logged path, over the live trail
            draw_path(viewer, "actual", kind.path(arrays), ACTUAL_COLOR)
        save_replay(viewer, built.visualizer, out_dir / f"{scenario_id}_replay.html")
    return RunResult(scenario_id, arrays, meta, results_path, figures)


def summary_lines(result):
    """A one-screen summary of a RunResult: status, speed, task errors."""
    meta = result.meta
    lines = [f"{result.scenario_id}: simulated {meta['simulated_time']:.3f} s in "
             f"{meta['wall_time']:.2f} s (real-time factor {meta['real_time_factor']:.1f})"]
    for event in meta["events"]:
        lines.append(f"  {event['type']}: {event['message']}")
    e = result.arrays["task_error"]
    if len(e):
        final = np.abs(e[-1])
        peak = np.abs(e).max(axis=0)
        lines.append("  task error |x − x_d|   final " + " ".join(f"{v:9.2e}" for v in final))
        lines.append("                         peak  " + " ".join(f"{v:9.2e}" for v in peak))
    return lines
