//! Screenshots of a viewer page by headless Chromium, for the browser test and the
//! [`super::animation`]: the page is loaded from a file with a URL fragment that its own
//! controls honour (`#step=42`).

use std::io;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The `chromium` (or `chromium-browser`) on `PATH`, if any.
pub fn chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|dir| ["chromium", "chromium-browser"].map(|name| dir.join(name)))
        .find(|candidate| candidate.is_file())
}

/// Loads `page` at `#fragment` in a `size` (px) window and writes its screenshot to `out`
/// (PNG); Chromium's profile goes into a folder beside `out`, so runs never share one.
pub fn screenshot(chromium: &Path, page: &Path, fragment: &str, size: [u32; 2], out: &Path) -> io::Result<()> {
    let named = |path: &Path| {
        let path = path.display().to_string();
        move |e: io::Error| io::Error::new(e.kind(), format!("{path}: {e}"))
    };
    let page = std::path::absolute(page).map_err(named(page))?;
    let profile = out.with_extension("profile");
    // A stale screenshot must not pass for this run's.
    if out.exists() {
        std::fs::remove_file(out).map_err(named(out))?;
    }
    let run = Command::new(chromium)
        // No sandbox: CI containers run as root, where Chromium's sandbox refuses to start.
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--no-first-run",
        ])
        .args(["--force-device-scale-factor=1", "--virtual-time-budget=2000"])
        .arg(format!("--window-size={},{}", size[0], size[1]))
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!(
            "--screenshot={}",
            std::path::absolute(out).map_err(named(out))?.display()
        ))
        .arg(format!(
            "file://{}#{fragment}",
            page.display().to_string().replace(' ', "%20")
        ))
        .output()
        .map_err(named(chromium))?;
    // The profile is only scratch space; a leftover one is harmless.
    let _ = std::fs::remove_dir_all(&profile);
    if !run.status.success() || !out.is_file() {
        let log = String::from_utf8_lossy(&run.stderr);
        return Err(io::Error::other(format!(
            "chromium wrote no screenshot ({}): {log}",
            run.status
        )));
    }
    Ok(())
}
