//! A run split into shards of its seeds and merged back gives the records, summaries and
//! files of one run over all the seeds, bit for bit except the timings.

mod sharded_cli;

use std::path::PathBuf;

use social_nav::backend::Backends;
use social_nav::benchmark::{EpisodeRecord, RunPlan, Summary, run_benchmark, summarize};
use social_nav::config::BenchmarkConfig;
use social_nav::output::episodes_csv;
use social_nav::scenario::Level;
use social_nav::shard::{Shard, ShardFile, ShardOutput, merge};

/// Records with their planning times (wall-clock measurements) dropped.
fn without_timing(records: &[EpisodeRecord]) -> Vec<EpisodeRecord> {
    let mut records = records.to_vec();
    for r in &mut records {
        r.result.step_ms.clear();
    }
    records
}

/// Summaries with their timing statistics zeroed.
fn summaries_without_timing(summaries: Vec<Summary>) -> Vec<Summary> {
    summaries
        .into_iter()
        .map(|mut s| {
            s.stats.ms_per_step_mean = 0.0;
            s.stats.ms_per_step_p95 = 0.0;
            s
        })
        .collect()
}

#[test]
fn shards_split_the_seeds_into_contiguous_parts() {
    let seeds: Vec<u32> = (10..17).collect();
    let parts: Vec<&[u32]> = (0..3).map(|i| Shard::new(i, 3).unwrap().seeds(&seeds)).collect();
    assert_eq!(parts, [&[10, 11, 12][..], &[13, 14], &[15, 16]]);
    for len in 0..9 {
        let seeds: Vec<u32> = (0..len).collect();
        for count in 1..5 {
            let joined: Vec<u32> = (0..count)
                .flat_map(|i| Shard::new(i, count).unwrap().seeds(&seeds).to_vec())
                .collect();
            assert_eq!(joined, seeds, "{len} seeds in {count} shards");
        }
    }
    assert_eq!("1/4".parse::<Shard>(), Ok(Shard { index: 1, count: 4 }));
    assert!("4/4".parse::<Shard>().unwrap_err().contains("below the count"));
    assert!("1-4".parse::<Shard>().unwrap_err().contains("INDEX/COUNT"));
}

#[test]
fn two_shards_merged_equal_one_full_run() {
    let config = BenchmarkConfig::paper();
    let plan = RunPlan {
        levels: vec![Level::Easy, Level::Medium],
        seeds: vec![4, 5, 6],
        noise_seeds: 2,
    };
    let full = run_benchmark(&config, &plan, &Backends::Cpu, 2, &|| {}).unwrap();
    let outputs: Vec<ShardOutput> = (0..2)
        .map(|i| {
            let shard = Shard::new(i, 2).unwrap();
            let records = run_benchmark(&config, &shard.plan(&plan), &Backends::Cpu, 2, &|| {}).unwrap();
            let output = ShardOutput::new(&config, &plan, shard, records);
            // Through the file's text: every value comes back exactly, timings included.
            let read = ShardOutput::from_toml(&output.to_toml(), "test").unwrap();
            assert_eq!(read.records, output.records);
            read
        })
        .collect();
    assert_eq!(outputs[0].records.len(), 2 * 2 * 2 * 2, "seeds 4 and 5");
    // Any order of the shards.
    let (merged_config, merged_plan, merged) = merge(&[outputs[1].clone(), outputs[0].clone()]).unwrap();
    assert_eq!(merged_config.to_toml(), config.to_toml());
    assert_eq!(merged_plan, plan);
    assert_eq!(merged.len(), full.len());
    assert_eq!(without_timing(&merged), without_timing(&full));
    assert_eq!(
        summaries_without_timing(summarize(&config, &plan, &merged)),
        summaries_without_timing(summarize(&config, &plan, &full))
    );
    let csv = |r: &[EpisodeRecord]| {
        let text = episodes_csv(r);
        text.lines()
            .map(|l| l.rsplit_once(',').unwrap().0.to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(csv(&merged), csv(&full));

    // A missing shard, a shard given twice, and a shard of another run are errors.
    assert!(merge(&outputs[..1]).unwrap_err().contains("shard 1/2 is missing"));
    let twice = [outputs[0].clone(), outputs[0].clone(), outputs[1].clone()];
    assert!(merge(&twice).unwrap_err().contains("given twice"));
    let mut other = outputs[1].clone();
    other.plan.noise_seeds = 1;
    assert!(merge(&[outputs[0].clone(), other]).unwrap_err().contains("another run"));
    let mut short = outputs[1].clone();
    short.records.pop();
    assert!(merge(&[outputs[0].clone(), short]).unwrap_err().contains("is missing"));
    assert!(merge(&[]).is_err());
}

/// `social-nav --shard` twice, then `social-nav merge`: the files of one full run (its config
/// included), except the timing column of episodes.csv.
#[test]
fn the_cli_shards_and_merges() {
    let dir = std::env::temp_dir().join(format!("social-nav-shard-{}", std::process::id()));
    let args = [
        "--levels",
        "easy",
        "--seeds",
        "3",
        "--first-seed",
        "7",
        "--threads",
        "1",
    ];
    let (full, merged) = sharded_cli::shard_and_merge(env!("CARGO_BIN_EXE_social-nav"), &args, 6, &dir);
    let read = |run: &PathBuf, file: &str| std::fs::read_to_string(run.join(file)).unwrap();
    for file in ["scenes.json", "config.toml"] {
        assert_eq!(read(&merged, file), read(&full, file), "{file}");
    }
    // The run's config reads back as the config it ran.
    let written = BenchmarkConfig::from_toml(&read(&full, "config.toml"), "config.toml").unwrap();
    assert_eq!(written.to_toml(), BenchmarkConfig::paper().to_toml());
    let untimed = |run: &PathBuf| sharded_cli::untimed(&read(run, "episodes.csv"), 1);
    assert_eq!(untimed(&merged), untimed(&full));
    std::fs::remove_dir_all(&dir).unwrap();
}
