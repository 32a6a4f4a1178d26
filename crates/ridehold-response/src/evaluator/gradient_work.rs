//! The buffers of the prepared gradient and its small kernels (`adjoint.rs`).
#![allow(clippy::needless_range_loop)] // index loops over small matrices read as the formulas

use crate::input::NoisePair;
use crate::simd::sized;
use crate::RideResponse;

/// The delayed terms sharing one delay: one Fréchet derivative serves them all.
#[derive(Debug, Clone)]
pub(super) struct DelayGroup {
    pub(super) delay: f64,
    /// Delayed noise pairs $(j, k, d)$: input $k$ sees input $j$'s road `delay` later; $d$
    /// counts the delayed pairs (the block of $e^{A\tau}b_j$ that the evaluation kept).
    pub(super) noise: Vec<(usize, usize, usize)>,
    /// Warp pairs $(j, k)$: input $j$ sees the road of input $k$ of its track `delay` later.
    pub(super) warp: Vec<(usize, usize)>,
}

/// The buffers of [`super::Evaluator::gradient`], allocated once.
#[derive(Debug, Clone)]
pub(super) struct GradientWork {
    pub(super) groups: Vec<DelayGroup>,
    pub(super) alpha: Vec<f64>,
    /// $K^{-1}$, row-major.
    pub(super) kinv: Vec<f64>,
    /// $T^{-1}WT^{-1}$, then $Y$, then $\Lambda$ ($2n\times 2n$), and a product buffer.
    pub(super) rhs: Vec<f64>,
    pub(super) y: Vec<f64>,
    pub(super) lambda: Vec<f64>,
    pub(super) product: Vec<f64>,
    /// $G_A$: the coefficient of $\mathrm dA_{n+a,b}$ at `a * 2n + b`.
    pub(super) ga: Vec<f64>,
    /// $G_B$: the coefficient of $\mathrm dB_{a,j}$ ($a < n$) at `a * m + j`.
    pub(super) gb: Vec<f64>,
    /// $\Lambda b_k$ per input ($m$ blocks of $2n$).
    pub(super) lambda_b: Vec<f64>,
    /// The warp's $v_j = A^{-T}u_j$ per input, and whether it is non-zero.
    pub(super) warp: Vec<f64>,
    pub(super) has_warp: Vec<bool>,
    /// The direction $E = \sum_pl_pr_p^T$ of one delay's Fréchet term by its factors (as many
    /// as the largest group has pairs, $2n$ each), and its adjoint derivative ($2n\times 2n$).
    pub(super) left: Vec<f64>,
    pub(super) right: Vec<f64>,
    pub(super) frechet: Vec<f64>,
    /// Vectors of $2n$.
    pub(super) u: Vec<f64>,
    pub(super) v: Vec<f64>,
    /// $G_K$, $G_C$ and an $n\times n$ buffer.
    pub(super) gk: Vec<f64>,
    pub(super) gc: Vec<f64>,
    pub(super) nn: Vec<f64>,
    /// The response at unit intensity whose measures weight the output variances, kept
    /// between calls (its wheels' names allocated once).
    pub(super) unit: Option<RideResponse>,
}

impl GradientWork {
    /// Buffers for $n$ degrees of freedom, $m$ inputs and `outputs` outputs on a road with the
    /// noise pairs `noise` and the per-input `(track, delay)` of `delays`.
    pub(super) fn new(
        n: usize,
        m: usize,
        outputs: usize,
        noise: &[NoisePair],
        delays: &[(usize, f64)],
    ) -> Self {
        let w = 2 * n;
        let groups = delay_groups(noise, delays);
        let (nn, ww) = (vec![0.0; n * n], vec![0.0; w * w]);
        let factors = most_factors(&groups);
        GradientWork {
            groups,
            alpha: vec![0.0; outputs],
            kinv: nn.clone(),
            rhs: ww.clone(),
            y: ww.clone(),
            lambda: ww.clone(),
            product: ww.clone(),
            ga: vec![0.0; n * w],
            gb: vec![0.0; n * m],
            lambda_b: vec![0.0; m * w],
            warp: vec![0.0; m * w],
            has_warp: vec![false; m],
            left: vec![0.0; factors * w],
            right: vec![0.0; factors * w],
            frechet: ww,
            u: vec![0.0; w],
            v: vec![0.0; w],
            gk: nn.clone(),
            gc: nn.clone(),
            nn,
            unit: None,
        }
    }

