//! The paper's seeded scenario generator, bit-exact with the reference implementation.
//!
//! The reference seeds numpy's legacy global generator with `np.random.seed(seed)` and draws
//! every pedestrian in a fixed order; [`generate`] replays the same MT19937 stream through
//! [`NumpyLegacyRng`], so a seed gives the very scene that produced the paper's Table 1.

use std::f64::consts::TAU;
use std::fmt;
use std::str::FromStr;

use mppi_predictors::MotionModel;
use rand_mt::Mt;
use serde::{Deserialize, Serialize};

/// Scenario difficulty: how many pedestrians of each kind a scene holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Level {
    /// One linear pedestrian.
    Easy,
    /// Three linear pedestrians and one circular one.
    Medium,
    /// Five linear pedestrians and two circular ones.
    Hard,
}

impl Level {
    /// Every level, easiest first.
    pub const ALL: [Level; 3] = [Level::Easy, Level::Medium, Level::Hard];

    /// Number of constant-velocity pedestrians.
    pub fn linear_count(self) -> usize {
        match self {
            Level::Easy => 1,
            Level::Medium => 3,
            Level::Hard => 5,
        }
    }

    /// Number of orbiting pedestrians.
    pub fn circular_count(self) -> usize {
        match self {
            Level::Easy => 0,
            Level::Medium => 1,
            Level::Hard => 2,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Level::Easy => "easy",
            Level::Medium => "medium",
            Level::Hard => "hard",
        }
    }
}

impl fmt::Display for Level {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A level name that is not one of `easy`, `medium`, `hard`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown level {0:?}: expected one of easy, medium, hard")]
pub struct ParseLevelError(pub String);

impl FromStr for Level {
    type Err = ParseLevelError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Level::ALL
            .into_iter()
            .find(|level| level.name() == s)
            .ok_or_else(|| ParseLevelError(s.to_owned()))
    }
}

/// A pedestrian walking at constant velocity from `(x0, y0)` at t = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearPedestrian {
    /// Initial x (m).
    pub x0: f64,
    /// Initial y (m).
    pub y0: f64,
    /// Velocity along x (m/s).
    pub vx: f64,
    /// Velocity along y (m/s).
    pub vy: f64,
}

/// A pedestrian orbiting `(cx, cy)` at constant angular rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CircularPedestrian {
    /// Orbit centre x (m).
    pub cx: f64,
    /// Orbit centre y (m).
    pub cy: f64,
    /// Orbit radius (m).
    pub radius: f64,
    /// Signed angular rate (rad/s); positive is counter-clockwise.
    pub omega: f64,
    /// Angle on the orbit at t = 0 (rad).
    pub theta0: f64,
}

/// How a pedestrian moves, in the reference's parameters (the scene files' form);
/// pedestrians never react to the robot or to each other. [`PedestrianMotion::model`] gives
/// the [`MotionModel`] that evaluates it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum PedestrianMotion {
    /// Constant velocity forever.
    Linear(LinearPedestrian),
    /// Uniform circular motion.
    Circular(CircularPedestrian),
}

impl PedestrianMotion {
    /// The motion as the predictors' [`MotionModel`] (the one whose state the episodes and
    /// the oracle evaluate): the same parameters, exactly.
    pub fn model(&self) -> MotionModel {
        match self {
            PedestrianMotion::Linear(l) => MotionModel::Linear {
                position: [l.x0, l.y0],
                velocity: [l.vx, l.vy],
            },
            PedestrianMotion::Circular(c) => MotionModel::Circular {
                center: [c.cx, c.cy],
                radius: c.radius,
                omega: c.omega,
                theta0: c.theta0,
            },
        }
    }
}

/// One benchmark episode's initial conditions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// Difficulty the scene was drawn for.
    pub level: Level,
    /// Seed passed to the numpy-legacy generator.
    pub seed: u32,
    /// Robot pose `(x, y, heading)` at t = 0.
    pub robot_start: [f64; 3],
    /// Goal position.
    pub goal: [f64; 2],
    /// Reference path polyline.
    pub path: Vec<[f64; 2]>,
    /// All linear pedestrians, then all circular ones, in draw order.
    pub pedestrians: Vec<PedestrianMotion>,
}

/// numpy's legacy `RandomState` draws, reproduced bit for bit.
///
/// `np.random.seed(s)` with an integer `s` runs MT19937's `init_genrand(s)`, which is what
/// [`Mt::new`] does; the draws below consume the 32-bit stream exactly as numpy does.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NumpyLegacyRng(Mt);

