//! PNG and SVG figures of the social-navigation benchmark: planning snapshots and whole
//! episodes ([`mppi_social::figure_data`]).
//!
//! Text is drawn with DejaVu Sans compiled into the binary (see [`mppi_plot`]), so figures
//! render on machines without fontconfig or any system font.

use std::ops::{Deref, Range};
use std::path::{Path, PathBuf};

use mppi_plot::plotters::coord::Shift;
use mppi_plot::plotters::element::DashedPathElement;
use mppi_plot::plotters::prelude::*;
use mppi_plot::{Chart as MetricChart, DrawResult, FONT, Figure, circle, draw_legend, draw_mesh, line_key, render};
use mppi_social::figure_data::{EpisodeTrace, Heatmap, PlanningSnapshot};

/// Why a figure could not be produced (shared by all the examples' figures).
pub use mppi_plot::FigureError;

/// Pixel size of [`plot_planning_snapshot`]'s PNG (and of its SVG canvas).
pub const SNAPSHOT_SIZE: (u32, u32) = (1600, 720);
/// Pixel size of [`plot_episode`]'s PNG (and of its SVG canvas).
pub const EPISODE_SIZE: (u32, u32) = (1400, 720);

/// Pedestrian disc radius drawn to scale (m).
const PEDESTRIAN_RADIUS: f64 = 0.3;
/// Robot disc radius drawn to scale (m).
const ROBOT_RADIUS: f64 = 0.25;
/// Goal tolerance drawn around the goal (m).
const GOAL_RADIUS: f64 = 0.5;
/// The log colour scale spans this many decades below the field's maximum.
const LOG_DECADES: f64 = 6.0;

const MARGIN: u32 = 24;
const X_LABEL_AREA: u32 = 50;
const Y_LABEL_AREA: u32 = 60;
const BAR_WIDTH: u32 = 130;

const ROBOT_COLOUR: RGBColor = RGBColor(31, 119, 180);
const PEDESTRIAN_COLOUR: RGBColor = RGBColor(230, 120, 20);
const CHOSEN_COLOUR: RGBColor = RGBColor(214, 39, 40);
const GOAL_COLOUR: RGBColor = RGBColor(30, 150, 50);

/// Writes `stem.png` and `stem.svg`: rollouts and plan on the left, the field on the right.
pub fn plot_planning_snapshot(snap: &PlanningSnapshot, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
    validate(&snap.field)?;
    render(&SnapshotFigure(snap), stem)
}

/// Writes `stem.png` and `stem.svg`: robot and pedestrian traces with a dot every second.
pub fn plot_episode(trace: &EpisodeTrace, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
    if !(trace.dt.is_finite() && trace.dt > 0.0) {
        return Err(FigureError::InvalidData(format!(
            "episode dt must be positive, got {}",
            trace.dt
        )));
    }
    render(&TraceFigure(trace), stem)
}

/// A [`PlanningSnapshot`] as a [`Figure`].
struct SnapshotFigure<'a>(&'a PlanningSnapshot);

impl Deref for SnapshotFigure<'_> {
    type Target = PlanningSnapshot;

    fn deref(&self) -> &PlanningSnapshot {
        self.0
    }
}

/// An [`EpisodeTrace`] as a [`Figure`].
struct TraceFigure<'a>(&'a EpisodeTrace);

impl Deref for TraceFigure<'_> {
    type Target = EpisodeTrace;

    fn deref(&self) -> &EpisodeTrace {
        self.0
    }
}

/// Checks that `field` is a non-empty grid with one value per cell.
fn validate(field: &Heatmap) -> Result<(), FigureError> {
    let invalid = |msg: String| Err(FigureError::InvalidData(msg));
    if field.nx == 0 || field.ny == 0 {
        return invalid(format!("heat map grid is {} x {}", field.nx, field.ny));
    }
    if field.values.len() != field.nx * field.ny {
        return invalid(format!(
            "heat map has {} values for a {} x {} grid",
            field.values.len(),
            field.nx,
            field.ny
        ));
    }
    if !(field.x_min < field.x_max && field.y_min < field.y_max) {
        return invalid(format!(
            "heat map extent x [{}, {}], y [{}, {}] is empty",
            field.x_min, field.x_max, field.y_min, field.y_max
        ));
    }
    Ok(())
}

