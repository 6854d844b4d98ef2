//! Draws the scaling benchmark (solve time against K) from criterion's saved estimates.
//!
//! `cargo bench -p mppi-benches --bench solve -- "scaling|mppi_generic"` first, then
//! `cargo run -p mppi-benches --bin scaling-plot -- [CRITERION_DIR [OUT_STEM]]`
//! (defaults `target/criterion` and `docs/figures/scaling`).

use std::path::{Path, PathBuf};

use mppi_plot::plotters::coord::Shift;
use mppi_plot::plotters::prelude::*;
use mppi_plot::{DrawResult, FONT, Figure, draw_legend, draw_mesh, line_key, render};

const GROUPS: [(&str, &str); 3] = [
    ("scaling_T40", "paper costs, 7 pedestrians, T = 40"),
    ("scaling_T100", "paper costs, 7 pedestrians, T = 100"),
    ("mppi_generic_diff_drive_T100", "MPPI-Generic diff-drive case, T = 100"),
];
const SAMPLES: [u32; 5] = [128, 512, 2048, 8192, 16384];

/// Median solve time (ms) of each K, per group.
struct Scaling(Vec<(&'static str, Vec<(f64, f64)>)>);

impl Figure for Scaling {
    const SIZE: (u32, u32) = (900, 600);

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .caption("solve time against K (rayon, 2 threads; log-log)", (FONT, 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(1.9..4.4, -1.3..1.5)?;
        draw_mesh(&mut chart, "log10 K (rollouts)", "log10 ms per solve", (14, 16), true)?;
        let colours = [BLUE, RED, RGBColor(44, 160, 44)];
        for ((name, points), colour) in self.0.iter().zip(colours) {
            let style = colour.stroke_width(2);
            let xy: Vec<(f64, f64)> = points.iter().map(|&(k, ms)| (k.log10(), ms.log10())).collect();
            chart.draw_series(xy.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
            chart
                .draw_series([PathElement::new(xy, style)])?
                .label(*name)
                .legend(line_key(style));
        }
        // Reference slope: time proportional to K.
        let grey = BLACK.mix(0.4).stroke_width(1);
        chart
            .draw_series([PathElement::new([(2.0, -1.2), (4.3, 1.1)], grey)])?
            .label("slope 1 (linear in K)")
            .legend(line_key(grey));
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 14, 0.9)
    }
}

fn median_ms(dir: &Path, group: &str, samples: u32) -> Result<f64, String> {
    let path = dir.join(group).join(samples.to_string()).join("new/estimates.json");
    let text = mppi::files::read_text(&path, mppi::files::MAX_PAGE_BYTES)
        .map_err(|e| format!("{e} (run the benchmark first)"))?;
    let json: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    json["median"]["point_estimate"]
        .as_f64()
        .map(|ns| ns / 1e6)
        .ok_or_else(|| format!("{}: no median", path.display()))
}

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().unwrap_or_else(|| "target/criterion".into()));
    let stem = PathBuf::from(args.next().unwrap_or_else(|| "docs/figures/scaling".into()));
    let series: Result<Vec<_>, String> = GROUPS
        .iter()
        .map(|&(group, label)| {
            let points = SAMPLES
                .iter()
                .map(|&k| Ok((f64::from(k), median_ms(&dir, group, k)?)))
                .collect::<Result<_, String>>()?;
            Ok((label, points))
        })
        .collect();
    match series
        .map_err(|e| e.to_string())
        .and_then(|s| render(&Scaling(s), &stem).map_err(|e| e.to_string()))
    {
        Ok(files) => files.iter().for_each(|f| println!("wrote {}", f.display())),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
