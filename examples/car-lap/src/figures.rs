//! The lap figure (PNG and SVG): track, obstacles and driven path beside the speed trace.
//!
//! Text is drawn with DejaVu Sans compiled into the binary (see [`mppi_plot`]), so the
//! figure renders on machines without fontconfig or any system font.

use std::path::{Path, PathBuf};

use mppi_plot::plotters::coord::Shift;
use mppi_plot::plotters::element::DashedPathElement;
use mppi_plot::plotters::prelude::*;
use mppi_plot::{DrawResult, FONT, Figure, circle, draw_legend, draw_mesh, line_key, render};

/// Why the figure could not be written (shared by all the examples' figures).
pub use mppi_plot::FigureError;

use mppi_problems::car_lap::lap::{LapConfig, LapResult};

/// Pixel size of the PNG (and of the SVG canvas).
pub const SIZE: (u32, u32) = (1500, 640);

const PATH_COLOUR: RGBColor = RGBColor(31, 119, 180);
const OBSTACLE_COLOUR: RGBColor = RGBColor(214, 39, 40);
const TRACK_COLOUR: RGBColor = RGBColor(215, 215, 215);

/// Writes `stem.png` and `stem.svg` and returns their paths.
pub fn plot_lap(config: &LapConfig, result: &LapResult, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
    render(&Lap { config, result }, stem)
}

/// The figure's data: the task and how the run went.
struct Lap<'a> {
    config: &'a LapConfig,
    result: &'a LapResult,
}

impl Figure for Lap<'_> {
    const SIZE: (u32, u32) = SIZE;

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        draw(root, self.config, self.result)
    }
}

fn xy(p: [f32; 2]) -> (f64, f64) {
    (f64::from(p[0]), f64::from(p[1]))
}

/// [`circle`] for the track's `f32` coordinates.
fn disc(c: [f32; 2], r: f32) -> Vec<(f64, f64)> {
    circle([f64::from(c[0]), f64::from(c[1])], f64::from(r))
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, config: &LapConfig, result: &LapResult) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let outcome = match (result.lap_time, result.contact) {
        (Some(t), _) => format!("lap completed without contact in {t:.2} s"),
        (None, Some((contact, t))) => format!("contact ({contact:?}) at {t:.2} s"),
        (None, None) => "lap not completed in time".into(),
    };
    let title = format!("Kinematic bicycle, MPPI K = {}: {outcome}", config.mppi.samples);
    let body = root.margin(10, 0, 0, 0).titled(&title, (FONT, 28))?;
    let (map, speed) = body.split_horizontally(SIZE.0 * 62 / 100);

    // Track map with equal aspect.
    let track = &config.track;
    let (w, h) = map.dim_in_pixel();
    let extent_x = f64::from(track.half_x + track.corner_radius + track.half_width) + 0.5;
    let extent_y = f64::from(track.half_y + track.corner_radius + track.half_width) + 0.5;
    let (plot_w, plot_h) = (f64::from(w - 110), f64::from(h - 100));
    let scale = (2.0 * extent_x / plot_w).max(2.0 * extent_y / plot_h);
    let (half_w, half_h) = (0.5 * scale * plot_w, 0.5 * scale * plot_h);
    let mut chart = ChartBuilder::on(&map)
        .margin(20)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d(-half_w..half_w, -half_h..half_h)?;
    draw_mesh(&mut chart, "x (m)", "y (m)", (15, 18), true)?;
    let outer: Vec<_> = track.polyline(track.half_width, 400).into_iter().map(xy).collect();
    let inner: Vec<_> = track.polyline(-track.half_width, 400).into_iter().map(xy).collect();
    chart
        .draw_series([Polygon::new(outer.clone(), TRACK_COLOUR.filled())])?
        .label(format!("track ({:.0} m wide)", 2.0 * track.half_width))
        .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], TRACK_COLOUR.filled()));
    chart.draw_series([Polygon::new(inner.clone(), WHITE.filled())])?;
    chart.draw_series([PathElement::new(outer, BLACK.stroke_width(2))])?;
    chart.draw_series([PathElement::new(inner, BLACK.stroke_width(2))])?;
    let centre = track.polyline(0.0, 400).into_iter().map(xy);
    chart.draw_series([DashedPathElement::new(centre, 8, 6, BLACK.mix(0.35).stroke_width(1))])?;
    let start = config.start();
    let finish = [
        track.point_at(0.0, -track.half_width),
        track.point_at(0.0, track.half_width),
    ]
    .map(xy);
    chart
        .draw_series([PathElement::new(finish, GREEN.stroke_width(4))])?
        .label("start / finish")
        .legend(line_key(GREEN.stroke_width(4)));

    let obstacle_style = OBSTACLE_COLOUR.mix(0.7).filled();
    chart
        .draw_series(
            config
                .obstacles
                .iter()
                .map(|o| Polygon::new(disc(o.centre, o.radius), obstacle_style)),
        )?
        .label("obstacles; dashed: contact distance of the car's centre")
        .legend(move |(x, y)| Circle::new((x + 10, y), 6, obstacle_style));
    chart.draw_series(config.obstacles.iter().map(|o| {
        DashedPathElement::new(
            disc(o.centre, o.radius + config.robot_radius),
            4,
            3,
            OBSTACLE_COLOUR.stroke_width(1),
        )
    }))?;

    let path: Vec<_> = result.states.iter().map(|s| xy([s[0], s[1]])).collect();
    let path_style = PATH_COLOUR.stroke_width(3);
    chart
        .draw_series([PathElement::new(path.clone(), path_style)])?
        .label("driven path (dots every 1 s)")
        .legend(line_key(path_style));
    let every = (1.0 / config.mppi.dt).round().max(1.0) as usize;
    chart.draw_series(
        path.iter()
            .step_by(every)
            .map(|&p| Circle::new(p, 4, PATH_COLOUR.filled())),
    )?;
    chart.draw_series([Circle::new(xy([start[0], start[1]]), 6, BLACK.filled())])?;
    draw_legend(&mut chart, SeriesLabelPosition::MiddleMiddle, 15, 0.9)?;

    // Speed over time.
    let dt = f64::from(config.mppi.dt);
    let t_end = (result.states.len().saturating_sub(1) as f64 * dt).max(dt);
    let v_max = result
        .states
        .iter()
        .map(|s| f64::from(s[3]))
        .fold(f64::from(config.target_speed), f64::max)
        * 1.15;
    let mut chart = ChartBuilder::on(&speed)
        .margin(20)
        .caption("speed", (FONT, 20))
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..t_end, 0.0..v_max)?;
    draw_mesh(&mut chart, "time (s)", "speed (m/s)", (15, 18), true)?;
    let target = f64::from(config.target_speed);
    chart
        .draw_series([DashedPathElement::new(
            [(0.0, target), (t_end, target)],
            8,
            6,
            BLACK.stroke_width(2),
        )])?
        .label("target")
        .legend(line_key(BLACK.stroke_width(2)));
    chart
        .draw_series([PathElement::new(
            result
                .states
                .iter()
                .enumerate()
                .map(|(k, s)| (k as f64 * dt, f64::from(s[3])))
                .collect::<Vec<_>>(),
            PATH_COLOUR.stroke_width(3),
        )])?
        .label("car")
        .legend(line_key(PATH_COLOUR.stroke_width(3)));
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight, 15, 0.9)?;
    Ok(())
}
