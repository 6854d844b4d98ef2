//! The standard evaluation protocol on synthetic files.

use mppi_ethucy::eval::{self, Protocol, Window};
use mppi_ethucy::parse;
use mppi_predictors::{CircularOrbit, ConstantTurnRate, ConstantVelocity, Predictor};

/// Rows `frame id x y` for pedestrian `id` at the given frame indices (frame id = 10 index).
fn rows(id: usize, frames: impl IntoIterator<Item = usize>, pos: impl Fn(usize) -> [f64; 2]) -> String {
    frames
        .into_iter()
        .map(|f| {
            let p = pos(f);
            format!("{}\t{id}.0\t{}\t{}\n", f * 10, p[0], p[1])
        })
        .collect()
}

#[test]
fn windows_follow_the_protocol_on_a_hand_counted_file() {
    // 23 unique frames (0..=22), so window starts 0..=3.
    // A: every frame. B: frames 0..=19. C: frames 2..=22. D: every frame but 10 (never counts).
    let at = |_| [0.0, 0.0];
    let text = [
        rows(1, 0..=22, at),
        rows(2, 0..=19, at),
        rows(3, 2..=22, at),
        rows(4, (0..=22).filter(|&f| f != 10), at),
    ]
    .concat();
    let d = parse(&text, "hand", 0.4).unwrap();
    assert_eq!(d.frames.len(), 23);
    // start 0: A, B; start 1: A only (dropped); start 2: A, C; start 3: A, C.
    let w = eval::windows(&d, &Protocol::default());
    let expected = [
        Window {
            start: 0,
            pedestrians: vec![(0, 0), (1, 0)],
        },
        Window {
            start: 2,
            pedestrians: vec![(0, 2), (2, 0)],
        },
        Window {
            start: 3,
            pedestrians: vec![(0, 3), (2, 1)],
        },
    ];
    assert_eq!(w, expected);
    let score = eval::evaluate(&d, &w, &Protocol::default(), &ConstantVelocity::default()).unwrap();
    assert_eq!(
        (score.windows, score.pairs, score.ade, score.fde),
        (3, 6, Some(0.0), Some(0.0))
    );
    // Too few frames: no window, nothing measured.
    let short = parse(&rows(1, 0..19, at), "short", 0.4).unwrap();
    assert!(eval::windows(&short, &Protocol::default()).is_empty());
    let s = eval::evaluate(&short, &[], &Protocol::default(), &ConstantVelocity::default()).unwrap();
    assert_eq!((s.pairs, s.ade, s.fde), (0, None, None));
}

#[test]
fn constant_velocity_is_exact_on_straight_lines() {
    // Three pedestrians at constant velocity over 30 frames, with a gap in the frame ids
    // (frames 15.. are shifted by 60 ids): times follow the frame ids, so the lines stay
    // straight in time. Dyadic values and a 0.5 s step keep every operation exact.
    let frame_index = |f: usize| if f < 15 { f } else { f + 6 };
    let mut text = String::new();
    for (id, x0, y0, vx, vy) in [
        (1, 0.0, 0.0, 1.0, 0.5),
        (2, 5.0, -2.0, -0.75, 0.25),
        (3, -1.0, 3.0, 0.0, -1.25),
    ] {
        for f in 0..30 {
            let t = frame_index(f) as f64 * 0.5;
            text += &format!("{}\t{id}\t{}\t{}\n", frame_index(f) * 10, x0 + vx * t, y0 + vy * t);
        }
    }
    let d = parse(&text, "lines", 0.5).unwrap();
    assert_eq!(d.frame_interval, 10.0);
    let protocol = Protocol::default();
    let w = eval::windows(&d, &protocol);
    assert_eq!(w.len(), 11);
    for window in [1, 7] {
        let s = eval::evaluate(&d, &w, &protocol, &ConstantVelocity { window }).unwrap();
        assert_eq!(
            (s.windows, s.pairs, s.ade, s.fde),
            (11, 33, Some(0.0), Some(0.0)),
            "window {window}"
        );
    }
    let others: [Box<dyn Predictor>; 2] = [
        Box::new(ConstantTurnRate::default()),
        Box::new(CircularOrbit::default()),
    ];
    for p in &others {
        let s = eval::evaluate(&d, &w, &protocol, p.as_ref()).unwrap();
        let (ade, fde) = (s.ade.unwrap(), s.fde.unwrap());
        assert!(s.pairs == 33 && ade < 1e-4 && fde < 1e-4, "{}: {s:?}", p.name());
    }
}

#[test]
fn evaluate_files_scores_every_standard_predictor_per_file_in_order() {
    let dir = std::env::temp_dir().join(format!("ethucy-evaluate-files-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Two walkers on lines over 25 frames, and a file too short for a window.
    let lines = rows(1, 0..25, |f| [f as f64 * 0.5, 0.0]) + &rows(2, 0..25, |f| [1.0, f as f64 * 0.25]);
    let (full, short) = (dir.join("lines.txt"), dir.join("short.txt"));
    std::fs::write(&full, &lines).unwrap();
    std::fs::write(&short, rows(1, 0..3, |_| [0.0, 0.0])).unwrap();
    let protocol = Protocol::default();
    let got = eval::evaluate_files(&[&short, &full], 0.4, &protocol).unwrap();
    let data = parse(&lines, "lines", 0.4).unwrap();
    let windows = eval::windows(&data, &protocol);
    let names = eval::standard_predictors().map(|(n, _)| n);
    let expected: Vec<_> = ["short.txt", "lines.txt"]
        .iter()
        .flat_map(|&f| names.map(|n| (f, n)))
        .collect();
    let order: Vec<_> = got.iter().map(|r| (r.file.as_str(), r.predictor.as_str())).collect();
    assert_eq!(order, expected);
    for (row, (_, p)) in got[4..].iter().zip(eval::standard_predictors()) {
        assert_eq!(
            row.score,
            eval::evaluate(&data, &windows, &protocol, p.as_ref()).unwrap()
        );
        assert_eq!((row.score.windows, row.score.pairs), (6, 12));
    }
    assert!(got[..4].iter().all(|r| r.score.pairs == 0 && r.score.ade.is_none()));
    let missing = dir.join("missing.txt");
    let err = eval::evaluate_files(&[&full, &missing], 0.4, &protocol).unwrap_err();
    assert!(
        matches!(err, eval::EvalError::Load(mppi_ethucy::LoadError::Io { .. })),
        "{err}"
    );
    assert!(err.to_string().contains("missing.txt"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
