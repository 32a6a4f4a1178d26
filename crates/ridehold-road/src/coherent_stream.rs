//! Coherent road profiles of any length: several parallel lines of one road, block by block in
//! bounded memory, with the cross-spectra of a [`Coherence`].
//!
//! Lines $a = 1..L$ with the coherence matrix $\Gamma(n)$ (1 on the diagonal) and the PSD
//! $G_d(n)$ each are $r_a = \sum_{b\le a} h_{ab} * \varepsilon_b$ for $L$ independent unit
//! white noises $\varepsilon_b$ and kernels whose DFTs are
//! $\hat H_{ab}(n) = \sqrt{G_d(n)/(2\Delta x)}\,\Lambda_{ab}(n)$, $\Lambda\Lambda^T = \Gamma$ the
//! Cholesky factor at each grid frequency: then $G_{ac} = \sum_b \Lambda_{ab}\Lambda_{cb}G_d =
//! \Gamma_{ac}G_d$. The kernels are zero-phase and tapered like [`crate::RoadStream`]'s (which
//! is the case $L = 1$), so the lines keep their relative phase; each noise is transformed once
//! per block and each line once back.

use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

use crate::error::positive;
use crate::stream::{centred_kernel, Gaussian, KernelGrid};
use crate::{Coherence, Road, RoadError, RoadShape};

/// Parallel lines of one road at lateral positions, one height per line per step.
///
/// ```
/// use ridehold_road::{Coherence, CoherentStream, Iso8608Class, Road, RoadShape};
///
/// let road = Road::from_class(Iso8608Class::B);
/// let mut pair = CoherentStream::new(
///     &road, RoadShape::white(), Coherence::Isotropic, &[0.765, -0.765], 0.05, (0.05, 5.0), 7,
/// )?;
/// let mut heights = [0.0; 2];
/// pair.next_into(&mut heights);
/// assert!(heights.iter().all(|h| h.is_finite()));
/// # Ok::<(), ridehold_road::RoadError>(())
/// ```
pub struct CoherentStream {
    lines: usize,
    band: (f64, f64),
    variance: f64,
    kernel_length: usize,
    /// $\hat H_{ab}$ for $b \le a$ (row-major lower triangle), FFT of the padded kernels over
    /// the block length.
    kernels: Vec<Vec<Complex<f64>>>,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
    noises: Vec<Gaussian>,
    /// Per noise, its last $K - 1$ samples and its current block's spectrum.
    histories: Vec<Vec<f64>>,
    spectra: Vec<Vec<Complex<f64>>>,
    buffer: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
    /// Per line, the current block's heights; the next one to hand out.
    heights: Vec<Vec<f64>>,
    position: usize,
}

impl std::fmt::Debug for CoherentStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CoherentStream")
            .field("lines", &self.lines)
            .field("band", &self.band)
            .field("kernel_length", &self.kernel_length)
            .finish_non_exhaustive()
    }
}

