//! The fair metrics' formulas on hand-made traces and contacts.

use mppi_social::cli::RecordTarget;
use mppi_social::driver::metrics::{Contact, EpisodeMetrics, FairStats, MetricsMeter, PassiveCounts};
use mppi_social::driver::passive::{PassiveStats, SetVerdict};
use mppi_social::driver::{EpisodeResult, Outcome};
use mppi_social::scenario::Level;

fn contact(robot_velocity: [f64; 2], pedestrian_velocity: [f64; 2], seen_for: f64) -> Contact {
    Contact {
        pedestrian: 0,
        time: 3.0,
        seen_for,
        robot_speed: robot_velocity[0].hypot(robot_velocity[1]),
        robot_velocity,
        pedestrian_velocity,
        // The pedestrian 0.5 m ahead (+x) of the robot.
        offset: [0.5, 0.0],
        passive: None,
    }
}

#[test]
fn fault_rules_by_hand() {
    // Robot at 1 m/s into a pedestrian walking away at 0.5 m/s: closing 1 > -0.5, at fault.
    let chase = contact([1.0, 0.0], [0.5, 0.0], 5.0);
    assert!(chase.at_fault_by_speed() && chase.at_fault_by_velocity() && chase.at_fault());
    // Robot at 0.5 m/s, pedestrian at 1 m/s towards it: 0.5 < 1, not at fault by velocity,
    // at fault by speed; the headline takes the stricter: not at fault.
    let head_on = contact([0.5, 0.0], [-1.0, 0.0], 5.0);
    assert!(head_on.at_fault_by_speed() && !head_on.at_fault_by_velocity() && !head_on.at_fault());
    // Crawling at 0.08 m/s into a standing pedestrian: at fault by velocity only.
    let crawl = contact([0.08, 0.0], [0.0, 0.0], 5.0);
    assert!(!crawl.at_fault_by_speed() && crawl.at_fault_by_velocity() && !crawl.at_fault());
    // Moving sideways (no component towards the pedestrian) at 1 m/s while it stands: 0 > 0
    // is false.
    let sideways = contact([0.0, 1.0], [0.0, 0.0], 5.0);
    assert!(sideways.at_fault_by_speed() && !sideways.at_fault_by_velocity());
    assert!(contact([1.0, 0.0], [0.0, 0.0], 0.9).just_seen());
    assert!(!contact([1.0, 0.0], [0.0, 0.0], 1.0).just_seen());
}

#[test]
fn clearance_freezing_and_stopping_by_hand() {
    let mut m = MetricsMeter::new(0.1, 0.55);
    // (speed, goal distance, nearest centre distance) per step; clearances 0.15, 0.45, none,
    // 1.45.
    for (speed, goal, nearest) in [
        (1.0, 5.0, 0.7),
        (0.01, 5.0, 1.0),
        (0.01, 0.5, f64::INFINITY),
        (0.0, 3.0, 2.0),
    ] {
        m.step(speed, goal, nearest);
    }
    let r = m.finish();
    assert_eq!((r.clearance_under_0_2, r.clearance_under_0_65), (0.25, 0.5));
    assert!((r.min_clearance.unwrap() - 0.15).abs() < 1e-12);
    // Steps 2 and 4 are slow and far from the goal; step 3 is slow but within 1 m of it.
    assert_eq!(r.freezing, 0.5);
    assert!(!r.stopped_at_end && r.contact.is_none());
    // 2 s at dt 0.1 is 20 steps: 19 still steps after a move are not enough, 20 are.
    let mut m = MetricsMeter::new(0.1, 0.55);
    m.step(1.0, 5.0, f64::INFINITY);
    for _ in 0..19 {
        m.step(0.0, 5.0, f64::INFINITY);
    }
    assert!(!m.clone().finish().stopped_at_end);
    m.step(0.04, 5.0, f64::INFINITY);
    let r = m.finish();
    assert!(r.stopped_at_end && r.min_clearance.is_none());
    assert_eq!(r.freezing, 20.0 / 21.0);
    assert_eq!(
        EpisodeMetrics::default().csv_cells(),
        "0,0,0,0,,0.000000,0.000000,0.000000,0,0,0,0,0,0"
    );
    // With the passive-safety stage: a moving contact outside the set, 3 slowed steps, 1 stop.
    let staged = EpisodeMetrics {
        contact: Some(Contact {
            passive: Some(SetVerdict::Outside),
            ..contact([1.0, 0.0], [0.0, 0.0], 5.0)
        }),
        passive: Some(PassiveStats { slowed: 3, stopped: 1 }),
        ..EpisodeMetrics::default()
    };
    assert!(staged.csv_cells().ends_with(",0,1,0,3,1"), "{}", staged.csv_cells());
    // A contact at rest is counted in none of the three.
    let resting = EpisodeMetrics {
        contact: Some(Contact {
            passive: Some(SetVerdict::Inside),
            ..contact([0.0, 0.0], [1.0, 0.0], 5.0)
        }),
        passive: Some(PassiveStats::default()),
        ..EpisodeMetrics::default()
    };
    assert!(resting.csv_cells().ends_with(",0,0,0,0,0"), "{}", resting.csv_cells());
    // Over a group: the episodes without the stage are left out; none ran it, no counts.
    let counts = PassiveCounts::of([&staged, &resting, &EpisodeMetrics::default()].into_iter());
    let expected = PassiveCounts {
        episodes: 2,
        moving_outside_set: 1,
        slowed_steps: 3,
        stopped_steps: 1,
        ..PassiveCounts::default()
    };
    assert_eq!(counts, Some(expected));
    assert_eq!(PassiveCounts::of([&EpisodeMetrics::default()].into_iter()), None);
}

