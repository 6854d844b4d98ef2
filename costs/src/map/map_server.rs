//! Maps in the ROS `map_server` format: a YAML file naming a PGM image and placing it.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use mppi::ConfigError;
use mppi::files::{MAX_CONFIG_BYTES, read_bounded, read_text};
use yaml_rust2::parser::Parser;
use yaml_rust2::{Event, Yaml, YamlLoader};

use super::pgm::{self, Pgm};
use crate::map::{MAX_CELLS, OccupancyGrid, check_fill};

/// How pixels between the two thresholds become cell values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapMode {
    /// Unknown: the caller's unknown value.
    Trinary,
    /// Scaled linearly between the thresholds to [0, 0.99].
    Scale,
}

/// The fields of a `map_server` YAML file.
#[derive(Debug, Clone, PartialEq)]
pub struct MapYaml {
    /// The image's path (resolved against the YAML file's folder).
    pub image: PathBuf,
    /// Cell size (m).
    pub resolution: f32,
    /// Pose `[x, y, yaw]` of the image's lower-left corner.
    pub origin: [f32; 3],
    /// Occupancy above which a cell is occupied.
    pub occupied_thresh: f64,
    /// Occupancy below which a cell is free.
    pub free_thresh: f64,
    /// Whether white is occupied rather than black.
    pub negate: bool,
    /// How cells between the thresholds are valued.
    pub mode: MapMode,
    /// The line of the `image` field (for errors reading the image).
    pub image_line: Option<usize>,
}

/// Loads the map of the YAML file at `path`, its unknown cells valued `unknown` (in [0, 1];
/// 1, treating them as occupied, is the safe choice).
pub fn load_map(path: &Path, unknown: f32) -> Result<OccupancyGrid, ConfigError> {
    let yaml = MapYaml::read(path)?;
    let bytes = read_bounded(&yaml.image, MAX_IMAGE_BYTES)
        .map_err(|e| field_error(path, yaml.image_line, "image", &format!("cannot read the image: {e}")))?;
    yaml.grid(&pgm::parse(&bytes, &yaml.image.display().to_string())?, unknown)
}

/// Largest map YAML file read: 1 MiB (a `map_server` file is a few hundred bytes).
pub const MAX_MAP_YAML_BYTES: u64 = 1 << 20;

/// Largest map image read: two bytes per cell of the largest grid ([`MAX_CELLS`], a binary
/// image of maxval above 255) and 16 MiB of header and comments.
pub const MAX_IMAGE_BYTES: u64 = 2 * MAX_CELLS as u64 + MAX_CONFIG_BYTES;

/// Deepest nesting of lists and mappings in a map YAML file (a `map_server` file has 2).
pub const MAX_MAP_YAML_DEPTH: usize = 16;

/// A [`ConfigError::Parse`] naming `file`, `field` and its line, where known.
fn field_error(file: &Path, line: Option<usize>, field: &str, message: &str) -> ConfigError {
    let message = format!("field `{field}`: {message}");
    match line {
        Some(line) => line_error(file, line, &message),
        None => ConfigError::Parse {
            source_name: file.display().to_string(),
            message,
        },
    }
}

/// A [`ConfigError::Parse`] naming `file` and `line`.
fn line_error(file: &Path, line: usize, message: &str) -> ConfigError {
    ConfigError::Parse {
        source_name: file.display().to_string(),
        message: format!("line {line}: {message}"),
    }
}

