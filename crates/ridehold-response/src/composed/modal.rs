//! The weighted variances on a white road without the augmented Lyapunov equation: the fixed
//! filters in their own modal coordinates, coupled to the prepared plant covariance by one
//! complex linear solve per filter pole.
//!
//! A filter $\dot x_f = A_fx_f + b_fa^Tx$, $y = c_f^Tx_f$, driven by the head acceleration
//! $a^Tx$ of the plant, has $A_f = V\,\mathrm{diag}(\mu_r)V^{-1}$ (its poles are its sections'
//! and distinct). In $\xi = V^{-1}x_f$, with $\beta = V^{-1}b_f$ and $\gamma = V^Tc_f$, the blocks of
//! the composed Lyapunov equation (`docs/theory.md` 12.4) reduce to
//!
//! $$ s_r = E[\xi_r\,a^Tx] = -\big(\beta_r\,(Pa)^T + \textstyle\sum q\,\phi_{r,j}\,b_k^T\big)v_r,
//!    \qquad (A^T + \mu_rI)\,v_r = a, $$
//!
//! where the sum runs over the delayed pairs $(j, k, \tau)$ and
//! $\phi_{r,j} = \beta_r\,u_r^T(e^{A\tau}b_j - e^{\mu_r\tau}b_j)$ with $(A^T - \mu_rI)\,u_r = a$ is
//! the modal filter state at $\tau$ after a unit plant state $b_j$, and
//!
//! $$ \sigma_y^2 = \sum_{r,s}\gamma_r\bar\gamma_s\,\Pi_{rs}, \qquad
//!    \Pi_{rs} = -\frac{\beta_r\bar s_s + s_r\bar\beta_s}{\mu_r + \bar\mu_s}. $$
//!
//! Per evaluation: one solve with $A^T + \mu_rI$ (and one with $A^T - \mu_rI$ for a delay) per
//! pole of positive imaginary part, the conjugate poles by conjugation ($A$ is real).
//! $A^T + \mu_rI$ is never singular ($\mathrm{Re}\,\mu_r < 0$ and the plant is stable);
//! $A^T - \mu_rI$ is singular where a filter pole equals a plant pole, and a solve whose pivots
//! span more than $10^{8}$ is refused, for the dense route to take over.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex;

use ridehold_vehicle::VehicleModel;

mod gradient;

use super::Composed;
use crate::input::NoisePair;
use crate::{Iso2631, ResponseError, RideResponse, Weighting};

type C = Complex<f64>;

/// A weighting in its modal coordinates.
#[derive(Debug, Clone)]
pub(crate) struct ModalFilter {
    /// The poles of non-negative imaginary part (each conjugate pair once; none is real).
    mu: Vec<C>,
    beta: Vec<C>,
    /// Every pole with its $\beta$, $\gamma$ (the pairs unfolded), for the double sum.
    all: Vec<(C, C, C)>,
    /// $\gamma_r\bar\gamma_s/(\mu_r + \bar\mu_s)$ over every pair of poles of `all`, row-major.
    coupling: Vec<C>,
    /// $\kappa_r = \beta_r\sum_s\gamma_r\bar\gamma_s\bar\beta_s/(\mu_r + \bar\mu_s)$ of each
    /// pole in `mu` (`docs/theory.md` 12.5): the variance is
    /// $4\,\mathrm{Re}\sum_r\kappa_r\,(\dots)$ over those poles.
    kappa: Vec<C>,
}

/// The largest ratio of pivots a solve may have before it is refused.
const PIVOT_RATIO: f64 = 1e8;

