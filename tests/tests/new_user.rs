//! Problems of a new user's own, written from the docs: a unicycle with acceleration, batched
//! and in the lane form; a cost kind of one's own read from TOML; a hand-made ROS map with a
//! wall and a door. The others live beside them: `short_start.rs` (a double integrator past
//! discs), `handles.rs` (a goal and a weight changed mid-run), `control_rate.rs` (a cart-pole
//! held upright by tracking costs) and `python/tests/test_new_user.py` (the same from Python).

use std::path::Path;

use mppi::math::Real;
use mppi::problem::{LaneDynamics, RealDynamics};
use mppi::{Batch, BatchMut, ConfigError, Controller, Cost, CostSpec, Dynamics, MppiConfig, Problem, SerialBackend};
use mppi::{ProblemSpec, step_single};
use mppi_costs::{Costmap, Inflation, NavigationFunction, StateTracking, TerminalGoal, load_map};
use serde::{Deserialize, Serialize};

/// State (x, y, heading, speed), control (acceleration, turn rate): written as the `Dynamics`
/// docs describe, one loop over the rollouts of each component.
struct AcceleratingUnicycle;

impl Dynamics for AcceleratingUnicycle {
    fn name(&self) -> &str {
        "accelerating unicycle"
    }

    fn state_dim(&self) -> usize {
        4
    }

    fn control_dim(&self) -> usize {
        2
    }

    fn step(&self, state: &mut BatchMut<'_>, control: &Batch<'_>, dt: f32) {
        let [a, w] = control.columns();
        let [x, y, heading, speed] = state.columns_mut();
        for k in 0..a.len() {
            let (s, c) = heading[k].sin_cos();
            x[k] += speed[k] * c * dt;
            y[k] += speed[k] * s * dt;
            heading[k] += w[k] * dt;
            speed[k] += a[k] * dt;
        }
    }
}

/// The same model in the lane form: written once over `Real`, run eight rollouts at a time.
struct AcceleratingUnicycleLanes;

impl RealDynamics for AcceleratingUnicycleLanes {
    fn name(&self) -> &str {
        "accelerating unicycle, lanes"
    }

    fn state_dim(&self) -> usize {
        4
    }

    fn control_dim(&self) -> usize {
        2
    }

    #[inline(always)]
    fn step<R: Real>(&self, x: &mut [R], u: &[R], dt: R) {
        let (s, c) = x[2].sin_cos();
        x[0] += x[3] * c * dt;
        x[1] += x[3] * s * dt;
        x[2] += u[1] * dt;
        x[3] += u[0] * dt;
    }
}

/// Drives `model` from rest at the origin to (3, 2) and back to rest; the final distance.
fn drive_to_a_point(model: impl Dynamics + 'static) -> f32 {
    let target = StateTracking::to_state(vec![3.0, 2.0, 0.0, 0.0], vec![1.0, 1.0, 0.0, 0.1]);
    let mut config = MppiConfig::for_bounds(&[-1.0, -1.5], &[1.0, 1.5]);
    (config.samples, config.horizon, config.dt) = (256, 30, 0.1);
    let mut ctrl = Controller::new(config, Problem::new(model).with_cost(target), SerialBackend::default()).unwrap();
    let mut x = [0.0f32; 4];
    for _ in 0..120 {
        let u = ctrl.command(&x).unwrap().to_vec();
        step_single(ctrl.problem().dynamics(), &mut x, &u, 0.1);
    }
    (x[0] - 3.0).hypot(x[1] - 2.0)
}

