//! A replay run's setup, shared by the `ethucy --replay` CLI and the Python package: the
//! options ([`ReplayOptions`]), checked and turned into the configs, recordings and
//! scenarios of a run ([`ReplaySetup`]), which runs the whole run or a shard of its windows.

use std::collections::BTreeMap;
use std::path::PathBuf;

use mppi::ConfigError;
use mppi_predictors::{ConstantVelocity, Hypotheses};
use mppi_safety_filter::SafetyFilterConfig;
use mppi_social::config::BenchmarkConfig;
use mppi_social::crowd::PedestrianMode;
use mppi_social::perception::CalibrationWorld;
use mppi_social::shard::Shard;

use crate::benchmark::{ReplayError, ReplayRecord, ReplayScene, run_replays};
use crate::methods::{NamedConfig, ReplayMethod, select};
use crate::options::{DataArgs, ReplayRun};
use crate::replay::Perception;
use crate::scenarios::{Scenario, ScenarioKind, ScenarioPlan, SceneGeometry, scenarios};
use crate::shard::{ReplayShardOutput, restrict};
use crate::split::{Split, split_of};
use crate::{Dataset, LoadError};
use mppi_social::benchmark::Hooks;

/// The default `--methods`: `method@config` labels.
pub const DEFAULT_METHODS: [&str; 3] = ["vanilla@paper", "pgif@paper", "pgif@library-default"];

/// The default step limit per metre of start-goal distance: the paper's 200 steps for 14 m.
pub const DEFAULT_STEPS_PER_METRE: f64 = 200.0 / 14.0;

/// What a replay run is: the `ethucy --replay` options, minus the output and recording ones.
#[derive(Debug, Clone)]
pub struct ReplayOptions {
    /// Data files in the `frame id x y` format.
    pub data: Vec<PathBuf>,
    /// Seconds per annotated frame.
    pub frame_step: f64,
    /// Start times (windows) per scene and scenario kind.
    pub windows: usize,
    /// Scenario kinds, in run order.
    pub kinds: Vec<ScenarioKind>,
    /// Methods as `method@config` ([`select`]).
    pub methods: Vec<String>,
    /// More benchmark configs (social-nav TOML), named by file stem.
    pub configs: Vec<PathBuf>,
    /// Step limit per metre of start-goal distance.
    pub steps_per_metre: f64,
    /// Observation intervals the constant-velocity prediction averages over.
    pub cv_window: usize,
    /// Predict every pedestrian with three modes ([`mppi_predictors::Hypotheses`]: its
    /// constant-velocity mode over `cv_window`, the other fields at their defaults) instead
    /// of constant velocity alone (default off).
    pub hypotheses: bool,
    /// Annotations kept per observed pedestrian.
    pub history: usize,
    /// Also run every method through this safety filter (rows `LABEL+cbf`).
    pub filter: Option<SafetyFilterConfig>,
    /// Pedestrians for every config instead of each config's `[crowd] mode`.
    pub pedestrians: Option<PedestrianMode>,
    /// Keep only the windows of one half of each timeline.
    pub split: Option<Split>,
}

impl ReplayOptions {
    /// The command line's defaults on `data` ([`ReplayRun`]'s).
    pub fn new(data: Vec<PathBuf>) -> Self {
        let run = ReplayRun {
            data: DataArgs {
                data,
                ..DataArgs::default()
            },
            ..ReplayRun::default()
        };
        run.options().expect("the defaults read no filter config")
    }
}

/// Why a replay run could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// A data file could not be read or parsed.
    #[error(transparent)]
    Load(#[from] LoadError),
    /// A bad option, config or method label.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A recording gives no scenarios (no main flow, too short).
    #[error("{0}")]
    Scene(String),
}

/// Fails, naming `field` and the value, when `values` holds a value twice.
fn distinct<T: PartialEq + std::fmt::Debug>(field: &str, values: &[T]) -> Result<(), ConfigError> {
    match mppi_harness::lists::first_duplicate(values) {
        Some(v) => Err(ConfigError::invalid(field, v, "given twice")),
        None => Ok(()),
    }
}

/// Whether the selected methods' configs name the hypotheses predictor: the replay predicts
/// with its own settings (the history, `--cv-window`), so a config's predictor only says
/// whether to use the hypotheses predictor's modes, as `--hypotheses` does. Configs that
/// disagree are an error (the replay has one predictor per run).
fn configs_name_hypotheses(methods: &[ReplayMethod<'_>]) -> Result<bool, ConfigError> {
    let kind = |m: &ReplayMethod<'_>| {
        let spec = m.config.perception.predictor.as_ref();
        spec.and_then(|p| serde_json::to_value(p).ok())
            .is_some_and(|v| v["kind"] == "hypotheses")
    };
    let named = methods.iter().filter(|m| kind(m)).count();
    if named != 0 && named != methods.len() {
        let labels: Vec<String> = methods.iter().filter(|m| kind(m)).map(ReplayMethod::label).collect();
        return Err(ConfigError::invalid(
            "methods",
            labels.join(", "),
            "only these methods' configs name the hypotheses predictor, and the replay has one \
             predictor per run: run them apart, or pass --hypotheses for every method",
        ));
    }
    Ok(named != 0)
}

