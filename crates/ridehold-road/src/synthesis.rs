//! Random road profiles with an ISO 8608 spectrum: harmonic superposition with random phases,
//! evaluated by an inverse FFT (thesis Fig. 2.1, chapter 6's "next step").
//!
//! On a grid $x_j = j\,\Delta x$, $j < N$, the profile is
//! $r(x_j) = \sum_k a_k\cos(2\pi n_kx_j + \varphi_k)$ with $n_k = k/(N\Delta x)$ in the band,
//! $a_k = \sqrt{2G_d(n_k)\Delta n}$, $\Delta n = 1/(N\Delta x)$ and $\varphi_k$ uniform on
//! $[0, 2\pi)$ from a seeded ChaCha8 generator. Its mean square over the record is exactly
//! $\sum_k G_d(n_k)\Delta n$, the band integral of $G_d$ to a Riemann sum.

use std::f64::consts::PI;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

use crate::error::positive;
use crate::{Road, RoadError, RoadShape};

/// A sampled road profile.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadProfile {
    /// Sample spacing $\Delta x$ \[m\].
    pub dx: f64,
    /// Heights $r(x_j)$ \[m\], $x_j = j\Delta x$.
    pub heights: Vec<f64>,
    /// The spatial band $[n_\min, n_\max]$ \[cycle/m\] actually synthesised.
    pub band: (f64, f64),
}

impl RoadProfile {
    /// Mean square of the heights [m$^2$].
    pub fn mean_square(&self) -> f64 {
        self.heights.iter().map(|h| h * h).sum::<f64>() / self.heights.len() as f64
    }

    /// Height at a distance `x` \[m\] by linear interpolation, periodic in the record length.
    pub fn at(&self, x: f64) -> f64 {
        let n = self.heights.len();
        let u = (x / self.dx).rem_euclid(n as f64);
        let i = u.floor() as usize % n;
        let f = u - u.floor();
        self.heights[i] * (1.0 - f) + self.heights[(i + 1) % n] * f
    }
}

/// The largest FFT grid [`synthesize`] builds: $2^{23}$ samples, 8.4 million (a 134 MB spectrum
/// and a 67 MB profile). At 5 cm spacing that is 419 km of road; a simulation at the default
/// time step of a passenger car is about 80 minutes.
pub const MAX_SAMPLES: usize = 1 << 23;

/// Synthesises a profile of at least `length` \[m\] at spacing `dx` \[m\] over the band
/// `[n_min, n_max]` \[cycle/m\] (clipped to the grid's Nyquist frequency $1/(2\Delta x)$).
///
/// # Errors
/// [`RoadError::NotPositive`] for a non-positive length, spacing or band end;
/// [`RoadError::EmptyBand`] when the band holds no grid frequency; [`RoadError::TooLong`] beyond
/// [`MAX_SAMPLES`] samples.
pub fn synthesize(
    road: &Road,
    length: f64,
    dx: f64,
    band: (f64, f64),
    seed: u64,
) -> Result<RoadProfile, RoadError> {
    synthesize_shaped(road, RoadShape::white(), length, dx, band, seed)
}

