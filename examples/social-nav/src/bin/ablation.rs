//! `ablation`: the conservatism study. Runs every preset of a folder (one table row each) on
//! the same scenes under each perception mode and writes one markdown table per mode,
//! `ablation.json`, `episodes_<mode>.csv`, and the figures comparing two rows on one scene.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use mppi_harness::exit::{self, Exit, UsageError};
use mppi_harness::output::write;
use mppi_harness::progress::progress_bar;
use mppi_social::ablation::{
    AblationShardOutput, StudyPart, compared_presets, load_presets, markdown, run_study, select_rows, study_config,
};
use mppi_social::backend::Backends;
use mppi_social::benchmark::{EpisodeRecord, Hooks, RunPlan, noise_seed};
use mppi_social::cli::{RecordArgs, RecordTarget};
use mppi_social::config::{BenchmarkConfig, MethodConfig};
use mppi_social::driver::Outcome;
use mppi_social::episode::{Recording, run_episode};
use mppi_social::merge::{MergeArgs, print_merged};
use mppi_social::output;
use mppi_social::scenario::{Level, generate};
use mppi_social::shard::{Shard, ShardFile};
use mppi_social::study_args::StudyArgs;
use mppi_social_figures::{plot_episode, plot_planning_snapshot};

/// Runs each preset of --presets (one method each) for each --modes and writes the tables
/// (markdown and JSON) and figures into --out.
#[derive(Debug, Parser)]
#[command(version, about, args_conflicts_with_subcommands = true)]
struct Args {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    study: StudyArgs,
    /// Output folder.
    #[arg(long, default_value = "results/ablation")]
    out: PathBuf,
    /// The two rows (method names) the figures compare: the published one, then the variant.
    #[arg(long, value_delimiter = ',', default_value = "pgif,pgif+adaptive+uncertainty+core", conflicts_with_all = ["no_figures", "shard"])]
    compare: Vec<String>,
    /// Level of the figures' scene.
    #[arg(long, default_value = "hard", conflicts_with_all = ["no_figures", "shard"])]
    figure_level: Level,
    /// Seed of the figures' scene; default: the first seed of the run where the first compared
    /// row times out and the second succeeds under the first mode (or the first seed).
    #[arg(long, conflicts_with_all = ["no_figures", "shard"])]
    figure_seed: Option<u32>,
    /// Planning step of the planning-snapshot figures.
    #[arg(long, default_value_t = 40, conflicts_with_all = ["no_figures", "shard"])]
    figure_step: usize,
    /// Skip the figures.
    #[arg(long)]
    no_figures: bool,
    /// Record every step of one episode per row and mode as JSON
    /// (`record_ROW_MODE_LEVEL_SEED_REPEAT.json` in --out; format: docs/episode-metrics.md),
    /// e.g. `--record hard:3:0`.
    #[arg(long, value_name = "LEVEL:SEED:REPEAT", conflicts_with = "shard")]
    record: Option<RecordTarget>,
    #[command(flatten)]
    recorded: RecordArgs,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Merge the shard files of one study (`--shard`) into the files one run over all its
    /// seeds writes (the tables, ablation.json, `episodes_<mode>.csv`; no figures), the same
    /// except the timings.
    #[command(mut_arg("out", |a| a.default_value("results/ablation")))]
    Merge(MergeArgs),
}