impl CoherentStream {
    /// Lines of `road` (shape `shape`) at the lateral positions `lateral` \[m\] with the
    /// coherence `coherence`, at spacing `dx` \[m\] over `band` \[cycle/m\], from `seed` (noise
    /// $b$ seeded `seed + b`).
    ///
    /// # Errors
    /// As [`crate::RoadStream::new`]; [`RoadError::OutOfRange`] (`lateral`) for no line or a
    /// position that is not finite.
    pub fn new(
        road: &Road,
        shape: RoadShape,
        coherence: Coherence,
        lateral: &[f64],
        dx: f64,
        band: (f64, f64),
        seed: u64,
    ) -> Result<Self, RoadError> {
        positive("dx", dx)?;
        positive("n_min", band.0)?;
        positive("n_max", band.1)?;
        if let Some(&bad) = lateral.iter().find(|y| !y.is_finite()) {
            return Err(RoadError::OutOfRange {
                field: "lateral",
                range: "finite [m]",
                value: bad,
            });
        }
        if lateral.is_empty() {
            return Err(RoadError::OutOfRange {
                field: "lateral",
                range: "at least one line",
                value: 0.0,
            });
        }
        let grid = KernelGrid::new(dx, band)?;
        let (k, dn, lines) = (grid.k, grid.dn, lateral.len());
        // the Cholesky factor of Gamma at every grid frequency of the band
        let factors: Vec<Vec<f64>> = (grid.k_lo..=grid.k_hi)
            .map(|i| cholesky(&coherence_matrix(coherence, i as f64 * dn, lateral, shape)))
            .collect();
        let length = 4 * k;
        let mut planner = FftPlanner::new();
        let forward = planner.plan_fft_forward(length);
        let inverse = planner.plan_fft_inverse(length);
        let mut kernels = Vec::new();
        let mut variance = 0.0;
        for a in 0..lines {
            for b in 0..=a {
                let gain = |i: usize| {
                    let psd = road.shaped_displacement_psd(i as f64 * dn, shape);
                    (psd / (2.0 * dx)).sqrt() * factors[i - grid.k_lo][a * lines + b]
                };
                let kernel = centred_kernel(k, grid.k_lo..=grid.k_hi, gain);
                if a == 0 {
                    variance = kernel.iter().map(|h| h * h).sum();
                }
                let mut spectrum = vec![Complex::new(0.0, 0.0); length];
                for (s, &h) in spectrum.iter_mut().zip(&kernel) {
                    s.re = h / length as f64;
                }
                forward.process(&mut spectrum);
                kernels.push(spectrum);
            }
        }
        let mut noises: Vec<Gaussian> = (0..lines)
            .map(|b| Gaussian::new(seed.wrapping_add(b as u64)))
            .collect();
        let histories = noises
            .iter_mut()
            .map(|g| (0..k - 1).map(|_| g.next()).collect())
            .collect();
        let scratch = vec![Complex::new(0.0, 0.0); forward.get_inplace_scratch_len()];
        Ok(CoherentStream {
            lines,
            band: grid.band(),
            variance,
            kernel_length: k,
            kernels,
            forward,
            inverse,
            noises,
            histories,
            spectra: vec![vec![Complex::new(0.0, 0.0); length]; lines],
            buffer: vec![Complex::new(0.0, 0.0); length],
            scratch,
            heights: vec![Vec::new(); lines],
            position: 0,
        })
    }

    /// The number of lines $L$.
    pub fn lines(&self) -> usize {
        self.lines
    }

    /// The kernels' length $K$ ([`crate::RoadStream::kernel_length`]).
    pub fn kernel_length(&self) -> usize {
        self.kernel_length
    }

    /// The band \[cycle/m\] the kernels' grid frequencies cover ([`crate::RoadStream::band`]).
    pub fn band(&self) -> (f64, f64) {
        self.band
    }

    /// Each line's variance [m$^2$], $\sum_k G_d(n_k)\,\Delta n$ but for the tapered edges.
    pub fn variance(&self) -> f64 {
        self.variance
    }

    /// The next height of every line \[m\] into `out` (its first [`Self::lines`] entries).
    pub fn next_into(&mut self, out: &mut [f64]) {
        if self.position == self.heights[0].len() {
            self.next_block();
        }
        for (o, h) in out.iter_mut().zip(&self.heights) {
            *o = h[self.position];
        }
        self.position += 1;
    }

    /// The next block of every line: each noise's $3K + 1$ new samples transformed once, each
    /// line $\sum_{b\le a}\hat H_{ab}\hat\varepsilon_b$ transformed back (overlap-save).
    fn next_block(&mut self) {
        let overlap = self.kernel_length - 1;
        let length = self.buffer.len();
        for b in 0..self.lines {
            let (spectrum, history) = (&mut self.spectra[b], &mut self.histories[b]);
            for (s, &x) in spectrum.iter_mut().zip(history.iter()) {
                *s = Complex::new(x, 0.0);
            }
            for s in &mut spectrum[overlap..] {
                *s = Complex::new(self.noises[b].next(), 0.0);
            }
            for (h, s) in history.iter_mut().zip(&spectrum[length - overlap..]) {
                *h = s.re;
            }
            self.forward
                .process_with_scratch(spectrum, &mut self.scratch);
        }
        let mut kernel = 0;
        for a in 0..self.lines {
            self.buffer.fill(Complex::new(0.0, 0.0));
            for b in 0..=a {
                for ((y, h), e) in self
                    .buffer
                    .iter_mut()
                    .zip(&self.kernels[kernel])
                    .zip(&self.spectra[b])
                {
                    *y += h * e;
                }
                kernel += 1;
            }
            self.inverse
                .process_with_scratch(&mut self.buffer, &mut self.scratch);
            self.heights[a].clear();
            self.heights[a].extend(self.buffer[overlap..].iter().map(|c| c.re));
        }
        self.position = 0;
    }
}

