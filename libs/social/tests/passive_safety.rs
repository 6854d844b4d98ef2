//! The passive-safety stage in the episode driver: its guarantee on staged encounters with a
//! planner blind to the pedestrians (only the stage sees them), the ambush, the contacts it
//! cannot prevent counted by kind, and an idle stage changing nothing.

use mppi::{AgentPredictions, SerialBackend};
use mppi_predictors::PredictError;
use mppi_social::benchmark::noise_seed;
use mppi_social::config::BenchmarkConfig;
use mppi_social::driver::Outcome;
use mppi_social::driver::metrics::Contact;
use mppi_social::driver::passive::{ReachModel, SetVerdict};
use mppi_social::driver::{
    CommandFilter, Driven, FilterInput, NoFilter, PassiveSafetyConfig, PedestrianState, Setup, Sighting, World, drive,
};
use mppi_social::episode::{Recording, run_episode};
use mppi_social::scenario::{Level, generate};

const DT: f64 = 0.1;

/// What the stage is told of a walker.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Seen {
    /// Its true state at the observation time.
    Truly,
    /// Nothing.
    Hidden,
    /// This position instead (a sensor error).
    Misplaced([f64; 2]),
}

#[derive(Debug, Clone, Copy)]
struct Walker {
    start: [f64; 2],
    velocity: [f64; 2],
    seen: Seen,
}

impl Walker {
    fn at(&self, time: f64) -> [f64; 2] {
        [
            self.start[0] + self.velocity[0] * time,
            self.start[1] + self.velocity[1] * time,
        ]
    }
}

/// Walkers at constant velocities; the robot at the origin heading along +x for (8, 0). The
/// planner sees no one; the stage gets observations taken every `stride` steps.
struct Walkers {
    walkers: Vec<Walker>,
    stride: usize,
    now: f64,
    observed_at: f64,
}

impl Walkers {
    fn new(walkers: Vec<Walker>, stride: usize) -> Self {
        Self {
            walkers,
            stride,
            now: 0.0,
            observed_at: 0.0,
        }
    }
}

impl World for Walkers {
    fn start_pose(&self) -> [f64; 3] {
        [0.0, 0.0, 0.0]
    }
    fn goal(&self) -> [f64; 2] {
        [8.0, 0.0]
    }
    fn max_steps(&self) -> usize {
        80
    }
    fn observe(
        &mut self,
        step: usize,
        now: f64,
        times: &[f32],
        agents: &mut AgentPredictions,
    ) -> Result<(), PredictError> {
        self.now = now;
        self.observed_at = (step - step % self.stride) as f64 * DT;
        agents.reset(times, &[]);
        Ok(())
    }
    fn pedestrians(&self, time: f64, out: &mut Vec<PedestrianState>) {
        out.clear();
        out.extend(self.walkers.iter().enumerate().map(|(id, w)| PedestrianState {
            id,
            position: w.at(time),
            velocity: w.velocity,
        }));
    }
    fn first_seen(&self, _: usize) -> Option<f64> {
        Some(0.0)
    }
    fn sightings(&self, out: &mut Vec<Sighting>) {
        out.clear();
        out.extend(self.walkers.iter().enumerate().filter_map(|(id, w)| {
            let position = match w.seen {
                Seen::Truly => w.at(self.observed_at),
                Seen::Hidden => return None,
                Seen::Misplaced(p) => p,
            };
            let velocity = w.velocity;
            Some(Sighting {
                state: PedestrianState { id, position, velocity },
                age: self.now - self.observed_at,
            })
        }));
    }
}

/// The paper config with fewer samples (the planner only needs to drive at the goal) and the
/// stage as given.
fn config(passive_safety: PassiveSafetyConfig) -> BenchmarkConfig {
    let mut config = BenchmarkConfig::paper();
    config.mppi.samples = 64;
    config.passive_safety = passive_safety;
    config
}

/// The stage on with pedestrians up to 1.5 m/s, the given reach model, no observation noise.
fn stage(reach: ReachModel) -> PassiveSafetyConfig {
    PassiveSafetyConfig {
        enabled: true,
        reach,
        max_speed: 1.5,
        max_acceleration: 1.0,
        velocity_error: 0.2,
        ..PassiveSafetyConfig::default()
    }
}

