//! car-lap: a kinematic bicycle laps a curved track among obstacles (the example's defaults);
//! success is a lap without contact, run `i` uses MPPI seed `i`.

use mppi::{MppiConfig, SerialBackend};
use mppi_problems::car_lap::lap::{LapConfig, run_lap};

use crate::task::{RunError, RunMeasure, Task, control_change};

/// The car-lap example's lap, `runs` noise seeds.
#[derive(Debug, Clone)]
pub struct CarLap {
    /// Number of seeds.
    pub runs: usize,
}

impl Task for CarLap {
    fn name(&self) -> &str {
        "car-lap"
    }

    fn base(&self) -> MppiConfig {
        LapConfig::default().mppi
    }

    fn runs(&self) -> usize {
        self.runs
    }

    fn smoothness(&self) -> &str {
        "mean |du| per step / control range, both channels"
    }

    fn run(&self, config: &MppiConfig, index: usize) -> Result<RunMeasure, RunError> {
        let lap = LapConfig {
            mppi: MppiConfig {
                seed: index as u64,
                ..config.clone()
            },
            ..LapConfig::default()
        };
        let result = run_lap(&lap, SerialBackend::default()).map_err(|e| e.to_string())?;
        let smoothness = control_change(result.controls.as_flattened(), config);
        Ok(RunMeasure::from_log(result.achieved, &result.solves, smoothness))
    }
}
