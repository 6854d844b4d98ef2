//! Planar distances of a point to the shapes of [`crate::FixedObstacles`]; the WGSL twin is in
//! `fixed_obstacles.wgsl`.

use mppi::math::sqrt;

/// Distance of `p` to the segment from `a` to `b` (a degenerate segment is its point).
///
/// ```
/// use mppi_costs::terms::segment_distance;
/// assert_eq!(segment_distance([1.0, 2.0], [0.0, 0.0], [2.0, 0.0]), 2.0);
/// assert_eq!(segment_distance([5.0, 4.0], [0.0, 0.0], [2.0, 0.0]), 5.0);
/// ```
#[inline(always)]
pub fn segment_distance(p: [f32; 2], a: [f32; 2], b: [f32; 2]) -> f32 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let (px, py) = (p[0] - a[0], p[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let s = if len2 > 0.0 {
        ((px * dx + py * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (ex, ey) = (px - s * dx, py - s * dy);
    sqrt(ex * ex + ey * ey)
}

/// Signed distance of `p` to a convex polygon (vertices in either orientation): the distance
/// to its boundary, negative inside.
///
/// ```
/// use mppi_costs::terms::polygon_distance;
/// let square = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
/// assert_eq!(polygon_distance([1.0, 0.5], &square), -0.5);
/// assert_eq!(polygon_distance([5.0, 6.0], &square), 5.0);
/// ```
pub fn polygon_distance(p: [f32; 2], vertices: &[[f32; 2]]) -> f32 {
    let mut distance = [0.0];
    polygon_distances(&[p[0]], &[p[1]], vertices, &mut distance);
    distance[0]
}

/// Most points [`polygon_distances`] takes at once.
pub const POLYGON_BLOCK: usize = 64;

/// [`polygon_distance`] of each point `(x[k], y[k])` into `out[k]`, edges outside and points
/// inside (a loop the compiler vectorises), the same bits as one point at a time.
///
/// # Panics
/// If the slices differ in length or hold more than [`POLYGON_BLOCK`] points.
#[inline(always)]
pub fn polygon_distances(x: &[f32], y: &[f32], vertices: &[[f32; 2]], out: &mut [f32]) {
    let n = out.len();
    assert!(
        x.len() == n && y.len() == n && n <= POLYGON_BLOCK,
        "a block of up to {POLYGON_BLOCK} points"
    );
    let (mut low, mut high) = ([f32::INFINITY; POLYGON_BLOCK], [f32::NEG_INFINITY; POLYGON_BLOCK]);
    out.fill(f32::INFINITY);
    for (i, &a) in vertices.iter().enumerate() {
        let b = vertices[(i + 1) % vertices.len()];
        for k in 0..n {
            let p = [x[k], y[k]];
            out[k] = out[k].min(segment_distance(p, a, b));
            let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
            low[k] = low[k].min(cross);
            high[k] = high[k].max(cross);
        }
    }
    // Inside a convex polygon the point is on the same side of every edge.
    for k in 0..n {
        if low[k] >= 0.0 || high[k] <= 0.0 {
            out[k] = -out[k];
        }
    }
}

/// Twice the signed area of a polygon (positive counter-clockwise).
pub fn doubled_area(vertices: &[[f32; 2]]) -> f32 {
    (0..vertices.len())
        .map(|i| {
            let (a, b) = (vertices[i], vertices[(i + 1) % vertices.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum()
}

/// True when the polygon has at least three vertices, non-zero area and turns one way only.
pub fn is_convex(vertices: &[[f32; 2]]) -> bool {
    let n = vertices.len();
    let area = doubled_area(vertices);
    n >= 3
        && area != 0.0
        && (0..n).all(|i| {
            let (a, b, c) = (vertices[i], vertices[(i + 1) % n], vertices[(i + 2) % n]);
            let turn = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
            turn * area >= 0.0
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRIANGLE: [[f32; 2]; 3] = [[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]];

    #[test]
    fn polygon_distance_by_hand() {
        // Outside, nearest a vertex: (5, -1) to (4, 0) is sqrt 2.
        assert!((polygon_distance([5.0, -1.0], &TRIANGLE) - 2f32.sqrt()).abs() < 1e-6);
        // Outside, nearest the hypotenuse 3x + 4y = 12: (4, 3) is (12 + 12 - 12) / 5 = 2.4 away.
        assert!((polygon_distance([4.0, 3.0], &TRIANGLE) - 2.4).abs() < 1e-6);
        // Inside, nearest the lower edge: (1, 0.5) is 0.5 deep.
        assert!((polygon_distance([1.0, 0.5], &TRIANGLE) + 0.5).abs() < 1e-6);
        // On an edge: 0.
        assert_eq!(polygon_distance([2.0, 0.0], &TRIANGLE), 0.0);
        // Clockwise vertices give the same distances.
        let clockwise = [TRIANGLE[2], TRIANGLE[1], TRIANGLE[0]];
        assert!((polygon_distance([1.0, 0.5], &clockwise) + 0.5).abs() < 1e-6);
        assert!((polygon_distance([4.0, 3.0], &clockwise) - 2.4).abs() < 1e-6);
    }

    #[test]
    fn convexity() {
        assert!(is_convex(&TRIANGLE));
        assert!(is_convex(&[[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]]));
        // An arrow head (reflex vertex at (1, 1)), a line, two points.
        assert!(!is_convex(&[
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 1.0],
            [2.0, 2.0],
            [0.0, 2.0]
        ]));
        assert!(!is_convex(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]));
        assert!(!is_convex(&[[0.0, 0.0], [1.0, 1.0]]));
        assert_eq!(doubled_area(&TRIANGLE), 12.0);
    }

    #[test]
    fn degenerate_segment_is_a_point() {
        assert_eq!(segment_distance([3.0, 4.0], [0.0, 0.0], [0.0, 0.0]), 5.0);
    }
}
