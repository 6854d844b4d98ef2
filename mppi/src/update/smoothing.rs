//! Savitzky-Golay smoothing of the nominal control sequence.

use crate::config::SavitzkyGolay;
use crate::math::linalg::least_squares_first_row;

/// A Savitzky-Golay filter with its coefficients and the history of applied commands.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoother {
    coefficients: Vec<f32>,
    channels: usize,
    /// The last `m` applied commands, oldest first (`m * channels`).
    history: Vec<f32>,
    /// Padded sequence of one channel (reused).
    padded: Vec<f32>,
}

/// Least-squares weights of the window's values for the fitted polynomial at the centre.
pub fn coefficients(sg: SavitzkyGolay) -> Vec<f32> {
    let (m, n) = ((sg.window / 2) as f64, sg.order + 1);
    // Offsets scaled to [-1, 1]: the fit's constant term is the same, and the Vandermonde
    // matrix stays well-conditioned for high orders.
    let vandermonde: Vec<f64> = (0..sg.window)
        .flat_map(|i| (0..n).map(move |j| ((i as f64 - m) / m).powi(j as i32)))
        .collect();
    // The fit's value at the centre (offset 0) is its constant term.
    least_squares_first_row(&vandermonde, sg.window, n)
        .into_iter()
        .map(|c| c as f32)
        .collect()
}

impl Smoother {
    /// A smoother for `channels` controls whose history starts at `initial`.
    pub fn new(sg: SavitzkyGolay, initial: &[f32], horizon: usize) -> Self {
        let m = sg.window / 2;
        Self {
            coefficients: coefficients(sg),
            channels: initial.len(),
            history: initial.repeat(m),
            padded: Vec::with_capacity(horizon + 2 * m),
        }
    }

    /// Smooths `sequence` (time-major) in place.
    pub fn apply(&mut self, sequence: &mut [f32]) {
        let (nu, m) = (self.channels, self.coefficients.len() / 2);
        let steps = sequence.len() / nu;
        for ch in 0..nu {
            self.padded.clear();
            self.padded.extend(self.history.iter().skip(ch).step_by(nu));
            self.padded.extend(sequence.iter().skip(ch).step_by(nu));
            let last = sequence[(steps - 1) * nu + ch];
            self.padded.extend(std::iter::repeat_n(last, m));
            for t in 0..steps {
                let window = &self.padded[t..t + 2 * m + 1];
                sequence[t * nu + ch] = window.iter().zip(&self.coefficients).map(|(u, c)| u * c).sum();
            }
        }
    }

    /// Records the command applied now (it joins the front padding).
    pub fn push_command(&mut self, command: &[f32]) {
        if !self.history.is_empty() {
            self.history.drain(..self.channels);
            self.history.extend_from_slice(command);
        }
    }

    /// Resets the history to `initial`.
    pub fn reset(&mut self, initial: &[f32]) {
        let m = self.history.len() / self.channels.max(1);
        self.history = initial.repeat(m);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classic_five_point_quadratic_coefficients() {
        // The textbook 5-point quadratic filter: (-3, 12, 17, 12, -3) / 35.
        let c = coefficients(SavitzkyGolay { window: 5, order: 2 });
        for (got, want) in c.iter().zip([-3.0, 12.0, 17.0, 12.0, -3.0]) {
            assert!((got - want / 35.0).abs() < 1e-6, "{c:?}");
        }
    }

    #[test]
    fn polynomials_of_the_filter_order_pass_unchanged() {
        let sg = SavitzkyGolay { window: 9, order: 3 };
        let poly = |t: f32| 0.5 - 0.2 * t + 0.03 * t * t - 0.001 * t * t * t;
        // History = the polynomial's past, and the last points are compared only in the
        // interior (the end padding repeats the last control).
        let history: Vec<f32> = (-4..0).map(|t| poly(t as f32)).collect();
        let mut s = Smoother::new(sg, &[0.0], 30);
        s.history = history;
        let mut seq: Vec<f32> = (0..30).map(|t| poly(t as f32)).collect();
        let original = seq.clone();
        s.apply(&mut seq);
        for t in 0..26 {
            assert!(
                (seq[t] - original[t]).abs() < 2e-5,
                "step {t}: {} vs {}",
                seq[t],
                original[t]
            );
        }
    }

    #[test]
    fn noise_is_attenuated() {
        let mut s = Smoother::new(SavitzkyGolay { window: 9, order: 2 }, &[0.0, 0.0], 40);
        let mut seq: Vec<f32> = (0..80).map(|i| if (i / 2) % 2 == 0 { 1.0 } else { -1.0 }).collect();
        let before: f32 = seq.iter().map(|u| u.abs()).sum();
        s.apply(&mut seq);
        let after: f32 = seq.iter().map(|u| u.abs()).sum();
        assert!(after < 0.3 * before, "{after} vs {before}");
        s.push_command(&[1.0, 2.0]);
        assert_eq!(&s.history[s.history.len() - 2..], &[1.0, 2.0]);
    }
}
