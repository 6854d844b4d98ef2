//! The CBF-QP safety filter for a unicycle among moving discs, solved with clarabel.
//!
//! # The problem solved at every step
//!
//! Robot pose `(x, y, psi)`, heading `e = (cos psi, sin psi)` and its normal
//! `e_perp = (-sin psi, cos psi)`; reference command `u_ref = (v_ref, omega_ref)` (the MPPI
//! command); pedestrians `i` at `q_i` with predicted velocity `w_i` over the next step.
//!
//! - **Look-ahead point.** A distance barrier on the axle point `p` has relative degree two in
//!   the yaw rate, so the barrier is put on `p_l = p + l e`, whose velocity
//!   `d/dt p_l = v e + l omega e_perp` is linear in `(v, omega)`.
//! - **Barrier.** `h_i = |p_l - q_i|^2 - r_s^2`, with `d_i = p_l - q_i` and `n_i = d_i / |d_i|`.
//!   Its derivative is `dh_i/dt = 2 d_i . (v e + l omega e_perp - w_i)`.
//! - **Constraint.** `dh_i/dt + alpha h_i >= 2 |d_i| delta / dt`, divided by `2 |d_i|` so
//!   that every row reads in m/s (an approach speed) and has unit-scale coefficients (by
//!   `2 max(|d_i|, r_s / 4)` in fact: deep inside the radius the gradient vanishes and the
//!   row keeps its unnormalised shape):
//!
//!   `(n_i . e) v + l (n_i . e_perp) omega + s_i >= n_i . w_i - alpha h_i / (2 |d_i|) + delta / dt`
//!
//!   with a slack `s_i >= 0` per pedestrian.
//! - **Objective.** `1/2 w_v (v - v_ref)^2 + 1/2 w_omega (omega - omega_ref)^2 +
//!   sum_i (rho s_i + 1/2 mu s_i^2)`. The linear penalty `rho` is exact: when the hard
//!   constraints can be met (and `rho` exceeds their multipliers), every slack is zero, so an
//!   active slack means the step was infeasible, and its value is the shortfall in m/s.
//! - **Bounds.** `v in speed_bounds` (no reverse: `[1e-6, 2]`), `omega in yaw_rate_bounds`
//!   (`[-1.5, 1.5]`).
//!
//! # Why the discrete step does not leak
//!
//! The robot executes the command for one step of `dt` (semi-implicit Euler:
//! `psi' = psi + omega dt`, then `p' = p + v dt e(psi')`). The look-ahead point then moves by
//! `Delta = v dt e(psi') + l (e(psi') - e(psi))`, and the linear model above predicts
//! `Delta_lin = dt (v e + l omega e_perp)`. With `theta = omega dt`,
//! `|e(psi') - e(psi)| <= |theta|` and `|e(psi') - e(psi) - theta e_perp| <= theta^2 / 2`, so
//!
//! `|Delta - Delta_lin| <= delta = v_max dt theta_max + l theta_max^2 / 2`,
//! `theta_max = max |omega| dt` ([`SafetyFilterConfig::step_error_bound`]).
//!
//! `h` is convex in the relative position, so with the pedestrian moving by `w_i dt` (exact
//! when `w_i` is the chord velocity of the step) `h(k+1) >= h(k) + 2 d_i . (Delta - w_i dt)
//! >= h(k) + 2 dt d_i . (v e + l omega e_perp - w_i) - 2 |d_i| delta`. The constraint makes the
//! right-hand side at least `(1 - alpha dt) h(k)`: the exact discrete-time CBF condition
//! `h(k+1) >= (1 - alpha dt) h(k)` holds for the executed step, so with zero slack `h >= 0` at
//! one step implies `h >= 0` at the next (`alpha dt <= 1` is required).
//!
//! # The safety radius
//!
//! `r_s = keep_out + l + sag + margin` ([`SafetyFilterConfig::safety_radius`]):
//!
//! - `+ l`: the robot centre is within `l` of `p_l`, so `|p_l - q| >= r_s` gives
//!   `|p - q| >= r_s - l` at every step.
//! - `+ sag`: between two steps the relative position moves by at most
//!   `L = (v_max + max_pedestrian_speed) dt`; on a straight chord of length `L` whose ends
//!   are at least `keep_out + sag` from the pedestrian, the closest approach is at least
//!   `keep_out` when `sag = L^2 / (8 keep_out)`. This keeps the continuous-time motion, not
//!   only the sampled states, outside `keep_out`.
//! - `+ margin`: a user margin.
//!
//! # Anticipation rows
//!
//! The rows above are myopic: a robot that slowed down for the pedestrians ahead may stop on
//! the path of another one, and without reverse the step becomes infeasible (the slack takes
//! it) once that pedestrian is close. With `anticipation_time = T > 0` each pedestrian gets a
//! second row of the same form for the closest point of its straight predicted path within
//! `T`: `q_i + tau* w_i`, `tau* = clamp((p_l - q_i) . w_i / |w_i|^2, 0, T)`, same velocity
//! `w_i` (for an interior `tau*` the envelope theorem makes this the derivative of
//! `min_tau |p_l - q_i - tau w_i|^2 - r_s^2`). It keeps the look-ahead point off where the
//! pedestrian is about to walk, so the robot yields before it is trapped. Its slack has the
//! lower penalty `anticipation_penalty`, so when both cannot be met the current-position row
//! (the one with the guarantee) wins. `h_i` at `tau = 0` is one of the minimised terms, so the
//! anticipation set lies inside the current one.
//!
//! # Solver
//!
//! One clarabel solver is built with the filter, for `R = max_pedestrians` rows (`2
//! max_pedestrians` with anticipation): variables `(v, omega, s_1 .. s_R)`, one nonnegative
//! cone holding the R barrier rows, the R slack signs and the four bounds. Every step rewrites `q`, the values of `A` and `b` in place
//! (fixed sparsity pattern; presolve and equilibration off, so updates are allowed and the
//! rows keep the scale written here); unused rows get zero coefficients and right-hand side
//! `-1` (always satisfied, slack 0). With more pedestrians than rows, those with the smallest
//! clearance `|d_i| - r_s` are kept and the rest counted in [`FilterOutput::dropped`].
//!
//! If the solve fails (any status but `Solved` / `AlmostSolved`, or a non-finite solution)
//! while the reference is unsafe, a second solver of the same problem, built alongside with a
//! shorter interior-point step (`max_step_fraction` 0.9 instead of 0.99), retries once; if
//! that fails too, the fallback is the slowest command: minimum speed, the reference yaw rate
//! ([`Fallback::SolverFailed`]).

