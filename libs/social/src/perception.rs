//! What the planner knows about the pedestrians: the oracle's exact futures (the paper), or a
//! predictor fed with noisy observed positions (a deployable robot's view).
//!
//! Observation noise is deterministic: the observation of pedestrian `i` at observation index
//! `k` (`k = 0` is the first, `history` steps before t = 0) is its true position plus
//! `sigma * (z_x, z_y)`, where `(z_x, z_y)` are the standard normals
//! `NoiseKey::new(noise_seed ^ OBSERVATION_STREAM, k).normal_pair(i)` of the planner's
//! counter-based generator and `noise_seed` is the episode's planner noise seed.

use mppi::error::{ConfigError, ensure, ensure_non_negative};
use mppi::sampling::NoiseKey;
use mppi::{AgentPredictions, AgentState};
use mppi_predictors::{Calibrated, Calibration, MotionModel, Oracle, PredictError, Predictor, PredictorSpec, Track};
use serde::{Deserialize, Serialize};

use crate::driver::{PedestrianState, Sighting};

/// Separates the observation noise from the planner's noise of the same seed.
pub const OBSERVATION_STREAM: u64 = 0x6f62_7365_7276_6500;

/// How the planner learns where the pedestrians are and will be.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Perception {
    /// Predictor fed with the observed positions; absent: the oracle (exact predictions, the
    /// paper's setting), and the other fields are unused.
    #[serde(default)]
    pub predictor: Option<Box<dyn PredictorSpec>>,
    /// Standard deviation of the Gaussian noise on each observed coordinate (m).
    #[serde(default)]
    pub observation_noise: f64,
    /// Observation intervals of history handed to the predictor (the robot has been watching
    /// this long at t = 0; at least 1).
    #[serde(default = "default_history")]
    pub history: usize,
    /// The predictor's calibrated uncertainty, one table per world (default: none, off).
    #[serde(default, skip_serializing_if = "CalibrationTables::is_default")]
    pub calibration: CalibrationTables,
}

/// The worlds a calibration table is made for: the paper's scenes (one table per noise
/// level: the file's) and the replay of the recordings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CalibrationWorld {
    /// The paper's scenes (social-nav).
    Paper,
    /// The replay of the recordings (ethucy).
    Replay,
}

impl CalibrationWorld {
    /// The table's name in `[perception.calibration]`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Replay => "replay",
        }
    }
}

/// `[perception.calibration]`: split-conformal radii of the predictor's errors per horizon
/// step ([`mppi_predictors::conformal`]), one table per world; with `enabled`, the predictions
/// carry the table's spread (PGIF's uncertainty reads it, docs/crowds.md) and a binary refuses
/// a file without its world's table.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationTables {
    /// Whether the predictions carry the calibrated spread.
    #[serde(default)]
    pub enabled: bool,
    /// The paper world's table, at this file's observation noise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper: Option<Calibration>,
    /// The replay's table.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replay: Option<Calibration>,
}

impl CalibrationTables {
    /// Off and without tables (serialised configs omit it).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// The table of `world`.
    pub fn table(&self, world: CalibrationWorld) -> Option<&Calibration> {
        match world {
            CalibrationWorld::Paper => self.paper.as_ref(),
            CalibrationWorld::Replay => self.replay.as_ref(),
        }
    }

    /// The table `world` uses: `None` when off; an error naming the table when on and the file
    /// lacks it.
    pub fn for_world(&self, world: CalibrationWorld) -> Result<Option<&Calibration>, ConfigError> {
        if !self.enabled {
            return Ok(None);
        }
        let field = format!("perception.calibration.{}", world.name());
        self.table(world).map(Some).ok_or_else(|| {
            ConfigError::invalid(
                field,
                "missing",
                "calibration is enabled but the file has no table for this world (print one with --calibrate)",
            )
        })
    }

    /// Checks every table present.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for world in [CalibrationWorld::Paper, CalibrationWorld::Replay] {
            if let Some(t) = self.table(world) {
                t.validate().map_err(|e| {
                    ConfigError::invalid(
                        format!("perception.calibration.{}", world.name()),
                        &t.radii,
                        e.to_string(),
                    )
                })?;
            }
        }
        Ok(())
    }
}

