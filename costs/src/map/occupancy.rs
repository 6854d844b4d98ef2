//! A 2-D occupancy grid placed in the world as ROS places one, with a bilinear lookup.
//!
//! The grid has `width` columns and `height` rows of square cells `resolution` metres wide.
//! `origin = [x, y, yaw]` is the pose of the lower-left corner of cell (0, 0) (ROS
//! `map_server`'s `origin`); the grid's columns run along the origin's x axis, rows along its
//! y axis, row 0 at the bottom (a `map_server` image is flipped on load: its top row has the
//! largest y). Cell values lie in [0, 1]: 0 free, 1 occupied.

use mppi::ConfigError;
use mppi::error::{ensure, ensure_finite, ensure_positive};

/// Most cells a grid may hold (2^26, 256 MiB of `f32`): a bound checked before any
/// allocation, so a corrupt header cannot ask for more.
pub const MAX_CELLS: usize = 1 << 26;

/// Cells of a grid, row-major from the bottom row, with their placement in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    width: usize,
    height: usize,
    resolution: f32,
    origin: [f32; 3],
    cells: Vec<f32>,
}

/// `width * height` when both sides are in 1..=2^24 (which keeps cell indices exact in the
/// f32 lookup) and the product is at most [`MAX_CELLS`].
pub fn cell_count(width: usize, height: usize) -> Option<usize> {
    let side = 1..=1 << 24;
    let cells = width.checked_mul(height).filter(|&n| n <= MAX_CELLS);
    cells.filter(|_| side.contains(&width) && side.contains(&height))
}

impl OccupancyGrid {
    /// A grid of `width x height` cells, `cells` row-major with row 0 at the bottom.
    ///
    /// Fails (naming `occupancy_grid.<field>`) unless the size is within [`MAX_CELLS`] and
    /// matches `cells`, `resolution` is finite and > 0, the origin is finite and every cell
    /// lies in [0, 1].
    pub fn new(
        width: usize,
        height: usize,
        resolution: f32,
        origin: [f32; 3],
        cells: Vec<f32>,
    ) -> Result<Self, ConfigError> {
        let n = cell_count(width, height).ok_or_else(|| {
            ConfigError::invalid(
                "occupancy_grid.size",
                (width, height),
                "width and height must be in 1..=2^24 with at most 2^26 cells in all",
            )
        })?;
        ensure(
            cells.len() == n,
            "occupancy_grid.cells",
            cells.len(),
            &format!("must hold width x height = {n} values"),
        )?;
        ensure_positive("occupancy_grid.resolution", resolution)?;
        ensure(
            origin.iter().all(|v| v.is_finite()),
            "occupancy_grid.origin",
            origin,
            "must be finite",
        )?;
        if let Some(i) = cells.iter().position(|v| !(0.0..=1.0).contains(v)) {
            let field = format!("occupancy_grid.cells[{i}]");
            return Err(ConfigError::invalid(field, cells[i], "cell values must lie in [0, 1]"));
        }
        Ok(Self {
            width,
            height,
            resolution,
            origin,
            cells,
        })
    }

    /// Number of columns.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Cell size (m).
    pub fn resolution(&self) -> f32 {
        self.resolution
    }

    /// Pose `[x, y, yaw]` of the lower-left corner of cell (0, 0).
    pub fn origin(&self) -> [f32; 3] {
        self.origin
    }

    /// All cells, row-major, row 0 at the bottom.
    pub fn cells(&self) -> &[f32] {
        &self.cells
    }

    /// The value of the cell in column `col` and row `row`.
    ///
    /// # Panics
    /// If the cell is outside the grid.
    pub fn value(&self, col: usize, row: usize) -> f32 {
        assert!(
            col < self.width && row < self.height,
            "cell ({col}, {row}) outside the grid"
        );
        self.cells[row * self.width + col]
    }

    /// The same placement with other cells (e.g. inflated ones).
    pub(crate) fn with_cells(&self, cells: Vec<f32>) -> Self {
        debug_assert_eq!(cells.len(), self.cells.len());
        Self { cells, ..self.clone() }
    }

    /// The world-to-grid transform of this grid.
    pub fn frame(&self) -> GridFrame {
        let (sin, cos) = f64::from(self.origin[2]).sin_cos();
        GridFrame {
            origin: [self.origin[0], self.origin[1]],
            cos: cos as f32,
            sin: sin as f32,
            inv_resolution: 1.0 / self.resolution,
            size: [self.width as f32, self.height as f32],
        }
    }