use std::time::{Duration, Instant};

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};
use mppi::ConfigError;
use mppi::error::ensure;
use mppi_social::driver::EpisodeError;
use serde::{Deserialize, Serialize};

/// A pedestrian (or any disc-shaped moving obstacle) as the filter sees it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pedestrian {
    /// Current centre (m).
    pub position: [f64; 2],
    /// Predicted velocity over the next step (m/s); the chord velocity
    /// `(q(t + dt) - q(t)) / dt` makes the discrete-step guarantee exact.
    pub velocity: [f64; 2],
}

/// Settings of a [`SafetyFilter`]; [`SafetyFilterConfig::validate`] names any bad field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SafetyFilterConfig {
    /// Control period: each command is held this long (s).
    pub dt: f64,
    /// Look-ahead distance `l` of the barrier point ahead of the axle (m, > 0).
    pub look_ahead: f64,
    /// Centre-to-centre distance the robot must keep from every pedestrian (m); the paper's
    /// collision distance is 0.55 (robot 0.25 + pedestrian 0.30).
    pub keep_out: f64,
    /// Extra radius on top of the derived safety radius (m, >= 0).
    pub margin: f64,
    /// Largest pedestrian speed, for the between-steps inflation (m/s, >= 0).
    pub max_pedestrian_speed: f64,
    /// Class-K rate `alpha` of `dh/dt + alpha h >= 0` (1/s); `alpha dt` must lie in (0, 1].
    pub alpha: f64,
    /// Weight `w_v` of `(v - v_ref)^2`.
    pub speed_weight: f64,
    /// Weight `w_omega` of `(omega - omega_ref)^2`.
    pub yaw_rate_weight: f64,
    /// Linear (exact) penalty `rho` per unit slack (slack in m/s).
    pub slack_penalty: f64,
    /// Quadratic penalty `mu` per slack (> 0 keeps the QP strictly convex).
    pub slack_quadratic: f64,
    /// Speed bounds `[min, max]` (m/s); `min >= 0` means no reverse.
    pub speed_bounds: [f64; 2],
    /// Yaw-rate bounds `[min, max]` (rad/s).
    pub yaw_rate_bounds: [f64; 2],
    /// Pedestrians the QP has rows for, fixed when the solver is built.
    pub max_pedestrians: usize,
    /// Horizon `T` of the anticipation rows (s); 0 leaves them out. Each pedestrian then gets
    /// a second barrier row on the closest point of its straight predicted path within `T`.
    #[serde(default)]
    pub anticipation_time: f64,
    /// Linear slack penalty of the anticipation rows (below `slack_penalty`, so the
    /// current-position rows win when both cannot be met).
    #[serde(default = "default_anticipation_penalty")]
    pub anticipation_penalty: f64,
}

