//! The paper's social-navigation benchmark: seeded scenarios and figures for comparing
//! PGIF MPPI with vanilla MPPI.

pub mod figures;
pub mod scenario;
