//! A reader of greyscale PGM images (Netpbm `P5` binary and `P2` plain), the image format of
//! ROS `map_server` maps: a header of magic, width, height and maxval (whitespace-separated,
//! `#` comments to the end of a line anywhere in it, after maxval too), then the samples, top
//! row first; binary samples take one byte up to maxval 255 and two (big-endian) up to 65535.
//!
//! A binary image's samples are its last `width * height * (1 or 2)` bytes: the header may
//! carry comments after maxval (as Netpbm allows), and the samples' first byte may be `#`
//! without the two being confused, since the file's size says where the samples start.

use mppi::ConfigError;

use crate::map::cell_count;

/// A decoded image: samples row-major from the top row, each in `0..=maxval`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pgm {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// The white level (1 to 65535).
    pub maxval: u16,
    /// `width * height` samples, top row first.
    pub pixels: Vec<u16>,
}

/// Decodes `bytes`; errors are [`ConfigError::Parse`] naming `source` and the byte offset.
pub fn parse(bytes: &[u8], source: &str) -> Result<Pgm, ConfigError> {
    let mut r = Reader { bytes, at: 0, source };
    let plain = match bytes.get(..2) {
        Some(b"P5") => false,
        Some(b"P2") => true,
        _ => return Err(r.error("not a PGM image: the magic number is not P5 or P2")),
    };
    r.at = 2;
    let width = r.number("width")?;
    let height = r.number("height")?;
    let maxval = r.number("maxval")?;
    if !(1..=65535).contains(&maxval) {
        return Err(r.error(&format!("maxval {maxval} is not in 1..=65535")));
    }
    // Bounded before anything of the header's size is allocated.
    let n = cell_count(width, height).ok_or_else(|| {
        r.error(&format!(
            "{width} x {height} image: sides must be in 1..=2^24 with at most 2^26 cells in all"
        ))
    })?;
    let pixels = if plain {
        // A number is at most 2^26; each sample fits in u16 once checked against maxval below.
        (0..n)
            .map(|_| r.number("sample").map(|v| v as u32))
            .collect::<Result<Vec<_>, _>>()?
    } else {
        r.raster_start(n, maxval > 255);
        r.binary(n, maxval > 255)?
    };
    r.end(width, height)?;
    if let Some(i) = pixels.iter().position(|&p| p as usize > maxval) {
        return Err(r.error(&format!("sample {i} is {} > maxval {maxval}", pixels[i])));
    }
    Ok(Pgm {
        width,
        height,
        maxval: maxval as u16,
        pixels: pixels.into_iter().map(|p| p as u16).collect(),
    })
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    source: &'a str,
}

