//! Deviation from a reference polyline.

use mppi::error::ensure;
use mppi::gpu::GpuForm;
use mppi::{Batch, ConfigError, Cost, CostSpec, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

/// How the per-point distances `e_t` combine.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PathForm {
    /// `weight * sqrt(sum_t e_t^2)`: the reference implementation's norm.
    #[default]
    Norm,
    /// `weight * sum_t e_t^2`: the usual quadratic tracking cost.
    SumOfSquares,
}

/// Distance of each rollout point to a polyline `path`; with `extend_ends` the first and last
/// segments continue as infinite lines (so for a straight path, `e_t` is the lateral
/// distance, as in the reference).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathDeviation {
    /// Polyline vertices (m), at least two, consecutive ones distinct.
    pub path: Vec<[f32; 2]>,
    /// Weight of the term (reference: 5000).
    pub weight: f32,
    /// Combination of the distances.
    #[serde(default)]
    pub form: PathForm,
    /// Extend the end segments to infinite lines.
    #[serde(default)]
    pub extend_ends: bool,
}

impl PathDeviation {
    /// Checks the polyline and weight.
    pub fn validate(&self) -> Result<(), ConfigError> {
        crate::check_weight("path_deviation", self.weight)?;
        ensure(
            self.path.len() >= 2,
            "path_deviation.path",
            &self.path,
            "needs at least two vertices",
        )?;
        ensure(
            self.path.iter().flatten().all(|v| v.is_finite()),
            "path_deviation.path",
            &self.path,
            "must be finite",
        )?;
        ensure(
            self.path.windows(2).all(|w| w[0] != w[1]),
            "path_deviation.path",
            &self.path,
            "consecutive vertices must differ",
        )
    }
}

mppi::wgsl_record! {
    /// One segment `a + t d`, `t` in `[lo, hi]` (infinite bounds extend it to a line); also
    /// the record the WGSL form reads.
    struct Segment {
        a: [f32; 2],
        d: [f32; 2],
        inv_len2: f32,
        lo: f32,
        hi: f32,
    }
}

mppi::wgsl_record! {
    /// What the WGSL form reads before the segments; `norm` is 1 for the norm form.
    struct PathHeader {
        segments: u32,
        weight: f32,
        norm: u32,
        /// The running minimum's start (+inf).
        initial: f32,
    }
}

impl Segment {
    fn new(a: [f32; 2], b: [f32; 2], lo: f32, hi: f32) -> Self {
        let d = [b[0] - a[0], b[1] - a[1]];
        Self {
            a,
            d,
            inv_len2: 1.0 / (d[0] * d[0] + d[1] * d[1]),
            lo,
            hi,
        }
    }

    #[inline(always)]
    fn squared_distance(&self, x: f32, y: f32) -> f32 {
        let (px, py) = (x - self.a[0], y - self.a[1]);
        let t = mppi::math::clip((px * self.d[0] + py * self.d[1]) * self.inv_len2, self.lo, self.hi);
        let (ex, ey) = (px - t * self.d[0], py - t * self.d[1]);
        ex * ex + ey * ey
    }
}

impl PathDeviation {
    /// Segment `s` of the path; the first and last are unbounded lines with `extend_ends`.
    fn segment(&self, s: usize) -> Segment {
        let lo = if self.extend_ends && s == 0 {
            f32::NEG_INFINITY
        } else {
            0.0
        };
        let hi = if self.extend_ends && s == self.path.len() - 2 {
            f32::INFINITY
        } else {
            1.0
        };
        Segment::new(self.path[s], self.path[s + 1], lo, hi)
    }
}

impl Cost for PathDeviation {
    fn name(&self) -> &str {
        "path_deviation"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        PathDeviation::validate(self)
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        crate::check_planar("path_deviation", state_dim)
    }

