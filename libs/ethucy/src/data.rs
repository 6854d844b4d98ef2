//! The ETH/UCY text format: one row per (frame, pedestrian), `frame id x y` separated by tabs
//! or other whitespace, frame and id written as integers or floats ("780", "1.0").

use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Why a file could not be loaded; every variant names the file, row errors also the line
/// (1-based).
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file could not be read (the I/O error names it).
    #[error("{source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A line is not valid UTF-8.
    #[error("{file}:{line}: not valid UTF-8")]
    Utf8 {
        /// The file.
        file: PathBuf,
        /// Line number (1-based).
        line: usize,
    },
    /// A line does not have the four columns `frame id x y`.
    #[error("{file}:{line}: expected 4 columns (frame id x y), found {found}")]
    Columns {
        /// The file.
        file: PathBuf,
        /// Line number (1-based).
        line: usize,
        /// Number of columns found.
        found: usize,
    },
    /// A column is not a number.
    #[error("{file}:{line}: {column} is not a number: {text:?}")]
    NotNumber {
        /// The file.
        file: PathBuf,
        /// Line number (1-based).
        line: usize,
        /// Column name (`frame`, `id`, `x` or `y`).
        column: &'static str,
        /// The text found.
        text: String,
    },
    /// A column is NaN or infinite.
    #[error("{file}:{line}: {column} is not finite: {text:?}")]
    NotFinite {
        /// The file.
        file: PathBuf,
        /// Line number (1-based).
        line: usize,
        /// Column name (`frame`, `id`, `x` or `y`).
        column: &'static str,
        /// The text found.
        text: String,
    },
    /// A position is finite but outside the range of the `f32` it is stored in.
    #[error("{file}:{line}: {column} overflows f32: {text:?}")]
    OutOfRange {
        /// The file.
        file: PathBuf,
        /// Line number (1-based).
        line: usize,
        /// Column name (`x` or `y`).
        column: &'static str,
        /// The text found.
        text: String,
    },
    /// The same (frame, id) appears twice.
    #[error("{file}:{line}: duplicate (frame {frame}, id {id}), first on line {first_line}")]
    Duplicate {
        /// The file.
        file: PathBuf,
        /// Line number (1-based) of the repeat.
        line: usize,
        /// Line number of the first occurrence.
        first_line: usize,
        /// The frame id.
        frame: f64,
        /// The pedestrian id.
        id: f64,
    },
    /// The file has no rows.
    #[error("{file}: no rows")]
    Empty {
        /// The file.
        file: PathBuf,
    },
    /// The frame step is not a finite positive number of seconds.
    #[error("{file}: frame step must be finite and > 0 s, got {step}")]
    FrameStep {
        /// The file.
        file: PathBuf,
        /// The step given.
        step: f64,
    },
}

/// One pedestrian's track, sorted by frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Pedestrian {
    /// The id as written in the file.
    pub id: f64,
    /// Indices into [`Dataset::frames`], strictly increasing.
    pub frames: Vec<usize>,
    /// Times (s) of those frames, see [`Dataset::frame_step`].
    pub times: Vec<f32>,
    /// Positions (m).
    pub positions: Vec<[f32; 2]>,
}

impl Pedestrian {
    /// The observations `range` (indices into this track) as a predictor input; `index` is
    /// the pedestrian's index in [`Dataset::pedestrians`].
    pub fn track(&self, index: usize, range: std::ops::Range<usize>) -> mppi_predictors::Track<'_> {
        mppi_predictors::Track {
            id: index,
            times: &self.times[range.clone()],
            positions: &self.positions[range],
        }
    }
}

/// A loaded recording: timestamped tracks of every pedestrian.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Where it came from (file path or a given name).
    pub source: String,
    /// Seconds per annotated frame (0.4 by the benchmark convention).
    pub frame_step: f64,
    /// Frame ids per annotated frame: the most common gap between consecutive unique frame
    /// ids (10 in the shared files; 1 for a single frame).
    pub frame_interval: f64,
    /// Number of rows read.
    pub rows: usize,
    /// Sorted unique frame ids.
    pub frames: Vec<f64>,
    /// Time (s) of each frame: `(frame - frames[0]) / frame_interval * frame_step`.
    pub frame_times: Vec<f64>,
    /// Pedestrians in order of first appearance in the file.
    pub pedestrians: Vec<Pedestrian>,
}

impl Dataset {
    /// The file name of [`Dataset::source`] (the whole source when it has none): the name
    /// reports use.
    pub fn file_name(&self) -> String {
        Path::new(&self.source)
            .file_name()
            .map_or(self.source.clone(), |n| n.to_string_lossy().into_owned())
    }
}

/// Largest annotation file read: 256 MiB (the ETH/UCY files are under 1 MiB).
pub const MAX_FILE_BYTES: u64 = 256 << 20;

