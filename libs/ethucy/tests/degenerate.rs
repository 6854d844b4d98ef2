//! Degenerate inputs are errors naming the file and line, never a silent success: positions
//! that overflow f32, scenarios too short to measure, evaluations without a complete window;
//! and inputs the fuzzer found finish.

use mppi_ethucy::eval::{self, Protocol};
use mppi_ethucy::scenarios::{MIN_DISTANCE, ScenarioKind, ScenarioPlan, SceneGeometry, scenarios};
use mppi_ethucy::{LoadError, parse};
use mppi_predictors::ConstantVelocity;

/// One pedestrian walking straight along x for `frames` frames, frame ids 10 apart.
fn one_walker(frames: usize) -> String {
    (0..frames)
        .map(|f| format!("{}\t1\t{}\t2.0\n", f * 10, 0.5 * f as f64))
        .collect()
}

#[test]
fn a_position_that_overflows_f32_is_an_error_naming_its_line() {
    let text = format!("{}100\t1\t1e39\t0.0\n", one_walker(3));
    match parse(&text, "huge.txt", 0.4).unwrap_err() {
        e @ LoadError::OutOfRange {
            line: 4, column: "x", ..
        } => {
            assert!(e.to_string().starts_with("huge.txt:4: x overflows f32"), "{e}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_single_pedestrian_gives_no_zero_length_scenarios() {
    let data = parse(&one_walker(200), "one.txt", 0.4).unwrap();
    let geometry = SceneGeometry::estimate(&data).unwrap();
    let plan = ScenarioPlan {
        windows: 2,
        ..ScenarioPlan::default()
    };
    // Across the flow, one straight walker spans no width.
    let short = scenarios(&data, &geometry, ScenarioKind::Crossing, &plan).unwrap_err();
    assert!(short.distance < MIN_DISTANCE, "{short}");
    assert!(
        short.to_string().contains("crossing scenarios would be 0.00 m long"),
        "{short}"
    );
    // Along it, the walk is long enough.
    let along = scenarios(&data, &geometry, ScenarioKind::Along, &plan).unwrap();
    assert!(along.scenarios.iter().all(|s| s.distance() >= MIN_DISTANCE));
}

#[test]
fn an_evaluation_without_a_complete_window_measures_nothing() {
    let data = parse(&one_walker(30), "one.txt", 0.4).unwrap();
    let protocol = Protocol::default();
    // Windows need two pedestrians.
    let windows = eval::windows(&data, &protocol);
    assert!(windows.is_empty());
    let score = eval::evaluate(&data, &windows, &protocol, &ConstantVelocity::default()).unwrap();
    assert_eq!((score.pairs, score.ade, score.fde), (0, None, None));
}

/// Fuzzer find (`ethucy_parser`): frame ids from 0.2 to 2e69 make a recording of ~1e69 s,
/// and the search for a free start stepped through it one frame at a time.
#[test]
fn frame_ids_spanning_far_more_than_the_frames_finish() {
    let text = "1\x0b1\x0b3 1\x0b\n2222222222222222222222222222222222222222222222222222222222222222222223\x0b1\x0b1 0\n\
                22\x0b2\x0b1 1\n.2\x0b\x0b1\x0b1 5\n";
    let data = parse(text, "fuzz-timeout", 0.4).unwrap();
    let geometry = SceneGeometry::estimate(&data).unwrap();
    let plan = ScenarioPlan {
        windows: 2,
        ..ScenarioPlan::default()
    };
    for kind in [ScenarioKind::Crossing, ScenarioKind::Along] {
        if let Ok(set) = scenarios(&data, &geometry, kind, &plan) {
            assert_eq!(set.scenarios.len() + set.skipped, 2);
        }
    }
}