impl Reader<'_> {
    fn error(&self, message: &str) -> ConfigError {
        ConfigError::Parse {
            source_name: self.source.into(),
            message: format!("byte {}: {message}", self.at),
        }
    }

    /// Skips whitespace and comments.
    fn skip_space(&mut self) {
        while let Some(&b) = self.bytes.get(self.at) {
            match b {
                b'#' => {
                    while self.bytes.get(self.at).is_some_and(|&b| b != b'\n' && b != b'\r') {
                        self.at += 1;
                    }
                }
                b if b.is_ascii_whitespace() => self.at += 1,
                _ => break,
            }
        }
    }

    /// Skips whitespace and comments, then reads a decimal number (at most 65535 for a
    /// sample, 2^26 for a size: larger ones are errors before they can overflow).
    fn number(&mut self, what: &str) -> Result<usize, ConfigError> {
        self.skip_space();
        let start = self.at;
        let mut value = 0usize;
        while let Some(&b) = self.bytes.get(self.at).filter(|b| b.is_ascii_digit()) {
            value = value * 10 + usize::from(b - b'0');
            if value > 1 << 26 {
                return Err(self.error(&format!("{what} is too large")));
            }
            self.at += 1;
        }
        let separated = self
            .bytes
            .get(self.at)
            .is_none_or(|b| b.is_ascii_whitespace() || *b == b'#');
        if self.at == start || !separated {
            let found = if self.at < self.bytes.len() {
                "a non-digit"
            } else {
                "the end of the file"
            };
            return Err(self.error(&format!("expected the {what} (a decimal number), found {found}")));
        }
        Ok(value)
    }

    /// Moves past the end of a binary header, just after maxval: to where the last `n` samples
    /// start when only whitespace and comments lead there, ending in a whitespace byte (the
    /// comments Netpbm allows after maxval); otherwise past the one whitespace byte that
    /// separates maxval from the samples, for [`Reader::binary`] and [`Reader::end`] to report
    /// the size mismatch.
    fn raster_start(&mut self, n: usize, wide: bool) {
        let delimiter = self.at + 1;
        let Some(start) = self.bytes.len().checked_sub(n * if wide { 2 } else { 1 }) else {
            self.at = delimiter;
            return;
        };
        let mut header = Reader {
            bytes: &self.bytes[..start],
            at: self.at,
            source: self.source,
        };
        header.skip_space();
        let ends_in_space = start > self.at && self.bytes[start - 1].is_ascii_whitespace();
        self.at = if header.at == start && ends_in_space {
            start
        } else {
            delimiter
        };
    }

    /// `n` binary samples of one or two bytes each.
    fn binary(&mut self, n: usize, wide: bool) -> Result<Vec<u32>, ConfigError> {
        let size = if wide { 2 } else { 1 };
        let data = self.bytes.get(self.at..).unwrap_or_default();
        if data.len() < n * size {
            return Err(self.error(&format!(
                "truncated pixel data: {} bytes for {n} samples of {size} byte(s)",
                data.len()
            )));
        }
        let samples = data[..n * size].chunks_exact(size);
        self.at += n * size;
        Ok(samples
            .map(|s| s.iter().fold(0, |v, &b| (v << 8) | u32::from(b)))
            .collect())
    }

    /// Fails unless only whitespace (plain) or nothing (binary) follows the samples: more
    /// data than the header's size says is a size mismatch, not a second image.
    fn end(&mut self, width: usize, height: usize) -> Result<(), ConfigError> {
        if self.bytes[..2] == *b"P2" {
            self.skip_space();
        }
        let extra = self.bytes.len() - self.at;
        if extra == 0 {
            return Ok(());
        }
        Err(self.error(&format!(
            "size mismatch: {extra} bytes after the samples of a {width} x {height} image"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(bytes: &[u8]) -> String {
        parse(bytes, "map.pgm").unwrap_err().to_string()
    }

    #[test]
    fn binary_and_plain_images_with_comments_are_read() {
        let mut p5 = b"P5\n# made by hand\n3 2 # size\n255\n".to_vec();
        p5.extend([0, 127, 255, 10, 20, 30]);
        let image = parse(&p5, "a.pgm").unwrap();
        assert_eq!((image.width, image.height, image.maxval), (3, 2, 255));
        assert_eq!(image.pixels, [0, 127, 255, 10, 20, 30]);
        let plain = parse(b"P2 2 2\n#c\n15\n0 15\n7\t8\n", "b.pgm").unwrap();
        assert_eq!((plain.width, plain.height, plain.maxval), (2, 2, 15));
        assert_eq!(plain.pixels, [0, 15, 7, 8]);
        // Comments after maxval, as Netpbm allows, and samples that begin with `#`.
        for header in [
            &b"P5 2 1 255 # after maxval\n"[..],
            b"P5 2 1 255\n# own line\n",
            b"P5 2 1 255#\r",
        ] {
            let mut bytes = header.to_vec();
            bytes.extend(b"#\n");
            let image = parse(&bytes, "d.pgm").unwrap();
            assert_eq!(image.pixels, [u16::from(b'#'), u16::from(b'\n')], "{header:?}");
        }
        let mut wide = b"P5 2 1 65535\n".to_vec();
        wide.extend([0x12, 0x34, 0xff, 0xff]);
        assert_eq!(parse(&wide, "c.pgm").unwrap().pixels, [0x1234, 0xffff]);
    }

    #[test]
    fn malformed_images_are_errors_naming_the_file_and_byte() {
        let m = message(b"P6 1 1 255\n\0\0\0");
        assert!(
            m.contains("map.pgm") && m.contains("byte 0") && m.contains("magic"),
            "{m}"
        );
        let m = message(b"P5 2 2 255\n\0\0\0");
        assert!(m.contains("byte 11") && m.contains("truncated pixel data"), "{m}");
        let m = message(b"P5 2 x 255\n\0\0");
        assert!(m.contains("byte 5") && m.contains("height"), "{m}");
        let m = message(b"P2 2 1 255 3");
        assert!(m.contains("end of the file") && m.contains("sample"), "{m}");
        let m = message(b"P5 1 1 255\n\0\0");
        assert!(
            m.contains("byte 12") && m.contains("size mismatch: 1 bytes after"),
            "{m}"
        );
        let m = message(b"P2 1 1 255\n0 7\n");
        assert!(m.contains("size mismatch"), "{m}");
        let m = message(b"P2 2 1 9 3 10");
        assert!(m.contains("sample 1 is 10 > maxval 9"), "{m}");
        let m = message(b"P5 1 1 70000\n\0");
        assert!(m.contains("maxval 70000"), "{m}");
        // A huge header is refused before anything of its size is allocated.
        let m = message(b"P5 65536 65536 255\n");
        assert!(m.contains("byte 18: 65536 x 65536 image") && m.contains("2^26"), "{m}");
        let m = message(b"P5 99999999999999999999 1 255\n");
        assert!(m.contains("width is too large"), "{m}");
    }
}
