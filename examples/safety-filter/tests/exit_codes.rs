//! The exit-code convention (docs/contributing.md, "Exit codes"): 0 for `--help`, 2 for a bad
//! command line (clap's or found after parsing), 1 for a run error; every case fails before
//! any episode.

use mppi_harness::exit::run_binary;

/// Runs the binary with `args`: its exit code and stderr.
fn run(args: &[&str]) -> (Option<i32>, String) {
    let ran = run_binary(env!("CARGO_BIN_EXE_safety-filter"), args);
    (ran.code, ran.stderr)
}

/// The binary with `args` exits with `code`, printing `error: ...` that contains `message`.
fn exits(code: i32, args: &[&str], message: &str) {
    let (got, err) = run(args);
    assert_eq!(got, Some(code), "{args:?}: {err}");
    assert!(err.starts_with("error: ") && err.contains(message), "{args:?}: {err}");
}

#[test]
fn help_exits_0_and_a_bad_command_line_exits_2() {
    assert_eq!(run(&["--help"]).0, Some(0));
    exits(2, &["--modes", "sideways"], "--modes");
    exits(
        2,
        &["--set", "alpha", "--print-filter-config"],
        "--set alpha: expected FIELD=VALUE",
    );
    exits(2, &["--methods", "pgif,pgif"], "--methods: `pgif` is given twice");
    exits(2, &["--noise-seeds", "1001"], "--noise-seeds 1001");
}

#[test]
fn a_run_error_exits_1() {
    let missing = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/no-such-filter.toml");
    exits(1, &["--filter-config", missing, "--print-filter-config"], missing);
}
