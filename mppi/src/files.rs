//! Bounded reads of input files: a file over its limit is an error naming it, not an
//! allocation of whatever size it has.

use std::io::Read;
use std::path::Path;

use crate::error::ConfigError;

/// Largest config file read (TOML problem, benchmark and filter configs): 16 MiB.
pub const MAX_CONFIG_BYTES: u64 = 16 << 20;

/// The bytes of `path`, failing with [`std::io::ErrorKind::FileTooLarge`] past `max` bytes.
pub fn read_bounded(path: &Path, max: u64) -> std::io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(max.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max {
        return Err(std::io::Error::new(
            std::io::ErrorKind::FileTooLarge,
            format!("larger than the {max} bytes read at most"),
        ));
    }
    Ok(bytes)
}

/// The text of config file `path` (at most [`MAX_CONFIG_BYTES`], UTF-8); errors are
/// [`ConfigError::Parse`] naming the file.
pub fn read_config(path: &Path) -> Result<String, ConfigError> {
    let parse = |message: String| ConfigError::Parse {
        source_name: path.display().to_string(),
        message,
    };
    let bytes = read_bounded(path, MAX_CONFIG_BYTES).map_err(|e| parse(e.to_string()))?;
    String::from_utf8(bytes).map_err(|e| parse(e.to_string()))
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
        assert_eq!(e.kind(), std::io::ErrorKind::FileTooLarge);
        assert_eq!(read_config(&path).unwrap(), "a = 1\n");
        std::fs::remove_file(&path).unwrap();
        let missing = read_config(&path).unwrap_err();
        assert!(missing.to_string().contains(&path.display().to_string()), "{missing}");
    }
}
