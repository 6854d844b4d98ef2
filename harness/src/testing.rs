//! What the runners' tests share: a runner's binary run whole, in two shards and merged (the
//! CLI's `--shard` and `merge` must give the whole run's files), and the check that a merge
//! refuses a record with a non-finite value, naming the shard's file and the record.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `binary` with `args` and returns its output, whatever its exit status.
fn output(binary: &str, args: &[&str]) -> Output {
    Command::new(binary).args(args).output().unwrap()
}

/// Runs `binary` with `args`, fails the test with its stderr unless it succeeds, and returns
/// its stdout.
fn run(binary: &str, args: &[&str]) -> String {
    let out = output(binary, args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Runs `binary ARGS --no-figures` into `dir/full`, `binary ARGS --shard 1/2` and `0/2` into
/// `dir/shards` and `binary merge` of both (the second first) into `dir/merged`, checking that
/// each says what it did (`episodes` episodes merged). Then checks that a merge of shard 1/2
/// alone fails, names shard 0/2 as missing and writes nothing. Returns the folders of the
/// full and the merged runs.
pub fn shard_and_merge(binary: &str, args: &[&str], episodes: usize, dir: &Path) -> (PathBuf, PathBuf) {
    let path = |p: &str| dir.join(p).display().to_string();
    run(binary, &[args, &["--no-figures", "--out", &path("full")]].concat());
    for shard in ["1/2", "0/2"] {
        let stdout = run(binary, &[args, &["--shard", shard, "--out", &path("shards")]].concat());
        assert!(stdout.contains(&format!("shard {shard}")), "{stdout}");
    }
    let (first, second) = (path("shards/shard-0-of-2.toml"), path("shards/shard-1-of-2.toml"));
    let stdout = run(binary, &["merge", &second, &first, "--out", &path("merged")]);
    assert!(
        stdout.contains(&format!("{episodes} episodes from 2 shards")),
        "{stdout}"
    );
    let out = output(binary, &["merge", &second, "--out", &path("none")]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("shard 0/2 is missing"));
    assert!(!dir.join("none").exists());
    (dir.join("full"), dir.join("merged"))
}

/// `csv`'s lines without their last `timings` columns (wall-clock measurements).
pub fn untimed(csv: &str, timings: usize) -> Vec<String> {
    csv.lines()
        .map(|l| l.rsplitn(timings + 1, ',').last().unwrap().to_string())
        .collect()
}

/// The non-finite values a shard's record may hold, and how an error prints each.
pub const NON_FINITE: [(f64, &str); 3] = [(f64::NAN, "NaN"), (f64::INFINITY, "inf"), (f64::NEG_INFINITY, "-inf")];

/// Sets one value of a record ([`NON_FINITE`]'s) through `set` on a copy of `outputs` and
/// checks that `merge` refuses it, naming `source` (`FILE (shard I/N)`), `episode` and
/// `field`.
pub fn refuses_non_finite<T: Clone, M>(
    outputs: &[T],
    set: impl Fn(&mut [T], f64),
    merge: impl Fn(&[T]) -> Result<M, String>,
    (source, episode, field): (&str, &str, &str),
) {
    for (value, shown) in NON_FINITE {
        let mut bad = outputs.to_vec();
        set(&mut bad, value);
        let Err(err) = merge(&bad) else {
            panic!("{field} = {shown} merged");
        };
        let expected = format!("merge: {source}: episode {episode}: {field} = {shown}: must be finite");
        assert!(err.contains(&expected), "{err}\nexpected: {expected}");
    }
}