/// Checks the parser's events of `text` (the YAML file at `path`) before any document is
/// built: no alias, nesting at most [`MAX_MAP_YAML_DEPTH`]. Returns the line of each key of
/// the first document's top-level mapping (the first, where a key is given twice).
fn scan(text: &str, path: &Path) -> Result<HashMap<String, usize>, ConfigError> {
    let mut parser = Parser::new_from_str(text);
    let (mut depth, mut documents, mut top_nodes) = (0usize, 0usize, 0usize);
    let mut root_is_mapping = false;
    let mut lines = HashMap::new();
    loop {
        let (event, mark) = parser.next_token().map_err(|e| ConfigError::Parse {
            source_name: path.display().to_string(),
            message: e.to_string(),
        })?;
        let line = mark.line();
        let key = match &event {
            Event::StreamEnd => return Ok(lines),
            Event::DocumentStart => {
                documents += 1;
                root_is_mapping = false;
                None
            }
            Event::Alias(_) => {
                return Err(line_error(
                    path,
                    line,
                    "aliases (`*name`) are not accepted in map files: write the value out",
                ));
            }
            Event::SequenceEnd | Event::MappingEnd => {
                depth -= 1;
                None
            }
            Event::MappingStart(..) if depth == 0 => {
                root_is_mapping = documents == 1;
                None
            }
            Event::Scalar(value, ..) => Some(value.as_str()),
            _ => None,
        };
        // A node directly in the first document's top-level mapping: keys and values alternate.
        let is_node = matches!(
            event,
            Event::Scalar(..) | Event::SequenceStart(..) | Event::MappingStart(..)
        );
        if is_node && depth == 1 && root_is_mapping {
            if top_nodes % 2 == 0
                && let Some(key) = key
            {
                lines.entry(key.to_string()).or_insert(line);
            }
            top_nodes += 1;
        }
        if matches!(event, Event::SequenceStart(..) | Event::MappingStart(..)) {
            depth += 1;
            if depth > MAX_MAP_YAML_DEPTH {
                return Err(line_error(
                    path,
                    line,
                    &format!("lists and mappings nest deeper than {MAX_MAP_YAML_DEPTH}"),
                ));
            }
        }
    }
}

impl MapYaml {
    /// Reads and checks the YAML file at `path`.
    pub fn read(path: &Path) -> Result<Self, ConfigError> {
        let text = read_text(path, MAX_MAP_YAML_BYTES).map_err(|e| ConfigError::Parse {
            source_name: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::parse(&text, path)
    }

    /// Parses and checks `text`, the YAML file at `path` (which names errors and resolves
    /// the image); a leading byte order mark is skipped, aliases and nesting deeper than
    /// [`MAX_MAP_YAML_DEPTH`] are errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, ConfigError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let lines = scan(text, path)?;
        let docs = YamlLoader::load_from_str(text).map_err(|e| ConfigError::Parse {
            source_name: path.display().to_string(),
            message: e.to_string(),
        })?;
        let fields = Fields {
            doc: docs.first().unwrap_or(&Yaml::BadValue),
            path,
            lines,
        };
        let image = fields
            .get("image")?
            .as_str()
            .ok_or_else(|| fields.wrong("image", "a string"))?;
        let origin = fields.get("origin")?.as_vec().filter(|v| v.len() == 3);
        let origin = origin.ok_or_else(|| fields.wrong("origin", "a list [x, y, yaw]"))?;
        let mut pose = [0.0; 3];
        for (p, v) in pose.iter_mut().zip(origin) {
            let finite = number(v).filter(|v| v.is_finite());
            *p = fields.single(
                "origin",
                v,
                finite.ok_or_else(|| fields.wrong("origin", "three finite numbers"))?,
            )?;
        }
        let resolution = fields.number("resolution")?;
        let yaml = Self {
            image: path.parent().unwrap_or(Path::new("")).join(image),
            resolution: fields.single("resolution", fields.get("resolution")?, resolution)?,
            origin: pose,
            occupied_thresh: fields.number("occupied_thresh")?,
            free_thresh: fields.number("free_thresh")?,
            negate: fields.flag("negate")?,
            mode: fields.mode()?,
            image_line: fields.lines.get("image").copied(),
        };
        yaml.check(&fields)?;
        Ok(yaml)
    }

    fn check(&self, fields: &Fields<'_>) -> Result<(), ConfigError> {
        let bad = |field, value: f64, message| Err(fields.error(field, &format!("{value}: {message}")));
        if !(self.resolution.is_finite() && self.resolution > 0.0) {
            return bad("resolution", self.resolution.into(), "must be finite and > 0");
        }
        for (field, value) in [
            ("occupied_thresh", self.occupied_thresh),
            ("free_thresh", self.free_thresh),
        ] {
            if !(0.0..=1.0).contains(&value) {
                return bad(field, value, "must lie in [0, 1]");
            }
        }
        if self.free_thresh >= self.occupied_thresh {
            return bad("free_thresh", self.free_thresh, "must be below occupied_thresh");
        }
        Ok(())
    }

    /// The grid of `image` placed by these fields, unknown cells valued `unknown`.
    pub fn grid(&self, image: &Pgm, unknown: f32) -> Result<OccupancyGrid, ConfigError> {
        check_fill("map_server.unknown", unknown)?;
        let white = f64::from(image.maxval);
        let value = |p: u16| {
            let p = f64::from(p);
            let occ = if self.negate { p / white } else { (white - p) / white };
            if occ > self.occupied_thresh {
                1.0
            } else if occ < self.free_thresh {
                0.0
            } else {
                match self.mode {
                    MapMode::Trinary => unknown,
                    MapMode::Scale => {
                        (0.99 * (occ - self.free_thresh) / (self.occupied_thresh - self.free_thresh)) as f32
                    }
                }
            }
        };
        // The image's top row is the grid's last.
        let cells = image
            .pixels
            .chunks_exact(image.width)
            .rev()
            .flatten()
            .map(|&p| value(p))
            .collect();
        OccupancyGrid::new(image.width, image.height, self.resolution, self.origin, cells)
    }
}

/// The top-level mapping of a YAML file, read field by field.
struct Fields<'a> {
    doc: &'a Yaml,
    path: &'a Path,
    /// The line of each top-level key.
    lines: HashMap<String, usize>,
}

