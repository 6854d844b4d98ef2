//! A 2-D costmap: the bilinear value of an (optionally inflated) occupancy grid under each
//! rollout position.

use std::fmt;
use std::path::PathBuf;
use std::sync::Arc;

use mppi::gpu::GpuForm;
use mppi::{Batch, ConfigError, Cost, CostSpec, DeviceData, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

use crate::map::Inflation;
use crate::map::load_map;
use crate::map::{GridFrame, OccupancyGrid, check_fill};

/// `weight * sum_t c(p_t)`, with `c` the bilinear interpolation of the costed grid between
/// cell centres ([`OccupancyGrid::lookup`]) and [`Costmap::outside`] beyond the grid.
///
/// A costmap with a goal term alone stalls at a wall between the robot and the goal (the
/// straight-line pull has a minimum there): add the [`NavigationFunction`](crate::NavigationFunction),
/// the cost-to-go over the same map, to get through doors (docs/costmap.md has the recipe).
///
/// The costed cells are the map's own, or the map's with [`Inflation`] applied. The map and
/// the costed cells are shared ([`Arc`], [`DeviceData`]), so a clone is cheap; the map changes
/// only through [`Costmap::set_grid`], which makes new device data (a GPU backend uploads the
/// cells again then, and only then: a change of weight keeps them).
///
/// ```
/// use mppi_costs::{Costmap, Inflation, OccupancyGrid};
/// // 4 x 3 cells of 0.5 m with the lower-left corner at (0, 0), one occupied cell.
/// let mut cells = vec![0.0; 12];
/// cells[5] = 1.0;
/// let grid = OccupancyGrid::new(4, 3, 0.5, [0.0, 0.0, 0.0], cells).unwrap();
/// let inflation = Inflation { inscribed_radius: 0.3, radius: 1.0, decay: 3.0 };
/// let costmap = Costmap::new(grid, Some(inflation), 100.0).unwrap();
/// // The occupied cell's centre (column 1, row 1) is at (0.75, 0.75).
/// assert_eq!(costmap.value_at(0.75, 0.75), 1.0);
/// assert_eq!(costmap.value_at(-1.0, 0.0), costmap.outside);
/// ```
#[derive(Clone)]
pub struct Costmap {
    /// Weight of the term.
    pub weight: f32,
    /// Value of points outside the grid, in [0, 1] (default 1: as occupied).
    pub outside: f32,
    inflation: Option<Inflation>,
    grid: Arc<OccupancyGrid>,
    /// The costed cells, row-major from the bottom row, as the WGSL form reads them.
    costed: DeviceData,
    frame: GridFrame,
}

impl fmt::Debug for Costmap {
    // The cells are left out: a map holds up to 2^26 of them.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Costmap")
            .field("weight", &self.weight)
            .field("outside", &self.outside)
            .field("inflation", &self.inflation)
            .field("size", &(self.grid.width(), self.grid.height()))
            .field("resolution", &self.grid.resolution())
            .field("origin", &self.grid.origin())
            .finish()
    }
}

impl Costmap {
    /// The costmap of `grid`, inflated when `inflation` is given, with `weight`; points
    /// outside the grid cost as occupied ones ([`Costmap::outside`] = 1).
    pub fn new(grid: OccupancyGrid, inflation: Option<Inflation>, weight: f32) -> Result<Self, ConfigError> {
        if let Some(inflation) = &inflation {
            inflation.validate("costmap")?;
        }
        let costmap = Self {
            weight,
            outside: 1.0,
            inflation,
            frame: grid.frame(),
            costed: costed(inflation, &grid),
            grid: Arc::new(grid),
        };
        costmap.validate()?;
        Ok(costmap)
    }

    /// The map as given (before inflation).
    pub fn grid(&self) -> &OccupancyGrid {
        &self.grid
    }

    /// The cells the cost reads (row-major from the bottom row): the map's, inflated if the
    /// costmap inflates.
    pub fn costed_cells(&self) -> &[f32] {
        self.costed.words()
    }

    /// The inflation applied to the map, if any.
    pub fn inflation(&self) -> Option<Inflation> {
        self.inflation
    }

    /// Replaces the map (e.g. a door closed) and inflates it as before.
    pub fn set_grid(&mut self, grid: OccupancyGrid) {
        self.frame = grid.frame();
        self.costed = costed(self.inflation, &grid);
        self.grid = Arc::new(grid);
    }

    /// The unweighted cost `c(x, y)` of one point.
    pub fn value_at(&self, x: f32, y: f32) -> f32 {
        self.frame.lookup(self.costed.words(), x, y, self.outside)
    }
}