    /// The (column, row) of the cell holding world point (x, y), `None` outside the grid.
    pub fn cell_at(&self, x: f32, y: f32) -> Option<(usize, usize)> {
        let [gx, gy] = self.frame().to_grid(x, y);
        let inside = gx >= 0.0 && gy >= 0.0 && gx < self.width as f32 && gy < self.height as f32;
        inside.then_some((gx as usize, gy as usize))
    }

    /// Bilinear interpolation between cell centres at world point (x, y), `outside` beyond
    /// the grid; see [`GridFrame::lookup`].
    pub fn lookup(&self, x: f32, y: f32, outside: f32) -> f32 {
        self.frame().lookup(&self.cells, x, y, outside)
    }
}

/// A grid's placement reduced to the numbers its lookup uses (the WGSL twin reads the same
/// `f32`s, so both sides round alike).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridFrame {
    /// World position of the grid's lower-left corner.
    pub origin: [f32; 2],
    /// Cosine of the origin's yaw.
    pub cos: f32,
    /// Sine of the origin's yaw.
    pub sin: f32,
    /// Cells per metre.
    pub inv_resolution: f32,
    /// Width and height in cells.
    pub size: [f32; 2],
}

impl GridFrame {
    /// World point (x, y) in grid units: cell (i, j) spans [i, i + 1) x [j, j + 1).
    #[inline(always)]
    pub fn to_grid(&self, x: f32, y: f32) -> [f32; 2] {
        let (dx, dy) = (x - self.origin[0], y - self.origin[1]);
        // Rotate by -yaw into the grid's axes.
        let u = self.cos * dx + self.sin * dy;
        let v = self.cos * dy - self.sin * dx;
        [u * self.inv_resolution, v * self.inv_resolution]
    }

    /// Bilinear interpolation of `cells` (row-major, [`GridFrame::size`]) between cell centres at
    /// world point (x, y): `outside` beyond the grid; between the outermost centres and the
    /// grid's edge the edge cells' values extend outwards (the lookup is clamped).
    #[inline(always)]
    pub fn lookup(&self, cells: &[f32], x: f32, y: f32, outside: f32) -> f32 {
        let [gx, gy] = self.to_grid(x, y);
        let [w, h] = self.size;
        if !(gx >= 0.0 && gy >= 0.0 && gx < w && gy < h) {
            return outside;
        }
        // Cell centres sit at half-integers: shift so they are integers, then clamp.
        let cx = (gx - 0.5).clamp(0.0, w - 1.0);
        let cy = (gy - 0.5).clamp(0.0, h - 1.0);
        let (x0, y0) = (cx.floor(), cy.floor());
        let (fx, fy) = (cx - x0, cy - y0);
        let (width, height) = (w as usize, h as usize);
        let (i0, j0) = (x0 as usize, y0 as usize);
        let (i1, j1) = ((i0 + 1).min(width - 1), (j0 + 1).min(height - 1));
        let at = |i: usize, j: usize| cells[j * width + i];
        let bottom = (1.0 - fx) * at(i0, j0) + fx * at(i1, j0);
        let top = (1.0 - fx) * at(i0, j1) + fx * at(i1, j1);
        (1.0 - fy) * bottom + fy * top
    }
}

