//! The comparison figure: two episode traces (social-nav's `plot_episode`) stacked into one
//! PNG and one SVG.

use std::path::{Path, PathBuf};

use mppi_social::figure_data::EpisodeTrace;
use mppi_social_figures::{EPISODE_SIZE, FigureError, plot_episode};

/// Writes `stem.png` and `stem.svg` with `top` above `bottom`, each drawn by
/// [`plot_episode`] (their separate files are written next to it as `stem_top.*` and
/// `stem_bottom.*` and removed afterwards).
pub fn plot_pair(top: &EpisodeTrace, bottom: &EpisodeTrace, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
    let with_suffix = |suffix: &str| {
        let mut name = stem.as_os_str().to_owned();
        name.push(suffix);
        PathBuf::from(name)
    };
    let parts = [
        plot_episode(top, &with_suffix("_top"))?,
        plot_episode(bottom, &with_suffix("_bottom"))?,
    ];
    let (png, svg) = (with_suffix(".png"), with_suffix(".svg"));
    let io = |path: &Path| {
        let path = path.to_owned();
        move |source| FigureError::Io { path, source }
    };
    let draw = |path: &Path| {
        let path = path.to_owned();
        move |e: image::ImageError| FigureError::Draw {
            path,
            message: e.to_string(),
        }
    };

    let (w, h) = EPISODE_SIZE;
    let mut canvas = image::RgbImage::new(w, 2 * h);
    for (k, files) in parts.iter().enumerate() {
        let bytes =
            mppi::files::read_bounded(&files[0], mppi::files::MAX_PAGE_BYTES).map_err(|e| FigureError::Draw {
                path: png.clone(),
                message: e.to_string(),
            })?;
        let part = image::load_from_memory(&bytes).map_err(draw(&files[0]))?.to_rgb8();
        image::imageops::replace(&mut canvas, &part, 0, (k as u32 * h).into());
    }
    canvas.save(&png).map_err(draw(&png))?;

    let mut text = format!(
        "<svg width=\"{w}\" height=\"{}\" viewBox=\"0 0 {w} {}\" xmlns=\"http://www.w3.org/2000/svg\">\n",
        2 * h,
        2 * h
    );
    for (k, files) in parts.iter().enumerate() {
        // The part's own path is in the read error; the figure being drawn is `svg`.
        let part = mppi::files::read_text(&files[1], mppi::files::MAX_PAGE_BYTES).map_err(|e| FigureError::Draw {
            path: svg.clone(),
            message: e.to_string(),
        })?;
        let body = part.trim_start_matches(|c| c != '<');
        let body = body.strip_prefix("<?xml").map_or(body, |rest| {
            rest.split_once("?>").map_or(rest, |(_, after)| after.trim_start())
        });
        let offset = k as u32 * h;
        text.push_str(&body.replacen("<svg ", &format!("<svg x=\"0\" y=\"{offset}\" "), 1));
        text.push('\n');
    }
    text.push_str("</svg>\n");
    std::fs::write(&svg, text).map_err(io(&svg))?;
    for file in parts.iter().flatten() {
        std::fs::remove_file(file).map_err(io(file))?;
    }
    Ok(vec![png, svg])
}