/// A checked replay run: its configs, recordings and every scene's scenarios.
#[derive(Debug)]
pub struct ReplaySetup {
    options: ReplayOptions,
    configs: Vec<NamedConfig>,
    datasets: Vec<Dataset>,
    scenarios: Vec<Vec<Scenario>>,
    plan: ScenarioPlan,
    scene_info: Vec<serde_json::Value>,
    predictor: ReplayPredictor,
}

/// The replay's predictor.
#[derive(Debug)]
enum ReplayPredictor {
    ConstantVelocity(ConstantVelocity),
    Hypotheses(Hypotheses),
}

impl ReplaySetup {
    /// Checks `options`, loads the configs and recordings and generates the scenarios;
    /// `log` gets one line per (recording, kind) with its scenario counts.
    pub fn new(options: ReplayOptions, log: &mut dyn FnMut(String)) -> Result<Self, SetupError> {
        let o = &options;
        if o.windows == 0 || o.history == 0 || o.cv_window == 0 {
            let values = (o.windows, o.history, o.cv_window);
            return Err(ConfigError::invalid("(windows, history, cv_window)", values, "must be at least 1").into());
        }
        if o.methods.is_empty() || o.kinds.is_empty() {
            let counts = (o.methods.len(), o.kinds.len());
            return Err(ConfigError::invalid("(methods, kinds)", counts, "need at least one each").into());
        }
        if !(o.steps_per_metre.is_finite() && o.steps_per_metre > 0.0) {
            return Err(ConfigError::invalid("steps_per_metre", o.steps_per_metre, "must be finite and > 0").into());
        }
        distinct("methods", &o.methods)?;
        distinct("kinds", &o.kinds.iter().map(|k| k.as_str()).collect::<Vec<_>>())?;
        let paths = |p: &[PathBuf]| p.iter().map(|p| p.display().to_string()).collect::<Vec<_>>();
        distinct("configs", &paths(&o.configs))?;
        distinct("data", &paths(&o.data))?;
        let mut configs = NamedConfig::presets();
        for path in &o.configs {
            let name = path
                .file_stem()
                .map_or("config".into(), |s| s.to_string_lossy().into_owned());
            let config = BenchmarkConfig::load(path)?;
            match configs.iter().find(|c| c.name == name) {
                // The same contents under the same name: one config, nothing shadowed.
                Some(known) if known.config.to_toml() == config.to_toml() => {}
                Some(_) => {
                    return Err(ConfigError::invalid(
                        "configs",
                        path.display(),
                        format!(
                            "its file stem `{name}` names a built-in preset or an earlier config whose \
                             contents differ, which `METHOD@{name}` would mean; rename the file"
                        ),
                    )
                    .into());
                }
                None => configs.push(NamedConfig { name, config }),
            }
        }
        if let Some(mode) = o.pedestrians {
            configs.iter_mut().for_each(|c| c.config.crowd.mode = mode);
        }
        // Scenarios follow the first method's robot step (0.1 s in both presets).
        let selected = select(&configs, &o.methods)?;
        for m in &selected {
            m.config.perception.calibration.for_world(CalibrationWorld::Replay)?;
        }
        let dt = f64::from(selected[0].config.mppi.dt);
        let hypotheses = o.hypotheses || configs_name_hypotheses(&selected)?;
        let plan = ScenarioPlan {
            windows: o.windows,
            steps_per_metre: o.steps_per_metre,
            dt,
            ..ScenarioPlan::default()
        };
        let datasets = o
            .data
            .iter()
            .map(|p| crate::load(p, o.frame_step))
            .collect::<Result<Vec<_>, _>>()?;
        let mut scenarios = Vec::new();
        let mut scene_info = Vec::new();
        for data in &datasets {
            let (all, info) = scene_scenarios(data, o, &plan, log)?;
            scenarios.push(all);
            scene_info.push(info);
        }
        let constant_velocity = ConstantVelocity { window: o.cv_window };
        let predictor = if hypotheses {
            ReplayPredictor::Hypotheses(Hypotheses {
                constant_velocity,
                ..Hypotheses::default()
            })
        } else {
            ReplayPredictor::ConstantVelocity(constant_velocity)
        };
        Ok(Self {
            options,
            configs,
            datasets,
            scenarios,
            plan,
            scene_info,
            predictor,
        })
    }

