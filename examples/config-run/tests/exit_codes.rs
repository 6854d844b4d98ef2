//! The exit-code convention (docs/contributing.md, "Exit codes"): 0 for `--help`, 2 for a bad
//! command line, 1 for a run error, 3 for a run whose check fails.

use mppi_harness::exit::{Ran, run_binary};
use std::path::PathBuf;

/// Runs the binary with `args`: its exit code, stdout and stderr.
fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let Ran { code, stdout, stderr } = run_binary(env!("CARGO_BIN_EXE_config-run"), args);
    (code, stdout, stderr)
}

/// The shipped unicycle file with `from` replaced by `to`, written to a file of its own.
fn variant(name: &str, from: &str, to: &str) -> PathBuf {
    let shipped = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("configs/unicycle_obstacles.toml");
    let text = std::fs::read_to_string(shipped).unwrap();
    assert!(text.contains(from), "{from:?} is not in the shipped file");
    let path = std::env::temp_dir().join(format!("config-run-exit-{}-{name}.toml", std::process::id()));
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path
}

#[test]
fn help_exits_0_and_a_bad_command_line_exits_2() {
    let (code, out, _) = run(&["--help"]);
    assert_eq!(code, Some(0));
    assert!(out.contains("--every"), "{out}");
    let (code, _, err) = run(&["--every", "-1"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.starts_with("error: ") && err.contains("--every"), "{err}");
}

#[test]
fn a_run_error_exits_1() {
    let missing = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/no-such-file.toml");
    let (code, _, err) = run(&[missing]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.starts_with("error: ") && err.contains(missing), "{err}");
    let bad = variant("bad", "steps = 200", "steps = \"many\"");
    let (code, _, err) = run(&[bad.to_str().unwrap()]);
    std::fs::remove_file(&bad).unwrap();
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains(&bad.display().to_string()) && err.contains("steps"),
        "{err}"
    );
}

#[test]
fn a_failed_check_exits_3() {
    // Two steps cannot reach a goal 10 m away.
    let short = variant("short", "steps = 200", "steps = 2");
    let (code, out, err) = run(&["--every", "0", short.to_str().unwrap()]);
    std::fs::remove_file(&short).unwrap();
    assert_eq!(code, Some(3), "{err}");
    assert!(out.contains("achieved: no (goal not reached)"), "{out}");
}
