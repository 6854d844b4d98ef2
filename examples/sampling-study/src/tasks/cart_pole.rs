//! The cart-pole swing-up (the pendulum example's defaults, the whole 8 s); success is the
//! pole held upright for the example's hold time without leaving the rail, run `i` uses MPPI
//! seed `i`.

use mppi::{MppiConfig, SerialBackend};
use mppi_problems::pendulum::{SwingUp, run_swing_up};

use crate::task::{RunError, RunMeasure, Task, control_change};

/// The pendulum example's swing-up, `runs` noise seeds.
#[derive(Debug, Clone)]
pub struct CartPole {
    /// Number of seeds.
    pub runs: usize,
}

impl Task for CartPole {
    fn name(&self) -> &str {
        "cart-pole"
    }

    fn base(&self) -> MppiConfig {
        SwingUp::default().mppi
    }

    fn runs(&self) -> usize {
        self.runs
    }

    fn smoothness(&self) -> &str {
        "mean |du| per step / force range"
    }

    fn run(&self, config: &MppiConfig, index: usize) -> Result<RunMeasure, RunError> {
        let settings = SwingUp {
            mppi: MppiConfig {
                seed: index as u64,
                ..config.clone()
            },
            // The study's runs start from the zero plan, as its recorded results did.
            settle_solves: 0,
            ..SwingUp::default()
        };
        let run = run_swing_up(&settings, SerialBackend::default()).map_err(|e| e.to_string())?;
        let success = run.achieved_at.is_some() && !run.left_rail;
        Ok(RunMeasure::from_log(
            success,
            &run.solves,
            control_change(&run.forces, config),
        ))
    }
}
