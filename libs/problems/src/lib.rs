//! The example problems other studies reuse (no binary, no plotting): each example's binary
//! and the sampling study run them.
//!
//! - [`car_lap`]: a kinematic bicycle driving a lap of a curved track among static obstacles.
//! - [`pendulum`]: the cart-pole swing-up and its check.
//! - [`config_run`]: an MPPI problem described entirely by a TOML file, and its closed loop.

pub mod car_lap;
pub mod config_run;
pub mod pendulum;
