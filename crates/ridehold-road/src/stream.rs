//! Road profiles of any length, synthesised block by block in bounded memory: Gaussian white
//! noise through the FIR filter whose gain is $\sqrt{G_d}$ on the band, by overlap-save FFT
//! convolution.
//!
//! Unit white noise $\varepsilon_j$ at spacing $\Delta x$ through a kernel $h$,
//! $r_j = \sum_i h_i\,\varepsilon_{j-i}$, has the one-sided PSD
//! $G_r(n) = 2\Delta x\,|\hat H(n)|^2$ with $\hat H(n) = \sum_i h_i e^{-2\pi i n i\Delta x}$.
//! The kernel is the inverse DFT, on $K$ points, of $\hat H_k = \sqrt{G_d(n_k)/(2\Delta x)}$ at
//! $n_k = k/(K\Delta x)$ in the band (zero outside), so $G_r(n_k) = G_d(n_k)$ at every grid
//! frequency and, by Parseval, the variance $\sum_i h_i^2 = \sum_k G_d(n_k)\,\Delta n$ is the
//! band's Riemann sum, as for [`crate::synthesize`]. Unlike the random-phase record, every
//! sample is Gaussian and the record's mean square is random: a simulation on a stream carries
//! a standard error, and a record of any length needs only the kernel and one block.
//!
//! $K$ is the smallest power of two with $K\Delta x \ge 4/n_{\min}$: the grid spacing
//! $\Delta n \le n_{\min}/4$ resolves the band's long-wave end, and a vehicle's transmissibility,
//! which varies over $\zeta f/V \gg \Delta n$, averages the FIR's ripple between grid points.

use std::f64::consts::PI;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

use crate::{Coherence, CoherentStream, Road, RoadError, RoadShape, MAX_SAMPLES};

/// How many of the band's longest wavelengths $1/n_{\min}$ the kernel spans:
/// $K\Delta x \ge$ this $/\,n_{\min}$, so that $\Delta n \le n_{\min}/4$.
pub const KERNEL_WAVELENGTHS: f64 = 4.0;

/// Unit Gaussian deviates from a seeded ChaCha8 generator (Box-Muller, in pairs).
#[derive(Debug, Clone)]
pub(crate) struct Gaussian {
    rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl Gaussian {
    pub(crate) fn new(seed: u64) -> Self {
        Gaussian {
            rng: ChaCha8Rng::seed_from_u64(seed),
            spare: None,
        }
    }

    /// $\sqrt{-2\ln u_1}\,(\cos 2\pi u_2, \sin 2\pi u_2)$, $u_1 \in (0, 1]$.
    pub(crate) fn next(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1 = 1.0 - self.rng.gen::<f64>();
        let u2 = self.rng.gen::<f64>();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// An endless road profile at spacing $\Delta x$, one height per call of [`Iterator::next`].
///
/// ```
/// use ridehold_road::{Iso8608Class, Road, RoadShape, RoadStream};
///
/// let road = Road::from_class(Iso8608Class::B);
/// let stream = RoadStream::new(&road, RoadShape::white(), 0.05, (0.05, 5.0), 7)?;
/// // the stream's variance is the band integral of G_d, but for the tapered edge cells
/// let (low, high) = stream.band();
/// let band = road.displacement_variance(low, high)?;
/// let inner = road.displacement_variance(low + stream.spacing(), high - stream.spacing())?;
/// assert!(inner < stream.variance() && stream.variance() < band);
/// let heights: Vec<f64> = stream.take(1000).collect();
/// assert_eq!(heights.len(), 1000);
/// # Ok::<(), ridehold_road::RoadError>(())
/// ```
pub struct RoadStream {
    /// The one line, with the kernel, the noise and the blocks.
    line: CoherentStream,
    dx: f64,
}

impl std::fmt::Debug for RoadStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RoadStream")
            .field("dx", &self.dx)
            .field("band", &self.band())
            .field("kernel_length", &self.kernel_length())
            .finish_non_exhaustive()
    }
}

impl RoadStream {
    /// A stream of `road` with spectrum shape `shape` at spacing `dx` \[m\] over `band`
    /// $[n_\min, n_\max]$ \[cycle/m\] (clipped to the Nyquist frequency $1/(2\Delta x)$); the
    /// same seed gives the same road everywhere. It is the one line of a [`CoherentStream`].
    ///
    /// # Errors
    /// [`RoadError::NotPositive`] for a non-positive spacing or band end;
    /// [`RoadError::EmptyBand`] for a band that holds no grid frequency;
    /// [`RoadError::KernelTooLong`] when $4/(n_\min\Delta x)$ exceeds [`MAX_SAMPLES`].
    pub fn new(
        road: &Road,
        shape: RoadShape,
        dx: f64,
        band: (f64, f64),
        seed: u64,
    ) -> Result<Self, RoadError> {
        let line =
            CoherentStream::new(road, shape, Coherence::Independent, &[0.0], dx, band, seed)?;
        Ok(RoadStream { line, dx })
    }