/// Reads and parses `path` (at most [`MAX_FILE_BYTES`]) with `frame_step` seconds per
/// annotated frame.
pub fn load(path: impl AsRef<Path>, frame_step: f64) -> Result<Dataset, LoadError> {
    let path = path.as_ref();
    let bytes = mppi::files::read_bounded(path, MAX_FILE_BYTES).map_err(|source| LoadError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    parse_bytes(&bytes, path, frame_step)
}

/// Parses file contents; `source` names the input in errors.
pub fn parse(text: &str, source: impl AsRef<Path>, frame_step: f64) -> Result<Dataset, LoadError> {
    parse_bytes(text.as_bytes(), source.as_ref(), frame_step)
}

/// A number's bits as a map key, with -0 folded onto 0.
fn key(v: f64) -> u64 {
    (v + 0.0).to_bits()
}

fn parse_bytes(bytes: &[u8], file: &Path, frame_step: f64) -> Result<Dataset, LoadError> {
    let file_buf = || file.to_path_buf();
    if !(frame_step.is_finite() && frame_step > 0.0) {
        return Err(LoadError::FrameStep {
            file: file_buf(),
            step: frame_step,
        });
    }
    const NAMES: [&str; 4] = ["frame", "id", "x", "y"];
    // (frame, ped index, x, y) rows.
    let mut rows: Vec<(f64, usize, f64, f64)> = Vec::new();
    let mut ped_index: HashMap<u64, usize> = HashMap::new();
    let mut ped_ids: Vec<f64> = Vec::new();
    let mut seen: HashMap<(u64, u64), usize> = HashMap::new();
    for (i, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = i + 1;
        let text = std::str::from_utf8(raw).map_err(|_| LoadError::Utf8 { file: file_buf(), line })?;
        let cols: Vec<&str> = text.split_whitespace().collect();
        if cols.is_empty() {
            continue;
        }
        if cols.len() != 4 {
            return Err(LoadError::Columns {
                file: file_buf(),
                line,
                found: cols.len(),
            });
        }
        let mut v = [0.0f64; 4];
        for (k, (c, out)) in cols.iter().zip(&mut v).enumerate() {
            let parsed: f64 = c.parse().map_err(|_| LoadError::NotNumber {
                file: file_buf(),
                line,
                column: NAMES[k],
                text: c.to_string(),
            })?;
            if !parsed.is_finite() {
                return Err(LoadError::NotFinite {
                    file: file_buf(),
                    line,
                    column: NAMES[k],
                    text: c.to_string(),
                });
            }
            // Positions are stored as f32 (columns x and y).
            if k >= 2 && !(parsed as f32).is_finite() {
                return Err(LoadError::OutOfRange {
                    file: file_buf(),
                    line,
                    column: NAMES[k],
                    text: c.to_string(),
                });
            }
            *out = parsed;
        }
        let [frame, id, x, y] = v;
        if let Some(&first_line) = seen.get(&(key(frame), key(id))) {
            return Err(LoadError::Duplicate {
                file: file_buf(),
                line,
                first_line,
                frame,
                id,
            });
        }
        seen.insert((key(frame), key(id)), line);
        let next = ped_ids.len();
        let p = *ped_index.entry(key(id)).or_insert(next);
        if p == next {
            ped_ids.push(id);
        }
        rows.push((frame, p, x, y));
    }
    if rows.is_empty() {
        return Err(LoadError::Empty { file: file_buf() });
    }
    let mut frames: Vec<f64> = rows.iter().map(|r| r.0).collect();
    frames.sort_by(f64::total_cmp);
    frames.dedup();
    let frame_interval = most_common_gap(&frames);
    let frame_times: Vec<f64> = frames
        .iter()
        .map(|f| (f - frames[0]) / frame_interval * frame_step)
        .collect();
    let frame_of: HashMap<u64, usize> = frames.iter().enumerate().map(|(i, &f)| (key(f), i)).collect();
    let mut per_ped: Vec<Vec<(usize, [f32; 2])>> = vec![Vec::new(); ped_ids.len()];
    for &(frame, p, x, y) in &rows {
        per_ped[p].push((frame_of[&key(frame)], [x as f32, y as f32]));
    }
    let pedestrians = per_ped
        .into_iter()
        .zip(ped_ids)
        .map(|(mut obs, id)| {
            obs.sort_by_key(|o| o.0);
            Pedestrian {
                id,
                frames: obs.iter().map(|o| o.0).collect(),
                times: obs.iter().map(|o| frame_times[o.0] as f32).collect(),
                positions: obs.iter().map(|o| o.1).collect(),
            }
        })
        .collect();
    Ok(Dataset {
        source: file.display().to_string(),
        frame_step,
        frame_interval,
        rows: rows.len(),
        frames,
        frame_times,
        pedestrians,
    })
}

/// The most common gap between consecutive sorted unique values (the smallest among ties);
/// 1 for a single value.
fn most_common_gap(frames: &[f64]) -> f64 {
    let mut counts: HashMap<u64, (f64, usize)> = HashMap::new();
    for w in frames.windows(2) {
        let gap = w[1] - w[0];
        counts.entry(key(gap)).or_insert((gap, 0)).1 += 1;
    }
    counts
        .values()
        .max_by(|a, b| a.1.cmp(&b.1).then(b.0.total_cmp(&a.0)))
        .map_or(1.0, |c| c.0)
}
