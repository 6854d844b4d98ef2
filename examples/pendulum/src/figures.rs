//! The swing-up figure (PNG and SVG): pole angle over time above cart position and force.
//!
//! Text is drawn with DejaVu Sans compiled into the binary (see [`mppi_plot`]), so the
//! figure renders on machines without fontconfig or any system font.

use std::ops::Range;
use std::path::{Path, PathBuf};

use mppi_plot::plotters::coord::Shift;
use mppi_plot::plotters::element::DashedPathElement;
use mppi_plot::plotters::prelude::*;
use mppi_plot::{Chart as TimeChart, DrawResult, FONT, Figure, draw_legend, draw_mesh, line_key, render};

/// Why the figure could not be written (shared by all the examples' figures).
pub use mppi_plot::FigureError;

use mppi_problems::pendulum::{HOLD_TIME, MAX_FORCE, RAIL, SwingUpRun, UPRIGHT_TOLERANCE};

/// Pixel size of the PNG (and of the SVG canvas).
pub const SIZE: (u32, u32) = (1200, 800);

const LINE: RGBColor = RGBColor(31, 119, 180);
const HOLD: RGBColor = RGBColor(44, 160, 44);

/// Writes `stem.png` and `stem.svg` and returns their paths.
pub fn plot_swing_up(run: &SwingUpRun, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
    render(&SwingUpFigure(run), stem)
}

/// The figure of one run.
struct SwingUpFigure<'a>(&'a SwingUpRun);

impl Figure for SwingUpFigure<'_> {
    const SIZE: (u32, u32) = SIZE;

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        draw(root, self.0)
    }
}

/// The angle made continuous: each step adds the wrapped change.
fn unwrap(line: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    let tau = std::f64::consts::TAU;
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(line.len());
    for (t, a) in line {
        let next = match out.last() {
            Some(&(_, prev)) => prev + ((a - prev + 0.5 * tau).rem_euclid(tau) - 0.5 * tau),
            None => a,
        };
        out.push((t, next));
    }
    out
}

/// One panel: lines over time with dashed horizontal guides.
fn panel<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    y_desc: &str,
    t_end: f64,
    y: Range<f64>,
    lines: Vec<Vec<(f64, f64)>>,
    guides: &[f64],
) -> Result<TimeChart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    let mut chart = ChartBuilder::on(area)
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(65)
        .build_cartesian_2d(0.0..t_end, y)?;
    draw_mesh(&mut chart, "time (s)", y_desc, (14, 16), true)?;
    chart.draw_series(
        guides
            .iter()
            .map(|&g| DashedPathElement::new([(0.0, g), (t_end, g)], 8, 6, BLACK.mix(0.6).stroke_width(1))),
    )?;
    chart.draw_series(lines.into_iter().map(|l| PathElement::new(l, LINE.stroke_width(2))))?;
    Ok(chart)
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, run: &SwingUpRun) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let outcome = match run.achieved_at {
        Some(t) => format!("upright (|theta| < {UPRIGHT_TOLERANCE} rad) for {HOLD_TIME} s by t = {t:.2} s"),
        None => "not held upright".into(),
    };
    let body = root
        .margin(10, 0, 0, 0)
        .titled(&format!("Cart-pole swing-up with MPPI: {outcome}"), (FONT, 26))?;
    let (top, bottom) = body.split_vertically(body.dim_in_pixel().1 / 2);
    let (cart, force) = bottom.split_horizontally(SIZE.0 / 2);
    let dt = f64::from(run.dt);
    let t_end = (run.states.len().saturating_sub(1) as f64 * dt).max(dt);
    let series = |f: &dyn Fn(&[f32; 4]) -> f32| -> Vec<(f64, f64)> {
        run.states
            .iter()
            .enumerate()
            .map(|(k, s)| (k as f64 * dt, f64::from(f(s))))
            .collect()
    };

    let tol = f64::from(UPRIGHT_TOLERANCE);
    let tau = std::f64::consts::TAU;
    let angle = unwrap(series(&|s| s[2]));
    let (lo, hi) = angle.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
        (lo.min(p.1), hi.max(p.1))
    });
    // Upright is every multiple of 2 pi; show those in range with their tolerance bands.
    let uprights: Vec<f64> = ((lo / tau).floor() as i32..=(hi / tau).ceil() as i32)
        .map(|k| f64::from(k) * tau)
        .filter(|u| (lo - 0.5..=hi + 0.5).contains(u))
        .collect();
    let guides: Vec<f64> = uprights.iter().flat_map(|u| [u - tol, u + tol]).collect();
    let final_upright = angle.last().map_or(0.0, |p| (p.1 / tau).round() * tau);
    let mut chart = panel(
        &top,
        "pole angle (rad), upright = 0 mod 2 pi",
        t_end,
        lo.min(final_upright) - 0.5..hi.max(final_upright) + 0.5,
        vec![angle],
        &guides,
    )?;
    if let Some(t) = run.achieved_at {
        let (t0, t1) = (f64::from(t) - f64::from(HOLD_TIME), f64::from(t));
        let band = [(t0, final_upright - tol), (t1, final_upright + tol)];
        chart
            .draw_series([Rectangle::new(band, HOLD.mix(0.3).filled())])?
            .label(format!("the {HOLD_TIME} s hold that achieves the task"))
            .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], HOLD.mix(0.3).filled()));
    }
    chart
        .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
        .label(format!(
            "upright +-{UPRIGHT_TOLERANCE} rad (dashed); hanging = pi mod 2 pi"
        ))
        .legend(line_key(BLACK.mix(0.6).stroke_width(1)));
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 15, 0.9)?;

    let rail = f64::from(RAIL);
    panel(
        &cart,
        "cart position (m)",
        t_end,
        -1.1 * rail..1.1 * rail,
        vec![series(&|s| s[0])],
        &[-rail, rail],
    )?;
    let f_max = f64::from(MAX_FORCE);
    let forces = run
        .forces
        .iter()
        .enumerate()
        .map(|(k, &f)| (k as f64 * dt, f64::from(f)))
        .collect();
    panel(
        &force,
        "force on the cart (N)",
        t_end,
        -1.1 * f_max..1.1 * f_max,
        vec![forces],
        &[-f_max, f_max],
    )?;
    Ok(())
}
