//! The cross block between two decoupled groups of a second-order system, for a right-hand
//! side that couples them (an adjoint whose output mixes the groups: the ISO 2631-1 seat of the
//! full car, off its centre line).
//!
//! With $A$ block diagonal over the groups $a$ and $b$, the cross block $X = P_{ab}$ of
//! $AP + PA^T + Q = 0$ solves the Sylvester equation $A_aX + XA_b^T + C = 0$, $C = Q_{ab}$, on
//! its own. With $A_g = \begin{bmatrix}0 & I\\ -F_g & -H_g\end{bmatrix}$ and $X$, $C$ in
//! $m_a\times m_b$ blocks, the four block equations give
//!
//! $$ X_{21} = -X_{12} - C_{11}, \qquad X_{22} = X_{11}F_b^T + X_{12}H_b^T - C_{12}, $$
//!
//! and leave $2m_am_b$ equations in the unknowns of $X_{11}$ and $X_{12}$:
//!
//! $$ -F_aX_{11} + X_{11}F_b^T + H_aX_{12} + X_{12}H_b^T = C_{12} - C_{21} - H_aC_{11}, $$
//! $$ -F_aX_{12} + X_{12}F_b^T - H_aX_{11}F_b^T - H_aX_{12}H_b^T - X_{11}(H_bF_b)^T
//!    - X_{12}(H_bH_b)^T = -(C_{22} + H_aC_{12} + C_{11}F_b^T + C_{12}H_b^T). $$
//!
//! For the full car ($m_a = 4$, $m_b = 3$) that is 24 unknowns, against the 49 of the
//! undivided system that the coupled right-hand side needed before: a factorisation of
//! $24^3$ instead of $49^3$. One step of iterative refinement estimates the error, as for the
//! blocks themselves; above [`super::super::CROSS_CHECK_ABOVE`] the caller solves the undivided
//! system instead (with its own cross-check).
#![allow(clippy::needless_range_loop)] // index loops over small matrices read as the formulas

use crate::linalg::{dot, lu_factor_into, lu_solve};
#[cfg(test)]
use crate::lyapunov::SecondOrderWork;
use crate::ResponseError;

/// The buffers of one cross block's reduced Sylvester solve, reused.
#[derive(Debug, Clone, Default)]
pub(super) struct CouplingWork {
    /// The reduced matrix, its factor and pivots, and its copy for the residual.
    lhs: Vec<f64>,
    lhs_copy: Vec<f64>,
    piv: Vec<usize>,
    rhs: Vec<f64>,
    rhs_copy: Vec<f64>,
    correction: Vec<f64>,
    /// $H_bF_b$ and $H_bH_b$.
    hf: Vec<f64>,
    hh: Vec<f64>,
    /// The refinement estimate of the last solve.
    pub(super) error_estimate: f64,
}