    /// Sample spacing $\Delta x$ \[m\].
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// The band \[cycle/m\] the kernel's grid frequencies $n_k$ cover, each the cell
    /// $[n_k - \Delta n/2, n_k + \Delta n/2]$; the taper softens its two edges over about one
    /// cell, inside the band that [`crate::synthesize`] would use for the same dynamics.
    pub fn band(&self) -> (f64, f64) {
        self.line.band()
    }

    /// The kernel's grid spacing $\Delta n = 1/(K\Delta x)$ \[cycle/m\].
    pub fn spacing(&self) -> f64 {
        1.0 / (self.kernel_length() as f64 * self.dx)
    }

    /// The heights' variance $\sum_i h_i^2 = \sum_k G_d(n_k)\Delta n$ [m$^2$].
    pub fn variance(&self) -> f64 {
        self.line.variance()
    }

    /// Kernel length $K$: the memory is about $28K$ numbers (three FFT buffers of $4K$ complex
    /// values, one block and the overlap), whatever the length read.
    pub fn kernel_length(&self) -> usize {
        self.line.kernel_length()
    }
}

impl Iterator for RoadStream {
    type Item = f64;

    /// The next height \[m\]; the stream never ends.
    fn next(&mut self) -> Option<f64> {
        let mut h = [0.0];
        self.line.next_into(&mut h);
        Some(h[0])
    }
}

/// The kernel's frequency grid: $K$ taps (the smallest power of two, at least 64, with
/// $K\Delta x \ge 4/n_\min$), spacing $\Delta n = 1/(K\Delta x)$, and the grid indices
/// $k_{lo}..=k_{hi}$ inside the band clipped to the Nyquist frequency.
pub(crate) struct KernelGrid {
    pub(crate) k: usize,
    pub(crate) dn: f64,
    pub(crate) k_lo: usize,
    pub(crate) k_hi: usize,
}

impl KernelGrid {
    /// # Errors
    /// As [`RoadStream::new`] (the spacing and band are validated by its caller).
    pub(crate) fn new(dx: f64, band: (f64, f64)) -> Result<Self, RoadError> {
        let needed = KERNEL_WAVELENGTHS / (band.0 * dx);
        if needed > MAX_SAMPLES as f64 {
            return Err(RoadError::KernelTooLong {
                n_min: band.0,
                dx,
                samples: needed,
                limit: MAX_SAMPLES,
            });
        }
        let k = (needed.ceil() as usize).max(64).next_power_of_two();
        let dn = 1.0 / (k as f64 * dx);
        let hi = band.1.min(0.5 / dx * (1.0 - 1e-12));
        let k_lo = (band.0 / dn).ceil().max(1.0) as usize;
        let k_hi = (hi / dn).floor() as usize;
        if k_lo > k_hi {
            return Err(RoadError::EmptyBand {
                low: band.0,
                high: hi,
            });
        }
        Ok(KernelGrid { k, dn, k_lo, k_hi })
    }

