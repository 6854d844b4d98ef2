//! `car-lap`: drive one lap, print whether the task was achieved, save the figure.
//!
//! Options: `--out DIR` (default `results/car-lap`), `--threads N` (default 2),
//! `--seed S`, `--samples K`, `--no-figure`.

use std::path::PathBuf;
use std::process::ExitCode;

use car_lap::figures::plot_lap;
use car_lap::lap::{LapConfig, run_lap};
use mppi_cpu::RayonBackend;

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
    let mut config = LapConfig::default();
    let (mut out, mut threads, mut figure) = (PathBuf::from("results/car-lap"), 2, true);
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = || args.next().ok_or_else(|| format!("{arg} needs a value"));
        match arg.as_str() {
            "--out" => out = PathBuf::from(value()?),
            "--threads" => threads = value()?.parse()?,
            "--seed" => config.mppi.seed = value()?.parse()?,
            "--samples" => config.mppi.samples = value()?.parse()?,
            "--no-figure" => figure = false,
            "-h" | "--help" => {
                println!("car-lap [--out DIR] [--threads N] [--seed S] [--samples K] [--no-figure]");
                return Ok(true);
            }
            other => return Err(format!("unknown option {other} (try --help)").into()),
        }
    }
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
    println!(
        "MPPI: K = {}, T = {} ({:.2} s at dt {} s), lambda {}, seed {}, rayon on {threads} threads",
        c.samples,
        c.horizon,
        c.horizon as f32 * c.dt,
        c.dt,
        c.temperature,
        c.seed
    );
    let backend = RayonBackend::new(threads, RayonBackend::DEFAULT_CHUNK)?;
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
        result.solve_times.len(),
        result.mean_cost(),
        result.mean_solve_ms()
    );
    if figure {
        std::fs::create_dir_all(&out)?;
        for path in plot_lap(&config, &result, &out.join("lap"))? {
            println!("wrote {}", path.display());
        }
    }
    Ok(result.achieved)
}
