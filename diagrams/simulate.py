"""Running a built diagram: integrator from the scenario, divergence monitor,
progress on a terminal, and the logs gathered into results arrays."""

import json
import platform
import sys
import time
from importlib.metadata import version

import numpy as np
from pydrake.common.yaml import yaml_dump_typed
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import EventStatus

from diagrams.metrics import control_step_metrics

# Simulated time between progress updates (s).
_CHUNK = 0.25
# Wall time after which progress is shown on a terminal (s).
_PROGRESS_AFTER = 2.0


class RunMonitor:
    """Simulator monitor: fails the run when the plant state turns non-finite,
    a velocity exceeds its limit, or one of the extra checks reports an event;
    keeps the event (a dict with type, time and message).

    A check is a callable root_context → None or a dict with at least "type"
    and "message" (for example a wheel lift-off, with the wheel's name).
    """

    def __init__(self, plant, plant_context, max_speed, speed_names, checks=()):
        self._plant = plant
        self._state = plant_context.get_continuous_state_vector()
        self._nq = plant.num_positions()
        self._max_speed = max_speed
        self._max_speed_sq = max_speed ** 2
        self._names = speed_names
        self._checks = tuple(checks)
        self.event = None

    def __call__(self, root_context):
        x = self._state.CopyToVector()
        v = x[self._nq:]
        if not v @ v <= self._max_speed_sq:  # else every |v_i| ≤ max; NaN fails
            event = self._divergence(x)
            if event is not None:
                return self._fail(root_context, event)
        for check in self._checks:
            event = check(root_context)
            if event is not None:
                return self._fail(root_context, event)
        return EventStatus.DidNothing()

    def _divergence(self, x):
        if not np.all(np.isfinite(x)):
            bad = int(np.flatnonzero(~np.isfinite(x))[0])
            return {"type": "divergence", "message": f"plant state x[{bad}] is {x[bad]}"}
        speeds = np.abs(x[self._nq:])
        i = int(np.argmax(speeds))
        if speeds[i] <= self._max_speed:
            return None
        return {"type": "divergence",
                "message": f"{self._names[i]} speed |v| = {speeds[i]:.4g} exceeds "
                           f"max_joint_speed = {self._max_speed:g}"}

    def _fail(self, root_context, event):
        t = root_context.get_time()
        self.event = dict(event, time=t, message=f"at t = {t:.4f} s: {event['message']}")
        return EventStatus.Failed(self._plant, self.event["message"])


def versions():
    return {"python": platform.python_version(), "drake": version("drake"),
            "numpy": np.__version__}


def _is_numeric(value):
    return isinstance(value, np.ndarray) or (
        isinstance(value, (list, tuple)) and all(isinstance(x, (int, float)) for x in value))


def simulate(built, scenario, scenario_id, *, quiet=False):
    """Runs a built diagram for scenario.duration.

    Args:
        built: an object with diagram, plant, loggers (dict key → log sink),
            initial_state, info (dict of extra arrays/values for the results)
            and optionally checks (see RunMonitor).
        scenario: the scenario dataclass (duration, simulator_config,
            max_joint_speed).
    Returns:
        (arrays, meta): arrays keyed by the results-file names; meta a dict
        with the scenario YAML, versions, wall time, real-time factor and
        events (divergence, lift-off: the run stops at the first).
    """
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    root = simulator.get_mutable_context()
    plant_context = built.plant.GetMyMutableContextFromRoot(root)
    built.plant.SetPositionsAndVelocities(plant_context, built.initial_state)
    speed_names = built.plant.GetVelocityNames(add_model_instance_prefix=False)
    monitor = RunMonitor(built.plant, plant_context, scenario.max_joint_speed, speed_names,
                         getattr(built, "checks", ()))
    simulator.set_monitor(monitor)
    simulator.Initialize()

    events = []
    show_progress = not quiet and sys.stderr.isatty()
    start = time.perf_counter()
    t = 0.0
    while t < scenario.duration:
        t = min(t + _CHUNK, scenario.duration)
        try:
            simulator.AdvanceTo(t)
        except RuntimeError as e:
            # The monitor's event, or Drake giving up (for example an integrator
            # that cannot meet its accuracy on a state that blew up in one step).
            events.append(monitor.event or {
                "type": "simulator_error", "time": root.get_time(),
                "message": f"at t = {root.get_time():.4f} s: {str(e).strip().splitlines()[0]}"})
            break
        wall = time.perf_counter() - start
        if show_progress and wall > _PROGRESS_AFTER:
            print(f"\r  {scenario_id}: t = {t:6.2f} / {scenario.duration:g} s, "
                  f"real-time factor {t / wall:5.1f}", end="", file=sys.stderr, flush=True)
    wall = time.perf_counter() - start
    if show_progress and wall > _PROGRESS_AFTER:
        print(file=sys.stderr)
    sim_time = root.get_time()

    arrays = gather_logs(built, root)
    checks = getattr(built, "checks", ())
    metrics = step_metrics(built, root)
    for check in checks:
        if hasattr(check, "metrics"):
            metrics.update(check.metrics())
    numeric = {k: v for k, v in built.info.items() if _is_numeric(v)}
    arrays.update({k: np.asarray(v, dtype=float) for k, v in numeric.items()})
    meta = {
        "scenario_id": scenario_id,
        "scenario": yaml_dump_typed(scenario),
        "versions": versions(),
        "machine": platform.machine(),
        "wall_time": wall,
        "simulated_time": sim_time,
        "real_time_factor": sim_time / wall if wall > 0 else float("inf"),
        "events": events,
        "warnings": [w for check in checks for w in getattr(check, "warnings", ())],
        "completed": not events and sim_time >= scenario.duration - 1e-9,
        "metrics": metrics,
        "info": {k: v for k, v in built.info.items() if k not in numeric},
    }
    return arrays, meta


def step_metrics(built, root_context):
    """diagrams.metrics.control_step_metrics of the built diagram's
    control-step loggers (built.step_loggers); {} without them."""
    loggers = getattr(built, "step_loggers", None)
    if not loggers:
        return {}
    logs = {name: logger.FindLog(root_context) for name, logger in loggers.items()}
    T = min(log.num_samples() for log in logs.values())
    t = next(iter(logs.values())).sample_times()[:T]
    steps = {name: log.data()[:, :T].T for name, log in logs.items()}
    return control_step_metrics(t, steps, built.info.get("objective_names", ()))


def gather_logs(built, root_context):
    """Results arrays from the loggers: t, and one (T, k) array per logger
    (reshaped to (T, *shape) for keys in built.log_shapes); a logger named
    'state' is split into q and v."""
    logs = {name: logger.FindLog(root_context) for name, logger in built.loggers.items()}
    T = min(log.num_samples() for log in logs.values())
    arrays = {"t": next(iter(logs.values())).sample_times()[:T].copy()}
    nq = built.plant.num_positions()
    shapes = getattr(built, "log_shapes", {})
    for name, log in logs.items():
        data = log.data()[:, :T].T.copy()
        if name == "state":
            arrays["q"], arrays["v"] = data[:, :nq], data[:, nq:]
        else:
            arrays[name] = data.reshape((T, *shapes[name])) if name in shapes else data
    return arrays


def save_results(path, arrays, meta):
    """Writes the results file: arrays plus `meta` as a JSON string."""
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, **arrays, meta=np.array(json.dumps(meta)))


def load_results(path):
    """Reads a results file; returns (arrays dict, meta dict)."""
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files if k != "meta"}
        meta = json.loads(str(data["meta"]))
    return arrays, meta
