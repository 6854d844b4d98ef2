"""pytorch_mppi and this project's three forms on pytorch_mppi's README problem, in one run.

The problem: gym's pendulum swing-up (state theta, theta-dot; torque in [-2, 2]; dt 0.05),
T = 15, lambda 1, noise covariance 10, shifted nominal, 200 steps from hanging at rest. The
controller's model and running cost are pytorch_mppi's (its README and tests/pendulum.py); the
plant is gym's Pendulum-v1 written out below (numpy-free, so gym is not needed), charging
wrap(theta)^2 + 0.1 theta-dot^2 + 0.001 u^2 per step. A step counts as upright when
|wrap(theta)| < 0.3 rad at its start.

For each K and thread count it runs pytorch_mppi (float32 and float64, the README's dtype),
our Python package (`import mppi`) with built-in parts, with the model and cost compiled by
numba (`numba.cfunc`, as a user would write them: `math.sin`, no fastmath; and a row with
`fastmath=True`) and with Python callables, then
`pendulum-side-by-side` (benches/src/bin), which runs our closures, lane form and
hand-written batched impl on the same problem, and prints one table: mean ms per command over
the seeds, total cost and steps upright (min-max over seeds), the faster pytorch_mppi
dtype's time over each row's and the Python callables' time over each row's. A last table times the paper's PGIF solve from Python.

Run from the repository root, in a venv with `pip install torch pytorch-mppi numba ./python`
(without numba its rows are left out, and the output says so):

    cargo build --release -p mppi-benches --bin pendulum-side-by-side
    python benches/pytorch-side-by-side/side_by_side.py [--seeds 3] [--no-rust-bin] [--write docs/python.md]

`--write PAGE` also puts the tables, with the machine and the run's settings, between the
page's `<!-- generated: side-by-side -->` and `<!-- end -->` lines (no number by hand).
"""

import argparse
import importlib.metadata
import json
import math
import os
import platform
import re
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import torch
from pytorch_mppi import MPPI

try:
    import numba
    from numba import types
except ImportError:  # the numba rows are left out (said in the output)
    numba = None

import mppi

STEPS = 200
UPRIGHT = 0.3
PAPER = Path(__file__).resolve().parents[2] / "examples" / "social-nav" / "configs" / "paper.toml"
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


def plant_episode(command, steps):
    """The plant from hanging at rest under `command(state) -> torque`, each call timed."""
    state = [math.pi, 0.0]
    total, upright, spent = 0.0, 0, 0.0
    for _ in range(steps):
        started = time.perf_counter()
        u = command(state)
        spent += time.perf_counter() - started
        upright += abs(angle_normalize(state[0])) < UPRIGHT
        state, cost = plant_step(state, u)
        total += cost
    return {"ms_per_command": spent * 1e3 / steps, "total_cost": total, "upright": upright}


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
    return plant_episode(lambda state: float(ctrl.command(torch.tensor(state, dtype=dtype))), steps)


def torch_rows(samples, threads, seeds):
    torch.set_num_threads(threads)
    rows = {}
    for name, dtype in [("pytorch_mppi float32", torch.float32), ("pytorch_mppi float64", torch.float64)]:
        torch_episode(samples, 0, dtype, steps=20)  # warm-up
        rows[name] = [torch_episode(samples, seed, dtype) for seed in range(seeds)]
    return rows


def mppi_settings(samples, seed):
    """pytorch_mppi's settings as our `[mppi]` table (white noise, lambda U' Sigma^-1 eps)."""
    return {"samples": samples, "horizon": 15, "dt": 0.05, "temperature": 1.0, "noise_sigma": [math.sqrt(10.0)],
            "noise_time_correlation": 0.0, "control_cost_weight": 1.0, "smoothing": None, "seed": seed,
            "control_min": [-2.0], "control_max": [2.0]}


def numpy_step(x, u, dt):
    """pytorch_mppi's pendulum model, batched in NumPy: x (K, 2), u (K, 1)."""
    torque = np.clip(u[:, 0], -2.0, 2.0)
    speed = x[:, 1] + (-15.0 * np.sin(x[:, 0] + math.pi) + 3.0 * torque) * dt
    return np.stack([x[:, 0] + speed * dt, np.clip(speed, -8.0, 8.0)], axis=1)


