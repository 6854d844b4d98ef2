//! Adaptive human-cost weight: the paper's first remedy for conservatism, "reducing
//! `w_human` when no feasible low-cost rollout exists".
//!
//! The rule needs the solve's outcome, which a cost term never sees (it costs chunks of
//! rollouts, not the whole batch), so it lives in the episode loop: the human term is wrapped
//! in [`ScaledCost`], whose factor the loop changes between solves through the term's
//! [`mppi::Handle`] ([`ScaledTerm`]). After each solve, with `H` the human term of the
//! lowest-cost rollout at the base weight (its reported term divided by the current scale `s`):
//!
//! - `H > threshold` (even the best plan found pays more than the threshold for people):
//!   `s <- max(min_scale, factor * s)`;
//! - otherwise `s <- min(1, s / factor)`,
//!
//! and the next solve runs with weight `s * w_human`. The scale starts at 1 in every episode.

use std::any::Any;

use mppi::error::{ConfigError, ensure, ensure_non_negative, ensure_positive};
use mppi::gpu::{GpuForm, WgslRecord};
use mppi::{
    Backend, Batch, Controller, Cost, DeviceData, Handle, Problem, SolveContext, SolveError, WgslCode, WgslData,
};
use mppi_costs::{AgentClearance, Pgif};
use serde::{Deserialize, Serialize};

/// The adaptive-weight rule's parameters (see the module docs for the formula).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveWeight {
    /// Name of the scaled cost term (its `Cost::name`, e.g. `pgif`).
    #[serde(default = "default_term")]
    pub term: Term,
    /// Human cost of the best rollout, at the base weight, above which the weight is lowered.
    pub threshold: f32,
    /// Multiplicative step of the scale, in (0, 1).
    pub factor: f32,
    /// Smallest scale, in (0, 1].
    pub min_scale: f32,
}

/// The term an [`AdaptiveWeight`] scales.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Term {
    /// The PGIF field.
    Pgif,
    /// The vanilla baseline's clearance from the pedestrians' current positions.
    AgentClearance,
}

impl Term {
    /// The term's `Cost::name`.
    pub fn cost_name(self) -> &'static str {
        match self {
            Term::Pgif => "pgif",
            Term::AgentClearance => "agent_clearance",
        }
    }
}

fn default_term() -> Term {
    Term::Pgif
}

impl AdaptiveWeight {
    /// Checks the parameters; errors name the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        ensure_positive("adaptive_weight.threshold", self.threshold)?;
        ensure(
            self.factor > 0.0 && self.factor < 1.0,
            "adaptive_weight.factor",
            self.factor,
            "must be in (0, 1)",
        )?;
        ensure(
            self.min_scale > 0.0 && self.min_scale <= 1.0,
            "adaptive_weight.min_scale",
            self.min_scale,
            "must be in (0, 1]",
        )
    }

    /// The next scale after a solve at scale `scale` whose best rollout paid `human` for the
    /// scaled term (at that scale).
    pub fn next_scale(&self, scale: f32, human: f32) -> f32 {
        if human / scale > self.threshold {
            (self.factor * scale).max(self.min_scale)
        } else {
            (scale / self.factor).min(1.0)
        }
    }
}

/// After a solve: returns the scale that solve used and sets the next one by `rule` from the
/// best rollout's term (`None`, and nothing changes, with fixed weights).
pub fn adapt<B: Backend>(
    rule: Option<&AdaptiveWeight>,
    scaled: Option<&ScaledTerm>,
    controller: &mut Controller<B>,
) -> Result<Option<f32>, ConfigError> {
    let (Some(rule), Some(term)) = (rule, scaled) else {
        return Ok(None);
    };
    let used = term.scale(controller)?;
    let human = controller.report().best_terms[term.index()];
    term.set_scale(controller, rule.next_scale(used, human))?;
    Ok(Some(used))
}

/// The handle to the scaled human term of a problem, for either built-in human term.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScaledTerm {
    /// A scaled PGIF term.
    Pgif(Handle<ScaledCost<Pgif>>),
    /// A scaled clearance term (the vanilla baseline's).
    AgentClearance(Handle<ScaledCost<AgentClearance>>),
}

