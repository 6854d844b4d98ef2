//! Where the recorded pedestrians really are at any time, for collision checking and
//! clearance: linear interpolation between consecutive annotations of a track. Never given
//! to the planner (it sees an [`crate::observation::Observation`]).

use crate::Dataset;

/// The recording's pedestrians at arbitrary times.
#[derive(Debug, Clone, Copy)]
pub struct GroundTruth<'a> {
    data: &'a Dataset,
}

impl<'a> GroundTruth<'a> {
    /// Ground truth of `data`.
    pub fn new(data: &'a Dataset) -> Self {
        Self { data }
    }

    /// Pedestrian `index` at `time` (s): linear between the annotations around `time` (across
    /// a gap in its track too), `None` before its first or after its last annotation (absent
    /// from the scene) or for an unknown index.
    pub fn position(&self, index: usize, time: f64) -> Option<[f64; 2]> {
        self.state(index, time).map(|s| s.0)
    }

    /// Position and velocity of pedestrian `index` at `time`: the position of
    /// [`GroundTruth::position`] and the slope of the interpolated segment it lies on (the
    /// last segment at the last annotation; zero for a single annotation).
    pub fn state(&self, index: usize, time: f64) -> Option<([f64; 2], [f64; 2])> {
        let p = self.data.pedestrians.get(index)?;
        let ft = &self.data.frame_times;
        let (first, last) = (*p.frames.first()?, *p.frames.last()?);
        if time < ft[first] || time > ft[last] {
            return None;
        }
        let xy = |k: usize| [f64::from(p.positions[k][0]), f64::from(p.positions[k][1])];
        let slope = |k: usize| {
            let (a, b) = (xy(k - 1), xy(k));
            let span = ft[p.frames[k]] - ft[p.frames[k - 1]];
            [(b[0] - a[0]) / span, (b[1] - a[1]) / span]
        };
        // First annotation strictly after `time`; `time` is within the track, so 1..=len.
        let after = p.frames.partition_point(|&f| ft[f] <= time);
        if after == p.frames.len() {
            let velocity = if after > 1 { slope(after - 1) } else { [0.0; 2] };
            return Some((xy(after - 1), velocity));
        }
        let (t0, t1) = (ft[p.frames[after - 1]], ft[p.frames[after]]);
        let (a, b) = (xy(after - 1), xy(after));
        let s = (time - t0) / (t1 - t0);
        Some(([a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])], slope(after)))
    }

    /// Every pedestrian present at `time`, in order of index, written into `out`.
    pub fn positions(&self, time: f64, out: &mut Vec<[f64; 2]>) {
        out.clear();
        out.extend((0..self.data.pedestrians.len()).filter_map(|i| self.position(i, time)));
    }

    /// The pedestrian present at `time` nearest to `point` and its distance (the lowest index
    /// among ties); `None` with none present.
    pub fn closest(&self, time: f64, point: [f64; 2]) -> Option<(usize, f64)> {
        (0..self.data.pedestrians.len())
            .filter_map(|i| {
                self.position(i, time)
                    .map(|p| (i, (p[0] - point[0]).hypot(p[1] - point[1])))
            })
            .fold(None, |best, c| match best {
                Some((_, d)) if d <= c.1 => best,
                _ => Some(c),
            })
    }

    /// Distance from `point` to the nearest pedestrian present at `time` (infinite with none).
    pub fn nearest(&self, time: f64, point: [f64; 2]) -> f64 {
        self.closest(time, point).map_or(f64::INFINITY, |c| c.1)
    }

    /// Time (s) of pedestrian `index`'s last annotation, when it leaves the scene.
    pub fn last_seen(&self, index: usize) -> Option<f64> {
        let p = self.data.pedestrians.get(index)?;
        Some(self.data.frame_times[*p.frames.last()?])
    }

    /// Time (s) of pedestrian `index`'s first annotation, when the planner can first see it.
    pub fn first_seen(&self, index: usize) -> Option<f64> {
        let p = self.data.pedestrians.get(index)?;
        Some(self.data.frame_times[*p.frames.first()?])
    }
}
