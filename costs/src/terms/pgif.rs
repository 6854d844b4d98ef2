//! Predictive Gaussian Interaction Fields: the paper's anisotropic human cost.

use mppi::error::{ConfigError, ensure_positive};
use mppi::gpu::GpuForm;
use mppi::math::{EXP_ZERO_BELOW, LANES};
use mppi::{Batch, Cost, CostSpec, SolveContext, SolveError, WgslCode, WgslData, math};
use serde::{Deserialize, Serialize};

/// How the field treats a pedestrian that stands (nearly) still.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum StandingAgents {
    /// Blend into an isotropic Gaussian of spread `sigma` as the speed s falls below
    /// `blend_speed`: `g = b g_aniso + (1 - b) g_iso` with `b = min(1, s / blend_speed)`.
    /// Continuous in the velocity, and a standing pedestrian repels like any other.
    Isotropic {
        /// Speed (m/s) at and above which the field is the paper's anisotropic one.
        blend_speed: f32,
        /// Spread of the isotropic Gaussian (m).
        sigma: f32,
    },
    /// The reference implementation: with speed 0 the direction `v / (0 + eps)` is zero, so
    /// the field is 1 everywhere and a standing pedestrian is invisible.
    Reference,
}

/// Growth of the pedestrians' position uncertainty with look-ahead, and how the field
/// spreads with it (the paper's second remedy for conservatism: "scale the forward Gaussian
/// spread with prediction uncertainty").
///
/// At rollout point `t`, predicted `tau = times[t] - now` seconds ahead, the position
/// uncertainty is `sigma_u = growth * tau` (or, when the predictions carry a spread per time,
/// e.g. a calibrated predictor's ([`mppi::AgentPredictions::spread`]), that spread: the
/// growth is then unused) and every spread widens as the kernel convolved
/// with an isotropic Gaussian of that spread would: `s' = sqrt(s^2 + sigma_u^2)` for the
/// forward, backward and lateral spreads. With `normalize` the field keeps its mass (a split
/// normal along the motion times a normal across it): it is multiplied by
/// `(s_front + s_back) / (s_front' + s_back') * sigma_perp / sigma_perp'`, so a distant,
/// uncertain prediction is wider and lower, the expected cost under the uncertainty.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PredictionUncertainty {
    /// Standard deviation of the predicted position per second of look-ahead (m/s).
    pub growth: f32,
    /// Keep the field's mass as it widens (see above); without it the peak stays 1.
    #[serde(default = "yes")]
    pub normalize: bool,
}

fn yes() -> bool {
    true
}

/// Which exponential the field is computed with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Exponential {
    /// [`mppi::math::exp`]: relative error below 3e-7, the published field's bits.
    #[default]
    Standard,
    /// [`mppi::math::fast_exp`], a lower-degree polynomial: relative error below 5e-6, other
    /// bits than the standard one (opt-in: `exponential = "fast"`).
    Fast,
}

impl Exponential {
    fn is_standard(&self) -> bool {
        *self == Self::Standard
    }
}

impl PredictionUncertainty {
    /// The widened `(s_front, s_back, sigma_perp)` and the amplitude factor at `sigma_u`.
    pub fn widen(&self, front: f32, back: f32, perp: f32, sigma_u: f32) -> ([f32; 3], f32) {
        let w = |s: f32| (s * s + sigma_u * sigma_u).sqrt();
        let (f, b, p) = (w(front), w(back), w(perp));
        let amplitude = if self.normalize {
            (front + back) / (f + b) * (perp / p)
        } else {
            1.0
        };
        ([f, b, p], amplitude)
    }
}

/// PGIF parameters (paper, Section "Predictive Anisotropic Gaussian Interaction Fields").
///
/// With pedestrian speed `s = |v| + speed_epsilon`, direction `u = v / s`, normal
/// `n = (-u_y, u_x)` and `d = p - h`: `d_par = d . u`, `d_perp = d . n`,
/// `s_par = sigma_front + front_speed_gain * s` where `d_par >= 0`, else `sigma_back`, and the
/// field is `exp(-((d_par / s_par)^2 + (d_perp / sigma_perp)^2) / 2)`, summed over
/// pedestrians and rollout points and multiplied by `weight`.
///
/// Two options beyond the paper, both off by default (the published field): `discount`
/// multiplies the field at rollout point `t` by `discount^t` (predicted risk further ahead
/// counts less; the planner replans every step), and `uncertainty` widens the spreads with
/// look-ahead ([`PredictionUncertainty`]). `exponential = "fast"` computes the field with a
/// cheaper exponential ([`Exponential::Fast`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PgifConfig {
    /// Weight of the term (paper: 1e6).
    pub weight: f32,
    /// Lateral spread (m; paper 0.6).
    pub sigma_perp: f32,
    /// Forward spread at zero speed (m; paper 1.2).
    pub sigma_front: f32,
    /// Growth of the forward spread with speed (s; paper 0.5).
    pub front_speed_gain: f32,
    /// Backward spread (m; paper 0.5).
    pub sigma_back: f32,
    /// Added to the speed before normalising the velocity (paper 1e-6).
    pub speed_epsilon: f32,
    /// Treatment of standing pedestrians.
    pub standing: StandingAgents,
    /// Field at rollout point `t` times `discount^t`, in (0, 1] (published: 1, no discount).
    pub discount: f32,
    /// Spreads widened with look-ahead (published: none).
    pub uncertainty: Option<PredictionUncertainty>,
    /// The exponential the field is computed with (default: the standard one, left out of a
    /// written config so that the published configs read as before).
    #[serde(skip_serializing_if = "Exponential::is_standard")]
    pub exponential: Exponential,
}

