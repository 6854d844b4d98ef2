//! Bounded reads of input files: every file the project reads goes through [`read_bounded`]
//! (bytes) or [`read_text`] / [`read_config`] (UTF-8 text) with the bound of its kind, so a
//! file over its bound, or an endless one such as `/dev/zero`, is an error naming it instead
//! of an allocation of whatever size it has. [`write_file`] and [`create_dir`] are the
//! writing side: their errors name the path too.
//!
//! The bound of each kind of file (the constants live beside the reader of that kind):
//!
//! | kind | bound | constant |
//! |---|---|---|
//! | config files: TOML problem, benchmark, filter and study configs, factor files | 16 MiB | [`MAX_CONFIG_BYTES`] |
//! | `map_server` map YAML files | 1 MiB | `mppi_costs::map_server::MAX_MAP_YAML_BYTES` |
//! | PGM images of maps | 2 bytes per cell of the largest grid (2^26 cells) + 16 MiB of header | `mppi_costs::map_server::MAX_IMAGE_BYTES` |
//! | ETH/UCY annotation files | 256 MiB | `mppi_ethucy::data::MAX_FILE_BYTES` |
//! | shard files of a split run (`--shard`, read by every `merge`) | 256 MiB | `mppi_social::shard::MAX_SHARD_BYTES` |
//! | step recordings (`--record`'s JSON, read by the viewer) | 512 MiB | `mppi_social::driver::record::MAX_RECORDING_BYTES` |
//! | PNG frames the viewer's animation reads back from the browser | 64 MiB | `mppi_social::viewer::animation::MAX_FRAME_BYTES` |
//! | pages: Markdown rewritten in place (`sampling-study --write`), figures' SVG and PNG parts, benchmark estimates (criterion's JSON) | 16 MiB | [`MAX_PAGE_BYTES`] |
//! | system files (`/proc/meminfo`, `/proc/cpuinfo`) | 1 MiB | [`MAX_SYSTEM_FILE_BYTES`] |

use std::io::{Error, ErrorKind, Read};
use std::path::Path;

use crate::error::ConfigError;

/// Largest config file read (TOML problem, benchmark and filter configs): 16 MiB.
pub const MAX_CONFIG_BYTES: u64 = 16 << 20;

/// Largest page read (a Markdown page rewritten in place, a figure's SVG or PNG part,
/// benchmark estimates): 16 MiB.
pub const MAX_PAGE_BYTES: u64 = 16 << 20;

/// Largest system file read (`/proc/meminfo`, `/proc/cpuinfo`): 1 MiB.
pub const MAX_SYSTEM_FILE_BYTES: u64 = 1 << 20;

/// The bytes of `path`, failing with [`ErrorKind::FileTooLarge`] past `max` bytes. An error
/// names the path and says why, keeping the [`ErrorKind`].
pub fn read_bounded(path: &Path, max: u64) -> std::io::Result<Vec<u8>> {
    bounded(path, max).map_err(named(path))
}

/// The text of `path`: at most `max` bytes of UTF-8. An error names the path and says why
/// (missing, unreadable, too large, not UTF-8), keeping the [`ErrorKind`].
pub fn read_text(path: &Path, max: u64) -> std::io::Result<String> {
    bounded_text(path, max).map_err(named(path))
}

/// Writes `contents` to `path`, creating its folder when missing; an error names the path
/// (the folder's, where that cannot be created).
pub fn write_file(path: &Path, contents: impl AsRef<[u8]>) -> std::io::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        create_dir(dir)?;
    }
    std::fs::write(path, contents).map_err(named(path))
}

/// Creates the folder `dir` and its parents when missing; an error names it.
pub fn create_dir(dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir).map_err(named(dir))
}

/// An error's message prefixed with `path`.
fn named(path: &Path) -> impl Fn(Error) -> Error + '_ {
    move |e| Error::new(e.kind(), format!("{}: {e}", path.display()))
}

