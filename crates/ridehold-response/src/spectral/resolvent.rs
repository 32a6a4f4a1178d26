//! The plant's frequency response at many frequencies from one real Schur form (Laub, 1981):
//! with $A = UTU^T$, $c^T({\rm i}\omega I - A)^{-1}u = (U^Tc)^T({\rm i}\omega I - T)^{-1}U^Tu$,
//! and the quasi-triangular solve costs $n^2/2$ per right-hand side instead of a dense
//! factorisation per frequency. $U$ is orthogonal and the triangular solve backward stable, so
//! nothing is lost to the conditioning of eigenvectors. When the Schur form cannot be computed,
//! has a backward error above the rounding level or a repeated eigenvalue, every frequency is
//! factorised densely.

use nalgebra::DMatrix;
use num_complex::Complex;

use crate::lyapunov::RealSchur;
use crate::{ResponseError, StateSpace, Track};

/// The frequency response of every output of a state space to one track's inputs.
pub(super) enum Resolvent {
    /// From the real Schur form: $T$, its diagonal blocks, $U^TB$ and the rows $c^TU$.
    Schur {
        t: DMatrix<f64>,
        blocks: Vec<(usize, usize)>,
        ub: DMatrix<f64>,
        cu: DMatrix<f64>,
    },
    /// A dense complex LU at every frequency.
    Dense,
}

impl Resolvent {
    /// The Schur route for `state`, or the dense one when its Schur form does not converge.
    pub(super) fn new(state: &StateSpace) -> Self {
        let Ok(schur) = RealSchur::new(&state.a) else {
            return Resolvent::Dense;
        };
        let (u, t) = (schur.u(), schur.t());
        let n = t.nrows();
        // the Schur form's own backward error, ||AU - UT|| / ||A||: the iteration's restarts
        // (a stalled deflation, repeated eigenvalues as in a tangent system) may leave it above
        // the dense factorisation's
        let residual = (&state.a * u - u * t).norm() / state.a.norm().max(f64::MIN_POSITIVE);
        if residual.is_nan() || residual > 4.0 * n as f64 * f64::EPSILON {
            return Resolvent::Dense;
        }
        let mut blocks = Vec::new();
        let mut i = 0;
        while i < n {
            let size = if i + 1 < n && t[(i + 1, i)] != 0.0 {
                2
            } else {
                1
            };
            blocks.push((i, size));
            i += size;
        }
        // a repeated eigenvalue (the tangent system of a gradient repeats every one, twice) makes
        // the quasi-triangular solve lose digits the dense factorisation keeps: a gradient by
        // polarisation was 5e-6 off through it, 1e-7 through the dense solve
        let eigenvalues = schur.eigenvalues();
        let repeated = eigenvalues.iter().enumerate().any(|(i, a)| {
            eigenvalues[i + 1..]
                .iter()
                .any(|b| (a - b).norm() <= 1e-6 * a.norm().max(b.norm()))
        });
        if repeated {
            return Resolvent::Dense;
        }
        let rows = DMatrix::from_fn(state.outputs.len(), n, |o, k| state.outputs[o].row[k]);
        Resolvent::Schur {
            t: t.clone(),
            blocks,
            ub: u.transpose() * &state.b,
            cu: rows * u,
        }
    }