fn default_anticipation_penalty() -> f64 {
    100.0
}

/// Slack values above this (m/s) count as active.
pub const SLACK_TOLERANCE: f64 = 1e-6;

/// Rows are normalised by `2 max(|d|, MIN_NORMALISER r_s)`.
const MIN_NORMALISER: f64 = 0.25;

/// clarabel's default fraction of the step to the cone boundary.
const PRIMARY_STEP_FRACTION: f64 = 0.99;
/// The retry solver's step fraction: rare stalls at the default (seen once in about 60 000
/// benchmark steps: a feasible, well-scaled QP hitting the iteration limit) solve with it.
const RETRY_STEP_FRACTION: f64 = 0.9;

impl SafetyFilterConfig {
    /// The parameters chosen for the paper's benchmark (on scene seeds 100..199, see the
    /// README): the paper's control bounds and dt, keep-out = its collision distance.
    pub fn paper() -> Self {
        Self {
            dt: 0.1,
            look_ahead: 0.6,
            keep_out: 0.55,
            margin: 0.05,
            max_pedestrian_speed: 1.6,
            alpha: 2.0,
            speed_weight: 1.0,
            yaw_rate_weight: 0.5,
            slack_penalty: 1000.0,
            slack_quadratic: 1.0,
            speed_bounds: [1e-6, 2.0],
            yaw_rate_bounds: [-1.5, 1.5],
            max_pedestrians: 8,
            anticipation_time: 0.75,
            anticipation_penalty: 100.0,
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let positive = |field: &str, v: f64| ensure(v.is_finite() && v > 0.0, field, v, "must be finite and > 0");
        let non_negative = |field: &str, v: f64| ensure(v.is_finite() && v >= 0.0, field, v, "must be finite and >= 0");
        positive("dt", self.dt)?;
        positive("look_ahead", self.look_ahead)?;
        positive("keep_out", self.keep_out)?;
        non_negative("margin", self.margin)?;
        non_negative("max_pedestrian_speed", self.max_pedestrian_speed)?;
        positive("alpha", self.alpha)?;
        ensure(
            self.alpha * self.dt <= 1.0,
            "alpha",
            self.alpha,
            "alpha * dt must not exceed 1 (discrete-time CBF)",
        )?;
        positive("speed_weight", self.speed_weight)?;
        positive("yaw_rate_weight", self.yaw_rate_weight)?;
        positive("slack_penalty", self.slack_penalty)?;
        positive("slack_quadratic", self.slack_quadratic)?;
        for (field, [lo, hi]) in [
            ("speed_bounds", self.speed_bounds),
            ("yaw_rate_bounds", self.yaw_rate_bounds),
        ] {
            ensure(
                lo.is_finite() && hi.is_finite() && lo <= hi,
                field,
                [lo, hi],
                "must be finite with min <= max",
            )?;
        }
        ensure(
            self.max_pedestrians > 0,
            "max_pedestrians",
            self.max_pedestrians,
            "must be at least 1",
        )?;
        ensure(
            self.max_pedestrians <= 10_000,
            "max_pedestrians",
            self.max_pedestrians,
            "must be at most 10000",
        )?;
        non_negative("anticipation_time", self.anticipation_time)?;
        positive("anticipation_penalty", self.anticipation_penalty)?;
        Ok(())
    }

    /// Barrier rows of the QP: one per pedestrian, two with anticipation.
    pub fn rows(&self) -> usize {
        self.max_pedestrians * if self.anticipation_time > 0.0 { 2 } else { 1 }
    }

    /// Largest yaw-rate magnitude allowed (rad/s).
    fn max_yaw_rate(&self) -> f64 {
        self.yaw_rate_bounds[0].abs().max(self.yaw_rate_bounds[1].abs())
    }

    /// Largest speed magnitude allowed (m/s).
    fn max_speed(&self) -> f64 {
        self.speed_bounds[0].abs().max(self.speed_bounds[1].abs())
    }

    /// `delta = v_max dt theta_max + l theta_max^2 / 2` with `theta_max = max |omega| dt`: the
    /// bound on the one-step error of the linear look-ahead model (m).
    pub fn step_error_bound(&self) -> f64 {
        let theta = self.max_yaw_rate() * self.dt;
        self.max_speed() * self.dt * theta + self.look_ahead * theta * theta / 2.0
    }

    /// `sag = ((v_max + max_pedestrian_speed) dt)^2 / (8 keep_out)`: the inflation that keeps
    /// the motion between two steps outside `keep_out` (m).
    pub fn inter_sample_sag(&self) -> f64 {
        let chord = (self.max_speed() + self.max_pedestrian_speed) * self.dt;
        chord * chord / (8.0 * self.keep_out)
    }

    /// `r_s = keep_out + look_ahead + sag + margin` (m): the radius the look-ahead point keeps.
    pub fn safety_radius(&self) -> f64 {
        self.keep_out + self.look_ahead + self.inter_sample_sag() + self.margin
    }

    /// Validates and builds the filter (and its solver).
    pub fn build(&self) -> Result<SafetyFilter, SafetyFilterError> {
        SafetyFilter::new(self.clone())
    }
}

impl Default for SafetyFilterConfig {
    fn default() -> Self {
        Self::paper()
    }
}

/// Why a [`SafetyFilter`] could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SafetyFilterError {
    /// A config field is out of its domain.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// clarabel rejected the problem setup.
    #[error("cannot set up the clarabel solver: {0}")]
    Solver(String),
    /// An episode stopped (a failed solve or prediction).
    #[error(transparent)]
    Episode(#[from] EpisodeError),
}

/// Why the filter fell back instead of using a QP solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Fallback {
    /// The pose, command or a pedestrian was not finite: no QP was set up.
    InvalidInput,
    /// The solver did not return a usable solution (see [`FilterOutput::status`]).
    SolverFailed,
}