    /// The same buffers for another road of the same vehicle (a speed sweep's next speed):
    /// only the delay groups change, and the Fréchet factors grow when a group grows.
    pub(super) fn set_road(&mut self, noise: &[NoisePair], delays: &[(usize, f64)]) {
        delay_groups_into(noise, delays, &mut self.groups);
        let size = most_factors(&self.groups) * self.u.len();
        if self.left.len() < size {
            self.left.resize(size, 0.0);
            self.right.resize(size, 0.0);
        }
    }
}

/// The delayed terms of the noise pairs `noise` and of the warp pairs of the per-input
/// `(track, delay)` of `delays`, grouped by delay (to the bit).
fn delay_groups(noise: &[NoisePair], delays: &[(usize, f64)]) -> Vec<DelayGroup> {
    let mut groups = Vec::new();
    delay_groups_into(noise, delays, &mut groups);
    groups
}

/// [`delay_groups`] written into `groups`, reusing its vectors: the groups in the order their
/// delays first appear (the noise pairs first, then the warp pairs), each with its pairs in
/// order.
fn delay_groups_into(noise: &[NoisePair], delays: &[(usize, f64)], groups: &mut Vec<DelayGroup>) {
    let mut used = 0;
    let mut group = |groups: &mut Vec<DelayGroup>, delay: f64| -> usize {
        if let Some(i) = groups[..used]
            .iter()
            .position(|g| g.delay.to_bits() == delay.to_bits())
        {
            return i;
        }
        if used == groups.len() {
            groups.push(DelayGroup {
                delay,
                noise: Vec::new(),
                warp: Vec::new(),
            });
        }
        let g = &mut groups[used];
        g.delay = delay;
        g.noise.clear();
        g.warp.clear();
        used += 1;
        used - 1
    };
    let mut d = 0;
    for p in noise {
        if let NoisePair::Delayed { j, k, delay } = *p {
            let g = group(groups, delay);
            groups[g].noise.push((j, k, d));
            d += 1;
        }
    }
    for (j, &(track, tau_j)) in delays.iter().enumerate() {
        if tau_j == 0.0 {
            continue;
        }
        for (k, &(track_k, tau_k)) in delays.iter().enumerate() {
            if track_k == track && tau_k < tau_j {
                let g = group(groups, tau_j - tau_k);
                groups[g].warp.push((j, k));
            }
        }
    }
    groups.truncate(used);
}

/// The most pairs of one group: the Fréchet factors one derivative takes.
fn most_factors(groups: &[DelayGroup]) -> usize {
    groups
        .iter()
        .map(|g| g.noise.len() + g.warp.len())
        .max()
        .unwrap_or(0)
}

/// `out` $= TYT$ for $T = \mathrm{diag}(T_1, T_2)$ of two row-major $n\times n$ blocks and a
/// row-major $2n\times 2n$ `y`, through `tmp`.
pub(super) fn sandwich(
    t1: &[f64],
    t2: &[f64],
    y: &[f64],
    tmp: &mut [f64],
    out: &mut [f64],
    n: usize,
) {
    let w = 2 * n;
    // tmp = Y T
    for r in 0..w {
        for c in 0..n {
            let (mut lo, mut hi) = (0.0, 0.0);
            for k in 0..n {
                lo += y[r * w + k] * t1[k * n + c];
                hi += y[r * w + n + k] * t2[k * n + c];
            }
            tmp[r * w + c] = lo;
            tmp[r * w + n + c] = hi;
        }
    }
    // out = T tmp
    for r in 0..n {
        for c in 0..w {
            let (mut lo, mut hi) = (0.0, 0.0);
            for k in 0..n {
                lo += t1[r * n + k] * tmp[k * w + c];
                hi += t2[r * n + k] * tmp[(n + k) * w + c];
            }
            out[r * w + c] = lo;
            out[(n + r) * w + c] = hi;
        }
    }
}