impl Figure for SnapshotFigure<'_> {
    const SIZE: (u32, u32) = SNAPSHOT_SIZE;

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let body = root.margin(10, 0, 0, 0).titled(&self.title, (FONT, 30))?;
        let (left, right) = body.split_horizontally(SNAPSHOT_SIZE.0 / 2);

        let robot_xy = [self.robot[0], self.robot[1]];
        let mut bounds = Bounds::around([robot_xy, self.goal]);
        bounds.extend(self.rollouts.iter().flatten());
        bounds.extend(&self.chosen);
        bounds.extend(&self.pedestrians);
        bounds.extend(self.predictions.iter().flatten());

        let left = left.titled("sampled rollouts, plan and predictions", (FONT, 22))?;
        let mut chart = metric_chart(&left, bounds.padded(0.8))?;
        draw_mesh(&mut chart, "x (m)", "y (m)", (15, 18), true)?;

        // Keep the sample cloud readable whether there are 30 rollouts or 512.
        let alpha = (8.0 / self.rollouts.len().max(1) as f64).clamp(0.04, 0.3);
        let rollout_style = ROBOT_COLOUR.mix(alpha).stroke_width(1);
        let anno = chart.draw_series(self.rollouts.iter().map(|r| path(r, rollout_style)))?;
        if !self.rollouts.is_empty() {
            let legend_style = ROBOT_COLOUR.mix(0.5).stroke_width(1);
            anno.label(format!("{} rollouts", self.rollouts.len()))
                .legend(line_key(legend_style));
        }
        let prediction_style = PEDESTRIAN_COLOUR.stroke_width(2);
        let anno = chart.draw_series(
            self.predictions
                .iter()
                .map(|p| DashedPathElement::new(p.iter().map(xy), 6, 4, prediction_style)),
        )?;
        if !self.predictions.is_empty() {
            anno.label("predicted pedestrian paths")
                .legend(line_key(prediction_style));
        }
        let chosen_style = CHOSEN_COLOUR.stroke_width(4);
        chart
            .draw_series([path(&self.chosen, chosen_style)])?
            .label("chosen trajectory")
            .legend(line_key(chosen_style));
        self.draw_agents(&mut chart, PEDESTRIAN_COLOUR, ROBOT_COLOUR)?;
        draw_goal(&mut chart, self.goal)?;
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 16, 0.85)?;

        let field = &self.field;
        let scale = ColourScale::of(&field.values);
        let right = right.titled(&format!("cost field, {}", scale.caption()), (FONT, 22))?;
        let (heat, bar) = right.split_horizontally(right.dim_in_pixel().0 - BAR_WIDTH);
        let field_bounds = Bounds {
            x: (field.x_min, field.x_max),
            y: (field.y_min, field.y_max),
        };
        let mut chart = metric_chart(&heat, field_bounds)?;
        draw_mesh(&mut chart, "x (m)", "y (m)", (15, 18), false)?;
        chart.draw_series(heat_cells(field, &scale))?;
        self.draw_agents(&mut chart, WHITE, RED)?;
        colour_bar(&bar, &scale)
    }
}

impl SnapshotFigure<'_> {
    /// Pedestrians with velocity arrows and the robot with its heading.
    fn draw_agents<DB: DrawingBackend>(
        &self,
        chart: &mut MetricChart<'_, DB>,
        pedestrian: RGBColor,
        robot: RGBColor,
    ) -> DrawResult<DB> {
        let disc_style = pedestrian.mix(0.45).filled();
        let anno = chart.draw_series(
            self.pedestrians
                .iter()
                .map(|&p| Polygon::new(circle(p, PEDESTRIAN_RADIUS), disc_style)),
        )?;
        if !self.pedestrians.is_empty() {
            anno.label("pedestrians (0.3 m), 1 s of velocity")
                .legend(move |(x, y)| Circle::new((x + 10, y), 6, disc_style));
        }
        let arrow_style = pedestrian.stroke_width(2);
        chart.draw_series(
            self.pedestrians
                .iter()
                .zip(&self.pedestrian_velocities)
                .map(|(&p, &v)| arrow(p, [p[0] + v[0], p[1] + v[1]], arrow_style)),
        )?;

        let [x, y, heading] = self.robot;
        let robot_style = robot.stroke_width(3);
        chart
            .draw_series([Polygon::new(circle([x, y], ROBOT_RADIUS), robot.filled())])?
            .label("robot and heading")
            .legend(move |(x, y)| Circle::new((x + 10, y), 6, robot.filled()));
        let tip = [x + 0.8 * heading.cos(), y + 0.8 * heading.sin()];
        chart.draw_series([arrow([x, y], tip, robot_style)])?;
        Ok(())
    }
}

