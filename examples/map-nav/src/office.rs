//! The shipped map, `maps/office.yaml` + `maps/office.pgm`, and the generator that made it:
//! a 12 m x 8 m office at 0.05 m per cell, three rooms and a corridor joined by doors, with
//! desks, a pillar and a storage corner of unknown space. `map-nav --write-map DIR` writes it
//! again; a test checks the shipped files are what this generator writes.

use std::path::{Path, PathBuf};

use mppi::ConfigError;
use mppi_costs::OccupancyGrid;

/// The shipped map's YAML file.
pub fn map_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("maps/office.yaml")
}

/// Cell size (m).
pub const RESOLUTION: f32 = 0.05;
/// World pose of the map's lower-left corner: the office is centred on (0, 0).
pub const ORIGIN: [f32; 3] = [-6.0, -4.0, 0.0];
/// Columns and rows.
pub const SIZE: (usize, usize) = (240, 160);

/// A rectangle `[x0, y0, x1, y1]` in metres from the map's lower-left corner.
type Rect = [f32; 4];

/// Walls 0.15 m thick; door gaps are where a wall is split.
const WALLS: [Rect; 13] = [
    // Outer walls.
    [0.0, 0.0, 12.0, 0.15],
    [0.0, 7.85, 12.0, 8.0],
    [0.0, 0.0, 0.15, 8.0],
    [11.85, 0.0, 12.0, 8.0],
    // Lower rooms | corridor, door A at x 2 to 3.
    [0.0, 2.9, 2.0, 3.05],
    [3.0, 2.9, 12.0, 3.05],
    // Corridor | upper rooms, door C at x 0.6 to 1.4 and door B at x 9 to 10.
    [0.0, 5.0, 0.6, 5.15],
    [1.4, 5.0, 9.0, 5.15],
    [10.0, 5.0, 12.0, 5.15],
    // Lower rooms split; upper rooms split with door D at y 6.9 to 7.7.
    [6.0, 0.0, 6.15, 2.9],
    [6.0, 5.15, 6.15, 6.9],
    [6.0, 7.7, 6.15, 7.85],
    // The pillar in the corridor.
    [5.8, 3.8, 6.2, 4.2],
];

/// Desks.
const FURNITURE: [Rect; 3] = [[3.6, 0.7, 4.6, 1.5], [7.2, 6.3, 8.6, 7.1], [1.0, 6.2, 2.2, 6.8]];

/// A storage corner of the upper-left room, never mapped (unknown).
const UNKNOWN: Rect = [0.15, 6.9, 0.9, 7.85];

/// Door B, between the corridor and the upper-right room: `[x0, y0, x1, y1]` from the map's
/// corner, as [`close`] takes it.
pub const DOOR_B: Rect = [9.0, 5.0, 10.0, 5.15];

/// The start pose (x, y, heading) in the lower-left room and the goal in the upper-right one,
/// in world coordinates.
pub fn start_and_goal() -> ([f32; 3], [f32; 2]) {
    let [ox, oy, _] = ORIGIN;
    ([ox + 1.0, oy + 1.0, 0.0], [ox + 10.6, oy + 6.6])
}

/// Whether the centre of cell (col, row) of cells `res` metres wide lies in `r`.
fn covers(r: &Rect, res: f32, col: usize, row: usize) -> bool {
    let (x, y) = ((col as f32 + 0.5) * res, (row as f32 + 0.5) * res);
    x >= r[0] && x < r[2] && y >= r[1] && y < r[3]
}

/// The image as `map_server` reads it: top row first, 0 occupied, 205 unknown, 254 free.
pub fn pgm() -> Vec<u8> {
    let (w, h) = SIZE;
    let mut bytes = format!("P5\n# office map, made by map-nav's office.rs\n{w} {h}\n255\n").into_bytes();
    for row in (0..h).rev() {
        bytes.extend((0..w).map(|col| {
            if WALLS.iter().chain(&FURNITURE).any(|r| covers(r, RESOLUTION, col, row)) {
                0
            } else if covers(&UNKNOWN, RESOLUTION, col, row) {
                205
            } else {
                254
            }
        }));
    }
    bytes
}

/// The YAML file naming `office.pgm`.
pub fn yaml() -> String {
    let [x, y, yaw] = ORIGIN;
    format!(
        "image: office.pgm\nresolution: {RESOLUTION}\norigin: [{x:.1}, {y:.1}, {yaw:.1}]\n\
         occupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\nmode: trinary\n"
    )
}

/// Writes `office.yaml` and `office.pgm` into `dir`, returning the YAML file's path.
pub fn write(dir: &Path) -> std::io::Result<PathBuf> {
    mppi::files::write_file(&dir.join("office.pgm"), pgm())?;
    let path = dir.join("office.yaml");
    mppi::files::write_file(&path, yaml())?;
    Ok(path)
}

/// `grid` with the cells whose centres lie in `r` (metres from the map's corner) occupied.
pub fn close(grid: &OccupancyGrid, r: Rect) -> Result<OccupancyGrid, ConfigError> {
    let w = grid.width();
    let mut cells = grid.cells().to_vec();
    for (i, c) in cells.iter_mut().enumerate() {
        if covers(&r, grid.resolution(), i % w, i / w) {
            *c = 1.0;
        }
    }
    OccupancyGrid::new(w, grid.height(), grid.resolution(), grid.origin(), cells)
}