    /// $c_o^T({\rm i}\omega I - A)^{-1}\sum_{j\in t}e^{-{\rm i}\omega\tau_j}b_j$ for every output
    /// $o$ into `out`.
    ///
    /// # Errors
    /// [`ResponseError::SingularAtFrequency`] on an eigenvalue at ${\rm i}\omega$.
    pub(super) fn outputs(
        &self,
        state: &StateSpace,
        omega: f64,
        track: &Track,
        out: &mut [Complex<f64>],
    ) -> Result<(), ResponseError> {
        let singular = || ResponseError::SingularAtFrequency {
            frequency: omega / (2.0 * std::f64::consts::PI),
        };
        let s = Complex::new(0.0, omega);
        let n = state.a.nrows();
        let mut y = vec![Complex::new(0.0, 0.0); n];
        let (rows, columns) = match self {
            Resolvent::Schur { ub, cu, .. } => (cu, ub),
            Resolvent::Dense => (&DMatrix::zeros(0, 0), &state.b),
        };
        for &(j, tau) in track {
            let phase = Complex::from_polar(1.0, -omega * tau);
            for (k, yk) in y.iter_mut().enumerate() {
                *yk += phase * columns[(k, j)];
            }
        }
        match self {
            Resolvent::Schur { t, blocks, .. } => {
                quasi_triangular_solve(t, blocks, s, &mut y).ok_or_else(singular)?;
                for (o, value) in out.iter_mut().enumerate() {
                    *value = (0..n).map(|k| y[k] * rows[(o, k)]).sum();
                }
            }
            Resolvent::Dense => {
                let mut m: DMatrix<Complex<f64>> = state.a.map(|v| Complex::new(-v, 0.0));
                for k in 0..n {
                    m[(k, k)] += s;
                }
                let x = m
                    .lu()
                    .solve(&nalgebra::DVector::from_vec(y))
                    .ok_or_else(singular)?;
                for (value, o) in out.iter_mut().zip(&state.outputs) {
                    *value = o.row.iter().zip(x.iter()).map(|(c, x)| x * *c).sum();
                }
            }
        }
        Ok(())
    }
}

/// Solves $(sI - T)y = r$ in place for the quasi-triangular $T$ with diagonal `blocks`, from the
/// last block up: $(sI - T_{bb})y_b = r_b + \sum_{j > b}T_{bj}y_j$, a $2\times 2$ block by
/// Cramer's rule. `None` when a block is singular.
fn quasi_triangular_solve(
    t: &DMatrix<f64>,
    blocks: &[(usize, usize)],
    s: Complex<f64>,
    y: &mut [Complex<f64>],
) -> Option<()> {
    let n = y.len();
    for &(i, size) in blocks.iter().rev() {
        for k in i..i + size {
            let mut acc = y[k];
            for j in i + size..n {
                acc += y[j] * t[(k, j)];
            }
            y[k] = acc;
        }
        if size == 1 {
            let d = s - t[(i, i)];
            if d == Complex::new(0.0, 0.0) {
                return None;
            }
            y[i] /= d;
        } else {
            let (a, b) = (s - t[(i, i)], Complex::new(-t[(i, i + 1)], 0.0));
            let (c, d) = (Complex::new(-t[(i + 1, i)], 0.0), s - t[(i + 1, i + 1)]);
            let det = a * d - b * c;
            if det == Complex::new(0.0, 0.0) {
                return None;
            }
            let (r0, r1) = (y[i], y[i + 1]);
            y[i] = (d * r0 - b * r1) / det;
            y[i + 1] = (a * r1 - c * r0) / det;
        }
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schur_route_is_the_dense_solve() {
        // the Table 5.2 car's state at frequencies across its dynamics: the two backward-stable
        // solves differ by the rounding of (i omega I - A), whose condition number reaches 1e5
        // at the lowest frequency (the tyre's rate beside the spring's)
        use ridehold_vehicle::VehicleModel;
        let car = ridehold_vehicle::thesis::table_5_2_road_holding().unwrap();
        let state = StateSpace::new(&car.system(), &car.outputs()).unwrap();
        let schur = Resolvent::new(&state);
        assert!(matches!(schur, Resolvent::Schur { .. }));
        let track = vec![(0, 0.0), (1, 0.1)];
        let m = state.outputs.len();
        let (mut a, mut b) = (
            vec![Complex::new(0.0, 0.0); m],
            vec![Complex::new(0.0, 0.0); m],
        );
        for omega in [1e-3, 0.7, 6.0, 40.0, 300.0, 1e5] {
            schur.outputs(&state, omega, &track, &mut a).unwrap();
            Resolvent::Dense
                .outputs(&state, omega, &track, &mut b)
                .unwrap();
            let scale = b.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).norm() < 1e-9 * scale, "{omega}: {x} against {y}");
            }
        }
    }
}
