"""Executors (issue 16): the sweeps' points in this process or as Dask tasks on a real LocalCluster
(worker processes, the real scheduler; no mocks). The same numbers bit for bit, a killed worker's
task rerun with an identical result, TM checkpoints that a rerun resumes from, clear errors for a
scheduler that does not answer and for bad counts, and nothing of Dask without the flags."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from aeroarma.aeroelastic.sweep import model_sweep, point_checkpoint, refine_crossing, sweep_point
from aeroarma.errors import ExecutorError
from aeroarma.executors import SerialExecutor, make_executor
from aeroarma.fmi.cosim import Checkpoint, CoSimUnit, run_coupled

distributed = pytest.importorskip("distributed", reason="the dask extra is part of the test install (Makefile)")

MODELS = Path(__file__).parents[1] / "models"
CLI = [sys.executable, "-m", "aeroarma"]
# results that differ between two runs of the same numbers: wall times
UNTIMED = ("timing_s", "cost")


@pytest.fixture(scope="module")
def cluster():
    """A LocalCluster of two worker processes, one thread each, as `--workers 2` starts it."""
    executor = make_executor(workers=2)
    yield executor
    executor.close()


def _run(args, **kwargs):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    return subprocess.run(CLI + args, capture_output=True, text=True, env=env, **kwargs)


def test_workers_write_the_serial_run_s_numbers_bit_for_bit_and_serial_starts_no_dask(tmp_path):
    """The must-hold of the issue on the default case: `--workers 2` gives flutter.json's numbers
    and sweep.csv of the serial run exactly; the serial run never imports dask."""
    probe = ("import sys; from aeroarma.commands.cli import main; code = main(sys.argv[1:]); "
             "print('dask imported:', any(m == 'dask' or m.startswith(('dask.', 'distributed')) for m in sys.modules)); "
             "sys.exit(code)")
    serial = subprocess.run([sys.executable, "-c", probe, "flutter", str(MODELS / "typical_section"), "--out",
                             str(tmp_path / "serial")], capture_output=True, text=True,
                            env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert serial.returncode == 0, serial.stderr
    assert "dask imported: False" in serial.stdout
    parallel = _run(["flutter", str(MODELS / "typical_section"), "--out", str(tmp_path / "workers"), "--workers", "2"])
    assert parallel.returncode == 0, parallel.stderr
    assert "Dask dashboard: http" in parallel.stderr and "points: [" in parallel.stderr
    a, b = (json.loads((tmp_path / name / "flutter.json").read_text()) for name in ("serial", "workers"))
    assert {k: v for k, v in a.items() if k not in UNTIMED} == {k: v for k, v in b.items() if k not in UNTIMED}
    assert a["cost"]["tm"]["steps"] == b["cost"]["tm"]["steps"]  # the same points, refinement included
    assert (tmp_path / "serial" / "sweep.csv").read_bytes() == (tmp_path / "workers" / "sweep.csv").read_bytes()
    assert abs(a["flutter_density"]["tm"] - 0.823696) < 1e-6  # and the numbers are the case's


def test_a_killed_worker_s_task_is_rerun_with_an_identical_result(default_case, cluster):
    """SIGKILL a worker process while it runs a point: Dask reruns the task elsewhere and every
    point equals the serial run's bit for bit."""
    model = default_case["zoh"]
    densities = [0.3, 0.45, 0.6, 0.75, 0.9, 1.0]
    # responses long enough (about 1 s a point) that the kill lands inside a task (not fitted: the
    # modes have decayed long before the end)
    serial = model_sweep(model, model.fmus["piston"], "tm", duration=10.0)
    expected = {p.density: p for p in serial.run(densities, fit=False)}
    client = cluster.client
    killed = []

    def kill_a_busy_worker():
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not killed:
            busy = [w for w, keys in client.processing().items() if keys]
            if busy:
                pids = client.run(os.getpid, workers=busy[:1])
                pid = pids[busy[0]]
                time.sleep(0.3)  # inside the task, past its start
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
            time.sleep(0.05)

    sweep = model_sweep(model, model.fmus["piston"], "tm", duration=10.0, executor=cluster)
    killer = threading.Thread(target=kill_a_busy_worker)
    killer.start()
    got = {p.density: p for p in sweep.run(densities, fit=False)}
    killer.join()
    assert killed, "no worker was busy to be killed"
    assert sorted(got) == densities
    for rho in densities:
        assert np.array_equal(got[rho].response.q, expected[rho].response.q)
        assert np.array_equal(got[rho].response.fa, expected[rho].response.fa)