impl PgifConfig {
    /// The paper's parameters with the reference's behaviour for standing pedestrians.
    pub fn paper() -> Self {
        Self {
            weight: 1e6,
            sigma_perp: 0.6,
            sigma_front: 1.2,
            front_speed_gain: 0.5,
            sigma_back: 0.5,
            speed_epsilon: 1e-6,
            standing: StandingAgents::Reference,
            discount: 1.0,
            uncertainty: None,
            exponential: Exponential::Standard,
        }
    }

    /// Validates and builds the cost.
    pub fn build(&self) -> Result<Pgif, ConfigError> {
        crate::check_weight("pgif", self.weight)?;
        ensure_positive("pgif.sigma_perp", self.sigma_perp)?;
        ensure_positive("pgif.sigma_front", self.sigma_front)?;
        ensure_positive("pgif.sigma_back", self.sigma_back)?;
        mppi::error::ensure_non_negative("pgif.front_speed_gain", self.front_speed_gain)?;
        mppi::error::ensure_non_negative("pgif.speed_epsilon", self.speed_epsilon)?;
        if let StandingAgents::Isotropic { blend_speed, sigma } = self.standing {
            ensure_positive("pgif.standing.blend_speed", blend_speed)?;
            ensure_positive("pgif.standing.sigma", sigma)?;
        }
        mppi::error::ensure(
            self.discount > 0.0 && self.discount <= 1.0,
            "pgif.discount",
            self.discount,
            "must be in (0, 1]",
        )?;
        if let Some(u) = self.uncertainty {
            mppi::error::ensure_non_negative("pgif.uncertainty.growth", u.growth)?;
        }
        Ok(Pgif {
            config: *self,
            fields: Vec::new(),
            agents: 0,
        })
    }
}

impl Default for PgifConfig {
    /// The paper's parameters, with standing pedestrians blended into an isotropic Gaussian
    /// of the lateral spread below 0.2 m/s.
    fn default() -> Self {
        Self {
            standing: StandingAgents::Isotropic {
                blend_speed: 0.2,
                sigma: 0.6,
            },
            ..Self::paper()
        }
    }
}

#[typetag::serde(name = "pgif")]
impl CostSpec for PgifConfig {
    fn build(&self) -> Result<Box<dyn mppi::Cost>, ConfigError> {
        Ok(Box::new(PgifConfig::build(self)?))
    }
}

mppi::wgsl_record! {
/// One pedestrian's field at one rollout point, precomputed per solve (also the record the
/// WGSL form reads).
#[derive(Default)]
pub struct Field {
    hx: f32,
    hy: f32,
    ux: f32,
    uy: f32,
    /// `0.5 / s_par^2` ahead and behind, `0.5 / sigma_perp^2`.
    front: f32,
    back: f32,
    perp: f32,
    /// Share of the anisotropic field (1 above the blend speed).
    blend: f32,
    iso: f32,
    /// Peak value: `discount^t` times the uncertainty's mass factor times the mode's weight
    /// (1 when published).
    amplitude: f32,
}
}

/// The PGIF cost (see [`PgifConfig`]).
///
/// With more than one mode per pedestrian ([`mppi::AgentPredictions::modes`]) the cost is the
/// weighted sum of the modes' fields, `sum_m w_m g_m`: the expected field under the mixture
/// of the modes, each field's amplitude times its mode's weight (the worst mode, a maximum,
/// would make the cost jump wherever the leading mode changes and count an unlikely mode as
/// much as a likely one). With a single mode the weight is 1, and times 1 the field is the published
/// field bit for bit.
#[derive(Debug, Clone, PartialEq)]
pub struct Pgif {
    config: PgifConfig,
    /// Point-, then pedestrian-, then mode-major: `fields[(t * pedestrians + i) * modes + m]`.
    fields: Vec<Field>,
    /// Fields per point: pedestrians times modes.
    agents: usize,
}

impl Pgif {
    /// The parameters.
    pub fn config(&self) -> &PgifConfig {
        &self.config
    }

    /// The field of one pedestrian with velocity `velocity` at position `at`, as at the first
    /// rollout point with no look-ahead (no discount, no widening).
    pub fn field(&self, at: [f32; 2], velocity: [f32; 2]) -> Field {
        self.field_ahead(at, velocity, 0, 0.0)
    }