#[test]
fn an_accelerating_unicycle_batched_and_in_lanes_agrees_and_drives_to_a_point() {
    let lanes = LaneDynamics::new(AcceleratingUnicycleLanes).unwrap();
    // 19 rollouts: two whole groups of lanes and a padded rest.
    let n = 19;
    let state: Vec<f32> = (0..4 * n).map(|i| (i as f32 * 0.37).sin()).collect();
    let control: Vec<f32> = (0..2 * n).map(|i| (i as f32 * 0.91).cos()).collect();
    let (mut batched, mut laned) = (state.clone(), state);
    AcceleratingUnicycle.step(&mut BatchMut::new(&mut batched, n), &Batch::new(&control, n), 0.1);
    lanes.step(&mut BatchMut::new(&mut laned, n), &Batch::new(&control, n), 0.1);
    for (i, (a, b)) in batched.iter().zip(&laned).enumerate() {
        assert!(
            (a - b).abs() <= 1e-6,
            "component {} of rollout {}: {a} vs {b}",
            i / n,
            i % n
        );
    }
    let (miss, lane_miss) = (drive_to_a_point(AcceleratingUnicycle), drive_to_a_point(lanes));
    eprintln!("final distances to (3, 2): batched {miss} m, lanes {lane_miss} m");
    assert!(miss < 0.2 && lane_miss < 0.2, "misses {miss} and {lane_miss} m");
}

/// A cost kind of one's own: `weight (speed - target)^2`, read from TOML as `kind = "cruise"`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Cruise {
    target: f32,
    weight: f32,
}

impl Cost for Cruise {
    fn name(&self) -> &str {
        "cruise"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        mppi::error::ensure_finite("cruise.target", self.target)?;
        mppi::error::ensure(self.weight >= 0.0, "cruise.weight", self.weight, "must be >= 0")
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        mppi::error::ensure(
            state_dim >= 4,
            "cruise.state_dim",
            state_dim,
            "needs the speed as component 3",
        )
    }

    fn running(&self, _point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        for (a, v) in acc.iter_mut().zip(state.column(3)) {
            *a += self.weight * (v - self.target).powi(2);
        }
    }
}

#[typetag::serde(name = "cruise")]
impl CostSpec for Cruise {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        self.validate()?;
        Ok(Box::new(self.clone()))
    }
}

#[test]
fn a_cost_kind_of_ones_own_reads_from_toml_beside_built_in_ones() {
    let spec: ProblemSpec = toml::from_str(
        r#"
        dynamics = { kind = "double_integrator" }
        [[costs]]
        kind = "cruise"
        target = 0.5
        weight = 10.0
        [[costs]]
        kind = "state_tracking"
        reference = [[0.0, 0.0, 0.0, 0.0]]
        weights = [1.0, 0.0, 0.0, 0.0]
        "#,
    )
    .unwrap();
    let problem = spec.build().unwrap();
    assert_eq!(problem.cost_names().collect::<Vec<_>>(), ["cruise", "state_tracking"]);
    let mut config = MppiConfig::for_bounds(&[-1.0, -1.0], &[1.0, 1.0]);
    (config.samples, config.horizon) = (256, 20);
    let mut ctrl = Controller::new(config, problem, SerialBackend::default()).unwrap();
    let mut x = [0.0f32; 4];
    for _ in 0..60 {
        let u = ctrl.command(&x).unwrap().to_vec();
        step_single(ctrl.problem().dynamics(), &mut x, &u, 0.1);
    }
    // The double integrator's state is (x, y, vx, vy): x held at 0, vy cruising at 0.5.
    assert!(
        (x[3] - 0.5).abs() < 0.1 && x[0].abs() < 0.1,
        "x = {}, vy = {}",
        x[0],
        x[3]
    );
    let bad = toml::from_str::<ProblemSpec>(
        "dynamics = { kind = \"double_integrator\" }\n[[costs]]\nkind = \"cruise\"\ntarget = 0.5\nweight = -1.0",
    )
    .unwrap()
    .build()
    .err()
    .unwrap();
    assert_eq!(bad.field(), Some("cruise.weight"), "{bad}");
}

