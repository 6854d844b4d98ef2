//! The task and its closed loop: drive from the start to the goal through the office without
//! entering an occupied cell.

use std::path::PathBuf;

use mppi::step_single;
use mppi::{Backend, ConfigError, Controller, Handle, MppiConfig, Problem, SolveContext, SolveError, SolveLog};
use mppi_costs::{Costmap, Inflation, NavigationFunction, OccupancyGrid, TerminalGoal, load_map};
use mppi_dynamics::Unicycle;

use crate::office;

/// Weights of the cost terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    /// The inflated map (per point, values in [0, 1]).
    pub obstacles: f32,
    /// The map inflated by the inscribed radius only (1 where the robot's disc would touch
    /// an occupied cell, 0 elsewhere): a barrier no route gain outweighs, so that rollouts do
    /// not cut through a thin wall towards a lower cost-to-go.
    pub lethal: f32,
    /// The navigation function, the cost-to-go to the goal (per point, values in [0, 1]); 0
    /// leaves the costmaps and the terminal pull alone, which stall at a wall.
    pub route: f32,
    /// Squared distance of the rollout's end to the goal.
    pub terminal: f32,
}

/// A door that closes during the drive: the map changes through the parts' handles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoorClosing {
    /// The door, `[x0, y0, x1, y1]` in metres from the map's corner (as [`office::close`]).
    pub door: [f32; 4],
    /// It closes once the robot's x (world, m) is past this.
    pub when_x: f32,
}

/// The task: map, start, goal, costs and solver.
#[derive(Debug, Clone, PartialEq)]
pub struct NavConfig {
    /// The `map_server` YAML file.
    pub map: PathBuf,
    /// Start pose (x, y, heading).
    pub start: [f32; 3],
    /// Goal position.
    pub goal: [f32; 2],
    /// Reached within this distance (m) of the goal.
    pub goal_tolerance: f32,
    /// Inflation of the map's occupied cells; its inscribed radius is the robot's radius and
    /// the clearance the route keeps.
    pub inflation: Inflation,
    /// Cost weights.
    pub weights: Weights,
    /// The solver.
    pub mppi: MppiConfig,
    /// Give up after this long (s).
    pub time_limit: f32,
    /// A door that closes on the way, if any.
    pub door_closing: Option<DoorClosing>,
}

/// Handles to the two costmaps and the navigation function of [`NavConfig::problem`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapParts {
    /// The inflated map.
    pub obstacles: Handle<Costmap>,
    /// The lethal band.
    pub lethal: Handle<Costmap>,
    /// The navigation function (the cost-to-go to the goal).
    pub route: Handle<NavigationFunction>,
}

impl Default for NavConfig {
    fn default() -> Self {
        let (start, goal) = office::start_and_goal();
        let mut mppi = MppiConfig::for_bounds(&[0.0, -1.5], &[1.0, 1.5]);
        mppi.samples = 512;
        mppi.horizon = 30;
        mppi.dt = 0.1;
        mppi.seed = 1;
        Self {
            map: office::map_path(),
            start,
            goal,
            goal_tolerance: 0.2,
            inflation: Inflation {
                inscribed_radius: 0.2,
                radius: 0.6,
                decay: 8.0,
            },
            weights: Weights {
                obstacles: 30.0,
                lethal: 10_000.0,
                route: 400.0,
                terminal: 1.0,
            },
            mppi,
            time_limit: 40.0,
            door_closing: None,
        }
    }
}

impl NavConfig {
    /// The map (unknown cells as occupied).
    pub fn load_map(&self) -> Result<OccupancyGrid, ConfigError> {
        load_map(&self.map, 1.0)
    }

    /// Which cells of the map are unknown (for the figure): in trinary mode only they take the
    /// unknown value, so loading with 0.5, which no known cell has, finds them.
    pub fn unknown_cells(&self) -> Result<Vec<bool>, ConfigError> {
        Ok(load_map(&self.map, 0.5)?.cells().iter().map(|&v| v == 0.5).collect())
    }

