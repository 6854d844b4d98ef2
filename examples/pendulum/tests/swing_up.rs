//! The swing-up task on fixed seeds.

use mppi::SerialBackend;
use mppi_cpu::RayonBackend;
use mppi_problems::pendulum::{HOLD_TIME, RAIL, SwingUp, UPRIGHT_TOLERANCE, run_swing_up};
use pendulum::figures::plot_swing_up;

#[test]
fn default_run_swings_up_and_holds_the_pole() {
    let run = run_swing_up(&SwingUp::default(), SerialBackend::default()).unwrap();
    let t = run.achieved_at.expect("pole held upright for 2 s");
    assert!(!run.left_rail);
    assert!(run.states.iter().all(|s| s[0].abs() <= RAIL));
    // Check the claim from the trace itself: the 2 s before `t` are all upright.
    let dt = run.dt;
    let end = (t / dt).round() as usize;
    let start = end - (HOLD_TIME / dt).round() as usize;
    assert!(run.states[start..=end].iter().all(|s| s[2].abs() < UPRIGHT_TOLERANCE));
    // It starts hanging, so it had to swing.
    assert!(run.states[0][2].abs() > 3.0);
    // And it keeps the pole up to the end of the 8 s.
    assert!(run.states.last().unwrap()[2].abs() < UPRIGHT_TOLERANCE);
}

#[test]
fn other_seeds_also_succeed_and_threads_do_not_change_the_run() {
    for seed in [2, 3, 4, 5] {
        let mut settings = SwingUp::default();
        settings.mppi.seed = seed;
        settings.stop_when_achieved = true;
        let serial = run_swing_up(&settings, SerialBackend::new(100)).unwrap();
        assert!(serial.achieved_at.is_some(), "seed {seed}");
        if seed == 2 {
            let parallel = run_swing_up(&settings, RayonBackend::new(2, 64).unwrap()).unwrap();
            assert_eq!(serial.states, parallel.states);
        }
    }
}

/// The angles of `states` (wrapped to `(-pi, pi]`) unwrapped: a step of more than pi is a
/// wrap, exact while the pole turns less than half a turn per control step.
fn unwrapped(states: &[[f32; 4]]) -> Vec<f32> {
    let mut turns = 0.0;
    let mut angles = vec![states[0][2]];
    for w in states.windows(2) {
        let step = w[1][2] - w[0][2];
        turns -= std::f32::consts::TAU * (step / std::f32::consts::TAU).round();
        angles.push(w[1][2] + turns);
    }
    angles
}

/// From a 0.3 rad tilt at rest, the example's settings hold the pole within the upright band
/// for the whole 8 s on 5 seeds, never turning over (a turn would count as upright wrapped).
#[test]
fn a_tilted_pole_stays_within_the_band_on_five_seeds() {
    for seed in 1..=5 {
        let mut settings = SwingUp {
            start: [0.0, 0.0, UPRIGHT_TOLERANCE, 0.0],
            ..SwingUp::default()
        };
        settings.mppi.seed = seed;
        let run = run_swing_up(&settings, SerialBackend::default()).unwrap();
        let worst = unwrapped(&run.states).iter().fold(0.0f32, |m, a| m.max(a.abs()));
        assert!(worst <= UPRIGHT_TOLERANCE, "seed {seed}: |theta| reached {worst}");
        assert!(!run.left_rail, "seed {seed}");
    }
}

#[test]
fn figure_is_written() {
    let settings = SwingUp {
        duration: 0.5,
        ..SwingUp::default()
    };
    let run = run_swing_up(&settings, SerialBackend::default()).unwrap();
    assert_eq!(run.achieved_at, None);
    let dir = std::env::temp_dir().join(format!("pendulum-figure-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let files = plot_swing_up(&run, &dir.join("swing_up")).unwrap();
    for f in &files {
        assert!(std::fs::metadata(f).unwrap().len() > 1000, "{}", f.display());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
