//! The cross-check of an ill-conditioned second-order solve: the same equation solved again
//! in mass-normalised coordinates and a rescaled time, which rounds differently.

use super::{SecondOrderWork, CERTIFIED_TOLERANCE};
use crate::ResponseError;

impl SecondOrderWork {
    /// The second solution of the last solve when it was cross-checked (row-major $P$).
    pub(crate) fn cross_checked(&self) -> Option<&[f64]> {
        (!self.checked.is_empty()).then_some(&self.checked[..])
    }

    /// Sets the coordinate scaling $D$ of the cross-check (the square roots of a diagonal mass
    /// matrix: mass-normalised coordinates); ones when never set.
    pub(crate) fn set_cross_check_scaling(&mut self, d: &[f64]) {
        self.scaling.clear();
        self.scaling.extend_from_slice(&d[..self.n]);
    }

    /// The second, differently rounded solve of an ill-conditioned problem: the same equation
    /// in the coordinates $\tilde x = Tx$, $T = \mathrm{diag}(D, t_0D)$, and the time
    /// $t/t_0$, $t_0 = 1/\sqrt{\max_i|F_{ii}|}$: $\tilde F = t_0^2DFD^{-1}$,
    /// $\tilde H = t_0DHD^{-1}$, $\tilde Q = t_0TQT$, $P = T^{-1}\tilde PT^{-1}$. Every entry of
    /// the two solutions must agree to [`CERTIFIED_TOLERANCE`] of $\sqrt{P_{ii}P_{jj}}$.
    #[allow(non_snake_case)]
    pub(super) fn cross_check(
        &mut self,
        fr: &[f64],
        hr: &[f64],
        q: &[f64],
        p: &[f64],
    ) -> Result<(), ResponseError> {
        let n = self.n;
        let w = 2 * n;
        let f_max = (0..n).map(|i| fr[i * n + i].abs()).fold(0.0, f64::max);
        let t0 = if f_max > 0.0 && f_max.is_finite() {
            1.0 / f_max.sqrt()
        } else {
            1.0
        };
        let d: Vec<f64> = if self.scaling.len() == n {
            self.scaling.clone()
        } else {
            vec![1.0; n]
        };
        let mut t = vec![0.0; w];
        for i in 0..n {
            t[i] = d[i];
            t[n + i] = t0 * d[i];
        }
        let mut f2 = vec![0.0; n * n];
        let mut h2 = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                f2[i * n + j] = t0 * t0 * d[i] * fr[i * n + j] / d[j];
                h2[i * n + j] = t0 * d[i] * hr[i * n + j] / d[j];
            }
        }
        let mut q2 = vec![0.0; w * w];
        for i in 0..w {
            for j in 0..w {
                q2[i * w + j] = t0 * t[i] * q[i * w + j] * t[j];
            }
        }
        let mut other = SecondOrderWork::new(n);
        other.cross_check_allowed = false;
        let mut p2 = vec![0.0; w * w];
        other.solve(&f2, &h2, &q2, &mut p2)?;
        let mut disagreement = 0.0f64;
        self.checked.clear();
        for i in 0..w {
            for j in 0..w {
                let back = p2[i * w + j] / (t[i] * t[j]);
                self.checked.push(back);
                let scale = (p[i * w + i].abs() * p[j * w + j].abs()).sqrt();
                let diff = (back - p[i * w + j]).abs();
                if diff > 0.0 {
                    disagreement = disagreement.max(if scale > 0.0 {
                        diff / scale
                    } else {
                        f64::INFINITY
                    });
                }
            }
        }
        if disagreement <= CERTIFIED_TOLERANCE {
            Ok(())
        } else {
            Err(ResponseError::Inaccurate {
                estimate: disagreement,
                tolerance: CERTIFIED_TOLERANCE,
            })
        }
    }
}