fn run(config: &BenchmarkConfig, world: &mut Walkers) -> Driven {
    run_filtered(config, world, &mut NoFilter)
}

fn run_filtered(config: &BenchmarkConfig, world: &mut Walkers, filter: &mut dyn CommandFilter) -> Driven {
    let setup = Setup {
        config,
        method: config.method("vanilla").unwrap(),
        noise_seed: 3,
    };
    drive(&setup, world, SerialBackend::default(), filter, &mut []).unwrap()
}

/// A filter that replaces every command with full speed straight ahead.
struct Rush;

impl CommandFilter for Rush {
    fn filter(&mut self, _: &FilterInput<'_>) -> Option<[f64; 2]> {
        Some([2.0, 0.0])
    }
}

/// A walker at `speed` (m/s) heading `angle` (rad) that would be at `(x, 0)` after `time`.
fn crossing(x: f64, time: f64, speed: f64, angle: f64) -> Walker {
    let velocity = [speed * angle.cos(), speed * angle.sin()];
    Walker {
        start: [x - velocity[0] * time, -velocity[1] * time],
        velocity,
        seen: Seen::Truly,
    }
}

/// Twelve headings, two speeds, two meeting points on the robot's line.
fn encounters() -> Vec<Walker> {
    let mut out = Vec::new();
    for k in 0..12 {
        let angle = f64::from(k) * std::f64::consts::PI / 6.0 + 0.1;
        for (x, speed) in [(2.5, 1.4), (4.0, 0.8)] {
            out.push(crossing(x, 2.0, speed, angle));
        }
    }
    out
}

fn moving_contact(driven: &Driven) -> Option<Contact> {
    driven.result.metrics.contact.filter(Contact::at_fault_by_speed)
}

#[test]
fn no_moving_contact_with_a_pedestrian_inside_its_set() {
    let encounters = encounters();
    // Unguarded, the blind planner drives into many of them.
    let unguarded = config(PassiveSafetyConfig::default());
    let hits = encounters
        .iter()
        .filter(|w| moving_contact(&run(&unguarded, &mut Walkers::new(vec![**w], 1))).is_some())
        .count();
    assert!(hits >= 6, "only {hits} moving contacts without the stage");
    for reach in [ReachModel::Speed, ReachModel::Acceleration] {
        // Observations every step and every 4 steps (0.3 s old at the most).
        for stride in [1, 4] {
            for w in &encounters {
                let driven = run(&config(stage(reach)), &mut Walkers::new(vec![*w], stride));
                let metrics = &driven.result.metrics;
                if let Some(c) = metrics.contact {
                    assert!(c.robot_speed <= 0.1, "{reach:?} stride {stride} {w:?}: {c:?}");
                    assert_eq!(c.passive, Some(SetVerdict::Inside));
                }
                assert!(metrics.passive.is_some());
            }
        }
    }
}

#[test]
fn a_pedestrian_walking_into_the_robot_from_the_side_meets_it_at_rest() {
    // Crossing the robot's line at x = 2 after 1.5 s, from the left at 1.2 m/s.
    let ambush = crossing(2.0, 1.5, 1.2, -std::f64::consts::FRAC_PI_2);
    let unguarded = run(
        &config(PassiveSafetyConfig::default()),
        &mut Walkers::new(vec![ambush], 1),
    );
    let hit = moving_contact(&unguarded).expect("the blind robot drives into the walker");
    assert!(hit.passive.is_none());
    let guarded = run(&config(stage(ReachModel::Speed)), &mut Walkers::new(vec![ambush], 1));
    assert_eq!(guarded.result.outcome, Outcome::Collision);
    let contact = guarded.result.metrics.contact.unwrap();
    assert_eq!(contact.robot_speed, 0.0);
    assert_eq!(contact.passive, Some(SetVerdict::Inside));
    let stats = guarded.result.metrics.passive.unwrap();
    assert!(stats.stopped > 0, "{stats:?}");
}