def test_the_zero_damping_refinement_rounds_agree_with_the_serial_ones(default_case, cluster):
    """The refinement's rounds run their densities side by side on workers and give the serial
    crossing exactly (the rounds do not depend on the executor)."""
    from aeroarma.aeroelastic.sweep import damping_crossing
    model = default_case["foh"]  # the case's hold
    densities = np.array([0.7, 0.8, 0.9])
    crossings = []
    for executor in (SerialExecutor(), cluster):
        sweep = model_sweep(model, model.fmus["arma"], "arma", executor=executor)
        damping = [p.modes.damping_ratio for p in sorted(sweep.run(densities), key=lambda p: p.density)]
        crossings.append(damping_crossing(sweep, densities, np.array(damping), refine=True))
    assert crossings[0].density == crossings[1].density
    assert crossings[0].frequency_hz == crossings[1].frequency_hz
    assert abs(crossings[0].density - 0.823723) < 1e-6


@pytest.mark.parametrize("f, lo, hi, root", [
    (lambda x: 0.3 - x * x, 0.5, 0.6, np.sqrt(0.3)),
    (lambda x: np.tanh(5 * (0.55 - x)), 0.5, 0.6, 0.55),
    (lambda x: 0.03 * np.sin(20 * (0.71 - x)), 0.6, 0.8, 0.71),
    (lambda x: (0.77 - x) ** 3, 0.7, 0.9, 0.77),  # a triple zero: no superlinear help
    (lambda x: np.where(x < 0.43, 1.0, -1.0) * (1e-3 + abs(x - 0.43)), 0.4, 0.5, 0.43),  # a jump
])
def test_refine_crossing_finds_analytic_zeros_to_the_tolerance(f, lo, hi, root):
    rounds = []

    def evaluate(xs):
        rounds.append(len(xs))
        return [float(f(x)) for x in xs]

    xtol = 1e-6 * hi
    found = refine_crossing(evaluate, lo, hi, float(f(lo)), float(f(hi)), xtol)
    assert abs(found - root) <= xtol
    assert set(rounds) == {2} and len(rounds) <= 20


def test_refine_crossing_refuses_a_bracket_without_a_sign_change():
    with pytest.raises(ValueError, match=r"f\(0.5\) > 0 >= f\(0.6\), got -1 and -2"):
        refine_crossing(lambda xs: [0.0] * len(xs), 0.5, 0.6, -1.0, -2.0, 1e-7)


def test_a_coupled_run_resumes_from_its_checkpoint_bitwise(default_case, tmp_path):
    """run_coupled checkpoints every 40 steps; a run stopped at step 130 resumes from step 120 and
    gives the uninterrupted response exactly; a complete one (kept) is taken without a step."""
    model = default_case["zoh"]
    forcing = np.zeros((1, model.n))
    forcing[0, 0] = 50.0

    def run(checkpoint=None, stop_at=None):
        def progress(done, total):
            if stop_at is not None and done == stop_at:
                raise KeyboardInterrupt
            steps.append(done)
        steps = []
        with CoSimUnit(model.fmus["structure"]) as s, CoSimUnit(model.fmus["piston"]) as a:
            s.initialize()
            a.initialize(rho=0.8)
            return run_coupled(s, a, 300, model.dt, forcing, progress=progress, checkpoint=checkpoint), steps

    reference, _ = run()
    checkpoint = Checkpoint(tmp_path / "tm.npz", 40, keep_complete=True)
    with pytest.raises(KeyboardInterrupt):
        run(checkpoint, stop_at=130)
    resumed, steps = run(checkpoint)
    assert steps[0] == 121  # from the checkpoint at step 120
    for name in ("q", "qdot", "fa"):
        assert np.array_equal(getattr(resumed, name), getattr(reference, name))
    again, steps = run(checkpoint)  # complete: no step run
    assert steps == [] and np.array_equal(again.q, reference.q)


