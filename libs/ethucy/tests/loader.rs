//! The loader on small hand-written files (well-formed and each malformed case), and on the
//! four shared ETH/UCY files.

use std::path::PathBuf;

use mppi_ethucy::{LoadError, eval, load};

/// Writes `text` to a fresh file in a per-test temporary folder.
fn write(name: &str, text: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ethucy-loader-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.txt"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn well_formed_files_load_into_timestamped_tracks() {
    // Tabs, spaces, float and integer ids, CRLF, blank lines, rows out of order.
    let text = b"780.0\t1.0\t8.46\t3.59\r\n790  1  9.57 3.79\n\n800\t2.0\t13.64\t5.8\n780\t2\t1e1\t-0.5\n800\t1\t10.67\t3.99\n";
    let path = write("good", text);
    let d = load(&path, 0.4).unwrap();
    assert_eq!(d.source, path.display().to_string());
    assert_eq!(
        (d.rows, d.frames, d.frame_interval),
        (5, vec![780.0, 790.0, 800.0], 10.0)
    );
    assert_eq!(d.frame_times, [0.0, 0.4, 0.8]);
    assert_eq!(d.pedestrians.len(), 2);
    let (a, b) = (&d.pedestrians[0], &d.pedestrians[1]);
    assert_eq!(
        (a.id, &a.frames[..], &a.times[..]),
        (1.0, &[0, 1, 2][..], &[0.0f32, 0.4, 0.8][..])
    );
    assert_eq!(a.positions, [[8.46, 3.59], [9.57, 3.79], [10.67, 3.99]]);
    assert_eq!((b.id, &b.frames[..]), (2.0, &[0, 2][..]));
    assert_eq!(b.positions, [[10.0, -0.5], [13.64, 5.8]]);
    let track = b.track(1, 0..2);
    assert_eq!((track.id, track.validate()), (1, Ok(2)));
    // The physical ETH step.
    let d = load(&path, 0.667).unwrap();
    assert_eq!(d.pedestrians[0].times, [0.0, 0.667, 1.334]);
}

/// Loads `text` and checks that the error names the file and `line`.
fn fails(name: &str, text: &[u8], line: usize) -> LoadError {
    let path = write(name, text);
    let err = load(&path, 0.4).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.starts_with(&format!("{}:{line}:", path.display())),
        "{name}: message {msg:?} does not name {}:{line}",
        path.display()
    );
    err
}

#[test]
fn malformed_rows_name_file_and_line() {
    let good = "0\t1\t0.0\t0.0\n";
    let e = fails("three_columns", format!("{good}\n10\t1\t0.5\n").as_bytes(), 3);
    assert!(matches!(e, LoadError::Columns { line: 3, found: 3, .. }), "{e:?}");
    let e = fails("five_columns", format!("{good}10 1 0.5 0.5 9\n").as_bytes(), 2);
    assert!(matches!(e, LoadError::Columns { line: 2, found: 5, .. }), "{e:?}");
    let e = fails("not_number", format!("{good}10\t1\t0.5\tabc\n").as_bytes(), 2);
    assert!(
        matches!(&e, LoadError::NotNumber { line: 2, column: "y", text, .. } if text == "abc"),
        "{e:?}"
    );
    let e = fails("bad_frame", b"ten\t1\t0.5\t0.5\n", 1);
    assert!(
        matches!(
            e,
            LoadError::NotNumber {
                line: 1,
                column: "frame",
                ..
            }
        ),
        "{e:?}"
    );
    let e = fails("nan", format!("{good}10\t1\tNaN\t0.0\n").as_bytes(), 2);
    assert!(
        matches!(
            e,
            LoadError::NotFinite {
                line: 2,
                column: "x",
                ..
            }
        ),
        "{e:?}"
    );
    let e = fails("inf", format!("{good}10\t1\t0.5\t-inf\n").as_bytes(), 2);
    assert!(
        matches!(
            e,
            LoadError::NotFinite {
                line: 2,
                column: "y",
                ..
            }
        ),
        "{e:?}"
    );
    let e = fails("inf_id", format!("{good}10\tinf\t0.5\t0.5\n").as_bytes(), 2);
    assert!(
        matches!(
            e,
            LoadError::NotFinite {
                line: 2,
                column: "id",
                ..
            }
        ),
        "{e:?}"
    );
    let e = fails(
        "duplicate",
        format!("{good}10\t1\t0.5\t0.5\n0.0\t1.0\t9\t9\n").as_bytes(),
        3,
    );
    assert!(
        matches!(
            e,
            LoadError::Duplicate {
                line: 3,
                first_line: 1,
                frame: 0.0,
                id: 1.0,
                ..
            }
        ),
        "{e:?}"
    );
    let e = fails("utf8", b"0\t1\t0.0\t0.0\n10\t1\t\xff\t0.0\n", 2);
    assert!(matches!(e, LoadError::Utf8 { line: 2, .. }), "{e:?}");
}

#[test]
fn empty_missing_and_bad_step_are_errors() {
    let path = write("empty", b"\n  \n");
    assert!(matches!(load(&path, 0.4), Err(LoadError::Empty { .. })));
    let missing = path.with_file_name("no_such_file.txt");
    let e = load(&missing, 0.4).unwrap_err();
    assert!(
        matches!(e, LoadError::Io { .. }) && e.to_string().contains("no_such_file.txt"),
        "{e}"
    );
    let good = write("step", b"0 1 0 0\n");
    for step in [0.0, -0.4, f64::NAN, f64::INFINITY] {
        assert!(matches!(load(&good, step), Err(LoadError::FrameStep { .. })), "{step}");
    }
}

/// A shared data file, relative to this package (tests only; the library never needs it).
macro_rules! shared {
    ($file:literal) => {
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/ethucy/", $file)
    };
}

#[test]
fn shared_files_match_the_data_readme() {
    // (file, rows, pedestrians from the README table; kept windows and pairs of the standard
    // protocol, cross-checked with an independent numpy implementation).
    let files = [
        (shared!("biwi_eth.txt"), 5492, 360, 70, 181),
        (shared!("biwi_hotel.txt"), 6543, 389, 301, 1053),
        (shared!("crowds_zara01.txt"), 5153, 148, 602, 2253),
        (shared!("crowds_zara02.txt"), 9722, 204, 921, 5833),
    ];
    let protocol = eval::Protocol::default();
    for (file, rows, peds, windows, pairs) in files {
        let d = load(file, 0.4).unwrap();
        assert_eq!(
            (d.rows, d.pedestrians.len(), d.frame_interval),
            (rows, peds, 10.0),
            "{file}"
        );
        let w = eval::windows(&d, &protocol);
        assert_eq!(w.len(), windows, "{file}");
        assert_eq!(w.iter().map(|w| w.pedestrians.len()).sum::<usize>(), pairs, "{file}");
    }
}