impl ScaledTerm {
    /// Adds `cost`, the built `term`, to `problem` wrapped in a [`ScaledCost`] at scale 1; an
    /// error naming the field when `cost` is not that built-in term.
    pub fn add(problem: &mut Problem, term: Term, cost: Box<dyn Cost>) -> Result<Self, ConfigError> {
        let cost: Box<dyn Any> = cost;
        let added = match term {
            Term::Pgif => cost
                .downcast()
                .map(|c| Self::Pgif(problem.add_cost(ScaledCost::new(*c, 1.0)))),
            Term::AgentClearance => cost
                .downcast()
                .map(|c| Self::AgentClearance(problem.add_cost(ScaledCost::new(*c, 1.0)))),
        };
        added.map_err(|_| {
            ConfigError::invalid(
                "adaptive_weight.term",
                term.cost_name(),
                "names a term that is not the built-in one of that name",
            )
        })
    }

    /// The term's index among the problem's costs (as in `SolveReport::best_terms`).
    pub fn index(&self) -> usize {
        match self {
            Self::Pgif(h) => h.cost_index(),
            Self::AgentClearance(h) => h.cost_index(),
        }
        .expect("a scaled term is a cost")
    }

    /// The current scale.
    pub fn scale<B: Backend>(&self, controller: &Controller<B>) -> Result<f32, ConfigError> {
        Ok(match *self {
            Self::Pgif(h) => controller.part(h)?.scale,
            Self::AgentClearance(h) => controller.part(h)?.scale,
        })
    }

    /// Sets the scale the next solve uses.
    pub fn set_scale<B: Backend>(&self, controller: &mut Controller<B>, scale: f32) -> Result<(), ConfigError> {
        match *self {
            Self::Pgif(h) => controller.update_part(h, |c| c.scale = scale),
            Self::AgentClearance(h) => controller.update_part(h, |c| c.scale = scale),
        }
    }
}

/// A cost term whose finished cost is multiplied by `scale`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaledCost<C> {
    /// The wrapped term.
    pub inner: C,
    /// The factor of its finished cost (finite, non-negative).
    pub scale: f32,
}

impl<C: Cost> ScaledCost<C> {
    /// Wraps `inner`, scaled by `scale`.
    pub fn new(inner: C, scale: f32) -> Self {
        Self { inner, scale }
    }
}

impl<C: Cost> Cost for ScaledCost<C> {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn validate(&self) -> Result<(), ConfigError> {
        ensure_non_negative("adaptive_weight.scale", self.scale)?;
        self.inner.validate()
    }

    fn check_dims(&self, state_dim: usize, control_dim: usize) -> Result<(), ConfigError> {
        self.inner.check_dims(state_dim, control_dim)
    }

    fn prepare(&mut self, ctx: &SolveContext<'_>, points: usize) -> Result<(), SolveError> {
        self.inner.prepare(ctx, points)
    }

    fn initial(&self) -> f32 {
        self.inner.initial()
    }

    fn running(&self, point: usize, state: &Batch<'_>, control: &Batch<'_>, acc: &mut [f32]) {
        self.inner.running(point, state, control, acc);
    }

    fn terminal(&self, state: &Batch<'_>, acc: &mut [f32]) {
        self.inner.terminal(state, acc);
    }

    fn finish(&self, acc: &mut [f32]) {
        self.inner.finish(acc);
        acc.iter_mut().for_each(|a| *a *= self.scale);
    }

    /// The wrapped term's GPU form, wrapped; none where it has none.
    fn gpu(&self) -> Option<&dyn GpuForm> {
        self.inner.gpu().map(|_| self as &dyn GpuForm)
    }
}

