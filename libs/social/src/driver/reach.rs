//! The passive-safety stage's geometry ([`super::passive`]): where a pedestrian can be over
//! one robot step, and whether the robot's swept disc can meet it.
//!
//! Over a step of length `T`, a pedestrian's reachable set is a [`GrowingDisc`]: a centre
//! moving at a constant velocity and a radius growing linearly with the time `tau` since the
//! step's start. The robot is a point moving at a constant velocity from its start (the
//! unicycle's step is a straight move), and it meets the set when its centre comes closer
//! than the collision distance to the set at some `tau` in `[0, T]`: the square of the
//! centre distance less the square of the grown radius is a quadratic in `tau`
//! ([`meets`]), so the check is closed form.
//!
//! The two reach models ([`speed_reach`], [`acceleration_reach`]) grow from the observation's
//! time, `age` before the step's start. The acceleration-bounded radius grows quadratically;
//! its chord over the step (exact at both ends, above the parabola in between, which is
//! convex) makes it a growing disc that contains the exact set.

/// A disc over one step: at `tau` seconds after the step's start, centre `centre + velocity *
/// tau` and radius `radius + growth * tau`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrowingDisc {
    /// Centre at the step's start (m).
    pub centre: [f64; 2],
    /// The centre's velocity (m/s).
    pub velocity: [f64; 2],
    /// Radius at the step's start (m, at least 0).
    pub radius: f64,
    /// The radius's growth rate (m/s, at least 0).
    pub growth: f64,
}

impl GrowingDisc {
    /// Whether `point` lies in the disc at `tau` (boundary included).
    pub fn contains(&self, tau: f64, point: [f64; 2]) -> bool {
        let dx = point[0] - (self.centre[0] + self.velocity[0] * tau);
        let dy = point[1] - (self.centre[1] + self.velocity[1] * tau);
        dx.hypot(dy) <= self.radius + self.growth * tau
    }
}

/// The speed-bounded set of a pedestrian last observed at `position`, `age` seconds before
/// the step's start: every point within `max_speed * (age + tau)` of it, grown by `margin`.
pub fn speed_reach(position: [f64; 2], age: f64, max_speed: f64, margin: f64) -> GrowingDisc {
    GrowingDisc {
        centre: position,
        velocity: [0.0; 2],
        radius: margin + max_speed * age,
        growth: max_speed,
    }
}

/// The acceleration-bounded set of a pedestrian observed at `position` with the estimated
/// `velocity`, `age` seconds before the step's start, over a step of `duration`: its
/// constant-velocity extrapolation, grown at elapsed time `s = age + tau` by `margin +
/// velocity_error * s + max_acceleration * s^2 / 2`, the radius taken on its chord over the
/// step (see the module).
pub fn acceleration_reach(
    position: [f64; 2],
    velocity: [f64; 2],
    age: f64,
    duration: f64,
    bounds: AccelerationBounds,
) -> GrowingDisc {
    let radius = |s: f64| margin_grown(bounds, s);
    let start = radius(age);
    let growth = if duration > 0.0 {
        (radius(age + duration) - start) / duration
    } else {
        0.0
    };
    GrowingDisc {
        centre: [position[0] + velocity[0] * age, position[1] + velocity[1] * age],
        velocity,
        radius: start,
        growth,
    }
}

/// The bounds of [`acceleration_reach`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelerationBounds {
    /// Largest acceleration (m/s^2).
    pub max_acceleration: f64,
    /// Largest error of the velocity estimate (m/s).
    pub velocity_error: f64,
    /// The position's margin (m).
    pub margin: f64,
}

/// `margin + velocity_error * s + max_acceleration * s^2 / 2`.
fn margin_grown(b: AccelerationBounds, s: f64) -> f64 {
    b.margin + b.velocity_error * s + 0.5 * b.max_acceleration * s * s
}

/// Whether a point starting at `start` and moving at `velocity` for `duration` comes closer
/// than `distance` to `disc` at some time in `[0, duration]` (touching is not meeting).
pub fn meets(start: [f64; 2], velocity: [f64; 2], duration: f64, disc: &GrowingDisc, distance: f64) -> bool {
    // d(tau) = d0 + s tau, R(tau) = a + b tau: g = |d|^2 - R^2 = A tau^2 + B tau + C.
    let d0 = [start[0] - disc.centre[0], start[1] - disc.centre[1]];
    let s = [velocity[0] - disc.velocity[0], velocity[1] - disc.velocity[1]];
    let (a, b) = (disc.radius + distance, disc.growth);
    let qa = s[0] * s[0] + s[1] * s[1] - b * b;
    let qb = 2.0 * (d0[0] * s[0] + d0[1] * s[1] - a * b);
    let qc = d0[0] * d0[0] + d0[1] * d0[1] - a * a;
    let g = |tau: f64| (qa * tau + qb) * tau + qc;
    let mut least = g(0.0).min(g(duration));
    if qa > 0.0 {
        let vertex = -qb / (2.0 * qa);
        if vertex > 0.0 && vertex < duration {
            least = least.min(g(vertex));
        }
    }
    least < 0.0
}

