//! Maps in the ROS `map_server` format: a YAML file naming a PGM image and placing it.

use std::path::{Path, PathBuf};

use mppi::ConfigError;
use mppi::files::{MAX_CONFIG_BYTES, read_bounded, read_config};
use yaml_rust2::{Yaml, YamlLoader};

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
}

/// Loads the map of the YAML file at `path`, its unknown cells valued `unknown` (in [0, 1];
/// 1, treating them as occupied, is the safe choice).
pub fn load_map(path: &Path, unknown: f32) -> Result<OccupancyGrid, ConfigError> {
    let yaml = MapYaml::read(path)?;
    let name = yaml.image.display().to_string();
    // A binary image holds at most two bytes per cell beyond its header.
    let bytes = read_bounded(&yaml.image, 2 * MAX_CELLS as u64 + MAX_CONFIG_BYTES)
        .map_err(|e| field_error(path, "image", &format!("cannot read {name}: {e}")))?;
    yaml.grid(&pgm::parse(&bytes, &name)?, unknown)
}

/// A [`ConfigError::Parse`] naming `file` and `field`.
fn field_error(file: &Path, field: &str, message: &str) -> ConfigError {
    ConfigError::Parse {
        source_name: file.display().to_string(),
        message: format!("field `{field}`: {message}"),
    }
}

impl MapYaml {
    /// Reads and checks the YAML file at `path`.
    pub fn read(path: &Path) -> Result<Self, ConfigError> {
        Self::parse(&read_config(path)?, path)
    }

    /// Parses and checks `text`, the YAML file at `path` (which names errors and resolves
    /// the image).
    pub fn parse(text: &str, path: &Path) -> Result<Self, ConfigError> {
        let docs = YamlLoader::load_from_str(text).map_err(|e| ConfigError::Parse {
            source_name: path.display().to_string(),
            message: e.to_string(),
        })?;
        let fields = Fields {
            doc: docs.first().unwrap_or(&Yaml::BadValue),
            path,
        };
        let image = fields
            .get("image")?
            .as_str()
            .ok_or_else(|| fields.wrong("image", "a string"))?;
        let origin = fields.get("origin")?.as_vec().filter(|v| v.len() == 3);
        let origin = origin.ok_or_else(|| fields.wrong("origin", "a list [x, y, yaw]"))?;
        let mut pose = [0.0; 3];
        for (p, v) in pose.iter_mut().zip(origin) {
            *p = number(v)
                .filter(|v| v.is_finite())
                .ok_or_else(|| fields.wrong("origin", "three finite numbers"))? as f32;
        }
        let yaml = Self {
            image: path.parent().unwrap_or(Path::new("")).join(image),
            resolution: fields.number("resolution")? as f32,
            origin: pose,
            occupied_thresh: fields.number("occupied_thresh")?,
            free_thresh: fields.number("free_thresh")?,
            negate: fields.flag("negate")?,
            mode: fields.mode()?,
        };
        yaml.check(path)?;
        Ok(yaml)
    }

    fn check(&self, path: &Path) -> Result<(), ConfigError> {
        let bad = |field, value: f64, message| Err(field_error(path, field, &format!("{value}: {message}")));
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
}

impl Fields<'_> {
    fn wrong(&self, field: &str, expected: &str) -> ConfigError {
        let found = match &self.doc[field] {
            Yaml::Real(_) | Yaml::Integer(_) => "a number",
            Yaml::String(_) => "a string",
            Yaml::Boolean(_) => "a boolean",
            Yaml::Array(_) => "a list",
            Yaml::Hash(_) => "a mapping",
            _ => "null",
        };
        field_error(self.path, field, &format!("expected {expected}, found {found}"))
    }

    fn get(&self, field: &str) -> Result<&Yaml, ConfigError> {
        if !self.doc.is_hash() {
            return Err(field_error(self.path, field, "missing: the file is not a YAML mapping"));
        }
        match &self.doc[field] {
            Yaml::BadValue => Err(field_error(self.path, field, "missing")),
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
            Yaml::String(s) if s == "raw" => Err(field_error(
                self.path,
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
    fn a_malformed_image_is_an_error_naming_the_image() {
        let dir = folder("image");
        let path = write_map(&dir, GOOD);
        std::fs::write(dir.join("room.pgm"), b"P5\n3 2\n255\n\0\0").unwrap();
        let m = load_map(&path, 1.0).unwrap_err().to_string();
        assert!(m.contains("room.pgm") && m.contains("truncated pixel data"), "{m}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
