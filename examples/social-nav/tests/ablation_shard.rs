//! A study split into shards of its seeds and merged back gives the episodes and table rows
//! of one run over all the seeds, bit for bit except the timings.

use std::path::PathBuf;

use mppi_social::ablation::{
    AblationRow, AblationShardOutput, PerceptionMode, StudyPart, merge, run_study, study_config,
};
use mppi_social::backend::Backends;
use mppi_social::benchmark::{EpisodeRecord, Hooks, RunPlan};
use mppi_social::scenario::Level;
use mppi_social::shard::{Shard, ShardFile, Sourced};

/// Each part's episodes without their planning times.
fn untimed(parts: &[StudyPart]) -> Vec<Vec<EpisodeRecord>> {
    let strip = |r: &EpisodeRecord| EpisodeRecord {
        result: mppi_social::driver::EpisodeResult {
            step_ms: Vec::new(),
            ..r.result.clone()
        },
        ..r.clone()
    };
    parts.iter().map(|p| p.records.iter().map(strip).collect()).collect()
}

/// The parts' table rows as JSON, without the timing statistics.
fn rows(plan: &RunPlan, parts: &[StudyPart]) -> Vec<serde_json::Value> {
    let rows: Vec<AblationRow> = parts.iter().flat_map(|p| p.rows(plan)).collect();
    rows.iter()
        .map(|r| {
            let mut v = serde_json::to_value(r).unwrap();
            let map = v.as_object_mut().unwrap();
            map.remove("ms_per_step_mean");
            map.remove("ms_per_step_p95");
            v
        })
        .collect()
}

#[test]
fn two_shards_of_a_study_merged_equal_one_full_run() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("configs/ablation");
    let presets = [dir.join("01-vanilla.toml"), dir.join("04-pgif.toml")];
    let modes = [PerceptionMode::Oracle, PerceptionMode::Observed { sigma: 0.05 }];
    let whole = RunPlan {
        levels: vec![Level::Easy],
        seeds: vec![3, 4, 5],
        noise_seeds: 1,
    };
    let study = |plan: &RunPlan| run_study(&presets, &modes, None, plan, &Backends::Cpu, 2, Hooks::NONE).unwrap();
    let full = study(&whole);
    let labels: Vec<_> = full
        .iter()
        .map(|p| (p.mode.label(), p.config.methods[0].name.clone()))
        .collect();
    assert_eq!(
        labels,
        [
            ("oracle", "vanilla"),
            ("oracle", "pgif"),
            ("cv-0.05", "vanilla"),
            ("cv-0.05", "pgif")
        ]
        .map(|(m, n)| (m.to_string(), n.to_string()))
    );
    let outputs: Vec<Sourced<AblationShardOutput>> = (0..2)
        .map(|i| {
            let shard = Shard::new(i, 2).unwrap();
            let output = AblationShardOutput::new(&whole, shard, study(&shard.plan(&whole)));
            Sourced::by_file_name(AblationShardOutput::from_toml(&output.to_toml(), "shard").unwrap())
        })
        .collect();
    assert_eq!(outputs[0].output.modes, ["oracle", "cv-0.05"]);
    assert_eq!(outputs[1].output.parts[0].records.len(), 1, "seeds 3, 4 and then 5");
    let (plan, merged) = merge(&[outputs[1].clone(), outputs[0].clone()]).unwrap();
    assert_eq!(plan, whole);
    assert_eq!(
        merged[0].records[..2],
        outputs[0].output.parts[0].records[..],
        "records come back exactly"
    );
    assert_eq!(untimed(&merged), untimed(&full));
    assert_eq!(rows(&plan, &merged), rows(&whole, &full));
    // The noisy mode's predictor survives the shard file: its rows are not the oracle's.
    assert!(!merged[2].config.perception.is_oracle());

    let err = merge(&outputs[..1]).unwrap_err();
    assert!(err.contains("shard 1/2 is missing"), "{err}");
    let mut other = outputs[1].clone();
    other.output.modes.pop();
    let err = merge(&[outputs[0].clone(), other]).unwrap_err();
    assert!(err.contains("another run"), "{err}");
}

#[test]
fn a_study_merge_refuses_a_non_finite_value_naming_the_shard_file_the_part_and_the_record() {
    let preset = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("configs/ablation/04-pgif.toml");
    let whole = mppi_social::testing::plan(Level::Easy, &[3, 4]);
    let outputs: Vec<Sourced<AblationShardOutput>> = (0..2)
        .map(|i| {
            let shard = Shard::new(i, 2).unwrap();
            let part = StudyPart {
                mode: PerceptionMode::Oracle,
                preset: preset.clone(),
                config: study_config(&preset, PerceptionMode::Oracle, None).unwrap(),
                records: vec![mppi_social::testing::record("pgif", Level::Easy, 3 + i, 0)],
            };
            Sourced::by_file_name(AblationShardOutput::new(&whole, shard, vec![part]))
        })
        .collect();
    let merge = |o: &[Sourced<AblationShardOutput>]| merge(o);
    assert_eq!(merge(&outputs).unwrap().1[0].records.len(), 2, "the plain shards merge");
    let source = format!("shard-1-of-2.toml: part oracle {} (shard 1/2)", preset.display());
    mppi_harness::testing::refuses_non_finite(
        &outputs,
        |o, v| o[1].output.parts[0].records[0].result.yaw_rate_change = v,
        merge,
        (&source, "pgif easy:4:0", "result.yaw_rate_change"),
    );
}

/// `ablation --shard` twice, then `ablation merge`: the episodes of one full run, except their
/// timing column, and its tables.
#[test]
fn the_cli_shards_and_merges_a_study() {
    let dir = std::env::temp_dir().join(format!("ablation-shard-{}", std::process::id()));
    let presets = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/ablation");
    let args = [
        "--presets",
        presets,
        "--rows",
        "vanilla,pgif",
        "--modes",
        "oracle",
        "--levels",
        "easy",
        "--seeds",
        "3",
        "--threads",
        "1",
    ];
    let (full, merged) = mppi_harness::testing::shard_and_merge(env!("CARGO_BIN_EXE_ablation"), &args, 6, &dir);
    let untimed = |run: &PathBuf| {
        mppi_harness::testing::untimed(&std::fs::read_to_string(run.join("episodes_oracle.csv")).unwrap(), 1)
    };
    assert_eq!(untimed(&merged), untimed(&full));
    assert!(merged.join("table_oracle.md").exists() && merged.join("ablation.json").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