impl CouplingWork {
    /// Solves $A_aX + XA_b^T + C = 0$ for the row-major $m_a\times m_a$ `fa`, `ha`, the
    /// $m_b\times m_b$ `fb`, `hb` and the row-major $2m_a\times 2m_b$ `c`, writing the row-major
    /// $2m_a\times 2m_b$ `x`; sets [`Self::error_estimate`].
    ///
    /// # Errors
    /// [`ResponseError::Singular`] when the reduced system is singular (an eigenvalue of $A_a$
    /// and one of $-A_b$ coincide); [`ResponseError::NotFinite`] for a non-finite solution.
    pub(super) fn solve(
        &mut self,
        (fa, ha, ma): (&[f64], &[f64], usize),
        (fb, hb, mb): (&[f64], &[f64], usize),
        c: &[f64],
        x: &mut [f64],
    ) -> Result<(), ResponseError> {
        let k = ma * mb;
        let u = 2 * k;
        self.lhs.clear();
        self.lhs.resize(u * u, 0.0);
        self.rhs.clear();
        self.rhs.resize(u, 0.0);
        self.hf.clear();
        self.hf.resize(mb * mb, 0.0);
        self.hh.clear();
        self.hh.resize(mb * mb, 0.0);
        for j in 0..mb {
            for l in 0..mb {
                for r in 0..mb {
                    self.hf[j * mb + l] += hb[j * mb + r] * fb[r * mb + l];
                    self.hh[j * mb + l] += hb[j * mb + r] * hb[r * mb + l];
                }
            }
        }
        // C's blocks: C11 = c[i][j], C12 = c[i][mb + j], C21 = c[ma + i][j], C22 = c[ma + i][mb + j]
        let wb = 2 * mb;
        let cb = |blk_r: usize, blk_c: usize, i: usize, j: usize| {
            c[(blk_r * ma + i) * wb + blk_c * mb + j]
        };
        // unknowns: X11 (i, j) at i mb + j, X12 (i, j) at k + i mb + j; equations likewise
        let (x11, x12) = (
            |i: usize, j: usize| i * mb + j,
            |i: usize, j: usize| k + i * mb + j,
        );
        let lhs = &mut self.lhs;
        for i in 0..ma {
            for j in 0..mb {
                let (e1, e2) = (x11(i, j) * u, x12(i, j) * u);
                for kk in 0..ma {
                    // -F_a X11 + H_a X12 (E1); -F_a X12 (E2)
                    lhs[e1 + x11(kk, j)] -= fa[i * ma + kk];
                    lhs[e1 + x12(kk, j)] += ha[i * ma + kk];
                    lhs[e2 + x12(kk, j)] -= fa[i * ma + kk];
                    for l in 0..mb {
                        // -H_a X11 F_b^T - H_a X12 H_b^T (E2)
                        lhs[e2 + x11(kk, l)] -= ha[i * ma + kk] * fb[j * mb + l];
                        lhs[e2 + x12(kk, l)] -= ha[i * ma + kk] * hb[j * mb + l];
                    }
                }
                for l in 0..mb {
                    // X11 F_b^T + X12 H_b^T (E1); X12 F_b^T - X11 (H_b F_b)^T - X12 (H_b H_b)^T (E2)
                    lhs[e1 + x11(i, l)] += fb[j * mb + l];
                    lhs[e1 + x12(i, l)] += hb[j * mb + l];
                    lhs[e2 + x12(i, l)] += fb[j * mb + l];
                    lhs[e2 + x11(i, l)] -= self.hf[j * mb + l];
                    lhs[e2 + x12(i, l)] -= self.hh[j * mb + l];
                }
                let mut r1 = cb(0, 1, i, j) - cb(1, 0, i, j);
                let mut r2 = -cb(1, 1, i, j);
                for kk in 0..ma {
                    r1 -= ha[i * ma + kk] * cb(0, 0, kk, j);
                    r2 -= ha[i * ma + kk] * cb(0, 1, kk, j);
                }
                for l in 0..mb {
                    r2 -= cb(0, 0, i, l) * fb[j * mb + l] + cb(0, 1, i, l) * hb[j * mb + l];
                }
                self.rhs[x11(i, j)] = r1;
                self.rhs[x12(i, j)] = r2;
            }
        }
        self.lhs_copy.clone_from(&self.lhs);
        self.rhs_copy.clone_from(&self.rhs);
        self.piv.clear();
        self.piv.resize(u, 0);
        lu_factor_into(&mut self.lhs, u, &mut self.piv).map_err(|_| ResponseError::Singular)?;
        lu_solve(&self.lhs, &self.piv, u, &mut self.rhs);
        // one step of refinement: its correction estimates the forward error
        self.correction.clear();
        self.correction.resize(u, 0.0);
        let mut x_max = 0.0f64;
        for r in 0..u {
            self.correction[r] =
                self.rhs_copy[r] - dot(&self.lhs_copy[r * u..(r + 1) * u], &self.rhs);
            x_max = x_max.max(self.rhs[r].abs());
        }
        lu_solve(&self.lhs, &self.piv, u, &mut self.correction);
        let mut d_max = 0.0f64;
        for (v, d) in self.rhs.iter_mut().zip(&self.correction) {
            d_max = d_max.max(d.abs());
            *v += d;
        }
        self.error_estimate = if x_max > 0.0 { d_max / x_max } else { 0.0 };
        if !(self.error_estimate.is_finite() && self.rhs.iter().all(|v| v.is_finite())) {
            return Err(ResponseError::NotFinite {
                quantity: "the coupling block of the Lyapunov solution",
            });
        }
        // X11, X12 and from them X21 = -X12 - C11, X22 = X11 F_b^T + X12 H_b^T - C12
        for i in 0..ma {
            for j in 0..mb {
                let (v11, v12) = (self.rhs[x11(i, j)], self.rhs[x12(i, j)]);
                x[i * wb + j] = v11;
                x[i * wb + mb + j] = v12;
                x[(ma + i) * wb + j] = -v12 - cb(0, 0, i, j);
                let mut v22 = -cb(0, 1, i, j);
                for l in 0..mb {
                    v22 +=
                        self.rhs[x11(i, l)] * fb[j * mb + l] + self.rhs[x12(i, l)] * hb[j * mb + l];
                }
                x[(ma + i) * wb + mb + j] = v22;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// $A_aX + XA_b^T + C$ for the second-order $A_a$, $A_b$ (row-major), the residual that the
    /// solution must make zero.
    fn residual(
        (fa, ha, ma): (&[f64], &[f64], usize),
        (fb, hb, mb): (&[f64], &[f64], usize),
        c: &[f64],
        x: &[f64],
    ) -> Vec<f64> {
        let state = |f: &[f64], h: &[f64], m: usize| {
            let w = 2 * m;
            let mut a = vec![0.0; w * w];
            for i in 0..m {
                a[i * w + m + i] = 1.0;
                for j in 0..m {
                    a[(m + i) * w + j] = -f[i * m + j];
                    a[(m + i) * w + m + j] = -h[i * m + j];
                }
            }
            a
        };
        let (aa, ab) = (state(fa, ha, ma), state(fb, hb, mb));
        let (wa, wb) = (2 * ma, 2 * mb);
        let mut r = c.to_vec();
        for i in 0..wa {
            for j in 0..wb {
                for k in 0..wa {
                    r[i * wb + j] += aa[i * wa + k] * x[k * wb + j];
                }
                for k in 0..wb {
                    r[i * wb + j] += x[i * wb + k] * ab[j * wb + k];
                }
            }
        }
        r
    }

    /// A stable damped system of `m` coordinates from a seed: $F$ and $H$ positive definite
    /// plus a small asymmetry, in the magnitudes of a vehicle's (tens to thousands).
    fn system(m: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut f = vec![0.0; m * m];
        let mut h = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                f[i * m + j] = 40.0 * next();
                h[i * m + j] = 2.0 * next();
            }
            f[i * m + i] += 400.0 * (i + 1) as f64;
            h[i * m + i] += 12.0;
        }
        (f, h)
    }

    /// An adjoint right-hand side that couples the blocks, solved by blocks and cross blocks
    /// after a decoupled primal solve, is the undivided solve's solution to $10^{-12}$ of the
    /// largest entry (the seven coordinates split into groups of four and three, interleaved
    /// as in a model's own order; no block is ill-conditioned, so no fallback).
    #[test]
    fn a_coupled_right_hand_side_by_blocks_is_the_undivided_solve() {
        use super::super::BlockSecondOrder;
        let n = 7;
        let groups = [vec![0, 2, 3, 6], vec![1, 4, 5]];
        let (f, h) = {
            let (mut f, mut h) = (vec![0.0; n * n], vec![0.0; n * n]);
            for (g, coords) in groups.iter().enumerate() {
                let m = coords.len();
                let (fg, hg) = system(m, 11 + g as u64);
                for (r, &i) in coords.iter().enumerate() {
                    for (c, &j) in coords.iter().enumerate() {
                        f[i * n + j] = fg[r * m + c];
                        h[i * n + j] = hg[r * m + c];
                    }
                }
            }
            (f, h)
        };
        let connected = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .filter(|&(i, j)| f[i * n + j] != 0.0 || h[i * n + j] != 0.0);
        let mut blocks = BlockSecondOrder::new(n, connected);
        assert_eq!(blocks.blocks(), 2);
        let w = 2 * n;
        // a primal noise term within the groups, then a symmetric one that couples them
        let state_group = |s: usize| usize::from(groups[1].contains(&(s % n)));
        let term = |coupled: bool| -> Vec<f64> {
            let v: Vec<f64> = (0..w).map(|k| 1.0 + 0.1 * k as f64).collect();
            let mut q = vec![0.0; w * w];
            for r in 0..w {
                for c in 0..w {
                    if coupled || state_group(r) == state_group(c) {
                        q[r * w + c] = v[r] * v[c] + if r == c { 1.0 } else { 0.0 };
                    }
                }
            }
            q
        };
        let mut p = vec![0.0; w * w];
        blocks.solve(&f, &h, &term(false), &mut p).unwrap();
        let coupled = term(true);
        blocks.solve_again(&f, &h, &coupled, &mut p).unwrap();
        assert!(
            !blocks.used_full,
            "the coupled right-hand side took the undivided solve"
        );
        let mut whole = SecondOrderWork::new(n);
        let mut reference = vec![0.0; w * w];
        whole.solve(&f, &h, &coupled, &mut reference).unwrap();
        let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (k, (a, b)) in p.iter().zip(&reference).enumerate() {
            assert!((a - b).abs() <= 1e-12 * scale, "entry {k}: {a} against {b}");
        }
    }

    /// The reduced solve makes the Sylvester residual zero to rounding, for the full car's
    /// block sizes and others, with a right-hand side of every block nonzero.
    #[test]
    fn the_cross_block_solves_its_sylvester_equation() {
        for (ma, mb) in [(4, 3), (3, 4), (1, 2), (2, 2), (3, 3)] {
            let (fa, ha) = system(ma, 7 + ma as u64);
            let (fb, hb) = system(mb, 70 + mb as u64);
            let (wa, wb) = (2 * ma, 2 * mb);
            let c: Vec<f64> = (0..wa * wb)
                .map(|k| ((k * 37 % 11) as f64 - 5.0) * 0.3)
                .collect();
            let mut x = vec![0.0; wa * wb];
            let mut work = CouplingWork::default();
            work.solve((&fa, &ha, ma), (&fb, &hb, mb), &c, &mut x)
                .unwrap();
            assert!(
                work.error_estimate < 1e-13,
                "{ma} x {mb}: {}",
                work.error_estimate
            );
            let r = residual((&fa, &ha, ma), (&fb, &hb, mb), &c, &x);
            let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs())) * 1e3;
            let worst = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(
                worst < 1e-12 * scale,
                "{ma} x {mb}: residual {worst}, scale {scale}"
            );
        }
    }
}
