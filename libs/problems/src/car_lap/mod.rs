//! A car-like robot (a [`mppi_dynamics::KinematicBicycle`]) driving one lap of a curved
//! closed track among static obstacles, with the track's cost terms written as batched
//! [`mppi::Cost`] impls.
//!
//! - [`track`]: the track (a rounded rectangle with closed-form, branch-free lateral offset
//!   and direction of travel) and circular obstacles.
//! - [`costs`]: [`costs::TrackBoundary`], [`costs::Progress`], [`costs::Obstacles`] and
//!   [`costs::SpeedTracking`], each a loop over a chunk of rollouts inside
//!   [`mppi::math::vectorized`] using [`mppi::math`].
//! - [`lap`]: the task ([`lap::LapConfig`], [`lap::run_lap`]): a lap completed without
//!   contact, where contact is the car's disc (radius 0.2 m around its reference point)
//!   touching an obstacle or crossing a track edge.
//!
//! ```
//! use mppi_problems::car_lap::lap::LapConfig;
//! use mppi::{Controller, SerialBackend, SolveContext};
//! let config = LapConfig::default();
//! let mut controller = Controller::new(config.mppi.clone(), config.problem().unwrap(), SerialBackend::default()).unwrap();
//! let start = config.start();
//! let report = controller.solve(&SolveContext::new(0.0, &start)).unwrap();
//! // At rest on the start line, the first command accelerates.
//! assert!(report.command()[0] > 0.0);
//! assert_eq!(controller.cost_names().collect::<Vec<_>>(), ["track_boundary", "progress", "obstacles", "speed", "control_effort"]);
//! ```

pub mod costs;
pub mod lap;
pub mod track;
