//! A mode-wise certificate of asymptotic stability for mechanical systems.
//!
//! For $M\ddot q + C\dot q + Kq = 0$ with $M \succ 0$, $K \succ 0$ and $C \succeq 0$ symmetric, an
//! eigenvalue on the imaginary axis exists if and only if some undamped mode $\phi$,
//! $K\phi = \omega^2M\phi$, has $C\phi = 0$ (multiply $(\lambda^2M + \lambda C + K)\phi = 0$ by
//! $\bar\phi^T$: with $\lambda = i\omega$ the imaginary part is $\omega\,\bar\phi^TC\phi = 0$, so
//! $C\phi = 0$ for $C \succeq 0$). So the system is asymptotically stable if and only if the modal
//! damping $\Phi^TC\Phi$ is positive definite on every eigenspace of $(K, M)$.
//!
//! Unlike the eigenvalues of the state matrix, whose real parts are lost in rounding when a mode
//! is nearly undamped ($|\mathrm{Re}\,\lambda| \ll \varepsilon\|A\|$), this test compares damping
//! with damping: a car whose dampers are all $10^{-9}$ N s/m is certified stable, and a car with
//! an exactly undamped mode is reported with that mode's eigenvalue $i\omega$.
//!
//! A mode is called undamped only when its modal damping $\phi^TC\phi$ is zero to the rounding
//! of its own terms, $|\phi|^T|C|\,|\phi|$: a body of tiny inertia makes $M^{-1/2}CM^{-1/2}$ huge
//! in one direction, and against that norm the damping of every other mode vanishes, though each
//! is damped by its own dampers.

use nalgebra::{DMatrix, SymmetricEigen};

/// The verdict of [`modal_certificate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Modal {
    /// Every eigenspace of $(K, M)$ is damped by a margin well above rounding: stable.
    Stable,
    /// An undamped mode of angular frequency $\omega$ \[rad/s\]: eigenvalues $\pm i\omega$.
    Undamped { frequency: f64 },
    /// The test does not apply ($C$ or $K$ not symmetric semi-definite) or cannot tell.
    Undecided,
}

/// Relative gap below which two undamped eigenvalues $\omega^2$ are one eigenspace: eigenvectors
/// of eigenvalues this far apart are computed to $\varepsilon/10^{-5}$, whose square is far
/// below [`DAMPED`].
const CLUSTER: f64 = 1e-5;
/// A block of the modal damping is certified positive when its smallest eigenvalue exceeds this
/// fraction of $\|\tilde C\|_F$ (rounding makes errors of order $\varepsilon\|\tilde C\|$).
const DAMPED: f64 = 1e-10;
/// Below this fraction of $\|\tilde C\|_F$ a block's smallest eigenvalue is zero to rounding.
const UNDAMPED: f64 = 1e3 * f64::EPSILON;

