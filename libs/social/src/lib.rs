//! The social-navigation library every benchmark shares (no binary, no plotting): the
//! paper's PGIF MPPI against vanilla MPPI among seeded crowds of linear and circular
//! pedestrians (Table 1 and Figures 1-3), and the pieces the safety filter's, the ETH/UCY
//! replay's and the sampling study's applications run on.
//!
//! - [`scenario`]: the reference's scene generator, bit-exact with numpy's legacy MT19937.
//! - [`config`]: planner, episode rules and methods; [`config::BenchmarkConfig::paper`] is the
//!   default and `configs/paper.toml` spells it out.
//! - [`driver`]: the one episode loop of every world (these scenes, the ETH/UCY replay), with
//!   an optional [`driver::CommandFilter`] between planning and moving (e.g. a safety filter),
//!   typed [`driver::EpisodeError`]s, the fair [`driver::metrics`] and the JSON step
//!   [`driver::record`].
//! - [`episode`]: the reference's simulator as a driver world ([`episode::SceneWorld`]) and
//!   one episode of it ([`episode::run_episode`]).
//! - [`benchmark`]: many episodes in parallel and their per-(method, level) summaries;
//!   [`shard`]: a run split into parts of its seeds (one per machine) and merged back;
//!   [`merge`]: every runner's `merge` subcommand.
//! - [`crowd`]: reactive pedestrians (ORCA around the robot and each other), a world option;
//!   [`bounds`]: the pedestrians' largest speed, acceleration and velocity-estimate error
//!   (what the driver's passive-safety stage must cover).
//! - [`perception`]: the oracle or a predictor fed with noisy observations; [`adaptive`]: the
//!   adaptive human-cost weight; [`ablation`]: the conservatism study (presets per row, three
//!   perception modes, tables and figures), [`study_args`] its options.
//! - [`output`]: the files a run writes; [`figure_data`]: what its figures show (drawn by
//!   `mppi-social-figures`); [`cli`]: options shared by the binaries (serde structs too: Python's
//!   runners read their keyword arguments into them); [`backend`]: the
//!   rollout backend of a run (`--backend cpu|wgpu`).
//! - [`viewer`]: a recorded episode as one self-contained HTML page, its browser
//!   screenshots and animation.
//!
//! ```
//! use mppi_social::{benchmark::noise_seed, config::BenchmarkConfig, episode::{run_episode, Recording}, scenario::{generate, Level}};
//! let config = BenchmarkConfig::paper();
//! let scene = generate(Level::Easy, 0);
//! let pgif = config.method("pgif").unwrap();
//! let episode = run_episode(&config, pgif, &scene, noise_seed(0, 0), mppi::SerialBackend::default(), Recording::default()).unwrap();
//! assert!(episode.result.steps > 0);
//! ```

pub mod ablation;
pub mod adaptive;
pub mod backend;
pub mod benchmark;
pub mod bounds;
pub mod calibration;
pub mod cli;
pub mod config;
pub mod crowd;
pub mod driver;
pub mod episode;
pub mod figure_data;
pub mod merge;
pub mod output;
pub mod paper;
pub mod perception;
pub mod scenario;
pub mod shard;
pub mod stats;
pub mod study_args;
pub mod testing;
pub mod viewer;
