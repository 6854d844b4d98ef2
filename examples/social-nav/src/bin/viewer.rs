//! The episode viewer: writes a step recording (`--record`'s JSON) as one self-contained
//! HTML page, and optionally an animated PNG of it rendered by headless Chromium.

use std::path::PathBuf;

use clap::Parser;
use social_nav::driver::record::EpisodeRecording;
use social_nav::viewer::animation::Animation;
use social_nav::viewer::{Layout, browser, page};

/// Write a recorded episode as an HTML viewer page (docs/viewer.md).
#[derive(Parser, Debug)]
#[command(name = "viewer")]
struct Args {
    /// A step recording (`social-nav --record`, `ethucy --replay --record`).
    recording: PathBuf,
    /// The page to write.
    #[arg(long)]
    out: PathBuf,
    /// Also write an animated PNG of the episode here (needs `chromium` on PATH).
    #[arg(long)]
    animation: Option<PathBuf>,
    /// The animation shows every N-th frame.
    #[arg(long, default_value_t = 4)]
    every: usize,
    /// Page options of every animation frame, as in the page's URL fragment.
    #[arg(long, default_value = "field=1")]
    fragment: String,
}

fn main() {
    if let Err(e) = run(Args::parse()) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    let read = |e: &dyn std::fmt::Display| format!("{}: {e}", args.recording.display());
    let text = std::fs::read_to_string(&args.recording).map_err(|e| read(&e))?;
    let recording = EpisodeRecording::from_json(&text).map_err(|e| read(&e))?;
    std::fs::write(&args.out, page(&recording)).map_err(|e| format!("{}: {e}", args.out.display()))?;
    println!("wrote {}", args.out.display());
    if let Some(out) = &args.animation {
        let chromium = browser::chromium().ok_or("--animation needs `chromium` on PATH")?;
        let scratch = std::env::temp_dir().join(format!("mppi-viewer-{}", std::process::id()));
        std::fs::create_dir_all(&scratch)?;
        let animation = Animation {
            every: args.every,
            fragment: &args.fragment,
            delay_ms: (recording.dt * 1000.0 * args.every as f64).round() as u16,
        };
        let made = animation.record(&chromium, &args.out, &Layout::of(&recording), &scratch, out);
        std::fs::remove_dir_all(&scratch)?;
        made?;
        println!("wrote {}", out.display());
    }
    Ok(())
}