def numpy_cost(x, u, point):
    return angle_normalize(x[:, 0]) ** 2 + 0.1 * x[:, 1] ** 2


def numba_parts(fastmath):
    """pytorch_mppi's pendulum model and cost as numba cfuncs over a chunk of n rollouts
    (component-major: theta of rollout k at x[k], theta-dot at x[n + k])."""
    f32p = types.CPointer(types.float32)

    @numba.cfunc(types.void(f32p, f32p, f32p, types.int64, types.float32, f32p), fastmath=fastmath)
    def step(x, u, x_next, n, dt, params):
        for k in range(n):
            torque = min(max(u[k], -2.0), 2.0)
            speed = x[n + k] + (-15.0 * math.sin(x[k] + math.pi) + 3.0 * torque) * dt
            x_next[k] = x[k] + speed * dt
            x_next[n + k] = min(max(speed, -8.0), 8.0)

    @numba.cfunc(types.void(types.int64, f32p, f32p, f32p, types.int64, f32p), fastmath=fastmath)
    def cost(point, x, u, acc, n, params):
        for k in range(n):
            angle = (x[k] + math.pi) % (2 * math.pi) - math.pi
            acc[k] += angle**2 + 0.1 * x[n + k] ** 2

    return step, cost


NUMBA = {fastmath: numba_parts(fastmath) for fastmath in (False, True)} if numba else {}


def numba_form(fastmath):
    step, cost = NUMBA[fastmath]
    return mppi.Dynamics(step, state_dim=2, control_dim=1), [mppi.Cost(cost, name="pendulum")]


# Our Python package: the built-in pendulum (g / l = 15, 1 / (m l^2) = 3; no speed clamp) and
# state tracking to upright (wrap(theta)^2 + 0.1 theta-dot^2, theta an angle), or the model and
# cost above as numba cfuncs (on the backend asked for, without the GIL) or as Python callables
# (always one thread: the GIL is held).
PYTHON_FORMS = {
    "ours from Python, built-in parts": lambda: (
        {"kind": "pendulum", "mass": 1.0 / 3.0, "length": 1.0, "gravity": 15.0},
        [{"kind": "state_tracking", "reference": [[0.0, 0.0]], "weights": [1.0, 0.1], "angles": [0]}]),
    **({"ours from Python, numba cfuncs": lambda: numba_form(False),
        "ours from Python, numba cfuncs, fastmath": lambda: numba_form(True)} if numba else {}),
    "ours from Python, Python callables": lambda: (
        mppi.Dynamics(numpy_step, state_dim=2, control_dim=1), [mppi.Cost(numpy_cost, name="pendulum")]),
}


def python_episode(form, samples, threads, seed, steps=STEPS):
    dynamics, costs = PYTHON_FORMS[form]()
    # With Python callables the solve runs on the calling thread whatever the thread count.
    callables = isinstance(dynamics, mppi.Dynamics) and dynamics.compiled is None
    backend = None if callables or threads == 1 else {"kind": "rayon", "threads": threads}
    ctrl = mppi.Controller(mppi_settings(samples, seed), dynamics, costs, backend=backend or {"kind": "serial"})
    return plant_episode(lambda state: float(ctrl.command(np.array(state, dtype=np.float32))[0]), steps)


def python_rows(samples, threads, seeds):
    rows = {}
    for form in PYTHON_FORMS:
        python_episode(form, samples, threads, 0, steps=20)  # warm-up
        rows[form] = [python_episode(form, samples, threads, seed) for seed in range(seeds)]
    return rows


