"""Compiled dynamics and costs (numba cfuncs, SciPy LowLevelCallables, ctypes pointers): the
backend asked for, the same bits for any thread count and chunk size, non-finite rollouts
excluded, signatures checked, params changed between solves through the part."""

from __future__ import annotations

import ctypes
import math
from typing import Any

import numpy as np
import pytest

import mppi
from conftest import assert_gil_released, settings

numba = pytest.importorskip("numba", reason="numba has no wheel for this interpreter: compiled parts untested")
from numba import cfunc, types  # noqa: E402

F32P = types.CPointer(types.float32)
STEP = types.void(F32P, F32P, F32P, types.int64, types.float32, F32P)
RUNNING = types.void(types.int64, F32P, F32P, F32P, types.int64, F32P)
TERMINAL = types.void(F32P, F32P, types.int64, F32P)


@cfunc(STEP)
def integrator_step(x, u, x_next, n, dt, params):
    """The built-in double_integrator in float32: v += a dt, p += v dt."""
    for k in range(n):
        for axis in range(2):
            v = x[(2 + axis) * n + k] + u[axis * n + k] * dt
            x_next[(2 + axis) * n + k] = v
            x_next[axis * n + k] = x[axis * n + k] + v * dt


@cfunc(TERMINAL)
def goal_terminal(x, acc, n, params):
    """params = [gx, gy, weight]: weight * |p - g|^2, as the built-in terminal_goal."""
    for k in range(n):
        dx = x[k] - params[0]
        dy = x[n + k] - params[1]
        acc[k] += params[2] * (dx * dx + dy * dy)


@cfunc(RUNNING)
def effort(point, x, u, acc, n, params):
    """0.01 |u|^2 per point; NaN for a rollout whose first control exceeds params[0] at point 0."""
    for k in range(n):
        c = 0.01 * (u[k] * u[k] + u[n + k] * u[n + k])
        if point == 0 and u[k] > params[0]:
            c = math.nan
        acc[k] += c


@cfunc(STEP)
def pendulum_step(x, u, x_next, n, dt, params):
    for k in range(n):
        torque = min(max(u[k], -2.0), 2.0)
        speed = x[n + k] + (-15.0 * math.sin(x[k] + math.pi) + 3.0 * torque) * dt
        x_next[k] = x[k] + speed * dt
        x_next[n + k] = min(max(speed, -8.0), 8.0)


@cfunc(RUNNING)
def pendulum_cost(point, x, u, acc, n, params):
    for k in range(n):
        angle = (x[k] + math.pi) % (2.0 * math.pi) - math.pi
        acc[k] += angle * angle + 0.1 * x[n + k] * x[n + k]


INTEGRATOR = {"noise_sigma": [1.0, 1.0], "control_min": [-2.0, -2.0], "control_max": [2.0, 2.0], "samples": 300}
PENDULUM = {"samples": 500, "horizon": 15, "dt": 0.05, "temperature": 1.0, "noise_sigma": [10 ** 0.5],
            "control_cost_weight": 1.0, "control_min": [-2.0], "control_max": [2.0], "seed": 7}


def address(f: Any) -> int:
    """A numba cfunc's address (numba types it as optional)."""
    return f.address


def compiled_integrator(**overrides) -> mppi.Dynamics:
    return mppi.Dynamics(integrator_step, state_dim=4, control_dim=2, **overrides)


def goal_cost(goal=(1.0, 0.5), weight=10.0) -> mppi.Cost:
    return mppi.Cost(terminal=goal_terminal, params=[goal[0], goal[1], weight], name="goal")


BACKENDS = [
    {"kind": "serial", "chunk": 1},
    {"kind": "serial", "chunk": 7},
    {"kind": "serial", "chunk": 300},
    {"kind": "rayon", "threads": 1, "chunk": 64},
    {"kind": "rayon", "threads": 2, "chunk": 5},
    {"kind": "rayon", "threads": 3, "chunk": 64},
    {"kind": "spin", "threads": 2, "chunk": 16},
    {"kind": "spin", "threads": 3, "chunk": 100},
]


