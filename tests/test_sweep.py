"""Sweeps on Dask: a small planar sweep on a LocalCluster of 2 processes and on
a `dask scheduler` + `dask worker` started as subprocesses, the same rows and
bit-identical arrays as a run alone; resume; a run that lifts off or raises is
a row; a bad sweep file is one line before any worker starts."""

import csv
import os
import re
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed

import diagrams.sweeps.sweep as sweep_module
from diagrams.__main__ import main
from diagrams.configs.planar import PlanarScenario
from diagrams.running.run import run_scenario
from diagrams.configs.mobile_control import MobileControlScenario
from diagrams.loading.scenario_io import parse_set
from diagrams.running.simulate import load_results
from diagrams.sweeps.sweep import run_sweep, run_task
from diagrams.sweeps.sweep_file import load_sweep, sweep_runs
from diagrams.sweeps.sweep_report import sweep_sentences

ROOT = Path(__file__).resolve().parents[1]

TINY = """\
base: planar_adaptive
duration: 0.3
vary:
  controller: [!Adaptive {}, !Nonlinear {}]
  controller.initial_estimate_scale: [0.5, 1.0]
task_tolerance: 0.01
"""
SCALE = "controller.initial_estimate_scale"
# The columns two runs of one sweep must agree on (not wall time, worker).
SAME = ["run_id", "controller", SCALE, "completed", "event",
        "rms_position_error", "rms_position_error_late", "peak_position_error", "peak_torque",
        "torque_chatter", "control_steps"]


