//! The fair collision and comfort metrics every driven episode gets, with the rules fixed
//! before any run (docs/episode-metrics.md):
//!
//! - *at fault by speed*: the robot moved faster than [`AT_FAULT_SPEED`] over the colliding
//!   step; *at fault by velocity* (SEAN 2.0 / HuNavSim's robot-on-person rule): the robot's
//!   velocity points into the pedestrian more than the pedestrian's points into the robot;
//!   the headline counts a collision as the robot's fault only when both rules say so.
//! - *just seen*: the pedestrian hit was first observable less than [`JUST_SEEN`] before.
//! - clearance = centre distance minus the collision distance, after every step: shares of
//!   steps under [`CLEARANCE_CLOSE`] and [`CLEARANCE_PERSONAL`], and the minimum.
//! - freezing: share of steps slower than [`FROZEN_SPEED`] farther than
//!   [`FROZEN_GOAL_DISTANCE`] from the goal; a timeout is *stopped* when every step of its
//!   last [`STOPPED_FOR`] was slower than [`FROZEN_SPEED`], else *moving*.
//! - with the passive-safety stage on ([`super::passive`]): where the pedestrian in a contact
//!   stood against the set the stage computed over the colliding step ([`SetVerdict`]), and
//!   how often the stage slowed or stopped the robot.

use mppi_harness::output::pct;
use serde::{Deserialize, Serialize};

use super::passive::{PassiveStats, SetVerdict};
use crate::driver::{EpisodeResult, Outcome};

/// Robot speed (m/s) above which a collision is the robot's fault by the speed rule.
pub const AT_FAULT_SPEED: f64 = 0.1;
/// Observation time (s) under which the pedestrian hit counts as just seen.
pub const JUST_SEEN: f64 = 1.0;
/// Clearance (m) counted as close.
pub const CLEARANCE_CLOSE: f64 = 0.2;
/// Clearance (m) inside personal space: 1.2 m between centres with the 0.55 m collision
/// distance.
pub const CLEARANCE_PERSONAL: f64 = 0.65;
/// Robot speed (m/s) under which a step counts as frozen.
pub const FROZEN_SPEED: f64 = 0.05;
/// Distance to the goal (m) beyond which a slow step counts as freezing.
pub const FROZEN_GOAL_DISTANCE: f64 = 1.0;
/// Time (s) a timed-out robot must have stood still at the end to count as stopped.
pub const STOPPED_FOR: f64 = 2.0;

/// The robot's and the pedestrian's motion at a collision.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// The pedestrian hit (the world's id).
    pub pedestrian: usize,
    /// Time of the contact (s): the end of the colliding step.
    pub time: f64,
    /// How long before the contact the pedestrian was first observable (s).
    pub seen_for: f64,
    /// The robot's speed over the colliding step (m/s).
    pub robot_speed: f64,
    /// The robot's velocity over the colliding step (m/s).
    pub robot_velocity: [f64; 2],
    /// The pedestrian's velocity at the contact (m/s).
    pub pedestrian_velocity: [f64; 2],
    /// From the robot's centre to the pedestrian's at the contact (m).
    pub offset: [f64; 2],
    /// With the passive-safety stage on: the pedestrian against its computed set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub passive: Option<SetVerdict>,
}

impl Contact {
    /// At fault by the speed rule: the robot moved faster than [`AT_FAULT_SPEED`].
    pub fn at_fault_by_speed(&self) -> bool {
        self.robot_speed > AT_FAULT_SPEED
    }

    /// At fault by the SEAN 2.0 / HuNavSim rule: the robot's velocity component towards the
    /// pedestrian exceeds the pedestrian's component towards the robot.
    pub fn at_fault_by_velocity(&self) -> bool {
        let [dx, dy] = self.offset;
        let [rx, ry] = self.robot_velocity;
        let [px, py] = self.pedestrian_velocity;
        // Both components along the same (unnormalised) line: the scale cancels.
        rx * dx + ry * dy > -(px * dx + py * dy)
    }