    /// The field of one pedestrian with velocity `velocity` at position `at`, predicted for
    /// rollout point `point`, `lookahead` seconds after the solve's time.
    pub fn field_ahead(&self, at: [f32; 2], velocity: [f32; 2], point: usize, lookahead: f32) -> Field {
        let sigma_u = self.config.uncertainty.map(|u| u.growth * lookahead.max(0.0));
        self.field_spread(at, velocity, point, sigma_u)
    }

    /// [`Pgif::field_ahead`] with the position uncertainty `sigma_u` (m) given (used only with
    /// [`PgifConfig::uncertainty`]; `None`: no widening).
    pub fn field_spread(&self, at: [f32; 2], velocity: [f32; 2], point: usize, sigma_u: Option<f32>) -> Field {
        let c = &self.config;
        let speed = velocity[0].hypot(velocity[1]);
        let s = speed + c.speed_epsilon;
        let (ux, uy) = if s > 0.0 {
            (velocity[0] / s, velocity[1] / s)
        } else {
            (0.0, 0.0)
        };
        let mut sigma_front = c.sigma_front + c.front_speed_gain * s;
        let (mut sigma_back, mut sigma_perp) = (c.sigma_back, c.sigma_perp);
        let mut iso_sigma = match c.standing {
            StandingAgents::Reference => 0.0,
            StandingAgents::Isotropic { sigma, .. } => sigma,
        };
        let mut amplitude = if c.discount < 1.0 {
            c.discount.powi(point as i32)
        } else {
            1.0
        };
        if let (Some(u), Some(sigma_u)) = (c.uncertainty, sigma_u) {
            let ([f, b, p], a) = u.widen(sigma_front, sigma_back, sigma_perp, sigma_u);
            (sigma_front, sigma_back, sigma_perp) = (f, b, p);
            iso_sigma = (iso_sigma * iso_sigma + sigma_u * sigma_u).sqrt();
            amplitude *= a;
        }
        let (blend, iso) = match c.standing {
            StandingAgents::Reference => (1.0, 0.0),
            StandingAgents::Isotropic { blend_speed, .. } => {
                ((speed / blend_speed).min(1.0), 0.5 / (iso_sigma * iso_sigma))
            }
        };
        Field {
            hx: at[0],
            hy: at[1],
            ux,
            uy,
            front: 0.5 / (sigma_front * sigma_front),
            back: 0.5 / (sigma_back * sigma_back),
            perp: 0.5 / (sigma_perp * sigma_perp),
            blend,
            iso,
            amplitude,
        }
    }

    /// The unweighted field value of `f` at `(x, y)`.
    #[inline(always)]
    pub fn value(f: &Field, x: f32, y: f32) -> f32 {
        f.amplitude
            * if f.blend >= 1.0 {
                math::exp(Self::exponent(f, x, y))
            } else {
                Self::blended(f, x, y, math::exp)
            }
    }

    /// The exponent of the paper's anisotropic kernel at `(x, y)` (the kernel is its `exp`).
    #[inline(always)]
    fn exponent(f: &Field, x: f32, y: f32) -> f32 {
        let (dx, dy) = (x - f.hx, y - f.hy);
        let along = dx * f.ux + dy * f.uy;
        let across = dy * f.ux - dx * f.uy;
        let a = if along >= 0.0 { f.front } else { f.back };
        -(along * along * a + across * across * f.perp)
    }

    /// The anisotropic kernel blended with the isotropic one (slow pedestrians), with `exp`.
    #[inline(always)]
    fn blended(f: &Field, x: f32, y: f32, exp: impl Fn(f32) -> f32) -> f32 {
        let (dx, dy) = (x - f.hx, y - f.hy);
        f.blend * exp(Self::exponent(f, x, y)) + (1.0 - f.blend) * exp(-(dx * dx + dy * dy) * f.iso)
    }

    /// Adds the `values` of the rollouts to their accumulators (times the amplitude when it
    /// is not 1, so the published field's sums stay bit for bit).
    #[inline(always)]
    fn accumulate(f: &Field, acc: &mut [f32], values: impl Iterator<Item = f32>) {
        if f.amplitude == 1.0 {
            for (a, v) in acc.iter_mut().zip(values) {
                *a += v;
            }
        } else {
            for (a, v) in acc.iter_mut().zip(values) {
                *a += f.amplitude * v;
            }
        }
    }