/// [`read_bounded`] without the path in its errors.
fn bounded(path: &Path, max: u64) -> std::io::Result<Vec<u8>> {
    let too_large = || {
        Error::new(
            ErrorKind::FileTooLarge,
            format!("larger than the {max} bytes read at most"),
        )
    };
    let file = std::fs::File::open(path)?;
    // A regular file says its size; anything else (a pipe, a device) is read up to the bound.
    if file.metadata().is_ok_and(|m| m.is_file() && m.len() > max) {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    file.take(max.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max {
        return Err(too_large());
    }
    Ok(bytes)
}

/// [`read_text`] without the path in its errors.
fn bounded_text(path: &Path, max: u64) -> std::io::Result<String> {
    String::from_utf8(bounded(path, max)?)
        .map_err(|e| Error::new(ErrorKind::InvalidData, format!("not UTF-8 text: {e}")))
}

/// The text of config file `path` (at most [`MAX_CONFIG_BYTES`], UTF-8); errors are
/// [`ConfigError::Parse`] naming the file.
pub fn read_config(path: &Path) -> Result<String, ConfigError> {
    bounded_text(path, MAX_CONFIG_BYTES).map_err(|e| ConfigError::Parse {
        source_name: path.display().to_string(),
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_over_its_bound_is_an_error_and_one_at_it_is_read() {
        let path = std::env::temp_dir().join(format!("mppi-files-{}.toml", std::process::id()));
        std::fs::write(&path, "a = 1\n").unwrap();
        assert_eq!(read_bounded(&path, 6).unwrap(), b"a = 1\n");
        let e = read_bounded(&path, 5).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::FileTooLarge);
        assert!(
            e.to_string().starts_with(&format!("{}: larger than", path.display())),
            "{e}"
        );
        assert_eq!(read_config(&path).unwrap(), "a = 1\n");
        assert_eq!(read_text(&path, 6).unwrap(), "a = 1\n");
        let e = read_text(&path, 5).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::FileTooLarge);
        assert!(
            e.to_string().starts_with(&format!("{}: larger than", path.display())),
            "{e}"
        );
        std::fs::write(&path, b"a = \xff\n").unwrap();
        let e = read_text(&path, 64).unwrap_err();
        assert!(e.to_string().contains("not UTF-8 text"), "{e}");
        assert!(read_config(&path).unwrap_err().to_string().contains("not UTF-8 text"));
        std::fs::remove_file(&path).unwrap();
        let missing = read_config(&path).unwrap_err();
        assert!(missing.to_string().contains(&path.display().to_string()), "{missing}");
        let missing = read_text(&path, 64).unwrap_err();
        assert_eq!(missing.kind(), ErrorKind::NotFound);
        assert!(missing.to_string().contains(&path.display().to_string()), "{missing}");
    }

    #[test]
    fn writes_create_the_folder_and_errors_name_the_path() {
        let dir = std::env::temp_dir().join(format!("mppi-files-write-{}", std::process::id()));
        let path = dir.join("a/b.txt");
        write_file(&path, "x").unwrap();
        assert_eq!(read_text(&path, 1).unwrap(), "x");
        // A folder where the file's folder should be: both calls name what they could not make.
        let blocked = path.join("c.txt");
        let e = write_file(&blocked, "y").unwrap_err();
        assert!(e.to_string().starts_with(&format!("{}: ", path.display())), "{e}");
        let e = create_dir(&blocked).unwrap_err();
        assert!(e.to_string().starts_with(&format!("{}: ", blocked.display())), "{e}");
        let e = write_file(&dir.join("a"), "z").unwrap_err();
        assert!(
            e.to_string().starts_with(&format!("{}: ", dir.join("a").display())),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_endless_file_stops_at_its_bound() {
        let e = read_text(Path::new("/dev/zero"), 1 << 10).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::FileTooLarge);
        assert!(e.to_string().starts_with("/dev/zero: "), "{e}");
    }
}