    /// The headline: at fault by both rules (the stricter).
    pub fn at_fault(&self) -> bool {
        self.at_fault_by_speed() && self.at_fault_by_velocity()
    }

    /// The pedestrian was first observable less than [`JUST_SEEN`] before the contact.
    pub fn just_seen(&self) -> bool {
        self.seen_for < JUST_SEEN
    }

    /// At fault by the speed rule with the passive-safety stage's `verdict` on the pedestrian.
    pub fn moving_with(&self, verdict: SetVerdict) -> bool {
        self.at_fault_by_speed() && self.passive == Some(verdict)
    }
}

/// The fair metrics of one episode.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EpisodeMetrics {
    /// The collision, if the episode ended in one.
    pub contact: Option<Contact>,
    /// Smallest clearance after any step (m); `None` if no pedestrian was ever present.
    pub min_clearance: Option<f64>,
    /// Share of steps ending with clearance under [`CLEARANCE_CLOSE`].
    pub clearance_under_0_2: f64,
    /// Share of steps ending with clearance under [`CLEARANCE_PERSONAL`].
    pub clearance_under_0_65: f64,
    /// Share of steps slower than [`FROZEN_SPEED`] ending farther than
    /// [`FROZEN_GOAL_DISTANCE`] from the goal.
    pub freezing: f64,
    /// Every step of the last [`STOPPED_FOR`] was slower than [`FROZEN_SPEED`].
    pub stopped_at_end: bool,
    /// What the passive-safety stage did, when it was on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub passive: Option<PassiveStats>,
}

/// Accumulates [`EpisodeMetrics`] step by step.
#[derive(Debug, Clone)]
pub struct MetricsMeter {
    collision_distance: f64,
    stopped_steps: usize,
    steps: usize,
    close: usize,
    personal: usize,
    frozen: usize,
    still_run: usize,
    min_clearance: Option<f64>,
    contact: Option<Contact>,
}

impl MetricsMeter {
    /// A meter for steps of `dt` with the world's `collision_distance`.
    pub fn new(dt: f64, collision_distance: f64) -> Self {
        Self {
            collision_distance,
            stopped_steps: (STOPPED_FOR / dt).round().max(1.0) as usize,
            steps: 0,
            close: 0,
            personal: 0,
            frozen: 0,
            still_run: 0,
            min_clearance: None,
            contact: None,
        }
    }

    /// One step: the robot's speed over it (m/s), its distance to the goal at the end (m)
    /// and the nearest pedestrian's centre distance at the end (m; infinite with none).
    pub fn step(&mut self, speed: f64, goal_distance: f64, nearest: f64) {
        self.steps += 1;
        let still = speed < FROZEN_SPEED;
        self.frozen += usize::from(still && goal_distance > FROZEN_GOAL_DISTANCE);
        self.still_run = if still { self.still_run + 1 } else { 0 };
        if nearest.is_finite() {
            let clearance = nearest - self.collision_distance;
            self.close += usize::from(clearance < CLEARANCE_CLOSE);
            self.personal += usize::from(clearance < CLEARANCE_PERSONAL);
            self.min_clearance = Some(self.min_clearance.map_or(clearance, |m| m.min(clearance)));
        }
    }

    /// The episode ended in `contact`.
    pub fn collided(&mut self, contact: Contact) {
        self.contact = Some(contact);
    }

    /// The metrics.
    pub fn finish(self) -> EpisodeMetrics {
        let share = |k: usize| {
            if self.steps == 0 {
                0.0
            } else {
                k as f64 / self.steps as f64
            }
        };
        EpisodeMetrics {
            contact: self.contact,
            min_clearance: self.min_clearance,
            clearance_under_0_2: share(self.close),
            clearance_under_0_65: share(self.personal),
            freezing: share(self.frozen),
            stopped_at_end: self.still_run >= self.stopped_steps,
            passive: None,
        }
    }
}