def write(tmp_path, text, name="tiny.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def arrays_of(path):
    return load_results(path)[0]


def assert_same_arrays(a, b):
    assert a.keys() == b.keys()
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    """The tiny sweep on a LocalCluster of 2 worker processes."""
    tmp = tmp_path_factory.mktemp("local")
    path = write(tmp, TINY)
    return path, run_sweep(path, tmp / "out", workers=2, progress=False)


@pytest.fixture(scope="module")
def remote_cluster(tmp_path_factory):
    """`dask scheduler` and one `dask worker` (1 thread) on 127.0.0.1 as
    subprocesses, with this checkout on the worker's path; their address."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    log = tmp_path_factory.mktemp("cluster")
    procs = []
    try:
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port",
             str(port), "--no-dashboard"], env=env, stdout=subprocess.DEVNULL,
            stderr=open(log / "scheduler.log", "w")))
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "dask", "worker", address, "--nthreads", "1",
             "--nworkers", "1", "--no-dashboard", "--death-timeout", "60"], env=env,
            stdout=subprocess.DEVNULL, stderr=open(log / "worker.log", "w"), cwd=log))
        from distributed import Client
        deadline = time.monotonic() + 60
        while True:
            try:
                with Client(address, timeout="5s") as client:
                    client.wait_for_workers(1, timeout=60)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.5)
        yield address
    finally:
        for proc in reversed(procs):
            proc.terminate()
        for proc in procs:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()


def test_local_cluster_sweep(local_sweep):
    path, result = local_sweep
    assert (result.done, result.failed, result.skipped) == (4, 0, 0)
    rows = read_csv(result.csv)
    assert [(r["controller"], r[SCALE]) for r in rows] == [
        ("!Adaptive {}", "0.5"), ("!Adaptive {}", "1.0"), ("!Nonlinear {}", "0.5"),
        ("!Nonlinear {}", "1.0")]
    for row in rows:
        assert row["completed"] == "True"
        assert float(row["real_time_factor"]) > 0
        arrays, meta = load_results(result.csv.parent / "runs" / f"{row['run_id']}.npz")
        assert meta["simulated_time"] == pytest.approx(0.3)
        controller = yaml_load_typed(schema=PlanarScenario, data=meta["scenario"]).controller
        assert (f"!{type(controller).__name__} {{}}", controller.initial_estimate_scale) == (
            row["controller"], float(row[SCALE]))
        assert float(row["rms_position_error_late"]) == meta["metrics"]["rms_position_error_late"]
    # The adaptive law moves â from â(0) = 0.5 a; Theorem 1 has no estimates to log.
    adaptive = arrays_of(result.csv.parent / "runs" / f"{rows[0]['run_id']}.npz")
    nonlinear = arrays_of(result.csv.parent / "runs" / f"{rows[2]['run_id']}.npz")
    np.testing.assert_allclose(adaptive["a_hat"][0], 0.5 * adaptive["a_true"], rtol=1e-3)
    assert np.abs(adaptive["a_hat"][-1] - adaptive["a_hat"][0]).max() > 0
    assert "a_hat" not in nonlinear
    report = result.report.read_text()
    assert "**!Adaptive {}** keeps the task in" in report
    assert (result.csv.parent / "sweep_rms_position_error_late.png").is_file()


def test_a_run_alone_gives_the_sweeps_arrays(local_sweep, tmp_path):
    """Bit-identical arrays: run_scenario with the same --set overrides, and
    the LocalCluster worker."""
    _, result = local_sweep
    row = read_csv(result.csv)[2]
    alone = run_scenario(
        "planar_adaptive", tmp_path, plots=False, quiet=True,
        overrides=[parse_set("duration=0.3"), parse_set(f"controller={row['controller']}"),
                   parse_set(f"{SCALE}={row[SCALE]}")]).arrays
    assert_same_arrays(alone, arrays_of(result.csv.parent / "runs" / f"{row['run_id']}.npz"))


def test_remote_cluster_same_rows_and_resume(local_sweep, remote_cluster, tmp_path, capsys):
    path, local = local_sweep
    out = tmp_path / "out"
    remote = run_sweep(path, out, scheduler=remote_cluster, progress=False)
    assert (remote.done, remote.failed, remote.skipped) == (4, 0, 0)
    local_rows, remote_rows = read_csv(local.csv), read_csv(remote.csv)
    assert [[r[c] for c in SAME] for r in remote_rows] == [[r[c] for c in SAME]
                                                           for r in local_rows]
    assert {r["worker"] for r in remote_rows} == {remote_rows[0]["worker"]}  # the one worker
    for row in remote_rows:
        name = f"{row['run_id']}.npz"
        assert_same_arrays(arrays_of(out / "runs" / name),
                           arrays_of(local.csv.parent / "runs" / name))

    # Resume: only the run whose file is gone runs again; the others are untouched.
    runs = out / "runs"
    gone = runs / f"{remote_rows[1]['run_id']}.npz"
    gone.unlink()
    mtimes = {p.name: p.stat().st_mtime_ns for p in runs.glob("*.npz")}
    assert main(["sweep", path, "--out", str(out), "--scheduler", remote_cluster]) == 0
    assert "1 done, 0 failed (stopped early or raised), 3 skipped" in capsys.readouterr().out
    assert gone.is_file()
    assert {p.name: p.stat().st_mtime_ns for p in runs.glob("*.npz")
            if p.name in mtimes} == mtimes
    assert [[r[c] for c in SAME] for r in read_csv(remote.csv)] == [
        [r[c] for c in SAME] for r in remote_rows]


def test_lift_off_is_a_row_and_the_sweep_exits_0(remote_cluster, tmp_path, capsys):
    """A lift-off threshold above the castor's static load stops that run at
    t = 0; the sweep still exits 0 and counts it."""
    path = write(tmp_path, "base: mm_dls_gpm_tuned\nduration: 0.1\n"
                           "vary:\n  lift_off_threshold: [0.0, 1000.0]\n")
    out = tmp_path / "out"
    assert main(["sweep", path, "--out", str(out), "--scheduler", remote_cluster]) == 0
    assert "1 done, 1 failed" in capsys.readouterr().out
    rows = read_csv(out / "sweep.csv")
    assert [r["completed"] for r in rows] == ["True", "False"]
    assert rows[1]["event"].startswith("lift_off: at t = 0.0000 s")
    assert float(rows[1]["event_time"]) == 0.0
    assert float(rows[0]["min_support_force"]) > 0  # the mobile metrics are columns
    assert "keeps the wheels on the ground in 1 of 2 runs" in (out / "sweep_report.md").read_text()
    _, meta = load_results(out / "runs" / f"{rows[1]['run_id']}.npz")  # what it recorded
    assert meta["events"][0]["type"] == "lift_off"


def test_a_task_that_raises_returns_its_error(remote_cluster):
    from distributed import Client
    with Client(remote_cluster) as client:
        arrays, meta = client.submit(run_task, "planar", "x", "tasks: 5", pure=False).result()
    assert arrays is None
    assert re.match(r"^\w+Error: \S", meta["error"]), meta["error"]
    assert meta["worker"].startswith("tcp://127.0.0.1:")


@pytest.mark.parametrize("text, message", [
    (TINY.replace("controller:", "tasks.0.gian:"),
     "tiny.yaml: vary.tasks.0.gian: field 'tasks[0].gian' is unknown"),
    (TINY.replace("[!Adaptive {}, !Nonlinear {}]", "[]"),
     "tiny.yaml: field 'vary.controller' is empty"),
    (TINY.replace("!Nonlinear {}", "!Pid {}"),
     "tiny.yaml: vary.controller: field 'controller' has the tag !Pid, not one of !Adaptive, "
     "!Nonlinear"),
    (TINY.replace("!Nonlinear {}", "!Nonlinear {Gamma: [1]}"),
     "tiny.yaml: vary.controller: field 'controller.Gamma' is unknown; Nonlinear has"),
    ("base: planar_adaptive\nvary: {}\n", "tiny.yaml: field 'vary' is empty and there are no "
                                         "samples"),
    (TINY.replace("[0.5, 1.0]", "[0.5, fast]"), f"tiny.yaml: vary.{SCALE}: field '{SCALE}' "
                                                "must be a number, got 'fast'"),
    (TINY.replace("[0.5, 1.0]", "[0.5, -1.0]"), f"tiny.yaml: vary.{SCALE}: field '{SCALE}' "
                                                "must be positive"),
    (TINY.replace("[0.5, 1.0]", "0.5"), f"tiny.yaml: field 'vary.{SCALE}' must be a list, got "
                                        "0.5"),
    (TINY.replace("[0.5, 1.0]", "[0.5, 0.5]"),
     f"tiny.yaml: field 'vary.{SCALE}': runs 0 and 1 are the same scenario"),
    (TINY.replace("duration: 0.3", "duration: 1e-4"),
     "planar_adaptive.yaml with tiny.yaml: duration, tiny.yaml: vary.controller, tiny.yaml: "
     f"vary.{SCALE}: field 'control_period' must be shorter"),
    (TINY.replace("planar_adaptive", "planar_adaptve"), "tiny.yaml: field 'base': unknown "
                                                        "scenario 'planar_adaptve'"),
    (TINY.replace("base: planar_adaptive\n", ""), "tiny.yaml: field 'base' must be given once"),
    (TINY + "tolerance: 1\n", "tiny.yaml: field 'tolerance' is unknown; Sweep has"),
    (TINY + "samples: {n: 2, fields: {controller.k1: {uniform: [1.0]}}}\n",
     "tiny.yaml: field 'samples.fields.controller.k1' must be one of uniform: [low, high] or "
     "normal"),
    (TINY + "samples: {n: 2, fields: {controller.k1: {normal: [1.0, -1]}}}\n",
     "tiny.yaml: field 'samples.fields.controller.k1.normal[1]' must be non-negative"),
    (TINY + "samples: {n: 2, fields: {controller.k1: {normal: [-5.0, 0.1]}}}\n",
     "tiny.yaml: samples.fields.controller.k1: field 'controller.k1' must be positive"),
    (TINY + "samples: {n: 2, fields: {controller: {normal: [1.0, 0.1]}}}\n",
     "tiny.yaml: field 'samples.fields.controller' is varied too"),
    # Issue 29: every sweep field checked and bounded, every run's scenario
    # with the builder's checks, YAML depth, aliases and tags.
    (TINY + "samples: {n: 2, seed: -1, fields: {controller.k1: {uniform: [1.0, 2.0]}}}\n",
     "tiny.yaml: field 'samples.seed' must be non-negative, got -1"),
    (TINY + "samples: {n: 2, seed: 100000000000000000000, fields: {controller.k1: {uniform: [1.0, 2.0]}}}\n",
     "tiny.yaml: field 'samples.seed' must be at most 2**63 - 1"),
    (TINY + "samples: {n: 1000000000, fields: {controller.k1: {uniform: [1.0, 2.0]}}}\n",
     "tiny.yaml: field 'samples.n' gives 1e+09 draws, more than 10000"),
    ("base: planar_adaptive\nvary:\n" + "".join(f"  p{i}: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]\n"
                                                 for i in range(6)),
     "tiny.yaml: field 'vary' gives 1000000 runs (the grid times samples.n), more than 10000"),
    ("base: planar_adaptive\nvary:\n" + "".join(
        f"  a{i}: &a{i} [" + ", ".join([f"*a{i - 1}" if i else "1"] * 10) + "]\n"
        for i in range(10)), "tiny.yaml: field 'vary.a4' expands to more than 100000 values"),
    ("base: planar_adaptive\nvary:\n  q0: " + "[" * 20000 + "]" * 20000 + "\n",
     "tiny.yaml: field 'vary.q0' is nested deeper than 32 levels (line 3)"),
    ("base: planar_adaptive\nvary:\n  q0: &a [*a]\n",
     "tiny.yaml: field 'vary.q0[0]' is an alias of a value that holds it"),
    (TINY.replace("!Nonlinear {}", "!Nonlinear 5"),
     "tiny.yaml: field 'vary.controller[1]': the tag !Nonlinear (line 4) must mark a mapping"),
    ("base: mm_dls_gpm\nvary:\n  objectives: [[!TipOverSpec {}, !TipOverSpec {}]]\n",
     "tiny.yaml: vary.objectives: field 'objectives[1]' repeats objectives[0] (tip_over)"),
    ("base: mm_dls_gpm\nvary:\n  controller.objective: [tip_over, joint_limits]\n",
     "tiny.yaml: vary.controller.objective: field 'controller.objective': 'joint_limits' is "
     "not one of the objectives"),
    ("base: mm_dls_gpm\nvary:\n  model_error.control_delay: [1, 10000000000]\n",
     "tiny.yaml: vary.model_error.control_delay: field 'model_error.control_delay' must be at "
     "most 10000 periods"),
    ("base: planar_adaptive\nvary:\n  control_period: [0.001, 1e-12]\n",
     "tiny.yaml: vary.control_period: field 'control_period' gives 8e+12 control steps"),
])
def test_bad_sweep_file_is_one_line_before_any_worker(tmp_path, capsys, monkeypatch, text,
                                                      message):
    def no_cluster(self):
        raise AssertionError("a cluster was started for a bad sweep file")
    monkeypatch.setattr(sweep_module._Client, "__enter__", no_cluster)
    code = main(["sweep", write(tmp_path, text), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith(f"error: {message}"), err
    assert err.count("\n") == 1
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("address", ["not a url", "tcp://host", "tcp://host:99999",
                                     "inproc://x", "tcp://:8786"])
def test_a_bad_scheduler_address_is_one_line(tmp_path, capsys, address):
    code = main(["sweep", write(tmp_path, TINY), "--out", str(tmp_path / "out"),
                 "--scheduler", address])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert err.startswith(f"error: --scheduler {address!r}: must be tcp://HOST:PORT"), err


def test_too_many_workers_is_one_line(tmp_path, capsys):
    assert main(["sweep", write(tmp_path, TINY), "--workers", "1000000"]) == 2
    assert capsys.readouterr().err == "error: --workers must be 1 to 256, got 1000000\n"


def test_a_run_the_builder_refuses_is_a_row_and_the_sweep_exits_2(remote_cluster, tmp_path,
                                                                   capsys, monkeypatch):
    """A scenario the client's checks let through (here: with them switched
    off) and the builder refuses: one row each, exit 2 with one line."""
    monkeypatch.setattr(MobileControlScenario, "validate", lambda self: None)
    path = write(tmp_path, "base: mm_dls_gpm\nduration: 0.01\nvary:\n  objectives: "
                           "[[!TipOverSpec {}, !TipOverSpec {}]]\n")
    out = tmp_path / "out"
    assert main(["sweep", path, "--out", str(out), "--scheduler", remote_cluster]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: 1 of 1 runs refused their scenario"
                                                   " when built"), err
    assert "the objectives' names must be distinct" in err
    (row,) = read_csv(out / "sweep.csv")
    # The builder checks its scenario itself (diagrams.loading.scenario_io.check_scenario).
    assert row["event"].startswith("refused: mm_dls_gpm: ") and "names must be distinct" in \
        row["event"], row["event"]


def _kill_the_worker(attempts):
    with open(attempts, "a") as f:
        f.write("attempt\n")
    os._exit(1)


def test_a_run_that_kills_its_worker_is_one_failed_row(tmp_path):
    """Tried once, not on each next worker (Dask retries 3 times by default)."""
    attempts = tmp_path / "attempts"
    with sweep_module._Client(2, None) as client:
        arrays, meta = sweep_module.task_outcome(client.submit(_kill_the_worker, attempts,
                                                               pure=False))
        assert client.submit(sum, [1, 2]).result() == 3  # the cluster is still there
    assert attempts.read_text() == "attempt\n"
    assert arrays is None
    assert meta["error"].startswith("KilledWorker: the run killed its worker process"), meta


def test_grid_times_samples(tmp_path):
    """Every grid point × every sample; the samples are default_rng(seed)'s
    draws in the order written, the same at each grid point."""
    path, sweep = load_sweep(write(tmp_path, TINY.replace(f"  {SCALE}: [0.5, 1.0]\n", "") + """\
