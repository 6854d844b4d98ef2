//! `safety-filter`: the paper's benchmark, vanilla and PGIF MPPI, each with and without the
//! CBF-QP safety filter.

mod figure;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use figure::plot_pair;
use mppi_harness::exit::{self, Exit, UsageError};
use mppi_harness::progress::progress_bar;
use mppi_safety_filter::SafetyFilterConfig;
use mppi_safety_filter::benchmark::{
    Record, Variant, collisions_markdown, markdown_table, run_benchmark, run_one, summarize, write_all,
};
use mppi_safety_filter::options::FilterRunArgs;
use mppi_safety_filter::shard::FilterShardOutput;
use mppi_social::backend::Backends;
use mppi_social::benchmark::{Hooks, noise_seed};
use mppi_social::cli::{RecordArgs, RecordTarget};
use mppi_social::config::BenchmarkConfig;
use mppi_social::driver::Outcome;
use mppi_social::episode::Recording;
use mppi_social::merge::{MergeArgs, print_merged};
use mppi_social::scenario::{Level, generate};
use mppi_social::shard::{Shard, ShardFile};

/// Runs the paper's social-navigation scenes with vanilla and PGIF MPPI, each with and
/// without the CBF-QP safety filter, and writes summary.json, episodes.csv, collisions.md,
/// filter.toml, table.md and a figure into --out.
#[derive(Debug, Parser)]
#[command(version, about, args_conflicts_with_subcommands = true)]
struct Args {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    bench: FilterRunArgs,
    /// Output folder.
    #[arg(long, default_value = "results/safety-filter")]
    out: PathBuf,
    /// Level of the figure's scene.
    #[arg(long, default_value = "medium", conflicts_with_all = ["no_figures", "shard"])]
    figure_level: Level,
    /// Seed of the figure's scene; default: the first seed of the run where unfiltered vanilla
    /// collides and filtered vanilla succeeds.
    #[arg(long, conflicts_with_all = ["no_figures", "shard"])]
    figure_seed: Option<u32>,
    /// Skip the figure.
    #[arg(long)]
    no_figures: bool,
    /// Record every step of one episode per variant as JSON (`record_VARIANT_LEVEL_SEED_REPEAT.json`
    /// in --out; format: docs/episode-metrics.md), e.g. `--record medium:3:0`.
    #[arg(long, value_name = "LEVEL:SEED:REPEAT", conflicts_with = "shard")]
    record: Option<RecordTarget>,
    #[command(flatten)]
    recorded: RecordArgs,
    /// Print the filter config as TOML and exit.
    #[arg(long)]
    print_filter_config: bool,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Merge the shard files of one run (`--shard`) into the files one run over all its seeds
    /// writes (summary.json, episodes.csv, collisions.md, filter.toml, table.md; no figure),
    /// the same except the timings.
    #[command(mut_arg("out", |a| a.default_value("results/safety-filter")))]
    Merge(MergeArgs),
}

fn main() -> ExitCode {
    exit::finish(run(exit::parse()).map(|()| Exit::Ok))
}

