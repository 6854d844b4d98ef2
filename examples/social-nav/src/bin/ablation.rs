//! `ablation`: the conservatism study. Runs every preset of a folder (one table row each) on
//! the same scenes under each perception mode and writes one markdown table per mode,
//! `ablation.json`, `episodes_<mode>.csv`, and the figures comparing two rows on one scene.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Parser;
use social_nav::ablation::{AblationRow, PerceptionMode, compared_presets, load_presets, markdown};
use social_nav::backend::Backends;
use social_nav::benchmark::{EpisodeRecord, noise_seed, run_benchmark, summarize};
use social_nav::cli::{RunArgs, progress_bar, reject_duplicates};
use social_nav::config::BenchmarkConfig;
use social_nav::episode::{Outcome, Recording, run_episode};
use social_nav::figures::{plot_episode, plot_planning_snapshot};
use social_nav::output;
use social_nav::scenario::{Level, generate};

/// Runs each preset of --presets (one method each) for each --modes and writes the tables
/// (markdown and JSON) and figures into --out.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Args {
    #[command(flatten)]
    run: RunArgs,
    /// Folder of presets, one table row each, in file-name order.
    #[arg(long, default_value = "examples/social-nav/configs/ablation")]
    presets: PathBuf,
    /// Perception modes, comma-separated: `oracle` or `cv-SIGMA`.
    #[arg(long, value_delimiter = ',', default_value = "oracle,cv-0.05,cv-0.1")]
    modes: Vec<PerceptionMode>,
    /// Run only these rows (method names, comma-separated); default: every preset.
    #[arg(long, value_delimiter = ',')]
    rows: Vec<String>,
    /// Output folder.
    #[arg(long, default_value = "results/ablation")]
    out: PathBuf,
    /// The two rows (method names) the figures compare: the published one, then the variant.
    #[arg(long, value_delimiter = ',', default_value = "pgif,pgif+adaptive+uncertainty+core")]
    compare: Vec<String>,
    /// Level of the figures' scene.
    #[arg(long, default_value = "hard")]
    figure_level: Level,
    /// Seed of the figures' scene; default: the first seed of the run where the first compared
    /// row times out and the second succeeds under the first mode (or the first seed).
    #[arg(long)]
    figure_seed: Option<u32>,
    /// Planning step of the planning-snapshot figures.
    #[arg(long, default_value_t = 40)]
    figure_step: usize,
    /// Skip the figures.
    #[arg(long)]
    no_figures: bool,
}

fn main() {
    if let Err(e) = run(Args::parse()) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    if args.run.config.is_some() {
        return Err("ablation takes its configs from --presets, not --config".into());
    }
    if args.modes.is_empty() {
        return Err("--modes needs at least one mode".into());
    }
    let plan = args.run.plan()?;
    let mut presets = load_presets(&args.presets)?;
    if !args.rows.is_empty() {
        if let Some(missing) = args
            .rows
            .iter()
            .find(|r| !presets.iter().any(|(_, c)| &c.methods[0].name == *r))
        {
            return Err(format!(
                "--rows: no preset in {} has a method named `{missing}`",
                args.presets.display()
            )
            .into());
        }
        presets.retain(|(_, c)| args.rows.contains(&c.methods[0].name));
    }
    reject_duplicates("--rows", &args.rows)?;
    reject_duplicates("--modes", &args.modes.iter().map(|m| m.label()).collect::<Vec<_>>())?;
    if !args.no_figures {
        compared_presets(&args.compare, &presets)?;
    }
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let per_preset = plan.levels.len() * plan.seeds.len() * plan.noise_seeds as usize;
    let bar = progress_bar(per_preset * presets.len() * args.modes.len());
    let backends = Backends::open(args.run.backend)?;
    let started = Instant::now();
    let mut all_rows = Vec::new();
    let mut first_records = Vec::new();
    let mut files = Vec::new();
    for (m, &mode) in args.modes.iter().enumerate() {
        let mut rows = Vec::new();
        let mut records = Vec::new();
        for (path, _) in &presets {
            let mut config = BenchmarkConfig::load(path)?;
            mode.apply(&mut config);
            args.run.apply_pedestrians(&mut config);
            let recs = run_benchmark(&config, &plan, &backends, args.run.threads, &|| bar.inc(1))?;
            for s in summarize(&config, &plan, &recs) {
                rows.push(AblationRow::new(mode, path.display().to_string(), s, &recs));
            }
            records.extend(recs);
        }
        let label = mode.label();
        let table = markdown(&rows);
        bar.suspend(|| println!("## {label}\n\n{table}"));
        files.push(write(&args.out, &format!("table_{label}.md"), &table)?);
        files.push(write(
            &args.out,
            &format!("episodes_{label}.csv"),
            &output::episodes_csv(&records),
        )?);
        if m == 0 {
            first_records = records;
        }
        all_rows.extend(rows);
    }
    bar.finish_and_clear();
    files.push(write(
        &args.out,
        "ablation.json",
        &serde_json::to_string_pretty(&all_rows)?,
    )?);
    if !args.no_figures {
        files.extend(figures(&args, &presets, &first_records, &backends)?);
    }
    println!(
        "{} episodes in {:.1} s wall time.",
        per_preset * presets.len() * args.modes.len(),
        started.elapsed().as_secs_f64()
    );
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

fn write(dir: &Path, name: &str, contents: &str) -> Result<PathBuf, String> {
    let path = dir.join(name);
    std::fs::write(&path, contents).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

/// Traces and planning snapshots of the two compared rows on one scene, under the first mode.
fn figures(
    args: &Args,
    presets: &[(PathBuf, BenchmarkConfig)],
    records: &[EpisodeRecord],
    backends: &Backends,
) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    let [(published, published_path), (variant, variant_path)] = compared_presets(&args.compare, presets)?;
    let outcome = |method: &str, seed: u32| {
        records
            .iter()
            .find(|r| r.method == method && r.level == args.figure_level && r.seed == seed && r.repeat == 0)
            .map(|r| r.result.outcome)
    };
    let mut seeds = args.run.seed_range()?;
    let seed = args.figure_seed.unwrap_or_else(|| {
        seeds
            .find(|&s| outcome(published, s) == Some(Outcome::Timeout) && outcome(variant, s) == Some(Outcome::Success))
            .unwrap_or(args.run.first_seed)
    });
    let scene = generate(args.figure_level, seed);
    let mut files = Vec::new();
    for (name, path) in [(published, published_path), (variant, variant_path)] {
        let mut config = BenchmarkConfig::load(path)?;
        args.modes[0].apply(&mut config);
        let recording = Recording {
            trace: true,
            snapshot_step: Some(args.figure_step),
            rollout_stride: 4,
            ..Recording::default()
        };
        let episode = run_episode(
            &config,
            &config.methods[0],
            &scene,
            noise_seed(seed, 0),
            backends.make(),
            recording,
        )?;
        let stem = name.replace('+', "_");
        let trace = episode.trace.expect("recorded");
        files.extend(plot_episode(&trace, &args.out.join(format!("ablation_{stem}_trace")))?);
        if let Some(snap) = episode.snapshot {
            files.extend(plot_planning_snapshot(
                &snap,
                &args.out.join(format!("ablation_{stem}_step")),
            )?);
        }
    }
    Ok(files)
}
