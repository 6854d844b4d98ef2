//! The four problems of the study, each with its own settings and success rule.

mod car_lap;
mod cart_pole;
mod config_run;
mod social_nav;

pub use car_lap::CarLap;
pub use cart_pole::CartPole;
pub use config_run::{ConfigRun, UNICYCLE_OBSTACLES};
pub use social_nav::SocialNav;
