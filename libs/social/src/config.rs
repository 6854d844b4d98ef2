//! Benchmark configuration: the planner, the episode rules and the compared methods.
//!
//! The built-in default, [`BenchmarkConfig::paper`], is the paper's reference setup (its
//! values and quirks: docs/configuration.md); `configs/paper.toml` spells out the same values,
//! cost lists by `kind`, and any field can be changed there without recompiling.

use std::path::Path;

use mppi::error::{ConfigError, ensure, ensure_positive};
use mppi::{CostSpec, MppiConfig, Problem};
use mppi_costs::{AgentClearanceConfig, GoalDistance, PathDeviation, PathForm, PgifConfig, TerminalGoal};
use mppi_dynamics::Unicycle;
use serde::{Deserialize, Serialize};

use crate::adaptive::{AdaptiveWeight, ScaledTerm};
use crate::crowd::CrowdConfig;
use crate::driver::PassiveSafetyConfig;
use crate::perception::Perception;

// typetag registers cost kinds at link time: keep the crates that define them linked.
use mppi_costs as _;

/// The episode rules of the paper's simulator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodeConfig {
    /// Planning steps before a timeout (reference: 200, i.e. 20 s at dt 0.1).
    pub max_steps: usize,
    /// Robot-to-pedestrian centre distance that counts as a collision (m; 0.25 + 0.30).
    pub collision_distance: f64,
    /// Distance to the goal that counts as success (m).
    pub goal_tolerance: f64,
    /// The applied heading advances by dt times the mean of this many leading yaw rates of
    /// the optimal sequence (reference: 3; 1 applies the first control as planned).
    pub heading_yaw_rates: usize,
}

impl EpisodeConfig {
    /// The reference simulator's rules.
    pub fn paper() -> Self {
        Self {
            max_steps: 200,
            collision_distance: 0.55,
            goal_tolerance: 0.5,
            heading_yaw_rates: 3,
        }
    }
}

/// One compared planner: a name and its cost terms (dynamics: the unicycle).
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MethodConfig {
    /// Name used in outputs (e.g. `vanilla`, `pgif`).
    pub name: String,
    /// Cost terms by `kind`.
    pub costs: Vec<Box<dyn CostSpec>>,
    /// Lower the human term's weight while even the best rollout pays much for it (see
    /// [`crate::adaptive`]); absent: fixed weights (the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adaptive_weight: Option<AdaptiveWeight>,
}

/// A method's problem and, with an adaptive weight, the handle to the scaled term.
pub struct BuiltProblem {
    /// The problem.
    pub problem: Problem,
    /// The scaled human term, when the method adapts a weight.
    pub scaled: Option<ScaledTerm>,
}

impl MethodConfig {
    /// Builds the method's problem.
    pub fn problem(&self) -> Result<Problem, ConfigError> {
        Ok(self.build()?.problem)
    }

    /// Builds the method's problem, wrapping the adaptive weight's term in a
    /// [`crate::adaptive::ScaledCost`].
    pub fn build(&self) -> Result<BuiltProblem, ConfigError> {
        let costs: Vec<Box<dyn mppi::Cost>> = self.costs.iter().map(|c| c.build()).collect::<Result<_, _>>()?;
        let scaled_index = match &self.adaptive_weight {
            Some(rule) => {
                rule.validate()?;
                let name = rule.term.cost_name();
                let index = costs.iter().position(|c| c.name() == name).ok_or_else(|| {
                    ConfigError::invalid(
                        "adaptive_weight.term",
                        name,
                        format!("method `{}` has no such cost term", self.name),
                    )
                })?;
                Some((index, rule.term))
            }
            None => None,
        };
        let mut problem = Problem::new(Unicycle);
        let mut scaled = None;
        for (i, cost) in costs.into_iter().enumerate() {
            match scaled_index {
                Some((index, term)) if index == i => scaled = Some(ScaledTerm::add(&mut problem, term, cost)?),
                _ => problem.push_cost(cost),
            }
        }
        Ok(BuiltProblem { problem, scaled })
    }
}

