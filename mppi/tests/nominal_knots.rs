//! The nominal on knots (`noise_knots.nominal`) through the controller: it stays the clipped
//! spline through its knots, the per-step update of a spline is the knot-space update, and a
//! closed loop with the shift converges.

use mppi::NoiseSettings;
use mppi::sampling::SplineNominal;
use mppi::sampling::{Interpolation, NoiseKnots};
use mppi::{Controller, FnCost, FnDynamics, MppiConfig, Problem, SerialBackend, SolveContext};

const SCHEMES: [Interpolation; 3] = [
    Interpolation::ZeroOrderHold,
    Interpolation::Linear,
    Interpolation::CatmullRom,
];
const TARGET: [f32; 2] = [0.5, -0.3];

/// A 2-D integrator pulled to `TARGET`.
fn integrator() -> Problem {
    let model = FnDynamics::new("integrator", 2, 2, |x: &mut [f32], u: &[f32], dt| {
        x[0] += u[0] * dt;
        x[1] += u[1] * dt;
    })
    .unwrap();
    Problem::new(model).with_cost(FnCost::new("to target", |x: &[f32], _, _| {
        10.0 * ((x[0] - TARGET[0]).powi(2) + (x[1] - TARGET[1]).powi(2))
    }))
}

fn knots(interpolation: Interpolation, nominal: bool) -> NoiseKnots {
    NoiseKnots {
        count: 6,
        interpolation,
        nominal,
    }
}

/// The library default (shift, smoothing, AR(1), control cost) on knots, smaller and with
/// half the noise.
fn config(knots: NoiseKnots) -> MppiConfig {
    let base = MppiConfig::for_bounds(&[-2.0; 2], &[2.0; 2]);
    MppiConfig {
        samples: 128,
        horizon: 20,
        noise: NoiseSettings {
            sigma: vec![0.5; 2],
            knots: Some(knots),
            ..base.noise
        },
        ..base
    }
}

fn controller(config: MppiConfig) -> Controller {
    Controller::new(config, integrator(), SerialBackend::default()).unwrap()
}

/// `clip(W k)` for the knots `k` of `config`'s spline.
fn clipped_spline(config: &MppiConfig, knots: &[f32]) -> Vec<f32> {
    let spline = SplineNominal::new(config.noise.knots.unwrap(), config.horizon).unwrap();
    let mut nominal = vec![0.0; config.horizon * 2];
    spline.expand(knots, &mut nominal);
    nominal.iter().map(|u| u.clamp(-2.0, 2.0)).collect()
}

/// The largest change of `nominal` by its projection onto `config`'s spline and back.
fn off_the_spline(config: &MppiConfig, nominal: &[f32]) -> f32 {
    let spline = SplineNominal::new(config.noise.knots.unwrap(), config.horizon).unwrap();
    let mut knots = vec![0.0; spline.count() * 2];
    spline.project(nominal, &mut knots);
    let fitted = clipped_spline(config, &knots);
    fitted
        .iter()
        .zip(nominal)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f32::max)
}

/// Eight closed-loop solves from the origin.
fn run(ctrl: &mut Controller) {
    let mut x = [0.0f32; 2];
    for _ in 0..8 {
        let u = ctrl.solve(&SolveContext::new(0.0, &x)).unwrap().command().to_vec();
        x[0] += u[0] * 0.1;
        x[1] += u[1] * 0.1;
    }
}

#[test]
fn the_nominal_is_the_clipped_spline_through_its_knots() {
    for scheme in SCHEMES {
        let on = config(knots(scheme, true));
        let mut ctrl = controller(on.clone());
        run(&mut ctrl);
        let k = ctrl.knots().expect("knots with the nominal on them");
        assert_eq!(k.len(), 6 * 2, "{scheme:?}");
        assert_eq!(ctrl.nominal(), &clipped_spline(&on, k)[..], "{scheme:?}");
        // Both after the shift and, in the report, after the last update.
        for (when, nominal) in [("shifted", ctrl.nominal()), ("updated", &ctrl.report().optimal[..])] {
            let off = off_the_spline(&on, nominal);
            assert!(off < 1e-5, "{scheme:?} {when}: {off}");
        }
        // Per step, smoothing, the AR(1) noise and the one-step shift leave the spline space.
        let mut per_step = controller(config(knots(scheme, false)));
        run(&mut per_step);
        assert!(per_step.knots().is_none());
        let off = off_the_spline(&on, per_step.nominal());
        assert!(off > 1e-3, "{scheme:?}: {off}");
    }
}

#[test]
fn the_update_of_a_spline_is_the_knot_space_update() {
    // MPPI without clipping, smoothing, AR(1) or shift keeps a per-step nominal that starts
    // constant in the spline space, so projecting it changes nothing.
    for scheme in SCHEMES {
        let linear = |k: NoiseKnots| {
            let mut c = config(k);
            (c.shift_nominal, c.control_min, c.control_max) = (false, vec![-100.0; 2], vec![100.0; 2]);
            (c.update.smoothing, c.noise.time_correlation) = (None, 0.0);
            c
        };
        let mut on = controller(linear(knots(scheme, true)));
        let mut per_step = controller(linear(knots(scheme, false)));
        run(&mut on);
        run(&mut per_step);
        for (t, (a, b)) in on.nominal().iter().zip(per_step.nominal()).enumerate() {
            assert!((a - b).abs() < 1e-4, "{scheme:?} entry {t}: {a} vs {b}");
        }
    }
}

#[test]
fn set_nominal_projects_and_reset_restores_the_initial_control() {
    let initial = [0.3f32, -0.2];
    let on = MppiConfig {
        initial_control: Some(initial.to_vec()),
        ..config(knots(Interpolation::CatmullRom, true))
    };
    let mut ctrl = controller(on.clone());
    let zigzag: Vec<f32> = (0..40).map(|i| if i % 4 < 2 { 0.5 } else { -0.5 }).collect();
    ctrl.set_nominal(&zigzag).unwrap();
    assert_ne!(ctrl.nominal(), &zigzag[..]);
    assert_eq!(ctrl.nominal(), &clipped_spline(&on, ctrl.knots().unwrap())[..]);
    run(&mut ctrl);
    ctrl.reset();
    assert_eq!(ctrl.nominal(), &initial.repeat(20)[..]);
    assert_eq!(ctrl.knots().unwrap(), &initial.repeat(6)[..]);
}

#[test]
fn a_closed_loop_with_the_shift_reaches_the_target() {
    for scheme in SCHEMES {
        let mut ctrl = controller(MppiConfig {
            samples: 512,
            ..config(knots(scheme, true))
        });
        let mut x = [0.0f32; 2];
        // From 0.58 away; the sampling noise keeps even a per-step nominal some 0.05 off.
        let mut mean_miss = 0.0;
        for step in 0..50 {
            let u = ctrl.command(&x).unwrap();
            x = [x[0] + u[0] * 0.1, x[1] + u[1] * 0.1];
            if step >= 30 {
                mean_miss += ((x[0] - TARGET[0]).powi(2) + (x[1] - TARGET[1]).powi(2)).sqrt() / 20.0;
            }
        }
        assert!(
            mean_miss < 0.1,
            "{scheme:?}: mean miss {mean_miss} over the last 20 steps"
        );
    }
}
