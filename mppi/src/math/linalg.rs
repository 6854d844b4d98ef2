//! The core's small dense linear algebra, in f64 on row-major slices: the Cholesky factor and
//! inverse of a channel covariance (at most 16 x 16) and the least-squares fit behind the
//! Savitzky-Golay coefficients (a window of a few dozen values). Sizes this small need no
//! blocking or pivoting library, and the core stays free of one.

/// The lower Cholesky factor `L` of the symmetric `n x n` matrix `a` (`a = L L^T`), row-major
/// with zeros above the diagonal; `None` unless `a` is positive definite.
pub fn cholesky(a: &[f64], n: usize) -> Option<Vec<f64>> {
    assert_eq!(a.len(), n * n, "cholesky: a is not n x n");
    let mut l = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            let dot: f64 = (0..j).map(|k| l[i * n + k] * l[j * n + k]).sum();
            let rest = a[i * n + j] - dot;
            if i == j {
                // Also fails on NaN.
                if rest.is_nan() || rest <= 0.0 {
                    return None;
                }
                l[i * n + i] = rest.sqrt();
            } else {
                l[i * n + j] = rest / l[j * n + j];
            }
        }
    }
    Some(l)
}

/// The inverse of `L L^T` from its lower Cholesky factor `l` (`n x n`, row-major).
pub fn inverse_from_cholesky(l: &[f64], n: usize) -> Vec<f64> {
    // Column j of the inverse solves L L^T x = e_j: forward, then backward substitution.
    let mut inverse = vec![0.0; n * n];
    let mut y = vec![0.0; n];
    for j in 0..n {
        for i in 0..n {
            let e = if i == j { 1.0 } else { 0.0 };
            y[i] = (e - (0..i).map(|k| l[i * n + k] * y[k]).sum::<f64>()) / l[i * n + i];
        }
        for i in (0..n).rev() {
            let x = (y[i] - (i + 1..n).map(|k| l[k * n + i] * inverse[k * n + j]).sum::<f64>()) / l[i * n + i];
            inverse[i * n + j] = x;
        }
    }
    inverse
}

