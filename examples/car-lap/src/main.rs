//! `car-lap`: drive one lap, print whether the task was achieved, save the figure.
//!
//! Options: `--out DIR` (default `results/car-lap`), `--threads N` (default 2),
//! `--seed S`, `--samples K`, `--no-figure`.

use std::num::NonZeroUsize;
use std::path::PathBuf;
use std::process::ExitCode;

use car_lap::figures::plot_lap;
use clap::Parser;
use mppi_cpu::RayonBackend;
use mppi_harness::exit::{self, Exit};
use mppi_problems::car_lap::lap::{LapConfig, run_lap};

/// Drives one lap of the track with MPPI, prints whether the task was achieved (exit code 0,
/// or 3 when not; 1 on a run error, 2 on a bad command line) and saves the figure as lap.png
/// and lap.svg into --out.
#[derive(Debug, Parser)]
#[command(override_usage = "car-lap [--out DIR] [--threads N] [--seed S] [--samples K] [--no-figure]")]
struct Args {
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "results/car-lap")]
    out: PathBuf,
    /// Rayon worker threads (at least 1).
    #[arg(long, value_name = "N", default_value = "2")]
    threads: NonZeroUsize,
    /// MPPI noise seed (default: the lap config's).
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// MPPI samples per solve (default: the lap config's).
    #[arg(long, value_name = "K")]
    samples: Option<NonZeroUsize>,
    /// Skip the figure.
    #[arg(long)]
    no_figure: bool,
}

fn main() -> ExitCode {
    exit::finish(run(exit::parse()).map(Exit::achieved))
}

fn run(args: Args) -> Result<bool, Box<dyn std::error::Error>> {
    let mut config = LapConfig::default();
    config.mppi.seed = args.seed.unwrap_or(config.mppi.seed);
    config.mppi.samples = args.samples.map_or(config.mppi.samples, NonZeroUsize::get);
    let (out, threads) = (args.out, args.threads.get());
    let c = &config.mppi;
    println!(
        "task: one lap of a {:.1} m track ({:.0} m wide, bends of {:.1} m radius) among {} obstacles \
         without contact (car disc {:.2} m)",
        config.track.length(),
        2.0 * config.track.half_width,
        config.track.corner_radius,
        config.obstacles.len(),
        config.robot_radius,
    );
    println!("MPPI: {}, rayon on {threads} threads", c.summary());
    // The output folder first: an unwritable one fails before the run.
    if !args.no_figure {
        mppi_plot::create_output_dir(&out)?;
    }
    let backend = RayonBackend::new(threads, mppi::kernel::DEFAULT_CHUNK)?;
    let result = run_lap(&config, backend)?;
    println!("achieved: {}", if result.achieved { "yes" } else { "no" });
    match (result.lap_time, result.contact) {
        (Some(t), _) => println!("lap time: {t:.2} s"),
        (None, Some((contact, t))) => println!("contact: {contact:?} at {t:.2} s"),
        (None, None) => println!("lap not completed within {} s", config.time_limit),
    }
    println!(
        "closest approach: {:.3} m to an obstacle, {:.3} m to an edge (car's disc)",
        result.min_obstacle_gap, result.min_edge_gap
    );
    println!(
        "solves: {}, mean cost {:.1}, mean time per solve {:.3} ms",
        result.solves.len(),
        result.solves.mean_cost(),
        result.solves.mean_ms()
    );
    if !args.no_figure {
        for path in plot_lap(&config, &result, &out.join("lap"))? {
            println!("wrote {}", path.display());
        }
    }
    Ok(result.achieved)
}
