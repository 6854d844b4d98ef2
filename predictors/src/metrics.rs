//! Prediction metrics: average and final displacement error.

/// Average displacement error (mean Euclidean distance over the points) and final
/// displacement error (distance at the last point) of `predicted` against `truth`.
/// `None` when the lengths differ or are zero.
///
/// ```
/// let (ade, fde) = mppi_predictors::metrics::displacement_errors(&[[0.0, 0.0], [1.0, 0.0]], &[[0.0, 1.0], [1.0, 3.0]]).unwrap();
/// assert_eq!((ade, fde), (2.0, 3.0));
/// ```
pub fn displacement_errors(predicted: &[[f32; 2]], truth: &[[f32; 2]]) -> Option<(f64, f64)> {
    if predicted.len() != truth.len() || predicted.is_empty() {
        return None;
    }
    let dist =
        |(p, q): (&[f32; 2], &[f32; 2])| (f64::from(p[0]) - f64::from(q[0])).hypot(f64::from(p[1]) - f64::from(q[1]));
    let total: f64 = predicted.iter().zip(truth).map(dist).sum();
    let last = dist((&predicted[predicted.len() - 1], &truth[truth.len() - 1]));
    Some((total / predicted.len() as f64, last))
}
