//! A unicycle ([`mppi_dynamics::Unicycle`]) driving through an office map in the ROS
//! `map_server` format with [`mppi_costs::Costmap`]: the inflated map keeps it off the walls
//! (softly, and a heavily weighted band of the robot's radius absolutely), and
//! [`mppi_costs::NavigationFunction`], the cost-to-go to the goal over the map, leads it
//! through the doors.
//!
//! - [`office`]: the shipped map (`maps/office.yaml` + `.pgm`) and its generator.
//! - [`nav`]: the task ([`nav::NavConfig`], [`nav::run_nav`]), a door that closes on the
//!   way (the map changed through the parts' handles) and the clearance measure.
//! - [`figures`]: the figure of map, inflation, route and driven path (PNG and SVG).
//!
//! ```
//! use map_nav::nav::NavConfig;
//! use mppi::{Controller, SerialBackend, SolveContext};
//! let config = NavConfig::default();
//! let map = config.load_map().unwrap();
//! assert_eq!((map.width(), map.height()), (240, 160));
//! let (problem, parts) = config.problem(&map).unwrap();
//! let mut controller = Controller::new(config.mppi.clone(), problem, SerialBackend::default()).unwrap();
//! let report = controller.solve(&SolveContext::new(0.0, &config.start)).unwrap();
//! assert!(report.min_cost.is_finite());
//! assert_eq!(controller.cost_names().collect::<Vec<_>>(), ["costmap", "costmap", "navigation", "terminal_goal"]);
//! // The costmaps can be read (and changed) between solves through their handles.
//! assert_eq!(controller.part(parts.obstacles).unwrap().inflation(), Some(config.inflation));
//! ```

pub mod figures;
pub mod nav;
pub mod office;