    /// The compared methods: the selected ones, then (with a filter) each through it.
    pub fn methods(&self) -> Vec<ReplayMethod<'_>> {
        let mut methods = select(&self.configs, &self.options.methods).expect("checked in new");
        if let Some(f) = &self.options.filter {
            let filtered: Vec<_> = methods.iter().map(|m| m.filtered(f)).collect();
            methods.extend(filtered);
        }
        methods
    }

    /// Every recording with its scenarios, or only those of `shard`'s windows.
    pub fn scenes(&self, shard: Option<Shard>) -> Vec<ReplayScene<'_>> {
        let mut scenes: Vec<_> = self
            .datasets
            .iter()
            .zip(&self.scenarios)
            .map(|(data, scenarios)| ReplayScene {
                name: data.file_name(),
                data,
                scenarios: scenarios.clone(),
            })
            .collect();
        if let Some(shard) = shard {
            restrict(&mut scenes, shard, self.options.windows);
        }
        scenes
    }

    /// What the planner is given: constant-velocity predictions over the history (with
    /// `hypotheses`, three modes).
    pub fn perception(&self) -> Perception<'_> {
        Perception {
            predictor: match &self.predictor {
                ReplayPredictor::ConstantVelocity(p) => p,
                ReplayPredictor::Hypotheses(p) => p,
            },
            history: self.options.history,
        }
    }

    /// What every shard of this run shares, as `replay_summary.json` holds it (the scene
    /// infos count the whole run's scenarios).
    pub fn run_info(&self) -> serde_json::Value {
        let o = &self.options;
        let pedestrians = o
            .pedestrians
            .map_or("as each config says".into(), |m| format!("{m:?}").to_lowercase());
        let configs: BTreeMap<_, _> = self
            .configs
            .iter()
            .map(|c| (c.name.clone(), c.config.to_toml()))
            .collect();
        let mut run = serde_json::json!({
            "frame_step": o.frame_step,
            "plan": self.plan,
            "cv_window": o.cv_window,
            "history": o.history,
            "pedestrians": pedestrians,
            "split": o.split,
            "methods": self.methods().iter().map(ReplayMethod::label).collect::<Vec<_>>(),
            "configs": configs,
            "filter": o.filter,
            "scenes": self.scene_info,
        });
        if matches!(self.predictor, ReplayPredictor::Hypotheses(_)) {
            // Named only when on, so that a run without it writes what it wrote before.
            run["hypotheses"] = true.into();
        }
        run
    }

    /// Runs every method on the scenarios of the run, or of `shard`'s windows, on `threads`
    /// threads (0: one per core), with `hooks` between episodes.
    pub fn run(
        &self,
        shard: Option<Shard>,
        threads: usize,
        hooks: Hooks<'_>,
    ) -> Result<Vec<ReplayRecord>, ReplayError> {
        run_replays(&self.scenes(shard), &self.methods(), self.perception(), threads, hooks)
    }

    /// The shard file of `shard`'s `records` ([`ReplaySetup::run`] with that shard).
    pub fn shard_output(&self, shard: Shard, records: Vec<ReplayRecord>) -> ReplayShardOutput {
        ReplayShardOutput {
            run: serde_json::to_string(&self.run_info()).expect("run infos serialise"),
            files: self.datasets.iter().map(Dataset::file_name).collect(),
            kinds: self.options.kinds.clone(),
            windows: self.options.windows,
            methods: self.methods().iter().map(ReplayMethod::label).collect(),
            shard,
            records,
        }
    }
}

/// The scenarios of every kind of `o` in `data`, in kind order, and the recording's info
/// (geometry and counts per kind).
fn scene_scenarios(
    data: &Dataset,
    o: &ReplayOptions,
    plan: &ScenarioPlan,
    log: &mut dyn FnMut(String),
) -> Result<(Vec<Scenario>, serde_json::Value), SetupError> {
    let name = data.file_name();
    let geometry = SceneGeometry::estimate(data)
        .ok_or_else(|| SetupError::Scene(format!("{name}: no pedestrian moves, no main flow")))?;
    let mut all = Vec::new();
    let mut sets = Vec::new();
    for &kind in &o.kinds {
        let mut set = scenarios(data, &geometry, kind, plan).map_err(|e| SetupError::Scene(format!("{name}: {e}")))?;
        let generated = set.scenarios.len();
        if let Some(half) = o.split {
            set.scenarios.retain(|s| split_of(data, s, plan.dt) == Some(half));
        }
        let kept = set.scenarios.len();
        log(format!(
            "{name}: {kept} {} scenarios ({} windows skipped, {} outside the split), {:.1} m, {} steps",
            kind.as_str(),
            set.skipped,
            generated - kept,
            set.scenarios.first().map_or(f64::NAN, |s| s.distance()),
            set.scenarios.first().map_or(0, |s| s.max_steps),
        ));
        sets.push(serde_json::json!({"kind": kind, "scenarios": kept, "skipped": set.skipped, "outside_split": generated - kept}));
        all.extend(set.scenarios);
    }
    Ok((
        all,
        serde_json::json!({"file": name, "geometry": geometry, "scenario_sets": sets}),
    ))
}