/// [`synthesize`] on a spectrum of shape `shape` (waviness and cut-off,
/// [`Road::shaped_displacement_psd`]): the same harmonics, amplitudes
/// $a_k = \sqrt{2G_d(n_k)\Delta n}$ of the shaped $G_d$, and the same phases for the same seed.
///
/// # Errors
/// As [`synthesize`].
pub fn synthesize_shaped(
    road: &Road,
    shape: RoadShape,
    length: f64,
    dx: f64,
    band: (f64, f64),
    seed: u64,
) -> Result<RoadProfile, RoadError> {
    positive("length", length)?;
    positive("dx", dx)?;
    positive("n_min", band.0)?;
    positive("n_max", band.1)?;
    let samples = (length / dx).ceil();
    if samples.is_nan() || samples > MAX_SAMPLES as f64 {
        return Err(RoadError::TooLong {
            length,
            dx,
            samples,
            limit: MAX_SAMPLES,
        });
    }
    let n = (samples as usize).max(2).next_power_of_two();
    let dn = 1.0 / (n as f64 * dx);
    let nyquist = 0.5 / dx;
    let hi = band.1.min(nyquist * (1.0 - 1e-12));
    let k_lo = (band.0 / dn).ceil().max(1.0) as usize;
    let k_hi = (hi / dn).floor() as usize;
    if k_lo > k_hi {
        return Err(RoadError::EmptyBand {
            low: band.0,
            high: hi,
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut spectrum = vec![Complex::new(0.0, 0.0); n];
    for (k, s) in spectrum.iter_mut().enumerate().take(k_hi + 1).skip(k_lo) {
        let nk = k as f64 * dn;
        let a = (2.0 * road.shaped_displacement_psd(nk, shape) * dn).sqrt();
        let phi = 2.0 * PI * rng.gen::<f64>();
        *s = Complex::from_polar(a, phi);
    }
    // r_j = Re sum_k A_k e^{2 pi i k j / N}: an inverse FFT without normalisation.
    let mut planner = FftPlanner::new();
    planner.plan_fft_inverse(n).process(&mut spectrum);
    Ok(RoadProfile {
        dx,
        heights: spectrum.iter().map(|c| c.re).collect(),
        band: (k_lo as f64 * dn, k_hi as f64 * dn),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Iso8608Class;

    #[test]
    fn variance_equals_band_integral() {
        let road = Road::from_class(Iso8608Class::B);
        let p = synthesize(&road, 20_000.0, 0.05, (0.05, 5.0), 7).unwrap();
        let integral = road.displacement_variance(p.band.0, p.band.1).unwrap();
        // Riemann sum against the integral of n^-2 with dn = 1/(N dx) ~ 3e-5 << n_min: 0.1 %.
        assert!(
            (p.mean_square() / integral - 1.0).abs() < 1e-3,
            "{} vs {integral}",
            p.mean_square()
        );
    }

    /// A shaped spectrum: the mean square is the Riemann sum of the shaped G_d exactly (to
    /// rounding), and that sum is the band integral to 0.1 % (Simpson on a fine log grid);
    /// the white shape reproduces `synthesize` bit for bit.
    #[test]
    fn shaped_variance_equals_band_integral() {
        let road = Road::from_class(Iso8608Class::B);
        for (w, nc) in [(2.0, 0.02), (3.0, 0.0), (1.5, 0.01)] {
            let shape = RoadShape::new(w, nc).unwrap();
            let p = synthesize_shaped(&road, shape, 20_000.0, 0.05, (0.05, 5.0), 7).unwrap();
            let n = 4000;
            let (a, b) = (p.band.0.ln(), p.band.1.ln());
            let h = (b - a) / n as f64;
            let f = |u: f64| road.shaped_displacement_psd(u.exp(), shape) * u.exp();
            let mut integral = f(a) + f(b);
            for k in 1..n {
                integral += f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
            }
            integral *= h / 3.0;
            assert!(
                (p.mean_square() / integral - 1.0).abs() < 1e-3,
                "w {w} nc {nc}: {} vs {integral}",
                p.mean_square()
            );
        }
        let white = synthesize(&road, 1000.0, 0.1, (0.01, 2.0), 3).unwrap();
        let shaped =
            synthesize_shaped(&road, RoadShape::white(), 1000.0, 0.1, (0.01, 2.0), 3).unwrap();
        assert_eq!(white, shaped);
    }

    #[test]
    fn same_seed_same_profile_other_seed_other_profile() {
        let road = Road::from_class(Iso8608Class::C);
        let a = synthesize(&road, 1000.0, 0.1, (0.01, 2.0), 42).unwrap();
        let b = synthesize(&road, 1000.0, 0.1, (0.01, 2.0), 42).unwrap();
        let c = synthesize(&road, 1000.0, 0.1, (0.01, 2.0), 43).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.heights, c.heights);
        // pinned values: ChaCha8 is portable and the FFT differs across SIMD paths only by
        // rounding, so these hold on every machine to 1e-9
        for (got, pinned) in [
            (a.heights[0], -1.1730757945842007e-2),
            (a.heights[777], 1.2910650106777355e-2),
        ] {
            assert!((got / pinned - 1.0).abs() < 1e-9, "{got:e} vs {pinned:e}");
        }
    }

    /// The Welch estimate ([`crate::welch_psd`]) of the profile against $G_d(n)$ in
    /// octave-wide bands, within three standard errors.
    #[test]
    fn welch_estimate_lies_on_the_class_line() {
        let road = Road::from_class(Iso8608Class::B);
        let dx = 0.05;
        let p = synthesize(&road, 50_000.0, dx, (0.02, 8.0), 3).unwrap();
        crate::welch::assert_octaves_on_the_line(&p.heights, dx, &road);
    }

    #[test]
    fn rejects_bad_arguments() {
        let road = Road::from_class(Iso8608Class::A);
        assert!(matches!(
            synthesize(&road, -1.0, 0.1, (0.01, 1.0), 0),
            Err(RoadError::NotPositive {
                field: "length",
                ..
            })
        ));
        assert!(matches!(
            synthesize(&road, 100.0, 0.0, (0.01, 1.0), 0),
            Err(RoadError::NotPositive { field: "dx", .. })
        ));
        assert!(matches!(
            synthesize(&road, 100.0, 0.1, (2.0, 1.0), 0),
            Err(RoadError::EmptyBand { .. })
        ));
    }
}
