//! `map-nav`: drive through the office map, print the outcome, save the figure.
//!
//! Options: `--out DIR` (default `results/map-nav`), `--threads N` (default 2), `--seed S`,
//! `--samples K`, `--close-door` (door B closes as the robot passes x = 0),
//! `--without-navigation` (the costmaps and the terminal pull alone, which stall at a wall),
//! `--no-figure`, `--write-map DIR` (write the shipped map again and exit).

use std::num::NonZeroUsize;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use map_nav::figures::plot_nav;
use map_nav::nav::{DoorClosing, NavConfig, run_nav};
use map_nav::office;
use mppi_cpu::RayonBackend;
use mppi_harness::exit::{self, Exit};

/// Drives a unicycle from the lower-left room of the office map to the upper-right one with
/// MPPI and the costmap cost, prints whether it reached the goal (exit code 0, or 3 when not;
/// 1 on a run error, 2 on a bad command line) and saves the figure as map-nav.png and
/// map-nav.svg (map-nav-door.* with --close-door) into --out.
#[derive(Debug, Parser)]
#[command(
    override_usage = "map-nav [--out DIR] [--threads N] [--seed S] [--samples K] [--close-door] [--without-navigation] [--no-figure] [--write-map DIR]"
)]
struct Args {
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "results/map-nav")]
    out: PathBuf,
    /// Rayon worker threads (at least 1).
    #[arg(long, value_name = "N", default_value = "2")]
    threads: NonZeroUsize,
    /// MPPI noise seed (default: the task's).
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// MPPI samples per solve (default: the task's).
    #[arg(long, value_name = "K")]
    samples: Option<NonZeroUsize>,
    /// Close door B (corridor to the goal's room) as the robot passes x = 0: the map changes
    /// through the parts' handles and the robot has to take doors C and D.
    #[arg(long)]
    close_door: bool,
    /// Weight 0 for the navigation function: the costmaps and the terminal pull alone, the
    /// setup that stalls at a wall.
    #[arg(long)]
    without_navigation: bool,
    /// Skip the figure.
    #[arg(long)]
    no_figure: bool,
    /// Write office.yaml and office.pgm into DIR (the generator of the shipped map) and exit.
    #[arg(long, value_name = "DIR")]
    write_map: Option<PathBuf>,
}

fn main() -> ExitCode {
    exit::finish(run(exit::parse()).map(Exit::achieved))
}

fn run(args: Args) -> Result<bool, Box<dyn std::error::Error>> {
    if let Some(dir) = args.write_map {
        println!("wrote {}", office::write(&dir)?.display());
        return Ok(true);
    }
    let mut config = NavConfig::default();
    config.mppi.seed = args.seed.unwrap_or(config.mppi.seed);
    config.mppi.samples = args.samples.map_or(config.mppi.samples, NonZeroUsize::get);
    if args.without_navigation {
        config.weights.route = 0.0;
    }
    config.door_closing = args.close_door.then_some(DoorClosing {
        door: office::DOOR_B,
        when_x: 0.0,
    });
    let i = &config.inflation;
    println!(
        "task: from ({:.1}, {:.1}) to ({:.1}, {:.1}) on {} without entering an occupied cell; \
         inflation {:.2} m inscribed, {:.2} m radius",
        config.start[0],
        config.start[1],
        config.goal[0],
        config.goal[1],
        config.map.display(),
        i.inscribed_radius,
        i.radius
    );
    println!("MPPI: {}, rayon on {} threads", config.mppi.summary(), args.threads);
    // The output folder first: an unwritable one fails before the run.
    if !args.no_figure {
        mppi_plot::create_output_dir(&args.out)?;
    }
    let backend = RayonBackend::new(args.threads.get(), mppi::kernel::DEFAULT_CHUNK)?;
    let result = run_nav(&config, backend)?;
    let time = result.steps as f32 * config.mppi.dt;
    if result.reached {
        println!("reached: yes, in {} steps ({time:.1} s)", result.steps);
    } else {
        let [x, y, _] = *result.states.last().expect("the start state is recorded");
        let left = (x - config.goal[0]).hypot(y - config.goal[1]);
        println!(
            "reached: no, {} steps ({time:.1} s), ended at ({x:.2}, {y:.2}), {left:.2} m from the goal",
            result.steps
        );
    }
    if let Some(step) = result.door_closed_at {
        println!("door B closed after step {step}");
    }
    println!("min clearance to an occupied cell: {:.3} m", result.min_clearance());
    println!(
        "solves: {}, mean cost {:.1}, mean time per solve {:.3} ms",
        result.solves.len(),
        result.solves.mean_cost(),
        result.solves.mean_ms()
    );
    if !args.no_figure {
        let unknown = config.unknown_cells()?;
        let stem = if args.close_door { "map-nav-door" } else { "map-nav" };
        for path in plot_nav(&config, &result, &unknown, &args.out.join(stem))? {
            println!("wrote {}", path.display());
        }
    }
    Ok(result.reached)
}
