//! `sampling-study`: runs the sampling comparison and writes `results.json` and `tables.md`
//! into `--out` (and, with `--write PAGE`, the tables into the page's generated block).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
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
    /// Noise seeds per variant on the car-lap, the cart-pole and the config-run problem.
    #[arg(long, value_name = "N", default_value_t = 20)]
    runs: usize,
    /// Social-navigation scene seeds per level (0..N, every level).
    #[arg(long, value_name = "N", default_value_t = 100)]
    seeds: u32,
    /// Runs in parallel (each on one thread).
    #[arg(long, value_name = "N", default_value_t = 2)]
    threads: usize,
    /// The factors (a TOML file of `[[factor]]` tables; default: the built-in ones).
    #[arg(long, value_name = "FILE")]
    factors: Option<PathBuf>,
    /// The config-run problem (default: the shipped unicycle_obstacles.toml).
    #[arg(long, value_name = "FILE")]
    config_run: Option<PathBuf>,
    /// Also replace the generated block of this Markdown page with the tables.
    #[arg(long, value_name = "PAGE")]
    write: Option<PathBuf>,
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sampling-study: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let factors: Vec<Factor> = match &args.factors {
        Some(path) => factors::parse(&mppi::files::read_config(path)?, &path.display().to_string())?,
        None => factors::parse(factors::BUILT_IN, "factors.toml")?,
    };
    let config_run = match &args.config_run {
        Some(path) => ConfigRun::new(&mppi::files::read_config(path)?, &file_name(path), args.runs)?,
        None => ConfigRun::new(UNICYCLE_OBSTACLES, "unicycle_obstacles", args.runs)?,
    };
    let (car, pole, crowd) = (
        CarLap { runs: args.runs },
        CartPole { runs: args.runs },
        SocialNav { seeds: args.seeds },
    );
    let tasks: Vec<&dyn Task> = vec![&car, &pole, &config_run, &crowd];
    let pool = rayon::ThreadPoolBuilder::new().num_threads(args.threads).build()?;
    let study = run_study(&tasks, &factors, &pool, &log)?;
    let header = format!(
        "Measured by `{}` on {} ({} runs in parallel).",
        std::env::args().collect::<Vec<_>>().join(" "),
        cpu_name(),
        args.threads
    );
    let text = tables(&study, &header);
    std::fs::create_dir_all(&args.out)?;
    std::fs::write(args.out.join("results.json"), serde_json::to_string_pretty(&study)?)?;
    std::fs::write(args.out.join("tables.md"), &text)?;
    if let Some(page) = &args.write {
        let old = std::fs::read_to_string(page)?;
        std::fs::write(
            page,
            replace_block(&old, &text).map_err(|e| format!("{}: {e}", page.display()))?,
        )?;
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

fn file_name(path: &std::path::Path) -> String {
    path.file_stem()
        .map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into())
}

/// The CPU's model name (Linux), or "an unnamed CPU".
fn cpu_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            info.lines().find_map(|l| {
                l.strip_prefix("model name")
                    .map(|r| r.trim_start_matches([' ', '\t', ':']).to_string())
            })
        })
        .unwrap_or_else(|| "an unnamed CPU".into())
}