/// The fair metrics of a group of episodes, reported beside the raw rates.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FairStats {
    /// Share of episodes ending in a collision that is the robot's fault by both rules (the
    /// headline).
    pub at_fault_rate: f64,
    /// Share of episodes ending in a collision at fault by the speed rule.
    pub at_fault_speed_rate: f64,
    /// Share of episodes ending in a collision at fault by the SEAN 2.0 / HuNavSim rule.
    pub at_fault_velocity_rate: f64,
    /// Share of episodes ending in a collision with a pedestrian seen for under 1 s.
    pub just_seen_rate: f64,
    /// Mean over episodes of the share of steps with clearance under 0.2 m.
    pub clearance_under_0_2_mean: f64,
    /// Mean over episodes of the share of steps with clearance under 0.65 m.
    pub clearance_under_0_65_mean: f64,
    /// Mean over episodes (with a pedestrian present) of the smallest clearance (m).
    pub min_clearance_mean: Option<f64>,
    /// Smallest clearance over all episodes (m).
    pub min_clearance_min: Option<f64>,
    /// Mean over episodes of the freezing share of steps.
    pub freezing_mean: f64,
    /// Share of episodes timing out stopped (frozen for the last 2 s).
    pub timeout_stopped_rate: f64,
    /// Share of episodes timing out while moving.
    pub timeout_moving_rate: f64,
    /// The passive-safety stage's counts, when some episode ran it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub passive: Option<PassiveCounts>,
}

/// What the passive-safety stage did over a group of episodes: the episodes it ran in, those
/// ending in a contact faster than [`AT_FAULT_SPEED`] by [`SetVerdict`], and the steps it
/// slowed and stopped the robot.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct PassiveCounts {
    /// Episodes with the stage on.
    pub episodes: usize,
    /// Moving contacts with a pedestrian unobserved at the step's start.
    pub moving_unobserved: usize,
    /// Moving contacts with a pedestrian outside its computed set.
    pub moving_outside_set: usize,
    /// Moving contacts with a pedestrian inside its computed set (the guarantee: none).
    pub moving_inside_set: usize,
    /// Steps slowed.
    pub slowed_steps: usize,
    /// Steps stopped.
    pub stopped_steps: usize,
}

impl PassiveCounts {
    /// The counts of `episodes`; `None` when none ran the stage.
    pub fn of<'a>(episodes: impl Iterator<Item = &'a EpisodeMetrics>) -> Option<Self> {
        let mut counts: Option<Self> = None;
        for m in episodes {
            let Some(stats) = m.passive else { continue };
            let c = counts.get_or_insert_default();
            let moving = |v: SetVerdict| usize::from(m.contact.is_some_and(|k| k.moving_with(v)));
            c.episodes += 1;
            c.moving_unobserved += moving(SetVerdict::Unobserved);
            c.moving_outside_set += moving(SetVerdict::Outside);
            c.moving_inside_set += moving(SetVerdict::Inside);
            c.slowed_steps += stats.slowed;
            c.stopped_steps += stats.stopped;
        }
        counts
    }
}

impl FairStats {
    /// The header cells of [`FairStats::cells`], markdown, without the outer pipes.
    pub const HEADER: &'static str = "at fault % (speed / SEAN) | just seen % | clearance < 0.2 / < 0.65 m, % time | \
                                      min clearance mean / min, m | freezing, % steps | timeout stopped / moving %";
    /// The separator cells of [`FairStats::HEADER`].
    pub const SEPARATOR: &'static str = "---|---|---|---|---|---";