def closed_loop(ctrl: mppi.Controller, x0, solves: int = 4):
    """Every solve's report as bytes of its arrays, the state moved by the report's plan."""
    out = []
    x = np.asarray(x0, dtype=np.float32)
    for k in range(solves):
        r = ctrl.solve(x, time=0.1 * k)
        out.append((r.command.tobytes(), r.optimal.tobytes(), r.trajectory.tobytes(), r.rollout_costs.tobytes(),
                    r.weights.tobytes(), r.best_terms.tobytes(), r.non_finite))
        x = r.trajectory[1] if len(r.trajectory) > 1 else x
    return out


@pytest.mark.parametrize("backend", BACKENDS[3:], ids=lambda b: f"{b['kind']}-{b['threads']}-{b['chunk']}")
def test_compiled_parts_run_on_the_backend_asked_for(backend):
    dynamics, cost = compiled_integrator(), goal_cost()
    assert dynamics.compiled == "numba.cfunc" and cost.compiled == "numba.cfunc"
    ctrl = mppi.Controller(settings(**INTEGRATOR), dynamics, [cost], backend=backend)
    assert ctrl.backend == backend["kind"]
    assert ctrl.command(np.zeros(4)).shape == (2,)


def test_the_same_bits_for_any_thread_count_and_chunk_size():
    def run(backend):
        cost = mppi.Cost(effort, params=[1.5], name="effort")
        ctrl = mppi.Controller(settings(**INTEGRATOR), compiled_integrator(), [goal_cost(), cost], backend=backend)
        return closed_loop(ctrl, np.zeros(4))

    def pendulum(backend):
        ctrl = mppi.Controller(PENDULUM, mppi.Dynamics(pendulum_step, state_dim=2, control_dim=1),
                               [mppi.Cost(pendulum_cost)], backend=backend)
        return closed_loop(ctrl, [math.pi, 0.0])

    for problem in (run, pendulum):
        reference = problem(BACKENDS[0])
        assert reference[0][6] > 0 or problem is pendulum, "the NaN rule is exercised"
        for backend in BACKENDS[1:]:
            assert problem(backend) == reference, backend


def test_compiled_parts_match_the_built_in_ones():
    built_in = mppi.Controller(settings(**INTEGRATOR), {"kind": "double_integrator"},
                               [{"kind": "terminal_goal", "goal": [1.0, 0.5], "weight": 10.0}])
    compiled = mppi.Controller(settings(**INTEGRATOR), compiled_integrator(), [goal_cost()])
    for k in range(3):
        a, b = (c.solve(np.zeros(4), time=0.1 * k) for c in (built_in, compiled))
        np.testing.assert_allclose(b.trajectory, a.trajectory, rtol=1e-5, atol=1e-5)
        np.testing.assert_allclose(b.rollout_costs, a.rollout_costs, rtol=1e-4, atol=1e-4)


def test_a_mixed_problem_takes_the_python_path_and_agrees():
    def numpy_goal(x):
        return 10.0 * ((x[:, 0] - 1.0) ** 2 + (x[:, 1] - 0.5) ** 2)

    mixed = mppi.Controller(settings(**INTEGRATOR), compiled_integrator(), [mppi.Cost(terminal=numpy_goal)])
    assert mixed.backend == "python"
    compiled = mppi.Controller(settings(**INTEGRATOR), compiled_integrator(), [goal_cost()],
                               backend={"kind": "serial"})
    np.testing.assert_allclose(mixed.solve(np.zeros(4)).rollout_costs, compiled.solve(np.zeros(4)).rollout_costs,
                               rtol=1e-5)
    with pytest.raises(ValueError, match="calling thread"):
        mppi.Controller(settings(**INTEGRATOR), compiled_integrator(), [mppi.Cost(terminal=numpy_goal)],
                        backend={"kind": "spin"})