impl Fields<'_> {
    /// An error naming the file, the field's line (where it is present) and the field.
    fn error(&self, field: &str, message: &str) -> ConfigError {
        field_error(self.path, self.lines.get(field).copied(), field, message)
    }

    /// `value` (the number `v` of `field`) as `f32`; an error quoting `v` as written when it is
    /// beyond `f32`'s range.
    fn single(&self, field: &str, v: &Yaml, value: f64) -> Result<f32, ConfigError> {
        let single = value as f32;
        if value.is_finite() && !single.is_finite() {
            let written = match v {
                Yaml::Real(text) => text.clone(),
                _ => value.to_string(),
            };
            return Err(self.error(
                field,
                &format!("{written} is beyond the range of a 32-bit float (about ±3.4e38)"),
            ));
        }
        Ok(single)
    }

    fn wrong(&self, field: &str, expected: &str) -> ConfigError {
        let found = match &self.doc[field] {
            Yaml::Real(_) | Yaml::Integer(_) => "a number",
            Yaml::String(_) => "a string",
            Yaml::Boolean(_) => "a boolean",
            Yaml::Array(_) => "a list",
            Yaml::Hash(_) => "a mapping",
            _ => "null",
        };
        self.error(field, &format!("expected {expected}, found {found}"))
    }

    fn get(&self, field: &str) -> Result<&Yaml, ConfigError> {
        if !self.doc.is_hash() {
            return Err(field_error(
                self.path,
                None,
                field,
                "missing: the file is not a YAML mapping",
            ));
        }
        match &self.doc[field] {
            Yaml::BadValue => Err(field_error(self.path, None, field, "missing")),
            v => Ok(v),
        }
    }

    fn number(&self, field: &str) -> Result<f64, ConfigError> {
        number(self.get(field)?).ok_or_else(|| self.wrong(field, "a number"))
    }

    /// `negate` as `map_server` accepts it: 0 or 1, or a boolean.
    fn flag(&self, field: &str) -> Result<bool, ConfigError> {
        match self.get(field)? {
            Yaml::Boolean(b) => Ok(*b),
            Yaml::Integer(i @ (0 | 1)) => Ok(*i == 1),
            _ => Err(self.wrong(field, "0, 1, true or false")),
        }
    }

    fn mode(&self) -> Result<MapMode, ConfigError> {
        match &self.doc["mode"] {
            Yaml::BadValue => Ok(MapMode::Trinary),
            Yaml::String(s) if s == "trinary" => Ok(MapMode::Trinary),
            Yaml::String(s) if s == "scale" => Ok(MapMode::Scale),
            Yaml::String(s) if s == "raw" => Err(self.error(
                "mode",
                "raw is not supported (its values are not occupancies): use trinary or scale",
            )),
            _ => Err(self.wrong("mode", "trinary or scale")),
        }
    }
}