/// A 6 m x 4 m room of 0.1 m cells split by a wall at x = 3 m, its door 0.8 m wide at
/// y = 3 to 3.8 m, written as a ROS `map_server` map (PGM image and YAML) into `dir`.
fn write_room(dir: &Path) -> std::path::PathBuf {
    let (width, height) = (60, 40);
    let mut pixels = vec![254u8; width * height];
    for row in 0..height {
        // Image rows run from the top; the map's y from the bottom.
        let y = (height - 1 - row) as f32 * 0.1 + 0.05;
        if !(3.0..3.8).contains(&y) {
            pixels[row * width + 30] = 0;
            pixels[row * width + 31] = 0;
        }
    }
    let mut pgm = format!("P5\n{width} {height}\n255\n").into_bytes();
    pgm.extend(pixels);
    std::fs::write(dir.join("room.pgm"), pgm).unwrap();
    let yaml = "image: room.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n\
                occupied_thresh: 0.65\nfree_thresh: 0.196\n";
    std::fs::write(dir.join("room.yaml"), yaml).unwrap();
    dir.join("room.yaml")
}

/// The unicycle from (1, 1) towards (5, 1), behind the wall, with the costmaps and the goal of
/// docs/costmap.md, with or without its navigation function: the closest it came to the goal
/// in 30 s, and the closest to an occupied cell's centre.
fn cross_the_room(map_file: &Path, with_navigation: bool) -> (f32, f32) {
    let map = load_map(map_file, 1.0).unwrap();
    let inflation = Inflation {
        inscribed_radius: 0.2,
        radius: 0.6,
        decay: 8.0,
    };
    let lethal = Inflation {
        radius: 0.2,
        ..inflation
    };
    let goal = [5.0, 1.0];
    let mut problem = Problem::new(mppi_dynamics::Unicycle);
    problem.add_cost(Costmap::new(map.clone(), Some(inflation), 30.0).unwrap());
    problem.add_cost(Costmap::new(map.clone(), Some(lethal), 10_000.0).unwrap());
    if with_navigation {
        problem.add_cost(NavigationFunction::new(map.clone(), goal, 0.2, 400.0).unwrap());
    }
    problem.add_cost(TerminalGoal { goal, weight: 1.0 });
    let mut config = MppiConfig::for_bounds(&[0.0, -1.5], &[1.0, 1.5]);
    (config.samples, config.horizon, config.dt) = (512, 30, 0.1);
    let mut ctrl = Controller::new(config, problem, SerialBackend::default()).unwrap();
    let mut x = [1.0f32, 1.0, 0.0];
    let (mut nearest_goal, mut nearest_wall) = (f32::INFINITY, f32::INFINITY);
    for _ in 0..300 {
        let u = ctrl.command(&x).unwrap().to_vec();
        step_single(ctrl.problem().dynamics(), &mut x, &u, 0.1);
        nearest_goal = nearest_goal.min((x[0] - goal[0]).hypot(x[1] - goal[1]));
        nearest_wall = nearest_wall.min(distance_to_occupied(&map, x[0], x[1]));
        if nearest_goal < 0.2 {
            break;
        }
    }
    (nearest_goal, nearest_wall)
}

/// Distance from (x, y) to the nearest occupied cell's centre.
fn distance_to_occupied(map: &mppi_costs::OccupancyGrid, x: f32, y: f32) -> f32 {
    let (w, r) = (map.width(), map.resolution());
    map.cells()
        .iter()
        .enumerate()
        .filter(|(_, v)| **v >= 1.0)
        .map(|(i, _)| ((i % w) as f32 * r + r / 2.0 - x).hypot((i / w) as f32 * r + r / 2.0 - y))
        .fold(f32::INFINITY, f32::min)
}

#[test]
fn through_the_door_of_a_hand_made_map_with_the_navigation_function_and_not_without() {
    let dir = std::env::temp_dir().join(format!("mppi-new-user-room-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let map_file = write_room(&dir);
    let (reached, clearance) = cross_the_room(&map_file, true);
    assert!(
        reached < 0.2,
        "with the navigation function: {reached} m from the goal at best"
    );
    assert!(clearance > 0.2, "{clearance} m from an occupied cell");
    let (stalled, _) = cross_the_room(&map_file, false);
    eprintln!(
        "nearest to the goal: {reached} m with the navigation function ({clearance} m from the wall), {stalled} m without"
    );
    assert!(
        stalled > 1.0,
        "without it, the wall stops the robot: {stalled} m from the goal at best"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
