//! Quadratic tracking of a target state or a reference trajectory, diagonal weights.

use mppi::error::ensure;
use mppi::gpu::GpuForm;
use mppi::{Batch, ConfigError, Cost, CostSpec, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

/// `sum_t sum_i weights[i] e_{t,i}^2 + sum_i terminal_weights[i] e_{T,i}^2`, with the error
/// `e_{t,i} = x_{t,i} - r_{t,i}`.
///
/// `reference` holds one state per costed point of a solve, the last held beyond its end: a
/// single row is a fixed target. An empty `terminal_weights` means no terminal term. The
/// components listed in `angles` are angles in radians: their error is wrapped to `[-pi, pi)`
/// ([`wrap_angle`]), so a pendulum one turn past upright is upright.
///
/// ```
/// use mppi_costs::StateTracking;
/// // To (5, 5) at rest, velocities weighted less, ten times more at the end of the horizon.
/// let goal = StateTracking::to_state(vec![5.0, 5.0, 0.0, 0.0], vec![1.0, 1.0, 0.1, 0.1]).with_terminal(10.0);
/// assert_eq!(goal.terminal_weights, [10.0, 10.0, 1.0, 1.0]);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateTracking {
    /// Reference states, one per costed point (the last one held).
    pub reference: Vec<Vec<f32>>,
    /// Running weight per state component.
    pub weights: Vec<f32>,
    /// Terminal weight per state component; empty: no terminal term.
    #[serde(default)]
    pub terminal_weights: Vec<f32>,
    /// State components that are angles (radians), their error wrapped; empty: none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub angles: Vec<usize>,
}

impl StateTracking {
    /// Running cost to the fixed `target`, no terminal term.
    pub fn to_state(target: Vec<f32>, weights: Vec<f32>) -> Self {
        Self {
            reference: vec![target],
            weights,
            terminal_weights: Vec::new(),
            angles: Vec::new(),
        }
    }

    /// Wraps the error of the state components `angles` (radians) to `[-pi, pi)`.
    pub fn with_angles(mut self, angles: Vec<usize>) -> Self {
        self.angles = angles;
        self
    }

    /// Adds a terminal term of `factor` times the running weights.
    pub fn with_terminal(mut self, factor: f32) -> Self {
        self.terminal_weights = self.weights.iter().map(|w| factor * w).collect();
        self
    }

    fn row(&self, point: usize) -> &[f32] {
        &self.reference[point.min(self.reference.len() - 1)]
    }
}

/// One turn (2 pi) as an f32, and its reciprocal: literals the WGSL twin repeats exactly.
const TURN: f32 = 6.283_185_5;
const PER_TURN: f32 = 0.159_154_94;

/// `e` less the whole turns nearest to it: in `[-pi, pi)` up to rounding, `e` itself there.
///
/// ```
/// use mppi_costs::terms::wrap_angle;
/// use std::f32::consts::PI;
/// assert_eq!(wrap_angle(0.5), 0.5);
/// assert!((wrap_angle(2.0 * PI + 0.5) - 0.5).abs() < 1e-6);
/// assert!((wrap_angle(-PI - 0.25) - (PI - 0.25)).abs() < 1e-6);
/// ```
#[inline(always)]
pub fn wrap_angle(e: f32) -> f32 {
    e - TURN * (e * PER_TURN + 0.5).floor()
}

/// Adds `sum_i weights[i] e_i^2` per rollout to `acc`, `e_i = x_i - r_i` (wrapped for `angles`),
/// one component after the other. The loops over the rollouts are written out, with no closure
/// for the error: passed as one, it kept them scalar (4.2 times the lane form's time in
/// `cargo bench -p mppi-benches --bench costs`).
fn add_weighted_squares(state: &Batch<'_>, reference: &[f32], weights: &[f32], angles: &[usize], acc: &mut [f32]) {
    mppi::math::vectorized(
        #[inline(always)]
        || {
            for (i, (&r, &w)) in reference.iter().zip(weights).enumerate() {
                let column = state.column(i);
                if angles.contains(&i) {
                    for (a, &x) in acc.iter_mut().zip(column) {
                        let e = wrap_angle(x - r);
                        *a += w * e * e;
                    }
                } else {
                    for (a, &x) in acc.iter_mut().zip(column) {
                        let e = x - r;
                        *a += w * e * e;
                    }
                }
            }
        },
    );
}

impl Cost for StateTracking {
    fn name(&self) -> &str {
        "state_tracking"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        ensure(
            !self.reference.is_empty(),
            "state_tracking.reference",
            &self.reference,
            "needs at least one state",
        )?;
        for (t, row) in self.reference.iter().enumerate() {
            let field = format!("state_tracking.reference[{t}]");
            ensure(row.iter().all(|v| v.is_finite()), &field, row, "must be finite")?;
        }
        crate::check_weights("state_tracking.weights", &self.weights)?;
        crate::check_weights("state_tracking.terminal_weights", &self.terminal_weights)?;
        for (n, &i) in self.angles.iter().enumerate() {
            let field = format!("state_tracking.angles[{n}]");
            ensure(!self.angles[..n].contains(&i), &field, i, "is listed twice")?;
        }
        Ok(())
    }