def test_a_sweep_point_with_a_checkpoint_folder_keeps_its_finished_response(default_case, tmp_path, caplog):
    """A TM point's complete checkpoint is what a rerun after a crash of the whole run takes."""
    import logging
    from dataclasses import replace
    model = default_case["zoh"]
    sweep = model_sweep(model, model.fmus["piston"], "tm")
    config = replace(sweep.config, checkpoint_every=500)
    first = sweep_point(sweep.units, config, 0.7, checkpoints=tmp_path)
    assert point_checkpoint(tmp_path, config, 0.7).path.exists()
    with caplog.at_level(logging.INFO, logger="aeroarma.fmi.checkpoint"):
        second = sweep_point(sweep.units, config, 0.7, checkpoints=tmp_path)
    assert "resumed from" in caplog.text and f"at step {config.n_steps}" in caplog.text
    assert np.array_equal(first.response.q, second.response.q)
    assert np.array_equal(first.modes.damping_ratio, second.modes.damping_ratio)


def test_a_scheduler_that_does_not_answer_is_a_clear_error_within_seconds(tmp_path):
    start = time.monotonic()
    result = _run(["flutter", str(MODELS / "typical_section"), "--out", str(tmp_path / "out"),
                   "--scheduler", "tcp://127.0.0.1:9"], timeout=60)
    elapsed = time.monotonic() - start
    assert result.returncode == 2, result.stderr
    assert "--scheduler tcp://127.0.0.1:9: nothing listens on 127.0.0.1 port 9 (connection refused)" in result.stderr
    assert elapsed < 30
    assert not (tmp_path / "out").exists()  # refused before the run's folder is touched


@pytest.mark.parametrize("flags, message", [
    (["--workers", "0"], "--workers 0: must be a whole number >= 1"),
    (["--workers", "-3"], "--workers -3: must be a whole number >= 1"),
    (["--workers", "2", "--threads-per-worker", "0"], "--threads-per-worker 0: must be a whole number >= 1"),
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:9"], "give one"),
    (["--threads-per-worker", "2"], "--threads-per-worker needs --workers"),
])
def test_a_wrong_worker_count_is_a_clear_error(flags, message):
    with pytest.raises(ExecutorError, match=message.replace("(", r"\(")):
        make_executor(*_flags(flags))


def _flags(flags):
    values = dict(zip(flags[::2], flags[1::2]))
    return (int(values["--workers"]) if "--workers" in values else None, values.get("--scheduler"),
            int(values["--threads-per-worker"]) if "--threads-per-worker" in values else None)


def test_the_command_line_reports_a_wrong_worker_count_with_exit_2(tmp_path):
    result = _run(["flutter", str(MODELS / "typical_section"), "--out", str(tmp_path / "out"), "--workers", "0"])
    assert result.returncode == 2
    assert "aeroarma: error: --workers 0: must be a whole number >= 1" in result.stderr
    assert not (tmp_path / "out").exists()


def test_a_boundary_on_workers_equals_the_serial_one(cluster, tmp_path):
    """`aeroarma boundary`'s Mach points as tasks (issue 18 on the executor of issue 16): the same
    points, wall times aside."""
    from test_boundary import BOUNDARY, _case
    from aeroarma.case import load_case
    from aeroarma.boundary.study import boundary_study
    case = load_case(_case(tmp_path, BOUNDARY))
    serial = boundary_study(case, tmp_path / "serial", [1.8, 2.2])
    parallel = boundary_study(case, tmp_path / "workers", [1.8, 2.2], executor=cluster)

    def untimed(value):  # wall times aside, at any depth (the point's, its identification's, its TM check's)
        if isinstance(value, dict):
            return {k: untimed(v) for k, v in value.items() if k != "seconds"}
        return [untimed(v) for v in value] if isinstance(value, list) else value
    assert untimed(serial["points"]) == untimed(parallel["points"])
    assert all(p["tm"] is not None for p in parallel["points"])  # piston theory time-marches by default
    assert [p["mach"] for p in parallel["points"]] == [1.8, 2.2]


def test_a_sweep_of_no_duration_is_refused_not_read_as_the_case_s(default_case):
    model = default_case["zoh"]
    with pytest.raises(ValueError, match="sweep duration 0.0 s: must be > 0"):
        model_sweep(model, model.fmus["piston"], "tm", duration=0.0)
    assert model_sweep(model, model.fmus["piston"], "tm").config.n_steps == round(model.case["sweep"]["duration"] / model.dt)
