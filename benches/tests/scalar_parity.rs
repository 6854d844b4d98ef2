//! The optimised solve computes the same numbers as the plain scalar one.

use mppi::{SerialBackend, SolveContext};
use mppi_benches::{paper_controller, scalar};

#[test]
fn rollout_costs_match_the_scalar_baseline() {
    let (mut controller, agents) = paper_controller(512, 40, 7, SerialBackend::default());
    let config = controller.config().clone();
    let state = [0.0f32, 0.0, 0.0];
    let mut nominal = controller.nominal().to_vec();
    let mut scalar_costs = vec![0.0; config.samples];
    for solve_index in 0..3 {
        let before = controller.nominal().to_vec();
        let report = controller
            .solve(&SolveContext::new(0.0, &state).with_agents(&agents))
            .unwrap();
        let best = report.best_rollout;
        scalar::solve(&config, state, &mut nominal, solve_index, &agents, &mut scalar_costs);
        let ours = controller.rollout_costs();
        // Errors of 3e-7 in exp/sin/cos grow through 39 integration steps and the 1e6 weight.
        for (k, (a, b)) in ours.iter().zip(&scalar_costs).enumerate() {
            assert!(
                (a - b).abs() <= 1e-4 * b.abs().max(1.0),
                "solve {solve_index} rollout {k}: {a} vs {b}"
            );
        }
        let scalar_best = scalar_costs.iter().copied().fold(f32::INFINITY, f32::min);
        assert!(
            (scalar_costs[best] - scalar_best).abs() <= 1e-4 * scalar_best,
            "best rollouts tie"
        );
        for (a, b) in controller.nominal().iter().zip(&nominal) {
            assert!((a - b).abs() < 1e-3, "updated nominals differ: {a} vs {b}");
        }
        nominal.copy_from_slice(controller.nominal());
        assert_ne!(before, nominal);
    }
}