impl Figure for TraceFigure<'_> {
    const SIZE: (u32, u32) = EPISODE_SIZE;

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let title = format!("{}: {}", self.title, self.outcome);
        let body = root.margin(10, 0, 0, 0).titled(&title, (FONT, 30))?;
        let (main, bar) = body.split_horizontally(EPISODE_SIZE.0 - BAR_WIDTH);

        let mut bounds = Bounds::around([self.goal]);
        bounds.extend(&self.robot);
        bounds.extend(self.pedestrians.iter().flatten());
        let mut chart = metric_chart(&main, bounds.padded(0.8))?;
        draw_mesh(&mut chart, "x (m)", "y (m)", (15, 18), true)?;

        let steps = self
            .pedestrians
            .iter()
            .map(Vec::len)
            .chain([self.robot.len()])
            .max()
            .unwrap_or(0);
        let t_end = (steps.saturating_sub(1) as f64 * self.dt).max(self.dt);
        let time_scale = ColourScale::Linear {
            lo: 0.0,
            hi: t_end,
            label: "time (s)",
        };
        let every = ((1.0 / self.dt).round() as usize).max(1);

        let ped_line = PEDESTRIAN_COLOUR.mix(0.8).stroke_width(2);
        let anno = chart.draw_series(self.pedestrians.iter().map(|p| path(p, ped_line)))?;
        if !self.pedestrians.is_empty() {
            anno.label("pedestrians (triangles every 1 s)")
                .legend(line_key(ped_line));
        }
        let robot_line = ROBOT_COLOUR.stroke_width(3);
        chart
            .draw_series([path(&self.robot, robot_line)])?
            .label("robot (dots every 1 s)")
            .legend(line_key(robot_line));

        // Same colour = same time, so near misses show up as nearby markers of one colour.
        let timed = |trace: &[[f64; 2]]| {
            trace
                .iter()
                .enumerate()
                .step_by(every)
                .map(|(k, &p)| (xy(&p), time_scale.colour(k as f64 * self.dt)))
                .collect::<Vec<_>>()
        };
        for trace in &self.pedestrians {
            chart.draw_series(timed(trace).into_iter().map(|(p, c)| {
                // TriangleMarker always fills, so the outline is a larger black one behind.
                EmptyElement::at(p)
                    + TriangleMarker::new((0, 0), 9, BLACK.filled())
                    + TriangleMarker::new((0, 0), 7, c.filled())
            }))?;
        }
        chart.draw_series(timed(&self.robot).into_iter().map(|(p, c)| {
            EmptyElement::at(p) + Circle::new((0, 0), 5, c.filled()) + Circle::new((0, 0), 5, BLACK.stroke_width(1))
        }))?;

        let ped_final = PEDESTRIAN_COLOUR.stroke_width(2);
        let finals = self.pedestrians.iter().filter_map(|p| p.last());
        chart.draw_series(finals.map(|&p| PathElement::new(circle(p, PEDESTRIAN_RADIUS), ped_final)))?;
        if let (Some(&start), Some(&end)) = (self.robot.first(), self.robot.last()) {
            let half = 0.15;
            let corners = [(start[0] - half, start[1] - half), (start[0] + half, start[1] + half)];
            chart
                .draw_series([Rectangle::new(corners, BLACK.filled())])?
                .label("robot start")
                .legend(|(x, y)| Rectangle::new([(x + 5, y - 5), (x + 15, y + 5)], BLACK.filled()));
            chart
                .draw_series([Polygon::new(circle(end, ROBOT_RADIUS), ROBOT_COLOUR.mix(0.6).filled())])?
                .label("final positions (to scale)")
                .legend(|(x, y)| Circle::new((x + 10, y), 6, ROBOT_COLOUR.mix(0.6).filled()));
        }
        draw_goal(&mut chart, self.goal)?;
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 16, 0.85)?;
        colour_bar(&bar, &time_scale)
    }
}

/// Axis-aligned data bounds.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    x: (f64, f64),
    y: (f64, f64),
}

impl Bounds {
    fn around(points: impl IntoIterator<Item = [f64; 2]>) -> Self {
        let mut b = Bounds {
            x: (f64::INFINITY, f64::NEG_INFINITY),
            y: (f64::INFINITY, f64::NEG_INFINITY),
        };
        for p in points {
            b.include(p);
        }
        b
    }

