//! The binary's lists and counts are checked before any episode, and its merge reads shard
//! files with a bound.

use std::process::{Command, Output};

/// Runs the binary with `args`; it must fail. Returns stderr.
fn fails(args: &[&str]) -> String {
    let Output { status, stderr, .. } = Command::new(env!("CARGO_BIN_EXE_safety-filter"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&stderr).into_owned();
    assert!(!status.success(), "{args:?} succeeded: {stderr}");
    stderr
}

#[test]
fn duplicated_list_items_and_zero_strides_are_errors() {
    // Refused before any episode (the defaults would run 300 scenes per variant).
    let err = fails(&["--methods", "vanilla,pgif,vanilla"]);
    assert!(err.contains("--methods: `vanilla` is given twice"), "{err}");
    let err = fails(&["--modes", "filtered,filtered"]);
    assert!(err.contains("--modes: `filtered` is given twice"), "{err}");
    let err = fails(&["--record", "easy:0:0", "--record-stride", "0"]);
    assert!(err.contains("--record-stride") && err.contains("zero"), "{err}");
    let err = fails(&["--record-stride", "4"]);
    assert!(err.contains("--record-stride") && err.contains("--record"), "{err}");
    let err = fails(&["--no-figures", "--figure-seed", "3"]);
    assert!(err.contains("--figure-seed") && err.contains("--no-figures"), "{err}");
}

#[test]
fn the_merge_reads_shard_files_with_a_bound() {
    let err = fails(&["merge", "/dev/zero"]);
    assert!(err.contains("/dev/zero: larger than the"), "{err}");
}