def test_non_finite_rollouts_are_excluded_and_counted():
    cost = mppi.Cost(effort, params=[1.0], name="effort")
    ctrl = mppi.Controller(settings(**INTEGRATOR), compiled_integrator(), [goal_cost(), cost],
                           backend={"kind": "rayon", "threads": 2, "chunk": 16})
    report = ctrl.solve(np.zeros(4))
    nan = np.isnan(report.rollout_costs)
    assert 0 < report.non_finite == nan.sum() < len(nan)
    assert np.all(report.weights[nan] == 0.0) and np.isclose(report.weights.sum(), 1.0)
    assert np.all(np.isfinite(report.optimal))


def test_params_change_between_solves_through_the_part():
    goal = goal_cost(goal=(3.0, 0.0))
    ctrl = mppi.Controller(settings(**INTEGRATOR), compiled_integrator(), [goal], backend={"kind": "spin"})
    assert ctrl.command(np.zeros(4))[0] > 0.5
    goal.params = np.array([-3.0, 0.0, 10.0])
    np.testing.assert_array_equal(goal.params, np.array([-3.0, 0.0, 10.0], dtype=np.float32))
    ctrl.reset()
    assert ctrl.command(np.zeros(4))[0] < -0.5
    kept = goal.params
    kept[0] = 99.0  # a copy: the part keeps its values
    assert goal.params[0] == -3.0
    with pytest.raises(ValueError, match="2 values, expected 3"):
        goal.params = [1.0, 2.0]
    with pytest.raises(ValueError, match="1-D"):
        goal.params = np.zeros((3, 1))


def test_compiled_parts_replace_parts_of_any_controller():
    ctrl = mppi.Controller(settings(**INTEGRATOR), {"kind": "double_integrator"},
                           [{"kind": "terminal_goal", "goal": [1.0, 0.5], "weight": 10.0}],
                           backend={"kind": "rayon", "threads": 2})
    before = ctrl.solve(np.zeros(4)).rollout_costs
    ctrl.reset()
    ctrl.set_dynamics(compiled_integrator())
    ctrl.set_cost("terminal_goal", goal_cost())
    assert ctrl.backend == "rayon"
    np.testing.assert_allclose(ctrl.solve(np.zeros(4)).rollout_costs, before, rtol=1e-4, atol=1e-4)
    moved = goal_cost(goal=(-1.0, 0.0))
    ctrl.set_cost(0, moved)
    moved.params = [-2.0, 0.0, 10.0]  # the link follows the replacement
    ctrl.reset()
    assert ctrl.command(np.zeros(4))[0] < 0.0
    with pytest.raises(ValueError, match="needs a controller built with a Python part"):
        ctrl.set_cost(0, mppi.Cost(terminal=lambda x: x[:, 0]))


def wrong_step(x, u, x_next, n, dt, params):
    for k in range(n):
        x_next[k] = x[k]


def test_a_declared_signature_is_checked():
    doubles = cfunc(types.void(*[types.CPointer(types.float64)] * 3, types.int64, types.float64,
                               types.CPointer(types.float64)))(wrong_step)
    with pytest.raises(TypeError, match=r"must be `void step\(const float \*x, const float \*u, float \*x_next, "
                                        r"int64_t n, float dt, const float \*params\)`; the numba cfunc declares "
                                        r"`void \(double \*, double \*, double \*, int64_t, double, double \*\)`"):
        mppi.Dynamics(doubles, state_dim=1, control_dim=1)
    with pytest.raises(TypeError, match=r"Cost running: a compiled function must be `void running\(int64_t point"):
        mppi.Cost(integrator_step)
    with pytest.raises(TypeError, match=r"Cost terminal: .*`void terminal\("):
        mppi.Cost(terminal=effort)
    with pytest.raises(TypeError, match=r"ctypes prototype declares `void \(float \*, float \*, int32_t, float \*\)`"):
        proto = ctypes.CFUNCTYPE(None, *[ctypes.POINTER(ctypes.c_float)] * 2, ctypes.c_int32,
                                 ctypes.POINTER(ctypes.c_float))
        mppi.Cost(terminal=proto(address(goal_terminal)))
    with pytest.raises(TypeError, match="must both be compiled functions or both Python callables"):
        mppi.Cost(effort, terminal=lambda x: x[:, 0])
    with pytest.raises(ValueError, match="params are passed to compiled functions only"):
        mppi.Cost(lambda x, u, p: x[:, 0], params=[1.0])
    with pytest.raises(TypeError, match="expected a Python callable or a compiled function"):
        mppi.Dynamics(3, state_dim=1, control_dim=1)  # type: ignore[arg-type]