    /// Adds the anisotropic kernel (with `exp`) of every rollout to its accumulator, a block
    /// of [`LANES`] rollouts at a time, and skips a block whose exponents all lie below
    /// [`EXP_ZERO_BELOW`]: there every term is exactly 0 (times a finite amplitude, +-0), and
    /// adding 0 leaves a sum's bits as they are, so the result is the unskipped sum's.
    #[inline(always)]
    fn accumulate_anisotropic(f: &Field, x: &[f32], y: &[f32], acc: &mut [f32], exp: impl Fn(f32) -> f32 + Copy) {
        let (acc_blocks, acc_rest) = acc.as_chunks_mut::<LANES>();
        let ((x_blocks, x_rest), (y_blocks, y_rest)) = (x.as_chunks::<LANES>(), y.as_chunks::<LANES>());
        for ((acc, x), y) in acc_blocks.iter_mut().zip(x_blocks).zip(y_blocks) {
            Self::anisotropic_block(f, x, y, acc, exp);
        }
        Self::anisotropic_block(f, x_rest, y_rest, acc_rest, exp);
    }

    /// [`Pgif::accumulate_anisotropic`] on one block of at most [`LANES`] rollouts.
    #[inline(always)]
    fn anisotropic_block(f: &Field, x: &[f32], y: &[f32], acc: &mut [f32], exp: impl Fn(f32) -> f32) {
        let mut exponents = [0.0; LANES];
        let mut all_zero = true;
        for ((e, &x), &y) in exponents.iter_mut().zip(x).zip(y) {
            *e = Self::exponent(f, x, y);
            all_zero &= *e < EXP_ZERO_BELOW;
        }
        if !all_zero {
            Self::accumulate(f, acc, exponents.iter().map(|&e| exp(e)));
        }
    }

    /// [`Cost::running`]'s sum over the fields of one point with `exp`.
    #[inline(always)]
    fn add_fields(fields: &[Field], x: &[f32], y: &[f32], acc: &mut [f32], exp: impl Fn(f32) -> f32 + Copy) {
        for f in fields {
            // A local copy lets the compiler keep the parameters in registers; the branch
            // stays outside the loop so the common case computes one exponential.
            let f = *f;
            if f.blend >= 1.0 {
                Self::accumulate_anisotropic(&f, x, y, acc, exp);
            } else {
                let values = x.iter().zip(y).map(|(&x, &y)| Self::blended(&f, x, y, exp));
                Self::accumulate(&f, acc, values);
            }
        }
    }
}

impl Cost for Pgif {
    fn name(&self) -> &str {
        "pgif"
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        crate::check_planar("pgif", state_dim)
    }

    fn prepare(&mut self, ctx: &SolveContext<'_>, points: usize) -> Result<(), SolveError> {
        crate::check_predictions("pgif", ctx.agents, points)?;
        let agents = ctx.agents;
        let modes = agents.modes();
        self.agents = agents.len() * modes;
        self.fields.clear();
        for t in 0..points {
            let lookahead = agents.times().get(t).map_or(0.0, |&at| at - ctx.time);
            let sigma_u = self.config.uncertainty.map(|u| match agents.spread() {
                Some(spread) => spread[t],
                None => u.growth * lookahead.max(0.0),
            });
            for i in 0..agents.len() {
                for m in 0..modes {
                    let s = agents.at_mode(i, m, t);
                    let mut f = self.field_spread(s.position, s.velocity, t, sigma_u);
                    // A single mode's weight is exactly 1, so its field is the published one.
                    f.amplitude *= agents.weight(i, m);
                    self.fields.push(f);
                }
            }
        }
        Ok(())
    }

    fn running(&self, point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        let [x, y] = state.columns();
        let fields = &self.fields[point * self.agents..(point + 1) * self.agents];
        match self.config.exponential {
            Exponential::Standard => mppi::math::vectorized(
                #[inline(always)]
                || Pgif::add_fields(fields, x, y, acc, math::exp),
            ),
            Exponential::Fast => mppi::math::vectorized(
                #[inline(always)]
                || Pgif::add_fields(fields, x, y, acc, math::fast_exp),
            ),
        }
    }

