//! The episode viewer in a real browser: headless Chromium steps the page to a frame through
//! its URL fragment (the page's own controls), and the screenshot shows the robot where the
//! recording puts it, its heading, and the collision on the timeline of vanilla's collision
//! on medium seed 0. Skips with a note when `chromium` is not on PATH, unless
//! MPPI_REQUIRE_BROWSER=1.

use std::path::PathBuf;

use mppi_social::benchmark::noise_seed;
use mppi_social::config::BenchmarkConfig;
use mppi_social::driver::Outcome;
use mppi_social::driver::record::EpisodeRecording;
use mppi_social::episode::{Recording, run_episode};
use mppi_social::scenario::{Level, generate};
use mppi_social::viewer::animation::rgb;
use mppi_social::viewer::{Layout, browser, page};

const ROBOT: [u8; 3] = [0x15, 0x65, 0xc0];
const HEADING: [u8; 3] = [0xff, 0xd4, 0x3b];
const COLLISION: [u8; 3] = [0xe0, 0x31, 0x31];

fn chromium() -> Option<PathBuf> {
    let found = browser::chromium();
    if found.is_none() {
        assert!(
            std::env::var("MPPI_REQUIRE_BROWSER").as_deref() != Ok("1"),
            "MPPI_REQUIRE_BROWSER=1 but no `chromium` on PATH"
        );
        eprintln!("note: skipped, no `chromium` on PATH (MPPI_REQUIRE_BROWSER=1 makes this fail)");
    }
    found
}

/// Vanilla MPPI on medium seed 0, noise seed 0: it collides.
fn vanilla_collision() -> EpisodeRecording {
    let config = BenchmarkConfig::paper();
    let scene = generate(Level::Medium, 0);
    let recording = Recording::every_step(16);
    let method = config.method("vanilla").unwrap();
    let episode = run_episode(
        &config,
        method,
        &scene,
        noise_seed(0, 0),
        mppi::SerialBackend::default(),
        recording,
    );
    let episode = episode.unwrap();
    assert_eq!(episode.result.outcome, Outcome::Collision);
    episode.recording.expect("recorded")
}

/// A screenshot of `recording`'s page at `#fragment`: RGB pixels and width.
struct Shot {
    pixels: Vec<u8>,
    width: u32,
}

impl Shot {
    fn take(chromium: &std::path::Path, recording: &EpisodeRecording, name: &str, fragment: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("social-nav-viewer-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (html, png) = (dir.join("episode.html"), dir.join("shot.png"));
        std::fs::write(&html, page(recording)).unwrap();
        browser::screenshot(chromium, &html, fragment, [1100, 640], &png).unwrap();
        let (pixels, [width, _]) = rgb(&png).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        Self { pixels, width }
    }

    fn at(&self, [x, y]: [f64; 2]) -> [u8; 3] {
        let k = 3 * (y as usize * self.width as usize + x as usize);
        [self.pixels[k], self.pixels[k + 1], self.pixels[k + 2]]
    }

    fn is(&self, point: [f64; 2], colour: [u8; 3]) -> bool {
        let got = self.at(point);
        got.iter().zip(colour).all(|(&g, c)| g.abs_diff(c) <= 24)
    }
}

#[test]
fn the_robot_is_drawn_at_its_recorded_pose_of_the_requested_step() {
    let Some(chromium) = chromium() else { return };
    let recording = vanilla_collision();
    let layout = Layout::of(&recording);
    let shot = Shot::take(&chromium, &recording, "robot", "step=42");
    let [x, y, heading] = recording.steps[42].robot;
    let centre = layout.pixel([x, y]);
    assert!(
        shot.is(centre, ROBOT),
        "robot centre {centre:?} is {:?}",
        shot.at(centre)
    );
    let ahead = 1.2 * 0.3;
    let tip = layout.pixel([x + ahead * heading.cos(), y + ahead * heading.sin()]);
    assert!(shot.is(tip, HEADING), "heading at {tip:?} is {:?}", shot.at(tip));
    // Stepped there: the start, well behind, is not covered by the robot any more.
    let start = recording.steps[0].robot;
    let start = layout.pixel([start[0], start[1]]);
    assert!(!shot.is(start, ROBOT), "the robot still shows at the start {start:?}");
}

#[test]
fn the_collision_is_marked_on_the_timeline() {
    let Some(chromium) = chromium() else { return };
    let recording = vanilla_collision();
    let layout = Layout::of(&recording);
    let shot = Shot::take(&chromium, &recording, "timeline", "step=0");
    let row = f64::from(layout.height) + f64::from(layout.timeline_height) / 2.0;
    let collision = [layout.timeline_x(layout.frames - 1), row];
    assert!(
        shot.is(collision, COLLISION),
        "timeline at {collision:?} is {:?}",
        shot.at(collision)
    );
    let start = [layout.timeline_x(0) + 4.0, row];
    assert!(!shot.is(start, COLLISION), "the clear start is marked as a collision");
}

#[test]
fn the_embedded_data_cannot_close_its_script_element() {
    let mut recording = vanilla_collision();
    let closing = |html: &str| html.matches("</script").count();
    let plain = closing(&page(&recording));
    recording.title = "</script><script>alert(1)</script>".into();
    let html = page(&recording);
    assert_eq!(closing(&html), plain);
    let data = html.split("type=\"application/json\">").nth(1).unwrap();
    let data = data.split("</script>").next().unwrap();
    let parsed: serde_json::Value = serde_json::from_str(data).unwrap();
    assert_eq!(parsed["recording"]["title"], recording.title.as_str());
}