impl ModalFilter {
    /// The modal form of `weighting`, with its eigenvectors from the null spaces of
    /// $A_f - \mu_rI$ (complex SVD) and checked: $\|V M V^{-1} - A_f\| \le 10^{-10}\|A_f\|$.
    ///
    /// # Errors
    /// [`ResponseError::Inaccurate`] when the decomposition does not reproduce $A_f$.
    pub(crate) fn new(weighting: Weighting) -> Result<Self, ResponseError> {
        let (a, b, c) = weighting.realisation();
        let n = a.nrows();
        let poles = weighting.poles();
        let ac: DMatrix<C> = a.map(|v| C::new(v, 0.0));
        let mut v = DMatrix::<C>::zeros(n, n);
        for (r, &mu) in poles.iter().enumerate() {
            let mut m = ac.clone();
            for k in 0..n {
                m[(k, k)] -= mu;
            }
            let svd = m.svd(false, true);
            let vt = svd.v_t.ok_or(ResponseError::Singular)?;
            // the right singular vector of the smallest singular value
            let (k, _) =
                svd.singular_values
                    .iter()
                    .enumerate()
                    .fold(
                        (0, f64::INFINITY),
                        |b, (i, &s)| if s < b.1 { (i, s) } else { b },
                    );
            for i in 0..n {
                v[(i, r)] = vt[(k, i)].conj();
            }
        }
        let vinv = v.clone().try_inverse().ok_or(ResponseError::Singular)?;
        let diag = DMatrix::<C>::from_diagonal(&DVector::from_vec(poles.clone()));
        let back = &v * diag * &vinv;
        let error = (back - &ac).norm() / ac.norm();
        if error.is_nan() || error > 1e-10 {
            return Err(ResponseError::Inaccurate {
                estimate: error,
                tolerance: 1e-10,
            });
        }
        let beta = &vinv * b.map(|x| C::new(x, 0.0));
        let gamma = v.transpose() * c.map(|x| C::new(x, 0.0));
        let all: Vec<(C, C, C)> = (0..n).map(|r| (poles[r], beta[r], gamma[r])).collect();
        let upper: Vec<usize> = (0..n).filter(|&r| poles[r].im > 0.0).collect();
        if upper.len() * 2 != n {
            return Err(ResponseError::Singular);
        }
        let kappa = upper
            .iter()
            .map(|&r| {
                let (mr, br, gr) = all[r];
                let omega: C = all
                    .iter()
                    .map(|&(ms, bs, gs)| gr * gs.conj() * bs.conj() / (mr + ms.conj()))
                    .sum();
                omega * br
            })
            .collect();
        let coupling = all
            .iter()
            .flat_map(|&(mr, _, gr)| {
                all.iter()
                    .map(move |&(ms, _, gs)| gr * gs.conj() / (mr + ms.conj()))
            })
            .collect();
        Ok(ModalFilter {
            mu: upper.iter().map(|&r| poles[r]).collect(),
            beta: upper.iter().map(|&r| beta[r]).collect(),
            all,
            coupling,
            kappa,
        })
    }

    /// The weighted variance of the acceleration row `acc` (length $w$) of a plant with state
    /// matrix `a` (row-major $w\times w$), covariance `p` (row-major) and input columns `b` (one
    /// block of $w$ per input), on the noise `pairs` at `intensity`, with `actions` the
    /// $e^{A\tau}b_j$ of the delayed pairs in their order (blocks of $w$); in the buffers of
    /// `work` (no allocation once they have grown to $w$).
    ///
    /// # Errors
    /// [`ResponseError::Inaccurate`] for a solve too near singular (a filter pole on a plant
    /// pole).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn variance(
        &self,
        a: &[f64],
        p: &[f64],
        b: &[f64],
        acc: &[f64],
        pairs: &[NoisePair],
        intensity: f64,
        actions: &[f64],
        work: &mut ModalWork,
    ) -> Result<f64, ResponseError> {
        let w = acc.len();
        let ModalWork {
            kept,
            pa,
            s_upper,
            s,
            ..
        } = work;
        kept.resize_with(self.mu.len(), Default::default);
        pa.clear();
        pa.extend((0..w).map(|i| (0..w).map(|j| p[i * w + j] * acc[j]).sum::<f64>()));
        let column = |j: usize| &b[j * w..(j + 1) * w];
        let delayed = || delayed_pairs(pairs);
        let any_delayed = delayed().next().is_some();
        // s_r for the upper poles; the lower ones are their conjugates
        s_upper.clear();
        for (r, (&mu, kept)) in self.mu.iter().zip(kept.iter_mut()).enumerate() {
            let Kept { plus, minus } = kept;
            plus.factor(a, w, mu, acc)?;
            let v = &plus.x;
            let mut sr = self.beta[r] * dot_real(pa, v);
            if any_delayed {
                minus.factor(a, w, -mu, acc)?;
                let u = &minus.x;
                for (d, (j, k, tau)) in delayed() {
                    let phi = &actions[d * w..(d + 1) * w];
                    let growth = (mu * tau).exp();
                    let bj = column(j);
                    let mut x = C::new(0.0, 0.0);
                    for i in 0..w {
                        x += u[i] * (phi[i] - growth * bj[i]);
                    }
                    let phi_r = self.beta[r] * x;
                    sr += phi_r * dot_real(column(k), v) * intensity;
                }
            }
            s_upper.push(-sr);
        }
        // every pole's s: the upper ones, then the conjugates, matched to `all`
        let s_of = |mu: C| -> C {
            for (r, &m) in self.mu.iter().enumerate() {
                if m == mu {
                    return s_upper[r];
                }
                if m.conj() == mu {
                    return s_upper[r].conj();
                }
            }
            C::new(f64::NAN, 0.0)
        };
        s.clear();
        s.extend(self.all.iter().map(|&(mu, _, _)| s_of(mu)));
        // sum_rs gamma_r conj(gamma_s) Pi_rs with the constants gamma_r conj(gamma_s) /
        // (mu_r + conj(mu_s)) of the filter
        let mut var = C::new(0.0, 0.0);
        let count = self.all.len();
        for (r, &(_, br, _)) in self.all.iter().enumerate() {
            for (q, &(_, bs, _)) in self.all.iter().enumerate() {
                var -= self.coupling[r * count + q] * (br * s[q].conj() + s[r] * bs.conj());
            }
        }
        // the sum is real to rounding (it is c^T P_ff c of a real P_ff)
        if var.im.is_nan() || var.im.abs() > 1e-9 * var.re.abs().max(f64::MIN_POSITIVE) {
            return Err(ResponseError::Inaccurate {
                estimate: var.im.abs() / var.re.abs().max(f64::MIN_POSITIVE),
                tolerance: 1e-9,
            });
        }
        Ok(var.re)
    }
}