/// Checks a finite value used in place of an unknown or outside cell.
pub(crate) fn check_fill(field: &str, value: f32) -> Result<(), ConfigError> {
    ensure_finite(field, value)?;
    ensure((0.0..=1.0).contains(&value), field, value, "must lie in [0, 1]")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 3 x 2 cells of 0.5 m: bottom row 0, 0.2, 0.4; top row 0.6, 0.8, 1.
    fn grid(origin: [f32; 3]) -> OccupancyGrid {
        OccupancyGrid::new(3, 2, 0.5, origin, vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]).unwrap()
    }

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() <= 1e-6
    }

    #[test]
    fn lookup_at_centres_between_them_at_edges_and_outside() {
        let g = grid([1.0, 2.0, 0.0]);
        // Cell centres: x = 1.25, 1.75, 2.25; y = 2.25, 2.75.
        assert_eq!(g.lookup(1.25, 2.25, 9.0), 0.0);
        assert_eq!(g.lookup(1.75, 2.25, 9.0), 0.2);
        assert_eq!(g.lookup(2.25, 2.75, 9.0), 1.0);
        // Halfway between two centres in x, and in both directions.
        assert!(close(g.lookup(1.5, 2.25, 9.0), 0.1));
        assert!(close(g.lookup(1.5, 2.5, 9.0), 0.4));
        // A quarter of the way from centre (0, 0) towards (1, 1):
        // 0.75 * (0.75 * 0 + 0.25 * 0.2) + 0.25 * (0.75 * 0.6 + 0.25 * 0.8) = 0.2.
        assert!(close(g.lookup(1.375, 2.375, 9.0), 0.2));
        // Between the outermost centre and the edge the edge value holds.
        assert_eq!(g.lookup(1.05, 2.1, 9.0), 0.0);
        assert_eq!(g.lookup(2.45, 2.9, 9.0), 1.0);
        assert!(close(g.lookup(2.45, 2.5, 9.0), 0.7));
        // Outside, including exactly on the far edges.
        for (x, y) in [(0.99, 2.5), (1.5, 1.99), (2.5, 2.5), (1.5, 3.0), (f32::NAN, 2.5)] {
            assert_eq!(g.lookup(x, y, 9.0), 9.0, "({x}, {y})");
        }
    }

    #[test]
    fn the_origins_yaw_turns_the_grid_about_its_corner() {
        // Turned a quarter to the left: the grid's x axis is the world's y axis, its y axis
        // the world's -x.
        let g = grid([1.0, 2.0, std::f32::consts::FRAC_PI_2]);
        // Cell (2, 1) (value 1) has its centre at grid (1.25, 0.75) m: world (1 - 0.75, 2 + 1.25).
        assert!(close(g.lookup(0.25, 3.25, 9.0), 1.0));
        // Cell (1, 0) (0.2) at grid (0.75, 0.25): world (0.75, 2.75).
        assert!(close(g.lookup(0.75, 2.75, 9.0), 0.2));
        // Midway between cells (0, 0) and (0, 1): grid (0.25, 0.5) -> world (0.5, 2.25).
        assert!(close(g.lookup(0.5, 2.25, 9.0), 0.3));
        // What was inside unturned is outside now.
        assert_eq!(g.lookup(1.25, 2.25, 9.0), 9.0);
        assert_eq!(g.cell_at(0.25, 3.25), Some((2, 1)));
        assert_eq!(g.cell_at(1.25, 2.25), None);
    }

    #[test]
    fn a_single_cell_grid_is_constant_inside() {
        let g = OccupancyGrid::new(1, 1, 2.0, [0.0; 3], vec![0.5]).unwrap();
        assert_eq!(g.lookup(0.1, 1.9, 0.0), 0.5);
        assert_eq!(g.lookup(2.1, 1.0, 0.0), 0.0);
    }

    #[test]
    fn malformed_grids_are_rejected_by_field() {
        let err = |r: Result<OccupancyGrid, ConfigError>| r.unwrap_err().field().unwrap().to_owned();
        assert_eq!(
            err(OccupancyGrid::new(2, 2, 1.0, [0.0; 3], vec![0.0; 3])),
            "occupancy_grid.cells"
        );
        assert_eq!(
            err(OccupancyGrid::new(0, 2, 1.0, [0.0; 3], vec![])),
            "occupancy_grid.size"
        );
        assert_eq!(
            err(OccupancyGrid::new(1 << 14, 1 << 13, 1.0, [0.0; 3], vec![])),
            "occupancy_grid.size"
        );
        assert_eq!(
            err(OccupancyGrid::new(usize::MAX, 2, 1.0, [0.0; 3], vec![])),
            "occupancy_grid.size"
        );
        assert_eq!(
            err(OccupancyGrid::new(1, 1, 0.0, [0.0; 3], vec![0.0])),
            "occupancy_grid.resolution"
        );
        assert_eq!(
            err(OccupancyGrid::new(1, 1, 1.0, [f32::NAN, 0.0, 0.0], vec![0.0])),
            "occupancy_grid.origin"
        );
        assert_eq!(
            err(OccupancyGrid::new(1, 2, 1.0, [0.0; 3], vec![0.0, 1.5])),
            "occupancy_grid.cells[1]"
        );
    }
}