    fn running(&self, _point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        let [x, y] = state.columns();
        mppi::math::vectorized(
            #[inline(always)]
            || {
                // Segments outside, rollouts inside (the vectorised loop), in blocks on the stack.
                const BLOCK: usize = 64;
                for ((acc, x), y) in acc.chunks_mut(BLOCK).zip(x.chunks(BLOCK)).zip(y.chunks(BLOCK)) {
                    let mut best = [f32::INFINITY; BLOCK];
                    let best = &mut best[..acc.len()];
                    for s in 0..self.path.len() - 1 {
                        let segment = self.segment(s);
                        for ((b, &x), &y) in best.iter_mut().zip(x).zip(y) {
                            *b = b.min(segment.squared_distance(x, y));
                        }
                    }
                    for (a, b) in acc.iter_mut().zip(best.iter()) {
                        *a += b;
                    }
                }
            },
        );
    }

    fn finish(&self, acc: &mut [f32]) {
        for a in acc {
            *a = self.weight
                * if self.form == PathForm::Norm {
                    mppi::math::sqrt(*a)
                } else {
                    *a
                };
        }
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for PathDeviation {
    fn code(&self) -> WgslCode {
        WgslCode::new("path_deviation", include_str!("path.wgsl"))
            .with_record::<PathHeader>()
            .with_record::<Segment>()
    }

    fn write_data(&self, data: &mut WgslData) {
        let segments = self.path.len() - 1;
        data.push(PathHeader {
            segments: segments as u32,
            weight: self.weight,
            norm: u32::from(self.form == PathForm::Norm),
            initial: f32::INFINITY,
        });
        for s in 0..segments {
            data.push(self.segment(s));
        }
    }
}

#[typetag::serde(name = "path_deviation")]
impl CostSpec for PathDeviation {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        crate::validated(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn total(cost: &PathDeviation, points: &[[f32; 2]]) -> f32 {
        let mut acc = [0.0];
        for p in points {
            cost.running(
                0,
                &Batch::new(&[p[0], p[1], 0.0], 1),
                &Batch::new(&[0.0, 0.0], 1),
                &mut acc,
            );
        }
        cost.finish(&mut acc);
        acc[0]
    }

    #[test]
    fn norm_and_sum_of_squares_of_lateral_errors() {
        let line = PathDeviation {
            path: vec![[0.0, 0.0], [15.0, 0.0]],
            weight: 2.0,
            form: PathForm::Norm,
            extend_ends: true,
        };
        // e = 3 and 4 (one point beyond the end: still lateral with extend_ends): 2 sqrt(25).
        assert_eq!(total(&line, &[[1.0, 3.0], [20.0, -4.0]]), 10.0);
        let squares = PathDeviation {
            form: PathForm::SumOfSquares,
            ..line.clone()
        };
        assert_eq!(total(&squares, &[[1.0, 3.0], [20.0, -4.0]]), 50.0);
        let clipped = PathDeviation {
            extend_ends: false,
            ..squares
        };
        // Beyond the end the distance is to the end vertex: 25 + 16.
        assert_eq!(total(&clipped, &[[20.0, -4.0]]), 2.0 * 41.0);
    }

    #[test]
    fn corner_of_a_polyline() {
        let l = PathDeviation {
            path: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
            weight: 1.0,
            form: PathForm::SumOfSquares,
            extend_ends: false,
        };
        assert!((total(&l, &[[2.0, 0.5]]) - 1.0).abs() < 1e-6);
        assert!((total(&l, &[[0.5, 0.25]]) - 0.0625).abs() < 1e-6);
    }

    #[test]
    fn degenerate_paths_are_rejected() {
        let mut p = PathDeviation {
            path: vec![[0.0, 0.0]],
            weight: 1.0,
            form: PathForm::Norm,
            extend_ends: false,
        };
        assert!(p.validate().is_err());
        p.path = vec![[0.0, 0.0], [0.0, 0.0]];
        assert!(p.validate().is_err());
    }
}
