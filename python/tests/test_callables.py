"""Python-written dynamics and costs: closed loops, agreement with the built-in parts, and
exceptions re-raised with their traceback while the nominal is kept."""

from __future__ import annotations

import threading
import traceback

import numpy as np
import pytest

import mppi
from conftest import double_integrator_step, settings

INTEGRATOR = {
    "noise_sigma": [1.0, 1.0],
    "control_min": [-2.0, -2.0],
    "control_max": [2.0, 2.0],
}


def python_integrator(**overrides) -> mppi.Dynamics:
    return mppi.Dynamics(double_integrator_step, state_dim=4, control_dim=2, **overrides)


def terminal_goal(goal, weight: float):
    """The built-in terminal_goal term, weight * |p_T - goal|^2, as a batched callable."""
    def terminal(x: np.ndarray) -> np.ndarray:
        return weight * ((x[:, 0] - goal[0]) ** 2 + (x[:, 1] - goal[1]) ** 2)
    return terminal


def test_callables_get_batched_float32_views():
    seen = []

    def step(x, u, dt):
        seen.append((x.shape, u.shape, x.dtype, u.dtype, type(dt), threading.get_ident()))
        return double_integrator_step(x, u, dt)

    ctrl = mppi.Controller(settings(**INTEGRATOR), mppi.Dynamics(step, state_dim=4, control_dim=2),
                           [mppi.Cost(terminal=terminal_goal([1.0, 0.0], 1.0), name="goal")])
    assert ctrl.backend == "python" and ctrl.cost_names == ["goal"]
    ctrl.command(np.zeros(4))
    assert seen[0][:5] == ((128, 4), (128, 2), np.float32, np.float32, float)
    # All K rollouts as one chunk, on the calling thread.
    assert {s[5] for s in seen} == {threading.get_ident()}
    # The replays of the best rollout and of the nominal step one rollout at a time.
    assert {s[0][0] for s in seen} == {128, 1}


def test_callables_get_read_only_views_of_one_workspace():
    kept: list[tuple[str, np.ndarray]] = []
    values: list[np.ndarray] = []

    def step(x, u, dt):
        kept.extend([("x", x), ("u", u)])
        values.append(x.copy())
        return double_integrator_step(x, u, dt)

    def running(x, u, point):
        kept.extend([("x", x), ("u", u)])
        return np.zeros(len(x), dtype=np.float32)

    ctrl = mppi.Controller(settings(**INTEGRATOR, samples=16, horizon=4),
                           mppi.Dynamics(step, state_dim=4, control_dim=2), [mppi.Cost(running)])
    ctrl.command(np.zeros(4))
    batched = [(name, a) for name, a in kept if a.shape[0] == 16]
    xs = [a for name, a in batched if name == "x"]
    us = [a for name, a in batched if name == "u"]
    assert len(xs) == 8 and len(us) == 8, "4 steps and 4 costed points"
    for a in xs + us:
        # Views, not copies: the (K, dim) arrays are transposes of the component-major batch.
        assert not a.flags.owndata and a.base is not None and a.flags.f_contiguous
        assert not a.flags.writeable
        with pytest.raises(ValueError):
            a[0, 0] = 1.0
        with pytest.raises(ValueError):
            a.flags.writeable = True
    # Every step and point sees the same memory: one workspace, the states updated in place,
    # the controls in two buffers that trade places after each step (a step's and the one
    # before's).
    assert all(np.shares_memory(xs[0], x) for x in xs)
    other = next(u for u in us if not np.shares_memory(us[0], u))
    assert all(np.shares_memory(us[0], u) or np.shares_memory(other, u) for u in us)
    assert not np.shares_memory(xs[0], us[0]) and not np.shares_memory(xs[0], other)
    # A kept view shows what the workspace holds now (the last step's states), not a snapshot.
    assert not np.array_equal(values[0], values[-1])
    np.testing.assert_array_equal(xs[0], xs[-1])
    # The replays of one rollout come from elsewhere: read-only copies.
    single = [a for _, a in kept if a.shape[0] == 1]
    assert single and not any(np.shares_memory(a, xs[0]) for a in single)
    assert all(not a.flags.writeable for a in single)
    # A kept view keeps its memory alive after the controller is gone.
    snapshot = xs[0].copy()
    del ctrl
    import gc
    gc.collect()
    np.testing.assert_array_equal(xs[0], snapshot)