/// Everything a benchmark run needs besides the seeds.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BenchmarkConfig {
    /// The MPPI settings shared by every method; `mppi.dt` is also the simulator's step.
    pub mppi: MppiConfig,
    /// Episode rules.
    pub episode: EpisodeConfig,
    /// The compared methods, all run on the same scenes.
    pub methods: Vec<MethodConfig>,
    /// How the planner sees the pedestrians (default: the oracle, the paper's setting).
    #[serde(default, skip_serializing_if = "Perception::is_oracle")]
    pub perception: Perception,
    /// How the pedestrians move (default: scripted, blind to the robot, the paper's setting).
    #[serde(default, skip_serializing_if = "CrowdConfig::is_default")]
    pub crowd: CrowdConfig,
    /// The driver's passive-safety stage (default: off; [`crate::driver::passive`]).
    #[serde(default, skip_serializing_if = "PassiveSafetyConfig::is_default")]
    pub passive_safety: PassiveSafetyConfig,
}

/// The reference's goal, terminal and path terms (shared by both methods).
fn navigation_costs() -> Vec<Box<dyn CostSpec>> {
    let goal = [14.0, 0.0];
    vec![
        Box::new(GoalDistance { goal, weight: 1000.0 }),
        Box::new(TerminalGoal { goal, weight: 1000.0 }),
        Box::new(PathDeviation {
            path: vec![[0.0, 0.0], [15.0, 0.0]],
            weight: 5000.0,
            form: PathForm::Norm,
            extend_ends: true,
        }),
    ]
}

impl BenchmarkConfig {
    /// The paper's setup: the paper MPPI preset, the reference's episode rules, and the two
    /// methods of Table 1: `vanilla` (static obstacles at current positions) and `pgif`.
    pub fn paper() -> Self {
        let mut vanilla = navigation_costs();
        vanilla.push(Box::new(AgentClearanceConfig::paper()));
        let mut pgif = navigation_costs();
        pgif.push(Box::new(PgifConfig::paper()));
        Self {
            mppi: MppiConfig::paper(),
            episode: EpisodeConfig::paper(),
            methods: vec![
                MethodConfig {
                    name: "vanilla".into(),
                    costs: vanilla,
                    adaptive_weight: None,
                },
                MethodConfig {
                    name: "pgif".into(),
                    costs: pgif,
                    adaptive_weight: None,
                },
            ],
            perception: Perception::default(),
            crowd: CrowdConfig::default(),
            passive_safety: PassiveSafetyConfig::default(),
        }
    }