    fn extend<'a>(&mut self, points: impl IntoIterator<Item = &'a [f64; 2]>) {
        for &p in points {
            self.include(p);
        }
    }

    fn include(&mut self, [x, y]: [f64; 2]) {
        // Non-finite samples (diverged rollouts) would wreck the axes.
        if x.is_finite() && y.is_finite() {
            self.x = (self.x.0.min(x), self.x.1.max(x));
            self.y = (self.y.0.min(y), self.y.1.max(y));
        }
    }

    fn padded(self, pad: f64) -> Self {
        let grow = |(lo, hi): (f64, f64)| {
            if lo <= hi { (lo - pad, hi + pad) } else { (-1.0, 1.0) }
        };
        Bounds {
            x: grow(self.x),
            y: grow(self.y),
        }
    }

    /// Widens one axis so that a metre is as long on x as on y in a `w` x `h` pixel plot.
    fn equal_aspect(self, w: u32, h: u32) -> (Range<f64>, Range<f64>) {
        let (w, h) = (f64::from(w.max(1)), f64::from(h.max(1)));
        let span = |(lo, hi): (f64, f64)| (hi - lo).max(1e-9);
        let metres_per_pixel = (span(self.x) / w).max(span(self.y) / h);
        let centred = |(lo, hi): (f64, f64), pixels: f64| {
            let (mid, half) = (0.5 * (lo + hi), 0.5 * metres_per_pixel * pixels);
            mid - half..mid + half
        };
        (centred(self.x, w), centred(self.y, h))
    }
}

fn metric_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    bounds: Bounds,
) -> Result<MetricChart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, h) = area.dim_in_pixel();
    let plot_w = w.saturating_sub(2 * MARGIN + Y_LABEL_AREA);
    let plot_h = h.saturating_sub(2 * MARGIN + X_LABEL_AREA);
    let (x, y) = bounds.equal_aspect(plot_w, plot_h);
    ChartBuilder::on(area)
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(x, y)
}

fn draw_goal<DB: DrawingBackend>(chart: &mut MetricChart<'_, DB>, goal: [f64; 2]) -> DrawResult<DB> {
    let style = GOAL_COLOUR.stroke_width(3);
    let ring = circle(goal, GOAL_RADIUS);
    chart.draw_series([PathElement::new(ring, GOAL_COLOUR.stroke_width(2))])?;
    chart
        .draw_series([Cross::new(xy(&goal), 8, style)])?
        .label("goal (0.5 m tolerance)")
        .legend(move |(x, y)| Cross::new((x + 10, y), 6, style));
    Ok(())
}

/// One rectangle per run of equal-coloured cells in a row, which keeps flat regions of the
/// SVG small.
fn heat_cells(field: &Heatmap, scale: &ColourScale) -> Vec<Rectangle<(f64, f64)>> {
    let (dx, dy) = field.cell_size();
    let mut cells = Vec::new();
    for (j, row) in field.values.chunks(field.nx).enumerate() {
        let y0 = field.y_min + j as f64 * dy;
        let x = |i: usize| field.x_min + i as f64 * dx;
        let mut start = 0;
        let mut colour = scale.colour(row[0]);
        for i in 1..=field.nx {
            let next = row.get(i).map(|&v| scale.colour(v));
            if next != Some(colour) {
                cells.push(Rectangle::new([(x(start), y0), (x(i), y0 + dy)], colour.filled()));
                if let Some(next) = next {
                    (start, colour) = (i, next);
                }
            }
        }
    }
    cells
}

/// How values map to colours, and the legend's wording for it.
#[derive(Debug, Clone, Copy)]
enum ColourScale {
    /// `log10(max(v, floor))` over `[lo, hi]` (exponents).
    Log { lo: f64, hi: f64 },
    /// `v` over `[lo, hi]`.
    Linear { lo: f64, hi: f64, label: &'static str },
}

impl ColourScale {
    /// Log scale for a non-negative field with a positive maximum, linear otherwise.
    fn of(values: &[f64]) -> Self {
        let finite = values.iter().copied().filter(|v| v.is_finite());
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        if lo >= 0.0 && hi > 0.0 {
            let hi = hi.log10();
            ColourScale::Log {
                lo: hi - LOG_DECADES,
                hi,
            }
        } else if lo <= hi {
            ColourScale::Linear {
                lo,
                hi: if hi > lo { hi } else { lo + 1.0 },
                label: "value",
            }
        } else {
            ColourScale::Linear {
                lo: 0.0,
                hi: 1.0,
                label: "value",
            }
        }
    }