def test_set_dynamics_swaps_python_and_built_in_models():
    goal = [1.0, 0.5]
    costs = [mppi.Cost(terminal=terminal_goal(goal, 5.0))]
    x = np.array([0.1, -0.2, 0.3, 0.5], dtype=np.float32)
    builtin = mppi.Controller(settings(**INTEGRATOR), {"kind": "double_integrator"}, costs)
    expected = [builtin.command(x) for _ in range(2)]

    def slow(x, u, dt):
        return double_integrator_step(x, 0.5 * u, dt)

    ctrl = mppi.Controller(settings(**INTEGRATOR), mppi.Dynamics(slow, state_dim=4, control_dim=2), costs)
    assert not np.allclose(ctrl.command(x), expected[0], rtol=1e-4, atol=1e-5)
    models: list[mppi.Dynamics | dict] = [python_integrator(), {"kind": "double_integrator"}]
    for model in models:
        ctrl.reset()
        ctrl.set_dynamics(model)
        assert ctrl.backend == "python"
        for want in expected:
            np.testing.assert_allclose(ctrl.command(x), want, rtol=1e-4, atol=1e-5)
    nominal = ctrl.nominal
    with pytest.raises(ValueError, match="invalid dynamics = \\(3, 2\\)"):
        ctrl.set_dynamics(mppi.Dynamics(slow, state_dim=3, control_dim=2))
    assert np.array_equal(ctrl.nominal, nominal)
    # The built-in model is still the one in use.
    ctrl.reset()
    np.testing.assert_allclose(ctrl.command(x), expected[0], rtol=1e-4, atol=1e-5)


def test_closed_loop_with_python_parts_reaches_the_goal():
    goal = np.array([1.5, -1.0], dtype=np.float32)

    def running(x, u, point):
        return np.sum((x[:, :2] - goal) ** 2, axis=1) + 0.1 * np.sum(x[:, 2:] ** 2, axis=1)

    ctrl = mppi.Controller(settings(**INTEGRATOR, temperature=0.5), python_integrator(),
                           [mppi.Cost(running, terminal_goal(goal, 10.0))])
    x = np.zeros(4, dtype=np.float32)
    for _ in range(60):
        x = double_integrator_step(x[None, :], ctrl.command(x)[None, :], ctrl.dt)[0]
    assert np.linalg.norm(x[:2] - goal) < 0.2, x


@pytest.mark.parametrize("python_dynamics", [True, False])
@pytest.mark.parametrize("python_cost", [True, False])
def test_callables_match_the_built_in_parts(python_dynamics, python_cost):
    goal = [1.0, 0.5]
    builtin = mppi.Controller(settings(**INTEGRATOR), {"kind": "double_integrator"},
                              [{"kind": "terminal_goal", "goal": goal, "weight": 5.0}])
    dynamics = python_integrator() if python_dynamics else {"kind": "double_integrator"}
    cost = (mppi.Cost(terminal=terminal_goal(goal, 5.0)) if python_cost
            else {"kind": "terminal_goal", "goal": goal, "weight": 5.0})
    python = mppi.Controller(settings(**INTEGRATOR), dynamics, [cost], backend={"kind": "serial"})
    x = np.zeros(4, dtype=np.float32)
    for _ in range(5):
        expected, got = builtin.solve(x), python.solve(x)
        np.testing.assert_allclose(got.command, expected.command, rtol=1e-4, atol=1e-5)
        np.testing.assert_allclose(got.rollout_costs, expected.rollout_costs, rtol=1e-4, atol=1e-5)
        x = double_integrator_step(x[None, :], expected.command[None, :], 0.1)[0]


class Boom(Exception):
    pass


def raising_cost(when) -> mppi.Cost:
    def running(x, u, point):
        if when(x):
            raise Boom("raised in running")
        return np.zeros(len(x), dtype=np.float32)
    return mppi.Cost(running, name="raising")