/// Bisection steps of [`fastest_safe_speed`]: the speed is found to `2^-48` of the command's.
const BISECTIONS: usize = 48;

/// The fastest speed of the same sign as `speed` and at most its size with which a point
/// starting at `start` and moving along the unit `direction` for `duration` meets none of
/// `discs` (closer than `distance`); 0 (a stop) where even the slowest positive speed meets
/// one. Each disc is met on an interval of speeds (the robot's positions over the speeds form
/// a line at every `tau`), so the speed only goes down past one interval at a time, found by
/// bisection; the returned speed is checked against every disc (a stop is not).
pub fn fastest_safe_speed(
    start: [f64; 2],
    direction: [f64; 2],
    speed: f64,
    duration: f64,
    discs: &[GrowingDisc],
    distance: f64,
) -> f64 {
    let hits =
        |v: f64, disc: &GrowingDisc| meets(start, [v * direction[0], v * direction[1]], duration, disc, distance);
    let mut v = speed;
    for _ in 0..=discs.len() {
        let Some(disc) = discs.iter().find(|d| hits(v, d)) else {
            return v;
        };
        if hits(0.0, disc) {
            return 0.0;
        }
        let (mut safe, mut unsafe_) = (0.0, v);
        for _ in 0..BISECTIONS {
            let mid = 0.5 * (safe + unsafe_);
            if hits(mid, disc) {
                unsafe_ = mid;
            } else {
                safe = mid;
            }
        }
        v = safe;
    }
    0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    const STILL: [f64; 2] = [0.0, 0.0];

    fn disc(centre: [f64; 2], radius: f64, growth: f64) -> GrowingDisc {
        GrowingDisc {
            centre,
            velocity: STILL,
            radius,
            growth,
        }
    }

    #[test]
    fn a_robot_driving_at_a_fixed_disc_meets_it_exactly_when_it_gets_within_reach() {
        // Disc of radius 0.5 at x = 3; collision distance 0.5: contact closer than 1 m, i.e.
        // past x = 2. At 1 m/s for 1 s the robot reaches x = 1; for 2.5 s, x = 2.5.
        let d = disc([3.0, 0.0], 0.5, 0.0);
        assert!(!meets(STILL, [1.0, 0.0], 1.0, &d, 0.5));
        assert!(meets(STILL, [1.0, 0.0], 2.5, &d, 0.5));
        // Exactly reaching x = 2 touches: not a contact.
        assert!(!meets(STILL, [1.0, 0.0], 2.0, &d, 0.5));
        // Driving away, or passing 1.2 m to the side, never meets it.
        assert!(!meets(STILL, [-1.0, 0.0], 10.0, &d, 0.5));
        assert!(!meets([0.0, 1.2], [1.0, 0.0], 10.0, &d, 0.5));
        // Passing 0.9 m to the side meets it at the closest approach (x = 3, mid-move).
        assert!(meets([0.0, 0.9], [1.0, 0.0], 6.0, &d, 0.5));
    }

    #[test]
    fn a_growing_disc_catches_a_standing_robot_when_its_radius_passes_the_gap() {
        // Centre 2 m away, radius 0.2 growing at 1.5 m/s, collision distance 0.55: the gap
        // 2 - 0.75 = 1.25 m closes after 1.25 / 1.5 = 0.8333 s.
        let d = disc([2.0, 0.0], 0.2, 1.5);
        assert!(!meets(STILL, STILL, 0.83, &d, 0.55));
        assert!(meets(STILL, STILL, 0.84, &d, 0.55));
        assert!(d.contains(0.8, [0.65, 0.0]) && !d.contains(0.8, [0.55, 0.0]));
    }

    #[test]
    fn a_moving_centre_is_met_where_the_relative_motion_closes_the_gap() {
        // Pedestrian walking at -1 m/s towards a robot driving at +1 m/s, 4 m apart, radius
        // 0 and distance 1: they meet when 4 - 2 tau < 1, after 1.5 s.
        let walker = GrowingDisc {
            centre: [4.0, 0.0],
            velocity: [-1.0, 0.0],
            radius: 0.0,
            growth: 0.0,
        };
        assert!(!meets(STILL, [1.0, 0.0], 1.49, &walker, 1.0));
        assert!(meets(STILL, [1.0, 0.0], 1.51, &walker, 1.0));
        // Walking along with the robot keeps the gap.
        let along = GrowingDisc {
            velocity: [1.0, 0.0],
            ..walker
        };
        assert!(!meets(STILL, [1.0, 0.0], 100.0, &along, 1.0));
    }

    #[test]
    fn speed_reach_grows_from_the_observation_time() {
        // Observed 0.3 s ago at (1, 2), 1.5 m/s, margin 0.3: radius 0.75 now, growing 1.5 m/s.
        let d = speed_reach([1.0, 2.0], 0.3, 1.5, 0.3);
        assert_eq!(d, disc([1.0, 2.0], 0.3 + 1.5 * 0.3, 1.5));
    }

    #[test]
    fn acceleration_reach_is_the_chord_of_the_parabola_over_the_step() {
        // Observed 0.2 s ago at the origin walking (1, 0); a_max 2, velocity error 0.5,
        // margin 0.1; step 0.1 s. At s = 0.2: 0.1 + 0.1 + 0.04 = 0.24; at s = 0.3:
        // 0.1 + 0.15 + 0.09 = 0.34, so growth 1.0 m/s; centre (0.2, 0).
        let bounds = AccelerationBounds {
            max_acceleration: 2.0,
            velocity_error: 0.5,
            margin: 0.1,
        };
        let d = acceleration_reach([0.0, 0.0], [1.0, 0.0], 0.2, 0.1, bounds);
        assert!((d.centre[0] - 0.2).abs() < 1e-12 && d.centre[1] == 0.0);
        assert_eq!(d.velocity, [1.0, 0.0]);
        assert!(
            (d.radius - 0.24).abs() < 1e-12 && (d.growth - 1.0).abs() < 1e-12,
            "{d:?}"
        );
        // Mid-step the chord (0.29) lies above the exact radius (0.2875).
        assert!(d.radius + d.growth * 0.05 > margin_grown(bounds, 0.25));
    }

    #[test]
    fn the_fastest_safe_speed_stops_short_of_a_disc_ahead() {
        // Disc radius 0.5 at x = 3, distance 0.5: the robot may reach x = 2 in 1 s, so 2 m/s.
        let d = [disc([3.0, 0.0], 0.5, 0.0)];
        let v = fastest_safe_speed(STILL, [1.0, 0.0], 3.0, 1.0, &d, 0.5);
        assert!(v <= 2.0 && v > 2.0 - 1e-9, "{v}");
        // A slower command stands, and so does one along a free heading.
        assert_eq!(fastest_safe_speed(STILL, [1.0, 0.0], 1.5, 1.0, &d, 0.5), 1.5);
        assert_eq!(fastest_safe_speed(STILL, [0.0, 1.0], 3.0, 1.0, &d, 0.5), 3.0);
        // A disc reaching the robot's start leaves only the stop.
        let on_top = [disc([0.5, 0.0], 0.1, 0.0)];
        assert_eq!(fastest_safe_speed(STILL, [1.0, 0.0], 1.0, 1.0, &on_top, 0.5), 0.0);
    }

    #[test]
    fn the_fastest_safe_speed_passes_every_disc_in_turn() {
        // Discs (radius 0, distance 0.5) at x = 1.6 (allows 1.1 m/s over 1 s) and a nearer one
        // at x = 1.3 (0.8 m/s) and one behind (no limit): the nearer decides.
        let discs = [
            disc([1.6, 0.0], 0.0, 0.0),
            disc([1.3, 0.0], 0.0, 0.0),
            disc([-2.0, 0.0], 0.0, 0.0),
        ];
        let v = fastest_safe_speed(STILL, [1.0, 0.0], 2.0, 1.0, &discs, 0.5);
        assert!(v <= 0.8 && v > 0.8 - 1e-9, "{v}");
        assert!(discs.iter().all(|d| !meets(STILL, [v, 0.0], 1.0, d, 0.5)));
        // Reversing towards the disc behind: down to -1.5 m/s.
        let back = fastest_safe_speed(STILL, [1.0, 0.0], -3.0, 1.0, &discs, 0.5);
        assert!((-1.5..-1.5 + 1e-9).contains(&back), "{back}");
    }
}