samples:
  n: 3
  seed: 7
  fields:
    controller.initial_estimate_scale: {uniform: [0.4, 0.6]}
    controller.k1: {normal: [1.0, 0.1]}
"""))
    runs = sweep_runs(path, sweep)
    rng = np.random.default_rng(7)
    expected = [(rng.uniform(0.4, 0.6), rng.normal(1.0, 0.1)) for _ in range(3)]
    assert [r.values["controller"] for r in runs] == ["!Adaptive {}"] * 3 + ["!Nonlinear {}"] * 3
    for i, run in enumerate(runs):
        assert (run.values[SCALE], run.values["controller.k1"]) == expected[i % 3]
        assert f"initial_estimate_scale: {expected[i % 3][0]!r}" in run.text
    assert len({r.run_id for r in runs}) == 6


def test_run_id_follows_the_scenario(tmp_path):
    """A changed value changes only its runs' ids; another base is another id."""
    path, sweep = load_sweep(write(tmp_path, TINY))
    before = {r.run_id for r in sweep_runs(path, sweep)}
    path, sweep = load_sweep(write(tmp_path, TINY.replace("[0.5, 1.0]", "[0.5, 0.75]")))
    after = {r.run_id for r in sweep_runs(path, sweep)}
    assert len(before & after) == 2
    path, sweep = load_sweep(write(tmp_path, TINY.replace("base: planar_adaptive\n", "").replace(
        "vary:\n", "vary:\n  base: [planar_adaptive, planar_nonlinear]\n")))
    runs = sweep_runs(path, sweep)
    assert len(runs) == 8 and {r.run_id for r in runs[:4]} == before
    assert {r.scenario_id for r in runs} == {"planar_adaptive", "planar_nonlinear"}