/// A YAML number (integer or real) as `f64`.
fn number(v: &Yaml) -> Option<f64> {
    match v {
        Yaml::Integer(i) => Some(*i as f64),
        v => v.as_f64(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "image: room.pgm\nresolution: 0.5\norigin: [1.0, -2, 0.0]\n\
                        occupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n";

    /// A fresh folder for one test's files.
    fn folder(test: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("mppi-map-{}-{test}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// 3 x 2 image, top row black (occupied), grey (unknown), white; bottom row white, black,
    /// 50% grey.
    fn write_map(dir: &Path, yaml: &str) -> PathBuf {
        let mut pgm = b"P5\n3 2\n255\n".to_vec();
        pgm.extend([0, 128, 255, 255, 0, 128]);
        std::fs::write(dir.join("room.pgm"), pgm).unwrap();
        let path = dir.join("room.yaml");
        std::fs::write(&path, yaml).unwrap();
        path
    }

    #[test]
    fn a_good_map_is_placed_flipped_and_thresholded() {
        let dir = folder("good");
        let grid = load_map(&write_map(&dir, GOOD), 0.7).unwrap();
        assert_eq!((grid.width(), grid.height(), grid.resolution()), (3, 2, 0.5));
        assert_eq!(grid.origin(), [1.0, -2.0, 0.0]);
        // Bottom row first: white (free), black (occupied), grey (occ 0.498: unknown).
        assert_eq!(grid.cells(), [0.0, 1.0, 0.7, 1.0, 0.7, 0.0]);
        let negated = GOOD.replace("negate: 0", "negate: true");
        let grid = load_map(&write_map(&dir, &negated), 1.0).unwrap();
        assert_eq!(grid.cells(), [1.0, 0.0, 1.0, 0.0, 1.0, 1.0]);
        let scaled = format!("{GOOD}mode: scale\n");
        let grid = load_map(&write_map(&dir, &scaled), 1.0).unwrap();
        let grey = (0.99 * ((127.0 / 255.0) - 0.196) / (0.65 - 0.196)) as f32;
        assert_eq!(grid.cells(), [0.0, 1.0, grey, 1.0, grey, 0.0]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn malformed_yaml_is_an_error_naming_the_file_and_field() {
        let dir = folder("bad");
        let cases = [
            (GOOD.replace("resolution: 0.5\n", ""), "field `resolution`: missing"),
            (
                GOOD.replace("resolution: 0.5", "resolution: fine"),
                "field `resolution`: expected a number, found a string",
            ),
            (
                GOOD.replace("resolution: 0.5", "resolution: -0.5"),
                "field `resolution`: -0.5: must be finite and > 0",
            ),
            (
                GOOD.replace("resolution: 0.5", "resolution: 0"),
                "field `resolution`: 0: must be",
            ),
            (
                GOOD.replace("origin: [1.0, -2, 0.0]", "origin: [1.0, 2.0]"),
                "field `origin`: expected a list [x, y, yaw], found a list",
            ),
            (
                GOOD.replace("image: room.pgm", "image: [room.pgm]"),
                "field `image`: expected a string, found a list",
            ),
            (
                GOOD.replace("0.65", "1.5"),
                "field `occupied_thresh`: 1.5: must lie in [0, 1]",
            ),
            (
                GOOD.replace("0.196", "-0.1"),
                "field `free_thresh`: -0.1: must lie in [0, 1]",
            ),
            (
                GOOD.replace("0.196", "0.7"),
                "field `free_thresh`: 0.7: must be below occupied_thresh",
            ),
            (
                GOOD.replace("negate: 0", "negate: 2"),
                "field `negate`: expected 0, 1, true or false, found a number",
            ),
            (format!("{GOOD}mode: raw\n"), "field `mode`: raw is not supported"),
            (
                format!("{GOOD}mode: fancy\n"),
                "field `mode`: expected trinary or scale, found a string",
            ),
            (GOOD.replace("room.pgm", "gone.pgm"), "field `image`: cannot read"),
            (
                "- just a list\n".into(),
                "field `image`: missing: the file is not a YAML mapping",
            ),
            ("image: [unclosed\n".into(), "line"),
        ];
        for (yaml, expected) in cases {
            let path = write_map(&dir, &yaml);
            let m = load_map(&path, 1.0).unwrap_err().to_string();
            assert!(
                m.contains(&path.display().to_string()) && m.contains(expected),
                "{m}\nwanted: {expected}"
            );
        }
        let missing = dir.join("none.yaml");
        assert!(load_map(&missing, 1.0).unwrap_err().to_string().contains("none.yaml"));
        let m = load_map(&write_map(&dir, GOOD), 1.5).unwrap_err().to_string();
        assert!(m.contains("map_server.unknown"), "{m}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn field_errors_name_the_line_and_quote_an_out_of_range_number_as_written() {
        let dir = folder("lines");
        let huge = GOOD.replace("origin: [1.0, -2, 0.0]", "origin: [1e39, 0.0, 0.0]");
        let m = load_map(&write_map(&dir, &huge), 1.0).unwrap_err().to_string();
        assert!(
            m.contains("room.yaml: line 3: field `origin`: 1e39 is beyond the range"),
            "{m}"
        );
        let tiny = GOOD.replace("resolution: 0.5", "resolution: -1e300");
        let m = load_map(&write_map(&dir, &tiny), 1.0).unwrap_err().to_string();
        assert!(m.contains("line 2: field `resolution`: -1e300 is beyond"), "{m}");
        let m = load_map(&write_map(&dir, &GOOD.replace("negate: 0", "negate: 7")), 1.0)
            .unwrap_err()
            .to_string();
        assert!(m.contains("line 6: field `negate`"), "{m}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_byte_order_mark_before_the_yaml_is_skipped() {
        let dir = folder("bom");
        let grid = load_map(&write_map(&dir, &format!("\u{feff}{GOOD}")), 0.7).unwrap();
        assert_eq!(grid.cells(), [0.0, 1.0, 0.7, 1.0, 0.7, 0.0]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn aliases_and_deep_nesting_are_refused_before_any_document_is_built() {
        // Nested aliases: each level doubles the one before (2^40 copies of `a` if expanded).
        let mut bomb = String::from("a0: &a0 [x, x]\n");
        for i in 1..=40 {
            bomb += &format!("a{i}: &a{i} [*a{}, *a{}]\n", i - 1, i - 1);
        }
        let dir = folder("bomb");
        let path = write_map(&dir, &format!("{GOOD}{bomb}"));
        let m = load_map(&path, 1.0).unwrap_err().to_string();
        assert!(
            m.contains("room.yaml: line 8: aliases (`*name`) are not accepted"),
            "{m}"
        );
        let deep = format!("{GOOD}deep: {}{}\n", "[".repeat(17), "]".repeat(17));
        let m = load_map(&write_map(&dir, &deep), 1.0).unwrap_err().to_string();
        assert!(m.contains("line 7: lists and mappings nest deeper than 16"), "{m}");
        // Block nesting on one line, as deep as the file allows.
        let block = format!("{GOOD}deep:\n  {}x\n", "- ".repeat(100_000));
        let m = load_map(&write_map(&dir, &block), 1.0).unwrap_err().to_string();
        assert!(m.contains("nest deeper than 16"), "{m}");
        let at_the_limit = format!("{GOOD}deep: {}{}\n", "[".repeat(15), "]".repeat(15));
        load_map(&write_map(&dir, &at_the_limit), 1.0).unwrap();
        std::fs::write(&path, vec![b' '; MAX_MAP_YAML_BYTES as usize + 1]).unwrap();
        let m = load_map(&path, 1.0).unwrap_err().to_string();
        assert!(m.contains("room.yaml") && m.contains("larger than"), "{m}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_malformed_image_is_an_error_naming_the_image() {
        let dir = folder("image");
        let path = write_map(&dir, GOOD);
        std::fs::write(dir.join("room.pgm"), b"P5\n3 2\n255\n\0\0").unwrap();
        let m = load_map(&path, 1.0).unwrap_err().to_string();
        assert!(m.contains("room.pgm") && m.contains("truncated pixel data"), "{m}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
