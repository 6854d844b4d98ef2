//! The paper's unicycle with semi-implicit Euler integration.

use mppi::gpu::GpuForm;
use mppi::{Batch, BatchMut, ConfigError, Dynamics, DynamicsSpec, WgslCode, math};
use serde::{Deserialize, Serialize};

/// Unicycle: state (x, y, psi), controls (v, omega). Semi-implicit Euler, heading first:
/// `psi' = psi + omega dt`, `x' = x + v cos(psi') dt`, `y' = y + v sin(psi') dt`
/// (the paper's equations for psi, x and y).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Unicycle;

impl Dynamics for Unicycle {
    fn name(&self) -> &str {
        "unicycle"
    }

    fn state_dim(&self) -> usize {
        3
    }

    fn control_dim(&self) -> usize {
        2
    }

    fn step(&self, state: &mut BatchMut<'_>, control: &Batch<'_>, dt: f32) {
        let [x, y, psi] = state.columns_mut();
        let [v, omega] = control.columns();
        mppi::math::vectorized(
            #[inline(always)]
            || {
                for ((((x, y), psi), v), omega) in x.iter_mut().zip(y.iter_mut()).zip(psi.iter_mut()).zip(v).zip(omega)
                {
                    *psi += omega * dt;
                    let (s, c) = math::sincos(*psi);
                    *x += v * c * dt;
                    *y += v * s * dt;
                }
            },
        );
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for Unicycle {
    fn code(&self) -> WgslCode {
        WgslCode::new("unicycle", include_str!("unicycle.wgsl"))
    }
}

#[typetag::serde(name = "unicycle")]
impl DynamicsSpec for Unicycle {
    fn build(&self) -> Result<Box<dyn Dynamics>, ConfigError> {
        Ok(Box::new(*self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mppi::step_single;

    #[test]
    fn heading_is_updated_before_position() {
        let mut s = [1.0, 2.0, 0.3];
        step_single(&Unicycle, &mut s, &[1.5, 0.8], 0.1);
        let psi = 0.3f64 + 0.8 * 0.1;
        assert!((s[2] as f64 - psi).abs() < 1e-7);
        assert!((s[0] as f64 - (1.0 + 1.5 * psi.cos() * 0.1)).abs() < 1e-6);
        assert!((s[1] as f64 - (2.0 + 1.5 * psi.sin() * 0.1)).abs() < 1e-6);
    }

    #[test]
    fn constant_controls_trace_a_circle() {
        // v = 1, omega = 1: radius 1; after 2 pi s of tiny steps the robot is back home.
        let mut s = [0.0, 0.0, 0.0];
        let n = 6283;
        for _ in 0..n {
            step_single(&Unicycle, &mut s, &[1.0, 1.0], 0.001);
        }
        assert!(s[0].abs() < 5e-3 && s[1].abs() < 5e-3, "{s:?}");
    }
}
