//! The solve buffer of the rollout kernel: state, nominal, bounds, noise factor, control-cost
//! gradient, noise spread, draw parameters and the command applied last, at offsets that the kernel header receives from
//! here.

use std::fmt::Write;

use mppi::{RolloutJob, SolveError};

use crate::backend::solve_error;

/// Where each section of the solve buffer starts, for one model and horizon.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct SolveLayout {
    nx: usize,
    nu: usize,
    horizon: usize,
}

impl SolveLayout {
    pub(crate) fn new(nx: usize, nu: usize, horizon: usize) -> Self {
        Self { nx, nu, horizon }
    }

    /// Each section's WGSL offset name and length in floats, in buffer order.
    fn sections(&self) -> [(&'static str, usize); 12] {
        let Self { nx, nu, horizon } = *self;
        [
            ("STATE_AT", nx),
            // Time-major.
            ("NOMINAL_AT", horizon * nu),
            ("MIN_AT", nu),
            ("MAX_AT", nu),
            // The noise's Cholesky factor, row-major (zeros without sampling).
            ("FACTOR_AT", nu * nu),
            // Time-major (zeros without a control cost).
            ("GRADIENT_AT", horizon * nu),
            // The per-channel scale of the noise, the CEM spread (zeros without sampling).
            ("SPREAD_AT", nu),
            // The log-normal factor's (s, mu), the FIR taps and their per-step scales (zeros
            // when off).
            ("LOG_NORMAL_AT", 2),
            ("TAPS_AT", horizon),
            ("TAP_SCALE_AT", horizon),
            // Per step, four knot indices (as floats) then their four weights.
            ("KNOTS_AT", horizon * 8),
            // The command applied last, the controls before the first step's.
            ("PREVIOUS_AT", nu),
        ]
    }

    /// Each section's name, offset and length.
    fn spans(&self) -> impl Iterator<Item = (&'static str, usize, usize)> {
        self.sections().into_iter().scan(0, |at, (name, len)| {
            let start = *at;
            *at += len;
            Some((name, start, len))
        })
    }

    /// Floats in the buffer.
    pub(crate) fn len(&self) -> usize {
        self.sections().iter().map(|s| s.1).sum()
    }

    /// The sections' offsets as WGSL constants.
    pub(crate) fn wgsl(&self) -> String {
        let mut s = String::new();
        for (name, start, _) in self.spans() {
            let _ = writeln!(s, "const {name}: u32 = {start}u;");
        }
        s
    }

    /// Packs the solve buffer of `job` into `out`.
    pub(crate) fn pack(&self, job: &RolloutJob<'_>, out: &mut Vec<f32>) -> Result<(), SolveError> {
        let draws = job.sampling.map(|s| s.shape.draws());
        let log_normal = draws.and_then(|d| d.log_normal()).map(|(s, mu)| [s, mu]);
        let fir = draws.and_then(|d| d.fir());
        let knots = draws.map(|d| d.knot_table()).filter(|t| !t.is_empty());
        let sources = [
            Some(job.state),
            Some(job.nominal),
            Some(job.control_min),
            Some(job.control_max),
            job.sampling.map(|s| s.shape.factor()),
            job.control_cost,
            job.sampling.map(|s| s.spread),
            log_normal.as_ref().map(|p| &p[..]),
            fir.map(|f| f.0),
            fir.map(|f| f.1),
            knots,
            Some(job.previous_command),
        ];
        out.clear();
        out.resize(self.len(), 0.0);
        for ((name, start, len), source) in self.spans().zip(sources) {
            let Some(source) = source else { continue };
            if source.len() != len {
                return Err(solve_error(format!(
                    "solve section {name} has {} floats, the kernel expects {len}",
                    source.len()
                )));
            }
            out[start..start + len].copy_from_slice(source);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sections_follow_each_other() {
        let l = SolveLayout::new(3, 2, 4);
        assert_eq!(l.len(), 3 + 8 + 2 + 2 + 4 + 8 + 2 + 2 + 4 + 4 + 32 + 2);
        assert_eq!(
            l.wgsl(),
            "const STATE_AT: u32 = 0u;\nconst NOMINAL_AT: u32 = 3u;\nconst MIN_AT: u32 = 11u;\n\
             const MAX_AT: u32 = 13u;\nconst FACTOR_AT: u32 = 15u;\nconst GRADIENT_AT: u32 = 19u;\n\
             const SPREAD_AT: u32 = 27u;\nconst LOG_NORMAL_AT: u32 = 29u;\nconst TAPS_AT: u32 = 31u;\n\
             const TAP_SCALE_AT: u32 = 35u;\nconst KNOTS_AT: u32 = 39u;\n\
             const PREVIOUS_AT: u32 = 71u;\n"
        );
    }
}