fn default_history() -> usize {
    10
}

impl Default for Perception {
    /// The oracle.
    fn default() -> Self {
        Self {
            predictor: None,
            observation_noise: 0.0,
            history: default_history(),
            calibration: CalibrationTables::default(),
        }
    }
}

impl Perception {
    /// Whether this is the oracle (the default; serialised configs omit it).
    pub fn is_oracle(&self) -> bool {
        self.predictor.is_none()
    }

    /// Checks the fields; errors name them.
    pub fn validate(&self) -> Result<(), ConfigError> {
        ensure_non_negative("perception.observation_noise", self.observation_noise as f32)?;
        ensure(
            self.history >= 1,
            "perception.history",
            self.history,
            "must be at least 1",
        )?;
        if let Some(p) = &self.predictor {
            p.build()?;
        }
        self.calibration.validate()
    }
}

/// Fills the planner's view of the pedestrians at each step, from the perception config.
pub struct Observer {
    models: Vec<MotionModel>,
    source: Source,
}

enum Source {
    Oracle(Oracle),
    Observed {
        predictor: Box<dyn Predictor>,
        sigma: f64,
        key_seed: u64,
        history: usize,
        dt: f64,
        /// Observation times, shared by every pedestrian.
        times: Vec<f32>,
        /// Observed positions, one list per pedestrian.
        positions: Vec<Vec<[f32; 2]>>,
        /// Every mode's state of each pedestrian at the latest fill's time ([`states_now`]).
        now: AgentPredictions,
    },
}

/// Each track's state at `now` under every mode of `predictor` (its predictions at the one
/// time `now`, written into `view`); `current` gets mode 0's, the planner's current view (for
/// a single-mode predictor, `predictor.predict(track, &[now], ..)` of each track).
pub fn states_now(
    predictor: &dyn Predictor,
    tracks: &[Track<'_>],
    now: f64,
    view: &mut AgentPredictions,
    current: &mut Vec<AgentState>,
) -> Result<(), PredictError> {
    current.clear();
    current.resize(tracks.len(), AgentState::default());
    view.reset(&[now as f32], current);
    predictor.predict_all(tracks, view)?;
    current.clear();
    current.extend((0..tracks.len()).map(|i| view.at(i, 0)));
    Ok(())
}

/// The sightings of agent `i` of `view` (a [`states_now`]) observed at `position` `age` seconds
/// before now: one per mode, each with its mode's velocity now, in mode order (one sighting
/// with a single-mode predictor).
pub fn mode_sightings(
    view: &AgentPredictions,
    i: usize,
    id: usize,
    position: [f64; 2],
    age: f64,
) -> impl Iterator<Item = Sighting> + '_ {
    (0..view.modes()).map(move |m| {
        let v = view.at_mode(i, m, 0).velocity;
        let velocity = [f64::from(v[0]), f64::from(v[1])];
        Sighting {
            state: PedestrianState { id, position, velocity },
            age,
        }
    })
}

/// `predictor`, wrapped so that its predictions carry `calibration`'s spread when given.
pub fn calibrated(predictor: Box<dyn Predictor>, calibration: Option<&Calibration>) -> Box<dyn Predictor> {
    match calibration {
        Some(c) => Box::new(Calibrated {
            predictor,
            calibration: c.clone(),
        }),
        None => predictor,
    }
}

impl Observer {
    /// An observer of `models` for an episode with planner noise seed `noise_seed` and step
    /// `dt`.
    pub fn new(
        perception: &Perception,
        models: Vec<MotionModel>,
        noise_seed: u64,
        dt: f64,
    ) -> Result<Self, ConfigError> {
        let source = match &perception.predictor {
            None => Source::Oracle(Oracle::new(models.clone())),
            Some(spec) => Source::Observed {
                predictor: calibrated(
                    spec.build()?,
                    perception.calibration.for_world(CalibrationWorld::Paper)?,
                ),
                sigma: perception.observation_noise,
                key_seed: noise_seed ^ OBSERVATION_STREAM,
                history: perception.history,
                dt,
                times: Vec::new(),
                positions: vec![Vec::new(); models.len()],
                now: AgentPredictions::new(),
            },
        };
        Ok(Self { models, source })
    }