    /// Parses a TOML config; errors name the file and the bad field or kind.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let config: Self = toml::from_str(text).map_err(|e| ConfigError::Parse {
            source_name: source_name.into(),
            message: e.to_string(),
        })?;
        config.validate()?;
        Ok(config)
    }

    /// Reads and parses a TOML config file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let name = path.display().to_string();
        Self::from_toml(&mppi::files::read_config(path)?, &name)
    }

    /// The config as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("configs serialise")
    }

    /// Checks every part, building each method's problem once.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.mppi.validate()?;
        let e = &self.episode;
        ensure(e.max_steps > 0, "episode.max_steps", e.max_steps, "must be at least 1")?;
        ensure_positive("episode.collision_distance", e.collision_distance as f32)?;
        ensure_positive("episode.goal_tolerance", e.goal_tolerance as f32)?;
        ensure(
            (1..=self.mppi.horizon).contains(&e.heading_yaw_rates),
            "episode.heading_yaw_rates",
            e.heading_yaw_rates,
            "must be between 1 and the horizon",
        )?;
        self.perception.validate()?;
        self.crowd.validate()?;
        self.passive_safety.validate()?;
        ensure(
            !self.methods.is_empty(),
            "methods",
            self.methods.len(),
            "needs at least one method",
        )?;
        for (i, m) in self.methods.iter().enumerate() {
            ensure(
                !self.methods[..i].iter().any(|o| o.name == m.name),
                "methods.name",
                &m.name,
                "method names must be unique",
            )?;
            m.problem()?.check(self.mppi.control_dim())?;
        }
        Ok(())
    }

    /// The method called `name`.
    pub fn method(&self, name: &str) -> Option<&MethodConfig> {
        self.methods.iter().find(|m| m.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped() -> String {
        std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/social-nav/configs/paper.toml"
        ))
        .unwrap()
    }

    #[test]
    fn shipped_paper_config_equals_the_built_in_default() {
        let file = BenchmarkConfig::from_toml(&shipped(), "paper.toml").unwrap();
        assert_eq!(as_json(&file), as_json(&BenchmarkConfig::paper()));
    }

    /// The real-crowds planner (the mechanisms' study's variant M): one planner in three
    /// perception modes, and under cv-0.1 exactly the reported `modes-cv-0.1` variant.
    #[test]
    fn the_best_crowds_configs_differ_only_in_perception() {
        let without_perception = |file: &str| {
            let mut config = shipped_config(file);
            config.perception = Default::default();
            as_json(&config)
        };
        let oracle = without_perception("crowds/best-oracle.toml");
        for sigma in ["0.05", "0.1"] {
            assert_eq!(
                without_perception(&format!("crowds/best-cv-{sigma}.toml")),
                oracle,
                "{sigma}"
            );
            let best = shipped_config(&format!("crowds/best-cv-{sigma}.toml"));
            assert_eq!(best.perception.observation_noise, sigma.parse::<f64>().unwrap());
        }
        assert_eq!(
            as_json(&shipped_config("crowds/best-cv-0.1.toml")),
            as_json(&shipped_config("crowds/modes-cv-0.1.toml"))
        );
        assert_eq!(oracle, without_perception("crowds/study-oracle.toml"));
        assert!(!shipped_config("crowds/best-oracle.toml").crowd.is_reactive());
    }

    #[test]
    fn shipped_study_configs_are_the_best_preset_with_growth_1_in_each_perception_mode() {
        for mode in crate::ablation::PerceptionMode::STUDY {
            let file = format!("crowds/study-{}.toml", mode.label());
            let mut best = shipped_config("ablation/11-pgif-best.toml");
            mode.apply(&mut best);
            let mut expected = as_json(&best);
            let growth = expected["methods"][0]["costs"]
                .as_array_mut()
                .unwrap()
                .iter_mut()
                .find(|c| c["kind"] == "pgif")
                .map(|c| &mut c["uncertainty"]["growth"])
                .unwrap();
            assert_eq!(*growth, 0.5);
            *growth = 1.0.into();
            assert_eq!(as_json(&shipped_config(&file)), expected, "{file}");
        }
    }

    #[test]
    fn calibrated_configs_are_the_study_s_with_calibration_on_and_both_tables() {
        for sigma in ["0.05", "0.1"] {
            let mut calibrated = shipped_config(&format!("crowds/calibrated-cv-{sigma}.toml"));
            let tables = std::mem::take(&mut calibrated.perception.calibration);
            assert!(tables.enabled, "{sigma}");
            let (paper, replay) = (tables.paper.unwrap(), tables.replay.unwrap());
            assert_eq!((paper.alpha, paper.radii.len()), (0.1, calibrated.mppi.horizon));
            assert_eq!((replay.alpha, replay.dt), (0.1, 0.4));
            let study = shipped_config(&format!("crowds/study-cv-{sigma}.toml"));
            assert_eq!(as_json(&calibrated), as_json(&study), "{sigma}");
        }
        // Off and empty, the section is left out of a written config.
        assert!(!BenchmarkConfig::paper().to_toml().contains("calibration"));
        let mut noisy = shipped_config("crowds/study-cv-0.1.toml");
        assert!(!noisy.to_toml().contains("calibration"));
        noisy.perception.calibration.enabled = true;
        let loaded = BenchmarkConfig::from_toml(&noisy.to_toml(), "n.toml");
        assert!(loaded.is_ok(), "loading checks the tables, each binary its own world's");
        assert!(
            noisy
                .perception
                .calibration
                .for_world(crate::perception::CalibrationWorld::Paper)
                .is_err()
        );
    }

    #[test]
    fn the_modes_config_is_the_study_s_with_the_hypotheses_predictor() {
        let mut modes = shipped_config("crowds/modes-cv-0.1.toml");
        let study = shipped_config("crowds/study-cv-0.1.toml");
        let cv = shipped_config("crowds/study-cv-0.1.toml").perception.predictor;
        let predictor = std::mem::replace(&mut modes.perception.predictor, cv).unwrap();
        let predictor = serde_json::to_value(&predictor).unwrap();
        assert_eq!(predictor["kind"], "hypotheses");
        assert_eq!(predictor["constant_velocity"]["window"], 10);
        assert_eq!(as_json(&modes), as_json(&study));
        // The default predictor writes no mode field.
        assert!(!study.to_toml().contains("hypotheses") && !study.to_toml().contains("turn_stride"));
    }

    fn shipped_config(file: &str) -> BenchmarkConfig {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/social-nav/configs");
        BenchmarkConfig::load(&Path::new(dir).join(file)).unwrap()
    }

    fn as_json(config: &BenchmarkConfig) -> serde_json::Value {
        serde_json::to_value(config).unwrap()
    }

    #[test]
    fn shipped_library_default_config_loads() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/social-nav/configs/library-default.toml"
        );
        let config = BenchmarkConfig::load(Path::new(path)).unwrap();
        assert!(config.mppi.shift_nominal && config.mppi.update.adaptive_temperature.is_some());
        assert_eq!(config.methods.len(), 2);
    }

    #[test]
    fn remedy_fields_load_from_toml_and_bad_values_are_named() {
        let adaptive = "name = \"pgif\"\nadaptive_weight = { threshold = 1e4, factor = 0.5, min_scale = 0.01 }\n";
        let text = shipped().replacen("name = \"pgif\"\n", adaptive, 1);
        let config = BenchmarkConfig::from_toml(&text, "a.toml").unwrap();
        let built = config.method("pgif").unwrap().build().unwrap();
        assert_eq!(built.scaled.map(|s| s.index()), Some(3));
        let bad = text.replacen("factor = 0.5", "factor = 2.0", 1);
        assert_eq!(
            BenchmarkConfig::from_toml(&bad, "b.toml").unwrap_err().field(),
            Some("adaptive_weight.factor")
        );
        // The vanilla method has no PGIF term to scale.
        let wrong = shipped().replacen("name = \"vanilla\"\n", &adaptive.replace("pgif", "vanilla"), 1);
        let err = BenchmarkConfig::from_toml(&wrong, "c.toml").unwrap_err();
        assert_eq!(err.field(), Some("adaptive_weight.term"));
        let pgif = shipped().replacen(
            "standing = { mode = \"reference\" }",
            "standing = { mode = \"reference\" }\ndiscount = 1.5",
            1,
        );
        assert_eq!(
            BenchmarkConfig::from_toml(&pgif, "d.toml").unwrap_err().field(),
            Some("pgif.discount")
        );
        let noisy = format!(
            "{}\n[perception]\nobservation_noise = -1.0\npredictor = {{ kind = \"constant_velocity\", window = 3 }}\n",
            shipped()
        );
        assert_eq!(
            BenchmarkConfig::from_toml(&noisy, "e.toml").unwrap_err().field(),
            Some("perception.observation_noise")
        );
    }

    #[test]
    fn unknown_kind_and_misspelt_field_are_named() {
        let bad_kind = shipped().replacen("kind = \"pgif\"", "kind = \"pgiff\"", 1);
        let err = BenchmarkConfig::from_toml(&bad_kind, "x.toml").unwrap_err().to_string();
        assert!(err.contains("pgiff") && err.contains("x.toml"), "{err}");
        let bad_field = shipped().replacen("temperature", "temprature", 1);
        let err = BenchmarkConfig::from_toml(&bad_field, "y.toml")
            .unwrap_err()
            .to_string();
        assert!(err.contains("temprature"), "{err}");
        let bad_value = shipped().replacen("temperature = 1000.0", "temperature = -1.0", 1);
        assert_eq!(
            BenchmarkConfig::from_toml(&bad_value, "z.toml").unwrap_err().field(),
            Some("temperature")
        );
    }
}