fn main() -> ExitCode {
    exit::finish(run(exit::parse()).map(|()| Exit::Ok))
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    if let Some(Command::Merge(merge)) = &args.command {
        let ((plan, parts), shards) = merge.merge::<AblationShardOutput>()?;
        let written = write_tables(&merge.out, &plan, &parts)?;
        print_merged(parts.iter().map(|p| p.records.len()).sum(), shards, &written);
        return Ok(());
    }
    let study = &args.study;
    let whole = study.plan().map_err(UsageError::new)?;
    let plan = Shard::part(study.run.sweep.shard, &whole);
    let mut presets = load_presets(&study.presets)?;
    select_rows(&mut presets, &study.rows, &study.presets).map_err(UsageError::new)?;
    if !args.no_figures && study.run.sweep.shard.is_none() {
        compared_presets(&args.compare, &presets).map_err(UsageError::new)?;
    }
    let per_preset = plan.levels.len() * plan.seeds.len() * plan.noise_seeds as usize;
    let total = per_preset * presets.len() * study.modes.len();
    let bar = progress_bar(total);
    let backends = Backends::open(study.run.backend)?;
    let started = Instant::now();
    let paths: Vec<PathBuf> = presets.iter().map(|(p, _)| p.clone()).collect();
    let parts = run_study(
        &paths,
        &study.modes,
        study.run.sweep.pedestrians,
        &plan,
        &backends,
        study.run.sweep.threads,
        Hooks::done(&|| bar.inc(1)),
    )?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    if let Some(shard) = study.run.sweep.shard {
        let path = AblationShardOutput::new(&whole, shard, parts).write(&args.out)?;
        println!(
            "shard {shard}: {total} episodes in {wall:.1} s wall time; wrote {}",
            path.display()
        );
        return Ok(());
    }
    let mut files = write_tables(&args.out, &plan, &parts)?;
    if !args.no_figures {
        let first_mode: Vec<&EpisodeRecord> = parts
            .iter()
            .take_while(|p| p.mode == study.modes[0])
            .flat_map(|p| &p.records)
            .collect();
        files.extend(figures(&args, &presets, &first_mode, &backends)?);
    }
    if let Some(target) = args.record {
        files.extend(record(&args, target, &parts, &backends)?);
    }
    println!("{total} episodes in {wall:.1} s wall time.");
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

/// Each mode's table (printed too) and episodes, then ablation.json, into `out`; `parts` in
/// (mode, preset) order.
fn write_tables(out: &Path, plan: &RunPlan, parts: &[StudyPart]) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    mppi::files::create_dir(out)?;
    let mut files = Vec::new();
    let mut all_rows = Vec::new();
    for mode_parts in parts.chunk_by(|a, b| a.mode == b.mode) {
        let rows: Vec<_> = mode_parts.iter().flat_map(|p| p.rows(plan)).collect();
        let records: Vec<EpisodeRecord> = mode_parts.iter().flat_map(|p| p.records.iter().cloned()).collect();
        let label = mode_parts[0].mode.label();
        let table = markdown(&rows);
        println!("## {label}\n\n{table}");
        files.push(write(out, &format!("table_{label}.md"), &table)?);
        files.push(write(
            out,
            &format!("episodes_{label}.csv"),
            &output::episodes_csv(&records),
        )?);
        all_rows.extend(rows);
    }
    files.push(write(out, "ablation.json", &serde_json::to_string_pretty(&all_rows)?)?);
    Ok(files)
}

/// Every row's run of `target` under every mode, recorded step by step into --out.
fn record<'a>(
    args: &Args,
    target: RecordTarget,
    parts: &'a [StudyPart],
    backends: &Backends,
) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    let labelled = parts.iter().flat_map(|p| {
        let row = |method: &'a MethodConfig| (format!("{}_{}", method.name, p.mode.label()), (&p.config, method));
        p.config.methods.iter().map(row)
    });
    target.record(
        &args.recorded,
        &args.out,
        labelled,
        |(config, method), scene, seed, recording| run_episode(config, method, scene, seed, backends.make(), recording),
    )
}

/// Traces and planning snapshots of the two compared rows on one scene, under the first mode.
fn figures(
    args: &Args,
    presets: &[(PathBuf, BenchmarkConfig)],
    records: &[&EpisodeRecord],
    backends: &Backends,
) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    let [(published, published_path), (variant, variant_path)] =
        compared_presets(&args.compare, presets).map_err(UsageError::new)?;
    let outcome = |method: &str, seed: u32| {
        records
            .iter()
            .find(|r| r.method == method && r.level == args.figure_level && r.seed == seed && r.repeat == 0)
            .map(|r| r.result.outcome)
    };
    let seed = args
        .study
        .run
        .figure_seed(args.figure_seed, (published, Outcome::Timeout), variant, outcome)
        .map_err(UsageError::new)?;
    let scene = generate(args.figure_level, seed);
    let mut files = Vec::new();
    for (name, path) in [(published, published_path), (variant, variant_path)] {
        let config = study_config(path, args.study.modes[0], None)?;
        let recording = Recording {
            trace: true,
            snapshot_step: Some(args.figure_step),
            rollout_stride: 4,
            ..Recording::default()
        };
        let mut episode = run_episode(
            &config,
            &config.methods[0],
            &scene,
            noise_seed(seed, 0),
            backends.make(),
            recording,
        )?;
        let stem = name.replace('+', "_");
        let trace = episode.trace.take().expect("recorded");
        files.extend(plot_episode(&trace, &args.out.join(format!("ablation_{stem}_trace")))?);
        let snap = episode.figure_snapshot(args.figure_step, name)?;
        files.extend(plot_planning_snapshot(
            &snap,
            &args.out.join(format!("ablation_{stem}_step")),
        )?);
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[test]
    fn the_study_options_default_is_the_command_lines() {
        // Python's `run_ablation` takes `StudyArgs::default()` for what it is not given.
        assert_eq!(Args::parse_from(["ablation"]).study, StudyArgs::default());
    }
}