    fn range(&self) -> (f64, f64) {
        match *self {
            ColourScale::Log { lo, hi } | ColourScale::Linear { lo, hi, .. } => (lo, hi),
        }
    }

    fn label(&self) -> &'static str {
        match self {
            ColourScale::Log { .. } => "log10(value)",
            ColourScale::Linear { label, .. } => label,
        }
    }

    fn caption(&self) -> String {
        match self {
            ColourScale::Log { .. } => format!("log colour scale ({LOG_DECADES} decades)"),
            ColourScale::Linear { .. } => "linear colour scale".to_owned(),
        }
    }

    /// Colour of a value given in data units (not yet log-transformed).
    fn colour(&self, v: f64) -> RGBColor {
        let t = match self {
            ColourScale::Log { .. } => v.log10(),
            ColourScale::Linear { .. } => v,
        };
        self.colour_of_scaled(t)
    }

    fn colour_of_scaled(&self, t: f64) -> RGBColor {
        if t.is_nan() {
            return RGBColor(128, 128, 128);
        }
        let (lo, hi) = self.range();
        ViridisRGB::get_color_normalized(t.clamp(lo, hi), lo, hi)
    }
}

/// A vertical colour legend for `scale`, aligned with a [`metric_chart`] beside it.
fn colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, scale: &ColourScale) -> DrawResult<DB> {
    let (lo, hi) = scale.range();
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN)
        .margin_left(0)
        .x_label_area_size(X_LABEL_AREA)
        .set_label_area_size(LabelAreaPosition::Right, 70)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .set_tick_mark_size(LabelAreaPosition::Right, 6)
        .y_desc(scale.label())
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 16))
        .draw()?;
    let steps = 100;
    let h = (hi - lo) / f64::from(steps);
    chart.draw_series((0..steps).map(|k| {
        let t = lo + (f64::from(k) + 0.5) * h;
        let y0 = lo + f64::from(k) * h;
        Rectangle::new([(0.0, y0), (1.0, y0 + h)], scale.colour_of_scaled(t).filled())
    }))?;
    Ok(())
}

fn xy(p: &[f64; 2]) -> (f64, f64) {
    (p[0], p[1])
}

fn path(points: &[[f64; 2]], style: ShapeStyle) -> PathElement<(f64, f64)> {
    PathElement::new(points.iter().map(xy).collect::<Vec<_>>(), style)
}