impl NumpyLegacyRng {
    /// Equivalent of `np.random.seed(seed)`.
    pub fn new(seed: u32) -> Self {
        Self(Mt::new(seed))
    }

    /// Next raw 32-bit MT19937 output.
    pub fn next_u32(&mut self) -> u32 {
        self.0.next_u32()
    }

    /// `np.random.rand()`: a 53-bit double in [0, 1) from two 32-bit outputs.
    pub fn random(&mut self) -> f64 {
        let a = self.next_u32() >> 5;
        let b = self.next_u32() >> 6;
        (f64::from(a) * 67_108_864.0 + f64::from(b)) / 9_007_199_254_740_992.0
    }

    /// `np.random.uniform(low, high)`: `low + (high - low) * rand()`.
    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * self.random()
    }

    /// Index drawn by `np.random.choice` on a two-element array: numpy's legacy bounded
    /// integer draw masks one 32-bit output to one bit, and with range 1 never rejects.
    pub fn choice_index2(&mut self) -> usize {
        (self.next_u32() & 1) as usize
    }
}

/// Robot pose at t = 0: origin, heading along +x.
pub const ROBOT_START: [f64; 3] = [0.0, 0.0, 0.0];
/// Goal position.
pub const GOAL: [f64; 2] = [14.0, 0.0];
/// Reference path: the x axis from 0 to 15 m.
pub const PATH: [[f64; 2]; 2] = [[0.0, 0.0], [15.0, 0.0]];

/// Draws the scene for `level` and `seed` in the reference implementation's exact order.
pub fn generate(level: Level, seed: u32) -> Scene {
    let mut rng = NumpyLegacyRng::new(seed);
    let mut pedestrians = Vec::with_capacity(level.linear_count() + level.circular_count());
    for _ in 0..level.linear_count() {
        let x0 = rng.uniform(1.0, 12.0);
        let (y0, vy) = if rng.random() > 0.5 {
            (rng.uniform(2.5, 4.0), rng.uniform(-1.2, -0.5))
        } else {
            (rng.uniform(-4.0, -2.5), rng.uniform(0.5, 1.2))
        };
        let vx = rng.uniform(-0.1, 0.1);
        pedestrians.push(PedestrianMotion::Linear(LinearPedestrian { x0, y0, vx, vy }));
    }
    for _ in 0..level.circular_count() {
        let cx = rng.uniform(4.0, 10.0);
        let cy = rng.uniform(-1.0, 1.0);
        let radius = rng.uniform(1.2, 2.0);
        let magnitude = rng.uniform(0.4, 0.8);
        let sign = [-1.0, 1.0][rng.choice_index2()];
        let theta0 = rng.uniform(0.0, TAU);
        pedestrians.push(PedestrianMotion::Circular(CircularPedestrian {
            cx,
            cy,
            radius,
            omega: sign * magnitude,
            theta0,
        }));
    }
    Scene::on_course(level, seed, pedestrians)
}

