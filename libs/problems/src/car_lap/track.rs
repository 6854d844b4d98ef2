//! The track: a rounded rectangle with a centreline, a half-width and circular obstacles.

use mppi::math;

/// A closed track whose centreline is a rounded rectangle: every point at distance
/// `corner_radius` outside the core box `[-half_x, half_x] x [-half_y, half_y]`. It has four
/// straights and four quarter-circle bends of radius `corner_radius`, and is driven
/// counter-clockwise, starting at the middle of the bottom straight heading +x.
///
/// The geometry is closed form and branch-free, so the costs evaluate it inside
/// vectorised loops.
///
/// ```
/// use mppi_problems::car_lap::track::Track;
/// let track = Track::new(5.0, 2.5, 3.5, 1.0);
/// let [x, y] = track.point_at(0.0, 0.0);
/// assert_eq!([x, y], [0.0, -6.0]);
/// // 40 cm towards the outside of the bottom straight:
/// assert!((track.lateral(0.0, -6.4) - 0.4).abs() < 1e-6);
/// assert!((track.length() - (30.0 + 7.0 * std::f32::consts::PI)).abs() < 1e-4);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    /// Half-length of the core box along x (half the straights' length, m).
    pub half_x: f32,
    /// Half-length of the core box along y (m).
    pub half_y: f32,
    /// Radius of the bends' centreline (m); must exceed `half_width`.
    pub corner_radius: f32,
    /// Distance from the centreline to either edge (m).
    pub half_width: f32,
}

/// A static circular obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    /// Centre (m).
    pub centre: [f32; 2],
    /// Radius (m).
    pub radius: f32,
}

impl Track {
    /// A track with the given core box, bend radius and half-width.
    ///
    /// # Panics
    /// If a dimension is not finite and positive, or `corner_radius <= half_width`.
    pub fn new(half_x: f32, half_y: f32, corner_radius: f32, half_width: f32) -> Self {
        for v in [half_x, half_y, corner_radius, half_width] {
            assert!(v.is_finite() && v > 0.0, "track dimensions must be positive, got {v}");
        }
        assert!(
            corner_radius > half_width,
            "corner_radius {corner_radius} must exceed half_width {half_width}"
        );
        Self {
            half_x,
            half_y,
            corner_radius,
            half_width,
        }
    }

    /// Length of the centreline (m).
    pub fn length(&self) -> f32 {
        4.0 * (self.half_x + self.half_y) + std::f32::consts::TAU * self.corner_radius
    }

    /// Signed distance of `(x, y)` from the centreline, positive towards the outside.
    #[inline(always)]
    pub fn lateral(&self, x: f32, y: f32) -> f32 {
        self.frame(x, y).0
    }

    /// The lateral offset and the unit tangent `(t_x, t_y)` of the counter-clockwise direction
    /// of travel at the centreline point nearest to `(x, y)`.
    #[inline(always)]
    pub fn frame(&self, x: f32, y: f32) -> (f32, f32, f32) {
        let (a, b) = (self.half_x, self.half_y);
        let (dx, dy) = (x - x.clamp(-a, a), y - y.clamp(-b, b));
        let d2 = dx * dx + dy * dy;
        let outside = d2 > 1e-12;
        let d = math::sqrt(d2);
        // Inside the core box (far off the track on the infield side): the nearest side.
        let (gap_x, gap_y) = (a - x.abs(), b - y.abs());
        let side_x = gap_x < gap_y;
        let inside_distance = gap_x.min(gap_y);
        let box_distance = if outside { d } else { -inside_distance };
        let inv = if outside { 1.0 / d } else { 0.0 };
        let (nx, ny) = if outside {
            (dx * inv, dy * inv)
        } else if side_x {
            (x.signum(), 0.0)
        } else {
            (0.0, y.signum())
        };
        (box_distance - self.corner_radius, -ny, nx)
    }

