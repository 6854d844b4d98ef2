//! `sampling-study`: runs the sampling comparison and writes `results.json` and `tables.md`
//! into `--out` (and, with `--write PAGE`, the tables into the page's generated block).

use std::num::{NonZeroU32, NonZeroUsize};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;
use mppi_harness::exit::{self, Exit};
use sampling_study::factors::{self, Factor};
use sampling_study::protocol::run_study;
use sampling_study::report::{replace_block, tables};
use sampling_study::study::{Budget, Row};
use sampling_study::task::Task;
use sampling_study::tasks::{CarLap, CartPole, ConfigRun, SocialNav, UNICYCLE_OBSTACLES};

/// Compares sampling strategies (the factors of `--factors`) on the car-lap, the cart-pole, a
/// config-run problem and the social-navigation benchmark, at equal K and at equal time.
#[derive(Debug, Parser)]
struct Args {
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "results/sampling-study")]
    out: PathBuf,
    /// Noise seeds per variant on the car-lap, the cart-pole and the config-run problem (at
    /// least 1).
    #[arg(long, value_name = "N", default_value = "20")]
    runs: NonZeroUsize,
    /// Social-navigation scene seeds per level (0..N, every level; at least 1).
    #[arg(long, value_name = "N", default_value = "100")]
    seeds: NonZeroU32,
    /// Runs in parallel (each on one thread; at least 1).
    #[arg(long, value_name = "N", default_value = "2")]
    threads: NonZeroUsize,
    /// The factors (a TOML file of `[[factor]]` tables; default: the built-in ones).
    #[arg(long, value_name = "FILE")]
    factors: Option<PathBuf>,
    /// The config-run problem (default: the shipped unicycle_obstacles.toml).
    #[arg(long, value_name = "FILE")]
    config_run: Option<PathBuf>,
    /// Also replace the generated block of this Markdown page with the tables (the page and
    /// its block are checked before the study runs).
    #[arg(long, value_name = "PAGE")]
    write: Option<PathBuf>,
}

fn main() -> ExitCode {
    let result: Result<(), Box<dyn std::error::Error>> = run(exit::parse()).map_err(|e| e as _);
    exit::finish(result.map(|()| Exit::Ok))
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    // The outputs first: a page without its block, or an unwritable folder, fails before the
    // study's minutes of work.
    mppi::files::create_dir(&args.out)?;
    if let Some(page) = &args.write {
        write_page(page, "")?;
    }
    let (runs, threads) = (args.runs.get(), args.threads.get());
    let factors: Vec<Factor> = match &args.factors {
        Some(path) => factors::parse(&mppi::files::read_config(path)?, &path.display().to_string())?,
        None => factors::parse(factors::BUILT_IN, "factors.toml")?,
    };
    let config_run = match &args.config_run {
        Some(path) => ConfigRun::new(&mppi::files::read_config(path)?, &file_name(path), runs)?,
        None => ConfigRun::new(UNICYCLE_OBSTACLES, "unicycle_obstacles", runs)?,
    };
    let (car, pole, crowd) = (
        CarLap { runs },
        CartPole { runs },
        SocialNav {
            seeds: args.seeds.get(),
        },
    );
    let tasks: Vec<&dyn Task> = vec![&car, &pole, &config_run, &crowd];
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    let study = run_study(&tasks, &factors, &pool, &log)?;
    let header = format!(
        "Measured by `{}` on {} ({} runs in parallel).",
        std::env::args().collect::<Vec<_>>().join(" "),
        cpu_name(),
        threads
    );
    let text = tables(&study, &header);
    mppi::files::write_file(&args.out.join("results.json"), serde_json::to_string_pretty(&study)?)?;
    mppi::files::write_file(&args.out.join("tables.md"), &text)?;
    if let Some(page) = &args.write {
        write_page(page, &text)?;
    }
    println!("{text}");
    Ok(())
}

fn log(row: &Row) {
    let budget = match row.budget {
        Budget::EqualSamples => "equal K",
        Budget::EqualTime => "equal time",
    };
    let s = &row.summary;
    eprintln!(
        "{:<20} {:<28} {budget:<10} K {:>5}: success {:>5.1} %, cost {:.4e}, smoothness {:.4}, {:.3} ms",
        row.task,
        row.variant,
        row.samples,
        100.0 * s.success_rate,
        s.mean_cost,
        s.smoothness,
        s.median_ms
    );
}

/// Replaces the generated block of the Markdown page `page` with `block`; an error names the
/// page. With an empty block, only checks: the page is read and its block found, and it is
/// opened for writing without being changed.
fn write_page(page: &Path, block: &str) -> Result<(), String> {
    let old = mppi::files::read_text(page, mppi::files::MAX_PAGE_BYTES).map_err(|e| format!("--write {e}"))?;
    let new = replace_block(&old, block).map_err(|e| format!("--write {}: {e}", page.display()))?;
    if block.is_empty() {
        let writable = std::fs::OpenOptions::new().append(true).open(page);
        return writable
            .map(drop)
            .map_err(|e| format!("--write {}: {e}", page.display()));
    }
    mppi::files::write_file(page, new).map_err(|e| format!("--write {e}"))
}

fn file_name(path: &std::path::Path) -> String {
    path.file_stem()
        .map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into())
}

/// The CPU's model name (Linux), or "an unnamed CPU".
fn cpu_name() -> String {
    mppi::files::read_text(Path::new("/proc/cpuinfo"), mppi::files::MAX_SYSTEM_FILE_BYTES)
        .ok()
        .and_then(|info| {
            info.lines().find_map(|l| {
                l.strip_prefix("model name")
                    .map(|r| r.trim_start_matches([' ', '\t', ':']).to_string())
            })
        })
        .unwrap_or_else(|| "an unnamed CPU".into())
}
