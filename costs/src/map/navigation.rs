//! A navigation function: the cost-to-go over an occupancy grid to a goal, through the cells
//! a robot of a given clearance fits in, read under each rollout position as a costmap reads
//! its cells.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::fmt;
use std::path::PathBuf;
use std::sync::Arc;

use mppi::error::ensure_non_negative;
use mppi::gpu::GpuForm;
use mppi::{Batch, ConfigError, Cost, CostSpec, DeviceData, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

use crate::map::{Costmap, OccupancyGrid, distance_transform, load_map};

/// The cost-to-go grid of `map` towards `goal` (world coordinates): each cell's 8-connected
/// shortest-path length to the goal's cell (steps of one cell, or `sqrt 2` cells diagonally)
/// through the cells whose centre is farther than `clearance` (m) from the centre of every
/// occupied cell (value 1), divided by the longest such length, so that the values lie in
/// [0, 1]; 1 where the goal cannot be reached (the blocked cells included).
///
/// Errors name the field: `navigation.clearance` (finite, >= 0), `navigation.goal` (finite, on
/// the map, its cell clear by more than `clearance`).
///
/// ```
/// use mppi_costs::map::{OccupancyGrid, cost_to_go};
/// // 3 x 1 cells of 1 m, the goal in the left one.
/// let map = OccupancyGrid::new(3, 1, 1.0, [0.0; 3], vec![0.0; 3]).unwrap();
/// let route = cost_to_go(&map, [0.5, 0.5], 0.0).unwrap();
/// assert_eq!(route.cells(), [0.0, 0.5, 1.0]);
/// ```
pub fn cost_to_go(map: &OccupancyGrid, goal: [f32; 2], clearance: f32) -> Result<OccupancyGrid, ConfigError> {
    ensure_non_negative("navigation.clearance", clearance)?;
    crate::check_point("navigation.goal", goal)?;
    let (w, h, res) = (map.width(), map.height(), f64::from(map.resolution()));
    let cells = map.cells();
    let distance = distance_transform(w, h, |i| cells[i] >= 1.0);
    let open = |i: usize| distance[i] * map.resolution() > clearance;
    let (col, row) = map
        .cell_at(goal[0], goal[1])
        .ok_or_else(|| ConfigError::invalid("navigation.goal", goal, "must lie on the map"))?;
    let goal_cell = row * w + col;
    if !open(goal_cell) {
        return Err(ConfigError::invalid(
            "navigation.goal",
            goal,
            format!("must be more than the clearance ({clearance} m) from every occupied cell"),
        ));
    }
    // Dijkstra from the goal; non-negative f64 lengths order like their bits.
    let mut length = vec![f64::INFINITY; w * h];
    let mut queue = BinaryHeap::from([Reverse((0f64.to_bits(), goal_cell))]);
    length[goal_cell] = 0.0;
    while let Some(Reverse((bits, i))) = queue.pop() {
        let d = f64::from_bits(bits);
        if d > length[i] {
            continue;
        }
        let (col, row) = ((i % w) as isize, (i / w) as isize);
        for (dc, dr) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
            let (c, r) = (col + dc, row + dr);
            if c < 0 || r < 0 || c >= w as isize || r >= h as isize {
                continue;
            }
            let j = r as usize * w + c as usize;
            let step = if dc != 0 && dr != 0 {
                std::f64::consts::SQRT_2
            } else {
                1.0
            } * res;
            if open(j) && d + step < length[j] {
                length[j] = d + step;
                queue.push(Reverse(((d + step).to_bits(), j)));
            }
        }
    }
    let longest = length
        .iter()
        .copied()
        .filter(|d| d.is_finite())
        .fold(0.0, f64::max)
        .max(res);
    let values = length
        .iter()
        .map(|&d| if d.is_finite() { (d / longest) as f32 } else { 1.0 });
    OccupancyGrid::new(w, h, map.resolution(), map.origin(), values.collect())
}

