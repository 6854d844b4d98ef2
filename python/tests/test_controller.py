"""Built-in parts from dicts and TOML files: shapes, closed loops, resets, part changes, errors."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import mppi
from conftest import assert_gil_released, settings, unicycle_step

REPO = pathlib.Path(__file__).resolve().parents[2]


def unicycle_controller(goal, **overrides) -> mppi.Controller:
    return mppi.Controller(
        settings(**overrides),
        {"kind": "unicycle"},
        [
            {"kind": "goal_distance", "goal": goal, "weight": 10.0},
            {"kind": "terminal_goal", "goal": goal, "weight": 5.0},
        ],
    )


def test_shapes_and_dtypes(goal):
    ctrl = unicycle_controller(goal)
    assert (ctrl.state_dim, ctrl.control_dim, ctrl.horizon, ctrl.samples) == (3, 2, 15, 128)
    u = ctrl.command(np.zeros(3))
    assert u.shape == (2,) and u.dtype == np.float32
    report = ctrl.solve([0.0, 0.0, 0.0], time=0.1)
    assert report.command.shape == (2,) and report.command.dtype == np.float32
    assert report.optimal.shape == (15, 2) and report.optimal.dtype == np.float32
    assert np.array_equal(report.optimal[0], report.command)
    assert report.trajectory.shape == (15, 3)
    assert report.rollout_costs.shape == (128,) and report.rollout_costs.dtype == np.float32
    assert report.weights.shape == (128,)
    assert abs(float(report.weights.sum()) - 1.0) < 1e-4
    assert report.best_terms.shape == (2,)
    assert report.cost_names == ["goal_distance", "terminal_goal"] == ctrl.cost_names
    assert 1.0 <= report.effective_sample_size <= 128.0
    assert isinstance(report.degenerate, bool) and isinstance(report.iterations, int)
    assert report.min_cost == pytest.approx(float(report.rollout_costs.min()))
    assert ctrl.nominal.shape == (15, 2) and ctrl.nominal.dtype == np.float32
    assert ctrl.prediction_times(1.0).shape == (15,)
    assert ctrl.backend == "rayon"


def test_closed_loop_reaches_the_goal(goal):
    ctrl = unicycle_controller(goal)
    x = np.zeros(3, dtype=np.float32)
    for _ in range(80):
        x = unicycle_step(x[None, :], ctrl.command(x)[None, :], ctrl.dt)[0]
        if np.linalg.norm(x[:2] - goal) < 0.2:
            break
    assert np.linalg.norm(x[:2] - goal) < 0.2, x


def test_reset_repeats_and_reseed_changes_the_commands(goal):
    ctrl = unicycle_controller(goal)
    first = [ctrl.command(np.zeros(3)) for _ in range(3)]
    ctrl.reset()
    assert all(np.array_equal(a, ctrl.command(np.zeros(3))) for a in first)
    assert ctrl.seed == 3
    ctrl.reseed(4)
    assert ctrl.seed == 4
    assert not np.array_equal(first[0], ctrl.command(np.zeros(3)))


def test_serial_and_rayon_backends_agree_to_the_bit(goal):
    rayon = unicycle_controller(goal)
    serial = mppi.Controller(
        settings(), {"kind": "unicycle"},
        [{"kind": "goal_distance", "goal": goal, "weight": 10.0},
         {"kind": "terminal_goal", "goal": goal, "weight": 5.0}],
        backend={"kind": "serial", "chunk": 16},
    )
    assert serial.backend == "serial"
    for _ in range(3):
        assert np.array_equal(rayon.command(np.zeros(3)), serial.command(np.zeros(3)))


def test_set_cost_matches_a_controller_built_with_the_new_term(goal):
    moved = [-1.0, 1.0]
    changed = unicycle_controller(goal)
    changed.set_cost("terminal_goal", {"kind": "terminal_goal", "goal": moved, "weight": 5.0})
    changed.set_cost(0, {"kind": "goal_distance", "goal": moved, "weight": 10.0})
    fresh = unicycle_controller(moved)
    for _ in range(3):
        assert np.array_equal(changed.command(np.zeros(3)), fresh.command(np.zeros(3)))


def test_bad_set_cost_names_the_field_and_keeps_the_term(goal):
    ctrl = unicycle_controller(goal)
    with pytest.raises(ValueError, match="terminal_goal.weight"):
        ctrl.set_cost(1, {"kind": "terminal_goal", "goal": goal, "weight": -1.0})
    with pytest.raises(ValueError, match="unknown field `wieght`"):
        ctrl.set_cost(1, {"kind": "terminal_goal", "goal": goal, "wieght": 1.0})
    with pytest.raises(ValueError, match="no cost term named"):
        ctrl.set_cost("nope", {"kind": "terminal_goal", "goal": goal, "weight": 1.0})
    with pytest.raises(IndexError):
        ctrl.set_cost(2, {"kind": "terminal_goal", "goal": goal, "weight": 1.0})
    assert np.array_equal(ctrl.command(np.zeros(3)), unicycle_controller(goal).command(np.zeros(3)))


FOUR_STATES = {"noise_sigma": [1.0, 0.5], "control_min": [-2.0, -0.5], "control_max": [2.0, 0.5]}
TO_GOAL = [{"kind": "terminal_goal", "goal": [1.0, 0.5], "weight": 5.0}]
BICYCLE = {"kind": "kinematic_bicycle", "wheelbase": 2.5}


def test_set_dynamics_matches_a_controller_built_with_the_new_model():
    x = np.array([0.1, -0.2, 0.3, 0.5], dtype=np.float32)
    changed = mppi.Controller(settings(**FOUR_STATES), BICYCLE, TO_GOAL)
    bicycle = changed.command(x)
    changed.reset()
    changed.set_dynamics({"kind": "double_integrator"})
    fresh = mppi.Controller(settings(**FOUR_STATES), {"kind": "double_integrator"}, TO_GOAL)
    commands = [changed.command(x) for _ in range(3)]
    assert not np.array_equal(commands[0], bicycle)
    for got in commands:
        assert np.array_equal(got, fresh.command(x))


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ({"kind": "unicycle"}, "invalid dynamics = \\(3, 2\\): a changed model must keep"),
        ({"kind": "kinematic_bicycle", "wheelbase": 0.0}, "wheelbase"),
        ({"kind": "unicyle"}, "unknown variant `unicyle`"),
        (mppi.Dynamics(lambda x, u, dt: x, state_dim=4, control_dim=2),
         "a Python dynamics needs a controller built with a Python part"),
    ],
)
def test_bad_set_dynamics_names_the_field_and_keeps_model_and_nominal(spec, message):
    x = np.array([0.1, -0.2, 0.3, 0.5], dtype=np.float32)
    ctrl = mppi.Controller(settings(**FOUR_STATES), BICYCLE, TO_GOAL)
    nominal = np.full((ctrl.horizon, 2), 0.25, dtype=np.float32)
    ctrl.set_nominal(nominal)
    with pytest.raises(ValueError, match=message):
        ctrl.set_dynamics(spec)
    assert np.array_equal(ctrl.nominal, nominal)
    fresh = mppi.Controller(settings(**FOUR_STATES), BICYCLE, TO_GOAL)
    fresh.set_nominal(nominal)
    assert np.array_equal(ctrl.command(x), fresh.command(x))


@pytest.mark.parametrize(
    ("mppi_overrides", "dynamics", "costs", "message"),
    [
        ({"temperature": -1.0}, {"kind": "unicycle"}, [], "temperature"),
        ({"noise_sigma": [0.4]}, {"kind": "unicycle"}, [], "noise_sigma"),
        ({"sampels": 10}, {"kind": "unicycle"}, [], "unknown field `sampels`"),
        ({}, {"kind": "unicyle"}, [], "unknown variant `unicyle`"),
        ({}, {"kind": "unicycle"}, [{"kind": "terminal_goal", "goal": [1.0, 0.0], "weight": -2.0}],
         "terminal_goal.weight"),
        ({}, {"kind": "unicycle"}, [{"kind": "pgif", "sigma_perp": 0.0}], "pgif.sigma_perp"),
    ],
)
def test_bad_parameters_raise_value_error_naming_the_field(mppi_overrides, dynamics, costs, message):
    with pytest.raises(ValueError, match=message):
        mppi.Controller(settings(**mppi_overrides), dynamics, costs)


def test_bad_solve_inputs(goal):
    ctrl = unicycle_controller(goal)
    with pytest.raises(ValueError, match="state: shape"):
        ctrl.command(np.zeros(4))
    with pytest.raises(mppi.SolveError, match="not finite"):
        ctrl.command([0.0, float("nan"), 0.0])
    assert isinstance(mppi.SolveError("x"), RuntimeError)
    with pytest.raises(ValueError, match="agents: shape"):
        ctrl.solve(np.zeros(3), agents=np.zeros((2, 3)))
    with pytest.raises(ValueError, match="predictions: shape"):
        ctrl.solve(np.zeros(3), agents=np.zeros((2, 4)), predictions=np.zeros((2, 3, 4)))
    with pytest.raises(ValueError, match="backend"):
        mppi.Controller(settings(), {"kind": "unicycle"}, backend={"kind": "gpu"})


def test_pedestrians_push_the_pgif_plan_aside():
    goal = [3.0, 0.0]
    costs = [{"kind": "terminal_goal", "goal": goal, "weight": 5.0}, {"kind": "pgif", "weight": 1000.0}]
    ctrl = mppi.Controller(settings(samples=512, horizon=20), {"kind": "unicycle"}, costs)
    alone = ctrl.solve(np.zeros(3)).trajectory
    ctrl.reset()
    walker = np.array([[1.5, 0.0, 0.0, 0.0]])
    times = ctrl.prediction_times(0.0)
    predictions = np.repeat(walker[:, None, :], len(times), axis=1)
    report = ctrl.solve(np.zeros(3), agents=walker, predictions=predictions)
    assert report.best_terms[1] >= 0.0 and report.cost_names[1] == "pgif"
    # The pedestrian stands on the straight line: the plan's closest approach grows.
    gap = lambda trajectory: np.min(np.linalg.norm(trajectory[:, :2] - walker[0, :2], axis=1))  # noqa: E731
    assert gap(report.trajectory) > gap(alone)


def test_from_toml_loads_a_config_run_file():
    path = REPO / "examples" / "config-run" / "configs" / "unicycle_obstacles.toml"
    ctrl = mppi.Controller.from_toml(path, backend={"kind": "serial"})
    assert ctrl.backend == "serial" and ctrl.cost_names[0] == "goal_distance"
    report = ctrl.solve(np.zeros(3), agents=[[3.0, 0.1, 0.0, 0.0]])
    assert np.isfinite(report.nominal_cost)
    with pytest.raises(ValueError, match="missing.toml"):
        mppi.Controller.from_toml(REPO / "missing.toml")


def test_the_gil_is_released_while_rust_solves(goal):
    def unicycle(iterations: int) -> mppi.Controller:
        return mppi.Controller(
            settings(samples=4000, horizon=60, iterations=iterations), {"kind": "unicycle"},
            [{"kind": "terminal_goal", "goal": goal, "weight": 5.0}], backend={"kind": "serial"},
        )

    assert_gil_released(unicycle, np.zeros(3))


def test_a_base_gives_the_omitted_settings():
    bounds = {"control_min": [0.0, -1.0], "control_max": [1.0, 1.0]}
    based = mppi.Controller({"base": "library_default", **bounds}, {"kind": "unicycle"})
    spelt = mppi.Controller(
        {"samples": 512, "horizon": 40, "dt": 0.1, "temperature": 1.0, "noise_sigma": [0.25, 0.5],
         "noise_time_correlation": 0.5, "control_cost_weight": 0.1,
         "smoothing": {"window": 9, "order": 3}, **bounds},
        {"kind": "unicycle"},
    )
    x = np.zeros(3, dtype=np.float32)
    np.testing.assert_array_equal(based.command(x), spelt.command(x))
    with pytest.raises(ValueError, match="control_min"):
        mppi.Controller({"base": "library_default", "control_max": [1.0, 1.0]}, {"kind": "unicycle"})
    assert mppi.Controller({"base": "paper", "seed": 7}, {"kind": "unicycle"}).seed == 7
