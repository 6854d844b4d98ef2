"""A new user's problems from Python, written from docs/python.md: the Rust ones of
tests/tests/new_user.rs, short_start.rs, handles.rs and control_rate.rs, with built-in models
simulated by `mppi.step_model` (the controller's own equations)."""

import numpy as np
import pytest

import mppi


def library_default(low, high, **overrides):
    """The library default for the bounds `low`, `high`, with `overrides`."""
    return {"base": "library_default", "control_min": low, "control_max": high, **overrides}


def drive(ctrl, model, x, steps, dt):
    """`steps` commands of `ctrl` applied to the built-in `model` dict from `x`; the states."""
    states = [np.asarray(x, dtype=np.float32)]
    for _ in range(steps):
        states.append(mppi.step_model(model, states[-1], ctrl.command(states[-1]), dt))
    return np.array(states)


def test_a_double_integrator_passes_discs_to_its_goal():
    model = {"kind": "double_integrator"}
    discs = [[1.5, 1.4, 0.4], [3.0, 3.2, 0.5], [4.0, 2.0, 0.3]]
    ctrl = mppi.Controller(
        library_default([-1.0, -1.0], [1.0, 1.0], samples=256, horizon=30, seed=3),
        model,
        [
            {"kind": "terminal_goal", "goal": [5.0, 5.0], "weight": 5.0},
            {"kind": "fixed_obstacles", "discs": discs, "margin": 0.2, "weight": 500.0},
        ],
    )
    states = drive(ctrl, model, np.zeros(4), 150, 0.1)
    assert np.hypot(*(states[-1, :2] - 5.0)) < 0.3, states[-1]
    for cx, cy, r in discs:
        assert np.min(np.hypot(states[:, 0] - cx, states[:, 1] - cy)) > r, (cx, cy)


def accelerating_unicycle(x, u, dt):
    """State (x, y, heading, speed), control (acceleration, turn rate), K rows at once."""
    heading, speed = x[:, 2], x[:, 3]
    return np.stack(
        [
            x[:, 0] + speed * np.cos(heading) * dt,
            x[:, 1] + speed * np.sin(heading) * dt,
            heading + u[:, 1] * dt,
            speed + u[:, 0] * dt,
        ],
        axis=1,
    ).astype(np.float32)


def test_an_accelerating_unicycle_of_ones_own_and_a_cost_of_ones_own():
    def cruise(x, u, point):  # each rollout's cost (K,): keep the speed near 0.5
        return 10.0 * (x[:, 3] - 0.5) ** 2

    ctrl = mppi.Controller(
        library_default([-1.0, -1.5], [1.0, 1.5], samples=256, horizon=20),
        mppi.Dynamics(accelerating_unicycle, state_dim=4, control_dim=2),
        [
            {"kind": "state_tracking", "reference": [[0.0, 2.0, 0.0, 0.0]], "weights": [0.0, 1.0, 0.0, 0.0]},
            mppi.Cost(cruise, name="cruise"),
        ],
    )
    x = np.zeros(4, dtype=np.float32)
    for _ in range(80):
        x = accelerating_unicycle(x[None], ctrl.command(x)[None], 0.1)[0]
    assert abs(x[3] - 0.5) < 0.15 and abs(x[1] - 2.0) < 0.3, x


def test_the_goal_changes_mid_run_and_a_bad_weight_is_refused():
    model = {"kind": "double_integrator"}
    ctrl = mppi.Controller(
        library_default([-1.0, -1.0], [1.0, 1.0], samples=256, horizon=20),
        model,
        [{"kind": "terminal_goal", "goal": [2.0, 0.0], "weight": 5.0}],
    )
    x = drive(ctrl, model, np.zeros(4), 60, 0.1)[-1]
    assert np.hypot(x[0] - 2.0, x[1]) < 0.2, x
    ctrl.set_cost("terminal_goal", {"kind": "terminal_goal", "goal": [2.0, 2.0], "weight": 5.0})
    with pytest.raises(ValueError, match="terminal_goal.weight"):
        ctrl.set_cost(0, {"kind": "terminal_goal", "goal": [0.0, 0.0], "weight": -1.0})
    x = drive(ctrl, model, x, 60, 0.1)[-1]
    assert np.hypot(x[0] - 2.0, x[1] - 2.0) < 0.2, x


def test_a_cart_pole_stays_upright_by_tracking_costs():
    model = {"kind": "cart_pole"}
    ctrl = mppi.Controller(
        library_default([-10.0], [10.0], samples=512, horizon=25, dt=0.05, temperature=10.0, noise_sigma=[2.0], seed=1),
        model,
        [{"kind": "state_tracking", "reference": [[0.0, 0.0, 0.0, 0.0]], "weights": [1.0, 0.1, 20.0, 0.5], "angles": [2]}],
    )
    states = drive(ctrl, model, [0.0, 0.0, 0.3, 0.0], 160, 0.05)
    assert np.max(np.abs(states[:, 2])) < 0.31, np.max(np.abs(states[:, 2]))
    assert abs(states[-1, 2]) < 0.05, states[-1]