impl<C: Cost> GpuForm for ScaledCost<C> {
    /// The wrapped term's WGSL behind a generated wrapper that multiplies its finished value
    /// by the scale, a `CostScale` record before the wrapped term's data.
    fn code(&self) -> WgslCode {
        let inner = self
            .inner
            .gpu()
            .expect("gpu() is Some only where the wrapped term has a form")
            .code();
        let p = inner.prefix.clone();
        let prefix = format!("scaled_{p}");
        let source = format!(
            "// ScaledCost around `{p}`: data = a CostScale, then the wrapped term's data.\n\
             fn {prefix}_initial(base: u32) -> f32 {{\n    return {p}_initial(base + CostScale_WORDS);\n}}\n\
             fn {prefix}_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {{\n    \
             return {p}_running(base + CostScale_WORDS, point, x, u, acc);\n}}\n\
             fn {prefix}_terminal(base: u32, x: State, acc: f32) -> f32 {{\n    \
             return {p}_terminal(base + CostScale_WORDS, x, acc);\n}}\n\
             fn {prefix}_finish(base: u32, acc: f32) -> f32 {{\n    \
             return {p}_finish(base + CostScale_WORDS, acc) * CostScale_load(base).scale;\n}}\n"
        );
        WgslCode {
            prefix: prefix.into(),
            source: source.into(),
            requires: vec![inner],
            records: vec![<CostScale as WgslRecord>::LAYOUT],
        }
    }

    fn write_data(&self, data: &mut WgslData) {
        data.push(CostScale { scale: self.scale });
        if let Some(inner) = self.inner.gpu() {
            inner.write_data(data);
        }
    }

    fn device_data(&self) -> Option<&DeviceData> {
        self.inner.gpu().and_then(|g| g.device_data())
    }
}

mppi::wgsl_record! {
    /// What a scaled cost's WGSL wrapper reads before the wrapped term's data.
    struct CostScale {
        scale: f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rule() -> AdaptiveWeight {
        AdaptiveWeight {
            term: Term::Pgif,
            threshold: 1000.0,
            factor: 0.5,
            min_scale: 0.1,
        }
    }

    #[test]
    fn scale_falls_while_the_best_plan_is_costly_and_recovers_after() {
        let r = rule();
        // At scale 1 the best rollout pays 5000 > 1000: halve.
        assert_eq!(r.next_scale(1.0, 5000.0), 0.5);
        // At scale 0.5 it pays 400, i.e. 800 at the base weight: below, so double back.
        assert_eq!(r.next_scale(0.5, 400.0), 1.0);
        // At scale 0.25 it pays 400, i.e. 1600 at the base weight: halve to 0.125.
        assert_eq!(r.next_scale(0.25, 400.0), 0.125);
        // Bounded by min_scale and by 1.
        assert_eq!(r.next_scale(0.125, 1e9), 0.1);
        assert_eq!(r.next_scale(1.0, 0.0), 1.0);
    }

    #[test]
    fn scaled_cost_multiplies_the_finished_term() {
        let inner = mppi::FnCost::new("human", |x: &[f32], _u: &[f32], _t| x[0]);
        let mut cost = ScaledCost::new(inner, 0.25);
        let mut acc = [cost.initial(); 2];
        let states = [2.0f32, 4.0, 0.0, 0.0];
        let controls = [0.0f32; 2];
        cost.running(0, &Batch::new(&states, 2), &Batch::new(&controls, 2), &mut acc);
        cost.finish(&mut acc);
        assert_eq!(acc, [0.5, 1.0]);
        cost.scale = 2.0;
        let mut acc = [0.0, 0.0];
        cost.running(0, &Batch::new(&states, 2), &Batch::new(&controls, 2), &mut acc);
        cost.finish(&mut acc);
        assert_eq!(acc, [4.0, 8.0]);
        assert_eq!(cost.name(), "human");
    }

    #[test]
    fn bad_parameters_name_the_field() {
        let field = |w: AdaptiveWeight| w.validate().unwrap_err().field().map(str::to_owned);
        assert_eq!(
            field(AdaptiveWeight { factor: 1.0, ..rule() }).as_deref(),
            Some("adaptive_weight.factor")
        );
        assert_eq!(
            field(AdaptiveWeight {
                threshold: -1.0,
                ..rule()
            })
            .as_deref(),
            Some("adaptive_weight.threshold")
        );
        assert_eq!(
            field(AdaptiveWeight {
                min_scale: 0.0,
                ..rule()
            })
            .as_deref(),
            Some("adaptive_weight.min_scale")
        );
        assert!(rule().validate().is_ok());
    }
}