/// The buffers of one filter's fast path, kept by the engine between evaluations: for each
/// pole of positive imaginary part the factors and solutions of its two shifted solves (which
/// the gradient reuses), $Pa$ and the $s_r$.
#[derive(Debug, Clone, Default)]
pub(crate) struct ModalWork {
    kept: Vec<Kept>,
    /// The filter's weighted variance at the road's intensity (the gradient's check).
    variance: f64,
    pa: Vec<f64>,
    s_upper: Vec<C>,
    s: Vec<C>,
}

/// The solves of one pole: $(A^T + \mu I)v = a$ and $(A^T - \mu I)u = a$.
#[derive(Debug, Clone, Default)]
struct Kept {
    plus: Shifted,
    minus: Shifted,
}

/// A shifted matrix $M = A^T + \mu I$ factorised with partial pivoting, $PM = LU$ (the
/// multipliers of $L$ below the diagonal of `lu`, the row swaps in `piv`), and the solution
/// `x` of $Mx = r$.
#[derive(Debug, Clone, Default)]
struct Shifted {
    lu: Vec<C>,
    piv: Vec<usize>,
    /// The reciprocals of $U$'s diagonal.
    dinv: Vec<C>,
    x: Vec<C>,
}

/// [`ModalWork`] per filter with the engine's own buffers of the fast path.
#[derive(Debug, Clone, Default)]
pub(crate) struct FastWork {
    modal: Vec<ModalWork>,
    a: Vec<f64>,
    acc: Vec<f64>,
    gradient: gradient::GradientWork,
}

impl<V: VehicleModel> Composed<V> {
    /// The white road's fast path: the plant by its prepared evaluator, the filters in modal
    /// coordinates (module docs), written into `out` (without allocation once `out` and the
    /// engine's buffers hold a response of this engine).
    pub(super) fn fast_response_into(
        &mut self,
        values: &[f64],
        out: &mut RideResponse,
    ) -> Result<(), ResponseError> {
        let Some(plant) = self.plant.as_mut() else {
            return Err(ResponseError::NotWeighted);
        };
        // the plant's response in place; its weighted values are kept and rewritten below
        let kept = out.iso2631.take();
        plant.response_into(values, out)?;
        let (f, h) = plant.f_and_h();
        let n = plant.dof();
        let w = 2 * n;
        let FastWork {
            modal: works,
            a,
            acc,
            ..
        } = &mut self.fast_work;
        works.resize_with(self.modal.len(), Default::default);
        a.clear();
        a.resize(w * w, 0.0);
        crate::linalg::second_order_state_into(f, h, n, a);
        let b = plant.input_columns();
        let p = plant.covariance();
        let pairs = plant.noise();
        // e^{A tau} b_j as the plant's evaluation formed it, one block per delayed pair
        let actions = plant.delayed_actions();
        let mut weighted = [0.0f64; 3];
        for ((filter, (modal, c)), work) in self.filters.iter().zip(&self.modal).zip(works) {
            acceleration_row(f, h, c, acc);
            let v = modal.variance(a, p, b, acc, pairs, self.intensity, actions, work)?;
            if !v.is_finite() {
                return Err(ResponseError::NotFinite {
                    quantity: "a weighted variance",
                });
            }
            work.variance = v;
            weighted[filter.axis] += v.max(0.0);
        }
        let rms = weighted.map(f64::sqrt);
        out.iso2631 = Some(match kept {
            Some(mut iso) => {
                iso.set_from_rms(rms);
                iso
            }
            None => Iso2631::from_rms(rms),
        });
        self.vehicle = self.vehicle.with_parameters(&self.names, values)?;
        Ok(())
    }
}

