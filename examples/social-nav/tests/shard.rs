//! A run split into shards of its seeds and merged back gives the records, summaries and
//! files of one run over all the seeds, bit for bit except the timings.

use std::path::PathBuf;

use mppi_social::backend::Backends;
use mppi_social::benchmark::{EpisodeRecord, Hooks, RunPlan, Summary, run_benchmark, summarize};
use mppi_social::config::BenchmarkConfig;
use mppi_social::output::episodes_csv;
use mppi_social::scenario::Level;
use mppi_social::shard::{Shard, ShardFile, ShardOutput, Sourced, merge};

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
    let full = run_benchmark(&config, &plan, &Backends::Cpu, 2, Hooks::NONE).unwrap();
    let outputs: Vec<Sourced<ShardOutput>> = (0..2)
        .map(|i| {
            let shard = Shard::new(i, 2).unwrap();
            let records = run_benchmark(&config, &shard.plan(&plan), &Backends::Cpu, 2, Hooks::NONE).unwrap();
            let output = ShardOutput::new(&config, &plan, shard, records);
            // Through the file's text: every value comes back exactly, timings included.
            let read = ShardOutput::from_toml(&output.to_toml(), "test").unwrap();
            assert_eq!(read.records, output.records);
            Sourced::by_file_name(read)
        })
        .collect();
    assert_eq!(outputs[0].output.records.len(), 2 * 2 * 2 * 2, "seeds 4 and 5");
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
    other.output.plan.noise_seeds = 1;
    assert!(merge(&[outputs[0].clone(), other]).unwrap_err().contains("another run"));
    let mut short = outputs[1].clone();
    short.output.records.pop();
    assert!(merge(&[outputs[0].clone(), short]).unwrap_err().contains("is missing"));
    assert!(merge(&[]).is_err());
}

/// Two shards of a run of the paper's methods over easy seeds 0, 1 and 2, with plain records
/// (no episode run), named by their file names.
fn plain_shards() -> Vec<Sourced<ShardOutput>> {
    let config = BenchmarkConfig::paper();
    let plan = mppi_social::testing::plan(Level::Easy, &[0, 1, 2]);
    (0..2)
        .map(|i| {
            let shard = Shard::new(i, 2).unwrap();
            let records = shard
                .seeds(&plan.seeds)
                .iter()
                .flat_map(|&seed| {
                    config
                        .methods
                        .iter()
                        .map(move |m| mppi_social::testing::record(&m.name, Level::Easy, seed, 0))
                })
                .collect();
            Sourced::by_file_name(ShardOutput::new(&config, &plan, shard, records))
        })
        .collect()
}

#[test]
fn a_merge_refuses_a_non_finite_value_naming_the_shard_file_and_the_record() {
    let outputs = plain_shards();
    let (_, _, merged) = merge(&outputs).unwrap();
    assert_eq!(merged.len(), 6, "the plain shards merge");
    fn record(o: &mut [Sourced<ShardOutput>]) -> &mut mppi_social::driver::EpisodeResult {
        &mut o[1].output.records[1].result
    }
    let at = |field| ("shard-1-of-2.toml (shard 1/2)", "pgif easy:2:0", field);
    let merge = |o: &[Sourced<ShardOutput>]| merge(o);
    mppi_harness::testing::refuses_non_finite(
        &outputs,
        |o, v| record(o).path_length = v,
        merge,
        at("result.path_length"),
    );
    mppi_harness::testing::refuses_non_finite(
        &outputs,
        |o, v| record(o).step_ms[2] = v,
        merge,
        at("result.step_ms[2]"),
    );
    let clearance = |o: &mut [Sourced<ShardOutput>], v| record(o).metrics.min_clearance = Some(v);
    mppi_harness::testing::refuses_non_finite(&outputs, clearance, merge, at("result.metrics.min_clearance"));
    // An infinite distance to pedestrians means none was present; NaN means nothing.
    let mut no_pedestrians = outputs.clone();
    record(&mut no_pedestrians).min_distance = f64::INFINITY;
    assert!(merge(&no_pedestrians).is_ok());
    record(&mut no_pedestrians).min_distance = f64::NAN;
    let err = merge(&no_pedestrians).unwrap_err();
    assert!(err.contains("result.min_distance = NaN: must be finite"), "{err}");
}

#[test]
fn a_merge_refuses_a_record_outside_the_plan_or_its_shard_or_given_twice() {
    let outputs = plain_shards();
    let refused = |change: &dyn Fn(&mut Vec<Sourced<ShardOutput>>), expected: &str| {
        let mut bad = outputs.clone();
        change(&mut bad);
        let err = merge(&bad).unwrap_err();
        assert!(err.contains(expected), "{err}\nexpected: {expected}");
    };
    let outside = "not in the part of the run this shard ran";
    refused(
        &|o| o[1].output.records[0].seed = 7,
        &format!("merge: shard-1-of-2.toml (shard 1/2): episode vanilla easy:7:0: {outside}"),
    );
    refused(
        &|o| o[0].output.records[0].level = Level::Hard,
        &format!("shard-0-of-2.toml (shard 0/2): episode vanilla hard:0:0: {outside}"),
    );
    refused(
        &|o| o[0].output.records[0].repeat = 1,
        &format!("episode vanilla easy:0:1: {outside}"),
    );
    refused(
        &|o| o[0].output.records[0].method = "orca".into(),
        &format!("episode orca easy:0:0: {outside}"),
    );
    // Seed 0 is shard 0's: in shard 1 it is outside its part, even once.
    refused(
        &|o| o[1].output.records[0].seed = 0,
        &format!("shard-1-of-2.toml (shard 1/2): episode vanilla easy:0:0: {outside}"),
    );
    refused(
        &|o| {
            let r = o[0].output.records[1].clone();
            o[0].output.records.push(r);
        },
        "shard-0-of-2.toml (shard 0/2): episode pgif easy:0:0: in more than one record (also in shard-0-of-2.toml)",
    );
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
    let (full, merged) = mppi_harness::testing::shard_and_merge(env!("CARGO_BIN_EXE_social-nav"), &args, 6, &dir);
    let read = |run: &PathBuf, file: &str| std::fs::read_to_string(run.join(file)).unwrap();
    for file in ["scenes.json", "config.toml"] {
        assert_eq!(read(&merged, file), read(&full, file), "{file}");
    }
    // The run's config reads back as the config it ran.
    let written = BenchmarkConfig::from_toml(&read(&full, "config.toml"), "config.toml").unwrap();
    assert_eq!(written.to_toml(), BenchmarkConfig::paper().to_toml());
    let untimed = |run: &PathBuf| mppi_harness::testing::untimed(&read(run, "episodes.csv"), 1);
    assert_eq!(untimed(&merged), untimed(&full));
    std::fs::remove_dir_all(&dir).unwrap();
}
