//! The short start of docs/library.md: the double integrator from (0, 0) to (5, 5) past three
//! fixed discs, built-in parts only, reaches the goal without touching a disc on every seed,
//! and its snippet stays within 15 lines.

use mppi::step_single;
use mppi_costs::{FixedObstacles, StateTracking};
use mppi_dynamics::DoubleIntegrator;

const DISCS: [[f32; 3]; 3] = [[1.2, 1.6, 0.5], [2.5, 2.5, 0.5], [3.8, 3.4, 0.5]];

/// The page's closed loop with `seed`: the final state, the smallest clearance between the
/// position and a disc's edge over the run, and the number of degenerate solves.
fn run(seed: u64) -> ([f32; 4], f32, usize) {
    let mut obstacles = FixedObstacles::new(1000.0, 0.2);
    obstacles.discs = DISCS.to_vec();
    let goal = StateTracking::to_state(vec![5.0, 5.0, 0.0, 0.0], vec![1.0, 1.0, 0.1, 0.1]).with_terminal(10.0);
    let problem = mppi::Problem::new(DoubleIntegrator).with_cost(goal);
    let mut ctrl = mppi_cpu::controller(problem.with_cost(obstacles), &[-1.0, -1.0], &[1.0, 1.0]).unwrap();
    ctrl.reseed(seed);
    let (mut x, mut clearance, mut degenerate) = ([0.0f32; 4], f32::INFINITY, 0);
    for _ in 0..120 {
        let u = ctrl.command(&x).unwrap();
        step_single(&DoubleIntegrator, &mut x, u, 0.1);
        degenerate += usize::from(ctrl.report().degenerate);
        for [cx, cy, r] in DISCS {
            clearance = clearance.min(((x[0] - cx).powi(2) + (x[1] - cy).powi(2)).sqrt() - r);
        }
    }
    (x, clearance, degenerate)
}

#[test]
fn ten_seeds_reach_the_goal_without_touching_a_disc() {
    for seed in 0..10 {
        let (x, clearance, degenerate) = run(seed);
        eprintln!("seed {seed}: final {x:?}, clearance {clearance:.3} m, {degenerate} of 120 solves degenerate");
        assert!(
            (x[0] - 5.0).hypot(x[1] - 5.0) < 0.2,
            "seed {seed} missed the goal: {x:?}"
        );
        assert!(x[2].hypot(x[3]) < 0.2, "seed {seed} not at rest: {x:?}");
        assert!(clearance > 0.0, "seed {seed} touched a disc (clearance {clearance})");
    }
}

#[test]
fn the_short_start_snippet_is_at_most_15_lines() {
    let page = include_str!("../../docs/library.md");
    let start = page.find("```rust\n").expect("a rust snippet") + "```rust\n".len();
    let snippet = &page[start..start + page[start..].find("```").unwrap()];
    let lines = snippet
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with("//"))
        .count();
    assert!(lines <= 15, "{lines} lines:\n{snippet}");
    // The same disc list as this test's.
    assert!(
        snippet.contains("[[1.2, 1.6, 0.5], [2.5, 2.5, 0.5], [3.8, 3.4, 0.5]]"),
        "{snippet}"
    );
    assert!(snippet.contains("mppi_cpu::controller") && snippet.contains("FixedObstacles"));
}
