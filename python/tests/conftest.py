"""Shared problems for the tests: settings, a NumPy unicycle and a double integrator; a
benchmark result without its wall-clock measurements."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest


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
