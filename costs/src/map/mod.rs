//! Maps: occupancy grids placed in the world as ROS places them, their PGM images and
//! `map_server` YAML files, the exact distance transform and inflation, the [`Costmap`]
//! term that reads a grid under each rollout, and the [`NavigationFunction`] that reads the
//! cost-to-go to a goal over one.
//!
//! # The ROS `map_server` format
//!
//! ```yaml
//! image: office.pgm          # relative to the YAML file's folder, or absolute
//! resolution: 0.05           # m per cell, > 0
//! origin: [-1.0, -2.0, 0.0]  # x, y, yaw of the image's lower-left corner
//! occupied_thresh: 0.65      # in [0, 1], above free_thresh
//! free_thresh: 0.196         # in [0, 1]
//! negate: 0                  # 0/1 or false/true
//! mode: trinary              # optional: trinary (default) or scale; raw is rejected
//! ```
//!
//! As `map_server` reads it, a pixel `p` of an image with white level `maxval` has occupancy
//! `occ = (maxval - p) / maxval` (black is occupied), or `p / maxval` with `negate`. A cell is
//! occupied (1) when `occ > occupied_thresh` and free (0) when `occ < free_thresh`; between
//! them it is unknown in `trinary` mode (the caller's unknown value) and
//! `0.99 (occ - free_thresh) / (occupied_thresh - free_thresh)` in `scale` mode
//! (`map_server`'s 0-99 scale). The image's top row becomes the grid's top row (largest y).
//!
//! The YAML is read with `yaml-rust2`: maintained, safe Rust, and with its `encoding` feature
//! off only two small crates of its own. Every error is a [`ConfigError::Parse`](mppi::ConfigError::Parse) naming the
//! file, the line (where the field is present) and the field as written (the YAML file), or
//! the byte (the image).
//!
//! What the reader guarantees on any input: the YAML file is at most [`MAX_MAP_YAML_BYTES`]
//! and the image at most [`MAX_IMAGE_BYTES`] (both read with a bound); a UTF-8 byte order
//! mark before the YAML is skipped (YAML allows one); **aliases (`*name`) are refused**, with
//! the line of the first (a `map_server` file needs none, and each alias may copy a whole
//! subtree, so a few hundred bytes of nested aliases could otherwise expand to gigabytes);
//! lists and mappings nest at most [`MAX_MAP_YAML_DEPTH`] deep (checked on the parser's
//! events before any document is built, so deep nesting cannot exhaust the stack); and every
//! number must fit `f32` as written (`origin: [1e39, 0, 0]` is an error quoting `1e39`).

mod costmap;
mod distance;
mod map_server;
mod navigation;
mod occupancy;
mod pgm;

pub use costmap::{Costmap, CostmapSpec};
pub use distance::{Inflation, distance_transform};
pub use map_server::{MAX_IMAGE_BYTES, MAX_MAP_YAML_BYTES, MAX_MAP_YAML_DEPTH, MapMode, MapYaml, load_map};
pub use navigation::{NavigationFunction, NavigationSpec, cost_to_go};
pub(crate) use occupancy::check_fill;
pub use occupancy::{GridFrame, MAX_CELLS, OccupancyGrid, cell_count};
pub use pgm::{Pgm, parse as parse_pgm};
