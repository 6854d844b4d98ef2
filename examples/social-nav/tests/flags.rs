//! The binaries' flags and inputs are checked before any work, or the run fails naming them:
//! zero counts, options that need another, a figure step past the episode, and files read
//! with a bound (the viewer's recording, every merge's shard files), and a merge of a shard
//! with a non-finite value fails naming the file and the record.

use std::path::PathBuf;
use std::process::{Command, Output};

/// A fresh folder of this test process.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("social-nav-flags-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `binary` with `args`; its status must be a failure. Returns stderr.
fn fails(binary: &str, args: &[&str]) -> String {
    let Output { status, stderr, .. } = Command::new(binary).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&stderr).into_owned();
    assert!(!status.success(), "{args:?} succeeded: {stderr}");
    stderr
}

const SOCIAL_NAV: &str = env!("CARGO_BIN_EXE_social-nav");
const ABLATION: &str = env!("CARGO_BIN_EXE_ablation");
const VIEWER: &str = env!("CARGO_BIN_EXE_viewer");

#[test]
fn a_record_stride_of_zero_is_an_error() {
    let err = fails(SOCIAL_NAV, &["--record", "easy:0:0", "--record-stride", "0"]);
    assert!(err.contains("--record-stride") && err.contains("zero"), "{err}");
}

#[test]
fn options_that_would_do_nothing_are_errors() {
    let err = fails(SOCIAL_NAV, &["--no-figures", "--figure-step", "5"]);
    assert!(err.contains("--figure-step") && err.contains("--no-figures"), "{err}");
    let err = fails(SOCIAL_NAV, &["--shard", "0/2", "--figure-seed", "3"]);
    assert!(err.contains("--figure-seed") && err.contains("--shard"), "{err}");
    let err = fails(SOCIAL_NAV, &["--record-stride", "4"]);
    assert!(err.contains("--record-stride") && err.contains("--record"), "{err}");
    let err = fails(ABLATION, &["--no-figures", "--compare", "pgif,vanilla-fair"]);
    assert!(err.contains("--compare") && err.contains("--no-figures"), "{err}");
}

#[test]
fn a_figure_step_past_the_episode_is_an_error_not_a_missing_figure() {
    let dir = scratch("figure-step");
    let out = dir.to_str().unwrap();
    let run = ["--seeds", "1", "--levels", "easy", "--threads", "1", "--out", out];
    let err = fails(SOCIAL_NAV, &[&run[..], &["--figure-step", "100000"]].concat());
    assert!(
        err.contains("--figure-step 100000: the pgif episode ended after"),
        "{err}"
    );
    assert!(!dir.join("fig1_pgif_planning_step.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_viewer_reads_its_recording_with_a_bound_and_checks_its_options() {
    let dir = scratch("viewer");
    let page = dir.join("page.html");
    let page = page.to_str().unwrap();
    let err = fails(VIEWER, &["/dev/zero", "--out", page]);
    assert!(err.contains("/dev/zero: larger than the"), "{err}");
    let bad = dir.join("bad.json");
    std::fs::write(&bad, "{\"format\": 1}").unwrap();
    let err = fails(VIEWER, &[bad.to_str().unwrap(), "--out", page]);
    assert!(
        err.contains("bad.json: not a step recording") && err.contains("line 1"),
        "{err}"
    );
    let err = fails(VIEWER, &["x.json", "--out", page, "--every", "2"]);
    assert!(err.contains("--animation"), "{err}");
    let err = fails(
        VIEWER,
        &["x.json", "--out", page, "--animation", "a.png", "--every", "0"],
    );
    assert!(err.contains("--every") && err.contains("zero"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn merges_read_shard_files_with_a_bound() {
    for binary in [SOCIAL_NAV, ABLATION] {
        let err = fails(binary, &["merge", "/dev/zero"]);
        assert!(err.contains("/dev/zero: larger than the"), "{binary}: {err}");
        let err = fails(binary, &["merge", "no/such/shard.toml"]);
        assert!(err.contains("no/such/shard.toml: "), "{binary}: {err}");
    }
}

#[test]
fn a_merge_of_a_shard_with_a_nan_fails_naming_the_file_and_the_record() {
    use mppi_social::config::BenchmarkConfig;
    use mppi_social::scenario::Level;
    use mppi_social::shard::{Shard, ShardFile, ShardOutput};

    let dir = scratch("merge-nan");
    let config = BenchmarkConfig::paper();
    let plan = mppi_social::testing::plan(Level::Easy, &[0]);
    let mut records: Vec<_> = config
        .methods
        .iter()
        .map(|m| mppi_social::testing::record(&m.name, Level::Easy, 0, 0))
        .collect();
    records[1].result.path_length = f64::NAN;
    let file = ShardOutput::new(&config, &plan, Shard::new(0, 1).unwrap(), records)
        .write(&dir)
        .unwrap();
    let out = dir.join("merged");
    let err = fails(
        SOCIAL_NAV,
        &["merge", file.to_str().unwrap(), "--out", out.to_str().unwrap()],
    );
    let expected = format!(
        "error: merge: {} (shard 0/1): episode pgif easy:0:0: result.path_length = NaN: must be finite",
        file.display()
    );
    assert!(err.contains(&expected), "{err}");
    assert!(!out.exists(), "nothing written");
    std::fs::remove_dir_all(&dir).unwrap();
}