/// The filtered command and what happened.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterOutput {
    /// The command to execute (speed, yaw rate), within the bounds.
    pub command: [f64; 2],
    /// The reference command after clamping to the bounds.
    pub reference: [f64; 2],
    /// The reference violated a barrier constraint, so `command` differs from it.
    pub changed: bool,
    /// Largest slack of the solution (m/s of missing separation speed); 0 when unchanged.
    pub slack: f64,
    /// `slack > SLACK_TOLERANCE`: the constraints could not all be met this step.
    pub slack_active: bool,
    /// Largest slack of the anticipation rows (m/s; 0 without them or when unchanged).
    pub anticipation_slack: f64,
    /// The fallback taken, if any: speed at its minimum, reference yaw rate.
    pub fallback: Option<Fallback>,
    /// The solver's status (`Unsolved` when no QP was solved); after a successful retry, the
    /// retry's.
    pub status: SolverStatus,
    /// Interior-point iterations (of both solvers when retried).
    pub iterations: u32,
    /// The primary solver failed on a needed solve and the retry solver ran.
    pub retried: bool,
    /// Wall time of the data update and solve, measured here (clarabel's own timer is not
    /// used).
    pub solve_time: Duration,
    /// Pedestrians in the QP.
    pub pedestrians: usize,
    /// Pedestrians left out because there were more than `max_pedestrians`.
    pub dropped: usize,
    /// Smallest clearance `|p_l - q_i| - r_s` of the look-ahead point (m; infinite with no
    /// pedestrians).
    pub min_clearance: f64,
}

/// Counters over the filter's life.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct FilterCounters {
    /// Calls to [`SafetyFilter::filter`].
    pub calls: u64,
    /// Calls whose command was changed.
    pub changed: u64,
    /// Calls with an active slack.
    pub slack_active: u64,
    /// Calls that took a fallback.
    pub fallbacks: u64,
    /// Calls that needed the retry solver.
    pub retries: u64,
}

