//! A model whose state also carries the control applied last, for control-rate costs.

use mppi::{Batch, BatchMut, ConfigError, Dynamics, DynamicsSpec, WgslCode};
use serde::{Deserialize, Serialize};

/// Wraps a model so that its state ends with the control applied last: state `(x, u_prev)`
/// of `nx + nu` components, the same controls. Each step advances `x` with the wrapped model
/// and stores the control in `u_prev`, which is what `mppi_costs::ControlRate` compares the
/// next control with. The state a solve starts from ends with the command applied last.
///
/// The WGSL twin calls the wrapped model's step on the whole state, so that step must leave
/// the components beyond its own untouched (every built-in model's does: it starts from a
/// copy of `x`).
///
/// ```
/// use mppi::dynamics::step_single;
/// use mppi_dynamics::{DoubleIntegrator, WithLastControl};
/// let model = WithLastControl::new(DoubleIntegrator);
/// let mut x = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
/// step_single(&model, &mut x, &[0.0, 2.0], 0.5);
/// assert_eq!(x, [0.5, 0.5, 1.0, 1.0, 0.0, 2.0]);
/// ```
pub struct WithLastControl {
    inner: Box<dyn Dynamics>,
    name: String,
}

impl WithLastControl {
    /// `model` with the last control appended to its state.
    pub fn new(model: impl Dynamics + 'static) -> Self {
        Self::from_boxed(Box::new(model))
    }

    /// A boxed `model` with the last control appended to its state.
    pub fn from_boxed(model: Box<dyn Dynamics>) -> Self {
        let name = format!("{} with last control", model.name());
        Self { inner: model, name }
    }
}

impl Dynamics for WithLastControl {
    fn name(&self) -> &str {
        &self.name
    }

    fn validate(&self) -> Result<(), ConfigError> {
        self.inner.validate()
    }

    fn state_dim(&self) -> usize {
        self.inner.state_dim() + self.inner.control_dim()
    }

    fn control_dim(&self) -> usize {
        self.inner.control_dim()
    }

    fn step(&self, state: &mut BatchMut<'_>, control: &Batch<'_>, dt: f32) {
        let (n, nx) = (state.len(), self.inner.state_dim());
        // Structure of arrays: the wrapped state is the first nx columns, then the controls.
        let (inner, last) = state.as_mut_slice().split_at_mut(nx * n);
        self.inner.step(&mut BatchMut::new(inner, n), control, dt);
        last.copy_from_slice(control.as_slice());
    }

    fn wgsl(&self) -> Option<WgslCode> {
        let inner = self.inner.wgsl()?;
        let prefix = format!("with_last_control_{}", inner.prefix);
        let source = format!(
            "fn {prefix}_step(base: u32, x: State, u: Control, dt: f32) -> State {{\n\
             \x20   var next = {inner}_step(base, x, u, dt);\n\
             \x20   var v = u;\n\
             \x20   for (var j = 0u; j < NU; j++) {{\n\
             \x20       next[NX - NU + j] = v[j];\n\
             \x20   }}\n\
             \x20   return next;\n}}\n",
            inner = inner.prefix
        );
        Some(WgslCode {
            prefix: prefix.into(),
            source: source.into(),
            requires: vec![inner],
        })
    }

    fn write_wgsl_data(&self, data: &mut Vec<f32>) {
        self.inner.write_wgsl_data(data);
    }
}

/// Spec of [`WithLastControl`]: `kind = "with_last_control"`, `model = { kind = ... }`.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WithLastControlSpec {
    /// The wrapped model.
    pub model: Box<dyn DynamicsSpec>,
}

#[typetag::serde(name = "with_last_control")]
impl DynamicsSpec for WithLastControlSpec {
    fn build(&self) -> Result<Box<dyn Dynamics>, ConfigError> {
        Ok(Box::new(WithLastControl::from_boxed(self.model.build()?)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Pendulum;

    #[test]
    fn wraps_dimensions_checks_and_specs() {
        let model = WithLastControl::new(Pendulum::default());
        assert_eq!((model.state_dim(), model.control_dim()), (3, 1));
        let bad = WithLastControl::new(Pendulum {
            mass: 0.0,
            ..Pendulum::default()
        });
        assert_eq!(bad.validate().unwrap_err().field(), Some("pendulum.mass"));
        let spec: Box<dyn DynamicsSpec> =
            serde_json::from_str(r#"{"kind": "with_last_control", "model": {"kind": "cart_pole"}}"#).unwrap();
        let built = spec.build().unwrap();
        assert_eq!((built.name(), built.state_dim()), ("cart_pole with last control", 5));
        let spec: Box<dyn DynamicsSpec> =
            serde_json::from_str(r#"{"kind": "with_last_control", "model": {"kind": "pendulum", "mass": -1}}"#)
                .unwrap();
        assert_eq!(spec.build().err().unwrap().field(), Some("pendulum.mass"));
    }
}
