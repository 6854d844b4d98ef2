//! Figure plumbing shared by the examples: one [`Figure`] drawn on any plotters backend is
//! written as `stem.png` and `stem.svg` by [`render`], with text in DejaVu Sans compiled into
//! the binary (plotters' `ab_glyph` path), so figures render on machines without fontconfig or
//! any system font.
//!
//! The examples draw with the re-exported [`plotters`], so that they use the same version and
//! features as this crate.
//!
//! ```
//! use mppi_plot::plotters::coord::Shift;
//! use mppi_plot::plotters::prelude::*;
//! use mppi_plot::{DrawResult, FONT, Figure, draw_legend, draw_mesh, line_key, render};
//!
//! struct Line(Vec<(f64, f64)>);
//!
//! impl Figure for Line {
//!     const SIZE: (u32, u32) = (320, 240);
//!     fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
//!         root.fill(&WHITE)?;
//!         let mut chart = ChartBuilder::on(root)
//!             .caption("a line", (FONT, 20))
//!             .x_label_area_size(30)
//!             .y_label_area_size(30)
//!             .build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
//!         draw_mesh(&mut chart, "x", "y", (12, 14), true)?;
//!         let style = BLUE.stroke_width(2);
//!         chart
//!             .draw_series([PathElement::new(self.0.clone(), style)])?
//!             .label("y = x")
//!             .legend(line_key(style));
//!         draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 12, 0.9)
//!     }
//! }
//!
//! let dir = std::env::temp_dir().join(format!("mppi-plot-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let files = render(&Line(vec![(0.0, 0.0), (1.0, 1.0)]), &dir.join("line")).unwrap();
//! assert_eq!(files, [dir.join("line.png"), dir.join("line.svg")]);
//! std::fs::remove_dir_all(&dir).unwrap();
//! ```

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub use plotters;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::register_font;

/// The font family every figure's text uses; [`render`] registers DejaVu Sans under it.
pub const FONT: &str = "sans-serif";

/// What drawing on backend `DB` returns.
pub type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A chart with `f64` axes, the kind every example figure uses.
pub type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Why a figure could not be produced.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// Writing an output file failed.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The plotting backend failed (this includes PNG encoding and saving).
    #[error("cannot draw {}: {message}", path.display())]
    Draw {
        /// The file being drawn.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
    /// The input data cannot be plotted.
    #[error("invalid figure data: {0}")]
    InvalidData(String),
    /// The bundled font was rejected by the text renderer.
    #[error("the bundled DejaVu Sans font could not be registered")]
    Font,
}

/// One figure, drawable on any backend so that PNG and SVG share the code.
pub trait Figure {
    /// Pixel size of the PNG (and of the SVG canvas).
    const SIZE: (u32, u32);

    /// Draws the whole figure on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

/// Creates the output folder `dir` (and its parents), naming it in the error.
pub fn create_output_dir(dir: &Path) -> Result<(), FigureError> {
    std::fs::create_dir_all(dir).map_err(|source| FigureError::Io {
        path: dir.to_path_buf(),
        source,
    })
}

/// Registers the bundled DejaVu Sans as [`FONT`], once per process (plotters looks fonts up
/// by family name). [`render`] calls it; call it before drawing text some other way.
pub fn ensure_font() -> Result<(), FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok());
    ok.then_some(()).ok_or(FigureError::Font)
}

/// Writes `figure` as `stem.png` and `stem.svg` and returns those two paths, PNG first.
///
/// The extensions are appended, so a stem such as `episode.v1` gives `episode.v1.png`.
pub fn render<F: Figure>(figure: &F, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
    ensure_font()?;
    let [png, svg] = ["png", "svg"].map(|ext| {
        let mut name = stem.as_os_str().to_owned();
        name.push(".");
        name.push(ext);
        PathBuf::from(name)
    });
    let draw_error = |path: &Path, e: &dyn std::fmt::Display| FigureError::Draw {
        path: path.to_owned(),
        message: e.to_string(),
    };

    let root = BitMapBackend::new(&png, F::SIZE).into_drawing_area();
    figure
        .draw(&root)
        .and_then(|()| root.present())
        .map_err(|e| draw_error(&png, &e))?;
    drop(root);

    // SVG goes through a string so that a failed write surfaces as an error rather than
    // being swallowed when the backend is dropped.
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, F::SIZE).into_drawing_area();
        figure
            .draw(&root)
            .and_then(|()| root.present())
            .map_err(|e| draw_error(&svg, &e))?;
    }
    std::fs::write(&svg, text).map_err(|source| FigureError::Io {
        path: svg.clone(),
        source,
    })?;
    Ok(vec![png, svg])
}

/// Draws `chart`'s axes with descriptions `x_desc` and `y_desc`, tick labels and descriptions
/// in [`FONT`] at `font_sizes` (labels, descriptions), and a faint grid unless `grid` is false.
pub fn draw_mesh<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    x_desc: &str,
    y_desc: &str,
    font_sizes: (u32, u32),
    grid: bool,
) -> DrawResult<DB> {
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, font_sizes.0))
        .axis_desc_style((FONT, font_sizes.1))
        .light_line_style(BLACK.mix(0.04));
    if !grid {
        mesh.disable_mesh();
    }
    mesh.draw()
}

/// Draws the legend of `chart`'s labelled series at `position`: [`FONT`] at `font_size` on
/// white of opacity `background`, with a black border.
pub fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    font_size: u32,
    background: f64,
) -> DrawResult<DB> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT, font_size))
        .background_style(WHITE.mix(background))
        .border_style(BLACK)
        .draw()
}

/// A legend key for a line series: a 20-pixel stroke in `style`, for `SeriesAnno::legend`.
pub fn line_key(style: impl Into<ShapeStyle>) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    let style = style.into();
    move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style)
}

/// A closed 48-sided polygon approximating the circle of radius `r` around `c`, in data units
/// (so that it is drawn to scale).
pub fn circle(c: [f64; 2], r: f64) -> Vec<(f64, f64)> {
    (0..=48)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 48.0;
            (c[0] + r * a.cos(), c[1] + r * a.sin())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Blank;

    impl Figure for Blank {
        const SIZE: (u32, u32) = (40, 30);
        fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
            root.fill(&WHITE)?;
            root.titled("blank", (FONT, 10))?;
            Ok(())
        }
    }

    #[test]
    fn missing_directory_is_an_error_naming_the_png() {
        let stem = std::env::temp_dir().join(format!("mppi-plot-missing-{}/no/such/fig", std::process::id()));
        let err = render(&Blank, &stem).unwrap_err();
        assert!(matches!(err, FigureError::Draw { .. }), "{err}");
        assert!(err.to_string().contains("no/such/fig.png"), "{err}");
    }

    #[test]
    fn circle_is_closed_and_to_scale() {
        let c = circle([1.0, -2.0], 0.5);
        assert_eq!(c.len(), 49);
        assert_eq!(c[0], (1.5, -2.0));
        assert!((c[48].0 - 1.5).abs() < 1e-12 && (c[48].1 + 2.0).abs() < 1e-12);
        assert!(c.iter().all(|p| ((p.0 - 1.0).hypot(p.1 + 2.0) - 0.5).abs() < 1e-12));
    }
}