/// A shaft from `from` to `to` with a two-stroke head.
fn arrow(from: [f64; 2], to: [f64; 2], style: ShapeStyle) -> PathElement<(f64, f64)> {
    let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
    let len = dx.hypot(dy);
    if len < 1e-9 {
        return PathElement::new(vec![xy(&from)], style);
    }
    let head = (0.4 * len).min(0.25);
    let back = |angle: f64| {
        let (s, c) = angle.sin_cos();
        let (ux, uy) = (dx / len, dy / len);
        (to[0] - head * (c * ux - s * uy), to[1] - head * (s * ux + c * uy))
    };
    let tip = xy(&to);
    PathElement::new(vec![xy(&from), tip, back(0.45), tip, back(-0.45)], style)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "social-nav-figures-{name}-{}-{:?}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap()
                .as_nanos()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn png_size(bytes: &[u8]) -> (u32, u32) {
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let be = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
        (be(16), be(20))
    }

    fn check_outputs(paths: &[PathBuf], size: (u32, u32), title: &str) {
        assert_eq!(paths.len(), 2);
        assert_eq!(png_size(&std::fs::read(&paths[0]).unwrap()), size);
        let svg = std::fs::read_to_string(&paths[1]).unwrap();
        assert!(svg.contains("<svg"));
        assert!(svg.contains(title), "title missing from {}", paths[1].display());
    }

    fn snapshot() -> PlanningSnapshot {
        let robot = [2.0, 0.3, 0.2];
        let pedestrians = vec![[5.0, 1.5], [7.0, -2.0]];
        let velocities = vec![[0.0, -0.8], [0.1, 1.0]];
        let predictions = pedestrians
            .iter()
            .zip(&velocities)
            .map(|(p, v)| {
                (1..=40)
                    .map(|t| {
                        let t = f64::from(t) * 0.1;
                        [p[0] + v[0] * t, p[1] + v[1] * t]
                    })
                    .collect()
            })
            .collect();
        let rollouts = (0..30)
            .map(|k| {
                let w = (f64::from(k) - 15.0) * 0.05;
                (0..40)
                    .map(|t| {
                        let t = f64::from(t) * 0.1;
                        [robot[0] + 1.5 * t * (w * t).cos(), robot[1] + 1.5 * t * (w * t).sin()]
                    })
                    .collect()
            })
            .collect();
        let chosen = (0..40).map(|t| [robot[0] + 0.15 * f64::from(t), robot[1]]).collect();
        let field = Heatmap::from_fn(0.0..10.0, -4.0..4.0, 80, 64, |x, y| {
            pedestrians
                .iter()
                .map(|p| (-0.5 * ((x - p[0]).powi(2) + (y - p[1]).powi(2)) / 0.6).exp())
                .sum()
        });
        PlanningSnapshot {
            title: "Planning snapshot: PGIF, hard seed 42, t = 3.2 s".into(),
            robot,
            goal: [14.0, 0.0],
            rollouts,
            chosen,
            pedestrians,
            pedestrian_velocities: velocities,
            predictions,
            field,
        }
    }

    fn episode() -> EpisodeTrace {
        let dt = 0.1;
        let robot = (0..=120)
            .map(|k| {
                let t = f64::from(k) * dt;
                [1.2 * t, 1.5 * (0.4 * t).sin()]
            })
            .collect();
        let pedestrians = [([4.0, 3.5], [0.02, -0.7]), ([9.0, -3.0], [-0.05, 0.9])]
            .iter()
            .map(|(p, v)| {
                (0..=120)
                    .map(|k| {
                        let t = f64::from(k) * dt;
                        [p[0] + v[0] * t, p[1] + v[1] * t]
                    })
                    .collect()
            })
            .collect();
        EpisodeTrace {
            title: "Episode medium seed 3 (PGIF)".into(),
            robot,
            pedestrians,
            goal: [14.0, 0.0],
            outcome: "success in 12.0 s".into(),
            dt,
        }
    }

    #[test]
    fn heatmap_layout() {
        let map = Heatmap::from_fn(0.0..4.0, -1.0..1.0, 4, 2, |x, y| x + 10.0 * y);
        assert_eq!(map.values.len(), 8);
        assert_eq!(map.cell_centre(0, 0), [0.5, -0.5]);
        assert_eq!(map.values[0], 0.5 - 5.0);
        // Row 1 is the upper row.
        assert_eq!(map.values[4 + 3], 3.5 + 5.0);
    }

    #[test]
    fn renders_planning_snapshot() {
        let dir = temp_dir("snapshot");
        let snap = snapshot();
        let paths = plot_planning_snapshot(&snap, &dir.join("snapshot")).unwrap();
        assert_eq!(paths, [dir.join("snapshot.png"), dir.join("snapshot.svg")]);
        check_outputs(&paths, SNAPSHOT_SIZE, "Planning snapshot: PGIF");
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn renders_episode() {
        let dir = temp_dir("episode");
        let paths = plot_episode(&episode(), &dir.join("episode.v1")).unwrap();
        assert_eq!(paths[0], dir.join("episode.v1.png"));
        check_outputs(&paths, EPISODE_SIZE, "success in 12.0 s");
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn missing_directory_is_an_error_naming_the_file() {
        let stem = temp_dir("missing").join("no/such/dir/fig");
        let err = plot_episode(&episode(), &stem).unwrap_err();
        assert!(err.to_string().contains("no/such/dir/fig.png"), "{err}");
        std::fs::remove_dir_all(stem.ancestors().nth(4).unwrap()).unwrap();
    }

    #[test]
    fn rejects_bad_data() {
        let mut snap = snapshot();
        snap.field.values.pop();
        let err = plot_planning_snapshot(&snap, Path::new("unused")).unwrap_err();
        assert!(matches!(err, FigureError::InvalidData(_)), "{err}");
        let trace = EpisodeTrace { dt: 0.0, ..episode() };
        assert!(matches!(
            plot_episode(&trace, Path::new("unused")),
            Err(FigureError::InvalidData(_))
        ));
    }

    #[test]
    fn constant_and_empty_fields_render() {
        let dir = temp_dir("degenerate");
        let mut snap = snapshot();
        snap.field.values.iter_mut().for_each(|v| *v = 0.0);
        snap.rollouts.clear();
        snap.pedestrians.clear();
        snap.pedestrian_velocities.clear();
        snap.predictions.clear();
        plot_planning_snapshot(&snap, &dir.join("flat")).unwrap();
        std::fs::remove_dir_all(dir).unwrap();
    }
}
