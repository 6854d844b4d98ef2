//! The cost terms (the table in the [crate] docs), and the planar geometry the
//! obstacle terms share.

mod agent_clearance;
mod control_effort;
mod control_rate;
mod control_tracking;
mod fixed_obstacles;
mod geometry;
mod goal;
mod path;
mod pgif;
mod predicted_clearance;
mod state_limits;
mod state_tracking;
mod terminal;

pub use agent_clearance::{AgentClearance, AgentClearanceConfig, RetiredStaticObstacles, STATIC_OBSTACLES_RETIRED};
pub use control_effort::ControlEffort;
pub use control_rate::ControlRate;
pub use control_tracking::ControlTracking;
pub use fixed_obstacles::FixedObstacles;
pub use geometry::{POLYGON_BLOCK, doubled_area, is_convex, polygon_distance, polygon_distances, segment_distance};
pub use goal::GoalDistance;
pub use path::{PathDeviation, PathForm};
pub use pgif::{Exponential, Field, Pgif, PgifConfig, PredictionUncertainty, StandingAgents};
pub use predicted_clearance::{PredictedClearance, PredictedClearanceConfig};
pub use state_limits::StateLimits;
pub use state_tracking::{StateTracking, wrap_angle};
pub use terminal::TerminalGoal;
