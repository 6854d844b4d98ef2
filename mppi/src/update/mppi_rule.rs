//! MPPI's own rule: the softmin weights as they are.

use crate::update::{UpdateRule, WeightStats};

/// Softmin (information-theoretic) weights `exp(-(S_k - min S) / lambda)`, normalised, at the
/// configured (or adapted) temperature: the controller's softmin weights, kept.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Mppi;

impl UpdateRule for Mppi {
    fn weigh(&self, _costs: &[f32], softmin: &WeightStats, _order: &mut Vec<usize>, _weights: &mut [f32]) -> f32 {
        softmin.ess
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mppi_keeps_the_softmin_weights() {
        let mut softmin = [0.25; 4];
        let stats = WeightStats {
            best: 0,
            min: 3.0,
            mean: 3.0,
            ess: 4.0,
            non_finite: 0,
            temperature: 1.0,
        };
        assert_eq!(Mppi.weigh(&[3.0; 4], &stats, &mut Vec::new(), &mut softmin), 4.0);
        assert_eq!(softmin, [0.25; 4]);
    }
}
