//! An animated PNG of an episode made from the viewer page itself: every n-th frame is
//! rendered by headless Chromium at `#step=N` (see [`super::browser`]), cropped to the world
//! canvas by the window size, and the screenshots are joined into one APNG.

use std::fs::File;
use std::io::{self, BufWriter};
use std::path::Path;

use super::Layout;
use super::browser::screenshot;

/// How an episode is animated.
#[derive(Debug, Clone, Copy)]
pub struct Animation<'a> {
    /// Render every `every`-th frame (and the last).
    pub every: usize,
    /// Page options added to each frame's fragment (e.g. `field=1`).
    pub fragment: &'a str,
    /// How long each frame shows (ms).
    pub delay_ms: u16,
}

impl Animation<'_> {
    /// Renders the viewer page `page`, laid out as `layout`, with `chromium` and writes the
    /// frames to `out` as an endlessly looping APNG; the screenshots go to `scratch`.
    pub fn record(&self, chromium: &Path, page: &Path, layout: &Layout, scratch: &Path, out: &Path) -> io::Result<()> {
        let last = layout.frames.saturating_sub(1);
        let mut steps: Vec<usize> = (0..last).step_by(self.every.max(1)).collect();
        steps.push(last);
        let size = [layout.width, layout.height];
        let mut frames = Vec::with_capacity(steps.len());
        for step in steps {
            let shot = scratch.join(format!("frame_{step:04}.png"));
            screenshot(chromium, page, &format!("step={step}&{}", self.fragment), size, &shot)?;
            frames.push(rgb(&shot)?);
        }
        write_apng(&frames, size, self.delay_ms, out)
    }
}

/// Largest PNG frame read back from the browser: 64 MiB.
pub const MAX_FRAME_BYTES: u64 = 64 << 20;

/// The RGB pixels of a PNG file (at most [`MAX_FRAME_BYTES`]), and its size.
pub fn rgb(path: &Path) -> io::Result<(Vec<u8>, [u32; 2])> {
    let bytes = mppi::files::read_bounded(path, MAX_FRAME_BYTES)?;
    let mut decoder = png::Decoder::new(io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = decoder.read_info().map_err(io::Error::other)?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).map_err(io::Error::other)?;
    let channels = info.color_type.samples();
    let pixels = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .flat_map(|p| if channels >= 3 { [p[0], p[1], p[2]] } else { [p[0]; 3] })
        .collect();
    Ok((pixels, [info.width, info.height]))
}

/// Writes `frames` (RGB, each `size` px) as an endlessly looping APNG.
fn write_apng(frames: &[(Vec<u8>, [u32; 2])], size: [u32; 2], delay_ms: u16, out: &Path) -> io::Result<()> {
    let file = File::create(out).map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", out.display())))?;
    let mut encoder = png::Encoder::new(BufWriter::new(file), size[0], size[1]);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Best);
    encoder.set_animated(frames.len() as u32, 0).map_err(io::Error::other)?;
    encoder.set_frame_delay(delay_ms, 1000).map_err(io::Error::other)?;
    let mut writer = encoder.write_header().map_err(io::Error::other)?;
    for (pixels, got) in frames {
        if *got != size {
            return Err(io::Error::other(format!("a frame is {got:?} px, not {size:?}")));
        }
        writer.write_image_data(pixels).map_err(io::Error::other)?;
    }
    writer.finish().map_err(io::Error::other)
}