/// A CBF-QP safety filter for unicycle commands (see the module docs for the formulas).
///
/// ```
/// use mppi_safety_filter::{Pedestrian, SafetyFilterConfig};
/// let mut filter = SafetyFilterConfig::paper().build().unwrap();
/// // A pedestrian 3 m ahead, 1 m to the left, walking towards the robot's path.
/// let ped = Pedestrian { position: [3.0, 1.0], velocity: [0.0, -1.0] };
/// let out = filter.filter([0.0, 0.0, 0.0], [2.0, 0.0], &[ped]);
/// assert!(out.changed && !out.slack_active && out.fallback.is_none());
/// assert!(out.command[0] < 2.0);
/// // Far away, the command passes unchanged.
/// let far = Pedestrian { position: [10.0, 5.0], velocity: [0.0, -1.0] };
/// assert_eq!(filter.filter([0.0, 0.0, 0.0], [2.0, 0.0], &[far]).command, [2.0, 0.0]);
/// ```
pub struct SafetyFilter {
    config: SafetyFilterConfig,
    radius: f64,
    step_speed: f64,
    solver: DefaultSolver<f64>,
    /// The same problem with shorter interior-point steps, used when `solver` fails.
    retry: DefaultSolver<f64>,
    q: Vec<f64>,
    a_values: Vec<f64>,
    b: Vec<f64>,
    /// Per row: (v coefficient, omega coefficient, right-hand side), in the `>=` form.
    rows: Vec<[f64; 3]>,
    order: Vec<(f64, usize)>,
    counters: FilterCounters,
}

impl std::fmt::Debug for SafetyFilter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SafetyFilter")
            .field("config", &self.config)
            .field("safety_radius", &self.radius)
            .field("counters", &self.counters)
            .finish_non_exhaustive()
    }
}