/// $\Gamma_{ab} = \gamma(n, |y_a - y_b|)$, row-major.
fn coherence_matrix(coherence: Coherence, n: f64, lateral: &[f64], shape: RoadShape) -> Vec<f64> {
    let lines = lateral.len();
    let mut g = vec![0.0; lines * lines];
    for a in 0..lines {
        for b in 0..lines {
            g[a * lines + b] = coherence.value(n, (lateral[a] - lateral[b]).abs(), shape);
        }
    }
    g
}

/// The lower Cholesky factor $\Lambda$ of the positive semi-definite $\Gamma$ (row-major): a
/// pivot that rounding makes zero or negative (two lines closer than the wavelength resolves)
/// is zero, its column below too, so $\Lambda\Lambda^T = \Gamma$ to rounding.
fn cholesky(g: &[f64]) -> Vec<f64> {
    let n = (g.len() as f64).sqrt().round() as usize;
    let mut l = vec![0.0f64; n * n];
    for j in 0..n {
        let d = g[j * n + j] - (0..j).map(|k| l[j * n + k].powi(2)).sum::<f64>();
        let pivot = if d > 1e-14 { d.sqrt() } else { 0.0 };
        l[j * n + j] = pivot;
        for i in j + 1..n {
            let s = g[i * n + j] - (0..j).map(|k| l[i * n + k] * l[j * n + k]).sum::<f64>();
            l[i * n + j] = if pivot > 0.0 { s / pivot } else { 0.0 };
        }
    }
    l
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{fit_coherence, Iso8608Class};

    #[test]
    fn welch_coherence_of_a_pair_is_gamma() {
        // two lines 1.5 m apart on the isotropic surface, 40 km at 0.1 m: the third-octave
        // Welch coherence against gamma averaged over the band with the PSD's weight
        let road = Road::from_class(Iso8608Class::B);
        let shape = RoadShape::white();
        let separation = 1.5;
        let dx = 0.1;
        let mut pair = CoherentStream::new(
            &road,
            shape,
            Coherence::Isotropic,
            &[0.0, separation],
            dx,
            (0.011, 4.0),
            11,
        )
        .unwrap();
        let count = 400_000;
        let (mut left, mut right) = (Vec::with_capacity(count), Vec::with_capacity(count));
        let mut h = [0.0; 2];
        for _ in 0..count {
            pair.next_into(&mut h);
            left.push(h[0]);
            right.push(h[1]);
        }
        let bands = fit_coherence(&left, &right, dx, Some((0.02, 2.0))).unwrap();
        assert!(bands.len() >= 15);
        let mut checked = 0;
        for b in &bands {
            let (lo, hi) = (
                b.centre * 2f64.powf(-1.0 / 6.0),
                b.centre * 2f64.powf(1.0 / 6.0),
            );
            let steps = 200;
            let (mut num, mut den) = (0.0, 0.0);
            for s in 0..steps {
                let n = lo + (hi - lo) * (s as f64 + 0.5) / steps as f64;
                let g = road.shaped_displacement_psd(n, shape);
                num += g * Coherence::Isotropic.value(n, separation, shape);
                den += g;
            }
            let expected = num / den;
            // the estimate's standard error is about (1 - gamma^2) / sqrt(nu), nu the Welch
            // bins times segments in the band (at least 100 here): four of them
            let tolerance = 4.0 * (1.0 - expected * expected).max(0.02) / 10.0;
            assert!(
                (b.coherence - expected).abs() < tolerance,
                "n {:.3}: {} against {expected} (+- {tolerance})",
                b.centre,
                b.coherence
            );
            checked += 1;
        }
        assert!(checked >= 15);
        // and the far end is nearly independent, the near end nearly one
        assert!(bands.last().unwrap().coherence.abs() < 0.2);
        assert!(bands[0].coherence > 0.7);
    }

    #[test]
    fn cholesky_of_a_nearly_singular_coherence() {
        // two lines 1 mm apart at long wavelengths: Gamma is one to 1e-9
        let g = coherence_matrix(
            Coherence::Isotropic,
            0.01,
            &[0.0, 0.001, 1.5],
            RoadShape::white(),
        );
        let l = cholesky(&g);
        for i in 0..3 {
            for j in 0..3 {
                let s: f64 = (0..3).map(|k| l[i * 3 + k] * l[j * 3 + k]).sum();
                assert!(
                    (s - g[i * 3 + j]).abs() < 1e-7,
                    "{i}{j}: {s} against {}",
                    g[i * 3 + j]
                );
            }
        }
    }
}