impl Costmap {
    /// What the WGSL form reads, with `weight` in place of the costmap's own (for a term that
    /// keeps its weight outside, as [`NavigationFunction`](crate::map::NavigationFunction) does).
    pub(crate) fn write_data_weighted(&self, weight: f32, data: &mut WgslData) {
        let f = &self.frame;
        data.push(CostmapData {
            origin: f.origin,
            cos: f.cos,
            sin: f.sin,
            inv_resolution: f.inv_resolution,
            size: f.size,
            outside: self.outside,
            weight,
        });
    }
}

/// The cells a costmap reads: `grid`'s, inflated if `inflation` is given.
fn costed(inflation: Option<Inflation>, grid: &OccupancyGrid) -> DeviceData {
    DeviceData::new(match inflation {
        Some(inflation) => inflation.inflated_cells(grid),
        None => grid.cells().to_vec(),
    })
}

impl Cost for Costmap {
    fn name(&self) -> &str {
        "costmap"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        crate::check_weight("costmap", self.weight)?;
        check_fill("costmap.outside", self.outside)
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        crate::check_planar("costmap", state_dim)
    }

    fn running(&self, _point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        let [x, y] = state.columns();
        let cells = self.costed.words();
        for ((a, &x), &y) in acc.iter_mut().zip(x).zip(y) {
            *a += self.frame.lookup(cells, x, y, self.outside);
        }
    }

