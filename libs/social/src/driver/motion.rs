//! The robot's move under a planned control sequence (the reference's simulator).

/// The robot's move under the optimal sequence `optimal` (time-major speed, yaw rate): the
/// position moves as the planner's unicycle under the first control (semi-implicit Euler,
/// heading `psi + omega_0 dt` first), then the heading is set to `psi + dt` times the mean of
/// the first `yaw_rates` yaw rates (the reference's simulator; 1 is the plain unicycle step).
pub fn robot_step(pose: [f64; 3], optimal: &[f32], dt: f64, yaw_rates: usize) -> [f64; 3] {
    let mean_omega = applied_yaw_rate(optimal, yaw_rates);
    let (v, omega) = (f64::from(optimal[0]), f64::from(optimal[1]));
    let psi = pose[2] + omega * dt;
    [
        pose[0] + v * psi.cos() * dt,
        pose[1] + v * psi.sin() * dt,
        pose[2] + mean_omega * dt,
    ]
}

/// The yaw rate the robot's heading follows: the mean of the first `yaw_rates` (at least one,
/// at most all) yaw rates of `optimal` (time-major speed, yaw rate).
pub fn applied_yaw_rate(optimal: &[f32], yaw_rates: usize) -> f64 {
    let n = yaw_rates.min(optimal.len() / 2).max(1);
    (0..n).map(|t| f64::from(optimal[2 * t + 1])).sum::<f64>() / n as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robot_step_moves_with_the_first_control_and_turns_by_the_mean_of_three() {
        let optimal = [1.0, 0.3, 2.0, 0.6, 2.0, 0.9, 2.0, 1.2];
        let next = robot_step([1.0, 2.0, 0.5], &optimal, 0.1, 3);
        let moved = 0.5 + 0.1 * 0.3f32 as f64;
        assert!(
            (next[0] - (1.0 + 0.1 * moved.cos())).abs() < 1e-12 && (next[1] - (2.0 + 0.1 * moved.sin())).abs() < 1e-12
        );
        let mean = (0.3f32 as f64 + 0.6f32 as f64 + 0.9f32 as f64) / 3.0;
        assert!((next[2] - (0.5 + 0.1 * mean)).abs() < 1e-12, "{next:?}");
        let plain = robot_step([0.0, 0.0, 0.0], &optimal, 0.1, 1);
        assert!((plain[2] - 0.1 * 0.3f32 as f64).abs() < 1e-9);
    }
}
