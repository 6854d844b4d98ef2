//! Exact Euclidean distance transform of a grid, and the inflation it serves.

use mppi::ConfigError;
use mppi::error::{ensure, ensure_non_negative};
use serde::{Deserialize, Serialize};

use crate::map::OccupancyGrid;

/// Distance in cells from each cell's centre to the centre of the nearest cell for which
/// `obstacle` holds (row-major like the input; `f32::INFINITY` everywhere when there is none).
///
/// The two-pass separable squared transform of P. F. Felzenszwalb and D. P. Huttenlocher,
/// "Distance Transforms of Sampled Functions", Theory of Computing 8 (2012): a 1-D lower
/// envelope of parabolas down every column, then along every row; exact, O(cells).
pub fn distance_transform(width: usize, height: usize, obstacle: impl Fn(usize) -> bool) -> Vec<f32> {
    let mut d2: Vec<f64> = (0..width * height)
        .map(|i| if obstacle(i) { 0.0 } else { f64::INFINITY })
        .collect();
    let mut envelope = Envelope::default();
    let (mut line, mut out) = (vec![0.0; height], vec![0.0; height.max(width)]);
    for col in 0..width {
        line.iter_mut()
            .enumerate()
            .for_each(|(row, v)| *v = d2[row * width + col]);
        envelope.transform(&line, &mut out[..height]);
        (0..height).for_each(|row| d2[row * width + col] = out[row]);
    }
    for row in d2.chunks_exact_mut(width) {
        envelope.transform(row, &mut out[..width]);
        row.copy_from_slice(&out[..width]);
    }
    d2.into_iter().map(|v| v.sqrt() as f32).collect()
}

/// The lower envelope of the parabolas `(q - p)^2 + f(p)` (scratch reused across lines).
#[derive(Default)]
struct Envelope {
    /// Apexes `p` of the parabolas in the envelope.
    apex: Vec<usize>,
    /// Where each one starts to be the lowest.
    from: Vec<f64>,
}

impl Envelope {
    /// `out[q] = min_p (q - p)^2 + f[p]` over the finite `f[p]`.
    fn transform(&mut self, f: &[f64], out: &mut [f64]) {
        let sq = |p: usize| (p * p) as f64;
        self.apex.clear();
        self.from.clear();
        for q in (0..f.len()).filter(|&q| f[q].is_finite()) {
            let start = loop {
                let Some(&p) = self.apex.last() else {
                    break f64::NEG_INFINITY;
                };
                // Where parabola q becomes lower than parabola p.
                let s = ((f[q] + sq(q)) - (f[p] + sq(p))) / (2 * (q - p)) as f64;
                if s > *self.from.last().unwrap() {
                    break s;
                }
                self.apex.pop();
                self.from.pop();
            };
            self.apex.push(q);
            self.from.push(start);
        }
        if self.apex.is_empty() {
            out.fill(f64::INFINITY);
            return;
        }
        let mut k = 0;
        for (q, o) in out.iter_mut().enumerate() {
            while k + 1 < self.apex.len() && self.from[k + 1] < q as f64 {
                k += 1;
            }
            let p = self.apex[k];
            *o = (q.abs_diff(p) * q.abs_diff(p)) as f64 + f[p];
        }
    }
}

/// Inflation of the occupied cells, as Nav2's inflation layer does it: with `d` the distance
/// (m) from a cell's centre to the nearest occupied cell's centre, the cell's value becomes
///
/// ```text
/// max(value, 1)                                   if d <= inscribed_radius
/// max(value, exp(-decay * (d - inscribed_radius))) if d <= radius
/// value                                           beyond
/// ```
///
/// A cell is occupied when its value is 1 (a `map_server` map's occupied cells, and its
/// unknown ones at the default unknown value of 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inflation {
    /// Within this distance (m) of an occupied cell the value is 1 (the robot's radius).
    pub inscribed_radius: f32,
    /// Beyond this distance (m) nothing is added.
    pub radius: f32,
    /// Decay rate (1/m) of the value beyond the inscribed radius.
    pub decay: f32,
}

impl Inflation {
    /// Checks the radii and the rate; `name` prefixes the fields.
    pub fn validate(&self, name: &str) -> Result<(), ConfigError> {
        ensure_non_negative(&format!("{name}.inflation.inscribed_radius"), self.inscribed_radius)?;
        ensure_non_negative(&format!("{name}.inflation.decay"), self.decay)?;
        ensure(
            self.radius.is_finite() && self.radius >= self.inscribed_radius,
            &format!("{name}.inflation.radius"),
            self.radius,
            "must be finite and >= inscribed_radius",
        )
    }