    fn finish(&self, acc: &mut [f32]) {
        acc.iter_mut().for_each(|a| *a *= self.config.weight);
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for Pgif {
    fn code(&self) -> WgslCode {
        WgslCode::new("pgif", include_str!("pgif.wgsl"))
            .with_record::<PgifHeader>()
            .with_record::<Field>()
    }

    fn write_data(&self, data: &mut WgslData) {
        data.push(PgifHeader {
            weight: self.config.weight,
            agents: self.agents as u32,
            fast_exp: u32::from(self.config.exponential == Exponential::Fast),
        });
        data.extend(&self.fields);
    }
}

mppi::wgsl_record! {
    /// What the WGSL form reads before the fields.
    struct PgifHeader {
        weight: f32,
        /// Fields per point (pedestrians times modes).
        agents: u32,
        /// 1: the field with `mppi_fast_exp` ([`Exponential::Fast`]), 0: with `mppi_exp`.
        fast_exp: u32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::running_at;
    use mppi::{AgentPredictions, AgentState};

    /// The paper's formula in f64, written independently of the implementation.
    fn reference(p: [f64; 2], h: [f64; 2], v: [f64; 2]) -> f64 {
        let s = v[0].hypot(v[1]) + 1e-6;
        let u = [v[0] / s, v[1] / s];
        let d = [p[0] - h[0], p[1] - h[1]];
        let par = d[0] * u[0] + d[1] * u[1];
        let perp = -d[0] * u[1] + d[1] * u[0];
        let sp = if par >= 0.0 { 1.2 + 0.5 * s } else { 0.5 };
        (-0.5 * ((par / sp).powi(2) + (perp / 0.6).powi(2))).exp()
    }

    fn one_agent(cost: &mut Pgif, h: [f32; 2], v: [f32; 2], points: usize) {
        let state = [0.0; 3];
        let current = [AgentState::new(h[0], h[1], v[0], v[1])];
        let times: Vec<f32> = (0..points).map(|t| t as f32).collect();
        let agents = AgentPredictions::from_fn(&times, &current, |_, _| current[0]);
        cost.prepare(&SolveContext::new(0.0, &state).with_agents(&agents), points)
            .unwrap();
    }

    #[test]
    fn hand_computed_values_ahead_behind_beside() {
        let mut cost = PgifConfig {
            weight: 1.0,
            ..PgifConfig::paper()
        }
        .build()
        .unwrap();
        // Pedestrian at the origin walking +x at 1 m/s: s_par ahead = 1.7, behind 0.5.
        one_agent(&mut cost, [0.0, 0.0], [1.0, 0.0], 1);
        let probes = [[1.0, 0.0], [-1.0, 0.0], [0.0, 0.6], [0.5, -0.3]];
        let got = running_at(&cost, 0, &probes);
        // ahead: exp(-0.5 (1/1.7)^2) = 0.8411; behind: exp(-0.5 (1/0.5)^2) = exp(-2) = 0.1353;
        // beside at one lateral sigma: exp(-0.5) = 0.6065.
        let hand = [(-0.5f64 / (1.7f64 * 1.7)).exp(), (-2f64).exp(), (-0.5f64).exp()];
        for (g, h) in got.iter().zip(hand) {
            assert!((*g as f64 - h).abs() < 1e-5, "{got:?} vs {hand:?}");
        }
        for (g, p) in got.iter().zip(probes) {
            assert!((*g as f64 - reference([p[0] as f64, p[1] as f64], [0.0, 0.0], [1.0, 0.0])).abs() < 1e-5);
        }
        assert!(got[0] > got[1], "more cost ahead than behind");
    }

    #[test]
    fn forward_spread_grows_with_speed() {
        let mut cost = PgifConfig {
            weight: 1.0,
            ..PgifConfig::paper()
        }
        .build()
        .unwrap();
        let ahead = |cost: &mut Pgif, speed: f32| {
            one_agent(cost, [0.0, 0.0], [0.0, speed], 1);
            running_at(cost, 0, &[[0.0, 2.0]])[0]
        };
        let (slow, fast) = (ahead(&mut cost, 0.5), ahead(&mut cost, 1.5));
        assert!(fast > slow);
        assert!((fast as f64 - reference([0.0, 2.0], [0.0, 0.0], [0.0, 1.5])).abs() < 1e-6);
    }

    #[test]
    fn standing_pedestrian_is_visible_by_default_and_invisible_in_the_reference() {
        let mut lib = PgifConfig {
            weight: 1.0,
            ..PgifConfig::default()
        }
        .build()
        .unwrap();
        one_agent(&mut lib, [3.0, 1.0], [0.0, 0.0], 1);
        let v = running_at(&lib, 0, &[[3.0, 1.0], [5.0, 1.0]]);
        assert!((v[0] - 1.0).abs() < 1e-6 && v[0] > v[1], "{v:?}");
        assert!((v[1] as f64 - (-0.5f64 * (2.0f64 / 0.6).powi(2)).exp()).abs() < 1e-6);
        let mut paper = PgifConfig {
            weight: 1.0,
            ..PgifConfig::paper()
        }
        .build()
        .unwrap();
        one_agent(&mut paper, [3.0, 1.0], [0.0, 0.0], 1);
        assert_eq!(running_at(&paper, 0, &[[3.0, 1.0], [5.0, 1.0]]), vec![1.0, 1.0]);
    }

    #[test]
    fn blend_is_continuous_in_speed() {
        let mut cost = PgifConfig {
            weight: 1.0,
            ..PgifConfig::default()
        }
        .build()
        .unwrap();
        let at = |cost: &mut Pgif, speed: f32| {
            one_agent(cost, [0.0, 0.0], [speed, 0.0], 1);
            running_at(cost, 0, &[[0.8, 0.3]])[0]
        };
        let (a, b) = (at(&mut cost, 0.2 - 1e-4), at(&mut cost, 0.2 + 1e-4));
        assert!((a - b).abs() < 1e-3, "{a} vs {b}");
        let (c, d) = (at(&mut cost, 0.0), at(&mut cost, 1e-5));
        assert!((c - d).abs() < 1e-3, "{c} vs {d}");
    }

    #[test]
    fn sums_over_pedestrians_and_points_with_weight() {
        let mut cost = PgifConfig {
            weight: 10.0,
            ..PgifConfig::paper()
        }
        .build()
        .unwrap();
        let state = [0.0; 3];
        let current = [
            AgentState::new(1.0, 0.0, 0.0, 1.0),
            AgentState::new(0.0, 1.0, -1.0, 0.0),
        ];
        let agents = AgentPredictions::from_fn(&[0.1, 0.2], &current, |i, t| {
            let c = current[i];
            AgentState::new(
                c.position[0] + t as f32 * 0.5,
                c.position[1],
                c.velocity[0],
                c.velocity[1],
            )
        });
        cost.prepare(&SolveContext::new(0.0, &state).with_agents(&agents), 2)
            .unwrap();
        let xs = [0.3f32, 0.0, 0.0, 0.0];
        let mut acc = [0.0f32];
        let st = [xs[0], xs[1], 0.0];
        let us = [0.0, 0.0];
        for t in 0..2 {
            cost.running(t, &Batch::new(&st, 1), &Batch::new(&us, 1), &mut acc);
        }
        cost.finish(&mut acc);
        let mut hand = 0.0;
        for t in 0..2 {
            for i in 0..2 {
                let s = agents.at(i, t);
                let f = |a: [f32; 2]| [a[0] as f64, a[1] as f64];
                hand += reference([0.3, 0.0], f(s.position), f(s.velocity));
            }
        }
        assert!(
            (acc[0] as f64 - 10.0 * hand).abs() < 1e-4,
            "{} vs {}",
            acc[0],
            10.0 * hand
        );
    }

    #[test]
    fn modes_add_their_fields_times_their_weights() {
        let mut cost = PgifConfig {
            weight: 2.0,
            ..PgifConfig::paper()
        }
        .build()
        .unwrap();
        // One pedestrian, two modes: walking +x from the origin (weight 0.75) or walking -y
        // from (0, 1) (weight 0.25); a second pedestrian far away (two modes too, no field).
        let current = [
            AgentState::new(0.0, 0.0, 1.0, 0.0),
            AgentState::new(50.0, 50.0, 0.0, 1.0),
        ];
        let mut agents = AgentPredictions::new();
        agents.reset(&[0.1], &current);
        agents.set_modes(2);
        let (states, w) = agents.mode_mut(0, 1);
        states[0] = AgentState::new(0.0, 1.0, 0.0, -1.0);
        *w = 0.25;
        *agents.mode_mut(0, 0).1 = 0.75;
        cost.prepare(&SolveContext::new(0.0, &[0.0; 3]).with_agents(&agents), 1)
            .unwrap();
        let probe = [0.5, 0.2];
        let got = running_at(&cost, 0, &[probe])[0] as f64;
        // Ahead of mode 0: d_par 0.5, d_perp 0.2, s_par 1.7; mode 1 (heading -y): d_par 0.8,
        // d_perp 0.5 (its normal is +x), s_par 1.7.
        let g0 = (-0.5f64 * ((0.5f64 / 1.7).powi(2) + (0.2f64 / 0.6).powi(2))).exp();
        let g1 = (-0.5f64 * ((0.8f64 / 1.7).powi(2) + (0.5f64 / 0.6).powi(2))).exp();
        // The cost's weight (2) multiplies the weighted sum.
        let hand = 2.0 * (0.75 * g0 + 0.25 * g1);
        assert!((got - hand).abs() < 1e-5, "{got} vs {hand}");
        let p = [0.5f64, 0.2];
        let by_formula = 0.75 * reference(p, [0.0, 0.0], [1.0, 0.0]) + 0.25 * reference(p, [0.0, 1.0], [0.0, -1.0]);
        assert!((got - 2.0 * by_formula).abs() < 1e-5);
    }

    /// One walker at the origin heading +x at 1 m/s, predicted (standing in place) for
    /// `points` rollout points at 0.1 s, 0.2 s, ... after the solve time 0.
    fn walker_ahead(cost: &mut Pgif, points: usize) {
        let state = [0.0; 3];
        let current = [AgentState::new(0.0, 0.0, 1.0, 0.0)];
        let times: Vec<f32> = (1..=points).map(|t| 0.1 * t as f32).collect();
        let agents = AgentPredictions::from_fn(&times, &current, |_, _| current[0]);
        cost.prepare(&SolveContext::new(0.0, &state).with_agents(&agents), points)
            .unwrap();
    }

    #[test]
    fn discount_scales_point_t_by_discount_to_the_t() {
        let mut cost = PgifConfig {
            weight: 1.0,
            discount: 0.5,
            ..PgifConfig::paper()
        }
        .build()
        .unwrap();
        walker_ahead(&mut cost, 3);
        // Beside at one lateral sigma: exp(-0.5) at point 0, times 0.5 and 0.25 later.
        let beside = (-0.5f64).exp();
        for (t, hand) in [beside, 0.5 * beside, 0.25 * beside].into_iter().enumerate() {
            let got = running_at(&cost, t, &[[0.0, 0.6]])[0] as f64;
            assert!((got - hand).abs() < 1e-6, "point {t}: {got} vs {hand}");
        }
    }

    #[test]
    fn uncertainty_widens_the_spreads_and_keeps_the_mass() {
        let u = PredictionUncertainty {
            growth: 2.0,
            normalize: true,
        };
        // front 1.7, back 0.5, perp 0.6 widened by sigma_u = 0.8 (point 3, 0.4 s ahead).
        let ([f, b, p], a) = u.widen(1.7, 0.5, 0.6, 0.8);
        let (hf, hb, hp) = (3.53f64.sqrt(), 0.89f64.sqrt(), 1.0);
        assert!((f as f64 - hf).abs() < 1e-6 && (b as f64 - hb).abs() < 1e-6 && (p as f64 - hp).abs() < 1e-6);
        let ha = 2.2 / (hf + hb) * 0.6;
        assert!((a as f64 - ha).abs() < 1e-6, "{a} vs {ha}");
        let mut cost = PgifConfig {
            weight: 1.0,
            uncertainty: Some(u),
            ..PgifConfig::paper()
        }
        .build()
        .unwrap();
        walker_ahead(&mut cost, 4);
        // Point 3 is 0.4 s ahead: sigma_u = 0.8. Ahead at 1 m and beside at 1 m, by hand.
        let got = running_at(&cost, 3, &[[1.0, 0.0], [0.0, 1.0]]);
        let speed = 1.0f64 + 1e-6;
        let sigma_front = 1.2 + 0.5 * speed;
        let front = (sigma_front * sigma_front + 0.64).sqrt();
        // Mass factor: (s_front + s_back) / (s_front' + s_back') * sigma_perp / sigma_perp'.
        let amp = (sigma_front + 0.5) / (front + hb) * 0.6 / hp;
        let hand = [amp * (-0.5 / (front * front)).exp(), amp * (-0.5f64).exp()];
        for (g, h) in got.iter().zip(hand) {
            assert!((*g as f64 - h).abs() < 1e-5, "{got:?} vs {hand:?}");
        }
        // No look-ahead, no widening: point 0 of a solve at its own prediction time.
        let plain = u.widen(1.7, 0.5, 0.6, 0.0);
        assert_eq!(plain, ([1.7, 0.5, 0.6], 1.0));
        let peak_only = PredictionUncertainty { normalize: false, ..u };
        assert_eq!(peak_only.widen(1.7, 0.5, 0.6, 0.8).1, 1.0);
    }

    #[test]
    fn a_spread_carried_by_the_predictions_replaces_the_growth() {
        let with = |growth: f32, spread: Option<&[f32]>, uncertain: bool| {
            let mut cost = PgifConfig {
                weight: 1.0,
                uncertainty: uncertain.then_some(PredictionUncertainty {
                    growth,
                    normalize: true,
                }),
                ..PgifConfig::paper()
            }
            .build()
            .unwrap();
            let current = [AgentState::new(0.0, 0.0, 1.0, 0.0)];
            let times: Vec<f32> = (1..=4).map(|t| 0.1 * t as f32).collect();
            let mut agents = AgentPredictions::from_fn(&times, &current, |_, _| current[0]);
            if let Some(s) = spread {
                agents.set_spread(s);
            }
            cost.prepare(&SolveContext::new(0.0, &[0.0; 3]).with_agents(&agents), 4)
                .unwrap();
            running_at(&cost, 3, &[[1.0, 0.0], [0.0, 1.0]])
        };
        // Growth 2 m/s at 0.4 s ahead is sigma_u = 0.8: the same as a carried spread of 0.8.
        let grown = with(2.0, None, true);
        let carried = with(0.0, Some(&[0.1, 0.2, 0.3, 0.8]), true);
        for (g, c) in grown.iter().zip(&carried) {
            assert!((g - c).abs() < 1e-6, "{grown:?} vs {carried:?}");
        }
        assert_ne!(with(0.0, Some(&[0.1, 0.2, 0.3, 0.5]), true), grown);
        // Without the uncertainty option the published field ignores the spread.
        assert_eq!(with(0.0, Some(&[0.1, 0.2, 0.3, 0.8]), false), with(0.0, None, false));
    }

    /// Probes over a 30 m square, `n` of them (not a multiple of the lane block).
    fn spread_probes(n: usize) -> Vec<[f32; 2]> {
        (0..n)
            .map(|i| [(i * 7 % 31) as f32 - 15.0, (i * 13 % 29) as f32 - 14.0])
            .collect()
    }

    /// The paper's field of a near and a far pedestrian (as one_agent, two of them).
    fn near_and_far(cost: &mut Pgif) {
        let current = [
            AgentState::new(0.5, 0.2, 1.0, 0.3),
            AgentState::new(60.0, -40.0, 0.0, 1.2),
        ];
        let agents = AgentPredictions::from_fn(&[0.0], &current, |i, _| current[i]);
        cost.prepare(&SolveContext::new(0.0, &[0.0; 3]).with_agents(&agents), 1)
            .unwrap();
    }

    #[test]
    fn skipping_underflowed_blocks_keeps_the_sums_bits() {
        let mut cost = PgifConfig::paper().build().unwrap();
        near_and_far(&mut cost);
        let probes = spread_probes(37);
        let got = running_at(&cost, 0, &probes);
        // Every term added in order, rollout by rollout, zeros included.
        for (g, p) in got.iter().zip(&probes) {
            let mut sum = 0.0f32;
            for f in &cost.fields {
                sum += Pgif::value(f, p[0], p[1]);
            }
            assert_eq!(g.to_bits(), (sum * cost.config.weight).to_bits(), "at {p:?}");
        }
        // The far pedestrian's blocks were all beyond the underflow, the near one's not.
        let exponents = |f: &Field| probes.iter().map(|p| Pgif::exponent(f, p[0], p[1])).collect::<Vec<_>>();
        assert!(exponents(&cost.fields[1]).iter().all(|&e| e < EXP_ZERO_BELOW));
        assert!(exponents(&cost.fields[0]).iter().any(|&e| e >= EXP_ZERO_BELOW));
    }

    #[test]
    fn the_fast_exponential_is_within_its_bound_of_the_standard_field() {
        let fast_config = PgifConfig {
            weight: 1.0,
            exponential: Exponential::Fast,
            ..PgifConfig::default()
        };
        for standing in [PgifConfig::paper().standing, PgifConfig::default().standing] {
            let mut standard = PgifConfig {
                standing,
                exponential: Exponential::Standard,
                ..fast_config
            }
            .build()
            .unwrap();
            let mut fast = PgifConfig {
                standing,
                ..fast_config
            }
            .build()
            .unwrap();
            // A walker and a slow one (blended with the isotropic field by default).
            for v in [[1.0, 0.3], [0.05, 0.0]] {
                one_agent(&mut standard, [0.5, 0.2], v, 1);
                one_agent(&mut fast, [0.5, 0.2], v, 1);
                let probes = spread_probes(200);
                let (s, f) = (running_at(&standard, 0, &probes), running_at(&fast, 0, &probes));
                assert_ne!(s, f, "other bits");
                for (s, f) in s.iter().zip(&f) {
                    assert!((s - f).abs() <= 5e-6 * s, "{f} vs {s}");
                }
            }
        }
        let parsed: PgifConfig = toml::from_str("exponential = \"fast\"").unwrap();
        assert_eq!(parsed.exponential, Exponential::Fast);
        assert!(toml::to_string(&parsed).unwrap().contains("exponential = \"fast\""));
        assert!(!toml::to_string(&PgifConfig::paper()).unwrap().contains("exponential"));
        assert_eq!(PgifConfig::paper().exponential, Exponential::Standard);
    }

    #[test]
    fn published_options_leave_the_field_unchanged() {
        let mut cost = PgifConfig {
            weight: 1.0,
            ..PgifConfig::paper()
        }
        .build()
        .unwrap();
        walker_ahead(&mut cost, 3);
        let far = running_at(&cost, 2, &[[1.0, 0.0]])[0] as f64;
        assert!((far - reference([1.0, 0.0], [0.0, 0.0], [1.0, 0.0])).abs() < 1e-6);
    }

    #[test]
    fn short_predictions_and_bad_parameters_are_errors() {
        let mut cost = PgifConfig::paper().build().unwrap();
        let state = [0.0; 3];
        let agents = AgentPredictions::from_fn(&[0.1], &[AgentState::default()], |_, _| AgentState::default());
        assert!(
            cost.prepare(&SolveContext::new(0.0, &state).with_agents(&agents), 2)
                .is_err()
        );
        assert_eq!(
            PgifConfig {
                weight: f32::NAN,
                ..PgifConfig::paper()
            }
            .build()
            .unwrap_err()
            .field(),
            Some("pgif.weight")
        );
        assert_eq!(
            PgifConfig {
                sigma_perp: 0.0,
                ..PgifConfig::paper()
            }
            .build()
            .unwrap_err()
            .field(),
            Some("pgif.sigma_perp")
        );
        for discount in [0.0, 1.5, f32::NAN] {
            assert_eq!(
                PgifConfig {
                    discount,
                    ..PgifConfig::paper()
                }
                .build()
                .unwrap_err()
                .field(),
                Some("pgif.discount")
            );
        }
        assert_eq!(
            PgifConfig {
                uncertainty: Some(PredictionUncertainty {
                    growth: -0.1,
                    normalize: true
                }),
                ..PgifConfig::paper()
            }
            .build()
            .unwrap_err()
            .field(),
            Some("pgif.uncertainty.growth")
        );
    }
}
