//! `social-nav`: reproduce the paper's Table 1 and Figures 1-3.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use mppi_harness::exit::{self, Exit, UsageError};
use mppi_harness::progress::progress_bar;
use mppi_social::backend::Backends;
use mppi_social::benchmark::{Hooks, RunPlan, noise_seed, run_benchmark, scenes, summarize};
use mppi_social::cli::{RecordArgs, RecordTarget, RunArgs};
use mppi_social::config::BenchmarkConfig;
use mppi_social::crowd::PedestrianMode;
use mppi_social::driver::Outcome;
use mppi_social::episode::{Recording, run_episode};
use mppi_social::merge::{MergeArgs, print_merged};
use mppi_social::output;
use mppi_social::perception::CalibrationWorld;
use mppi_social::scenario::{Level, generate};
use mppi_social::shard::{Shard, ShardFile, ShardOutput};
use mppi_social_figures::{plot_episode, plot_planning_snapshot};

/// Runs the paper's social-navigation benchmark (vanilla MPPI vs PGIF MPPI) and writes
/// summary.json, episodes.csv, scenes.json, table.md, config.toml and figures into --out.
#[derive(Debug, Parser)]
#[command(version, about, args_conflicts_with_subcommands = true)]
struct Args {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    run: RunArgs,
    /// Output folder.
    #[arg(long, default_value = "results/paper")]
    out: PathBuf,
    /// Level of the figures' scene.
    #[arg(long, default_value = "medium", conflicts_with_all = ["no_figures", "shard"])]
    figure_level: Level,
    /// Seed of the figures' scene; default: the first seed of the run where vanilla collides
    /// and PGIF succeeds (or the first seed).
    #[arg(long, conflicts_with_all = ["no_figures", "shard"])]
    figure_seed: Option<u32>,
    /// Planning step shown in Fig. 1.
    #[arg(long, default_value_t = 20, conflicts_with_all = ["no_figures", "shard"])]
    figure_step: usize,
    /// Skip the figures.
    #[arg(long)]
    no_figures: bool,
    /// Record every step of one episode per method as JSON (`record_METHOD_LEVEL_SEED_REPEAT.json`
    /// in --out; format: docs/episode-metrics.md), e.g. `--record medium:3:0`.
    #[arg(long, value_name = "LEVEL:SEED:REPEAT", conflicts_with = "shard")]
    record: Option<RecordTarget>,
    #[command(flatten)]
    recorded: RecordArgs,
    /// Print the built-in config as TOML and exit.
    #[arg(long)]
    print_config: bool,
    /// Measure the largest pedestrian speed, acceleration and velocity-estimate error over
    /// the run's scenes and noise seeds under the config's perception and pedestrians (no
    /// planner: a stand-in robot drives straight to the goal), print them as JSON and exit.
    #[arg(long)]
    pedestrian_bounds: bool,
    /// Calibrate the config's predictor on the run's scenes and noise seeds at miscoverage
    /// ALPHA (split conformal, per horizon step, against the later observations; scripted and
    /// reactive pedestrians pooled unless --pedestrians; no planner: the stand-in robot of
    /// --pedestrian-bounds), print the `[perception.calibration.paper]` table and exit.
    #[arg(long, value_name = "ALPHA")]
    calibrate: Option<f64>,
    /// Print as JSON how often the config's `[perception.calibration.paper]` discs hold the
    /// later observation and the true position over the run's scenes (as --calibrate collects
    /// them), and exit.
    #[arg(long, conflicts_with = "calibrate")]
    coverage: bool,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Merge the shard files of one run (`--shard`) into the files one run over all its seeds
    /// writes (summary.json, episodes.csv, scenes.json, table.md, config.toml; no figures),
    /// the same except the timings.
    #[command(mut_arg("out", |a| a.default_value("results/paper")))]
    Merge(MergeArgs),
}

/// `--calibrate ALPHA` and `--coverage`: the paper world's table, or its coverage.
fn calibration(args: &Args, mut config: BenchmarkConfig, plan: &RunPlan) -> Result<(), Box<dyn std::error::Error>> {
    if config.perception.is_oracle() {
        return Err("calibration needs a config with a predictor ([perception])".into());
    }
    let modes = match args.run.sweep.pedestrians {
        Some(mode) => vec![mode],
        None => vec![PedestrianMode::Scripted, PedestrianMode::Reactive],
    };
    let stored = config.perception.calibration.paper.clone();
    let missing = "the config has no [perception.calibration.paper] table";
    if args.coverage && stored.is_none() {
        return Err(missing.into());
    }
    let residuals = mppi_social::calibration::plan_residuals(&mut config, plan, &modes)?;
    match (args.calibrate, stored) {
        (Some(alpha), _) => {
            let table = mppi_social::calibration::calibrate(&residuals, alpha, step_seconds(config.mppi.dt))?;
            print!("{}", mppi_social::calibration::toml_table("paper", &table));
        }
        (None, Some(table)) => {
            let report = mppi_social::calibration::coverage(&table, &residuals);
            println!("{}", serde_json::to_string_pretty(&report)?);
        }
        (None, None) => return Err(missing.into()),
    }
    Ok(())
}

