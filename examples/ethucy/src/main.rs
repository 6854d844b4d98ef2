//! `ethucy`: scores pedestrian predictors on ETH/UCY files with the standard protocol
//! (8 observed, 12 predicted frames; ADE, FDE) and writes table.md and results.json.

use std::path::PathBuf;

use clap::Parser;
use ethucy::eval::{self, Protocol, Score};
use mppi::Predictor;
use mppi_predictors::{CircularOrbit, ConstantTurnRate, ConstantVelocity};
use serde::Serialize;

/// Scores constant velocity (last step and observation mean), constant turn rate and circular
/// orbit predictors on ETH/UCY files; writes table.md and results.json into --out.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Args {
    /// Data files in the `frame id x y` format (repeatable or space separated).
    #[arg(long, num_args = 1.., required = true)]
    data: Vec<PathBuf>,
    /// Seconds per annotated frame (0.4: the benchmark convention).
    #[arg(long, default_value_t = 0.4)]
    frame_step: f64,
    /// Output folder.
    #[arg(long, default_value = "results/ethucy")]
    out: PathBuf,
}

/// One table row.
#[derive(Debug, Serialize)]
struct Row {
    file: String,
    predictor: String,
    #[serde(flatten)]
    score: Score,
}

fn main() {
    if let Err(e) = run(Args::parse()) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    let predictors: [(&str, Box<dyn Predictor>); 4] = [
        (
            "cv_last (ConstantVelocity window 1)",
            Box::new(ConstantVelocity { window: 1 }),
        ),
        (
            "cv_mean (ConstantVelocity window 7)",
            Box::new(ConstantVelocity { window: 7 }),
        ),
        ("constant_turn_rate (default)", Box::new(ConstantTurnRate::default())),
        ("circular_orbit (default fit)", Box::new(CircularOrbit::default())),
    ];
    let protocol = Protocol::default();
    let mut rows = Vec::new();
    for path in &args.data {
        let data = ethucy::load(path, args.frame_step)?;
        let windows = eval::windows(&data, &protocol);
        let file = path
            .file_name()
            .map_or(data.source.clone(), |n| n.to_string_lossy().into_owned());
        for (name, p) in &predictors {
            let score = eval::evaluate(&data, &windows, &protocol, p.as_ref())?;
            rows.push(Row {
                file: file.clone(),
                predictor: name.to_string(),
                score,
            });
        }
    }
    let mut table = format!(
        "Standard protocol: {} observed, {} predicted frames, frame step {} s.\n\n\
         | file | predictor | windows | pairs | ADE, m | FDE, m |\n|---|---|---|---|---|---|\n",
        protocol.observed, protocol.predicted, args.frame_step
    );
    for r in &rows {
        table += &format!(
            "| {} | {} | {} | {} | {:.3} | {:.3} |\n",
            r.file, r.predictor, r.score.windows, r.score.pairs, r.score.ade, r.score.fde
        );
    }
    print!("{table}");
    std::fs::create_dir_all(&args.out)?;
    std::fs::write(args.out.join("table.md"), &table)?;
    let json = serde_json::json!({
        "frame_step": args.frame_step,
        "protocol": protocol,
        "rows": rows,
    });
    std::fs::write(
        args.out.join("results.json"),
        serde_json::to_string_pretty(&json)? + "\n",
    )?;
    eprintln!("wrote {}", args.out.display());
    Ok(())
}
