//! The route to the goal as a grid: the shortest-path distance from every cell to the goal's
//! cell through the cells the robot fits in, a navigation function without local minima for
//! a second [`mppi_costs::Costmap`] to read.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use mppi::ConfigError;
use mppi_costs::OccupancyGrid;
use mppi_costs::map::distance_transform;

/// The cost-to-go grid of `map` towards `goal` (world coordinates): each cell's 8-connected
/// shortest-path length (m) to the goal's cell through cells farther than `clearance` (m)
/// from every occupied cell (value 1), divided by the longest such length; 1 where the goal
/// cannot be reached. Fails if the goal is off the map or too close to an obstacle.
pub fn cost_to_go(map: &OccupancyGrid, goal: [f32; 2], clearance: f32) -> Result<OccupancyGrid, ConfigError> {
    let (w, h, res) = (map.width(), map.height(), f64::from(map.resolution()));
    let cells = map.cells();
    let distance = distance_transform(w, h, |i| cells[i] >= 1.0);
    let open = |i: usize| distance[i] * map.resolution() > clearance;
    let goal_cell = map
        .cell_at(goal[0], goal[1])
        .map(|(c, r)| r * w + c)
        .filter(|&i| open(i));
    let goal_cell =
        goal_cell.ok_or_else(|| ConfigError::invalid("route.goal", goal, "must be on the map, clear of obstacles"))?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_route_goes_around_a_wall() {
        // 5 x 3 cells of 1 m, a wall in column 2 except at the top row.
        let mut cells = vec![0.0; 15];
        cells[2] = 1.0;
        cells[5 + 2] = 1.0;
        let map = OccupancyGrid::new(5, 3, 1.0, [0.0; 3], cells).unwrap();
        let route = cost_to_go(&map, [0.5, 0.5], 0.0).unwrap();
        let s = std::f32::consts::SQRT_2;
        let to = |c: usize, r: usize| route.value(c, r);
        assert_eq!(to(0, 0), 0.0);
        assert_eq!(to(2, 0), 1.0, "the wall is unreachable");
        // The longest route, to (4, 0), runs diagonally over (1, 1), (2, 2) and (3, 1): 4 sqrt 2.
        // (1, 2) is 1 + sqrt 2 away, (3, 2) 2 sqrt 2 + 1.
        let longest = 4.0 * s;
        assert_eq!(to(4, 0), 1.0);
        assert!((to(1, 2) - (1.0 + s) / longest).abs() < 1e-6);
        assert!((to(3, 2) - (2.0 * s + 1.0) / longest).abs() < 1e-6);
        assert!(cost_to_go(&map, [2.5, 0.5], 0.0).is_err(), "a goal in the wall");
    }
}
