//! `safety-filter`: the paper's benchmark, vanilla and PGIF MPPI, each with and without the
//! CBF-QP safety filter.

mod figure;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand, ValueEnum};
use figure::plot_pair;
use mppi_harness::exit::{self, Exit, UsageError};
use mppi_harness::lists::reject_duplicates;
use mppi_harness::progress::progress_bar;
use mppi_safety_filter::SafetyFilterConfig;
use mppi_safety_filter::benchmark::{
    Record, Variant, collisions_markdown, markdown_table, run_benchmark, run_one, summarize, write_all,
};
use mppi_safety_filter::shard::FilterShardOutput;
use mppi_social::backend::Backends;
use mppi_social::benchmark::{Hooks, noise_seed};
use mppi_social::cli::{RecordArgs, RecordTarget, RunArgs};
use mppi_social::config::BenchmarkConfig;
use mppi_social::driver::Outcome;
use mppi_social::episode::Recording;
use mppi_social::merge::{MergeArgs, print_merged};
use mppi_social::scenario::{Level, generate};
use mppi_social::shard::{Shard, ShardFile};

/// With or without the filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Mode {
    /// The planner's command as it is.
    Unfiltered,
    /// The command through the safety filter.
    Filtered,
}

/// Runs the paper's social-navigation scenes with vanilla and PGIF MPPI, each with and
/// without the CBF-QP safety filter, and writes summary.json, episodes.csv, collisions.md,
/// filter.toml, table.md and a figure into --out.
#[derive(Debug, Parser)]
#[command(version, about, args_conflicts_with_subcommands = true)]
struct Args {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    run: RunArgs,
    /// Safety filter config (TOML); default: the built-in parameters (`--print-filter-config`).
    #[arg(long)]
    filter_config: Option<PathBuf>,
    /// Override one filter field, e.g. `--set alpha=3` (repeatable; after --filter-config).
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    overrides: Vec<String>,
    /// Output folder.
    #[arg(long, default_value = "results/safety-filter")]
    out: PathBuf,
    /// Methods of the benchmark config, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "vanilla,pgif")]
    methods: Vec<String>,
    /// Modes, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "unfiltered,filtered")]
    modes: Vec<Mode>,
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
    #[arg(long, value_name = "LEVEL:SEED:REPEAT")]
    record: Option<RecordTarget>,
    #[command(flatten)]
    recorded: RecordArgs,
    /// Print the filter config as TOML and exit.
    #[arg(long)]
    print_filter_config: bool,
    /// Run only part INDEX (from 0) of COUNT contiguous parts of the scene seeds, e.g. `0/4`,
    /// and write its episodes to `shard-INDEX-of-COUNT.toml` in --out for `safety-filter
    /// merge` (no other files, figures or recordings).
    #[arg(long, value_name = "INDEX/COUNT", conflicts_with = "record")]
    shard: Option<Shard>,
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

/// The filter config: file or built-in, then `--set` overrides, validated.
fn filter_config(args: &Args) -> Result<SafetyFilterConfig, Box<dyn std::error::Error>> {
    let base = match &args.filter_config {
        Some(path) => mppi::files::read_config(path)?,
        None => toml::to_string(&SafetyFilterConfig::paper())?,
    };
    let mut table: toml::Table = toml::from_str(&base)?;
    for o in &args.overrides {
        let (key, value) = o
            .split_once('=')
            .ok_or_else(|| UsageError::new(format!("--set {o}: expected FIELD=VALUE")))?;
        let value: toml::Value = toml::from_str::<toml::Table>(&format!("v = {value}"))
            .map_err(|e| UsageError::new(format!("--set {o}: {e}")))?
            .remove("v")
            .expect("parsed");
        table.insert(key.trim().to_string(), value);
    }
    let config: SafetyFilterConfig = table.try_into().map_err(|e| format!("filter config: {e}"))?;
    config.validate()?;
    Ok(config)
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
    let config = args.run.benchmark_config()?;
    let filter = filter_config(&args)?;
    if args.print_filter_config {
        print!("{}", toml::to_string(&filter)?);
        return Ok(());
    }
    let whole = args.run.plan().map_err(UsageError::new)?;
    reject_duplicates("--methods", &args.methods).map_err(UsageError::new)?;
    reject_duplicates(
        "--modes",
        &args
            .modes
            .iter()
            .map(|m| format!("{m:?}").to_lowercase())
            .collect::<Vec<_>>(),
    )
    .map_err(UsageError::new)?;
    let plan = Shard::part(args.shard, &whole);
    let filtered: Vec<bool> = args.modes.iter().map(|m| *m == Mode::Filtered).collect();
    let variants = Variant::grid(&args.methods, &filtered);
    let total = plan.levels.len() * plan.seeds.len() * plan.noise_seeds as usize * variants.len();
    let bar = progress_bar(total);
    let backends = Backends::open(args.run.backend)?;
    let started = Instant::now();
    let records = run_benchmark(
        &config,
        &filter,
        &plan,
        &variants,
        &backends,
        args.run.threads,
        Hooks::done(&|| bar.inc(1)),
    )?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let summaries = summarize(&plan, &variants, &records);
    if let Some(shard) = args.shard {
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
