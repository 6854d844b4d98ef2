//! Obstacles of the problem's own fixed geometry: discs, segments (walls) and convex polygons.

use mppi::error::{ensure, ensure_non_negative};
use mppi::gpu::GpuForm;
use mppi::{Batch, ConfigError, Cost, CostSpec, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

use crate::terms::{POLYGON_BLOCK, is_convex, polygon_distances, segment_distance};

/// `weight * sum_t sum_i max(0, margin - d_i(p_t))^2`, with `d_i` the signed distance of the
/// position to obstacle `i` (negative inside a disc or polygon): zero beyond `margin` of every
/// obstacle, growing quadratically towards and into it.
///
/// In a config file (`kind = "fixed_obstacles"`; the three lists may be left out):
///
/// ```toml
/// [[costs]]
/// kind = "fixed_obstacles"
/// weight = 500.0
/// margin = 0.3
/// discs = [[2.0, 2.0, 0.5]]                         # x, y, radius
/// segments = [[[0.0, -1.0], [6.0, -1.0]]]           # wall from, to
/// polygons = [[[4.0, 0.0], [5.0, 0.0], [5.0, 1.0]]] # convex, either orientation
/// ```
///
/// ```
/// use mppi_costs::FixedObstacles;
/// let walls = FixedObstacles { discs: vec![[2.0, 2.0, 0.5]], ..FixedObstacles::new(500.0, 0.3) };
/// # let _ = walls;
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedObstacles {
    /// Discs as `[x, y, radius]`.
    #[serde(default)]
    pub discs: Vec<[f32; 3]>,
    /// Line segments (walls) as `[from, to]`.
    #[serde(default)]
    pub segments: Vec<[[f32; 2]; 2]>,
    /// Convex polygons, at least three vertices each, in either orientation.
    #[serde(default)]
    pub polygons: Vec<Vec<[f32; 2]>>,
    /// Clearance (m) below which the penalty starts.
    pub margin: f32,
    /// Weight of the term.
    pub weight: f32,
}

impl FixedObstacles {
    /// No obstacles yet, with `weight` and `margin`.
    pub fn new(weight: f32, margin: f32) -> Self {
        Self {
            discs: Vec::new(),
            segments: Vec::new(),
            polygons: Vec::new(),
            margin,
            weight,
        }
    }
}

/// `max(0, margin - d)^2`.
#[inline(always)]
fn penalty(margin: f32, d: f32) -> f32 {
    let h = (margin - d).max(0.0);
    h * h
}

impl Cost for FixedObstacles {
    fn name(&self) -> &str {
        "fixed_obstacles"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        crate::check_weight("fixed_obstacles", self.weight)?;
        ensure_non_negative("fixed_obstacles.margin", self.margin)?;
        for (i, &[x, y, r]) in self.discs.iter().enumerate() {
            let field = format!("fixed_obstacles.discs[{i}]");
            crate::check_point(&field, [x, y])?;
            ensure(
                r.is_finite() && r > 0.0,
                &field,
                [x, y, r],
                "radius must be finite and > 0",
            )?;
        }
        for (i, &[a, b]) in self.segments.iter().enumerate() {
            let field = format!("fixed_obstacles.segments[{i}]");
            crate::check_point(&field, a)?;
            crate::check_point(&field, b)?;
        }
        for (i, polygon) in self.polygons.iter().enumerate() {
            let field = format!("fixed_obstacles.polygons[{i}]");
            polygon.iter().try_for_each(|&v| crate::check_point(&field, v))?;
            ensure(
                is_convex(polygon),
                &field,
                polygon,
                "must be convex with at least three vertices and non-zero area",
            )?;
        }
        Ok(())
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        crate::check_planar("fixed_obstacles", state_dim)
    }

    fn running(&self, _point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        let [x, y] = state.columns();
        let m = self.margin;
        mppi::math::vectorized(
            #[inline(always)]
            || {
                for &[cx, cy, r] in &self.discs {
                    for ((a, &x), &y) in acc.iter_mut().zip(x).zip(y) {
                        let (dx, dy) = (x - cx, y - cy);
                        *a += penalty(m, mppi::math::sqrt(dx * dx + dy * dy) - r);
                    }
                }
                for &[from, to] in &self.segments {
                    for ((a, &x), &y) in acc.iter_mut().zip(x).zip(y) {
                        *a += penalty(m, segment_distance([x, y], from, to));
                    }
                }
            },
        );
        for polygon in &self.polygons {
            mppi::math::vectorized(
                #[inline(always)]
                || {
                    let mut distance = [0.0; POLYGON_BLOCK];
                    let blocks = acc.chunks_mut(POLYGON_BLOCK).zip(x.chunks(POLYGON_BLOCK));
                    for ((acc, x), y) in blocks.zip(y.chunks(POLYGON_BLOCK)) {
                        let distance = &mut distance[..acc.len()];
                        polygon_distances(x, y, polygon, distance);
                        for (a, &d) in acc.iter_mut().zip(distance.iter()) {
                            *a += penalty(m, d);
                        }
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

impl GpuForm for FixedObstacles {
    fn code(&self) -> WgslCode {
        WgslCode::new("fixed_obstacles", include_str!("fixed_obstacles.wgsl")).with_record::<FixedObstaclesHeader>()
    }

    fn write_data(&self, data: &mut WgslData) {
        data.push(FixedObstaclesHeader {
            weight: self.weight,
            margin: self.margin,
            discs: self.discs.len() as u32,
            segments: self.segments.len() as u32,
            polygons: self.polygons.len() as u32,
        });
        data.extend(&self.discs);
        data.extend(self.segments.as_flattened());
        for polygon in &self.polygons {
            data.push(polygon.len() as u32);
            data.extend(polygon);
        }
    }
}

#[typetag::serde(name = "fixed_obstacles")]
impl CostSpec for FixedObstacles {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        crate::validated(self)
    }
}

mppi::wgsl_record! {
    /// What the WGSL form reads before the shapes.
    struct FixedObstaclesHeader {
        weight: f32,
        margin: f32,
        discs: u32,
        segments: u32,
        polygons: u32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::running_at;

    #[test]
    fn penalties_by_hand() {
        let cost = FixedObstacles {
            discs: vec![[0.0, 0.0, 1.0]],
            segments: vec![[[10.0, 0.0], [10.0, 4.0]]],
            polygons: vec![vec![[20.0, 0.0], [22.0, 0.0], [22.0, 2.0], [20.0, 2.0]]],
            ..FixedObstacles::new(2.0, 0.5)
        };
        cost.validate().unwrap();
        let v = running_at(&cost, 0, &[[1.2, 0.0], [0.0, 0.0], [9.9, 2.0], [21.0, 0.5], [5.0, 5.0]]);
        // Disc: d = 0.2, 2 (0.3)^2; centre: d = -1, 2 (1.5)^2; wall: d = 0.1, 2 (0.4)^2;
        // square: d = -0.5, 2 (1.0)^2; far from all: 0.
        let expected = [0.18, 4.5, 0.32, 2.0, 0.0];
        for (v, e) in v.iter().zip(expected) {
            assert!((v - e).abs() < 1e-5, "{v} vs {e}");
        }
    }

    /// Polygons are costed in blocks of points, each with the bits of the point alone.
    #[test]
    fn polygon_blocks_have_the_bits_of_each_point() {
        let cost = FixedObstacles {
            polygons: vec![
                vec![[0.5, 0.5], [1.0, 0.5], [1.0, 1.0], [0.5, 1.0]],
                vec![[-1.5, -1.0], [-1.0, 0.0], [-0.5, -1.0]],
            ],
            ..FixedObstacles::new(100.0, 0.3)
        };
        // 150 rollouts: two whole blocks and a rest, around and inside both polygons.
        let n = 150;
        let state: Vec<f32> = (0..2 * n).map(|i| (i as f32 * 0.37).sin() * 1.6).collect();
        let mut acc = vec![0.0; n];
        cost.running(0, &Batch::new(&state, n), &Batch::new(&vec![0.0; n], n), &mut acc);
        for (k, a) in acc.iter().enumerate() {
            let p = [state[k], state[n + k]];
            let one: f32 = cost.polygons.iter().fold(0.0, |sum, polygon| {
                sum + penalty(0.3, crate::terms::polygon_distance(p, polygon))
            });
            assert_eq!(a.to_bits(), one.to_bits(), "rollout {k} at {p:?}");
        }
        assert!(
            acc.iter().filter(|&&a| a > 0.0).count() > 10,
            "points near the polygons"
        );
    }

    #[test]
    fn each_bad_parameter_is_named() {
        let field = |c: FixedObstacles| c.validate().unwrap_err().field().unwrap().to_string();
        let base = FixedObstacles::new(1.0, 0.3);
        assert_eq!(
            field(FixedObstacles {
                weight: -1.0,
                ..base.clone()
            }),
            "fixed_obstacles.weight"
        );
        assert_eq!(
            field(FixedObstacles {
                margin: f32::NAN,
                ..base.clone()
            }),
            "fixed_obstacles.margin"
        );
        let disc = FixedObstacles {
            discs: vec![[0.0, 0.0, 1.0], [1.0, 1.0, 0.0]],
            ..base.clone()
        };
        assert_eq!(field(disc), "fixed_obstacles.discs[1]");
        let wall = FixedObstacles {
            segments: vec![[[0.0, f32::INFINITY], [1.0, 0.0]]],
            ..base.clone()
        };
        assert_eq!(field(wall), "fixed_obstacles.segments[0]");
        let concave = vec![[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [2.0, 2.0], [0.0, 2.0]];
        assert_eq!(
            field(FixedObstacles {
                polygons: vec![concave],
                ..base.clone()
            }),
            "fixed_obstacles.polygons[0]"
        );
        let spec: Box<dyn CostSpec> =
            serde_json::from_str(r#"{"kind": "fixed_obstacles", "weight": 1, "margin": -1}"#).unwrap();
        assert_eq!(spec.build().err().unwrap().field(), Some("fixed_obstacles.margin"));
    }
}