/// [`sandwich`] for a diagonal $T_2$ (the diagonal `t2` of a diagonal mass matrix: every
/// bundled model), a quarter of the work; the bundled models' sizes as constants, whose loops
/// the compiler unrolls (the same operations in the same order).
pub(super) fn sandwich_diagonal(
    t1: &[f64],
    t2: &[f64],
    y: &[f64],
    tmp: &mut [f64],
    out: &mut [f64],
    n: usize,
) {
    sized!(n in [4, 7] => sandwich_diagonal_sized(t1, t2, y, tmp, out, n))
}

#[inline(always)]
fn sandwich_diagonal_sized(
    t1: &[f64],
    t2: &[f64],
    y: &[f64],
    tmp: &mut [f64],
    out: &mut [f64],
    n: usize,
) {
    let w = 2 * n;
    let (t1, t2, y, tmp, out) = (
        &t1[..n * n],
        &t2[..n],
        &y[..w * w],
        &mut tmp[..w * w],
        &mut out[..w * w],
    );
    // tmp = Y T
    for (trow, yrow) in tmp.chunks_exact_mut(w).zip(y.chunks_exact(w)) {
        let (lo, hi) = trow.split_at_mut(n);
        lo.fill(0.0);
        for (&yk, krow) in yrow[..n].iter().zip(t1.chunks_exact(n)) {
            for (o, &kv) in lo.iter_mut().zip(krow) {
                *o += yk * kv;
            }
        }
        for ((o, &yv), &d) in hi.iter_mut().zip(&yrow[n..]).zip(t2) {
            *o = yv * d;
        }
    }
    // out = T tmp
    let (top, bottom) = out.split_at_mut(n * w);
    for (orow, krow) in top.chunks_exact_mut(w).zip(t1.chunks_exact(n)) {
        orow.fill(0.0);
        for (&kv, trow) in krow.iter().zip(tmp.chunks_exact(w)) {
            for (o, &tv) in orow.iter_mut().zip(trow) {
                *o += kv * tv;
            }
        }
    }
    for ((orow, trow), &d) in bottom
        .chunks_exact_mut(w)
        .zip(tmp[n * w..].chunks_exact(w))
        .zip(t2)
    {
        for (o, &tv) in orow.iter_mut().zip(trow) {
            *o = d * tv;
        }
    }
}

/// `out` $= Xv$ for a row-major square `x`.
pub(super) fn matvec(x: &[f64], v: &[f64], out: &mut [f64]) {
    let w = v.len();
    for (o, row) in out.iter_mut().zip(x.chunks_exact(w)) {
        *o = crate::linalg::dot(row, v);
    }
}

/// What [`stiffness_and_damping_coefficients`] maps: $K^{-1}$ and $M^{-1}$ (row-major
/// $n\times n$, the second also by its diagonal when $M$ is diagonal), $G_B$ ($n\times m$),
/// the static response $S$ ($m$ rows of $n$) and $G_A$ ($n\times 2n$).
pub(super) struct Coefficients<'a> {
    pub(super) kinv: &'a [f64],
    pub(super) minv: &'a [f64],
    pub(super) minv_diagonal: Option<&'a [f64]>,
    pub(super) gb: &'a [f64],
    pub(super) static_response: &'a [f64],
    pub(super) ga: &'a [f64],
}

