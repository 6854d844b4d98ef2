//! A safety-filter run split into shards of its seeds and merged back gives the records and
//! summaries of one run over all the seeds, bit for bit except the timings.

use std::path::PathBuf;

use mppi_safety_filter::SafetyFilterConfig;
use mppi_safety_filter::benchmark::{FilterStats, Record, Summary, Variant, run_benchmark, summarize};
use mppi_safety_filter::shard::{FilterShardOutput, merge};
use mppi_social::backend::Backends;
use mppi_social::benchmark::{Hooks, RunPlan};
use mppi_social::config::BenchmarkConfig;
use mppi_social::scenario::Level;
use mppi_social::shard::{Shard, ShardFile, Sourced};

/// Records without their planning and QP times.
fn untimed(records: &[Record]) -> Vec<Record> {
    let mut records = records.to_vec();
    for r in &mut records {
        r.result.step_ms.clear();
        if let Some(f) = &mut r.filter {
            f.qp_us.clear();
        }
    }
    records
}

/// Summaries without their timing statistics.
fn untimed_summaries(mut summaries: Vec<Summary>) -> Vec<Summary> {
    for s in &mut summaries {
        (s.stats.ms_per_step_mean, s.stats.ms_per_step_p95) = (0.0, 0.0);
        (s.qp_us_mean, s.qp_us_p95) = (None, None);
    }
    summaries
}

#[test]
fn two_shards_merged_equal_one_full_run() {
    let config = BenchmarkConfig::paper();
    let filter = SafetyFilterConfig::paper();
    let variants = Variant::grid(&["vanilla".into()], &[false, true]);
    assert_eq!(
        variants.iter().map(Variant::label).collect::<Vec<_>>(),
        ["vanilla", "vanilla+cbf"]
    );
    let whole = RunPlan {
        levels: vec![Level::Medium],
        seeds: vec![0, 1, 2],
        noise_seeds: 1,
    };
    let run =
        |plan: &RunPlan| run_benchmark(&config, &filter, plan, &variants, &Backends::Cpu, 2, Hooks::NONE).unwrap();
    let full = run(&whole);
    let outputs: Vec<Sourced<FilterShardOutput>> = (0..2)
        .map(|i| {
            let shard = Shard::new(i, 2).unwrap();
            let output = FilterShardOutput::new(&config, &filter, &whole, &variants, shard, run(&shard.plan(&whole)));
            let back = FilterShardOutput::from_toml(&output.to_toml(), "shard").unwrap();
            assert_eq!(back, output, "the shard file reads back exactly, timings included");
            Sourced::by_file_name(back)
        })
        .collect();
    assert_eq!(outputs[0].output.records.len(), 4, "seeds 0, 1 and then 2");
    let merged = merge(&[outputs[1].clone(), outputs[0].clone()]).unwrap();
    assert_eq!(
        (&merged.plan, &merged.variants, &merged.filter),
        (&whole, &variants, &filter)
    );
    assert_eq!(merged.records[..4], outputs[0].output.records[..]);
    assert!(
        merged
            .records
            .iter()
            .any(|r| r.filter.as_ref().is_some_and(|f| f.changed > 0))
    );
    assert_eq!(untimed(&merged.records), untimed(&full));
    assert_eq!(
        untimed_summaries(summarize(&whole, &variants, &merged.records)),
        untimed_summaries(summarize(&whole, &variants, &full))
    );

    let err = merge(&outputs[1..]).unwrap_err();
    assert!(err.contains("shard 0/2 is missing"), "{err}");
    let mut stray = outputs[1].clone();
    stray.output.records.push(outputs[0].output.records[0].clone());
    let err = merge(&[outputs[0].clone(), stray]).unwrap_err();
    assert!(
        err.contains("shard-1-of-2.toml (shard 1/2): episode vanilla medium:0:0: not in the part of the run"),
        "{err}"
    );
}

#[test]
fn a_merge_refuses_a_non_finite_value_naming_the_shard_file_and_the_record() {
    let variants = Variant::grid(&["vanilla".into()], &[false, true]);
    let whole = mppi_social::testing::plan(Level::Medium, &[0, 1]);
    let outputs: Vec<Sourced<FilterShardOutput>> = (0..2)
        .map(|seed| {
            let records = variants
                .iter()
                .map(|v| {
                    let social_nav = mppi_social::testing::record(&v.method, Level::Medium, seed, 0);
                    Record {
                        variant: v.label(),
                        method: v.method.clone(),
                        filtered: v.filtered,
                        level: social_nav.level,
                        seed,
                        repeat: 0,
                        noise_seed: social_nav.noise_seed,
                        result: social_nav.result,
                        filter: v.filtered.then(|| FilterStats {
                            qp_us: vec![5.0, 6.0],
                            ..FilterStats::default()
                        }),
                    }
                })
                .collect();
            let (config, filter) = (BenchmarkConfig::paper(), SafetyFilterConfig::paper());
            let shard = Shard::new(seed, 2).unwrap();
            Sourced::by_file_name(FilterShardOutput::new(
                &config, &filter, &whole, &variants, shard, records,
            ))
        })
        .collect();
    let merge = |o: &[Sourced<FilterShardOutput>]| merge(o);
    assert_eq!(merge(&outputs).unwrap().records.len(), 4, "the plain shards merge");
    let at = |field| ("shard-1-of-2.toml (shard 1/2)", "vanilla+cbf medium:1:0", field);
    mppi_harness::testing::refuses_non_finite(
        &outputs,
        |o, v| o[1].output.records[1].result.path_length = v,
        merge,
        at("result.path_length"),
    );
    mppi_harness::testing::refuses_non_finite(
        &outputs,
        |o, v| o[1].output.records[1].filter.as_mut().unwrap().qp_us[1] = v,
        merge,
        at("filter.qp_us[1]"),
    );
}

/// `safety-filter --shard` twice, then `safety-filter merge`: the episodes of one full run,
/// except their two timing columns, its filter config and its collisions.
#[test]
fn the_cli_shards_and_merges() {
    let dir = std::env::temp_dir().join(format!("safety-filter-shard-{}", std::process::id()));
    let args = [
        "--methods",
        "vanilla",
        "--levels",
        "medium",
        "--seeds",
        "3",
        "--threads",
        "1",
    ];
    let (full, merged) = mppi_harness::testing::shard_and_merge(env!("CARGO_BIN_EXE_safety-filter"), &args, 6, &dir);
    let read = |run: &PathBuf, file: &str| std::fs::read_to_string(run.join(file)).unwrap();
    let untimed = |run: &PathBuf| mppi_harness::testing::untimed(&read(run, "episodes.csv"), 2);
    assert_eq!(untimed(&merged), untimed(&full));
    for file in ["filter.toml", "collisions.md"] {
        assert_eq!(read(&merged, file), read(&full, file), "{file}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