@pytest.mark.parametrize(
    "when",
    [lambda x: len(x) > 1, lambda x: len(x) == 1],
    ids=["in the rollouts", "in the replays"],
)
def test_an_exception_is_reraised_with_its_traceback_and_the_nominal_kept(when):
    armed = [False]
    ctrl = mppi.Controller(settings(**INTEGRATOR), python_integrator(),
                           [mppi.Cost(terminal=terminal_goal([1.0, 0.0], 5.0)),
                            raising_cost(lambda x: armed[0] and when(x))])
    for _ in range(3):
        ctrl.command(np.zeros(4))
    nominal = ctrl.nominal
    armed[0] = True
    with pytest.raises(Boom, match="raised in running") as info:
        ctrl.solve(np.zeros(4))
    assert "in running" in "".join(traceback.format_tb(info.value.__traceback__))
    assert np.array_equal(ctrl.nominal, nominal)
    # The error is not left behind: the next solve runs once the callable behaves.
    armed[0] = False
    assert np.all(np.isfinite(ctrl.command(np.zeros(4))))


def test_an_exception_in_dynamics_stops_the_solve():
    calls = [0]

    def step(x, u, dt):
        calls[0] += 1
        raise ZeroDivisionError("in step")

    ctrl = mppi.Controller(settings(**INTEGRATOR), mppi.Dynamics(step, state_dim=4, control_dim=2),
                           [mppi.Cost(terminal=terminal_goal([1.0, 0.0], 1.0))])
    nominal = ctrl.nominal
    with pytest.raises(ZeroDivisionError, match="in step"):
        ctrl.command(np.zeros(4))
    assert calls[0] == 1, "no call after the first exception"
    assert np.array_equal(ctrl.nominal, nominal)


def test_wrong_results_and_parameters_raise_value_error():
    bad_shape = mppi.Dynamics(lambda x, u, dt: x[:, :2], state_dim=4, control_dim=2, name="short")
    ctrl = mppi.Controller(settings(**INTEGRATOR), bad_shape, [])
    with pytest.raises(ValueError, match=r'dynamics "short" step returned shape \[128, 2\], expected \[128, 4\]'):
        ctrl.command(np.zeros(4))
    scalar = mppi.Cost(lambda x, u, t: 1.0, name="scalar")
    ctrl = mppi.Controller(settings(**INTEGRATOR), python_integrator(), [scalar])
    with pytest.raises(ValueError, match='cost "scalar" running returned shape'):
        ctrl.command(np.zeros(4))
    with pytest.raises(ValueError, match="state_dim"):
        mppi.Dynamics(double_integrator_step, state_dim=0, control_dim=2)
    with pytest.raises(ValueError, match="running"):
        mppi.Cost()
    with pytest.raises(ValueError, match="control_min vs the control channels of python dynamics"):
        mppi.Controller(settings(), mppi.Dynamics(double_integrator_step, state_dim=4, control_dim=3), [])
    with pytest.raises(ValueError, match="calling thread"):
        mppi.Controller(settings(**INTEGRATOR), python_integrator(), [], backend={"kind": "rayon"})


def test_set_cost_swaps_python_and_built_in_terms():
    goal = [1.0, 0.5]
    built_in = {"kind": "terminal_goal", "goal": goal, "weight": 5.0}
    reference = mppi.Controller(settings(**INTEGRATOR), python_integrator(), [built_in])
    ctrl = mppi.Controller(settings(**INTEGRATOR), python_integrator(), [built_in])
    ctrl.set_cost(0, mppi.Cost(terminal=terminal_goal(goal, 5.0), name="mine"))
    assert ctrl.cost_names == ["mine"]
    np.testing.assert_allclose(ctrl.command(np.zeros(4)), reference.command(np.zeros(4)), rtol=1e-4, atol=1e-5)
    ctrl.set_cost("mine", built_in)
    assert ctrl.cost_names == ["terminal_goal"]
    only_built_in = mppi.Controller(settings(**INTEGRATOR), {"kind": "double_integrator"}, [built_in])
    with pytest.raises(ValueError, match="needs a controller built with a Python part"):
        only_built_in.set_cost(0, mppi.Cost(terminal=terminal_goal(goal, 5.0)))