    /// Each per-component field against the model's state, so the error names the one that
    /// is off.
    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        let terminal = (!self.terminal_weights.is_empty()).then_some((
            "state_tracking.terminal_weights".to_owned(),
            self.terminal_weights.len(),
        ));
        let rows = self
            .reference
            .iter()
            .enumerate()
            .map(|(t, row)| (format!("state_tracking.reference[{t}]"), row.len()));
        crate::check_lengths(
            "state components",
            state_dim,
            std::iter::once(("state_tracking.weights".to_owned(), self.weights.len()))
                .chain(terminal)
                .chain(rows),
        )?;
        for (n, &i) in self.angles.iter().enumerate() {
            let field = format!("state_tracking.angles[{n}]");
            ensure(i < state_dim, &field, i, "must name a state component")?;
        }
        Ok(())
    }

    fn running(&self, point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        add_weighted_squares(state, self.row(point), &self.weights, &self.angles, acc);
    }

    fn terminal(&self, state: &Batch<'_>, acc: &mut [f32]) {
        if !self.terminal_weights.is_empty() {
            add_weighted_squares(state, self.row(usize::MAX), &self.terminal_weights, &self.angles, acc);
        }
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for StateTracking {
    fn code(&self) -> WgslCode {
        WgslCode::new("state_tracking", include_str!("state_tracking.wgsl")).with_record::<StateTrackingHeader>()
    }

    fn write_data(&self, data: &mut WgslData) {
        data.push(StateTrackingHeader {
            rows: self.reference.len() as u32,
        });
        data.extend(&self.weights);
        if self.terminal_weights.is_empty() {
            self.weights.iter().for_each(|_| data.push(0.0f32));
        } else {
            data.extend(&self.terminal_weights);
        }
        for i in 0..self.weights.len() {
            data.push(if self.angles.contains(&i) { 1.0f32 } else { 0.0 });
        }
        for row in &self.reference {
            data.extend(row);
        }
    }
}

#[typetag::serde(name = "state_tracking")]
impl CostSpec for StateTracking {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        crate::validated(self)
    }
}