/// `safety-filter merge`: the shard files of one run as that run's files.
fn merge_shards(merge: &MergeArgs) -> Result<(), Box<dyn std::error::Error>> {
    let (run, shards) = merge.merge::<FilterShardOutput>()?;
    let summaries = summarize(&run.plan, &run.variants, &run.records);
    let written = write_all(&merge.out, &run.filter, &run.records, &summaries)?;
    println!("{}", markdown_table(&summaries));
    print_merged(run.records.len(), shards, &written);
    Ok(())
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    if let Some(Command::Merge(merge)) = &args.command {
        return merge_shards(merge);
    }
    let bench = &args.bench;
    let config = bench.run.benchmark_config()?;
    let filter = bench.filter()?;
    if args.print_filter_config {
        print!("{}", toml::to_string(&filter)?);
        return Ok(());
    }
    let whole = bench.run.plan().map_err(UsageError::new)?;
    let variants = bench.variants().map_err(UsageError::new)?;
    let plan = Shard::part(bench.run.sweep.shard, &whole);
    let total = plan.levels.len() * plan.seeds.len() * plan.noise_seeds as usize * variants.len();
    let bar = progress_bar(total);
    let backends = Backends::open(bench.run.backend)?;
    let started = Instant::now();
    let records = run_benchmark(
        &config,
        &filter,
        &plan,
        &variants,
        &backends,
        bench.run.sweep.threads,
        Hooks::done(&|| bar.inc(1)),
    )?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let summaries = summarize(&plan, &variants, &records);
    if let Some(shard) = bench.run.sweep.shard {
        let output = FilterShardOutput::new(&config, &filter, &whole, &variants, shard, records);
        let path = output.write(&args.out)?;
        println!("{}", markdown_table(&summaries));
        println!(
            "shard {shard}: {total} episodes in {wall:.1} s wall time; wrote {}",
            path.display()
        );
        return Ok(());
    }
    let mut files = write_all(&args.out, &filter, &records, &summaries)?;
    if !args.no_figures {
        files.extend(figure(&args, &config, &filter, &records, &backends)?);
    }
    if let Some(target) = args.record {
        files.extend(record(&args, target, &config, &filter, &variants, &backends)?);
    }
    println!("{}", markdown_table(&summaries));
    println!("Collisions with the filter:\n\n{}", collisions_markdown(&records));
    println!(
        "safety radius of the look-ahead point {:.3} m (keep-out {} + look-ahead {} + sag {:.3} + margin {}), \
         step error bound {:.4} m",
        filter.safety_radius(),
        filter.keep_out,
        filter.look_ahead,
        filter.inter_sample_sag(),
        filter.margin,
        filter.step_error_bound()
    );
    println!(
        "{total} episodes in {wall:.1} s wall time, rollouts on {}.",
        backends.description()
    );
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

/// Unfiltered vanilla above filtered vanilla on one scene.
fn figure(
    args: &Args,
    config: &BenchmarkConfig,
    filter: &SafetyFilterConfig,
    records: &[Record],
    backends: &Backends,
) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    let outcome = |variant: &str, seed: u32| {
        records
            .iter()
            .find(|r| r.variant == variant && r.level == args.figure_level && r.seed == seed && r.repeat == 0)
            .map(|r| r.result.outcome)
    };
    let seed = args
        .bench
        .run
        .figure_seed(
            args.figure_seed,
            ("vanilla", Outcome::Collision),
            "vanilla+cbf",
            outcome,
        )
        .map_err(UsageError::new)?;
    let Some(method) = config.method("vanilla") else {
        return Ok(Vec::new());
    };
    let scene = generate(args.figure_level, seed);
    let recording = Recording {
        trace: true,
        ..Recording::default()
    };
    let mut traces = Vec::new();
    for (f, name) in [(None, "vanilla MPPI"), (Some(filter), "vanilla MPPI + CBF-QP filter")] {
        let (episode, _) = run_one(
            config,
            method,
            &scene,
            noise_seed(seed, 0),
            f,
            backends.make(),
            recording,
        )?;
        let mut trace = episode.trace.expect("recorded");
        trace.title = format!("{name} on {} seed {seed}", args.figure_level);
        traces.push(trace);
    }
    let stem = args.out.join("fig_vanilla_filtered_vs_unfiltered");
    Ok(plot_pair(&traces[0], &traces[1], &stem)?)
}

/// Every variant's run of `target`, recorded step by step into --out.
fn record(
    args: &Args,
    target: RecordTarget,
    config: &BenchmarkConfig,
    filter: &SafetyFilterConfig,
    variants: &[Variant],
    backends: &Backends,
) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    let labelled = variants.iter().map(|v| (v.label(), v));
    target.record(&args.recorded, &args.out, labelled, |v, scene, seed, recording| {
        let method = config
            .method(&v.method)
            .ok_or_else(|| format!("no method `{}` in the benchmark config", v.method))?;
        let f = v.filtered.then_some(filter);
        let (episode, _) = run_one(config, method, scene, seed, f, backends.make(), recording)?;
        Ok::<_, Box<dyn std::error::Error>>(episode)
    })
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[test]
    fn the_benchmark_options_default_is_the_command_lines() {
        // Python's `run_safety_filter` takes `FilterRunArgs::default()` for what it is not given.
        assert_eq!(Args::parse_from(["safety-filter"]).bench, FilterRunArgs::default());
        let set = Args::parse_from(["safety-filter", "--set", "alpha=3", "--set", "margin=0.5"]).bench;
        let fields: Vec<_> = set
            .overrides
            .iter()
            .map(|o| (o.field.as_str(), o.value.to_string()))
            .collect();
        assert_eq!(fields, [("alpha", "3".to_string()), ("margin", "0.5".to_string())]);
    }
}
