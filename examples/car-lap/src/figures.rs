//! The lap figure (PNG and SVG): track, obstacles and driven path beside the speed trace.
//!
//! Text is drawn with DejaVu Sans compiled into the binary (plotters' `ab_glyph` path), so the
//! figure renders on machines without fontconfig or any system font.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::register_font;

use crate::lap::{LapConfig, LapResult};

/// Pixel size of the PNG (and of the SVG canvas).
pub const SIZE: (u32, u32) = (1500, 640);

const FONT: &str = "sans-serif";
const PATH_COLOUR: RGBColor = RGBColor(31, 119, 180);
const OBSTACLE_COLOUR: RGBColor = RGBColor(214, 39, 40);
const TRACK_COLOUR: RGBColor = RGBColor(215, 215, 215);

/// Why the figure could not be written.
#[derive(Debug)]
pub struct FigureError(pub String);

impl std::fmt::Display for FigureError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "figure: {}", self.0)
    }
}

impl std::error::Error for FigureError {}

/// Registers the bundled font once (plotters looks fonts up by family name).
fn ensure_font() -> Result<(), FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok());
    ok.then_some(())
        .ok_or_else(|| FigureError("the bundled DejaVu Sans font was rejected".into()))
}

/// Writes `stem.png` and `stem.svg` and returns their paths.
pub fn plot_lap(config: &LapConfig, result: &LapResult, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
    ensure_font()?;
    let [png, svg] = ["png", "svg"].map(|ext| stem.with_extension(ext));
    let fail = |path: &Path, e: &dyn std::fmt::Display| FigureError(format!("{}: {e}", path.display()));
    {
        let root = BitMapBackend::new(&png, SIZE).into_drawing_area();
        draw(&root, config, result)
            .and_then(|()| root.present())
            .map_err(|e| fail(&png, &e))?;
    }
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, SIZE).into_drawing_area();
        draw(&root, config, result)
            .and_then(|()| root.present())
            .map_err(|e| fail(&svg, &e))?;
    }
    std::fs::write(&svg, text).map_err(|e| fail(&svg, &e))?;
    Ok(vec![png, svg])
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn xy(p: [f32; 2]) -> (f64, f64) {
    (f64::from(p[0]), f64::from(p[1]))
}

fn circle(c: [f32; 2], r: f32) -> Vec<(f64, f64)> {
    (0..=48)
        .map(|i| {
            let a = std::f64::consts::TAU * f64::from(i) / 48.0;
            (
                f64::from(c[0]) + f64::from(r) * a.cos(),
                f64::from(c[1]) + f64::from(r) * a.sin(),
            )
        })
        .collect()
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
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 18))
        .light_line_style(BLACK.mix(0.04))
        .draw()?;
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
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], GREEN.stroke_width(4)));

    let obstacle_style = OBSTACLE_COLOUR.mix(0.7).filled();
    chart
        .draw_series(
            config
                .obstacles
                .iter()
                .map(|o| Polygon::new(circle(o.centre, o.radius), obstacle_style)),
        )?
        .label("obstacles; dashed: contact distance of the car's centre")
        .legend(move |(x, y)| Circle::new((x + 10, y), 6, obstacle_style));
    chart.draw_series(config.obstacles.iter().map(|o| {
        DashedPathElement::new(
            circle(o.centre, o.radius + config.robot_radius),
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
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], path_style));
    let every = (1.0 / config.mppi.dt).round().max(1.0) as usize;
    chart.draw_series(
        path.iter()
            .step_by(every)
            .map(|&p| Circle::new(p, 4, PATH_COLOUR.filled())),
    )?;
    chart.draw_series([Circle::new(xy([start[0], start[1]]), 6, BLACK.filled())])?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::MiddleMiddle)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;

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
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc("speed (m/s)")
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 18))
        .light_line_style(BLACK.mix(0.04))
        .draw()?;
    let target = f64::from(config.target_speed);
    chart
        .draw_series([DashedPathElement::new(
            [(0.0, target), (t_end, target)],
            8,
            6,
            BLACK.stroke_width(2),
        )])?
        .label("target")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.stroke_width(2)));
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
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], PATH_COLOUR.stroke_width(3)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