    /// The problem on `map`: the inflated map, its lethal band, the navigation function to
    /// the goal and a terminal pull, with handles to the first three.
    pub fn problem(&self, map: &OccupancyGrid) -> Result<(Problem, MapParts), ConfigError> {
        let w = &self.weights;
        let band = Inflation {
            radius: self.inflation.inscribed_radius,
            ..self.inflation
        };
        let mut problem = Problem::new(Unicycle);
        let parts = MapParts {
            obstacles: problem.add_cost(Costmap::new(map.clone(), Some(self.inflation), w.obstacles)?),
            lethal: problem.add_cost(Costmap::new(map.clone(), Some(band), w.lethal)?),
            route: problem.add_cost(NavigationFunction::new(
                map.clone(),
                self.goal,
                self.inflation.inscribed_radius,
                w.route,
            )?),
        };
        problem.add_cost(TerminalGoal {
            goal: self.goal,
            weight: self.weights.terminal,
        });
        Ok((problem, parts))
    }
}

/// How the drive went.
#[derive(Debug, Clone, PartialEq)]
pub struct NavResult {
    /// Whether the goal was reached.
    pub reached: bool,
    /// Control steps taken.
    pub steps: usize,
    /// Every applied state, the start first.
    pub states: Vec<[f32; 3]>,
    /// The map at the end (with the door closed, if it closed).
    pub map: OccupancyGrid,
    /// The step after which the door closed, if it did.
    pub door_closed_at: Option<usize>,
    /// What the solver reported.
    pub solves: SolveLog,
}

impl NavResult {
    /// Smallest distance (m) of any applied state to an occupied cell (value 1) of the map.
    pub fn min_clearance(&self) -> f32 {
        self.states
            .iter()
            .map(|s| clearance(&self.map, s[0], s[1]))
            .fold(f32::INFINITY, f32::min)
    }
}

/// Distance (m) from (x, y) to the nearest occupied cell's square, searched within 2 m.
pub fn clearance(map: &OccupancyGrid, x: f32, y: f32) -> f32 {
    let [ox, oy, _] = map.origin();
    let res = map.resolution();
    let (u, v) = ((x - ox) / res, (y - oy) / res);
    let reach = (2.0 / res) as isize;
    let (cu, cv) = (u.floor() as isize, v.floor() as isize);
    let mut best = f32::INFINITY;
    for row in (cv - reach).max(0)..(cv + reach + 1).min(map.height() as isize) {
        for col in (cu - reach).max(0)..(cu + reach + 1).min(map.width() as isize) {
            if map.value(col as usize, row as usize) >= 1.0 {
                let dx = (col as f32 - u).max(u - (col + 1) as f32).max(0.0);
                let dy = (row as f32 - v).max(v - (row + 1) as f32).max(0.0);
                best = best.min(res * (dx * dx + dy * dy).sqrt());
            }
        }
    }
    best
}

/// Drives the closed loop on `backend` until the goal is reached or time runs out.
pub fn run_nav<B: Backend>(config: &NavConfig, backend: B) -> Result<NavResult, NavError> {
    let mut map = config.load_map()?;
    let (problem, parts) = config.problem(&map)?;
    let mut controller = Controller::new(config.mppi.clone(), problem, backend)?;
    let dt = config.mppi.dt;
    let mut x = config.start;
    let (mut states, mut solves) = (vec![x], SolveLog::default());
    let (mut reached, mut door_closed_at) = (false, None);
    for step in 0..(config.time_limit / dt).ceil() as usize {
        if let Some(closing) = config
            .door_closing
            .filter(|c| door_closed_at.is_none() && x[0] > c.when_x)
        {
            map = office::close(&map, closing.door)?;
            // Weights and inflations stay; the cells change, and the route is computed again.
            controller.update_part(parts.obstacles, |c| c.set_grid(map.clone()))?;
            controller.update_part(parts.lethal, |c| c.set_grid(map.clone()))?;
            controller.update_part(parts.route, |n| n.set_grid(map.clone()))?;
            door_closed_at = Some(step);
        }
        let started = std::time::Instant::now();
        let report = controller.solve(&SolveContext::new(step as f32 * dt, &x))?;
        solves.record(report.nominal_cost, started.elapsed());
        let u = [report.command()[0], report.command()[1]];
        step_single(controller.problem().dynamics(), &mut x, &u, dt);
        states.push(x);
        let (dx, dy) = (x[0] - config.goal[0], x[1] - config.goal[1]);
        if (dx * dx + dy * dy).sqrt() <= config.goal_tolerance {
            reached = true;
            break;
        }
    }
    Ok(NavResult {
        reached,
        steps: states.len() - 1,
        states,
        map,
        door_closed_at,
        solves,
    })
}

/// Why the drive could not be run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NavError {
    /// The configuration (or the map) is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A solve failed.
    #[error(transparent)]
    Solve(#[from] SolveError),
}