/// `weight * sum_t n(p_t)`, `n` the bilinear value of the [`cost_to_go`] grid of a map towards
/// a goal (1 beyond the map): a navigation function, whose only minimum is the goal, so that
/// rollouts are drawn around walls rather than into them.
///
/// A [`Costmap`] with a goal term alone stalls at a wall between the robot and the goal (the
/// straight-line pull has a local minimum there); this term is what the `map-nav` example adds
/// to get through doors (see docs/costmap.md). It reads its cells as a costmap does, on the
/// CPU and on the GPU (the costmap's WGSL form, the cells device data uploaded once and again
/// only when the route changes).
///
/// The route follows the goal and the map: [`NavigationFunction::set_goal`] and
/// [`NavigationFunction::set_grid`] compute it again, so through the term's handle
/// `controller.update_part(handle, |n| n.set_goal([x, y]))` moves the goal. A goal the route
/// cannot reach from (off the map, or within the clearance of an obstacle) leaves the route as
/// it was and makes [`Cost::validate`] fail naming `navigation.goal`, so the controller
/// refuses the change and keeps the term it had.
///
/// ```
/// use mppi_costs::{NavigationFunction, OccupancyGrid};
/// // 5 x 3 cells of 1 m, a wall in column 2 but for the top row.
/// let mut cells = vec![0.0; 15];
/// cells[2] = 1.0;
/// cells[5 + 2] = 1.0;
/// let map = OccupancyGrid::new(5, 3, 1.0, [0.0; 3], cells).unwrap();
/// let mut nav = NavigationFunction::new(map, [0.5, 0.5], 0.0, 10.0).unwrap();
/// assert_eq!(nav.value_at(0.5, 0.5), 0.0);
/// // Cell (3, 0), behind the wall, is 3 sqrt 2 + 1 m of route away (diagonally over (1, 1),
/// // (2, 2) and (3, 1), then down), more than the 1 + sqrt 2 m of (1, 2) nearer the gap.
/// assert!(nav.value_at(3.5, 0.5) > nav.value_at(1.5, 2.5));
/// nav.set_goal([9.0, 0.0]);
/// assert_eq!(mppi::Cost::validate(&nav).unwrap_err().field(), Some("navigation.goal"));
/// ```
#[derive(Clone)]
pub struct NavigationFunction {
    /// Weight of the term.
    pub weight: f32,
    goal: [f32; 2],
    clearance: f32,
    map: Arc<OccupancyGrid>,
    /// The cost-to-go as an uninflated costmap of weight 1 (its cells and its GPU form).
    route: Costmap,
    /// Why the last goal or map could not be routed, if it could not.
    refused: Option<ConfigError>,
}

impl fmt::Debug for NavigationFunction {
    // The cells are left out, as a costmap's are.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("NavigationFunction")
            .field("weight", &self.weight)
            .field("goal", &self.goal)
            .field("clearance", &self.clearance)
            .field("size", &(self.map.width(), self.map.height()))
            .field("refused", &self.refused)
            .finish()
    }
}

impl NavigationFunction {
    /// The navigation function of `map` towards `goal` for a robot `clearance` metres from
    /// occupied cells ([`cost_to_go`]), with `weight`.
    pub fn new(map: OccupancyGrid, goal: [f32; 2], clearance: f32, weight: f32) -> Result<Self, ConfigError> {
        let route = Costmap::new(cost_to_go(&map, goal, clearance)?, None, 1.0)?;
        let term = Self {
            weight,
            goal,
            clearance,
            map: Arc::new(map),
            route,
            refused: None,
        };
        term.validate()?;
        Ok(term)
    }

    /// The goal the route leads to (the one last asked for).
    pub fn goal(&self) -> [f32; 2] {
        self.goal
    }

    /// The clearance (m) the route keeps from occupied cells.
    pub fn clearance(&self) -> f32 {
        self.clearance
    }

    /// The map the route is computed on.
    pub fn grid(&self) -> &OccupancyGrid {
        &self.map
    }

    /// The cost-to-go cells (row-major from the bottom row), in [0, 1].
    pub fn route_cells(&self) -> &[f32] {
        self.route.costed_cells()
    }

