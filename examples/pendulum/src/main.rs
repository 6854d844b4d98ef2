//! `pendulum`: swing a cart-pole up, print whether it was held upright, save the figure.
//!
//! Options: `--out DIR` (default `results/pendulum`), `--threads N` (default 2),
//! `--seed S`, `--samples K`, `--horizon T`, `--lambda L`, `--sigma NEWTONS`, `--no-figure`.

use std::path::PathBuf;
use std::process::ExitCode;

use mppi_cpu::RayonBackend;
use pendulum::figures::plot_swing_up;
use pendulum::{HOLD_TIME, RAIL, SwingUp, UPRIGHT_TOLERANCE, run_swing_up};

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(2),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<bool, Box<dyn std::error::Error>> {
    let mut settings = SwingUp::default();
    let (mut out, mut threads, mut figure) = (PathBuf::from("results/pendulum"), 2, true);
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = || args.next().ok_or_else(|| format!("{arg} needs a value"));
        match arg.as_str() {
            "--out" => out = PathBuf::from(value()?),
            "--threads" => threads = value()?.parse()?,
            "--seed" => settings.mppi.seed = value()?.parse()?,
            "--samples" => settings.mppi.samples = value()?.parse()?,
            "--horizon" => settings.mppi.horizon = value()?.parse()?,
            "--lambda" => settings.mppi.temperature = value()?.parse()?,
            "--sigma" => settings.mppi.noise_sigma = vec![value()?.parse()?],
            "--no-figure" => figure = false,
            "-h" | "--help" => {
                println!(
                    "pendulum [--out DIR] [--threads N] [--seed S] [--samples K] [--horizon T] [--lambda L] [--sigma N] [--no-figure]"
                );
                return Ok(true);
            }
            other => return Err(format!("unknown option {other} (try --help)").into()),
        }
    }
    let c = &settings.mppi;
    println!(
        "task: swing the pole up from hanging and hold |theta| < {UPRIGHT_TOLERANCE} rad for {HOLD_TIME} s, \
         cart within +-{RAIL} m"
    );
    println!(
        "MPPI: K = {}, T = {} ({:.2} s at dt {} s), lambda {}, seed {}, rayon on {threads} threads",
        c.samples,
        c.horizon,
        c.horizon as f32 * c.dt,
        c.dt,
        c.temperature,
        c.seed
    );
    let run = run_swing_up(&settings, RayonBackend::new(threads, RayonBackend::DEFAULT_CHUNK)?)?;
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
        run.solve_times.len(),
        run.mean_cost(),
        run.mean_solve_ms()
    );
    if figure {
        std::fs::create_dir_all(&out)?;
        for path in plot_swing_up(&run, &out.join("swing_up"))? {
            println!("wrote {}", path.display());
        }
    }
    Ok(run.achieved_at.is_some())
}