    /// The true motion models.
    pub fn models(&self) -> &[MotionModel] {
        &self.models
    }

    /// Fills `agents` for a solve at time `now` (step `step`) with prediction times `times`.
    pub fn fill(
        &mut self,
        step: usize,
        now: f64,
        times: &[f32],
        agents: &mut AgentPredictions,
    ) -> Result<(), PredictError> {
        self.fill_from(step, now, times, agents, None)
    }

    /// The last observation of every pedestrian after a fill at `now`: the oracle's is the
    /// true state now; an observed one's is the latest noisy position, the predictor's
    /// velocity now and the time since that observation, one sighting per mode of the
    /// predictor ([`mode_sightings`]).
    pub fn sightings(&self, now: f64, out: &mut Vec<Sighting>) {
        out.clear();
        let f64s = |v: [f32; 2]| [f64::from(v[0]), f64::from(v[1])];
        match &self.source {
            Source::Oracle(_) => out.extend(self.models.iter().enumerate().map(|(id, m)| {
                let (position, velocity) = m.state_at(now);
                Sighting {
                    state: PedestrianState { id, position, velocity },
                    age: 0.0,
                }
            })),
            Source::Observed {
                times,
                positions,
                now: view,
                ..
            } => {
                let age = times.last().map_or(0.0, |&t| (now - f64::from(t)).max(0.0));
                for (id, obs) in positions.iter().enumerate().filter(|(id, _)| *id < view.len()) {
                    if let Some(last) = obs.last() {
                        out.extend(mode_sightings(view, id, id, f64s(*last), age));
                    }
                }
            }
        }
    }