@pytest.mark.skipif(not hasattr(PlanarScenario(), "model_error"),
                    reason="needs model_error on the planar scenarios (being added in main)")
def test_shipped_planar_sweep_loads():
    path, sweep = load_sweep("seed001_parameter_error")
    runs = sweep_runs(path, sweep)
    assert len(runs) == 24 and {r.values["controller"] for r in runs} == {"!Adaptive {}",
                                                                         "!Nonlinear {}"}


@pytest.mark.skipif(not hasattr(MobileControlScenario().model_error, "sensor_noise"),
                    reason="needs model_error.sensor_noise (being added in main)")
def test_shipped_mobile_sweep_loads():
    path, sweep = load_sweep("seed000_model_error")
    runs = sweep_runs(path, sweep)
    assert {r.scenario_id for r in runs} == {"mm_egpm_fuzzy_nn_learning", "mm_dls_gpm_tuned"}


def test_shipped_repeated_path_sweeps_load():
    path, sweep = load_sweep("seed000_repeated_payload")
    runs = sweep_runs(path, sweep)
    assert len(runs) == 48 and {r.scenario_id for r in runs} == {
        "mm_egpm_fuzzy_nn_repeated", "mm_egpm_fuzzy_nn_repeated_pid",
        "mm_egpm_fuzzy_nn_repeated_best_pid", "mm_hqp_repeated"}
    path, sweep = load_sweep("seed000_repeated_payload_dls")
    assert len(sweep_runs(path, sweep)) == 4


