//! The planner-side observation never returns an annotation after its time, and the ground
//! truth interpolates between annotations: on a hand-written recording and on the four
//! shared scenes.

use mppi_ethucy::ground_truth::GroundTruth;
use mppi_ethucy::observation::Observation;
use mppi_ethucy::{Dataset, load, parse};

/// A shared data file, relative to this package (tests only; the library never needs it).
macro_rules! shared {
    ($file:literal) => {
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/ethucy/", $file)
    };
}

/// Pedestrian 1 in frames 0-3 along x; 2 in frames 1 and 3 only (a gap); 3 in frame 4 only.
const HAND: &str = "0 1 0.0 0.0\n10 1 0.4 0.0\n20 1 0.8 0.0\n30 1 1.2 0.0\n\
                    10 2 5.0 1.0\n30 2 5.0 2.0\n40 3 9.0 9.0\n";

#[test]
fn observation_of_a_hand_written_recording() {
    let d = parse(HAND, "hand", 0.4).unwrap();
    let before = Observation::at(&d, -0.1, 8);
    assert!(before.frame().is_none() && before.tracks().is_empty());
    // t = 0.5: latest frame 1 (t = 0.4); pedestrians 1 (two annotations) and 2 (one).
    let o = Observation::at(&d, 0.5, 8);
    assert_eq!(o.frame(), Some(1));
    let [a, b] = o.tracks() else {
        panic!("two pedestrians expected: {o:?}")
    };
    assert_eq!(
        (a.index(), a.times(), a.positions()),
        (0, &[0.0, 0.4][..], &[[0.0, 0.0], [0.4, 0.0]][..])
    );
    assert_eq!(
        (b.index(), b.times(), b.positions()),
        (1, &[0.4][..], &[[5.0, 1.0]][..])
    );
    // t = 0.8 exactly: frame 2 is observable; pedestrian 2 is not annotated there, so unseen.
    let o = Observation::at(&d, 0.8, 2);
    assert_eq!(o.frame(), Some(2));
    assert_eq!(o.tracks().len(), 1);
    assert_eq!((o.tracks()[0].index(), o.tracks()[0].frames()), (0, &[1, 2][..]));
    let track = o.tracks()[0].track();
    assert_eq!(
        (track.id, track.times, track.validate()),
        (0, &[0.4f32, 0.8][..], Ok(2))
    );
    // Just before frame 3 nothing of frame 3 shows.
    let o = Observation::at(&d, 1.2 - 1e-9, 8);
    assert_eq!(o.frame(), Some(2));
    // Long after the end: the last frame, only pedestrian 3.
    let o = Observation::at(&d, 100.0, 8);
    assert_eq!((o.frame(), o.tracks().len(), o.tracks()[0].index()), (Some(4), 1, 2));
}

#[test]
fn ground_truth_interpolates_and_is_absent_outside_a_track() {
    let d = parse(HAND, "hand", 0.4).unwrap();
    let g = GroundTruth::new(&d);
    let close = |a: Option<[f64; 2]>, b: [f64; 2]| {
        let a = a.unwrap();
        (a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6
    };
    assert!(close(g.position(0, 0.2), [0.2, 0.0]));
    assert!(close(g.position(0, 1.2), [1.2, 0.0]));
    // Across the gap from (5, 1) at 0.4 s to (5, 2) at 1.2 s.
    assert!(close(g.position(1, 0.6), [5.0, 1.25]));
    assert_eq!(g.position(1, 0.3), None);
    assert_eq!(g.position(0, 1.3), None);
    assert_eq!(g.position(9, 0.5), None);
    let mut out = Vec::new();
    g.positions(0.4, &mut out);
    assert_eq!(out.len(), 2);
    assert!((g.nearest(0.6, [5.0, 0.25]) - 1.0).abs() < 1e-6);
    assert_eq!(g.nearest(1.6, [0.0, 0.0]), (9.0f64 * 9.0 * 2.0).sqrt());
    assert_eq!(g.nearest(5.0, [0.0, 0.0]), f64::INFINITY);
    let (who, d) = g.closest(0.4, [4.0, 1.0]).unwrap();
    assert!(who == 1 && (d - 1.0).abs() < 1e-6);
    assert_eq!(
        (g.first_seen(1), g.first_seen(2), g.first_seen(3)),
        (Some(0.4), Some(1.6), None)
    );
}

/// Checks every observation of `d` at `t`: nothing after `t`, each track the complete latest
/// history (up to `history`), exactly the pedestrians of the latest frame.
fn check_past_only(d: &Dataset, t: f64, history: usize) -> usize {
    let o = Observation::at(d, t, history);
    let latest = d.frame_times.partition_point(|&ft| ft <= t).checked_sub(1);
    assert_eq!(o.frame(), latest, "{} at {t}", d.source);
    for track in o.tracks() {
        let p = &d.pedestrians[track.index()];
        assert!(
            track.frames().iter().all(|&f| d.frame_times[f] <= t),
            "{} at {t}: a future annotation of pedestrian {}",
            d.source,
            track.index()
        );
        assert_eq!(track.frames().last().copied(), latest);
        let end = p.frames.iter().position(|&f| Some(f) == latest).unwrap() + 1;
        assert_eq!(track.frames(), &p.frames[end - history.min(end)..end]);
        assert_eq!(track.positions(), &p.positions[end - history.min(end)..end]);
    }
    let in_latest = d
        .pedestrians
        .iter()
        .filter(|p| latest.is_some_and(|l| p.frames.contains(&l)))
        .count();
    assert_eq!(o.tracks().len(), in_latest);
    o.tracks().len()
}

#[test]
fn observation_never_returns_a_future_annotation_on_the_shared_scenes() {
    for file in [
        shared!("biwi_eth.txt"),
        shared!("biwi_hotel.txt"),
        shared!("crowds_zara01.txt"),
        shared!("crowds_zara02.txt"),
    ] {
        let d = load(file, 0.4).unwrap();
        let (first, last) = (d.frame_times[0], *d.frame_times.last().unwrap());
        let mut seen = 0;
        // 300 times off the frame grid, and frame times themselves and just before them.
        for k in 0..300 {
            seen += check_past_only(&d, first - 1.0 + (last - first + 2.0) * k as f64 / 299.0, 8);
        }
        for &ft in d.frame_times.iter().step_by(37) {
            seen += check_past_only(&d, ft, 3);
            seen += check_past_only(&d, ft - 1e-9, 1);
        }
        assert!(seen > 500, "{file}: only {seen} observed tracks checked");
    }
}