/// $G_K = M^{-T}G_F + K^{-T}G_BS^T$ and $G_C = M^{-T}G_H$ with $G_F$, $G_H$ the halves of
/// $-G_A$ (`docs/theory.md` §9), row by row so that the rows vectorise, with a diagonal
/// $M^{-1}$ by its diagonal; `nn` receives $G_BS^T$.
pub(super) fn stiffness_and_damping_coefficients(
    c: &Coefficients<'_>,
    nn: &mut [f64],
    gk: &mut [f64],
    gc: &mut [f64],
    n: usize,
    m: usize,
) {
    let w = 2 * n;
    // (G_B S^T)_rc = sum_j G_B[r][j] S[j][c]
    for (row, gb) in nn.chunks_exact_mut(n).zip(c.gb.chunks_exact(m)) {
        row.fill(0.0);
        for (&g, s) in gb.iter().zip(c.static_response.chunks_exact(n)) {
            if g != 0.0 {
                axpy(row, g, s);
            }
        }
    }
    // row r of K^-T (G_B S^T) = sum_i K^-1[i][r] (G_B S^T)[i]
    gk[..n * n].fill(0.0);
    gc[..n * n].fill(0.0);
    for (i, (nn_i, ga_i)) in nn.chunks_exact(n).zip(c.ga.chunks_exact(w)).enumerate() {
        for (r, gk_r) in gk.chunks_exact_mut(n).enumerate() {
            let k = c.kinv[i * n + r];
            if k != 0.0 {
                axpy(gk_r, k, nn_i);
            }
        }
        let (gf, gh) = ga_i.split_at(n);
        match c.minv_diagonal {
            Some(d) => {
                axpy(&mut gk[i * n..(i + 1) * n], -d[i], gf);
                axpy(&mut gc[i * n..(i + 1) * n], -d[i], gh);
            }
            None => {
                for (r, (gk_r, gc_r)) in gk
                    .chunks_exact_mut(n)
                    .zip(gc.chunks_exact_mut(n))
                    .enumerate()
                {
                    let v = c.minv[i * n + r];
                    if v != 0.0 {
                        axpy(gk_r, -v, gf);
                        axpy(gc_r, -v, gh);
                    }
                }
            }
        }
    }
}

/// `y` $\mathrel{+}= a x$.
fn axpy(y: &mut [f64], a: f64, x: &[f64]) {
    for (o, &v) in y.iter_mut().zip(x) {
        *o += a * v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The row-wise $G_K$, $G_C$ against the formula written out entry by entry, for a dense
    /// and a diagonal $M^{-1}$ (the diagonal one given both ways).
    #[test]
    fn coefficients_match_the_entrywise_formula() {
        let (n, m) = (3, 2);
        let w = 2 * n;
        let value = |i: usize, k: f64| ((i as f64 * 0.37 + k).sin() * 3.0).round() / 2.0;
        let kinv: Vec<f64> = (0..n * n).map(|i| value(i, 0.1)).collect();
        let dense: Vec<f64> = (0..n * n).map(|i| value(i, 0.7)).collect();
        let d = [0.5, 2.0, 0.25];
        let mut diagonal = vec![0.0; n * n];
        for i in 0..n {
            diagonal[i * n + i] = d[i];
        }
        let gb: Vec<f64> = (0..n * m).map(|i| value(i, 1.3)).collect();
        let s: Vec<f64> = (0..m * n).map(|i| value(i, 2.1)).collect();
        let ga: Vec<f64> = (0..n * w).map(|i| value(i, 2.9)).collect();
        for (minv, minv_diagonal) in [(&dense, None), (&diagonal, Some(&d[..])), (&diagonal, None)]
        {
            let (mut nn, mut gk, mut gc) = (vec![0.0; n * n], vec![0.0; n * n], vec![0.0; n * n]);
            let c = Coefficients {
                kinv: &kinv,
                minv,
                minv_diagonal,
                gb: &gb,
                static_response: &s,
                ga: &ga,
            };
            stiffness_and_damping_coefficients(&c, &mut nn, &mut gk, &mut gc, n, m);
            for r in 0..n {
                for col in 0..n {
                    let gbs =
                        |i: usize| (0..m).map(|j| gb[i * m + j] * s[j * n + col]).sum::<f64>();
                    let k: f64 = (0..n)
                        .map(|i| kinv[i * n + r] * gbs(i) - minv[i * n + r] * ga[i * w + col])
                        .sum();
                    let damping: f64 = (0..n).map(|i| -minv[i * n + r] * ga[i * w + n + col]).sum();
                    assert!((gk[r * n + col] - k).abs() < 1e-12 * (1.0 + k.abs()));
                    assert!((gc[r * n + col] - damping).abs() < 1e-12 * (1.0 + damping.abs()));
                    assert!((nn[r * n + col] - gbs(r)).abs() < 1e-12 * (1.0 + gbs(r).abs()));
                }
            }
        }
    }
}