impl SafetyFilter {
    /// Validates `config` and builds the solver once, for `config.max_pedestrians` rows.
    pub fn new(config: SafetyFilterConfig) -> Result<Self, SafetyFilterError> {
        config.validate()?;
        let n_ped = config.rows();
        let n = 2 + n_ped;
        let m = 2 * n_ped + 4;
        let mut p_diag = vec![config.speed_weight, config.yaw_rate_weight];
        p_diag.resize(n, config.slack_quadratic);
        let p = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), p_diag);

        // Columns: v and omega touch every barrier row and two bound rows; slack i touches its
        // barrier row and its sign row.
        let mut colptr = vec![0, n_ped + 2, 2 * n_ped + 4];
        let mut rowval: Vec<usize> = (0..n_ped).chain([2 * n_ped, 2 * n_ped + 1]).collect();
        rowval.extend((0..n_ped).chain([2 * n_ped + 2, 2 * n_ped + 3]));
        for i in 0..n_ped {
            rowval.extend([i, n_ped + i]);
            colptr.push(colptr.last().expect("non-empty") + 2);
        }
        let mut a_values = vec![0.0; rowval.len()];
        Self::write_fixed_entries(&mut a_values, n_ped);
        let a = CscMatrix::new(m, n, colptr, rowval, a_values.clone());
        let mut b = vec![0.0; m];
        Self::write_bounds(&mut b, &config);
        let q = vec![0.0; n];
        let cones = [NonnegativeConeT(m)];
        let build = |max_step_fraction: f64| {
            let settings = DefaultSettingsBuilder::default()
                .verbose(false)
                .presolve_enable(false)
                .equilibrate_enable(false)
                .input_sparse_dropzeros(false)
                .max_iter(100)
                .max_step_fraction(max_step_fraction)
                .build()
                .map_err(|e| SafetyFilterError::Solver(e.to_string()))?;
            let solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
                .map_err(|e| SafetyFilterError::Solver(e.to_string()))?;
            if solver.is_data_update_allowed() {
                Ok(solver)
            } else {
                Err(SafetyFilterError::Solver("data updates are not allowed".into()))
            }
        };
        let solver = build(PRIMARY_STEP_FRACTION)?;
        let retry = build(RETRY_STEP_FRACTION)?;
        Ok(Self {
            radius: config.safety_radius(),
            step_speed: config.step_error_bound() / config.dt,
            config,
            solver,
            retry,
            q,
            a_values,
            b,
            rows: vec![[0.0, 0.0, -1.0]; n_ped],
            order: Vec::with_capacity(2 * n_ped),
            counters: FilterCounters::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SafetyFilterConfig {
        &self.config
    }

    /// The radius `r_s` the look-ahead point keeps (m).
    pub fn safety_radius(&self) -> f64 {
        self.radius
    }

    /// Counters since the filter was built.
    pub fn counters(&self) -> FilterCounters {
        self.counters
    }

    /// Entries of `A` that never change: the bound rows and the slack columns.
    fn write_fixed_entries(a: &mut [f64], n_ped: usize) {
        // v column: N barrier rows, then v <= max, -v <= -min.
        a[n_ped] = 1.0;
        a[n_ped + 1] = -1.0;
        // omega column.
        let w = n_ped + 2;
        a[w + n_ped] = 1.0;
        a[w + n_ped + 1] = -1.0;
        // Slack columns: -s_i in its barrier row (>= form moved to <=), -s_i <= 0.
        for i in 0..n_ped {
            a[2 * n_ped + 4 + 2 * i] = -1.0;
            a[2 * n_ped + 4 + 2 * i + 1] = -1.0;
        }
    }

    fn write_bounds(b: &mut [f64], c: &SafetyFilterConfig) {
        let k = 2 * c.rows();
        b[k] = c.speed_bounds[1];
        b[k + 1] = -c.speed_bounds[0];
        b[k + 2] = c.yaw_rate_bounds[1];
        b[k + 3] = -c.yaw_rate_bounds[0];
    }

    /// The barrier row of one pedestrian in the `>=` form: `(a_v, a_omega, c)` with
    /// `a_v v + a_omega omega + s >= c`, and the clearance `|d| - r_s`.
    fn barrier_row(&self, look: [f64; 2], e: [f64; 2], ped: &Pedestrian) -> ([f64; 3], f64) {
        let l = self.config.look_ahead;
        let d = [look[0] - ped.position[0], look[1] - ped.position[1]];
        let dist = d[0].hypot(d[1]);
        // The row is `2 d . (v e + l omega e_perp - w) + alpha h >= 2 |d| delta / dt` divided by
        // 2 max(|d|, r_s / 4): by 2 |d| (unit normal, m/s) except deep inside the radius, where
        // the gradient vanishes and dividing by |d| would blow the right-hand side up.
        let scale = dist.max(MIN_NORMALISER * self.radius);
        let g = [d[0] / scale, d[1] / scale];
        let e_perp = [-e[1], e[0]];
        let a_v = g[0] * e[0] + g[1] * e[1];
        let a_w = l * (g[0] * e_perp[0] + g[1] * e_perp[1]);
        let h = dist * dist - self.radius * self.radius;
        let rhs = g[0] * ped.velocity[0] + g[1] * ped.velocity[1] - self.config.alpha * h / (2.0 * scale)
            + self.step_speed * dist / scale;
        ([a_v, a_w, rhs], dist - self.radius)
    }

    /// The pedestrian moved to the point of its straight path within `anticipation_time` that
    /// is closest to the look-ahead point: `q + tau* w`, `tau* = clamp((p_l - q) . w / |w|^2,
    /// 0, T)`, with the same velocity.
    fn anticipated(&self, look: [f64; 2], ped: &Pedestrian) -> Pedestrian {
        let [wx, wy] = ped.velocity;
        let speed2 = wx * wx + wy * wy;
        let tau = if speed2 > 1e-12 {
            (((look[0] - ped.position[0]) * wx + (look[1] - ped.position[1]) * wy) / speed2)
                .clamp(0.0, self.config.anticipation_time)
        } else {
            0.0
        };
        Pedestrian {
            position: [ped.position[0] + tau * wx, ped.position[1] + tau * wy],
            velocity: ped.velocity,
        }
    }

    /// Filters `command = (v, omega)` of a robot at `pose = (x, y, psi)` among `pedestrians`.
    /// Never panics: bad input or a solver failure takes the fallback (minimum speed, the
    /// reference yaw rate) and is counted.
    pub fn filter(&mut self, pose: [f64; 3], command: [f64; 2], pedestrians: &[Pedestrian]) -> FilterOutput {
        let started = Instant::now();
        self.counters.calls += 1;
        let mut out = FilterOutput::unchanged(self.reference(command));
        if all_finite(pose, command, pedestrians) {
            let violated = self.write_rows(pose, pedestrians, &mut out);
            self.write_problem(out.reference);
            let use_retry = self.solve(violated, &mut out);
            out.solve_time = started.elapsed();
            self.read_solution(violated, use_retry, &mut out);
        } else {
            self.fall_back(&mut out, Fallback::InvalidInput);
            out.solve_time = started.elapsed();
        }
        self.count(&out);
        out
    }

    /// The command clamped to the bounds; a non-finite speed becomes the minimum, a
    /// non-finite yaw rate zero (clamped).
    fn reference(&self, command: [f64; 2]) -> [f64; 2] {
        let c = &self.config;
        [
            if command[0].is_finite() {
                command[0].clamp(c.speed_bounds[0], c.speed_bounds[1])
            } else {
                c.speed_bounds[0]
            },
            if command[1].is_finite() {
                command[1].clamp(c.yaw_rate_bounds[0], c.yaw_rate_bounds[1])
            } else {
                0.0f64.clamp(c.yaw_rate_bounds[0], c.yaw_rate_bounds[1])
            },
        ]
    }

    /// The slowest command: minimum speed, the reference yaw rate.
    fn fall_back(&self, out: &mut FilterOutput, why: Fallback) {
        out.command = [self.config.speed_bounds[0], out.reference[1]];
        out.changed = out.command != out.reference;
        out.fallback = Some(why);
    }

    /// Writes the barrier rows of every pedestrian (or the `max_pedestrians` nearest the
    /// barrier) into `self.rows`; returns whether the reference violates any.
    fn write_rows(&mut self, pose: [f64; 3], pedestrians: &[Pedestrian], out: &mut FilterOutput) -> bool {
        let e = [pose[2].cos(), pose[2].sin()];
        let l = self.config.look_ahead;
        let look = [pose[0] + l * e[0], pose[1] + l * e[1]];
        let n_ped = self.config.max_pedestrians;
        self.order.clear();
        for (i, p) in pedestrians.iter().enumerate() {
            let (_, clearance) = self.barrier_row(look, e, p);
            self.order.push((clearance, i));
        }
        if self.order.len() > n_ped {
            self.order.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
            out.dropped = self.order.len() - n_ped;
            self.order.truncate(n_ped);
        }
        out.pedestrians = self.order.len();
        let mut violated = false;
        let anticipate = self.config.anticipation_time > 0.0;
        for r in 0..n_ped {
            let (row, ahead) = match self.order.get(r) {
                Some(&(clearance, i)) => {
                    let ped = &pedestrians[i];
                    out.min_clearance = out.min_clearance.min(clearance);
                    let ahead = anticipate.then(|| self.barrier_row(look, e, &self.anticipated(look, ped)).0);
                    (self.barrier_row(look, e, ped).0, ahead)
                }
                None => ([0.0, 0.0, -1.0], anticipate.then_some([0.0, 0.0, -1.0])),
            };
            for (k, row) in [(r, Some(row)), (n_ped + r, ahead)] {
                if let Some(row) = row {
                    violated |= row[0] * out.reference[0] + row[1] * out.reference[1] < row[2];
                    self.rows[k] = row;
                }
            }
        }
        violated
    }

    /// Updates the fixed-pattern data from `self.rows` and `reference`: `q`, the v and omega
    /// columns of `A`, the barrier rows of `b`.
    fn write_problem(&mut self, reference: [f64; 2]) {
        let c = &self.config;
        self.q[0] = -c.speed_weight * reference[0];
        self.q[1] = -c.yaw_rate_weight * reference[1];
        for (k, s) in self.q[2..].iter_mut().enumerate() {
            *s = if k < c.max_pedestrians {
                c.slack_penalty
            } else {
                c.anticipation_penalty
            };
        }
        let rows = self.rows.len();
        let w = rows + 2;
        for (r, row) in self.rows.iter().enumerate() {
            self.a_values[r] = -row[0];
            self.a_values[w + r] = -row[1];
            self.b[r] = -row[2];
        }
    }

    /// Solves with the primary solver and, when the reference is unsafe and that failed,
    /// with the retry solver; returns whether the retry's solution is the one to use.
    fn solve(&mut self, violated: bool, out: &mut FilterOutput) -> bool {
        (out.status, out.iterations) = solve_with(&mut self.solver, &self.q, &self.a_values, &self.b);
        if violated && !usable(out.status) {
            let (status, iterations) = solve_with(&mut self.retry, &self.q, &self.a_values, &self.b);
            out.retried = true;
            out.iterations += iterations;
            if usable(status) {
                out.status = status;
                return true;
            }
        }
        false
    }

    /// The command from the solution (or the fallback when unusable) and its slacks; the
    /// reference is kept bit for bit when it meets every constraint.
    fn read_solution(&self, violated: bool, use_retry: bool, out: &mut FilterOutput) {
        if !violated {
            // The reference meets every constraint: it is the QP's unique solution.
            return;
        }
        if !usable(out.status) {
            self.fall_back(out, Fallback::SolverFailed);
            return;
        }
        let c = &self.config;
        let x = if use_retry {
            &self.retry.solution.x
        } else {
            &self.solver.solution.x
        };
        out.command = [
            x[0].clamp(c.speed_bounds[0], c.speed_bounds[1]),
            x[1].clamp(c.yaw_rate_bounds[0], c.yaw_rate_bounds[1]),
        ];
        let largest = |from: usize| {
            x[2 + from..2 + from + out.pedestrians]
                .iter()
                .fold(0.0f64, |m, s| m.max(*s))
        };
        out.slack = largest(0);
        if c.anticipation_time > 0.0 {
            out.anticipation_slack = largest(c.max_pedestrians);
        }
        out.slack_active = out.slack > SLACK_TOLERANCE;
        out.changed = out.command != out.reference;
    }

    /// Adds one call's outcome to the counters.
    fn count(&mut self, out: &FilterOutput) {
        self.counters.changed += u64::from(out.changed);
        self.counters.slack_active += u64::from(out.slack_active);
        self.counters.fallbacks += u64::from(out.fallback.is_some());
        self.counters.retries += u64::from(out.retried);
    }

    /// The barrier rows of the last call, `(a_v, a_omega, c)` in `a_v v + a_omega omega + s >= c`:
    /// `max_pedestrians` current-position rows, then as many anticipation rows if enabled
    /// (unused rows are `(0, 0, -1)`).
    pub fn rows(&self) -> &[[f64; 3]] {
        &self.rows
    }
}

impl FilterOutput {
    /// `reference` passed through: nothing solved yet.
    fn unchanged(reference: [f64; 2]) -> Self {
        Self {
            command: reference,
            reference,
            changed: false,
            slack: 0.0,
            slack_active: false,
            anticipation_slack: 0.0,
            fallback: None,
            status: SolverStatus::Unsolved,
            iterations: 0,
            retried: false,
            solve_time: Duration::ZERO,
            pedestrians: 0,
            dropped: 0,
            min_clearance: f64::INFINITY,
        }
    }
}

/// Pose, command and every pedestrian are finite.
fn all_finite(pose: [f64; 3], command: [f64; 2], pedestrians: &[Pedestrian]) -> bool {
    pose.iter().chain(&command).all(|x| x.is_finite())
        && pedestrians
            .iter()
            .all(|p| p.position.iter().chain(&p.velocity).all(|x| x.is_finite()))
}

/// A status whose solution is used.
fn usable(status: SolverStatus) -> bool {
    matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved)
}

/// Writes `q`, `A`'s values and `b` into `solver` and solves; a failed update or a
/// non-finite solution reads as a numerical error. Returns the status and iterations.
fn solve_with(solver: &mut DefaultSolver<f64>, q: &Vec<f64>, a_values: &Vec<f64>, b: &Vec<f64>) -> (SolverStatus, u32) {
    let updated = solver
        .update_q(q)
        .and_then(|()| solver.update_A(a_values))
        .and_then(|()| solver.update_b(b));
    if updated.is_err() {
        return (SolverStatus::NumericalError, 0);
    }
    solver.solve();
    let s = &solver.solution;
    let status = if s.x.iter().all(|v| v.is_finite()) {
        s.status
    } else {
        SolverStatus::NumericalError
    };
    (status, s.iterations)
}
