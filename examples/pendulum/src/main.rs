//! `pendulum`: swing a cart-pole up, print whether it was held upright, save the figure.
//!
//! Options: `--out DIR` (default `results/pendulum`), `--threads N` (default 2),
//! `--seed S`, `--samples K`, `--horizon T`, `--lambda L`, `--sigma NEWTONS`, `--no-figure`.

use std::num::NonZeroUsize;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use mppi_cpu::RayonBackend;
use mppi_harness::exit::{self, Exit};
use mppi_problems::pendulum::{HOLD_TIME, RAIL, SwingUp, UPRIGHT_TOLERANCE, run_swing_up};
use pendulum::figures::plot_swing_up;

/// Swings a cart-pole up with MPPI, prints whether it was held upright (exit code 0, or 3 when
/// not; 1 on a run error, 2 on a bad command line) and saves the figure as swing_up.png and
/// swing_up.svg into --out.
#[derive(Debug, Parser)]
#[command(
    override_usage = "pendulum [--out DIR] [--threads N] [--seed S] [--samples K] [--horizon T] [--lambda L] [--sigma N] [--no-figure]"
)]
struct Args {
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "results/pendulum")]
    out: PathBuf,
    /// Rayon worker threads (at least 1).
    #[arg(long, value_name = "N", default_value = "2")]
    threads: NonZeroUsize,
    /// MPPI noise seed (default: the swing-up settings').
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// MPPI samples per solve (default: the swing-up settings').
    #[arg(long, value_name = "K")]
    samples: Option<NonZeroUsize>,
    /// MPPI horizon in steps (default: the swing-up settings').
    #[arg(long, value_name = "T")]
    horizon: Option<NonZeroUsize>,
    /// MPPI temperature lambda (default: the swing-up settings').
    #[arg(long, value_name = "L")]
    lambda: Option<f32>,
    /// Standard deviation of the force noise in newtons (default: the swing-up settings').
    #[arg(long, value_name = "N")]
    sigma: Option<f32>,
    /// Skip the figure.
    #[arg(long)]
    no_figure: bool,
}

fn main() -> ExitCode {
    exit::finish(run(exit::parse()).map(Exit::achieved))
}

fn run(args: Args) -> Result<bool, Box<dyn std::error::Error>> {
    let mut settings = SwingUp::default();
    let mppi = &mut settings.mppi;
    mppi.seed = args.seed.unwrap_or(mppi.seed);
    mppi.samples = args.samples.map_or(mppi.samples, NonZeroUsize::get);
    mppi.horizon = args.horizon.map_or(mppi.horizon, NonZeroUsize::get);
    mppi.temperature = args.lambda.unwrap_or(mppi.temperature);
    if let Some(sigma) = args.sigma {
        mppi.noise.sigma = vec![sigma];
    }
    let (out, threads) = (args.out, args.threads.get());
    let c = &settings.mppi;
    println!(
        "task: swing the pole up from hanging and hold |theta| < {UPRIGHT_TOLERANCE} rad for {HOLD_TIME} s, \
         cart within +-{RAIL} m"
    );
    println!("MPPI: {}, rayon on {threads} threads", c.summary());
    // The output folder first: an unwritable one fails before the run.
    if !args.no_figure {
        mppi_plot::create_output_dir(&out)?;
    }
    let run = run_swing_up(&settings, RayonBackend::new(threads, mppi::kernel::DEFAULT_CHUNK)?)?;
    match run.achieved_at {
        Some(t) => println!("achieved: yes (upright for {HOLD_TIME} s by t = {t:.2} s)"),
        None if run.left_rail => println!("achieved: no (the cart left its rail)"),
        None => println!("achieved: no"),
    }
    let last = run.states.last().expect("the run has a state");
    println!(
        "after {:.1} s: theta {:+.3} rad, cart at {:+.3} m",
        (run.states.len() - 1) as f32 * run.dt,
        last[2],
        last[0]
    );
    println!(
        "solves: {}, mean cost {:.1}, mean time per solve {:.3} ms",
        run.solves.len(),
        run.solves.mean_cost(),
        run.solves.mean_ms()
    );
    if !args.no_figure {
        for path in plot_swing_up(&run, &out.join("swing_up"))? {
            println!("wrote {}", path.display());
        }
    }
    Ok(run.achieved_at.is_some())
}
