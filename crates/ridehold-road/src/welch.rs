//! Spectral estimation: Welch's averaged, Hann-windowed periodogram, for checking synthesised
//! profiles (spatial) and simulated responses (temporal) against their model spectra.

use std::f64::consts::PI;

use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

/// One-sided PSD estimate of `samples` taken every `step` (m or s), with segments of `segment`
/// samples overlapping by half and a Hann window: $\hat G(f_k) = \frac{2\,\Delta}{\sum w^2}
/// \overline{|X_k|^2}$ at $f_k = k/(L\Delta)$, $0 < k < L/2$. Returns `(frequency, psd)` pairs;
/// empty when there are fewer samples than one segment.
pub fn welch_psd(samples: &[f64], step: f64, segment: usize) -> Vec<(f64, f64)> {
    welch(samples, step, segment, false)
}

/// [`welch_psd`] with the least-squares line of each segment removed instead of its mean: a
/// measured profile's grade and its drift do not leak into the long waves.
pub fn welch_psd_detrended(samples: &[f64], step: f64, segment: usize) -> Vec<(f64, f64)> {
    welch(samples, step, segment, true)
}

fn welch(samples: &[f64], step: f64, segment: usize, linear: bool) -> Vec<(f64, f64)> {
    if segment < 4 || samples.len() < segment {
        return Vec::new();
    }
    let window: Vec<f64> = (0..segment)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / segment as f64).cos())
        .collect();
    let power: f64 = window.iter().map(|w| w * w).sum();
    let mut planner = FftPlanner::new();
    let fft = planner.plan_fft_forward(segment);
    let mut acc = vec![0.0; segment / 2];
    let mut count = 0usize;
    let mut start = 0usize;
    let mut buf = vec![Complex::new(0.0, 0.0); segment];
    while start + segment <= samples.len() {
        let seg = &samples[start..start + segment];
        let (mean, slope) = trend(seg, linear);
        let centre = 0.5 * (segment - 1) as f64;
        for (i, ((b, &x), &w)) in buf.iter_mut().zip(seg).zip(&window).enumerate() {
            *b = Complex::new((x - mean - slope * (i as f64 - centre)) * w, 0.0);
        }
        fft.process(&mut buf);
        for (a, b) in acc.iter_mut().zip(&buf) {
            *a += b.norm_sqr();
        }
        count += 1;
        start += segment / 2;
    }
    let df = 1.0 / (segment as f64 * step);
    (1..segment / 2)
        .map(|k| (k as f64 * df, 2.0 * step * acc[k] / (power * count as f64)))
        .collect()
}

/// The real coherence of two records taken every `step` on the same grid, by Welch's method
/// as [`welch_psd_detrended`]: at each bin, the averaged spectra $\bar G_{aa}$, $\bar G_{bb}$
/// and the real part of the averaged cross-spectrum $\mathrm{Re}\,\bar G_{ab}$, so that band
/// sums give $\gamma = \mathrm{Re}\sum\bar G_{ab}/\sqrt{\sum\bar G_{aa}\sum\bar G_{bb}}$. Returns
/// `(frequency, [G_aa, G_bb, Re G_ab])`; empty when there are fewer samples than one segment.
pub fn welch_cross(a: &[f64], b: &[f64], step: f64, segment: usize) -> Vec<(f64, [f64; 3])> {
    let n = a.len().min(b.len());
    if segment < 4 || n < segment {
        return Vec::new();
    }
    let window: Vec<f64> = (0..segment)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / segment as f64).cos())
        .collect();
    let power: f64 = window.iter().map(|w| w * w).sum();
    let fft = FftPlanner::new().plan_fft_forward(segment);
    let mut acc = vec![[0.0; 3]; segment / 2];
    let mut count = 0usize;
    let centre = 0.5 * (segment - 1) as f64;
    let mut buf = vec![Complex::new(0.0, 0.0); segment];
    let mut start = 0usize;
    while start + segment <= n {
        // both records in one transform: a in the real part, b in the imaginary part
        let (sa, sb) = (&a[start..start + segment], &b[start..start + segment]);
        let ((ma, ka), (mb, kb)) = (trend(sa, true), trend(sb, true));
        for (i, bi) in buf.iter_mut().enumerate() {
            let t = i as f64 - centre;
            let w = window[i];
            *bi = Complex::new((sa[i] - ma - ka * t) * w, (sb[i] - mb - kb * t) * w);
        }
        fft.process(&mut buf);
        for (k, acc) in acc.iter_mut().enumerate().skip(1) {
            let (z, zc) = (buf[k], buf[segment - k].conj());
            let (fa, fb) = ((z + zc) * 0.5, (z - zc) * Complex::new(0.0, -0.5));
            acc[0] += fa.norm_sqr();
            acc[1] += fb.norm_sqr();
            acc[2] += (fa * fb.conj()).re;
        }
        count += 1;
        start += segment / 2;
    }
    let df = 1.0 / (segment as f64 * step);
    let scale = 2.0 * step / (power * count as f64);
    (1..segment / 2)
        .map(|k| (k as f64 * df, acc[k].map(|v| v * scale)))
        .collect()
}