/// The planner's step in seconds as a short decimal (0.1, not 0.10000000149).
fn step_seconds(dt: f32) -> f64 {
    (f64::from(dt) * 1e6).round() / 1e6
}

fn main() -> ExitCode {
    exit::finish(run(exit::parse()).map(|()| Exit::Ok))
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    if let Some(Command::Merge(merge)) = &args.command {
        let ((config, plan, records), shards) = merge.merge::<ShardOutput>()?;
        let summaries = summarize(&config, &plan, &records);
        let files = output::write_all(&merge.out, &config, &scenes(&plan), &records, &summaries)?;
        println!("{}", output::markdown_table(&summaries));
        print_merged(records.len(), shards, &files);
        return Ok(());
    }
    let config = args.run.benchmark_config()?;
    if args.print_config {
        print!("{}", config.to_toml());
        return Ok(());
    }
    let whole = args.run.plan().map_err(UsageError::new)?;
    if args.pedestrian_bounds {
        let bounds = mppi_social::bounds::plan_bounds(&config, &whole)?;
        println!("{}", serde_json::to_string_pretty(&bounds)?);
        return Ok(());
    }
    if args.calibrate.is_some() || args.coverage {
        return calibration(&args, config, &whole);
    }
    config.perception.calibration.for_world(CalibrationWorld::Paper)?;
    let plan = Shard::part(args.run.sweep.shard, &whole);
    let total = plan.levels.len() * plan.seeds.len() * plan.noise_seeds as usize * config.methods.len();
    let bar = progress_bar(total);
    let backends = Backends::open(args.run.backend)?;
    let started = Instant::now();
    let records = run_benchmark(
        &config,
        &plan,
        &backends,
        args.run.sweep.threads,
        Hooks::done(&|| bar.inc(1)),
    )?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let summaries = summarize(&config, &plan, &records);
    if let Some(shard) = args.run.sweep.shard {
        let path = ShardOutput::new(&config, &whole, shard, records).write(&args.out)?;
        println!("{}", output::markdown_table(&summaries));
        println!(
            "shard {shard}: {total} episodes in {wall:.1} s wall time; wrote {}",
            path.display()
        );
        return Ok(());
    }
    let mut files = output::write_all(&args.out, &config, &scenes(&plan), &records, &summaries)?;
    if !args.no_figures {
        files.extend(figures(&args, &config, &records, &backends)?);
    }
    if let Some(target) = args.record {
        files.extend(record(&args, target, &config, &backends)?);
    }
    println!("{}", output::markdown_table(&summaries));
    println!(
        "{total} episodes in {wall:.1} s wall time on {} threads, rollouts on {}.",
        rayon_threads(args.run.sweep.threads),
        backends.description()
    );
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

fn rayon_threads(requested: usize) -> usize {
    if requested == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        requested
    }
}

/// Fig. 1 (a PGIF planning step), Fig. 2 (vanilla's run) and Fig. 3 (PGIF's run) of one scene.
fn figures(
    args: &Args,
    config: &BenchmarkConfig,
    records: &[mppi_social::benchmark::EpisodeRecord],
    backends: &Backends,
) -> Result<Vec<std::path::PathBuf>, Box<dyn std::error::Error>> {
    let outcome = |method: &str, seed: u32| {
        records
            .iter()
            .find(|r| r.method == method && r.level == args.figure_level && r.seed == seed && r.repeat == 0)
            .map(|r| r.result.outcome)
    };
    let seed = args
        .run
        .figure_seed(args.figure_seed, ("vanilla", Outcome::Collision), "pgif", outcome)
        .map_err(UsageError::new)?;
    let scene = generate(args.figure_level, seed);
    let mut files = Vec::new();
    for (index, method) in config.methods.iter().enumerate() {
        let recording = Recording {
            trace: true,
            snapshot_step: Some(args.figure_step),
            rollout_stride: 4,
            ..Recording::default()
        };
        let mut episode = run_episode(config, method, &scene, noise_seed(seed, 0), backends.make(), recording)?;
        let trace = episode.trace.take().expect("recorded");
        files.extend(plot_episode(
            &trace,
            &args.out.join(format!("fig{}_{}_trace", index + 2, method.name)),
        )?);
        if method.name == "pgif" {
            let snap = episode.figure_snapshot(args.figure_step, "pgif")?;
            files.extend(plot_planning_snapshot(
                &snap,
                &args.out.join("fig1_pgif_planning_step"),
            )?);
        }
    }
    Ok(files)
}

/// Every method's run of `target`, recorded step by step into --out.
fn record(
    args: &Args,
    target: RecordTarget,
    config: &BenchmarkConfig,
    backends: &Backends,
) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    let methods = config.methods.iter().map(|m| (m.name.clone(), m));
    target.record(&args.recorded, &args.out, methods, |method, scene, seed, recording| {
        run_episode(config, method, scene, seed, backends.make(), recording)
    })
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[test]
    fn the_run_options_default_is_the_command_lines() {
        // Python's `run_benchmark` takes `RunArgs::default()` for what it is not given.
        assert_eq!(Args::parse_from(["social-nav"]).run, RunArgs::default());
    }
}
