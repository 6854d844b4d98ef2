//! A kinematic bicycle (car-like robot), integrated at the rear axle.

use mppi::error::ensure_positive;
use mppi::gpu::GpuForm;
use mppi::problem::{RealDynamics, step_lanes};
use mppi::{Batch, BatchMut, ConfigError, Dynamics, DynamicsSpec, Real, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

/// Kinematic bicycle: state (x, y, psi, v), controls (acceleration a, steering angle delta).
/// Semi-implicit Euler: `v' = v + a dt`, `psi' = psi + v' tan(delta) / L dt`,
/// `x' = x + v' cos(psi') dt`, `y' = y + v' sin(psi') dt`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KinematicBicycle {
    /// Distance between the axles L (m).
    pub wheelbase: f32,
}

impl KinematicBicycle {
    /// A bicycle with wheelbase `wheelbase` metres; it must be finite and positive.
    pub fn new(wheelbase: f32) -> Result<Self, ConfigError> {
        let model = Self { wheelbase };
        model.validate()?;
        Ok(model)
    }
}

/// [`KinematicBicycle`]'s equations over [`Real`], stepped [`mppi::math::LANES`] rollouts at a
/// time by [`step_lanes`] (the model's `Dynamics::step`).
struct Equations {
    /// One over the wheelbase (1/m).
    inv_wheelbase: f32,
}

impl RealDynamics for Equations {
    fn name(&self) -> &str {
        "kinematic_bicycle"
    }

    fn state_dim(&self) -> usize {
        4
    }

    fn control_dim(&self) -> usize {
        2
    }

    #[inline(always)]
    fn step<R: Real>(&self, s: &mut [R], u: &[R], dt: R) {
        s[3] += u[0] * dt;
        let (sd, cd) = u[1].sin_cos();
        s[2] += s[3] * (sd / cd) * self.inv_wheelbase * dt;
        let (sin, cos) = s[2].sin_cos();
        s[0] += s[3] * cos * dt;
        s[1] += s[3] * sin * dt;
    }
}

impl Dynamics for KinematicBicycle {
    fn name(&self) -> &str {
        "kinematic_bicycle"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        ensure_positive("kinematic_bicycle.wheelbase", self.wheelbase)
    }

    fn state_dim(&self) -> usize {
        4
    }

    fn control_dim(&self) -> usize {
        2
    }

    fn step(&self, state: &mut BatchMut<'_>, control: &Batch<'_>, dt: f32) {
        let inv_wheelbase = 1.0 / self.wheelbase;
        step_lanes(&Equations { inv_wheelbase }, state, control, dt);
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for KinematicBicycle {
    fn code(&self) -> WgslCode {
        WgslCode::new("kinematic_bicycle", include_str!("bicycle.wgsl")).with_record::<KinematicBicycleData>()
    }

    fn write_data(&self, data: &mut WgslData) {
        data.push(KinematicBicycleData {
            inv_wheelbase: 1.0 / self.wheelbase,
        });
    }
}

#[typetag::serde(name = "kinematic_bicycle")]
impl DynamicsSpec for KinematicBicycle {
    fn build(&self) -> Result<Box<dyn Dynamics>, ConfigError> {
        crate::validated(self)
    }
}

mppi::wgsl_record! {
    /// What the WGSL form reads.
    struct KinematicBicycleData {
        inv_wheelbase: f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mppi::step_single;

    #[test]
    fn straight_line_with_acceleration() {
        let car = KinematicBicycle::new(2.0).unwrap();
        let mut s = [0.0, 0.0, 0.0, 1.0];
        step_single(&car, &mut s, &[2.0, 0.0], 0.5);
        assert_eq!(s, [1.0, 0.0, 0.0, 2.0]);
    }

    #[test]
    fn steady_turn_has_the_kinematic_radius() {
        // Yaw rate v tan(delta) / L: with v = 2, delta = atan(0.5), L = 2 it is 0.5 rad/s.
        let car = KinematicBicycle::new(2.0).unwrap();
        let mut s = [0.0, 0.0, 0.0, 2.0];
        step_single(&car, &mut s, &[0.0, 0.5f32.atan()], 0.1);
        assert!((s[2] - 0.05).abs() < 1e-6, "{s:?}");
    }

    #[test]
    fn wheelbase_must_be_positive() {
        assert_eq!(
            KinematicBicycle::new(0.0).unwrap_err().field(),
            Some("kinematic_bicycle.wheelbase")
        );
        assert!(KinematicBicycle::new(f32::NAN).is_err());
    }
}
