//! The rollout kernel's uniform block, the job of one solve: the WGSL `Job` struct and its
//! flag bits are generated from these declarations.

use std::fmt::Write;

use mppi::gpu::WgslRecord;
use mppi::{RolloutJob, RolloutPoints};

mppi::wgsl_record! {
    /// The uniform block: rollouts, the noise key and shape, the step and the [`FLAGS`].
    pub(crate) struct Job {
        samples: u32,
        key0: u32,
        key1: u32,
        flags: u32,
        rho: f32,
        innovation: f32,
        dt: f32,
        unused: u32,
    }
}

/// Sample noise (else evaluate the nominal).
const SAMPLED: u32 = 1;
/// The noise is white and diagonal (no factor product, no AR(1)).
const WHITE: u32 = 2;
/// Cost the state after each control (else before it).
const AFTER_EACH_CONTROL: u32 = 4;
/// Add the control-cost term.
const CONTROL_COST: u32 = 8;
/// Rollout 0 is the nominal itself, without noise (predictive sampling).
const NOMINAL_FIRST: u32 = 16;
/// Normal-log-normal draws (the factor's parameters at `LOG_NORMAL_AT`).
const LOG_NORMAL: u32 = 32;
/// Coloured draws (the FIR taps at `TAPS_AT`, their scales at `TAP_SCALE_AT`).
const COLOURED: u32 = 64;
/// Draws on knots (each step's knots and weights at `KNOTS_AT`).
const KNOTS: u32 = 128;

/// The flag bits of `Job::flags` by their WGSL names.
const FLAGS: [(&str, u32); 8] = [
    ("SAMPLED", SAMPLED),
    ("WHITE", WHITE),
    ("AFTER_EACH_CONTROL", AFTER_EACH_CONTROL),
    ("CONTROL_COST", CONTROL_COST),
    ("NOMINAL_FIRST", NOMINAL_FIRST),
    ("LOG_NORMAL", LOG_NORMAL),
    ("COLOURED", COLOURED),
    ("KNOTS", KNOTS),
];

impl Job {
    /// The uniform block of `job` over `samples` rollouts.
    pub(crate) fn of(job: &RolloutJob<'_>, samples: usize) -> Self {
        let mut u = Self {
            samples: samples as u32,
            key0: 0,
            key1: 0,
            flags: 0,
            rho: 0.0,
            innovation: 0.0,
            dt: job.dt,
            unused: 0,
        };
        if let Some(s) = job.sampling {
            [u.key0, u.key1] = s.key.raw();
            (u.rho, u.innovation) = s.shape.time_correlation();
            u.flags |= SAMPLED | if s.shape.is_white_diagonal() { WHITE } else { 0 };
            let draws = s.shape.draws();
            for (on, bit) in [
                (s.nominal_first, NOMINAL_FIRST),
                (draws.log_normal().is_some(), LOG_NORMAL),
                (draws.fir().is_some(), COLOURED),
                (!draws.knots().is_empty(), KNOTS),
            ] {
                if on {
                    u.flags |= bit;
                }
            }
        }
        if job.points == RolloutPoints::AfterEachControl {
            u.flags |= AFTER_EACH_CONTROL;
        }
        if job.control_cost.is_some() {
            u.flags |= CONTROL_COST;
        }
        u
    }

    /// The WGSL struct and flag constants, for the kernel header.
    pub(crate) fn wgsl() -> String {
        let mut s = Self::LAYOUT.wgsl_struct();
        for (name, bit) in FLAGS {
            let _ = writeln!(s, "const {name}: u32 = {bit}u;");
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_are_distinct_bits() {
        let all = FLAGS.iter().fold(0u32, |acc, &(_, bit)| {
            assert_eq!(bit.count_ones(), 1);
            assert_eq!(acc & bit, 0, "bit {bit} used twice");
            acc | bit
        });
        assert_eq!(all, 0b1111_1111);
        assert!(Job::wgsl().contains("const CONTROL_COST: u32 = 8u;"));
    }

    #[test]
    fn the_wgsl_job_is_laid_out_as_the_rust_one() {
        crate::kernel::check_record(&Job::LAYOUT).unwrap();
        assert_eq!(Job::LAYOUT.size, 32);
    }
}