impl Scene {
    /// A scene of `level` and `seed` on the paper's course ([`ROBOT_START`], [`GOAL`],
    /// [`PATH`]) with `pedestrians`.
    pub fn on_course(level: Level, seed: u32, pedestrians: Vec<PedestrianMotion>) -> Self {
        Self {
            level,
            seed,
            robot_start: ROBOT_START,
            goal: GOAL,
            path: PATH.to_vec(),
            pedestrians,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lin(x0: f64, y0: f64, vx: f64, vy: f64) -> PedestrianMotion {
        PedestrianMotion::Linear(LinearPedestrian { x0, y0, vx, vy })
    }

    fn circ(cx: f64, cy: f64, radius: f64, omega: f64, theta0: f64) -> PedestrianMotion {
        PedestrianMotion::Circular(CircularPedestrian {
            cx,
            cy,
            radius,
            omega,
            theta0,
        })
    }

    #[test]
    fn reference_md_fixture() {
        let scene = generate(Level::Easy, 0);
        assert_eq!(
            scene.pedestrians,
            [lin(
                7.036948543200572,
                3.4041450641074658,
                -0.015269040132219053,
                -0.8185817719021722
            )]
        );
        assert_eq!(scene.robot_start, [0.0, 0.0, 0.0]);
        assert_eq!(scene.goal, [14.0, 0.0]);
        assert_eq!(scene.path, [[0.0, 0.0], [15.0, 0.0]]);
    }

    // The raw-stream values below come from numpy 2.4.6's legacy RandomState:
    // `RandomState(s).randint(0, 2**32, dtype=np.uint32)` returns raw MT19937 outputs.
    #[test]
    fn raw_stream_matches_numpy() {
        let mut rng = NumpyLegacyRng::new(0);
        let raw: Vec<u32> = (0..3).map(|_| rng.next_u32()).collect();
        assert_eq!(raw, [2357136044, 2546248239, 3071714933]);
        assert_eq!(NumpyLegacyRng::new(5489).next_u32(), 3499211612);

        // `[RandomState(0).choice([-1, 1]) for _ in range(8)]`
        let mut rng = NumpyLegacyRng::new(0);
        let signs: Vec<i32> = (0..8).map(|_| [-1, 1][rng.choice_index2()]).collect();
        assert_eq!(signs, [-1, 1, 1, -1, 1, 1, 1, 1]);

        // `r = RandomState(123); r.rand(), r.uniform(-4, -2.5)`
        let mut rng = NumpyLegacyRng::new(123);
        assert_eq!(rng.random(), 0.6964691855978616);
        assert_eq!(rng.uniform(-4.0, -2.5), -3.5707909975744307);
    }

    // Fixtures produced by running the reference draw order (np.random.seed, uniform, rand,
    // choice([-1, 1])) with numpy 2.4.6's legacy RandomState and printing repr() of each value.
    #[test]
    fn numpy_fixtures() {
        let cases = [
            (
                Level::Easy,
                7,
                vec![lin(
                    1.8393911831135288,
                    3.15761384716134,
                    0.09559790239932053,
                    -0.6935743755183411,
                )],
            ),
            (
                Level::Medium,
                3,
                vec![
                    lin(
                        7.058776928320331,
                        2.9363571083694167,
                        0.07858939086953096,
                        -0.8424206763616359,
                    ),
                    lin(
                        10.859223978267819,
                        -3.68913568279272,
                        -0.011838031269872706,
                        0.536027042310581,
                    ),
                    lin(
                        1.3286383196642366,
                        -3.026283928577859,
                        0.035250980396026255,
                        0.6949410978535827,
                    ),
                    circ(
                        7.5451769044981045,
                        -0.9520362352456693,
                        1.6470832703927056,
                        -0.5037009787629863,
                        3.473168596913818,
                    ),
                ],
            ),
            (
                Level::Hard,
                42,
                vec![
                    lin(
                        5.119941307320987,
                        3.5979909127171075,
                        -0.0687962719115127,
                        -0.7809390610620743,
                    ),
                    lin(
                        2.715939723698229,
                        -2.700735781337597,
                        0.041614515559209087,
                        0.9207805082202462,
                    ),
                    lin(
                        1.226429437253827,
                        3.7486639612006325,
                        -0.06363500655857987,
                        -1.0513626225252066,
                    ),
                    lin(
                        3.017449608387772,
                        -3.2128653525516433,
                        -0.04175417196039162,
                        0.802361513049481,
                    ),
                    lin(
                        7.7303818419461745,
                        -3.5617830271971727,
                        -0.008786003156592809,
                        0.7564532903055842,
                    ),
                    circ(
                        8.711055768358081,
                        -0.6006524356832805,
                        1.6113875507308892,
                        -0.636965827544817,
                        5.403164928655687,
                    ),
                    circ(
                        8.081845231526678,
                        -0.09900149606091402,
                        1.2106119689278931,
                        0.7768807022739411,
                        5.0793103400482895,
                    ),
                ],
            ),
            (
                Level::Hard,
                99,
                vec![
                    lin(
                        8.39506414493871,
                        -2.7617572389461555,
                        0.061609992672969544,
                        0.5220124713384087,
                    ),
                    lin(
                        7.221791615715836,
                        -3.92995641923957,
                        -0.09863485339126897,
                        1.1934391796295571,
                    ),
                    lin(
                        9.467723310089337,
                        3.0661584045024477,
                        0.08578967841911586,
                        -0.8540967834313169,
                    ),
                    lin(
                        5.3499944878040235,
                        3.28662207306286,
                        0.06266168255642579,
                        -1.134470834691573,
                    ),
                    lin(
                        3.3285546414829983,
                        2.9384036739387422,
                        0.06560851324136227,
                        -0.6287003480089682,
                    ),
                    circ(
                        5.329464230377466,
                        0.28966940320662316,
                        1.2761452975468244,
                        -0.5646652955371754,
                        1.8145939955220258,
                    ),
                    circ(
                        4.482399502941795,
                        0.08228751237178078,
                        1.2706260864592422,
                        0.7239268965573424,
                        0.0411737301641987,
                    ),
                ],
            ),
        ];
        for (level, seed, expected) in cases {
            assert_eq!(generate(level, seed).pedestrians, expected, "{level} seed {seed}");
        }
    }

    // Same numpy script: a sequential Python float sum, seeds 0..99, of every field in
    // declaration order (x0, y0, vx, vy; cx, cy, radius, omega, theta0).
    #[test]
    fn numpy_checksums_over_all_seeds() {
        let expected = [653.6632164942781, 3147.831234204851, 5514.291707764411];
        for (level, want) in Level::ALL.into_iter().zip(expected) {
            let mut sum = 0.0;
            for seed in 0..100 {
                for p in generate(level, seed).pedestrians {
                    let fields = match p {
                        PedestrianMotion::Linear(l) => vec![l.x0, l.y0, l.vx, l.vy],
                        PedestrianMotion::Circular(c) => {
                            vec![c.cx, c.cy, c.radius, c.omega, c.theta0]
                        }
                    };
                    for v in fields {
                        sum += v;
                    }
                }
            }
            assert_eq!(sum, want, "{level}");
        }
    }

    #[test]
    fn bounds_over_seeds() {
        for level in Level::ALL {
            for seed in 0..100 {
                let scene = generate(level, seed);
                let n = level.linear_count();
                assert_eq!(scene.pedestrians.len(), n + level.circular_count());
                let is_linear = |p: &PedestrianMotion| matches!(p, PedestrianMotion::Linear(_));
                assert!(scene.pedestrians[..n].iter().all(is_linear));
                assert!(!scene.pedestrians[n..].iter().any(is_linear));
                for p in &scene.pedestrians {
                    match p {
                        PedestrianMotion::Linear(l) => {
                            assert!((1.0..12.0).contains(&l.x0));
                            if l.y0 > 0.0 {
                                assert!((2.5..4.0).contains(&l.y0));
                                assert!((-1.2..-0.5).contains(&l.vy));
                            } else {
                                assert!((-4.0..-2.5).contains(&l.y0));
                                assert!((0.5..1.2).contains(&l.vy));
                            }
                            assert!(l.vx.abs() <= 0.1);
                        }
                        PedestrianMotion::Circular(c) => {
                            assert!((4.0..10.0).contains(&c.cx));
                            assert!((-1.0..1.0).contains(&c.cy));
                            assert!((1.2..2.0).contains(&c.radius));
                            assert!((0.4..0.8).contains(&c.omega.abs()));
                            assert!((0.0..TAU).contains(&c.theta0));
                            // Every orbit crosses the robot's path.
                            assert!(c.cy.abs() < c.radius);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn models_keep_the_parameters() {
        let p = lin(1.0, 3.0, 0.1, -0.8);
        let (q, v) = p.model().state_at(2.5);
        assert!((q[0] - 1.25).abs() < 1e-12 && (q[1] - 1.0).abs() < 1e-12);
        assert_eq!(v, [0.1, -0.8]);

        // A quarter turn: theta goes from 0 to pi/2 at omega = pi/4 over 2 s.
        let c = circ(5.0, -0.5, 2.0, std::f64::consts::FRAC_PI_4, 0.0);
        let (q, v) = c.model().state_at(2.0);
        let want = [5.0, 1.5, -2.0 * std::f64::consts::FRAC_PI_4, 0.0];
        for (got, want) in [q[0], q[1], v[0], v[1]].into_iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        assert_eq!(c.model().state_at(0.0).0, [7.0, -0.5]);
    }

    #[test]
    fn level_parse_and_display() {
        for level in Level::ALL {
            assert_eq!(level.to_string().parse::<Level>(), Ok(level));
        }
        let err = "extreme".parse::<Level>().unwrap_err().to_string();
        assert!(err.contains("extreme") && err.contains("easy, medium, hard"), "{err}");
        assert_eq!(serde_json::to_string(&Level::Medium).unwrap(), "\"medium\"");
    }

    #[test]
    fn scene_json_round_trip() {
        let scene = generate(Level::Medium, 3);
        let json = serde_json::to_string(&scene).unwrap();
        assert!(json.contains(r#""kind":"linear""#), "{json}");
        assert!(json.contains(r#""kind":"circular""#), "{json}");
        assert!(json.contains(r#""level":"medium""#), "{json}");
        let back: Scene = serde_json::from_str(&json).unwrap();
        assert_eq!(back, scene);
    }
}