mppi::wgsl_record! {
    /// What the WGSL form reads before the weights and the reference.
    struct StateTrackingHeader {
        rows: u32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The batched loops add each component's share to the accumulator in turn, rollout by
    /// rollout as the formula reads: the same bits as the formula one rollout at a time, on
    /// a chunk of 37 rollouts (vector groups and a remainder) with angles far from zero.
    #[test]
    fn batched_sums_have_the_formulas_bits() {
        let (nx, n) = (4, 37);
        let value = |i: usize| ((i as f32 * 0.618_034).fract() - 0.5) * 20.0;
        let state: Vec<f32> = (0..nx * n).map(value).collect();
        let start: Vec<f32> = (0..n).map(|k| value(k + 1000)).collect();
        let cost = StateTracking {
            terminal_weights: vec![0.5, 0.0, 3.0, 1.5],
            angles: vec![1, 2],
            ..StateTracking::to_state(vec![1.0, -2.0, 0.3, 4.0], vec![1.0, 0.25, 7.0, 0.1])
        };
        let mut acc = start.clone();
        let xs = Batch::new(&state, n);
        cost.running(0, &xs, &Batch::new(&[0.0; 37], n), &mut acc);
        cost.terminal(&xs, &mut acc);
        for (k, (&got, &a0)) in acc.iter().zip(&start).enumerate() {
            let mut a = a0;
            for weights in [&cost.weights, &cost.terminal_weights] {
                for (i, (&w, &r)) in weights.iter().zip(&cost.reference[0]).enumerate() {
                    let e = if cost.angles.contains(&i) {
                        wrap_angle(state[i * n + k] - r)
                    } else {
                        state[i * n + k] - r
                    };
                    a += w * e * e;
                }
            }
            assert_eq!(got.to_bits(), a.to_bits(), "rollout {k}: {got} vs {a}");
        }
    }

    #[test]
    fn weighted_squares_along_the_reference() {
        let cost = StateTracking {
            reference: vec![vec![1.0, 0.0], vec![2.0, 1.0]],
            weights: vec![2.0, 0.5],
            terminal_weights: vec![10.0, 0.0],
            angles: vec![],
        };
        cost.validate().unwrap();
        // Two rollouts at (3, 3) and (1, 0).
        let state = [3.0, 1.0, 3.0, 0.0];
        let (x, u) = (Batch::new(&state, 2), Batch::new(&[0.0; 2], 2));
        let mut acc = [0.0; 2];
        cost.running(0, &x, &u, &mut acc);
        // Row 0: 2 (2)^2 + 0.5 (3)^2 = 12.5, and 0.
        assert_eq!(acc, [12.5, 0.0]);
        cost.running(7, &x, &u, &mut acc);
        // Row 1 held: 2 (1)^2 + 0.5 (2)^2 = 4; 2 (1)^2 + 0.5 (1)^2 = 2.5.
        assert_eq!(acc, [16.5, 2.5]);
        cost.terminal(&x, &mut acc);
        // 10 (1)^2 each.
        assert_eq!(acc, [26.5, 12.5]);
    }

    #[test]
    fn angle_errors_are_wrapped_to_the_nearest_turn() {
        use std::f32::consts::{PI, TAU};
        // Reference 0.5 for both, component 0 an angle: rollout 0 has both components at
        // 0.5 + 2 pi (a whole turn: wrapped to 0), rollout 1 at 0.5 - 3 pi (wrapped to -pi).
        let cost = StateTracking::to_state(vec![0.5, 0.5], vec![1.0, 1.0]).with_angles(vec![0]);
        cost.validate().unwrap();
        let state = [0.5 + TAU, 0.5 - 3.0 * PI, 0.5 + TAU, 0.5 - 3.0 * PI];
        let (x, u) = (Batch::new(&state, 2), Batch::new(&[0.0; 2], 2));
        let mut acc = [0.0; 2];
        cost.running(0, &x, &u, &mut acc);
        assert!((acc[0] - TAU * TAU).abs() < 1e-4, "{acc:?}");
        assert!((acc[1] - (PI * PI + 9.0 * PI * PI)).abs() < 1e-3, "{acc:?}");
        for (e, wrapped) in [
            (0.0, 0.0),
            (3.0, 3.0),
            (-3.0, -3.0),
            (PI + 0.5, 0.5 - PI),
            (-7.0, TAU - 7.0),
        ] {
            assert!((wrap_angle(e) - wrapped).abs() < 1e-6, "{e} -> {}", wrap_angle(e));
        }
        assert!((-PI..PI).contains(&wrap_angle(-PI)), "-pi stays in [-pi, pi)");
    }

    fn named(c: &StateTracking, state_dim: usize) -> String {
        crate::test_util::named(c, state_dim, 1)
    }

    #[test]
    fn each_bad_parameter_is_named() {
        let field = |c: StateTracking| named(&c, 2);
        let good = StateTracking::to_state(vec![1.0, 2.0], vec![1.0, 1.0]).with_terminal(2.0);
        good.validate().unwrap();
        good.check_dims(2, 1).unwrap();
        assert_eq!(
            field(StateTracking {
                reference: vec![],
                ..good.clone()
            }),
            "state_tracking.reference"
        );
        let short = StateTracking {
            reference: vec![vec![1.0, 2.0], vec![1.0]],
            ..good.clone()
        };
        assert_eq!(field(short), "state_tracking.reference[1] (state components)");
        let nan = StateTracking {
            reference: vec![vec![f32::NAN, 2.0]],
            ..good.clone()
        };
        assert_eq!(field(nan), "state_tracking.reference[0]");
        assert_eq!(
            field(StateTracking {
                weights: vec![1.0, -1.0],
                ..good.clone()
            }),
            "state_tracking.weights[1]"
        );
        let terminal = StateTracking {
            terminal_weights: vec![1.0],
            ..good.clone()
        };
        assert_eq!(field(terminal), "state_tracking.terminal_weights (state components)");
        assert_eq!(field(good.clone().with_angles(vec![2])), "state_tracking.angles[0]");
        assert_eq!(
            field(good.clone().with_angles(vec![1, 0, 1])),
            "state_tracking.angles[2]"
        );
        assert!(good.check_dims(3, 1).is_err());
    }

    /// Too few weights for a right reference blame the weights, a short reference row with the
    /// right weights blames the row: the model's state decides which one is off.
    #[test]
    fn a_length_mismatch_names_the_field_that_is_off() {
        let target = vec![0.0; 4];
        let few_weights = StateTracking::to_state(target.clone(), vec![1.0, 1.0]);
        assert_eq!(named(&few_weights, 4), "state_tracking.weights (state components)");
        let short_row = StateTracking::to_state(vec![0.0; 2], vec![1.0; 4]);
        assert_eq!(named(&short_row, 4), "state_tracking.reference[0] (state components)");
        let later_row = StateTracking {
            reference: vec![target.clone(), vec![0.0; 3]],
            ..StateTracking::to_state(target, vec![1.0; 4])
        };
        assert_eq!(named(&later_row, 4), "state_tracking.reference[1] (state components)");
    }
}