def pgif_table(solves=50):
    """The paper's PGIF solve (examples/social-nav/configs/paper.toml: its [mppi] table, the
    unicycle and the pgif method's costs) from Python with built-in parts, among four
    walkers: mean ms per solve on 1 and 2 threads."""
    paper = tomllib.loads(PAPER.read_text())
    settings = paper["mppi"]
    costs = next(m["costs"] for m in paper["methods"] if m["name"] == "pgif")
    walkers = np.array([[3.0, 1.0, 0.0, -0.5], [5.0, -1.0, 0.0, 0.5], [7.0, 0.5, -0.5, 0.0], [9.0, -0.5, 0.3, 0.3]])
    emit("")
    emit("| solve | threads | ms per solve |")
    emit("|---|---|---|")
    for threads in (1, 2):
        backend = {"kind": "serial"} if threads == 1 else {"kind": "rayon", "threads": threads}
        ctrl = mppi.Controller(settings, {"kind": "unicycle"}, costs, backend=backend)
        ctrl.solve(np.zeros(3), time=0.0, agents=walkers)  # warm-up
        started = time.perf_counter()
        for k in range(solves):
            ctrl.solve(np.zeros(3), time=0.1 * k, agents=walkers)
        ms = (time.perf_counter() - started) * 1e3 / solves
        what = f"paper's PGIF, K {settings['samples']}, T {settings['horizon']}, 4 walkers, from Python (built-in parts)"
        emit(f"| {what} | {threads} | {ms:.3f} |")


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


LINES = []


def emit(line):
    """Prints a line of the tables and keeps it for `--write`."""
    print(line, flush=True)
    LINES.append(line)


def machine():
    model = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                  if line.startswith("model name")), platform.processor())
    return f"{model} ({os.cpu_count()} cores)"


def write_block(page, command, load_at_start):
    """Replaces the page's generated side-by-side block with this run's tables."""
    header = (f"Generated by `{command}` on {machine()}, load average (1 min) {load_at_start:.2f} at "
              f"the start and {os.getloadavg()[0]:.2f} at the end of the run.")
    block = "\n".join(["<!-- generated: side-by-side -->", header, ""] + LINES + ["<!-- end -->"])
    text = page.read_text()
    pattern = re.compile(r"<!-- generated: side-by-side -->.*?<!-- end -->", re.S)
    if not pattern.search(text):
        raise SystemExit(f"{page}: no <!-- generated: side-by-side --> ... <!-- end --> block to write")
    page.write_text(pattern.sub(lambda _: block, text))


def main():
    load_at_start = os.getloadavg()[0]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--samples", type=int, nargs="+", default=[1000, 4096])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--rust-bin", type=Path, default=RUST_BIN)
    parser.add_argument("--no-rust-bin", action="store_true", help="leave out the Rust binary's rows")
    parser.add_argument("--write", type=Path, metavar="PAGE", help="also write the tables into PAGE's generated block")
    args = parser.parse_args()
    numba_version = f"numba {numba.__version__}" if numba else "numba not installed (its rows left out)"
    emit(f"torch {torch.__version__}, pytorch_mppi {importlib.metadata.version('pytorch-mppi')}, {numba_version}, "
         f"python {platform.python_version()}, {args.seeds} seeds x {STEPS} steps.")
    emit("")
    emit("| K | threads | implementation | ms per command | total cost | steps upright | fastest pytorch_mppi / this "
         "| Python callables / this |")
    emit("|---|---|---|---|---|---|---|---|")
    for samples in args.samples:
        for threads in args.threads:
            rows = torch_rows(samples, threads, args.seeds)
            rows.update(python_rows(samples, threads, args.seeds))
            if not args.no_rust_bin:
                rows.update(rust_rows(samples, threads, args.seeds, args.rust_bin))
            mean_ms = {name: sum(r["ms_per_command"] for r in runs) / len(runs) for name, runs in rows.items()}
            reference = min(mean_ms[name] for name in mean_ms if name.startswith("pytorch_mppi"))
            callables = mean_ms["ours from Python, Python callables"]
            for name, runs in rows.items():
                ms = mean_ms[name]
                cost = span([r["total_cost"] for r in runs], "{:.1f}")
                upright = span([r["upright"] for r in runs], "{}")
                emit(f"| {samples} | {threads} | {name} | {ms:.3f} | {cost} | {upright} | {reference / ms:.1f}x "
                     f"| {callables / ms:.1f}x |")
    pgif_table()
    if args.write:
        command = " ".join(["python benches/pytorch-side-by-side/side_by_side.py"] + sys.argv[1:])
        write_block(args.write, command, load_at_start)


if __name__ == "__main__":
    main()