fn result(outcome: Outcome, metrics: EpisodeMetrics) -> EpisodeResult {
    EpisodeResult {
        outcome,
        steps: 10,
        path_length: 1.0,
        min_distance: 1.0,
        step_ms: vec![1.0],
        failed_solves: 0,
        yaw_rate_change: 0.0,
        weight_scale_mean: 1.0,
        metrics,
    }
}

#[test]
fn group_statistics_by_hand() {
    let hit = |c: Contact| EpisodeMetrics {
        contact: Some(c),
        min_clearance: Some(-0.1),
        clearance_under_0_2: 0.5,
        clearance_under_0_65: 1.0,
        ..EpisodeMetrics::default()
    };
    let stopped = EpisodeMetrics {
        stopped_at_end: true,
        freezing: 0.8,
        ..EpisodeMetrics::default()
    };
    let rs = [
        result(Outcome::Collision, hit(contact([1.0, 0.0], [0.0, 0.0], 0.5))),
        result(Outcome::Collision, hit(contact([0.5, 0.0], [-1.0, 0.0], 5.0))),
        result(Outcome::Timeout, stopped),
        result(Outcome::Timeout, EpisodeMetrics::default()),
    ];
    let refs: Vec<&EpisodeResult> = rs.iter().collect();
    let s = FairStats::of(&refs);
    assert_eq!(
        (s.at_fault_rate, s.at_fault_speed_rate, s.at_fault_velocity_rate),
        (0.25, 0.5, 0.25)
    );
    assert_eq!(s.just_seen_rate, 0.25);
    assert_eq!((s.clearance_under_0_2_mean, s.clearance_under_0_65_mean), (0.25, 0.5));
    assert_eq!((s.min_clearance_mean, s.min_clearance_min), (Some(-0.1), Some(-0.1)));
    assert_eq!(s.passive, None);
    assert_eq!(s.freezing_mean, 0.2);
    assert_eq!((s.timeout_stopped_rate, s.timeout_moving_rate), (0.25, 0.25));
    assert_eq!(
        s.cells(),
        "25 (50 / 25) | 25 | 25.0 / 50.0 | -0.10 / -0.10 | 20.0 | 25 / 25"
    );
}

#[test]
fn record_targets_parse() {
    let t: RecordTarget = "hard:12:3".parse().unwrap();
    assert_eq!(
        t,
        RecordTarget {
            level: Level::Hard,
            seed: 12,
            repeat: 3
        }
    );
    assert_eq!(t.file_name("pgif+cbf"), "record_pgif_cbf_hard_12_3.json");
    for bad in ["hard:12", "hardest:1:0", "hard:x:0", "hard:1:0:0"] {
        let err = bad.parse::<RecordTarget>().unwrap_err();
        assert!(err.contains(bad), "{err}");
    }
}
