//! `sampling-study`: MPPI's sampling strategies compared on four closed-loop problems (the
//! car-lap, the cart-pole swing-up, a config-run problem and the paper's social-navigation
//! benchmark), one factor at a time from per-step white-noise MPPI, then the best pairs, at
//! equal samples and at equal solve time. `docs/sampling.md` holds the protocol and the
//! tables this writes.
//!
//! ```no_run
//! use sampling_study::factors::{BUILT_IN, parse};
//! use sampling_study::protocol::run_study;
//! use sampling_study::tasks::CartPole;
//! use sampling_study::task::Task;
//! let factors = parse(BUILT_IN, "factors.toml").unwrap();
//! let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
//! let tasks: Vec<&dyn Task> = vec![&CartPole { runs: 4 }];
//! let study = run_study(&tasks, &factors, &pool, &|row| eprintln!("{row:?}")).unwrap();
//! println!("{}", sampling_study::report::tables(&study, "a quick look"));
//! ```

pub mod factors;
pub mod protocol;
pub mod report;
pub mod study;
pub mod task;
pub mod tasks;
