//! `config-run [--every N] [FILE.toml ...]`: runs each file (default: the shipped
//! `configs/unicycle_obstacles.toml`), printing every N-th step (default 10; 0: none) and a
//! summary. Exits with 3 when a run's check fails, 1 on a run error, 2 on a bad command line.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use mppi_harness::exit::{self, Exit};
use mppi_problems::config_run::{StepInfo, load, run};

/// Runs each problem file (default: the shipped configs/unicycle_obstacles.toml) and prints a
/// summary and whether its check passed (exit code 0, or 3 when a check fails; 1 on a run
/// error, 2 on a bad command line).
#[derive(Debug, Parser)]
#[command(override_usage = "config-run [--every N] [FILE.toml ...]")]
struct Args {
    /// Print every N-th step (0: print none).
    #[arg(long, value_name = "N", default_value_t = 10)]
    every: usize,
    /// The problem files (TOML).
    #[arg(value_name = "FILE.toml")]
    files: Vec<PathBuf>,
}

fn main() -> ExitCode {
    exit::finish(run_all(exit::parse()).map(Exit::achieved))
}

fn run_all(args: Args) -> Result<bool, Box<dyn std::error::Error>> {
    let (mut files, every) = (args.files, args.every);
    if files.is_empty() {
        files.push(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("configs/unicycle_obstacles.toml"));
    }
    let mut all_ok = true;
    for file in &files {
        let spec = load(file)?;
        println!("== {}", file.display());
        if !spec.description.is_empty() {
            println!("{}", spec.description.trim());
        }
        let m = &spec.mppi;
        println!(
            "dynamics {:?}; K = {}, T = {}, dt {} s, lambda {}; {} steps",
            spec.problem.dynamics, m.samples, m.horizon, m.dt, m.temperature, spec.steps
        );
        let print = |s: &StepInfo<'_>| {
            if every > 0 && s.step.is_multiple_of(every) {
                println!(
                    "  t {:6.2} s  state {:>28}  command {:>16}  cost {:10.2}  ess {:6.1}",
                    s.time,
                    format!("{:.3?}", s.state),
                    format!("{:.3?}", s.command),
                    s.cost,
                    s.effective_samples
                );
            }
        };
        let result = run(&spec, print).map_err(|e| format!("{}: {e}", file.display()))?;
        println!(
            "cost terms: {}; backend {}",
            result.cost_names.join(", "),
            result.backend
        );
        let last = result.states.last().expect("the run has a state");
        println!("final state {last:.3?} after {} steps", result.solves.len());
        if result.min_obstacle_distance.is_finite() {
            println!("closest obstacle: {:.3} m", result.min_obstacle_distance);
        }
        match result.succeeded(&spec) {
            Some(ok) => {
                let outcome = match (result.reached_at, result.contact_at) {
                    (_, Some(t)) => format!("contact at {t:.2} s"),
                    (Some(t), None) => format!("goal reached at {t:.2} s"),
                    (None, None) => "goal not reached".into(),
                };
                println!("achieved: {} ({outcome})", if ok { "yes" } else { "no" });
                all_ok &= ok;
            }
            None => println!("(no check)"),
        }
        println!(
            "mean cost {:.2}, mean time per solve {:.3} ms",
            result.solves.mean_cost(),
            result.solves.mean_ms()
        );
    }
    Ok(all_ok)
}
