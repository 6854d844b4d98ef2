//! The exit-code convention (docs/contributing.md, "Exit codes"): 0 for `--help`, 2 for a bad
//! command line, 1 for a run error.

use mppi_harness::exit::{Ran, run_binary};

/// Runs the binary with `args`: its exit code, stdout and stderr.
fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let Ran { code, stdout, stderr } = run_binary(env!("CARGO_BIN_EXE_sampling-study"), args);
    (code, stdout, stderr)
}

#[test]
fn help_exits_0_and_a_bad_command_line_exits_2() {
    assert_eq!(run(&["--help"]).0, Some(0));
    let (code, _, err) = run(&["--runs", "0"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.starts_with("error: ") && err.contains("--runs"), "{err}");
}

#[test]
fn a_run_error_exits_1() {
    let dir = std::env::temp_dir().join(format!("sampling-study-exit-{}", std::process::id()));
    let missing = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/no-such-factors.toml");
    let (code, _, err) = run(&["--out", dir.to_str().unwrap(), "--factors", missing]);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(code, Some(1), "{err}");
    assert!(err.starts_with("error: ") && err.contains(missing), "{err}");
}