    fn finish(&self, acc: &mut [f32]) {
        acc.iter_mut().for_each(|a| *a *= self.weight);
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for Costmap {
    fn code(&self) -> WgslCode {
        WgslCode::new("costmap", include_str!("costmap.wgsl")).with_record::<CostmapData>()
    }

    fn write_data(&self, data: &mut WgslData) {
        self.write_data_weighted(self.weight, data);
    }

    fn device_data(&self) -> Option<&DeviceData> {
        Some(&self.costed)
    }
}

/// Config of a [`Costmap`] (`kind = "costmap"`), its map a `map_server` YAML file:
///
/// ```toml
/// [[costs]]
/// kind = "costmap"
/// map = "examples/map-nav/maps/office.yaml"  # relative to the current directory
/// weight = 200.0
/// unknown = 1.0   # optional: value of the map's unknown cells (default 1, as occupied)
/// outside = 1.0   # optional: value beyond the map (default 1)
/// inflation = { inscribed_radius = 0.25, radius = 0.8, decay = 4.0 }  # optional
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostmapSpec {
    /// The `map_server` YAML file; a relative path is taken from the current directory.
    pub map: PathBuf,
    /// Weight of the term.
    pub weight: f32,
    /// Inflation of the occupied cells, if any.
    #[serde(default)]
    pub inflation: Option<Inflation>,
    /// Value of the map's unknown cells, in [0, 1].
    #[serde(default = "occupied")]
    pub unknown: f32,
    /// Value beyond the map, in [0, 1].
    #[serde(default = "occupied")]
    pub outside: f32,
}

fn occupied() -> f32 {
    1.0
}

#[typetag::serde(name = "costmap")]
impl CostSpec for CostmapSpec {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        // Named as the spec's field here: `load_map` would name its own parameter.
        check_fill("costmap.unknown", self.unknown)?;
        let mut costmap = Costmap::new(load_map(&self.map, self.unknown)?, self.inflation, self.weight)?;
        costmap.outside = self.outside;
        crate::validated(&costmap)
    }
}

mppi::wgsl_record! {
    /// What the WGSL form reads: the grid's frame (see `GridFrame`), the value outside the
    /// grid and the weight; the cells are the device data.
    struct CostmapData {
        origin: [f32; 2],
        cos: f32,
        sin: f32,
        inv_resolution: f32,
        size: [f32; 2],
        outside: f32,
        weight: f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::running_at;

    /// 3 x 2 cells of 1 m at (-1, 0): bottom row 0, 0.5, 1; top row 0, 0, 0.
    fn grid() -> OccupancyGrid {
        OccupancyGrid::new(3, 2, 1.0, [-1.0, 0.0, 0.0], vec![0.0, 0.5, 1.0, 0.0, 0.0, 0.0]).unwrap()
    }

    #[test]
    fn running_values_are_weighted_lookups_summed_over_points() {
        let mut costmap = Costmap::new(grid(), None, 10.0).unwrap();
        costmap.outside = 0.25;
        // Centres of cells (1, 0) and (2, 0), halfway between (1, 0) and (1, 1), outside.
        let values = running_at(&costmap, 0, &[[0.5, 0.5], [1.5, 0.5], [0.5, 1.0], [5.0, 0.0]]);
        assert_eq!(values, [5.0, 10.0, 2.5, 2.5]);
        // Two points sum before the weight.
        let (state, control) = ([0.5, 1.5, 0.5, 0.5, 0.0, 0.0], [0.0; 4]);
        let mut acc = [0.0; 2];
        for point in 0..2 {
            costmap.running(point, &Batch::new(&state, 2), &Batch::new(&control, 2), &mut acc);
        }
        costmap.finish(&mut acc);
        assert_eq!(acc, [10.0, 20.0]);
    }

    #[test]
    fn inflation_and_a_new_grid_change_what_is_costed() {
        let inflation = Inflation {
            inscribed_radius: 0.0,
            radius: 1.5,
            decay: 1.0,
        };
        let mut costmap = Costmap::new(grid(), Some(inflation), 1.0).unwrap();
        // Cell (1, 1) is 1 m from the occupied (2, 0)'s centre diagonally: sqrt 2 m.
        assert_eq!(costmap.value_at(0.5, 1.5), (-(2f32.sqrt())).exp());
        assert_eq!(costmap.value_at(1.5, 1.5), (-1.0f32).exp());
        assert_eq!(costmap.grid(), &grid());
        let clone = costmap.clone();
        let before = costmap.device_data().unwrap().clone();
        assert!(
            clone.device_data().unwrap().is(&before),
            "a clone shares the device data"
        );
        costmap.weight = 2.0;
        assert!(costmap.device_data().unwrap().is(&before), "a new weight keeps it");
        let empty = OccupancyGrid::new(3, 2, 1.0, [-1.0, 0.0, 0.0], vec![0.0; 6]).unwrap();
        costmap.set_grid(empty);
        assert_eq!(costmap.value_at(1.5, 0.5), 0.0);
        assert!(
            !costmap.device_data().unwrap().is(&before),
            "a new map is new device data"
        );
        assert_eq!(costmap.costed_cells(), [0.0; 6]);
        assert_eq!(clone.value_at(1.5, 0.5), 1.0, "clones keep their own map");
    }

    #[test]
    fn bad_parameters_are_rejected_by_field() {
        let bad = Costmap::new(grid(), None, -1.0).unwrap_err();
        assert_eq!(bad.field(), Some("costmap.weight"));
        let mut costmap = Costmap::new(grid(), None, 1.0).unwrap();
        costmap.outside = 2.0;
        assert_eq!(costmap.validate().unwrap_err().field(), Some("costmap.outside"));
        let inflation = Inflation {
            inscribed_radius: 1.0,
            radius: 0.5,
            decay: 1.0,
        };
        let bad = Costmap::new(grid(), Some(inflation), 1.0).unwrap_err();
        assert_eq!(bad.field(), Some("costmap.inflation.radius"));
        assert!(costmap.check_dims(1, 2).is_err() && costmap.check_dims(3, 2).is_ok());
    }

    #[test]
    fn the_spec_loads_its_map_from_toml() {
        let dir = std::env::temp_dir().join(format!("mppi-costmap-spec-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("m.pgm"), b"P2 2 1 255 255 0\n").unwrap();
        let yaml = "image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\n\
                    free_thresh: 0.2\nnegate: 0\n";
        std::fs::write(dir.join("m.yaml"), yaml).unwrap();
        let toml = format!(
            "kind = \"costmap\"\nmap = {:?}\nweight = 3.0\noutside = 0.5\n\
             inflation = {{ inscribed_radius = 0.0, radius = 2.0, decay = 1.0 }}\n",
            dir.join("m.yaml")
        );
        let spec: Box<dyn CostSpec> = toml::from_str(&toml).unwrap();
        let cost = spec.build().unwrap();
        assert_eq!(cost.name(), "costmap");
        // Free cell 1 m from the occupied one: exp(-1); then outside.
        let e = (-1.0f32).exp();
        assert_eq!(
            running_at(cost.as_ref(), 0, &[[0.5, 0.5], [1.5, 0.5], [9.0, 0.5]]),
            [3.0 * e, 3.0, 1.5]
        );
        let missing = toml.replace("m.yaml", "none.yaml");
        let spec: Box<dyn CostSpec> = toml::from_str(&missing).unwrap();
        let Err(e) = spec.build() else {
            panic!("built without its map")
        };
        assert!(e.to_string().contains("none.yaml"), "{e}");
        let typo: Result<Box<dyn CostSpec>, _> = toml::from_str(&format!("{toml}wieght = 1.0\n"));
        assert!(typo.unwrap_err().to_string().contains("wieght"));
        // A bad value for the map's unknown cells names the spec's field.
        let spec: Box<dyn CostSpec> = toml::from_str(&format!("{toml}unknown = 1.5\n")).unwrap();
        assert_eq!(spec.build().err().unwrap().field(), Some("costmap.unknown"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
