//! The classic cart-pole, angle measured from upright.

use mppi::error::{ensure, ensure_non_negative, ensure_positive};
use mppi::gpu::GpuForm;
use mppi::problem::{RealDynamics, step_lanes};
use mppi::{Batch, BatchMut, ConfigError, Dynamics, DynamicsSpec, Real, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

/// Cart-pole: state `(x, x', theta, theta')` with `theta = 0` upright, control the force on
/// the cart (N). The classic equations (cart mass M, pole mass m, pole half-length l):
/// `p = (F + m l theta'^2 sin theta) / (M + m)`,
/// `theta'' = (g sin theta - cos theta p) / (l (4/3 - m cos^2 theta / (M + m)))`,
/// `x'' = p - m l theta'' cos theta / (M + m)`; semi-implicit Euler with `substeps` substeps
/// per control step.
///
/// ```
/// use mppi::step_single;
/// use mppi_dynamics::CartPole;
/// // Pushing the cart right tips the pole left (negative theta).
/// let mut s = [0.0, 0.0, 0.0, 0.0];
/// step_single(&CartPole::default(), &mut s, &[5.0], 0.05);
/// assert!(s[1] > 0.0 && s[3] < 0.0, "{s:?}");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CartPole {
    /// Cart mass M (kg).
    pub cart_mass: f32,
    /// Pole mass m (kg).
    pub pole_mass: f32,
    /// Half the pole's length l (m).
    pub half_length: f32,
    /// Gravity g (m/s^2).
    pub gravity: f32,
    /// Euler substeps per control step.
    pub substeps: u32,
}

impl Default for CartPole {
    /// The classic setup: M = 1 kg, m = 0.1 kg, l = 0.5 m, g = 9.81, 5 substeps.
    fn default() -> Self {
        Self {
            cart_mass: 1.0,
            pole_mass: 0.1,
            half_length: 0.5,
            gravity: 9.81,
            substeps: 5,
        }
    }
}

/// [`CartPole`]'s equations over [`Real`], stepped [`mppi::math::LANES`] rollouts at a time by
/// [`step_lanes`] (the model's `Dynamics::step`).
struct Equations(CartPole);

impl RealDynamics for Equations {
    fn name(&self) -> &str {
        "cart_pole"
    }

    fn state_dim(&self) -> usize {
        4
    }

    fn control_dim(&self) -> usize {
        1
    }

    #[inline(always)]
    fn step<R: Real>(&self, s: &mut [R], u: &[R], dt: R) {
        // The parameters copied out, so that they stay in registers across the substeps.
        let CartPole {
            cart_mass,
            pole_mass: m,
            half_length: l,
            gravity,
            substeps,
        } = self.0;
        let (ml, total) = (m * l, cart_mass + m);
        let h = dt / substeps as f32;
        for _ in 0..substeps {
            let (sin, cos) = s[2].sin_cos();
            let push = (u[0] + s[3] * ml * s[3] * sin) / total;
            let alpha = (sin * gravity - cos * push) / ((R::from(4.0 / 3.0) - cos * m * cos / total) * l);
            let accel = push - alpha * ml * cos / total;
            s[1] += accel * h;
            s[0] += s[1] * h;
            s[3] += alpha * h;
            s[2] += s[3] * h;
        }
    }
}

impl Dynamics for CartPole {
    fn name(&self) -> &str {
        "cart_pole"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        ensure_positive("cart_pole.cart_mass", self.cart_mass)?;
        ensure_non_negative("cart_pole.pole_mass", self.pole_mass)?;
        ensure_positive("cart_pole.half_length", self.half_length)?;
        ensure_non_negative("cart_pole.gravity", self.gravity)?;
        ensure(
            self.substeps >= 1,
            "cart_pole.substeps",
            self.substeps,
            "must be at least 1",
        )
    }

    fn state_dim(&self) -> usize {
        4
    }

    fn control_dim(&self) -> usize {
        1
    }

    fn step(&self, state: &mut BatchMut<'_>, control: &Batch<'_>, dt: f32) {
        step_lanes(&Equations(*self), state, control, dt);
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for CartPole {
    fn code(&self) -> WgslCode {
        WgslCode::new("cart_pole", include_str!("cart_pole.wgsl")).with_record::<CartPoleData>()
    }

    fn write_data(&self, data: &mut WgslData) {
        data.push(CartPoleData {
            total_mass: self.cart_mass + self.pole_mass,
            pole_mass: self.pole_mass,
            half_length: self.half_length,
            gravity: self.gravity,
            substeps: self.substeps,
        });
    }
}

#[typetag::serde(name = "cart_pole")]
impl DynamicsSpec for CartPole {
    fn build(&self) -> Result<Box<dyn Dynamics>, ConfigError> {
        crate::validated(self)
    }
}

mppi::wgsl_record! {
    /// What the WGSL form reads.
    struct CartPoleData {
        total_mass: f32,
        pole_mass: f32,
        half_length: f32,
        gravity: f32,
        substeps: u32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mppi::step_single;

    #[test]
    fn hanging_at_rest_is_an_equilibrium_and_upright_is_unstable() {
        let mut down = [0.0, 0.0, std::f32::consts::PI, 0.0];
        let mut up = [0.0, 0.0, 0.01, 0.0];
        for _ in 0..20 {
            step_single(&CartPole::default(), &mut down, &[0.0], 0.05);
            step_single(&CartPole::default(), &mut up, &[0.0], 0.05);
        }
        assert!(
            (down[2] - std::f32::consts::PI).abs() < 1e-5 && down[0].abs() < 1e-6,
            "{down:?}"
        );
        assert!(up[2] > 0.1 && up[3] > 0.0, "a small tilt grows: {up:?}");
    }

    #[test]
    fn one_substep_by_hand() {
        // Upright at rest, F = 1.1 N, one substep of 0.1 s: p = 1, theta'' = -1 / (0.5 (4/3 - 0.1/1.1)),
        // x'' = 1 - 0.1 * 0.5 * theta'' / 1.1.
        let model = CartPole {
            substeps: 1,
            ..CartPole::default()
        };
        let alpha = -1.0 / (0.5 * (4.0 / 3.0 - 0.1 / 1.1));
        let accel = 1.0 - 0.05 * alpha / 1.1;
        let mut s = [0.0, 0.0, 0.0, 0.0];
        step_single(&model, &mut s, &[1.1], 0.1);
        let expected = [accel * 0.01, accel * 0.1, alpha * 0.01, alpha * 0.1];
        for (a, e) in s.iter().zip(expected) {
            assert!((a - e).abs() < 1e-6, "{s:?} vs {expected:?}");
        }
    }

    #[test]
    fn each_bad_parameter_is_named() {
        let field = |m: CartPole| m.validate().unwrap_err().field().unwrap().to_string();
        let good = CartPole::default();
        assert_eq!(field(CartPole { cart_mass: 0.0, ..good }), "cart_pole.cart_mass");
        assert_eq!(
            field(CartPole {
                pole_mass: -1.0,
                ..good
            }),
            "cart_pole.pole_mass"
        );
        assert_eq!(
            field(CartPole {
                half_length: f32::INFINITY,
                ..good
            }),
            "cart_pole.half_length"
        );
        assert_eq!(
            field(CartPole {
                gravity: f32::NAN,
                ..good
            }),
            "cart_pole.gravity"
        );
        assert_eq!(field(CartPole { substeps: 0, ..good }), "cart_pole.substeps");
    }
}
