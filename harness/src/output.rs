//! What every runner writes the same way: a file named in its error, and rates as whole
//! percentages.

use std::io;
use std::path::{Path, PathBuf};

/// Writes `contents` to `dir/name` (creating `dir` when missing), naming the file on error,
/// and returns the file's path.
pub fn write(dir: &Path, name: &str, contents: &str) -> io::Result<PathBuf> {
    let path = dir.join(name);
    mppi::files::write_file(&path, contents)?;
    Ok(path)
}

/// A rate (0..1) as a whole percentage.
pub fn pct(x: f64) -> String {
    format!("{:.0}", 100.0 * x)
}

/// A 95 % interval of a rate as `[lo, hi]` in whole percent.
pub fn pct_interval(c: [f64; 2]) -> String {
    format!("[{}, {}]", pct(c[0]), pct(c[1]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_round_to_whole_percent() {
        assert_eq!(pct(0.0), "0");
        assert_eq!(pct(0.666), "67");
        assert_eq!(pct(1.0), "100");
        assert_eq!(pct_interval([0.21, 0.944]), "[21, 94]");
    }

    #[test]
    fn write_creates_the_folder_and_returns_the_path() {
        let dir = std::env::temp_dir().join(format!("mppi-harness-write-{}", std::process::id()));
        let path = write(&dir.join("sub"), "a.txt", "text").unwrap();
        assert_eq!(path, dir.join("sub/a.txt"));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "text");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
