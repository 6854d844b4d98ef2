//! Soft box limits on state components (e.g. a speed limit).

use mppi::error::ensure;
use mppi::gpu::GpuForm;
use mppi::{Batch, ConfigError, Cost, CostSpec, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

/// `weight * sum_t sum_i (max(0, x_i - max_i)^2 + max(0, min_i - x_i)^2)`: zero inside the
/// box, quadratic outside. An infinite bound (`inf` in TOML) leaves that side free.
///
/// ```
/// use mppi_costs::StateLimits;
/// // Double integrator (x, y, vx, vy): each velocity component within 1 m/s.
/// let f = f32::INFINITY;
/// let limits = StateLimits { min: vec![-f, -f, -1.0, -1.0], max: vec![f, f, 1.0, 1.0], weight: 100.0 };
/// # let _ = limits;
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateLimits {
    /// Lower bound per state component.
    pub min: Vec<f32>,
    /// Upper bound per state component.
    pub max: Vec<f32>,
    /// Weight of the term.
    pub weight: f32,
}

impl Cost for StateLimits {
    fn name(&self) -> &str {
        "state_limits"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        crate::check_weight("state_limits", self.weight)?;
        for (i, (lo, hi)) in self.min.iter().zip(&self.max).enumerate() {
            ensure(
                !lo.is_nan() && *lo < f32::INFINITY,
                &format!("state_limits.min[{i}]"),
                lo,
                "must be a number below +inf",
            )?;
            ensure(
                !hi.is_nan() && hi >= lo,
                &format!("state_limits.max[{i}]"),
                (lo, hi),
                "must be a number not below min",
            )?;
        }
        Ok(())
    }

    /// Each bound's list against the model's state, so the error names the one that is off.
    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        crate::check_lengths(
            "state components",
            state_dim,
            [
                ("state_limits.min", self.min.len()),
                ("state_limits.max", self.max.len()),
            ],
        )
    }

    fn running(&self, _point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        for (i, (&lo, &hi)) in self.min.iter().zip(&self.max).enumerate() {
            mppi::math::vectorized(
                #[inline(always)]
                || {
                    for (a, &x) in acc.iter_mut().zip(state.column(i)) {
                        let (over, under) = ((x - hi).max(0.0), (lo - x).max(0.0));
                        *a += over * over + under * under;
                    }
                },
            );
        }
    }

    fn finish(&self, acc: &mut [f32]) {
        acc.iter_mut().for_each(|a| *a *= self.weight);
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for StateLimits {
    fn code(&self) -> WgslCode {
        WgslCode::new("state_limits", include_str!("state_limits.wgsl")).with_record::<StateLimitsHeader>()
    }

    fn write_data(&self, data: &mut WgslData) {
        data.push(StateLimitsHeader { weight: self.weight });
        data.extend(&self.min);
        data.extend(&self.max);
    }
}

#[typetag::serde(name = "state_limits")]
impl CostSpec for StateLimits {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        crate::validated(self)
    }
}

mppi::wgsl_record! {
    /// What the WGSL form reads before the bounds.
    struct StateLimitsHeader {
        weight: f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_outside_the_box_only() {
        let cost = StateLimits {
            min: vec![f32::NEG_INFINITY, -1.0],
            max: vec![2.0, 1.0],
            weight: 3.0,
        };
        cost.validate().unwrap();
        // Rollouts (3, 0), (0, -1.5), (-100, 0.5): 3 (1)^2 = 3, 3 (0.5)^2 = 0.75, 0.
        let state = [3.0, 0.0, -100.0, 0.0, -1.5, 0.5];
        let mut acc = [0.0; 3];
        cost.running(0, &Batch::new(&state, 3), &Batch::new(&[0.0; 3], 3), &mut acc);
        cost.finish(&mut acc);
        assert_eq!(acc, [3.0, 0.75, 0.0]);
    }

    #[test]
    fn each_bad_parameter_is_named() {
        let field = |c: StateLimits| crate::test_util::named(&c, 2, 1);
        let good = StateLimits {
            min: vec![0.0, 0.0],
            max: vec![1.0, 1.0],
            weight: 1.0,
        };
        assert_eq!(
            field(StateLimits {
                weight: -1.0,
                ..good.clone()
            }),
            "state_limits.weight"
        );
        assert_eq!(
            field(StateLimits {
                max: vec![1.0],
                ..good.clone()
            }),
            "state_limits.max (state components)"
        );
        assert_eq!(
            field(StateLimits {
                min: vec![0.0],
                ..good.clone()
            }),
            "state_limits.min (state components)"
        );
        assert_eq!(
            field(StateLimits {
                min: vec![0.0, f32::NAN],
                ..good.clone()
            }),
            "state_limits.min[1]"
        );
        assert_eq!(
            field(StateLimits {
                max: vec![-1.0, 1.0],
                ..good.clone()
            }),
            "state_limits.max[0]"
        );
        assert!(good.check_dims(3, 1).is_err());
    }
}