/// Row 0 of the least-squares solution operator of the full-column-rank `m x n` matrix `a`
/// (`m >= n`, row-major): the weights `w` with `w . b` the first coefficient of the
/// least-squares solution of `a x = b`, for every `b`. Computed from the thin QR factorisation
/// `a = Q R` (modified Gram-Schmidt, re-orthogonalised once): `w = Q R^-T e_0`.
pub fn least_squares_first_row(a: &[f64], m: usize, n: usize) -> Vec<f64> {
    assert!(
        a.len() == m * n && m >= n,
        "least_squares_first_row: a is not m x n with m >= n"
    );
    // Columns of Q, each of length m, and R (n x n, upper).
    let mut q: Vec<Vec<f64>> = (0..n).map(|j| (0..m).map(|i| a[i * n + j]).collect()).collect();
    let mut r = vec![0.0; n * n];
    for j in 0..n {
        // Twice, so that the columns stay orthogonal to working precision.
        for _ in 0..2 {
            for k in 0..j {
                let dot: f64 = q[k].iter().zip(&q[j]).map(|(a, b)| a * b).sum();
                r[k * n + j] += dot;
                let (done, rest) = q.split_at_mut(j);
                rest[0].iter_mut().zip(&done[k]).for_each(|(v, u)| *v -= dot * u);
            }
        }
        let norm = q[j].iter().map(|v| v * v).sum::<f64>().sqrt();
        r[j * n + j] = norm;
        q[j].iter_mut().for_each(|v| *v /= norm);
    }
    // R^T y = e_0 by forward substitution (R^T is lower triangular).
    let mut y = vec![0.0; n];
    for i in 0..n {
        let e = if i == 0 { 1.0 } else { 0.0 };
        y[i] = (e - (0..i).map(|k| r[k * n + i] * y[k]).sum::<f64>()) / r[i * n + i];
    }
    (0..m).map(|row| (0..n).map(|j| q[j][row] * y[j]).sum()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_of_a_hand_factorised_matrix() {
        // [[4, 2], [2, 5]] = L L^T with L = [[2, 0], [1, 2]].
        let l = cholesky(&[4.0, 2.0, 2.0, 5.0], 2).unwrap();
        assert_eq!(l, vec![2.0, 0.0, 1.0, 2.0]);
        // Its inverse is [[5, -2], [-2, 4]] / 16.
        let inv = inverse_from_cholesky(&l, 2);
        for (got, want) in inv.iter().zip([5.0 / 16.0, -2.0 / 16.0, -2.0 / 16.0, 4.0 / 16.0]) {
            assert!((got - want).abs() < 1e-15, "{inv:?}");
        }
    }

    #[test]
    fn indefinite_and_singular_matrices_have_no_factor() {
        assert!(cholesky(&[1.0, 2.0, 2.0, 1.0], 2).is_none());
        assert!(cholesky(&[1.0, 1.0, 1.0, 1.0], 2).is_none());
        assert!(cholesky(&[f64::NAN], 1).is_none());
    }

    #[test]
    fn least_squares_first_row_of_a_line_fit() {
        // Fitting c0 + c1 t at t = -1, 0, 1: c0 is the mean, so the weights are 1/3 each.
        let a = [1.0, -1.0, 1.0, 0.0, 1.0, 1.0];
        let w = least_squares_first_row(&a, 3, 2);
        assert!(w.iter().all(|v| (v - 1.0 / 3.0).abs() < 1e-15), "{w:?}");
        // Exact for data on a line: 2 + 3 t gives c0 = 2.
        let b = [-1.0, 2.0, 5.0];
        assert!((w.iter().zip(b).map(|(w, b)| w * b).sum::<f64>() - 2.0).abs() < 1e-14);
    }
}

/// The f32 results the controller uses against faer's, which produced every table before the
/// core had its own: over every Savitzky-Golay window and order up to window 31, and over
/// random covariances of every size.
#[cfg(test)]
mod faer_agreement {
    use faer::linalg::solvers::{DenseSolveCore, SolveLstsq};
    use faer::{Mat, Side};

    use crate::config::SavitzkyGolay;
    use crate::sampling::NoiseShape;
    use crate::update::coefficients;

    fn faer_coefficients(sg: SavitzkyGolay) -> Vec<f32> {
        let m = (sg.window / 2) as f64;
        let vandermonde = Mat::<f64>::from_fn(sg.window, sg.order + 1, |i, j| (i as f64 - m).powi(j as i32));
        let identity = Mat::<f64>::from_fn(sg.window, sg.window, |i, j| if i == j { 1.0 } else { 0.0 });
        let fit = vandermonde.qr().solve_lstsq(&identity);
        (0..sg.window).map(|i| fit[(0, i)] as f32).collect()
    }

    /// The shipped filter (window 9, order 3: the library default) has faer's bits; up to
    /// order 8 every window to 31 agrees within two f32 roundings of the largest coefficient
    /// (the two QR algorithms round differently in f64). Above that faer's unscaled fit loses
    /// digits, so every order is checked against what the coefficients mean instead: they
    /// reproduce every polynomial of the filter's degree.
    #[test]
    fn savitzky_golay_coefficients_match_faer() {
        let shipped = SavitzkyGolay { window: 9, order: 3 };
        assert_eq!(coefficients(shipped), faer_coefficients(shipped));
        for window in (3..=31).step_by(2) {
            for order in 0..window {
                let sg = SavitzkyGolay { window, order };
                let ours = coefficients(sg);
                if order <= 8 {
                    let faer = faer_coefficients(sg);
                    let largest = faer.iter().fold(0.0f32, |m, c| m.max(c.abs()));
                    for (ours, faer) in ours.iter().zip(faer) {
                        assert!(
                            (ours - faer).abs() <= 2.0 * f32::EPSILON * largest,
                            "{sg:?}: {ours:e} vs {faer:e}"
                        );
                    }
                }
                let m = (window / 2) as f64;
                for power in 0..=order {
                    let moment: f64 = ours
                        .iter()
                        .enumerate()
                        .map(|(i, &c)| f64::from(c) * ((i as f64 - m) / m).powi(power as i32))
                        .sum();
                    let want = if power == 0 { 1.0 } else { 0.0 };
                    assert!((moment - want).abs() < 1e-5, "{sg:?}, power {power}: {moment}");
                }
            }
        }
    }

    /// A random symmetric positive definite `n x n` matrix `B B^T + n I / 4` in f32.
    fn covariance(n: usize, seed: u64) -> Vec<Vec<f32>> {
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
        };
        let b: Vec<f32> = (0..n * n).map(|_| next()).collect();
        let mut a = vec![vec![0.0f32; n]; n];
        for i in 0..n {
            for j in 0..=i {
                let v: f32 = (0..n).map(|k| b[i * n + k] * b[j * n + k]).sum::<f32>()
                    + if i == j { n as f32 / 4.0 } else { 0.0 };
                a[i][j] = v;
                a[j][i] = v;
            }
        }
        a
    }

    #[test]
    fn covariance_factor_and_inverse_match_faer_bit_for_bit() {
        let mut differ = Vec::new();
        for n in 1..=16 {
            for seed in 0..20 {
                let cov = covariance(n, seed);
                let shape = NoiseShape::new(&vec![1.0; n], Some(&cov), 0.0).unwrap();
                let llt = Mat::<f64>::from_fn(n, n, |i, j| f64::from(cov[i][j]))
                    .llt(Side::Lower)
                    .unwrap();
                let (l, inverse) = (llt.L(), llt.inverse());
                let same = (0..n).all(|i| {
                    (0..n).all(|j| {
                        let want = if j <= i { l[(i, j)] as f32 } else { 0.0 };
                        shape.factor()[i * n + j] == want && shape.precision(i, j) == inverse[(i, j)] as f32
                    })
                });
                if !same {
                    differ.push((n, seed));
                }
            }
        }
        assert!(differ.is_empty(), "differ from faer: {differ:?}");
    }
}