#[test]
fn contacts_the_stage_cannot_prevent_are_counted_by_kind() {
    let standing = |seen| Walker {
        start: [3.0, 0.0],
        velocity: [0.0, 0.0],
        seen,
    };
    let guarded = config(stage(ReachModel::Speed));
    for (seen, verdict) in [
        (Seen::Hidden, SetVerdict::Unobserved),
        (Seen::Misplaced([3.0, 20.0]), SetVerdict::Outside),
    ] {
        let driven = run(&guarded, &mut Walkers::new(vec![standing(seen)], 1));
        let contact = moving_contact(&driven).expect("a moving contact");
        assert!(contact.moving_with(verdict), "{contact:?}");
        assert!(driven.result.metrics.csv_cells().contains(match verdict {
            SetVerdict::Unobserved => ",1,0,0,",
            _ => ",0,1,0,",
        }));
    }
    // Seen where it stands, it is never reached while moving.
    let driven = run(&guarded, &mut Walkers::new(vec![standing(Seen::Truly)], 1));
    assert!(moving_contact(&driven).is_none(), "{:?}", driven.result.metrics.contact);
}

#[test]
fn the_stage_runs_after_the_filter() {
    let standing = Walker {
        start: [3.0, 0.0],
        velocity: [0.0, 0.0],
        seen: Seen::Truly,
    };
    let rushed = run_filtered(
        &config(PassiveSafetyConfig::default()),
        &mut Walkers::new(vec![standing], 1),
        &mut Rush,
    );
    assert!(moving_contact(&rushed).is_some_and(|c| c.robot_speed > 1.9));
    let guarded = config(stage(ReachModel::Speed));
    let driven = run_filtered(&guarded, &mut Walkers::new(vec![standing], 1), &mut Rush);
    assert_eq!(driven.result.outcome, Outcome::Timeout);
    // It drove at the filter's 2 m/s until it had to slow, then stood where a step's reach of
    // the pedestrian (1.5 m/s for 0.1 s) plus the collision distance ends: 0.7 m off.
    let last = driven.trajectory.last().unwrap();
    assert!((3.0 - last[0] - 0.7).abs() < 1e-6, "{last:?}");
    assert!(
        driven
            .result
            .metrics
            .passive
            .is_some_and(|s| s.slowed >= 1 && s.stopped > 0)
    );
}

#[test]
fn an_idle_stage_changes_no_command_and_is_left_out_of_the_config() {
    let config = BenchmarkConfig::paper();
    let scene = generate(Level::Hard, 1);
    let method = config.method("pgif").unwrap();
    let trace = Recording {
        trace: true,
        ..Recording::default()
    };
    let episode = |c: &BenchmarkConfig| {
        let e = run_episode(c, method, &scene, noise_seed(1, 0), SerialBackend::default(), trace).unwrap();
        (e.trace.unwrap().robot, e.result.metrics)
    };
    let plain = episode(&config);
    // Off, whatever the other fields say.
    let mut off = BenchmarkConfig::paper();
    off.passive_safety = PassiveSafetyConfig {
        max_speed: 0.1,
        ..stage(ReachModel::Acceleration)
    };
    off.passive_safety.enabled = false;
    assert_eq!(episode(&off), plain);
    // On with sets too small to meet the robot, the commands are the same; only the stats show.
    let mut tiny = BenchmarkConfig::paper();
    tiny.passive_safety = PassiveSafetyConfig {
        max_speed: 1e-9,
        ..stage(ReachModel::Speed)
    };
    let (robot, metrics) = episode(&tiny);
    assert_eq!(robot, plain.0);
    assert!(metrics.passive.is_some_and(|s| s.slowed + s.stopped == 0));
    // The default section is not written; a set one is, and reads back.
    assert!(!config.to_toml().contains("passive_safety"));
    let text = tiny.to_toml();
    assert!(text.contains("[passive_safety]"), "{text}");
    let back = BenchmarkConfig::from_toml(&text, "tiny.toml").unwrap();
    assert_eq!(back.passive_safety, tiny.passive_safety);
}