/// The mean of `seg` and, when `linear`, its least-squares slope per sample about the middle.
fn trend(seg: &[f64], linear: bool) -> (f64, f64) {
    let n = seg.len() as f64;
    let mean = seg.iter().sum::<f64>() / n;
    if !linear {
        return (mean, 0.0);
    }
    let centre = 0.5 * (n - 1.0);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, &y) in seg.iter().enumerate() {
        let x = i as f64 - centre;
        sxy += x * (y - mean);
        sxx += x * x;
    }
    (mean, sxy / sxx)
}

/// Test support: the Welch estimate of `heights` at spacing `dx` against `road`'s $G_d(n)$ in
/// four octave bands, each within three standard errors $3/\sqrt{KB}$ of an average of $K$
/// segments of 4096 samples and $B$ bins (the Hann window's 50 % overlap makes neighbouring
/// segments only partly independent, so $K$ counts the non-overlapping ones).
#[cfg(test)]
pub(crate) fn assert_octaves_on_the_line(heights: &[f64], dx: f64, road: &crate::Road) {
    let seg = 4096usize;
    let psd = welch_psd(heights, dx, seg);
    let segments = (heights.len() / seg) as f64;
    let dn = 1.0 / (seg as f64 * dx);
    for (lo, hi) in [(0.1, 0.2), (0.4, 0.8), (1.0, 2.0), (2.0, 4.0)] {
        let band: Vec<f64> = psd
            .iter()
            .filter(|(n, _)| *n >= lo && *n < hi)
            .map(|(_, g)| *g)
            .collect();
        let est: f64 = band.iter().sum::<f64>() * dn;
        let exact = road.displacement_variance(lo, hi).unwrap();
        let rel = (est / exact - 1.0).abs();
        let tolerance = 3.0 / (segments * band.len() as f64).sqrt();
        assert!(
            rel < tolerance,
            "band [{lo}, {hi}): {est} vs {exact}, {rel} > {tolerance}"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{synthesize, Iso8608Class, Road};

    #[test]
    fn welch_recovers_the_class_spectrum() {
        let road = Road::from_class(Iso8608Class::C);
        let p = synthesize(&road, 60_000.0, 0.05, (0.01, 10.0), 9).unwrap();
        let est = welch_psd(&p.heights, p.dx, 8192);
        // average the estimate over octaves and compare with the model: within three standard
        // errors of an average over K non-overlapping segments and B bins, 3/sqrt(KB) (2-6 %)
        let segments = (p.heights.len() / 8192) as f64;
        for (lo, hi) in [(0.05, 0.1), (0.2, 0.4), (1.0, 2.0), (3.0, 6.0)] {
            let sel: Vec<&(f64, f64)> = est.iter().filter(|(n, _)| *n >= lo && *n < hi).collect();
            let ratio = sel
                .iter()
                .map(|(n, g)| g / road.displacement_psd(*n))
                .sum::<f64>()
                / sel.len() as f64;
            let tolerance = 3.0 / (segments * sel.len() as f64).sqrt();
            assert!(
                (ratio - 1.0).abs() < tolerance,
                "[{lo}, {hi}): ratio {ratio}, tolerance {tolerance}"
            );
        }
        assert!(welch_psd(&[1.0, 2.0], 1.0, 8).is_empty());
    }
}