    /// The point at arc length `s` along the centreline (from the start, counter-clockwise,
    /// taken modulo the length) moved `offset` metres towards the outside.
    pub fn point_at(&self, s: f32, offset: f32) -> [f32; 2] {
        let (a, b, r) = (self.half_x, self.half_y, self.corner_radius + offset);
        let quarter = std::f32::consts::FRAC_PI_2 * self.corner_radius;
        let mut s = s.rem_euclid(self.length());
        // Pieces in order: half straight, then (bend, straight) x 4 with the last straight
        // the other half of the bottom one; each bend is centred on a corner of the core box.
        let corners = [[a, -b], [a, b], [-a, b], [-a, -b]];
        let straights = [2.0 * b, 2.0 * a, 2.0 * b, a];
        if s <= a {
            return [s, -b - r];
        }
        s -= a;
        for (i, (c, len)) in corners.iter().zip(straights).enumerate() {
            let start_angle = -std::f32::consts::FRAC_PI_2 + i as f32 * std::f32::consts::FRAC_PI_2;
            if s <= quarter {
                let angle = start_angle + s / self.corner_radius;
                return [c[0] + r * angle.cos(), c[1] + r * angle.sin()];
            }
            s -= quarter;
            let end_angle = start_angle + std::f32::consts::FRAC_PI_2;
            let (ux, uy) = (end_angle.cos(), end_angle.sin());
            // Along the straight, in the direction of travel (the bend's end tangent).
            let (tx, ty) = (-uy, ux);
            if s <= len || i == 3 {
                return [c[0] + r * ux + s * tx, c[1] + r * uy + s * ty];
            }
            s -= len;
        }
        unreachable!("the pieces cover the whole length")
    }

    /// The centreline (or an offset of it) as a closed polyline with about `n` points.
    pub fn polyline(&self, offset: f32, n: usize) -> Vec<[f32; 2]> {
        let n = n.max(8);
        (0..=n)
            .map(|i| self.point_at(self.length() * i as f32 / n as f32, offset))
            .collect()
    }

    /// Whether a disc of `radius` centred at `(x, y)` lies inside the track's edges.
    pub fn contains(&self, x: f32, y: f32, radius: f32) -> bool {
        self.lateral(x, y).abs() + radius <= self.half_width
    }

    /// Polar angle of `(x, y)` about the track's centre; it increases monotonically along the
    /// centreline (the track is convex about its centre), so its unwrapped change counts laps.
    pub fn angle(&self, x: f32, y: f32) -> f64 {
        f64::from(y).atan2(f64::from(x))
    }
}

impl Obstacle {
    /// An obstacle at arc length `s` and lateral `offset` on `track`.
    pub fn on_track(track: &Track, s: f32, offset: f32, radius: f32) -> Self {
        Self {
            centre: track.point_at(s, offset),
            radius,
        }
    }

    /// Distance from `(x, y)` to the obstacle's edge (negative inside).
    pub fn clearance(&self, x: f32, y: f32) -> f32 {
        (x - self.centre[0]).hypot(y - self.centre[1]) - self.radius
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track() -> Track {
        Track::new(5.0, 2.5, 3.5, 1.0)
    }

    #[test]
    fn centreline_points_have_zero_lateral_offset_and_tangents_follow_travel() {
        let t = track();
        let n = 400;
        let pts = t.polyline(0.0, n);
        for w in pts.windows(2) {
            let [x, y] = w[0];
            let (e, tx, ty) = t.frame(x, y);
            assert!(e.abs() < 1e-4, "lateral {e} at {:?}", w[0]);
            let (sx, sy) = (w[1][0] - x, w[1][1] - y);
            let step = sx.hypot(sy);
            assert!((step - t.length() / n as f32).abs() < 1e-3, "uneven step {step}");
            assert!(
                (tx * sx + ty * sy) / step > 0.99,
                "tangent against travel at {:?}",
                w[0]
            );
        }
        assert!((pts[0][0] - pts[n][0]).abs() < 1e-4 && (pts[0][1] - pts[n][1]).abs() < 1e-4);
    }

    #[test]
    fn offsets_are_lateral_distances() {
        let t = track();
        for s in [0.0, 3.0, 7.0, 12.0, 20.0, 33.0, 45.0] {
            for offset in [-0.9, -0.3, 0.5, 0.95] {
                let [x, y] = t.point_at(s, offset);
                assert!((t.lateral(x, y) - offset).abs() < 1e-4, "s {s} offset {offset}");
            }
        }
        // Deep in the infield (inside the core box) the offset is still negative and large.
        assert!(t.lateral(0.0, 0.0) < -5.0);
        assert!(!t.contains(0.0, 0.0, 0.0) && t.contains(0.0, -6.0, 0.25));
    }

    #[test]
    fn angle_increases_along_the_track() {
        let t = track();
        let pts = t.polyline(0.0, 200);
        let mut total = 0.0;
        for w in pts.windows(2) {
            let d = t.angle(w[1][0], w[1][1]) - t.angle(w[0][0], w[0][1]);
            let d = (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
            assert!(d > 0.0);
            total += d;
        }
        assert!((total - std::f64::consts::TAU).abs() < 1e-5);
    }
}
