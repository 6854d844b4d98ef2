//! A model whose state also carries the control applied last and its change, for parts that
//! read them from the state.

use mppi::gpu::GpuForm;
use mppi::{Batch, BatchMut, ConfigError, Dynamics, DynamicsSpec, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

/// Wraps a model so that its state ends with the control applied last and its change from
/// the one before: state `(x, u_last, du)` of `nx + 2 nu` components, the same controls. A
/// step under `u` advances `x` with the wrapped model, sets `du = u - u_last` and then
/// `u_last = u`. A solve starts from the state, the command applied last, and zeros (or the
/// last change). A cost of the change needs no wrapper: `mppi_costs::ControlRate` reads it
/// from the rollout (`mppi::Batch::previous`); this one is for parts (or a log) that want the
/// control as state.
///
/// The WGSL twin calls the wrapped model's step on the whole state, so that step must leave
/// the components beyond its own untouched (every built-in model's does: it starts from a
/// copy of `x`).
///
/// ```
/// use mppi::step_single;
/// use mppi_dynamics::{DoubleIntegrator, WithControlChange};
/// let model = WithControlChange::new(DoubleIntegrator);
/// // At (0, 0) moving at (1, 0), the last command (0.5, 0), no change yet.
/// let mut x = [0.0, 0.0, 1.0, 0.0, 0.5, 0.0, 0.0, 0.0];
/// step_single(&model, &mut x, &[0.0, 2.0], 0.5);
/// assert_eq!(x, [0.5, 0.5, 1.0, 1.0, 0.0, 2.0, -0.5, 2.0]);
/// ```
pub struct WithControlChange {
    inner: Box<dyn Dynamics>,
    name: String,
}

impl WithControlChange {
    /// `model` with the last control and its change appended to its state.
    pub fn new(model: impl Dynamics + 'static) -> Self {
        Self::from_boxed(Box::new(model))
    }

    /// A boxed `model` with the last control and its change appended to its state.
    pub fn from_boxed(model: Box<dyn Dynamics>) -> Self {
        let name = format!("{} with control change", model.name());
        Self { inner: model, name }
    }
}

impl Dynamics for WithControlChange {
    fn name(&self) -> &str {
        &self.name
    }

    fn validate(&self) -> Result<(), ConfigError> {
        self.inner.validate()
    }

    fn state_dim(&self) -> usize {
        self.inner.state_dim() + 2 * self.inner.control_dim()
    }

    fn control_dim(&self) -> usize {
        self.inner.control_dim()
    }

    fn step(&self, state: &mut BatchMut<'_>, control: &Batch<'_>, dt: f32) {
        let (n, nx) = (state.len(), self.inner.state_dim());
        // Structure of arrays: the wrapped state is the first nx columns, then the last
        // controls, then their changes.
        let (inner, tail) = state.as_mut_slice().split_at_mut(nx * n);
        self.inner.step(&mut BatchMut::new(inner, n), control, dt);
        let (last, change) = tail.split_at_mut(control.as_slice().len());
        for ((l, c), &u) in last.iter_mut().zip(change).zip(control.as_slice()) {
            *c = u - *l;
            *l = u;
        }
    }

    /// The wrapped model's GPU form, wrapped; none where it has none.
    fn gpu(&self) -> Option<&dyn GpuForm> {
        self.inner.gpu().map(|_| self as &dyn GpuForm)
    }
}

impl GpuForm for WithControlChange {
    fn code(&self) -> WgslCode {
        let inner = self
            .inner
            .gpu()
            .expect("gpu() is Some only where the wrapped model has a form")
            .code();
        let prefix = format!("with_control_change_{}", inner.prefix);
        let source = format!(
            "fn {prefix}_step(base: u32, x: State, u: Control, dt: f32) -> State {{\n\
             \x20   var next = {inner}_step(base, x, u, dt);\n\
             \x20   var s = x;\n\
             \x20   var v = u;\n\
             \x20   for (var j = 0u; j < NU; j++) {{\n\
             \x20       next[NX - NU + j] = v[j] - s[NX - 2u * NU + j];\n\
             \x20       next[NX - 2u * NU + j] = v[j];\n\
             \x20   }}\n\
             \x20   return next;\n}}\n",
            inner = inner.prefix
        );
        WgslCode {
            prefix: prefix.into(),
            source: source.into(),
            requires: vec![inner],
            records: Vec::new(),
        }
    }

    fn write_data(&self, data: &mut WgslData) {
        if let Some(inner) = self.inner.gpu() {
            inner.write_data(data);
        }
    }
}

/// Spec of [`WithControlChange`]: `kind = "with_control_change"`, `model = { kind = ... }`.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WithControlChangeSpec {
    /// The wrapped model.
    pub model: Box<dyn DynamicsSpec>,
}

#[typetag::serde(name = "with_control_change")]
impl DynamicsSpec for WithControlChangeSpec {
    fn build(&self) -> Result<Box<dyn Dynamics>, ConfigError> {
        Ok(Box::new(WithControlChange::from_boxed(self.model.build()?)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Pendulum;

    #[test]
    fn wraps_dimensions_checks_and_specs() {
        let model = WithControlChange::new(Pendulum::default());
        assert_eq!((model.state_dim(), model.control_dim()), (4, 1));
        let bad = WithControlChange::new(Pendulum {
            mass: 0.0,
            ..Pendulum::default()
        });
        assert_eq!(bad.validate().unwrap_err().field(), Some("pendulum.mass"));
        let spec: Box<dyn DynamicsSpec> =
            serde_json::from_str(r#"{"kind": "with_control_change", "model": {"kind": "cart_pole"}}"#).unwrap();
        let built = spec.build().unwrap();
        assert_eq!((built.name(), built.state_dim()), ("cart_pole with control change", 6));
        let spec: Box<dyn DynamicsSpec> =
            serde_json::from_str(r#"{"kind": "with_control_change", "model": {"kind": "pendulum", "mass": -1}}"#)
                .unwrap();
        assert_eq!(spec.build().err().unwrap().field(), Some("pendulum.mass"));
    }
}
