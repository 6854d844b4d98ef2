//! A solve allocates nothing once the controller is built and warmed up (all threads counted).
//!
//! Without libtest's harness (`harness = false`): its main thread does its own bookkeeping,
//! allocating, while a test runs, which a count of every thread would take for the solve's.

use mppi::NoiseSettings;
use std::alloc::{GlobalAlloc, Layout, System};
use std::any::Any;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use mppi::sampling::{Interpolation, NoiseKnots};
use mppi::{Backend, MppiConfig, SerialBackend, SolveContext};
use mppi_cpu::{RayonBackend, SpinBackend};

mod common;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in_solves<B: Backend + Send + 'static>(backend: B) -> usize {
    allocations_in_solves_of(MppiConfig::paper(), backend)
}

/// The controllers of the cases counted so far, dropped only at the end: a dropped backend's
/// pool threads exit on their own time, freeing their thread-locals (which allocates) while a
/// later case is counted.
static COUNTED: Mutex<Vec<Box<dyn Any + Send>>> = Mutex::new(Vec::new());

fn allocations_in_solves_of<B: Backend + Send + 'static>(config: MppiConfig, backend: B) -> usize {
    let mut controller = mppi::Controller::new(config, common::paper_problem(true), backend).unwrap();
    controller.record_rollouts(16);
    let agents = common::predictions(&controller, &common::three_pedestrians(), 0.0);
    let mut state = [0.0f32, 0.0, 0.0];
    let mut run = |solves: usize, state: &mut [f32; 3]| {
        for _ in 0..solves {
            let u = controller
                .solve(&SolveContext::new(0.0, state).with_agents(&agents))
                .unwrap()
                .command()[0];
            state[0] += 0.1 * u;
        }
    };
    run(5, &mut state);
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    run(50, &mut state);
    let allocations = ALLOCATIONS.load(Ordering::SeqCst) - before;
    COUNTED.lock().unwrap().push(Box::new(controller));
    allocations
}

fn main() {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    std::hint::black_box(vec![0u8; 16]);
    assert!(
        ALLOCATIONS.load(Ordering::SeqCst) > before,
        "the counting allocator is installed"
    );
    assert_eq!(allocations_in_solves(SerialBackend::default()), 0, "serial backend");
    assert_eq!(
        allocations_in_solves(RayonBackend::new(2, 64).unwrap()),
        0,
        "rayon backend, 2 threads"
    );
    assert_eq!(
        allocations_in_solves(RayonBackend::new(3, 7).unwrap()),
        0,
        "rayon backend, 3 threads"
    );
    for (threads, chunk) in [(1, 64), (2, 64), (3, 7)] {
        assert_eq!(
            allocations_in_solves(SpinBackend::new(threads, chunk).unwrap()),
            0,
            "spin backend, {threads} threads, chunks of {chunk}"
        );
    }
    // The nominal on knots: projected after each update and shifted as a spline.
    let knotted = {
        let base = MppiConfig::paper();
        MppiConfig {
            shift_nominal: true,
            noise: NoiseSettings {
                knots: Some(NoiseKnots {
                    count: 8,
                    interpolation: Interpolation::CatmullRom,
                    nominal: true,
                }),
                ..base.noise
            },
            ..base
        }
    };
    assert_eq!(
        allocations_in_solves_of(knotted.clone(), SerialBackend::default()),
        0,
        "serial backend, nominal on knots"
    );
    assert_eq!(
        allocations_in_solves_of(knotted, RayonBackend::new(2, 64).unwrap()),
        0,
        "rayon backend, nominal on knots"
    );
    let fast = {
        let base = MppiConfig::paper();
        MppiConfig {
            noise: NoiseSettings {
                generator: mppi::NoiseGenerator::Fast,
                ..base.noise
            },
            ..base
        }
    };
    assert_eq!(
        allocations_in_solves_of(fast, SpinBackend::new(2, 64).unwrap()),
        0,
        "spin backend, fast generator"
    );
    let cases = COUNTED.lock().unwrap().len();
    println!("solves allocate nothing: {cases} cases of 50 solves each, every thread counted");
}