/// `acc` $= [-F^Tc;\ -H^Tc]$: the state row of the acceleration $c^T\ddot q$ for the row-major
/// $F$ and $H$ of `c.len()` degrees of freedom.
fn acceleration_row(f: &[f64], h: &[f64], c: &[f64], acc: &mut Vec<f64>) {
    let n = c.len();
    acc.clear();
    acc.resize(2 * n, 0.0);
    for j in 0..n {
        for i in 0..n {
            acc[j] -= f[i * n + j] * c[i];
            acc[n + j] -= h[i * n + j] * c[i];
        }
    }
}

/// The delayed pairs `(d, (j, k, tau))` of `pairs`, `d` counting them (the order of the plant's
/// $e^{A\tau}b_j$ blocks).
fn delayed_pairs(pairs: &[NoisePair]) -> impl Iterator<Item = (usize, (usize, usize, f64))> + '_ {
    pairs
        .iter()
        .filter_map(|pair| match *pair {
            NoisePair::Delayed { j, k, delay } => Some((j, k, delay)),
            NoisePair::Same { .. } => None,
        })
        .enumerate()
}

/// $\sum_i x_iv_i$ for a real $x$.
fn dot_real(x: &[f64], v: &[C]) -> C {
    x.iter().zip(v).map(|(x, v)| v * *x).sum()
}

impl Shifted {
    /// Factorises $M = A^T + \mu I$ for the real row-major $A$ ($w\times w$) by Gaussian
    /// elimination with partial pivoting and solves $Mx = r$.
    ///
    /// # Errors
    /// [`ResponseError::Inaccurate`] when the pivots span more than [`PIVOT_RATIO`].
    fn factor(&mut self, a: &[f64], w: usize, mu: C, r: &[f64]) -> Result<(), ResponseError> {
        let zero = C::new(0.0, 0.0);
        self.lu.clear();
        self.lu.resize(w * w, zero);
        self.piv.clear();
        self.piv.resize(w, 0);
        self.dinv.clear();
        self.dinv.resize(w, zero);
        let (m, x) = (&mut self.lu, &mut self.x);
        for i in 0..w {
            for j in 0..w {
                m[i * w + j] = C::new(a[j * w + i], 0.0);
            }
            m[i * w + i] += mu;
        }
        x.clear();
        x.extend(r.iter().map(|&v| C::new(v, 0.0)));
        let (mut largest, mut smallest) = (0.0f64, f64::INFINITY);
        for col in 0..w {
            let (piv, size) = (col..w)
                .map(|i| (i, m[i * w + col].norm_sqr()))
                .fold((col, -1.0), |b, x| if x.1 > b.1 { x } else { b });
            largest = largest.max(size);
            smallest = smallest.min(size);
            if size == 0.0 {
                return Err(ResponseError::Inaccurate {
                    estimate: f64::INFINITY,
                    tolerance: 1.0 / PIVOT_RATIO,
                });
            }
            self.piv[col] = piv;
            if piv != col {
                for j in 0..w {
                    m.swap(piv * w + j, col * w + j);
                }
                x.swap(piv, col);
            }
            // one division per pivot, its reciprocal kept for the substitutions
            let d = m[col * w + col].inv();
            self.dinv[col] = d;
            let (top, rest) = m.split_at_mut((col + 1) * w);
            let pivot_row = &top[col * w + col + 1..(col + 1) * w];
            let (xs, below) = x.split_at_mut(col + 1);
            let xc = xs[col];
            for (row, xi) in rest.chunks_exact_mut(w).zip(below.iter_mut()) {
                let f = row[col] * d;
                if f != zero {
                    for (a, &b) in row[col + 1..].iter_mut().zip(pivot_row) {
                        *a -= f * b;
                    }
                    *xi -= f * xc;
                }
                row[col] = f;
            }
        }
        if smallest * (PIVOT_RATIO * PIVOT_RATIO) < largest {
            return Err(ResponseError::Inaccurate {
                estimate: (largest / smallest).sqrt(),
                tolerance: PIVOT_RATIO,
            });
        }
        for col in (0..w).rev() {
            let (head, tail) = x.split_at_mut(col + 1);
            let row = &m[col * w + col + 1..(col + 1) * w];
            let mut v = head[col];
            for (&u, &xj) in row.iter().zip(tail.iter()) {
                v -= u * xj;
            }
            head[col] = v * self.dinv[col];
        }
        Ok(())
    }