    /// Moves the goal and computes the route again (see [`NavigationFunction`] for a goal that
    /// cannot be routed).
    pub fn set_goal(&mut self, goal: [f32; 2]) {
        self.goal = goal;
        self.reroute();
    }

    /// Replaces the map (e.g. a door closed) and computes the route again.
    pub fn set_grid(&mut self, map: OccupancyGrid) {
        self.map = Arc::new(map);
        self.reroute();
    }

    /// The unweighted cost `n(x, y)` of one point.
    pub fn value_at(&self, x: f32, y: f32) -> f32 {
        self.route.value_at(x, y)
    }

    fn reroute(&mut self) {
        match cost_to_go(&self.map, self.goal, self.clearance) {
            Ok(route) => {
                self.route.set_grid(route);
                self.refused = None;
            }
            Err(e) => self.refused = Some(e),
        }
    }
}

impl Cost for NavigationFunction {
    fn name(&self) -> &str {
        "navigation"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        if let Some(refused) = &self.refused {
            return Err(refused.clone());
        }
        crate::check_weight("navigation", self.weight)
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        crate::check_planar("navigation", state_dim)
    }

    fn running(&self, point: usize, state: &Batch<'_>, control: &Batch<'_>, acc: &mut [f32]) {
        self.route.running(point, state, control, acc);
    }