def test_the_report_says_which_method_holds_at_each_value():
    """A method is named at a value only if it keeps the task in every run there."""
    path, sweep = load_sweep("seed000_repeated_payload")
    runs = sweep_runs(path, sweep)

    def row(run):
        mass = run.values["model_error.payload.mass"]
        learning = run.values["base"] == "mm_egpm_fuzzy_nn_repeated"
        ok = mass <= (1.0 if learning else 0.0) and not (mass == 1.0 and run.values[
            "controller.seed"] == 2 and learning)
        return {"completed": ok, "event": "" if ok else "lift_off: at t = 1 s",
                "rms_position_error_late": 0.001, "min_support_force": 30.0 if ok else -1.0}
    lines = sweep_sentences(sweep, runs, [row(r) for r in runs])
    (holds,) = [line for line in lines if line.startswith("Which keeps the task in every run, "
                                                          "by model_error.payload.mass")]
    assert holds.endswith(": 0: mm_egpm_fuzzy_nn_repeated, mm_egpm_fuzzy_nn_repeated_pid, "
                          "mm_egpm_fuzzy_nn_repeated_best_pid, mm_hqp_repeated; 1: none; "
                          "2: none; 3: none.")


def test_dry_run_prints_the_runs_and_their_ids_and_runs_nothing(tmp_path, capsys, monkeypatch):
    def no_cluster(self):
        raise AssertionError("a cluster was started for a dry run")
    monkeypatch.setattr(sweep_module._Client, "__enter__", no_cluster)
    path = write(tmp_path, TINY)
    out = tmp_path / "out"
    assert main(["sweep", path, "--dry-run", "--duration", "0.2", "--set", "controller.k1=2",
                 "--out", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    runs = sweep_runs(*load_sweep(path), 0.2, [parse_set("controller.k1=2")])
    assert [line.split()[0] for line in lines[:-1]] == [run.run_id for run in runs]
    assert "controller = !Nonlinear {}, controller.initial_estimate_scale = 0.5" in lines[2]
    assert lines[-1] == f"4 runs, 0 with results in {out / 'runs'}"
    assert not out.exists()


def test_duration_and_set_apply_to_every_run(tmp_path):
    path = write(tmp_path, TINY)
    plain = sweep_runs(*load_sweep(path))
    changed = sweep_runs(*load_sweep(path), 0.2, [parse_set("controller.k1=2")])
    for run in changed:
        scenario = yaml_load_typed(schema=PlanarScenario, data=run.text)
        assert scenario.duration == 0.2 and scenario.controller.k1 == 2.0
    assert not {r.run_id for r in plain} & {r.run_id for r in changed}


@pytest.mark.parametrize("flags, message", [
    (["--duration", "-1"], "error: --duration must be positive, got -1.0"),
    (["--duration", "nan"], "error: --duration must be positive, got nan"),
    (["--set", "controller.initial_estimate_scale=2"],
     "error: --set controller.initial_estimate_scale: field 'controller.initial_estimate_scale' "
     "is varied by tiny.yaml; --set fixes what the sweep does not vary"),
    (["--set", "controller.k1=-1"],
     "error: --set controller.k1: field 'controller.k1' must be positive, got -1.0"),
    (["--set", "controller.k1"], "error: --set controller.k1: must be PATH=VALUE"),
])
def test_bad_sweep_flags_are_one_line(tmp_path, capsys, flags, message):
    code = main(["sweep", write(tmp_path, TINY), "--dry-run", *flags])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith(message) and err.count("\n") == 1, err