    /// Solves $M^Tx = (A + \mu I)x = g$ in place with the factor: $M^T = U^TL^TP$, so
    /// $U^Tt = g$, $L^Ts = t$ and $x = P^Ts$.
    fn solve_transposed(&self, x: &mut [C]) {
        let (m, w) = (&self.lu, self.piv.len());
        for i in 0..w {
            let mut v = x[i];
            for k in 0..i {
                v -= m[k * w + i] * x[k];
            }
            x[i] = v * self.dinv[i];
        }
        for i in (0..w).rev() {
            let mut v = x[i];
            for k in i + 1..w {
                v -= m[k * w + i] * x[k];
            }
            x[i] = v;
        }
        for k in (0..w).rev() {
            x.swap(k, self.piv[k]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lyapunov::RealSchur;

    /// The shifted solve and its transposed solve with the same factor against nalgebra's
    /// complex LU on a regular shift, and its guard: a shift that makes A^T + mu I singular (a
    /// filter pole on a plant pole) is refused, for the dense route to take over.
    #[test]
    fn shifted_solves_and_their_singularity_guard() {
        let (re, im) = (-1.5, 7.0);
        // eigenvalues re +- i im, and a third, real one
        let a = [re, im, 0.3, -im, re, 0.1, 0.2, -0.4, -3.0];
        let r = [1.0, -2.0, 0.5];
        let mut shifted = Shifted::default();
        let mu = C::new(-0.4, 12.0);
        shifted.factor(&a, 3, mu, &r).unwrap();
        let rhs = DVector::from_iterator(3, r.iter().map(|&v| C::new(v, 0.0)));
        let shift = |i: usize, j: usize| if i == j { mu } else { C::new(0.0, 0.0) };
        let m = DMatrix::<C>::from_fn(3, 3, |i, j| C::new(a[j * 3 + i], 0.0) + shift(i, j));
        let close = |x: &[C], want: &DVector<C>| {
            for (x, w) in x.iter().zip(want.iter()) {
                assert!((x - w).norm() <= 1e-14 * w.norm().max(1.0), "{x} {w}");
            }
        };
        close(&shifted.x, &m.clone().lu().solve(&rhs).unwrap());
        let mut y: Vec<C> = rhs.iter().copied().collect();
        shifted.solve_transposed(&mut y);
        close(&y, &m.transpose().lu().solve(&rhs).unwrap());
        // -mu an eigenvalue of A (mu = -lambda): the pivots collapse
        let eigen = RealSchur::new(&DMatrix::from_row_slice(3, 3, &a))
            .unwrap()
            .eigenvalues();
        let lambda = eigen.iter().find(|z| z.im > 0.0).copied().unwrap();
        assert!(matches!(
            shifted.factor(&a, 3, -lambda, &r),
            Err(ResponseError::Inaccurate { .. })
        ));
    }

    /// Each weighting's modal form reproduces its transfer function (the decomposition is also
    /// checked against A_f at construction): sum_r gamma_r beta_r / (s - mu_r) = W(s).
    #[test]
    fn modal_form_reproduces_the_weighting() {
        for w in [Weighting::Wk, Weighting::Wd] {
            let m = ModalFilter::new(w).unwrap();
            for f in [0.3, 1.0, 4.0, 16.0, 90.0] {
                let s = C::new(0.0, 2.0 * std::f64::consts::PI * f);
                let h: C = m.all.iter().map(|&(mu, b, g)| g * b / (s - mu)).sum();
                let want = w.response(f);
                assert!((h - want).norm() <= 1e-10 * want.norm(), "{w:?} at {f} Hz");
            }
        }
    }
}
