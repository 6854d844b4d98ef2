//! The episode viewer: one self-contained HTML page per [`EpisodeRecording`] (plain
//! JavaScript and canvas, the recording embedded, no server or network), its [`Layout`]
//! computed here so tests and tools know where the page draws, and [`browser`] screenshots
//! of it for tests and the [`animation`].

pub mod animation;
pub mod browser;

use std::io;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::driver::PedestrianState;
use crate::driver::record::EpisodeRecording;

/// The page's template; `__RECORDING__` is replaced by the data.
const TEMPLATE: &str = include_str!("viewer.html");

/// Writes `recording` to `path` as JSON (`--record`) and, with `viewer` (`--viewer`), its
/// page beside it (`.html`); returns the files written.
pub fn write_recording(path: &Path, recording: &EpisodeRecording, viewer: bool) -> io::Result<Vec<PathBuf>> {
    let mut written = vec![(path.to_path_buf(), recording.to_json())];
    if viewer {
        written.push((path.with_extension("html"), page(recording)));
    }
    for (path, text) in &written {
        mppi::files::write_file(path, text)?;
    }
    Ok(written.into_iter().map(|(path, _)| path).collect())
}

/// Clearance under which a frame is marked as a near miss (m).
pub const NEAR_MISS: f64 = 0.2;

/// Where the page draws: the world canvas at the page's top-left corner, the timeline canvas
/// right below it. Frames are the recorded steps and then the end state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Layout {
    /// World canvas size (px).
    pub width: u32,
    /// World canvas height (px).
    pub height: u32,
    /// Timeline canvas height (px).
    pub timeline_height: u32,
    /// Margin of the timeline's first and last frame from its ends (px).
    pub timeline_margin: f64,
    /// World x at the canvas's left edge (m).
    pub left: f64,
    /// World y at the canvas's top edge (m).
    pub top: f64,
    /// Pixels per metre.
    pub scale: f64,
    /// Number of frames.
    pub frames: usize,
}

impl Layout {
    /// Pedestrians this close to the robot (m) are kept in view.
    pub const NEARBY: f64 = 5.0;

    /// A 720 x 480 px view fitting the robot, its plans, the goal and the pedestrians within
    /// [`Layout::NEARBY`] of the robot at some frame, with a 1 m margin (a crowd's far
    /// walkers would shrink the encounter to a few pixels).
    pub fn of(recording: &EpisodeRecording) -> Self {
        let (width, height) = (720, 480);
        let mut points = vec![recording.goal];
        for (pose, pedestrians) in frames(recording) {
            points.push([pose[0], pose[1]]);
            let near = |p: &&PedestrianState| (p.position[0] - pose[0]).hypot(p.position[1] - pose[1]) < Self::NEARBY;
            points.extend(pedestrians.iter().filter(near).map(|p| p.position));
        }
        let plans = recording.steps.iter().flat_map(|s| &s.plan);
        points.extend(plans.map(|p| [f64::from(p[0]), f64::from(p[1])]));
        let bound = |i: usize, f: fn(f64, f64) -> f64, start: f64| points.iter().map(|p| p[i]).fold(start, f);
        let (x0, x1) = (
            bound(0, f64::min, f64::INFINITY) - 1.0,
            bound(0, f64::max, f64::NEG_INFINITY) + 1.0,
        );
        let (y0, y1) = (
            bound(1, f64::min, f64::INFINITY) - 1.0,
            bound(1, f64::max, f64::NEG_INFINITY) + 1.0,
        );
        let scale = (f64::from(width) / (x1 - x0)).min(f64::from(height) / (y1 - y0));
        Self {
            width,
            height,
            timeline_height: 36,
            timeline_margin: 8.0,
            left: (x0 + x1) / 2.0 - f64::from(width) / 2.0 / scale,
            top: (y0 + y1) / 2.0 + f64::from(height) / 2.0 / scale,
            scale,
            frames: frames(recording).count(),
        }
    }

    /// The canvas pixel (x right, y down) of world point `p`.
    pub fn pixel(&self, p: [f64; 2]) -> [f64; 2] {
        [(p[0] - self.left) * self.scale, (self.top - p[1]) * self.scale]
    }

    /// The timeline's x (px) of frame `frame`.
    pub fn timeline_x(&self, frame: usize) -> f64 {
        let span = f64::from(self.width) - 2.0 * self.timeline_margin;
        self.timeline_margin + span * frame as f64 / (self.frames.max(2) - 1) as f64
    }
}

/// Each frame's robot pose and true pedestrians: every step's start, then the end.
pub fn frames(recording: &EpisodeRecording) -> impl Iterator<Item = ([f64; 3], &[PedestrianState])> {
    let steps = recording.steps.iter().map(|s| (s.robot, s.pedestrians.as_slice()));
    steps.chain(recording.end.iter().map(|e| (e.robot, e.pedestrians.as_slice())))
}

/// Each frame's clearance: nearest centre distance minus the collision distance (m),
/// infinite with no pedestrian; negative is a collision.
pub fn clearances(recording: &EpisodeRecording) -> Vec<f64> {
    frames(recording)
        .map(|(pose, pedestrians)| {
            let nearest = pedestrians
                .iter()
                .map(|p| (p.position[0] - pose[0]).hypot(p.position[1] - pose[1]))
                .fold(f64::INFINITY, f64::min);
            nearest - recording.collision_distance
        })
        .collect()
}

/// What the page embeds.
#[derive(Serialize)]
struct PageData<'a> {
    recording: &'a EpisodeRecording,
    layout: Layout,
    /// `None` for infinite (JSON has no infinity).
    clearance: Vec<Option<f64>>,
    near_miss: f64,
}

/// The viewer page of `recording`, data embedded.
pub fn page(recording: &EpisodeRecording) -> String {
    let data = PageData {
        recording,
        layout: Layout::of(recording),
        clearance: clearances(recording)
            .into_iter()
            .map(|c| c.is_finite().then_some(c))
            .collect(),
        near_miss: NEAR_MISS,
    };
    let json = serde_json::to_string(&data).expect("recordings serialise");
    // `<` only occurs inside JSON strings, where `\u003c` means the same, so the data can
    // never close the script element that holds it.
    TEMPLATE.replace("__RECORDING__", &json.replace('<', "\\u003c"))
}
