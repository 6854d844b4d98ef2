//! The `merge` subcommand of every runner (`social-nav`, `ablation`, `safety-filter`,
//! `ethucy`): its arguments ([`MergeArgs`]), the shard files read and handed to the runner's
//! merge ([`Merge`]), and what a merge prints ([`print_merged`]).

use std::path::PathBuf;

use clap::Args;

use crate::shard::{ShardFile, Sourced};

/// A runner's shard output that merges: the outputs of every shard of one run as that run.
pub trait Merge: ShardFile {
    /// What the shards of one run merge into (the records one run over the whole plan gives,
    /// with what the runner writes them with).
    type Merged;

    /// `outputs`, every shard of one run once in any order, as that run; an error (a shard
    /// missing, given twice, of another run, or a bad record: [`crate::shard::check_shards`])
    /// names the shard's source.
    fn merge(outputs: &[Sourced<Self>]) -> Result<Self::Merged, String>;
}

/// `RUNNER merge FILES... [--out DIR]`: each runner gives `--out` its own default, the
/// folder its runs write to (`#[command(mut_arg("out", |a| a.default_value(...)))]`).
#[derive(Debug, Clone, Args)]
pub struct MergeArgs {
    /// The shard files, every shard of the run once, in any order.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Output folder.
    #[arg(long, required = false)]
    pub out: PathBuf,
}

impl MergeArgs {
    /// Reads every shard file ([`ShardFile::load`]) and merges them ([`Merge::merge`]):
    /// the merged run, and how many shards it came from.
    pub fn merge<T: Merge>(&self) -> Result<(T::Merged, usize), String> {
        let outputs = self.files.iter().map(|f| T::load(f)).collect::<Result<Vec<_>, _>>()?;
        Ok((T::merge(&outputs)?, outputs.len()))
    }
}

/// What a merge prints once it has written its files: `N episodes from M shards.`, then
/// `wrote FILE` for each of `files`.
pub fn print_merged(episodes: usize, shards: usize, files: &[PathBuf]) {
    println!("{episodes} episodes from {shards} shards.");
    for f in files {
        println!("wrote {}", f.display());
    }
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    use super::*;
    use crate::shard::{Shard, check_parts};

    /// A shard output of a run named `run`, merged into its shard count.
    #[derive(Serialize, Deserialize)]
    struct Part {
        run: String,
        shard: Shard,
    }

    impl ShardFile for Part {
        fn shard(&self) -> Shard {
            self.shard
        }
    }

    impl Merge for Part {
        type Merged = u32;

        fn merge(outputs: &[Sourced<Self>]) -> Result<u32, String> {
            check_parts(outputs, |o| o.run.clone())?;
            Ok(outputs[0].output.shard.count)
        }
    }

    /// The files of shards `0/2` and `1/2` of run `a`, and shard `1/2` of run `b`, in a fresh
    /// folder named `name`.
    fn files(name: &str) -> [PathBuf; 3] {
        let dir = std::env::temp_dir().join(format!("mppi-social-merge-{name}-{}", std::process::id()));
        let part = |run: &str, index| Part {
            run: run.into(),
            shard: Shard::new(index, 2).unwrap(),
        };
        let other = dir.join("b");
        [
            part("a", 0).write(&dir).unwrap(),
            part("a", 1).write(&dir).unwrap(),
            part("b", 1).write(&other).unwrap(),
        ]
    }

    fn merge(files: &[&PathBuf]) -> Result<(u32, usize), String> {
        MergeArgs {
            files: files.iter().map(|&f| f.clone()).collect(),
            out: PathBuf::from("unused"),
        }
        .merge::<Part>()
    }

    #[test]
    fn every_shard_of_a_run_once_merges_in_any_order() {
        let [first, second, _] = files("order");
        assert_eq!(merge(&[&second, &first]), Ok((2, 2)));
    }

    #[test]
    fn a_missing_repeated_or_foreign_shard_is_refused_naming_it() {
        let [first, second, foreign] = files("refused");
        let err = merge(&[&second]).unwrap_err();
        assert_eq!(err, "merge: shard 0/2 is missing");
        let err = merge(&[&first, &second, &second]).unwrap_err();
        assert!(err.contains("shard 1/2 is given twice"), "{err}");
        assert!(err.contains(&second.display().to_string()), "{err}");
        let err = merge(&[&first, &foreign]).unwrap_err();
        assert!(
            err.contains(&format!("{} (shard 1/2) is of another run", foreign.display())),
            "{err}"
        );
    }

    #[test]
    fn an_unreadable_file_is_an_error_naming_it() {
        let [first, ..] = files("unreadable");
        let missing = first.with_file_name("none.toml");
        let err = merge(&[&first, &missing]).unwrap_err();
        assert!(err.contains("none.toml"), "{err}");
    }
}