    /// [`Observer::fill`], observing at `now` the true positions `current` (one per model, a
    /// reactive crowd's) when given instead of the motion models; the history before t = 0
    /// always comes from the models (nobody reacts before the episode starts). The oracle
    /// reads the models only.
    pub fn fill_from(
        &mut self,
        step: usize,
        now: f64,
        times: &[f32],
        agents: &mut AgentPredictions,
        current: Option<&[[f64; 2]]>,
    ) -> Result<(), PredictError> {
        match &mut self.source {
            Source::Oracle(oracle) => {
                let current: Vec<AgentState> = self.models.iter().map(|m| m.agent_state(now)).collect();
                let tracks: Vec<Track<'_>> = (0..current.len())
                    .map(|id| Track {
                        id,
                        times: &[],
                        positions: &[],
                    })
                    .collect();
                agents.reset(times, &current);
                oracle.predict_all(&tracks, agents)
            }
            Source::Observed {
                predictor,
                sigma,
                key_seed,
                history,
                dt,
                times: seen,
                positions,
                now: view,
            } => {
                // Observations from `history` steps before t = 0 up to now, one per step.
                let first = if seen.is_empty() { 0 } else { step + *history };
                for k in first..=step + *history {
                    let t = (k as f64 - *history as f64) * *dt;
                    seen.push(t as f32);
                    let key = NoiseKey::new(*key_seed, k as u64);
                    for (i, (m, obs)) in self.models.iter().zip(positions.iter_mut()).enumerate() {
                        let p = match current {
                            Some(c) if k > *history => c[i],
                            _ => m.state_at(t).0,
                        };
                        let (zx, zy) = key.normal_pair(i as u32);
                        obs.push([
                            (p[0] + *sigma * f64::from(zx)) as f32,
                            (p[1] + *sigma * f64::from(zy)) as f32,
                        ]);
                    }
                }
                let start = seen.len() - (*history + 1).min(seen.len());
                let tracks: Vec<Track<'_>> = positions
                    .iter()
                    .enumerate()
                    .map(|(id, obs)| Track {
                        id,
                        times: &seen[start..],
                        positions: &obs[start..],
                    })
                    .collect();
                // The planner's current view: the predictor's state at `now` (for constant
                // velocity, the last observation and the estimated velocity).
                let mut current = Vec::new();
                states_now(predictor.as_ref(), &tracks, now, view, &mut current)?;
                agents.reset(times, &current);
                predictor.predict_all(&tracks, agents)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mppi_predictors::ConstantVelocity;

    fn walker() -> Vec<MotionModel> {
        vec![MotionModel::Linear {
            position: [1.0, 2.0],
            velocity: [0.5, -1.0],
        }]
    }

    #[test]
    fn noiseless_constant_velocity_recovers_a_linear_walker() {
        let perception = Perception {
            predictor: Some(Box::new(ConstantVelocity { window: 4 })),
            observation_noise: 0.0,
            history: 4,
            ..Perception::default()
        };
        let mut obs = Observer::new(&perception, walker(), 7, 0.1).unwrap();
        let mut agents = AgentPredictions::new();
        obs.fill(0, 0.0, &[0.1, 0.2], &mut agents).unwrap();
        let c = agents.current()[0];
        assert!(
            (c.position[0] - 1.0).abs() < 1e-5 && (c.velocity[1] + 1.0).abs() < 1e-4,
            "{c:?}"
        );
        obs.fill(3, 0.3, &[0.4], &mut agents).unwrap();
        let p = agents.at(0, 0);
        assert!(
            (p.position[0] - 1.2).abs() < 1e-4 && (p.position[1] - 1.6).abs() < 1e-4,
            "{p:?}"
        );
    }

    #[test]
    fn observation_noise_follows_the_stated_rule() {
        let sigma = 0.1;
        let perception = Perception {
            predictor: Some(Box::new(ConstantVelocity { window: 1 })),
            observation_noise: sigma,
            history: 2,
            ..Perception::default()
        };
        let mut obs = Observer::new(&perception, walker(), 42, 0.1).unwrap();
        let mut agents = AgentPredictions::new();
        obs.fill(0, 0.0, &[0.1], &mut agents).unwrap();
        // Observation k = 2 is at t = 0: true position (1, 2) plus the stated draw.
        let (zx, zy) = NoiseKey::new(42 ^ OBSERVATION_STREAM, 2).normal_pair(0);
        let c = agents.current()[0];
        let hand = [
            (1.0 + sigma * f64::from(zx)) as f32,
            (2.0 + sigma * f64::from(zy)) as f32,
        ];
        assert_eq!(c.position, hand);
        assert!(zx != 0.0 && zy != 0.0);
    }

    #[test]
    fn sightings_are_the_latest_observations_taken_now() {
        let mut seen = Vec::new();
        let mut agents = AgentPredictions::new();
        // The oracle: the true state now.
        let mut oracle = Observer::new(&Perception::default(), walker(), 7, 0.1).unwrap();
        oracle.fill(2, 0.2, &[0.3], &mut agents).unwrap();
        oracle.sightings(0.2, &mut seen);
        assert_eq!(seen.len(), 1);
        assert_eq!(
            (seen[0].state.id, seen[0].age, seen[0].state.velocity),
            (0, 0.0, [0.5, -1.0])
        );
        assert!((seen[0].state.position[0] - 1.1).abs() < 1e-12 && (seen[0].state.position[1] - 1.8).abs() < 1e-12);
        // Observed: the noisy position of this step and the predictor's velocity.
        let perception = Perception {
            predictor: Some(Box::new(ConstantVelocity { window: 2 })),
            observation_noise: 0.1,
            history: 3,
            ..Perception::default()
        };
        let mut observed = Observer::new(&perception, walker(), 7, 0.1).unwrap();
        observed.fill(0, 0.0, &[0.1], &mut agents).unwrap();
        observed.fill(1, 0.1, &[0.2], &mut agents).unwrap();
        observed.sightings(0.1, &mut seen);
        let Source::Observed { positions, .. } = &observed.source else {
            unreachable!("a predictor observes")
        };
        let last = positions[0].last().unwrap();
        assert_eq!(seen[0].state.position, [f64::from(last[0]), f64::from(last[1])]);
        let v = agents.current()[0].velocity;
        assert_eq!(seen[0].state.velocity, [f64::from(v[0]), f64::from(v[1])]);
        assert!(seen[0].age.abs() < 1e-6, "{:?}", seen[0]);
    }

    #[test]
    fn every_mode_is_predicted_and_sighted() {
        use mppi_predictors::{Hypotheses, Mode};
        let perception = Perception {
            predictor: Some(Box::new(Hypotheses::default())),
            history: 4,
            ..Perception::default()
        };
        let mut observer = Observer::new(&perception, walker(), 7, 0.1).unwrap();
        let mut agents = AgentPredictions::new();
        observer.fill(2, 0.2, &[0.3, 0.4], &mut agents).unwrap();
        assert_eq!(agents.modes(), 3);
        let mut seen = Vec::new();
        observer.sightings(0.2, &mut seen);
        assert_eq!(seen.len(), 3);
        // Observed now, so every mode's velocity now is the estimate's: the walker's.
        for s in &seen {
            assert!(
                (s.state.velocity[0] - 0.5).abs() < 1e-4 && (s.state.velocity[1] + 1.0).abs() < 1e-4,
                "{s:?}"
            );
            assert_eq!(
                (s.state.id, s.state.position),
                (seen[0].state.id, seen[0].state.position)
            );
        }
        // The current state and mode 0 are the constant-velocity prediction; the stopping
        // mode lags behind it.
        let c = agents.current()[0];
        assert!(
            (c.position[0] - 1.1).abs() < 1e-5 && (c.position[1] - 1.8).abs() < 1e-5,
            "{c:?}"
        );
        let stop = Mode::ALL.iter().position(|m| *m == Mode::Stopping).unwrap();
        let (cv, slow) = (agents.at_mode(0, 0, 1), agents.at_mode(0, stop, 1));
        assert!((cv.position[1] - 1.6).abs() < 1e-5, "{cv:?}");
        assert!(slow.position[1] > cv.position[1] + 0.01, "{slow:?}");
    }

    fn table() -> Calibration {
        Calibration {
            alpha: 0.1,
            dt: 0.1,
            radii: vec![0.3, 0.5],
            samples: vec![100, 100],
        }
    }

    #[test]
    fn calibration_is_refused_without_the_world_s_table_and_carried_with_it() {
        let mut perception = Perception {
            predictor: Some(Box::new(ConstantVelocity { window: 2 })),
            calibration: CalibrationTables {
                enabled: true,
                paper: None,
                replay: Some(table()),
            },
            ..Perception::default()
        };
        let err = Observer::new(&perception, walker(), 7, 0.1).err().unwrap();
        assert_eq!(err.field(), Some("perception.calibration.paper"));
        assert_eq!(
            perception.calibration.for_world(CalibrationWorld::Replay),
            Ok(Some(&table()))
        );
        perception.calibration.paper = Some(table());
        let mut observer = Observer::new(&perception, walker(), 7, 0.1).unwrap();
        let mut agents = AgentPredictions::new();
        observer.fill(0, 0.0, &[0.1, 0.2], &mut agents).unwrap();
        let f = (-2.0 * 0.1f64.ln()).sqrt();
        assert_eq!(agents.spread(), Some(&[(0.3 / f) as f32, (0.5 / f) as f32][..]));
        // Off, the tables are kept but unused; a bad table is named.
        perception.calibration.enabled = false;
        let mut observer = Observer::new(&perception, walker(), 7, 0.1).unwrap();
        observer.fill(0, 0.0, &[0.1, 0.2], &mut agents).unwrap();
        assert_eq!(agents.spread(), None);
        perception.calibration.replay.as_mut().unwrap().alpha = 1.0;
        assert_eq!(
            perception.validate().unwrap_err().field(),
            Some("perception.calibration.replay")
        );
    }

    #[test]
    fn bad_fields_are_named() {
        let p = Perception {
            observation_noise: -0.1,
            ..Perception::default()
        };
        assert_eq!(p.validate().unwrap_err().field(), Some("perception.observation_noise"));
        let p = Perception {
            history: 0,
            ..Perception::default()
        };
        assert_eq!(p.validate().unwrap_err().field(), Some("perception.history"));
    }
}