def test_step_model_steps_one_state_or_rows_and_refuses_bad_shapes():
    model = {"kind": "double_integrator"}
    # From (0, 0) at (1, 0) m/s under (0, 2) m/s^2 for 0.5 s: v = (1, 1), then p += v dt.
    one = mppi.step_model(model, [0.0, 0.0, 1.0, 0.0], [0.0, 2.0], 0.5)
    rows = mppi.step_model(model, [[0.0, 0.0, 1.0, 0.0], [1.0, 1.0, 0.0, 0.0]], [[0.0, 2.0], [1.0, 0.0]], 0.5)
    assert one.dtype == np.float32 and one.shape == (4,) and rows.shape == (2, 4)
    np.testing.assert_array_equal(rows[0], one)
    np.testing.assert_array_equal(rows[1], mppi.step_model(model, [1.0, 1.0, 0.0, 0.0], [1.0, 0.0], 0.5))
    np.testing.assert_array_equal(one, [0.5, 0.5, 1.0, 1.0])
    with pytest.raises(ValueError, match="state"):
        mppi.step_model(model, [0.0, 0.0, 0.0], [0.0, 0.0], 0.1)
    with pytest.raises(ValueError, match="control"):
        mppi.step_model(model, [0.0] * 4, [0.0], 0.1)
    with pytest.raises(ValueError, match="dt"):
        mppi.step_model(model, [0.0] * 4, [0.0, 0.0], -0.1)
    with pytest.raises(ValueError, match="mass"):
        mppi.step_model({"kind": "pendulum", "mass": -1.0}, [0.0, 0.0], [0.0], 0.1)


def write_room(folder):
    """A 6 m x 4 m room of 0.1 m cells split by a wall at x = 3 m with a door at y = 3 to
    3.8 m, as a ROS map_server map; the YAML file's path."""
    pixels = np.full((40, 60), 254, dtype=np.uint8)
    y = (39 - np.arange(40)) * 0.1 + 0.05  # image rows run from the top
    pixels[(y < 3.0) | (y >= 3.8), 30:32] = 0
    (folder / "room.pgm").write_bytes(b"P5\n60 40\n255\n" + pixels.tobytes())
    (folder / "room.yaml").write_text(
        "image: room.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return str(folder / "room.yaml")


def test_through_the_door_of_a_hand_made_map(tmp_path):
    room = write_room(tmp_path)
    inflation = {"inscribed_radius": 0.2, "radius": 0.6, "decay": 8.0}
    model = {"kind": "unicycle"}
    ctrl = mppi.Controller(
        library_default([0.0, -1.5], [1.0, 1.5], samples=512, horizon=30),
        model,
        [
            {"kind": "costmap", "map": room, "weight": 30.0, "inflation": inflation},
            {"kind": "costmap", "map": room, "weight": 10000.0, "inflation": {**inflation, "radius": 0.2}},
            {"kind": "navigation", "map": room, "goal": [5.0, 1.0], "clearance": 0.2, "weight": 400.0},
            {"kind": "terminal_goal", "goal": [5.0, 1.0], "weight": 1.0},
        ],
    )
    states = drive(ctrl, model, [1.0, 1.0, 0.0], 300, 0.1)
    assert np.min(np.hypot(states[:, 0] - 5.0, states[:, 1] - 1.0)) < 0.2, states[-1]
    in_the_wall = (states[:, 0] > 3.0) & (states[:, 0] < 3.2)
    assert np.any(in_the_wall) and np.all((states[in_the_wall, 1] > 3.0) & (states[in_the_wall, 1] < 3.8))


def test_a_control_rate_term_needs_no_wrapper_and_takes_the_command_applied_last():
    model = {"kind": "double_integrator"}

    def rough(rate):
        # No base: white noise and no smoothing, so the rate term is the only smoother.
        config = {"samples": 256, "horizon": 20, "dt": 0.1, "temperature": 10.0, "noise_sigma": [0.5, 0.5],
                  "control_min": [-1.0, -1.0], "control_max": [1.0, 1.0], "seed": 2}
        ctrl = mppi.Controller(
            config,
            model,
            [
                {"kind": "state_tracking", "reference": [[3.0, 1.0, 0.0, 0.0]], "weights": [1.0, 1.0, 0.1, 0.1]},
                {"kind": "control_rate", "weights": [rate, rate]},
            ],
        )
        x, last, change = np.zeros(4, dtype=np.float32), np.zeros(2, dtype=np.float32), 0.0
        for _ in range(60):
            u = ctrl.command(x)
            change += float(np.sum((u - last) ** 2))
            x, last = mppi.step_model(model, x, u, 0.1), u
        ctrl.set_applied_command([0.5, -0.5])
        with pytest.raises(ValueError, match="command"):
            ctrl.set_applied_command([0.0])
        return change

    smooth, plain = rough(1.0), rough(0.0)
    assert smooth < 0.6 * plain, (smooth, plain)