    /// The value added at distance `d` (m) from the nearest occupied cell.
    pub fn value_at(&self, d: f32) -> f32 {
        if d <= self.inscribed_radius {
            1.0
        } else if d <= self.radius {
            (-self.decay * (d - self.inscribed_radius)).exp()
        } else {
            0.0
        }
    }

    /// `grid` with every cell raised to its inflation value.
    pub fn apply(&self, grid: &OccupancyGrid) -> OccupancyGrid {
        grid.with_cells(self.inflated_cells(grid))
    }

    /// The cells of [`Inflation::apply`], row-major from the bottom row.
    pub fn inflated_cells(&self, grid: &OccupancyGrid) -> Vec<f32> {
        let cells = grid.cells();
        let distance = distance_transform(grid.width(), grid.height(), |i| cells[i] >= 1.0);
        cells
            .iter()
            .zip(distance)
            .map(|(&v, d)| v.max(self.value_at(d * grid.resolution())))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_on_a_small_grid_are_exact() {
        // 5 x 5, one obstacle in column 1, row 2.
        let d = distance_transform(5, 5, |i| i == 2 * 5 + 1);
        let (r2, r5, r8, r10, r13) = (2f32.sqrt(), 5f32.sqrt(), 8f32.sqrt(), 10f32.sqrt(), 13f32.sqrt());
        #[rustfmt::skip]
        let expected = [
            r5, 2.0, r5, r8, r13,
            r2, 1.0, r2, r5, r10,
            1.0, 0.0, 1.0, 2.0, 3.0,
            r2, 1.0, r2, r5, r10,
            r5, 2.0, r5, r8, r13,
        ];
        assert_eq!(d, expected);
    }

    #[test]
    fn the_nearest_of_several_obstacles_counts_and_none_is_infinite() {
        // 7 x 1 with obstacles at 0 and 5; then 4 x 3 with a full wall in row 0.
        let d = distance_transform(7, 1, |i| i == 0 || i == 5);
        assert_eq!(d, [0.0, 1.0, 2.0, 2.0, 1.0, 0.0, 1.0]);
        let d = distance_transform(4, 3, |i| i < 4);
        assert_eq!(d, [0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0]);
        assert!(distance_transform(3, 2, |_| false).iter().all(|d| d.is_infinite()));
    }

    #[test]
    fn scattered_obstacles_match_brute_force() {
        // 13 x 9 cells, about one in six occupied by a fixed linear congruential sequence.
        let (w, h) = (13, 9);
        let mut state = 12345u32;
        let occupied: Vec<bool> = (0..w * h)
            .map(|_| {
                state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                state >> 29 == 0
            })
            .collect();
        assert!(occupied.iter().filter(|&&o| o).count() > 5);
        let d = distance_transform(w, h, |i| occupied[i]);
        for (i, &d) in d.iter().enumerate() {
            let nearest = (0..w * h)
                .filter(|&j| occupied[j])
                .map(|j| ((i % w).abs_diff(j % w).pow(2) + (i / w).abs_diff(j / w).pow(2)) as f64)
                .fold(f64::INFINITY, f64::min);
            assert_eq!(d, nearest.sqrt() as f32, "cell {i}");
        }
    }

    #[test]
    fn inflation_follows_its_formula_cell_by_cell() {
        // 0.5 m cells, one occupied cell at (1, 1) of 4 x 3; the free cell (3, 0) holds 0.3.
        let mut cells = vec![0.0; 12];
        cells[4 + 1] = 1.0;
        cells[3] = 0.3;
        let grid = OccupancyGrid::new(4, 3, 0.5, [0.0; 3], cells).unwrap();
        let inflation = Inflation {
            inscribed_radius: 0.5,
            radius: 1.0,
            decay: 2.0,
        };
        let out = inflation.apply(&grid);
        // Distances (m): 0.5 -> 1; 0.5 sqrt 2 -> exp(-2 (0.707 - 0.5)); 1 -> exp(-1);
        // sqrt(1.25) > 1 -> the cell's own value.
        let diag = (-2.0 * (0.5 * 2f32.sqrt() - 0.5)).exp();
        let one = (-1.0f32).exp();
        #[rustfmt::skip]
        let expected = [
            diag, 1.0, diag, 0.3,
            1.0, 1.0, 1.0, one,
            diag, 1.0, diag, 0.0,
        ];
        assert_eq!(out.cells(), expected);
        assert_eq!(out.origin(), grid.origin());
        let bad = Inflation {
            radius: 0.4,
            ..inflation
        };
        assert_eq!(
            bad.validate("costmap").unwrap_err().field(),
            Some("costmap.inflation.radius")
        );
    }
}
