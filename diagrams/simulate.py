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

# Simulated time between progress lines and between monitor-free advances (s).
_CHUNK = 0.25
# Wall time after which progress is shown on a terminal (s).
_PROGRESS_AFTER = 2.0


class DivergenceMonitor:
    """Simulator monitor: fails the run when the plant state turns non-finite or
    a velocity exceeds its limit, and keeps the reason."""

    def __init__(self, plant, plant_context, max_speed, speed_names):
        self._plant = plant
        self._state = plant_context.get_continuous_state_vector()
        self._nq = plant.num_positions()
        self._max_speed = max_speed
        self._max_speed_sq = max_speed ** 2
        self._names = speed_names
        self.message = None

    def __call__(self, root_context):
        x = self._state.CopyToVector()
        v = x[self._nq:]
        if v @ v <= self._max_speed_sq:  # implies every |v_i| ≤ max; False for NaN
            return EventStatus.DidNothing()
        speeds = np.abs(v)
        if np.all(np.isfinite(x)) and speeds.max() <= self._max_speed:
            return EventStatus.DidNothing()
        t = root_context.get_time()
        if not np.all(np.isfinite(x)):
            bad = int(np.flatnonzero(~np.isfinite(x))[0])
            what = f"plant state x[{bad}] is {x[bad]}"
        else:
            i = int(np.argmax(speeds))
            what = (f"{self._names[i]} speed |v| = {speeds[i]:.4g} exceeds "
                    f"max_joint_speed = {self._max_speed:g}")
        self.message = f"diverged at t = {t:.4f} s: {what}"
        return EventStatus.Failed(self._plant, self.message)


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
            initial_state and info (dict of extra arrays/values for the results).
        scenario: the scenario dataclass (duration, simulator_config,
            max_joint_speed).
    Returns:
        (arrays, meta): arrays keyed by the results-file names; meta a dict
        with the scenario YAML, versions, wall time, real-time factor and
        events (divergence).
    """
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    root = simulator.get_mutable_context()
    plant_context = built.plant.GetMyMutableContextFromRoot(root)
    built.plant.SetPositionsAndVelocities(plant_context, built.initial_state)
    speed_names = built.plant.GetVelocityNames(add_model_instance_prefix=False)
    monitor = DivergenceMonitor(built.plant, plant_context, scenario.max_joint_speed, speed_names)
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
            events.append({"type": "divergence", "time": root.get_time(),
                           "message": monitor.message or str(e).splitlines()[0]})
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
        "completed": not events and sim_time >= scenario.duration - 1e-9,
        "info": {k: v for k, v in built.info.items() if k not in numeric},
    }
    return arrays, meta


def gather_logs(built, root_context):
    """Results arrays from the loggers: t, and one (T, k) array per logger; a
    logger named 'state' is split into q and v."""
    logs = {name: logger.FindLog(root_context) for name, logger in built.loggers.items()}
    T = min(log.num_samples() for log in logs.values())
    arrays = {"t": next(iter(logs.values())).sample_times()[:T].copy()}
    nq = built.plant.num_positions()
    for name, log in logs.items():
        data = log.data()[:, :T].T.copy()
        if name == "state":
            arrays["q"], arrays["v"] = data[:, :nq], data[:, nq:]
        else:
            arrays[name] = data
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
