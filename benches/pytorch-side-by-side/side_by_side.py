"""pytorch_mppi and this project's three forms on pytorch_mppi's README problem, in one run.

The problem: gym's pendulum swing-up (state theta, theta-dot; torque in [-2, 2]; dt 0.05),
T = 15, lambda 1, noise covariance 10, shifted nominal, 200 steps from hanging at rest. The
controller's model and running cost are pytorch_mppi's (its README and tests/pendulum.py); the
plant is gym's Pendulum-v1 written out below (numpy-free, so gym is not needed), charging
wrap(theta)^2 + 0.1 theta-dot^2 + 0.001 u^2 per step. A step counts as upright when
|wrap(theta)| < 0.3 rad at its start.

For each K and thread count it runs pytorch_mppi (float32 and float64, the README's dtype),
then `pendulum-side-by-side` (benches/src/bin), which runs our closures, lane form and
hand-written batched impl on the same problem, and prints one table: mean ms per command over
the seeds, total cost and steps upright (min-max over seeds), and the faster pytorch_mppi
dtype's time over each row's.

Run from the repository root, in a venv with `pip install torch pytorch-mppi`:

    cargo build --release -p mppi-benches --bin pendulum-side-by-side
    python benches/pytorch-side-by-side/side_by_side.py [--seeds 3]
"""

import argparse
import importlib.metadata
import json
import math
import platform
import subprocess
import time
from pathlib import Path

import torch
from pytorch_mppi import MPPI

STEPS = 200
UPRIGHT = 0.3
RUST_BIN = Path(__file__).resolve().parents[2] / "target" / "release" / "pendulum-side-by-side"


def dynamics(state, perturbed_action):
    """pytorch_mppi's pendulum model (README / tests/pendulum.py)."""
    th = state[:, 0].view(-1, 1)
    thdot = state[:, 1].view(-1, 1)
    g, m, l, dt = 10, 1, 1, 0.05
    u = torch.clamp(perturbed_action, -2, 2)
    newthdot = thdot + (-3 * g / (2 * l) * torch.sin(th + math.pi) + 3.0 / (m * l**2) * u) * dt
    newth = th + newthdot * dt
    newthdot = torch.clamp(newthdot, -8, 8)
    return torch.cat((newth, newthdot), dim=1)


def angle_normalize(x):
    return ((x + math.pi) % (2 * math.pi)) - math.pi


def running_cost(state, action):
    theta = state[:, 0]
    theta_dt = state[:, 1]
    return angle_normalize(theta) ** 2 + 0.1 * theta_dt**2


def plant_step(state, u):
    """gym Pendulum-v1: returns the next state and the step's cost."""
    th, thdot = state
    u = min(max(u, -2.0), 2.0)
    cost = angle_normalize(th) ** 2 + 0.1 * thdot**2 + 0.001 * u**2
    newthdot = min(max(thdot + (15.0 * math.sin(th) + 3.0 * u) * 0.05, -8.0), 8.0)
    return [th + newthdot * 0.05, newthdot], cost


def torch_episode(samples, seed, dtype, steps=STEPS):
    torch.manual_seed(seed)
    ctrl = MPPI(
        dynamics,
        running_cost,
        2,
        torch.tensor(10.0, dtype=dtype),
        num_samples=samples,
        horizon=15,
        lambda_=1.0,
        u_min=torch.tensor(-2.0, dtype=dtype),
        u_max=torch.tensor(2.0, dtype=dtype),
    )
    state = [math.pi, 0.0]
    total, upright, spent = 0.0, 0, 0.0
    for _ in range(steps):
        started = time.perf_counter()
        u = float(ctrl.command(torch.tensor(state, dtype=dtype)))
        spent += time.perf_counter() - started
        upright += abs(angle_normalize(state[0])) < UPRIGHT
        state, cost = plant_step(state, u)
        total += cost
    return {"ms_per_command": spent * 1e3 / steps, "total_cost": total, "upright": upright}


def torch_rows(samples, threads, seeds):
    torch.set_num_threads(threads)
    rows = {}
    for name, dtype in [("pytorch_mppi float32", torch.float32), ("pytorch_mppi float64", torch.float64)]:
        torch_episode(samples, 0, dtype, steps=20)  # warm-up
        rows[name] = [torch_episode(samples, seed, dtype) for seed in range(seeds)]
    return rows


def rust_rows(samples, threads, seeds, binary):
    out = subprocess.run(
        [str(binary), str(samples), str(threads), str(seeds)], check=True, capture_output=True, text=True
    ).stdout
    rows = {}
    for line in out.splitlines():
        r = json.loads(line)
        rows.setdefault(f"ours, {r['form']}", []).append(r)
    return rows


def span(values, fmt):
    lo, hi = min(values), max(values)
    return fmt.format(lo) if lo == hi else (fmt + "-" + fmt).format(lo, hi)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--samples", type=int, nargs="+", default=[1000, 4096])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--rust-bin", type=Path, default=RUST_BIN)
    args = parser.parse_args()
    print(f"torch {torch.__version__}, pytorch_mppi {importlib.metadata.version('pytorch-mppi')}, "
          f"python {platform.python_version()}, {args.seeds} seeds x {STEPS} steps")
    print()
    print("| K | threads | implementation | ms per command | total cost | steps upright | fastest pytorch_mppi / this |")
    print("|---|---|---|---|---|---|---|")
    for samples in args.samples:
        for threads in args.threads:
            rows = torch_rows(samples, threads, args.seeds)
            rows.update(rust_rows(samples, threads, args.seeds, args.rust_bin))
            mean_ms = {name: sum(r["ms_per_command"] for r in runs) / len(runs) for name, runs in rows.items()}
            reference = min(mean_ms[name] for name in mean_ms if name.startswith("pytorch_mppi"))
            for name, runs in rows.items():
                ms = mean_ms[name]
                cost = span([r["total_cost"] for r in runs], "{:.1f}")
                upright = span([r["upright"] for r in runs], "{}")
                print(f"| {samples} | {threads} | {name} | {ms:.3f} | {cost} | {upright} | {reference / ms:.1f}x |",
                      flush=True)


if __name__ == "__main__":
    main()
