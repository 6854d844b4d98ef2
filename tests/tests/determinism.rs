//! Results are bit-identical for every backend, chunk size and thread count.

mod common;

use common::{DT, fingerprint, paper_problem, predictions, three_pedestrians};
use mppi::step_single;
use mppi::{Backend, Controller, MppiConfig, SerialBackend, SolveContext, SolveReport};
use mppi_cpu::{RayonBackend, SpinBackend};
use mppi_dynamics::Unicycle;

const SOLVES: usize = 8;

/// Runs `SOLVES` consecutive solves among three pedestrians, moving the robot with each
/// command, and returns every report's fingerprint.
fn run<B: Backend>(config: &MppiConfig, backend: B) -> Vec<Vec<u64>> {
    run_with(config, backend, fingerprint)
}

/// [`run`] returning `of(report)` for each solve.
fn run_with<B: Backend, T>(config: &MppiConfig, backend: B, of: impl Fn(&SolveReport) -> T) -> Vec<T> {
    let mut ctrl = Controller::new(config.clone(), paper_problem(true), backend).unwrap();
    ctrl.record_rollouts(37);
    let models = three_pedestrians();
    let mut x = [0.0f32, 0.0, 0.0];
    let mut out = Vec::new();
    for i in 0..SOLVES {
        let now = i as f32 * DT;
        let agents = predictions(&ctrl, &models, now);
        let report = ctrl.solve(&SolveContext::new(now, &x).with_agents(&agents)).unwrap();
        assert!(report.min_cost.is_finite() && report.non_finite == 0);
        out.push(of(report));
        let u = report.command().to_vec();
        step_single(&Unicycle, &mut x, &u, DT);
    }
    out
}

/// Every backend variant gives the same reports as the serial backend with chunk 64.
fn assert_backend_independent(config: &MppiConfig) {
    let reference = run(config, SerialBackend::new(64));
    // The test is not vacuous: consecutive solves differ.
    assert!(reference.windows(2).all(|w| w[0] != w[1]));
    let k = config.samples;
    for chunk in [1, 7, 64, k] {
        assert_eq!(
            run(config, SerialBackend::new(chunk)),
            reference,
            "serial backend, chunk {chunk}"
        );
    }
    for threads in [1, 2, 3] {
        for chunk in [7, 64] {
            let backend = RayonBackend::new(threads, chunk).unwrap();
            assert_eq!(backend.threads(), threads);
            assert_eq!(
                run(config, backend),
                reference,
                "rayon backend, {threads} threads, chunk {chunk}"
            );
        }
    }
    for threads in 1..=4 {
        for chunk in [1, 7, 64, k] {
            let backend = SpinBackend::new(threads, chunk).unwrap();
            assert_eq!(backend.threads(), threads);
            assert_eq!(
                run(config, backend),
                reference,
                "spin backend, {threads} threads, chunk {chunk}"
            );
        }
    }
}

#[test]
fn paper_preset_is_bit_identical_across_backends() {
    assert_backend_independent(&MppiConfig::paper());
}

/// FNV-1a of the words.
fn fnv1a(words: &[u64]) -> u64 {
    words.iter().fold(0xcbf2_9ce4_8422_2325, |h, w| {
        w.to_le_bytes()
            .iter()
            .fold(h, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
    })
}

/// The paper preset's solves are bit for bit those of the code before the noise generator
/// became a setting: the constants are this test's output on main at 5209c07 (recorded there
/// before the change). Per solve, the command's bits and an FNV-1a hash of the report's
/// fingerprint (costs, the optimal sequence, its trajectory and the recorded rollouts).
#[test]
fn paper_preset_solves_match_the_bits_recorded_before_the_generator_setting() {
    // Recorded by this test (with zeros as constants) on main at 5209c07.
    const RECORDED: [([u32; 2], u64); SOLVES] = [
        ([0x3fa0_eca2, 0x3fa7_e8fe], 0x5a21_3eb0_cb1e_71cd),
        ([0x3dde_489e, 0x3fa5_152c], 0x42bf_8391_62a0_82c7),
        ([0x3fb7_ef8b, 0xbf56_6a78], 0xdbf7_324d_be2c_abca),
        ([0x3f90_8c4a, 0xbf79_6e0f], 0x3749_9f1c_f3a7_adfd),
        ([0x3d18_b3a4, 0xbfbf_c87f], 0xcd73_b629_dfca_fd80),
        ([0x3fcb_b4d5, 0xbfac_e2a9], 0xa1ed_28e7_4c46_0834),
        ([0x3ec3_9350, 0xbede_88b9], 0x1cb8_1c68_2ea8_302d),
        ([0x3f9f_b906, 0x3f0b_89ec], 0xa8ae_d7c7_2eb0_6b27),
    ];
    let got = run_with(&MppiConfig::paper(), SerialBackend::default(), |r| {
        (
            [r.command()[0].to_bits(), r.command()[1].to_bits()],
            fnv1a(&fingerprint(r)),
        )
    });
    assert_eq!(got, RECORDED, "{got:#x?}");
}

#[test]
fn library_default_with_shift_is_bit_identical_across_backends() {
    let config = MppiConfig::for_bounds(&[0.0, -1.5], &[2.0, 1.5]);
    assert!(config.shift_nominal);
    assert_backend_independent(&config);
}

#[test]
fn same_seed_repeats_and_another_seed_differs() {
    let config = MppiConfig::paper();
    let first = run(&config, SerialBackend::default());
    assert_eq!(run(&config, SerialBackend::default()), first);
    let reseeded = MppiConfig { seed: 1, ..config };
    assert_ne!(run(&reseeded, SerialBackend::default()), first);
}

#[test]
fn reset_replays_the_episode() {
    let mut ctrl = Controller::new(MppiConfig::paper(), paper_problem(false), SerialBackend::default()).unwrap();
    let x = [0.5f32, 0.1, 0.05];
    let first: Vec<_> = (0..3)
        .map(|_| fingerprint(ctrl.solve(&SolveContext::new(0.0, &x)).unwrap()))
        .collect();
    ctrl.reset();
    let again: Vec<_> = (0..3)
        .map(|_| fingerprint(ctrl.solve(&SolveContext::new(0.0, &x)).unwrap()))
        .collect();
    assert_eq!(first, again);
}
