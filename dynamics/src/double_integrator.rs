//! A planar point mass driven by its acceleration.

use mppi::gpu::GpuForm;
use mppi::problem::{RealDynamics, step_lanes};
use mppi::{Batch, BatchMut, ConfigError, Dynamics, DynamicsSpec, Real, WgslCode};
use serde::{Deserialize, Serialize};

/// Double integrator in the plane: state (x, y, vx, vy), controls (ax, ay). Semi-implicit
/// Euler: `v' = v + a dt`, `p' = p + v' dt`.
///
/// ```
/// use mppi::step_single;
/// use mppi_dynamics::DoubleIntegrator;
/// let mut x = [0.0, 0.0, 1.0, 0.0];
/// step_single(&DoubleIntegrator, &mut x, &[0.0, 2.0], 0.5);
/// assert_eq!(x, [0.5, 0.5, 1.0, 1.0]);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DoubleIntegrator;

/// [`DoubleIntegrator`]'s equations over [`Real`], stepped [`mppi::math::LANES`] rollouts at a
/// time by [`step_lanes`] (the model's `Dynamics::step`).
struct Equations;

impl RealDynamics for Equations {
    fn name(&self) -> &str {
        "double_integrator"
    }

    fn state_dim(&self) -> usize {
        4
    }

    fn control_dim(&self) -> usize {
        2
    }

    #[inline(always)]
    fn step<R: Real>(&self, s: &mut [R], u: &[R], dt: R) {
        s[2] += u[0] * dt;
        s[0] += s[2] * dt;
        s[3] += u[1] * dt;
        s[1] += s[3] * dt;
    }
}

impl Dynamics for DoubleIntegrator {
    fn name(&self) -> &str {
        "double_integrator"
    }

    fn state_dim(&self) -> usize {
        4
    }

    fn control_dim(&self) -> usize {
        2
    }

    fn step(&self, state: &mut BatchMut<'_>, control: &Batch<'_>, dt: f32) {
        step_lanes(&Equations, state, control, dt);
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for DoubleIntegrator {
    fn code(&self) -> WgslCode {
        WgslCode::new("double_integrator", include_str!("double_integrator.wgsl"))
    }
}

#[typetag::serde(name = "double_integrator")]
impl DynamicsSpec for DoubleIntegrator {
    fn build(&self) -> Result<Box<dyn Dynamics>, ConfigError> {
        crate::validated(self)
    }
}
