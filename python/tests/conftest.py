"""Shared problems for the tests: settings, a NumPy unicycle and a double integrator; a
benchmark result without its wall-clock measurements; the check that a solve releases the GIL."""

from __future__ import annotations

import math
import sys
import threading
import time
from typing import Any, Callable

import numpy as np
import pytest

import mppi

# The benchmark runners are an optional part (the `benchmarks` feature, docs/python.md): a
# build without them leaves out the modules that use them.
if not hasattr(mppi, "run_benchmark"):
    collect_ignore = ["test_benchmark.py", "test_docs.py", "test_ethucy.py", "test_options.py", "test_reliability.py", "test_studies.py"]


def settings(**overrides: object) -> dict:
    """A small unicycle-sized controller config (the `[mppi]` table of a TOML file)."""
    config = {
        "samples": 128,
        "horizon": 15,
        "dt": 0.1,
        "temperature": 1.0,
        "noise_sigma": [0.4, 0.8],
        "control_min": [0.0, -1.5],
        "control_max": [1.5, 1.5],
        "seed": 3,
    }
    config.update(overrides)
    return config


def unicycle_step(x: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
    """Batched unicycle: x (K, 3) = [px, py, heading], u (K, 2) = [speed, yaw rate]."""
    heading = x[:, 2]
    return np.stack(
        [
            x[:, 0] + u[:, 0] * np.cos(heading) * dt,
            x[:, 1] + u[:, 0] * np.sin(heading) * dt,
            heading + u[:, 1] * dt,
        ],
        axis=1,
    )


def double_integrator_step(x: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
    """The built-in double_integrator's semi-implicit Euler in float32: v += a dt, p += v dt."""
    v = x[:, 2:] + u * np.float32(dt)
    return np.concatenate([x[:, :2] + v * np.float32(dt), v], axis=1)


TIMINGS = {"step_ms", "ms_per_step_mean", "ms_per_step_p95", "qp_us", "qp_us_mean", "qp_us_p95", "wall_s"}


def untimed(value: Any) -> Any:
    """`value` (a run's plain data) without its timings, the only fields a merge may change;
    `shard_file` dropped too (a merged run has none)."""
    if isinstance(value, dict):
        return {k: untimed(v) for k, v in value.items() if k not in TIMINGS | {"shard_file"}}
    if isinstance(value, list):
        return [untimed(v) for v in value]
    return value


@pytest.fixture
def goal() -> np.ndarray:
    return np.array([2.0, 0.5], dtype=np.float32)


def _timed_solve(ctrl: Any, state: np.ndarray, stamps: list[float] | None = None) -> tuple[float, float]:
    """Start and end (perf_counter) of one solve of `ctrl` from `state`; while it runs, a
    second thread appends the time to `stamps` as fast as it can, if given."""
    stop = threading.Event()
    sink: list[float] = stamps if stamps is not None else []

    def spin() -> None:
        while not stop.is_set():
            sink.append(time.perf_counter())

    thread = threading.Thread(target=spin) if stamps is not None else None
    if thread is not None:
        thread.start()
    try:
        start = time.perf_counter()
        ctrl.command(state)
        end = time.perf_counter()
    finally:
        stop.set()
        if thread is not None:
            thread.join()
    return start, end


def assert_gil_released(make: Callable[[int], Any], state: np.ndarray) -> None:
    """Fails unless a solve of `make(iterations)` (a controller of that many iterations) lets
    another Python thread run in its middle half.

    Holding the GIL, the solve would let the other thread run only at its very ends (Python
    code cannot run while a thread in C holds it, and it never yields it); released, the other
    thread runs throughout, the middle half included. The workload is sized from a calibration
    solve, so that the middle half spans many switch intervals (the longest the other thread
    could wait for the GIL at either end) on a fast machine and a slow one."""
    interval = sys.getswitchinterval()
    start, end = _timed_solve(make(1), state)
    per_iteration = max(end - start, 1e-6)
    iterations = min(10_000, max(1, math.ceil(40 * interval / per_iteration)))
    stamps: list[float] = []
    for _ in range(6):
        stamps.clear()
        start, end = _timed_solve(make(iterations), state, stamps)
        if end - start >= 20 * interval or iterations == 10_000:
            break
        # Faster than the calibration said (a quieter machine): grow the workload.
        iterations = min(10_000, 2 * iterations)
    quarter = (end - start) / 4
    assert quarter > interval, f"the solve ({end - start:.4f} s) spans too few switch intervals to tell"
    middle = [t for t in stamps if start + quarter < t < end - quarter]
    assert middle, f"the other thread never ran in the middle half of a {end - start:.3f} s solve"
