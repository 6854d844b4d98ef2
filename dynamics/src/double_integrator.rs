//! A planar point mass driven by its acceleration.

use mppi::gpu::GpuForm;
use mppi::{Batch, BatchMut, ConfigError, Dynamics, DynamicsSpec, WgslCode};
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
        let [x, y, vx, vy] = state.columns_mut();
        let [ax, ay] = control.columns();
        mppi::math::vectorized(
            #[inline(always)]
            || {
                for ((p, v), a) in x.iter_mut().zip(vx.iter_mut()).zip(ax) {
                    *v += a * dt;
                    *p += *v * dt;
                }
                for ((p, v), a) in y.iter_mut().zip(vy.iter_mut()).zip(ay) {
                    *v += a * dt;
                    *p += *v * dt;
                }
            },
        );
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
