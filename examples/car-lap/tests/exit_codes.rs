//! The exit-code convention (docs/contributing.md, "Exit codes"): 0 for `--help`, 2 for a bad
//! command line, 1 for a run error, 3 for a run that did not achieve its goal.

use mppi_harness::exit::{Ran, run_binary};

/// Runs the binary with `args`: its exit code, stdout and stderr.
fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let Ran { code, stdout, stderr } = run_binary(env!("CARGO_BIN_EXE_car-lap"), args);
    (code, stdout, stderr)
}

#[test]
fn help_exits_0_and_a_bad_command_line_exits_2() {
    assert_eq!(run(&["--help"]).0, Some(0));
    let (code, _, err) = run(&["--threads", "0"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.starts_with("error: ") && err.contains("--threads"), "{err}");
    let (code, _, err) = run(&["--samples", "many"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--samples"), "{err}");
}

#[test]
fn a_run_error_exits_1() {
    // A folder inside a regular file cannot be created.
    let out = concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml/out");
    let (code, _, err) = run(&["--out", out]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.starts_with("error: ") && err.contains(out), "{err}");
}

#[test]
fn a_run_that_misses_its_goal_exits_3() {
    // One sample per solve cannot keep the car on the track for a lap.
    let (code, out, err) = run(&["--samples", "1", "--no-figure"]);
    assert_eq!(code, Some(3), "{err}");
    assert!(out.contains("achieved: no"), "{out}");
}