    fn finish(&self, acc: &mut [f32]) {
        acc.iter_mut().for_each(|a| *a *= self.weight);
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

/// The costmap's WGSL form, with the term's weight.
impl GpuForm for NavigationFunction {
    fn code(&self) -> WgslCode {
        self.route.code()
    }

    fn write_data(&self, data: &mut WgslData) {
        self.route.write_data_weighted(self.weight, data);
    }

    fn device_data(&self) -> Option<&DeviceData> {
        self.route.device_data()
    }
}

/// Config of a [`NavigationFunction`] (`kind = "navigation"`), its map a `map_server` YAML file
/// (unknown cells taken as occupied):
///
/// ```toml
/// [[costs]]
/// kind = "navigation"
/// map = "examples/map-nav/maps/office.yaml"  # relative to the current directory
/// goal = [4.8, 2.8]
/// clearance = 0.2
/// weight = 400.0
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NavigationSpec {
    /// The `map_server` YAML file; a relative path is taken from the current directory.
    pub map: PathBuf,
    /// The goal (m).
    pub goal: [f32; 2],
    /// The clearance (m) the route keeps from occupied cells.
    pub clearance: f32,
    /// Weight of the term.
    pub weight: f32,
}

#[typetag::serde(name = "navigation")]
impl CostSpec for NavigationSpec {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        let map = load_map(&self.map, 1.0)?;
        crate::validated(&NavigationFunction::new(map, self.goal, self.clearance, self.weight)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::running_at;

    const S: f32 = std::f32::consts::SQRT_2;

    /// 5 x 3 cells of 1 m, a wall in column 2 but for the top row.
    fn walled() -> OccupancyGrid {
        let mut cells = vec![0.0; 15];
        cells[2] = 1.0;
        cells[5 + 2] = 1.0;
        OccupancyGrid::new(5, 3, 1.0, [0.0; 3], cells).unwrap()
    }

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() < 1e-6
    }

    #[test]
    fn the_route_goes_around_a_wall() {
        let route = cost_to_go(&walled(), [0.5, 0.5], 0.0).unwrap();
        let to = |c: usize, r: usize| route.value(c, r);
        assert_eq!(to(0, 0), 0.0);
        assert_eq!(to(2, 0), 1.0, "the wall is unreachable");
        // The longest route, to (4, 0), runs diagonally over (1, 1), (2, 2) and (3, 1): 4 sqrt 2.
        // (1, 2) is 1 + sqrt 2 away, (3, 2) 2 sqrt 2 + 1, (1, 0) one cell.
        let longest = 4.0 * S;
        assert_eq!(to(4, 0), 1.0);
        assert!(close(to(1, 0), 1.0 / longest));
        assert!(close(to(1, 2), (1.0 + S) / longest));
        assert!(close(to(3, 2), (2.0 * S + 1.0) / longest));
    }

    #[test]
    fn the_clearance_closes_a_gap_and_lengths_are_in_cells_of_the_grid() {
        // 3 x 3 cells of 0.5 m, the middle column occupied but for its top cell (1, 2): a gap
        // whose cell centre is 0.5 m from the wall's. The goal is in the top-left cell (0, 2),
        // 0.71 m from the nearest occupied centre.
        let mut cells = vec![0.0; 9];
        cells[1] = 1.0;
        cells[3 + 1] = 1.0;
        let map = OccupancyGrid::new(3, 3, 0.5, [0.0; 3], cells).unwrap();
        let open = cost_to_go(&map, [0.25, 1.25], 0.4).unwrap();
        // Through the gap: (1, 2), then diagonally to (2, 1), then down to (2, 0): 2 + sqrt 2
        // cells, the longest; (0, 0) is two cells down.
        let longest = 2.0 + S;
        assert_eq!(open.value(0, 2), 0.0);
        assert_eq!(open.value(2, 0), 1.0);
        assert!(close(open.value(2, 1), (1.0 + S) / longest));
        assert!(close(open.value(0, 0), 2.0 / longest));
        // A clearance of 0.5 m closes every cell 0.5 m from the wall, the gap's among them:
        // (2, 2) is clear but cut off, (0, 0) is closed.
        let shut = cost_to_go(&map, [0.25, 1.25], 0.5).unwrap();
        assert_eq!(shut.value(0, 2), 0.0);
        assert_eq!(shut.value(2, 2), 1.0);
        assert_eq!(shut.value(0, 0), 1.0);
    }

    #[test]
    fn the_term_weights_the_route_and_follows_its_goal() {
        let mut nav = NavigationFunction::new(walled(), [0.5, 0.5], 0.0, 10.0).unwrap();
        let values = running_at(&nav, 0, &[[0.5, 0.5], [4.5, 0.5], [9.0, 9.0]]);
        assert_eq!(values, [0.0, 10.0, 10.0], "goal, farthest cell, beyond the map");
        let before = nav.device_data().unwrap().clone();
        nav.weight = 2.0;
        assert!(nav.device_data().unwrap().is(&before), "a new weight keeps the cells");
        nav.set_goal([4.5, 0.5]);
        nav.validate().unwrap();
        assert!(!nav.device_data().unwrap().is(&before), "a new goal is new device data");
        assert_eq!(nav.value_at(4.5, 0.5), 0.0);
        assert_eq!(nav.value_at(0.5, 0.5), 1.0);
        assert_eq!(nav.goal(), [4.5, 0.5]);
    }

    #[test]
    fn bad_input_is_named_and_a_bad_goal_keeps_the_route() {
        let field = |r: Result<NavigationFunction, ConfigError>| r.unwrap_err().field().unwrap().to_string();
        assert_eq!(
            field(NavigationFunction::new(walled(), [9.0, 0.5], 0.0, 1.0)),
            "navigation.goal"
        );
        assert_eq!(
            field(NavigationFunction::new(walled(), [2.5, 0.5], 0.0, 1.0)),
            "navigation.goal"
        );
        assert_eq!(
            field(NavigationFunction::new(walled(), [f32::NAN, 0.5], 0.0, 1.0)),
            "navigation.goal"
        );
        // (1, 0) is 1 m from the wall's centre: clear of 0.9 m, not of 1 m.
        assert!(NavigationFunction::new(walled(), [1.5, 0.5], 0.9, 1.0).is_ok());
        let near = NavigationFunction::new(walled(), [1.5, 0.5], 1.0, 1.0).unwrap_err();
        assert!(near.to_string().contains("clearance"), "{near}");
        assert_eq!(
            field(NavigationFunction::new(walled(), [0.5, 0.5], -0.1, 1.0)),
            "navigation.clearance"
        );
        assert_eq!(
            field(NavigationFunction::new(walled(), [0.5, 0.5], 0.0, f32::NAN)),
            "navigation.weight"
        );
        let mut nav = NavigationFunction::new(walled(), [0.5, 0.5], 0.0, 1.0).unwrap();
        let route = nav.route_cells().to_vec();
        nav.set_goal([2.5, 1.5]);
        assert_eq!(nav.validate().unwrap_err().field(), Some("navigation.goal"));
        assert_eq!(nav.route_cells(), route, "the route stays as it was");
        nav.set_goal([0.5, 0.5]);
        nav.validate().unwrap();
        assert!(nav.check_dims(1, 2).is_err() && nav.check_dims(3, 2).is_ok());
    }

    #[test]
    fn the_goal_moves_through_the_handle_and_a_bad_one_is_refused() {
        use mppi::{Controller, FnDynamics, MppiConfig, Problem, SerialBackend};
        let model = FnDynamics::new("integrator", 2, 2, |x: &mut [f32], u: &[f32], dt| {
            x[0] += u[0] * dt;
            x[1] += u[1] * dt;
        })
        .unwrap();
        let mut problem = Problem::new(model);
        let nav = problem.add_cost(NavigationFunction::new(walled(), [0.5, 0.5], 0.0, 1.0).unwrap());
        let config = MppiConfig::for_bounds(&[-1.0, -1.0], &[1.0, 1.0]);
        let mut controller = Controller::new(config, problem, SerialBackend::default()).unwrap();
        controller.update_part(nav, |n| n.set_goal([4.5, 0.5])).unwrap();
        assert_eq!(controller.part(nav).unwrap().value_at(4.5, 0.5), 0.0);
        let bad = controller.update_part(nav, |n| n.set_goal([2.5, 0.5])).unwrap_err();
        assert_eq!(bad.field(), Some("navigation.goal"), "{bad}");
        let kept = controller.part(nav).unwrap();
        assert_eq!((kept.goal(), kept.value_at(4.5, 0.5)), ([4.5, 0.5], 0.0));
    }

    #[test]
    fn a_new_map_reroutes() {
        let mut nav = NavigationFunction::new(walled(), [0.5, 0.5], 0.0, 1.0).unwrap();
        let mut closed = walled().cells().to_vec();
        closed[10 + 2] = 1.0; // the gap at the top
        nav.set_grid(OccupancyGrid::new(5, 3, 1.0, [0.0; 3], closed).unwrap());
        nav.validate().unwrap();
        assert_eq!(nav.value_at(3.5, 0.5), 1.0, "no way through");
        assert_eq!(
            nav.value_at(1.5, 2.5),
            1.0,
            "the farthest reachable cell, (1, 2): 1 + sqrt 2"
        );
    }

    #[test]
    fn the_spec_loads_its_map_from_toml() {
        let dir = std::env::temp_dir().join(format!("mppi-navigation-spec-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("m.pgm"), b"P2 3 1 255 255 255 255\n").unwrap();
        let yaml = "image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\n\
                    free_thresh: 0.2\nnegate: 0\n";
        std::fs::write(dir.join("m.yaml"), yaml).unwrap();
        let toml = format!(
            "kind = \"navigation\"\nmap = {:?}\ngoal = [0.5, 0.5]\nclearance = 0.0\nweight = 4.0\n",
            dir.join("m.yaml")
        );
        let spec: Box<dyn CostSpec> = toml::from_str(&toml).unwrap();
        let cost = spec.build().unwrap();
        assert_eq!(
            running_at(cost.as_ref(), 0, &[[0.5, 0.5], [1.5, 0.5], [2.5, 0.5]]),
            [0.0, 2.0, 4.0]
        );
        let off: Box<dyn CostSpec> = toml::from_str(&toml.replace("[0.5, 0.5]", "[5.0, 0.5]")).unwrap();
        assert_eq!(off.build().err().unwrap().field(), Some("navigation.goal"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