    /// The band its cells cover, $[(k_{lo} - \frac12)\Delta n, (k_{hi} + \frac12)\Delta n]$.
    pub(crate) fn band(&self) -> (f64, f64) {
        (
            (self.k_lo as f64 - 0.5) * self.dn,
            (self.k_hi as f64 + 0.5) * self.dn,
        )
    }
}

/// The real kernel of $K$ taps whose DFT is `gain(k)` for $k$ in `band` (and its mirror
/// $K - k$), zero elsewhere, rotated by $K/2$ so that its centre is in the middle and tapered
/// by the Hann window $\sin^2(\pi i/K)$:
/// $h_i = \sin^2(\pi i/K)\,\frac{2}{K}\sum_{k} \hat H_k \cos\big(2\pi k (i - K/2)/K\big)$.
/// The taper keeps the gain at the grid frequencies where $\hat H$ is smooth (its DFT is the
/// three taps $\tfrac14, \tfrac12, \tfrac14$ on the rotated spectrum) and removes the leakage
/// of the untapered kernel between them, whose $1/m^2$ side lobes carried the steep long-wave
/// end of a $w = 3$ road up to the wheel-hop band (a tyre load 2 % high).
pub(crate) fn centred_kernel(
    k: usize,
    band: std::ops::RangeInclusive<usize>,
    gain: impl Fn(usize) -> f64,
) -> Vec<f64> {
    let mut spectrum = vec![Complex::new(0.0, 0.0); k];
    for i in band {
        let g = gain(i);
        spectrum[i].re = g;
        if i != k - i {
            spectrum[k - i].re = g;
        }
    }
    FftPlanner::new().plan_fft_inverse(k).process(&mut spectrum);
    (0..k)
        .map(|i| {
            let taper = (PI * i as f64 / k as f64).sin().powi(2);
            taper * spectrum[(i + k / 2) % k].re / k as f64
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Iso8608Class;

    /// Overlap-save is the linear convolution across block boundaries: three blocks of the
    /// stream against the direct sum over the same noise, to rounding of the FFT.
    #[test]
    fn blocks_join_into_one_convolution() {
        let road = Road::from_class(Iso8608Class::C);
        let dx = 0.5;
        let stream = RoadStream::new(&road, RoadShape::white(), dx, (0.2, 0.9), 5).unwrap();
        let k = stream.kernel_length();
        let gain = |i: usize| {
            let dn = 1.0 / (k as f64 * dx);
            (road.displacement_psd(i as f64 * dn) / (2.0 * dx)).sqrt()
        };
        let dn = 1.0 / (k as f64 * dx);
        let band = (0.2f64 / dn).ceil() as usize..=(0.9f64 / dn).floor() as usize;
        let h = centred_kernel(k, band, gain);
        let count = 3 * (3 * k + 1) + 5;
        let mut noise = Gaussian::new(5);
        let x: Vec<f64> = (0..count + k - 1).map(|_| noise.next()).collect();
        let sd = stream.variance().sqrt();
        for (j, got) in stream.take(count).enumerate() {
            let direct: f64 = (0..k).map(|i| h[i] * x[j + k - 1 - i]).sum();
            assert!(
                (got - direct).abs() < 1e-12 * sd,
                "sample {j}: {got} vs {direct}"
            );
        }
    }

    /// The kernel's energy is the band integral of $G_d$ but for the edge cells the taper
    /// softens: between the integral over the band less one cell at each end and the integral
    /// over the whole band, for a white velocity and for a steep $w = 3$ road.
    #[test]
    fn variance_is_the_band_integral_but_for_the_edges() {
        let road = Road::from_class(Iso8608Class::B);
        for shape in [RoadShape::white(), RoadShape::new(3.0, 0.0).unwrap()] {
            let s = RoadStream::new(&road, shape, 0.05, (0.05, 5.0), 1).unwrap();
            let integral = |lo: f64, hi: f64| {
                let n = 20_000;
                let h = (hi / lo).ln() / n as f64;
                (0..n)
                    .map(|i| {
                        let x = lo * ((i as f64 + 0.5) * h).exp();
                        road.shaped_displacement_psd(x, shape) * x * h
                    })
                    .sum::<f64>()
            };
            let (lo, hi) = s.band();
            let dn = s.spacing();
            let (inner, band) = (integral(lo + dn, hi - dn), integral(lo, hi));
            assert!(
                inner < s.variance() && s.variance() < band,
                "{shape:?}: {} outside [{inner}, {band}]",
                s.variance()
            );
        }
    }

    /// The Welch estimate of a long stream against $G_d(n)$ in octave bands, within three
    /// standard errors (a Gaussian profile's periodogram has the same spread as the
    /// random-phase record's); and the mean square of $10^6$ samples within four standard errors of the
    /// variance (the samples are correlated: the error is estimated from 50 batch means).
    #[test]
    fn welch_estimate_lies_on_the_class_line() {
        let road = Road::from_class(Iso8608Class::B);
        let dx = 0.05;
        let stream = RoadStream::new(&road, RoadShape::white(), dx, (0.02, 8.0), 3).unwrap();
        let variance = stream.variance();
        let heights: Vec<f64> = stream.take(1_000_000).collect();
        crate::welch::assert_octaves_on_the_line(&heights, dx, &road);
        let batches: Vec<f64> = heights
            .chunks(20_000)
            .map(|c| c.iter().map(|h| h * h).sum::<f64>() / c.len() as f64)
            .collect();
        let mean = batches.iter().sum::<f64>() / batches.len() as f64;
        let sd = (batches.iter().map(|b| (b - mean).powi(2)).sum::<f64>()
            / (batches.len() - 1) as f64)
            .sqrt();
        let se = sd / (batches.len() as f64).sqrt();
        assert!(
            (mean - variance).abs() < 4.0 * se,
            "{mean} vs {variance} (se {se})"
        );
    }

    #[test]
    fn same_seed_same_road_other_seed_other_road() {
        let road = Road::from_class(Iso8608Class::C);
        let make = |seed| RoadStream::new(&road, RoadShape::white(), 0.1, (0.01, 2.0), seed);
        let a: Vec<f64> = make(42).unwrap().take(20_000).collect();
        let b: Vec<f64> = make(42).unwrap().take(20_000).collect();
        let c: Vec<f64> = make(43).unwrap().take(20_000).collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn rejects_bad_arguments() {
        let road = Road::from_class(Iso8608Class::A);
        let white = RoadShape::white();
        assert!(matches!(
            RoadStream::new(&road, white, 0.0, (0.01, 1.0), 0),
            Err(RoadError::NotPositive { field: "dx", .. })
        ));
        assert!(matches!(
            RoadStream::new(&road, white, 0.1, (2.0, 1.0), 0),
            Err(RoadError::EmptyBand { .. })
        ));
        assert!(matches!(
            RoadStream::new(&road, white, 1e-3, (1e-9, 1.0), 0),
            Err(RoadError::KernelTooLong { .. })
        ));
    }
}