    /// Statistics of `results` (at least one).
    pub fn of(results: &[&EpisodeResult]) -> Self {
        let episodes: Vec<(&EpisodeMetrics, bool)> = results
            .iter()
            .map(|r| (&r.metrics, r.outcome == Outcome::Timeout))
            .collect();
        let n = episodes.len().max(1) as f64;
        let rate =
            |f: &dyn Fn(&EpisodeMetrics, bool) -> bool| episodes.iter().filter(|(m, t)| f(m, *t)).count() as f64 / n;
        let contact = |f: fn(&Contact) -> bool| rate(&|m, _| m.contact.as_ref().is_some_and(f));
        let mean = |f: fn(&EpisodeMetrics) -> f64| episodes.iter().map(|(m, _)| f(m)).sum::<f64>() / n;
        let clearances: Vec<f64> = episodes.iter().filter_map(|(m, _)| m.min_clearance).collect();
        Self {
            at_fault_rate: contact(Contact::at_fault),
            at_fault_speed_rate: contact(Contact::at_fault_by_speed),
            at_fault_velocity_rate: contact(Contact::at_fault_by_velocity),
            just_seen_rate: contact(Contact::just_seen),
            clearance_under_0_2_mean: mean(|m| m.clearance_under_0_2),
            clearance_under_0_65_mean: mean(|m| m.clearance_under_0_65),
            min_clearance_mean: (!clearances.is_empty())
                .then(|| clearances.iter().sum::<f64>() / clearances.len() as f64),
            min_clearance_min: clearances.iter().copied().reduce(f64::min),
            freezing_mean: mean(|m| m.freezing),
            timeout_stopped_rate: rate(&|m, t| t && m.stopped_at_end),
            timeout_moving_rate: rate(&|m, t| t && !m.stopped_at_end),
            passive: PassiveCounts::of(episodes.iter().map(|(m, _)| *m)),
        }
    }

    /// The table cells under [`FairStats::HEADER`], without the outer pipes.
    pub fn cells(&self) -> String {
        let metres = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.2}"));
        format!(
            "{} ({} / {}) | {} | {:.1} / {:.1} | {} / {} | {:.1} | {} / {}",
            pct(self.at_fault_rate),
            pct(self.at_fault_speed_rate),
            pct(self.at_fault_velocity_rate),
            pct(self.just_seen_rate),
            100.0 * self.clearance_under_0_2_mean,
            100.0 * self.clearance_under_0_65_mean,
            metres(self.min_clearance_mean),
            metres(self.min_clearance_min),
            100.0 * self.freezing_mean,
            pct(self.timeout_stopped_rate),
            pct(self.timeout_moving_rate),
        )
    }
}

impl EpisodeMetrics {
    /// The CSV columns of [`EpisodeMetrics::csv_cells`].
    pub const CSV_HEADER: &'static str = "at_fault,at_fault_speed,at_fault_velocity,just_seen,min_clearance,\
                                          clearance_under_0_2,clearance_under_0_65,freezing,stopped_at_end,\
                                          moving_unobserved,moving_outside_set,moving_inside_set,\
                                          passive_slowed,passive_stopped";

    /// One episode's CSV cells: the contact rules as 0/1 (0 without a collision), clearance
    /// (empty with no pedestrian ever present), shares, the stopped flag as 0/1, then the
    /// passive-safety stage's: a moving contact with a pedestrian unobserved, outside or
    /// inside its set as 0/1, and the steps it slowed and stopped (all 0 with the stage off).
    pub fn csv_cells(&self) -> String {
        let rule = |f: &dyn Fn(&Contact) -> bool| u8::from(self.contact.as_ref().is_some_and(f));
        let moving = |v: SetVerdict| rule(&|c: &Contact| c.moving_with(v));
        let stats = self.passive.unwrap_or_default();
        format!(
            "{},{},{},{},{},{:.6},{:.6},{:.6},{},{},{},{},{},{}",
            rule(&Contact::at_fault),
            rule(&Contact::at_fault_by_speed),
            rule(&Contact::at_fault_by_velocity),
            rule(&Contact::just_seen),
            self.min_clearance.map_or(String::new(), |c| format!("{c:.6}")),
            self.clearance_under_0_2,
            self.clearance_under_0_65,
            self.freezing,
            u8::from(self.stopped_at_end),
            moving(SetVerdict::Unobserved),
            moving(SetVerdict::Outside),
            moving(SetVerdict::Inside),
            stats.slowed,
            stats.stopped,
        )
    }
}