/// The mode-wise stability certificate of $M\ddot q + C\dot q + Kq = 0$ (module docs).
pub(crate) fn modal_certificate(
    mass: &DMatrix<f64>,
    damping: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
) -> Modal {
    let n = mass.nrows();
    let all_finite = |m: &DMatrix<f64>| m.iter().all(|v| v.is_finite());
    if n == 0 || !(all_finite(mass) && all_finite(damping) && all_finite(stiffness)) {
        return Modal::Undecided;
    }
    let symmetric = |m: &DMatrix<f64>| {
        let scale = m.norm();
        (0..n).all(|i| (0..i).all(|j| (m[(i, j)] - m[(j, i)]).abs() <= 1e-12 * scale))
    };
    if !(symmetric(mass) && symmetric(damping) && symmetric(stiffness)) {
        return Modal::Undecided;
    }
    let Some(chol) = mass.clone().cholesky() else {
        return Modal::Undecided;
    };
    let l = chol.l();
    // X = L^-1 Y L^-T, symmetrised
    let congruence = |y: &DMatrix<f64>| -> Option<DMatrix<f64>> {
        let left = l.solve_lower_triangular(y)?;
        let x = l.solve_lower_triangular(&left.transpose())?;
        Some((&x + x.transpose()) * 0.5)
    };
    let (Some(k), Some(c)) = (congruence(stiffness), congruence(damping)) else {
        return Modal::Undecided;
    };
    let c_norm = c.norm();
    // C must be positive semi-definite for the test to apply.
    let c_eig = SymmetricEigen::new(c);
    if c_eig.eigenvalues.iter().any(|&v| v < -UNDAMPED * c_norm) {
        return Modal::Undecided;
    }
    let k_eig = SymmetricEigen::new(k);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| k_eig.eigenvalues[a].total_cmp(&k_eig.eigenvalues[b]));
    let largest = k_eig.eigenvalues[order[n - 1]];
    if k_eig.eigenvalues[order[0]] <= 0.0 || !largest.is_finite() {
        return Modal::Undecided;
    }
    // the M-orthonormal modes Phi = L^-T V, and Phi^T C Phi from C itself, with the scale
    // |Phi|^T |C| |Phi| of its rounding
    let Some(modes) = l.transpose().solve_upper_triangular(&k_eig.eigenvectors) else {
        return Modal::Undecided;
    };
    let modal = modes.transpose() * damping * &modes;
    let magnitude = modes.abs();
    let rounding = magnitude.transpose() * damping.abs() * &magnitude;
    let mut verdict = Modal::Stable;
    let mut start = 0;
    while start < n {
        let mut end = start + 1;
        while end < n
            && k_eig.eigenvalues[order[end]] - k_eig.eigenvalues[order[end - 1]]
                <= CLUSTER * largest
        {
            end += 1;
        }
        let size = end - start;
        let block = DMatrix::from_fn(size, size, |i, j| {
            modal[(order[start + i], order[start + j])]
        });
        let block_eig = SymmetricEigen::new((&block + block.transpose()) * 0.5);
        let (weakest, smallest) =
            block_eig
                .eigenvalues
                .iter()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |m, (i, &v)| if v < m.1 { (i, v) } else { m },
                );
        let own_scale = (start..end)
            .map(|i| rounding[(order[i], order[i])])
            .fold(0.0, f64::max);
        if smallest <= UNDAMPED * own_scale {
            // the undamped combination u of the cluster's modes is a mode only if its
            // eigenvalues agree to rounding of its own w^2: the residual of K u = w^2 M u in
            // modal terms (a cluster of eigenvalues that rounding cannot tell apart from each
            // other is undecided, not undamped)
            let u = block_eig.eigenvectors.column(weakest);
            let omega2 = (0..size)
                .map(|i| u[i] * u[i] * k_eig.eigenvalues[order[start + i]])
                .sum::<f64>();
            let residual = (0..size)
                .map(|i| (u[i] * (k_eig.eigenvalues[order[start + i]] - omega2)).powi(2))
                .sum::<f64>()
                .sqrt();
            if residual <= UNDAMPED * omega2 {
                return Modal::Undamped {
                    frequency: omega2.sqrt(),
                };
            }
            verdict = Modal::Undecided;
        }
        if smallest <= DAMPED * c_norm {
            verdict = Modal::Undecided;
        }
        start = end;
    }
    verdict
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_masses(c1: f64, c2: f64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![250.0, 35.0]));
        let (ks, kt) = (16e3, 150e3);
        let k = DMatrix::from_row_slice(2, 2, &[ks, -ks, -ks, ks + kt]);
        let c = DMatrix::from_row_slice(2, 2, &[c1, -c1, -c1, c1 + c2]);
        (m, c, k)
    }

    #[test]
    fn nearly_undamped_quarter_car_is_certified_stable() {
        let (m, c, k) = two_masses(1e-9, 0.0);
        assert_eq!(modal_certificate(&m, &c, &k), Modal::Stable);
    }

    #[test]
    fn undamped_system_reports_its_lowest_undamped_frequency() {
        let (m, c, k) = two_masses(0.0, 0.0);
        let Modal::Undamped { frequency } = modal_certificate(&m, &c, &k) else {
            panic!("expected an undamped mode");
        };
        // The lower root of det(K - w^2 M) = 0.
        let (a, b, cc): (f64, f64, f64) =
            (250.0 * 35.0, -(16e3 * 35.0 + 166e3 * 250.0), 16e3 * 150e3);
        let w2 = (-b - (b * b - 4.0 * a * cc).sqrt()) / (2.0 * a);
        approx::assert_relative_eq!(frequency * frequency, w2, max_relative = 1e-10);
    }

    #[test]
    fn a_body_of_tiny_inertia_is_not_called_undamped() {
        // a pitch half car whose body has (almost) no pitch inertia: every mode is damped by
        // its dampers, while M^-1/2 C M^-1/2 is 1e9 times larger in the pitch direction
        let (ms, inertia, a, b, mu, kt, ks, cs) = (600.0, 1e-6, 1.5, 1.1, 40.0, 2e5, 2e4, 1500.0);
        let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![ms, inertia, mu, mu]));
        // q = [heave, pitch, front wheel, rear wheel]; deflections g_f = [1, a, -1, 0], g_r = [1, -b, 0, -1]
        let g_f = nalgebra::DVector::from_vec(vec![1.0, a, -1.0, 0.0]);
        let g_r = nalgebra::DVector::from_vec(vec![1.0, -b, 0.0, -1.0]);
        let tyres = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.0, 0.0, kt, kt]));
        let k = (&g_f * g_f.transpose() + &g_r * g_r.transpose()) * ks + tyres;
        let c = (&g_f * g_f.transpose() + &g_r * g_r.transpose()) * cs;
        assert_ne!(
            std::mem::discriminant(&modal_certificate(&m, &c, &k)),
            std::mem::discriminant(&Modal::Undamped { frequency: 0.0 })
        );
    }

    #[test]
    fn negative_damping_is_left_to_the_eigenvalues() {
        let (m, c, k) = two_masses(-100.0, 0.0);
        assert_eq!(modal_certificate(&m, &c, &k), Modal::Undecided);
    }
}
