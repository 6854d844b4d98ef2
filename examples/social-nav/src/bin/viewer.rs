//! The episode viewer: writes a step recording (`--record`'s JSON) as one self-contained
//! HTML page, and optionally an animated PNG of it rendered by headless Chromium.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use mppi_harness::exit::{self, Exit};
use mppi_social::driver::record::EpisodeRecording;
use mppi_social::viewer::animation::Animation;
use mppi_social::viewer::{Layout, browser, page};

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
    /// The animation shows every N-th frame (at least 1).
    #[arg(long, default_value = "4", requires = "animation")]
    every: std::num::NonZeroUsize,
    /// Page options of every animation frame, as in the page's URL fragment.
    #[arg(long, default_value = "field=1", requires = "animation")]
    fragment: String,
}

fn main() -> ExitCode {
    exit::finish(run(exit::parse()).map(|()| Exit::Ok))
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    let recording = EpisodeRecording::load(&args.recording)?;
    mppi::files::write_file(&args.out, page(&recording))?;
    println!("wrote {}", args.out.display());
    if let Some(out) = &args.animation {
        let chromium = browser::chromium().ok_or("--animation needs `chromium` on PATH")?;
        let scratch = std::env::temp_dir().join(format!("mppi-viewer-{}", std::process::id()));
        mppi::files::create_dir(&scratch)?;
        let animation = Animation {
            every: args.every.get(),
            fragment: &args.fragment,
            delay_ms: (recording.dt * 1000.0 * args.every.get() as f64).round() as u16,
        };
        let made = animation.record(&chromium, &args.out, &Layout::of(&recording), &scratch, out);
        std::fs::remove_dir_all(&scratch).map_err(|e| format!("{}: {e}", scratch.display()))?;
        made?;
        println!("wrote {}", out.display());
    }
    Ok(())
}