def test_ctypes_prototypes_and_bare_pointers():
    f = ctypes.POINTER(ctypes.c_float)
    step_proto = ctypes.CFUNCTYPE(None, f, f, f, ctypes.c_int64, ctypes.c_float, f)
    terminal_proto = ctypes.CFUNCTYPE(None, f, f, ctypes.c_longlong, f)
    forms: dict[str, tuple[Any, Any]] = {
        "numba.cfunc": (integrator_step, goal_terminal),
        "ctypes": (step_proto(address(integrator_step)), terminal_proto(address(goal_terminal))),
        "ctypes.c_void_p": (ctypes.c_void_p(address(integrator_step)), ctypes.c_void_p(address(goal_terminal))),
    }
    runs = {}
    for kind, (step, terminal) in forms.items():
        dynamics = mppi.Dynamics(step, state_dim=4, control_dim=2)
        cost = mppi.Cost(terminal=terminal, params=[1.0, 0.5, 10.0])
        assert dynamics.compiled == kind and cost.compiled == kind
        runs[kind] = closed_loop(mppi.Controller(settings(**INTEGRATOR), dynamics, [cost]), np.zeros(4), solves=2)
    assert runs["ctypes"] == runs["numba.cfunc"] == runs["ctypes.c_void_p"]
    with pytest.raises(ValueError, match="null"):
        mppi.Dynamics(ctypes.c_void_p(None), state_dim=1, control_dim=1)


def test_scipy_low_level_callables():
    scipy = pytest.importorskip("scipy", reason="scipy is not installed")
    step = scipy.LowLevelCallable(integrator_step.ctypes)
    terminal = scipy.LowLevelCallable(goal_terminal.ctypes)
    dynamics = mppi.Dynamics(step, state_dim=4, control_dim=2)
    cost = mppi.Cost(terminal=terminal, params=[1.0, 0.5, 10.0])
    assert dynamics.compiled == "LowLevelCallable" and cost.compiled == "LowLevelCallable"
    ours = closed_loop(mppi.Controller(settings(**INTEGRATOR), dynamics, [cost]), np.zeros(4), solves=2)
    numba_run = closed_loop(mppi.Controller(settings(**INTEGRATOR), compiled_integrator(), [goal_cost()]),
                            np.zeros(4), solves=2)
    assert ours == numba_run
    # A signature string with const and int64_t, as a C extension would write it.
    written = scipy.LowLevelCallable(terminal.function, signature="void (const float *, float *, int64_t, const float *)")
    assert mppi.Cost(terminal=written).compiled == "LowLevelCallable"
    with pytest.raises(TypeError, match=r"the LowLevelCallable declares `void \(double \*, int\)`"):
        mppi.Cost(terminal=scipy.LowLevelCallable(terminal.function, signature="void (double *, int)"))


@pytest.mark.parametrize("backend", [{"kind": "serial"}, {"kind": "rayon", "threads": 2}], ids=["serial", "rayon"])
def test_the_gil_is_released_while_compiled_parts_solve(backend):
    def integrator(iterations: int) -> mppi.Controller:
        config = settings(**{**INTEGRATOR, "samples": 4000}, horizon=60, iterations=iterations)
        return mppi.Controller(config, compiled_integrator(), [goal_cost()], backend=backend)

    assert_gil_released(integrator, np.zeros(4))
