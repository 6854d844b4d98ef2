//! A torque-driven pendulum, angle measured from upright.

use mppi::error::{ensure_non_negative, ensure_positive};
use mppi::gpu::GpuForm;
use mppi::problem::{RealDynamics, step_lanes};
use mppi::{Batch, BatchMut, ConfigError, Dynamics, DynamicsSpec, Real, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

/// Pendulum: state (theta, omega) with `theta = 0` upright, control the torque u (N m) at the
/// pivot. Semi-implicit Euler:
/// `omega' = omega + (g / l sin(theta) + (u - b omega) / (m l^2)) dt`, `theta' = theta + omega' dt`.
///
/// ```
/// use mppi::step_single;
/// use mppi_dynamics::Pendulum;
/// // Hanging straight down at rest stays there.
/// let mut x = [std::f32::consts::PI, 0.0];
/// step_single(&Pendulum::default(), &mut x, &[0.0], 0.05);
/// assert!((x[0] - std::f32::consts::PI).abs() < 1e-5 && x[1].abs() < 1e-5);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Pendulum {
    /// Point mass at the tip m (kg).
    pub mass: f32,
    /// Length l (m).
    pub length: f32,
    /// Gravity g (m/s^2).
    pub gravity: f32,
    /// Viscous friction b at the pivot (N m s).
    pub damping: f32,
}

impl Default for Pendulum {
    /// 1 kg at 1 m, g = 9.81, no friction.
    fn default() -> Self {
        Self {
            mass: 1.0,
            length: 1.0,
            gravity: 9.81,
            damping: 0.0,
        }
    }
}

impl Pendulum {
    /// The parameters folded as the equations (and the WGSL twin) read them.
    fn equations(&self) -> Equations {
        Equations {
            gravity_over_length: self.gravity / self.length,
            inv_inertia: 1.0 / (self.mass * self.length * self.length),
            damping: self.damping,
        }
    }
}

/// [`Pendulum`]'s equations over [`Real`], stepped [`mppi::math::LANES`] rollouts at a time by
/// [`step_lanes`] (the model's `Dynamics::step`).
struct Equations {
    /// `g / l`.
    gravity_over_length: f32,
    /// `1 / (m l^2)`.
    inv_inertia: f32,
    /// Viscous friction b.
    damping: f32,
}

impl RealDynamics for Equations {
    fn name(&self) -> &str {
        "pendulum"
    }

    fn state_dim(&self) -> usize {
        2
    }

    fn control_dim(&self) -> usize {
        1
    }

    #[inline(always)]
    fn step<R: Real>(&self, s: &mut [R], u: &[R], dt: R) {
        let sin = s[0].sin();
        s[1] += (sin * self.gravity_over_length + (u[0] - s[1] * self.damping) * self.inv_inertia) * dt;
        s[0] += s[1] * dt;
    }
}

impl Dynamics for Pendulum {
    fn name(&self) -> &str {
        "pendulum"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        ensure_positive("pendulum.mass", self.mass)?;
        ensure_positive("pendulum.length", self.length)?;
        ensure_non_negative("pendulum.gravity", self.gravity)?;
        ensure_non_negative("pendulum.damping", self.damping)
    }

    fn state_dim(&self) -> usize {
        2
    }

    fn control_dim(&self) -> usize {
        1
    }

    fn step(&self, state: &mut BatchMut<'_>, control: &Batch<'_>, dt: f32) {
        step_lanes(&self.equations(), state, control, dt);
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for Pendulum {
    fn code(&self) -> WgslCode {
        WgslCode::new("pendulum", include_str!("pendulum.wgsl")).with_record::<PendulumData>()
    }

    fn write_data(&self, data: &mut WgslData) {
        let Equations {
            gravity_over_length,
            inv_inertia,
            damping,
        } = self.equations();
        data.push(PendulumData {
            gravity_over_length,
            inv_inertia,
            damping,
        });
    }
}

#[typetag::serde(name = "pendulum")]
impl DynamicsSpec for Pendulum {
    fn build(&self) -> Result<Box<dyn Dynamics>, ConfigError> {
        crate::validated(self)
    }
}

mppi::wgsl_record! {
    /// What the WGSL form reads.
    struct PendulumData {
        gravity_over_length: f32,
        inv_inertia: f32,
        damping: f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mppi::step_single;

    #[test]
    fn one_step_by_hand() {
        let model = Pendulum {
            mass: 2.0,
            length: 0.5,
            gravity: 10.0,
            damping: 0.1,
        };
        // theta = pi / 2 (horizontal), omega = 1, u = 1: alpha = 20 + (1 - 0.1) / 0.5 = 21.8.
        let mut x = [std::f32::consts::FRAC_PI_2, 1.0];
        step_single(&model, &mut x, &[1.0], 0.1);
        let omega = 1.0 + 21.8 * 0.1;
        assert!((x[1] - omega).abs() < 1e-5, "{x:?}");
        assert!(
            (x[0] - (std::f32::consts::FRAC_PI_2 + omega * 0.1)).abs() < 1e-5,
            "{x:?}"
        );
    }

    #[test]
    fn each_bad_parameter_is_named() {
        let field = |m: Pendulum| m.validate().unwrap_err().field().unwrap().to_string();
        let good = Pendulum::default();
        assert_eq!(field(Pendulum { mass: 0.0, ..good }), "pendulum.mass");
        assert_eq!(field(Pendulum { length: -1.0, ..good }), "pendulum.length");
        assert_eq!(
            field(Pendulum {
                gravity: f32::NAN,
                ..good
            }),
            "pendulum.gravity"
        );
        assert_eq!(field(Pendulum { damping: -0.1, ..good }), "pendulum.damping");
    }
}
