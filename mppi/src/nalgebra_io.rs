//! States, commands and plans as nalgebra vectors and matrices (feature `nalgebra`), for code
//! built on nalgebra (rapier, parry, most Rust robotics). The controller works on slices; these
//! convert at the boundary, one copy each way.
//!
//! ```
//! use mppi::nalgebra_io::nalgebra::DVector;
//! use mppi::{FnCost, FnDynamics, MppiConfig, Problem, SerialBackend, Controller};
//! let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
//! let problem = Problem::new(model).with_cost(FnCost::new("to one", |x: &[f32], _u: &[f32], _t| (x[0] - 1.0).powi(2)));
//! let config = MppiConfig { samples: 64, horizon: 10, ..MppiConfig::for_bounds(&[-1.0], &[1.0]) };
//! let mut ctrl = Controller::new(config, problem, SerialBackend::default()).unwrap();
//! let command: DVector<f32> = ctrl.command_vector(&DVector::from_element(1, 0.0)).unwrap();
//! assert!(command[0] > 0.0);
//! assert_eq!(ctrl.report().optimal_matrix().shape(), (10, 1));
//! ```

pub use nalgebra;
use nalgebra::{DMatrix, DVector};

use crate::controller::Controller;
use crate::controller::SolveReport;
use crate::error::SolveError;
use crate::kernel::Backend;

impl SolveReport {
    /// [`SolveReport::command`] as a vector.
    pub fn command_vector(&self) -> DVector<f32> {
        DVector::from_column_slice(self.command())
    }

    /// [`SolveReport::optimal`] with one row per step (`horizon x channels`).
    pub fn optimal_matrix(&self) -> DMatrix<f32> {
        rows(&self.optimal, self.command().len())
    }

    /// [`SolveReport::trajectory`] with one row per costed point (`points x states`).
    pub fn trajectory_matrix(&self) -> DMatrix<f32> {
        rows(&self.trajectory, self.trajectory.len() / self.points().max(1))
    }
}

impl<B: Backend> Controller<B> {
    /// [`Controller::command`] from and to nalgebra vectors.
    pub fn command_vector(&mut self, state: &DVector<f32>) -> Result<DVector<f32>, SolveError> {
        self.command(state.as_slice()).map(DVector::from_column_slice)
    }

    /// [`Controller::nominal`] with one row per step (`horizon x channels`).
    pub fn nominal_matrix(&self) -> DMatrix<f32> {
        rows(self.nominal(), self.config().control_dim())
    }
}

/// A row-major sequence of `columns`-wide rows as a matrix.
fn rows(values: &[f32], columns: usize) -> DMatrix<f32> {
    DMatrix::from_row_slice(values.len() / columns.max(1), columns, values)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{MppiConfig, Problem, SerialBackend, SolveContext};

    #[test]
    fn matrices_hold_the_slices_row_by_row() {
        let model = crate::FnDynamics::new("pair", 2, 2, |x: &mut [f32], u: &[f32], dt| {
            x[0] += u[0] * dt;
            x[1] += u[1] * dt;
        })
        .unwrap();
        let cost = crate::FnCost::new("spread", |x: &[f32], _u: &[f32], _t| {
            (x[0] - 1.0).powi(2) + (x[1] + 1.0).powi(2)
        });
        let config = MppiConfig {
            samples: 32,
            horizon: 5,
            ..MppiConfig::for_bounds(&[-1.0, -1.0], &[1.0, 1.0])
        };
        let mut ctrl = Controller::new(config, Problem::new(model).with_cost(cost), SerialBackend::default()).unwrap();
        let report = ctrl.solve(&SolveContext::new(0.0, &[0.0, 0.0])).unwrap().clone();
        let (optimal, trajectory) = (report.optimal_matrix(), report.trajectory_matrix());
        assert_eq!((optimal.shape(), trajectory.shape()), ((5, 2), (5, 2)));
        for t in 0..5 {
            assert_eq!(
                optimal.row(t).iter().copied().collect::<Vec<_>>(),
                report.optimal[t * 2..t * 2 + 2]
            );
            assert_eq!(
                trajectory.row(t).iter().copied().collect::<Vec<_>>(),
                report.trajectory_point(t)
            );
        }
        assert_eq!(report.command_vector().as_slice(), report.command());
        assert_eq!(ctrl.nominal_matrix().shape(), (5, 2));
    }
}
