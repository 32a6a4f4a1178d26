//! ISO 8608 classification of a measured profile: its displacement PSD by Welch's method
//! (linear detrend, Hann window, half overlap), averaged in third-octave bands over the
//! standard band 0.011-2.83 cycle/m, and the line $G_d(n) = G_d(n_0)(n/n_0)^{-w}$ fitted to the
//! band averages by least squares in log-log, once with $w = 2$ (the class) and once with $w$
//! free.
//!
//! Each third-octave band $b$ gives $y_b = \ln\bar G_b$ at its centre $n_b = n_0 2^{k/3}$. With
//! $w = 2$, $\ln G_d(n_0) = \overline{y_b + 2\ln(n_b/n_0)}$; with $w$ free, the regression
//! $y_b = a - w\ln(n_b/n_0)$ gives $\ln G_d(n_0) = a$ (the band holds $n_0$). Each band is
//! weighted by its bins ($\mathrm{var}\,y_b \propto 1/B_b$); the 95 % intervals come from the
//! weighted residual scatter and Student's $t$, so a profile that is not a power law shows it
//! as a wide interval.

use crate::{welch_psd_detrended, Iso8608Class, RoadError, ISO_BAND, REFERENCE_SPATIAL_FREQUENCY};

/// The Welch segment holds at least this many bins in the band's lowest third octave.
const BINS_PER_BAND: f64 = 2.0;

/// The fewest Welch segments a profile must hold (with half overlap, three averages).
const MIN_SEGMENTS: usize = 2;

/// One third-octave band of the estimate.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BandPower {
    /// Centre $n_b = n_0 2^{k/3}$ \[cycle/m\].
    pub centre: f64,
    /// The mean of the Welch estimate over the band's bins [m$^3$].
    pub psd: f64,
    /// The bins averaged.
    pub bins: usize,
}

/// A level and its 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// The fitted value.
    pub value: f64,
    /// The 95 % confidence interval.
    pub interval: (f64, f64),
}

/// What [`fit_profile`] finds.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ProfileFit {
    /// Sample spacing \[m\].
    pub dx: f64,
    /// Profile length \[m\].
    pub length: f64,
    /// The band fitted \[cycle/m\].
    pub band: (f64, f64),
    /// Welch segment length \[samples\] and the segments averaged (half overlap).
    pub segment: usize,
    /// Segments averaged.
    pub segments: usize,
    /// The Welch estimate inside the band, `(n, G)` [cycle/m, m$^3$].
    pub psd: Vec<(f64, f64)>,
    /// The third-octave band averages fitted.
    pub bands: Vec<BandPower>,
    /// $G_d(n_0)$ with $w = 2$ [m$^3$].
    pub gd_n0: Estimate,
    /// The ISO 8608 class of that $G_d(n_0)$ (`None` beyond class H).
    pub class: Option<Iso8608Class>,
    /// $G_d(n_0)$ with the fitted waviness [m$^3$].
    pub shaped_gd_n0: Estimate,
    /// The fitted waviness $w$.
    pub waviness: Estimate,
    /// The fit with a cut-off, when asked ([`fit_cutoff`]).
    pub cutoff: Option<CutoffFit>,
}

/// ISO 8608's spectrum with a cut-off, $G_d = G_d(n_0)\big(n_0^2/(n^2 + n_c^2)\big)^{w/2}$,
/// fitted to the third-octave averages ([`fit_cutoff`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CutoffFit {
    /// $G_d(n_0)$ [m$^3$].
    pub gd_n0: Estimate,
    /// The waviness $w$.
    pub waviness: Estimate,
    /// The cut-off $n_c$ \[cycle/m\]; an interval reaching 0 is a profile whose long waves show
    /// no cut-off.
    pub cutoff: Estimate,
}

/// The Welch segment for a profile at spacing `dx` \[m\] fitted over `band` \[cycle/m\]: the
/// power of two whose bin spacing $1/(L\Delta x)$ puts two bins in the lowest
/// third octave.
pub fn fit_segment(dx: f64, band: (f64, f64)) -> usize {
    let width = band.0 * (2f64.powf(1.0 / 6.0) - 2f64.powf(-1.0 / 6.0));
    ((BINS_PER_BAND / (width * dx)).ceil() as usize)
        .max(16)
        .next_power_of_two()
}

/// Fits ISO 8608's spectrum to the profile `heights` \[m\] sampled every `dx` \[m\] over
/// `band` (the standard band [`ISO_BAND`] when `None`), clipped to the Nyquist frequency.
///
/// # Errors
/// [`RoadError::NotPositive`] for a bad spacing or band; [`RoadError::ProfileNotFinite`] for a
/// height that is not finite; [`RoadError::ProfileTooShort`] for a profile shorter than
/// two Welch segments; [`RoadError::EmptyBand`] when fewer than three third
/// octaves fit in the band.
pub fn fit_profile(
    heights: &[f64],
    dx: f64,
    band: Option<(f64, f64)>,
) -> Result<ProfileFit, RoadError> {
    crate::error::positive("dx", dx)?;
    let (lo, hi) = band.unwrap_or(ISO_BAND);
    crate::error::positive("n_min", lo)?;
    let hi = hi.min(0.5 / dx);
    if let Some(index) = heights.iter().position(|h| !h.is_finite()) {
        return Err(RoadError::ProfileNotFinite { index });
    }
    let segment = fit_segment(dx, (lo, hi));
    let needed = (MIN_SEGMENTS * segment) as f64 * dx;
    if heights.len() < MIN_SEGMENTS * segment {
        return Err(RoadError::ProfileTooShort {
            length: heights.len() as f64 * dx,
            needed,
            n_min: lo,
        });
    }
    let estimate = welch_psd_detrended(heights, dx, segment);
    let bands = third_octaves(&estimate, (lo, hi));
    if bands.len() < 3 {
        return Err(RoadError::EmptyBand { low: lo, high: hi });
    }
    let x: Vec<f64> = bands
        .iter()
        .map(|b| (b.centre / REFERENCE_SPATIAL_FREQUENCY).ln())
        .collect();
    let y: Vec<f64> = bands.iter().map(|b| b.psd.ln()).collect();
    let weights: Vec<f64> = bands.iter().map(|b| b.bins as f64).collect();
    let (gd_n0, shaped_gd_n0, waviness) = fit_lines(&x, &y, &weights);
    Ok(ProfileFit {
        dx,
        length: heights.len() as f64 * dx,
        band: (lo, hi),
        segment,
        segments: (heights.len() - segment) / (segment / 2) + 1,
        psd: estimate
            .into_iter()
            .filter(|(n, _)| *n >= lo && *n <= hi)
            .collect(),
        class: Iso8608Class::containing(gd_n0.value),
        bands,
        gd_n0,
        shaped_gd_n0,
        waviness,
        cutoff: None,
    })
}

/// Fits $G_d(n_0)$, $w$ and the cut-off $n_c$ to the third-octave averages of `fit`: for a
/// given $n_c$ the model $\ln\bar G_b = \ln G_d(n_0) - \tfrac w2\ln\big((n_b^2 + n_c^2)/n_0^2\big)$
/// is linear, so $n_c$ minimises the weighted residual over a logarithmic grid from a hundredth
/// of the band's lower end to half its upper end (and 0), refined by golden section. Its 95 %
/// interval is where the residual stays below $S_\min(1 + t^2/(m - 3))$ (the profile
/// likelihood's $F_{1, m-3}$ test, $m$ bands); those of $G_d(n_0)$ and $w$ are the linear fit's
/// at the best $n_c$. The intervals measure the band averages' scatter, not the Welch
/// estimate's leakage near a steep corner (a few per cent of $n_c$).
///
/// # Errors
/// [`RoadError::EmptyBand`] with fewer than four third octaves.
pub fn fit_cutoff(fit: &ProfileFit) -> Result<CutoffFit, RoadError> {
    let m = fit.bands.len();
    if m < 4 {
        return Err(RoadError::EmptyBand {
            low: fit.band.0,
            high: fit.band.1,
        });
    }
    let y: Vec<f64> = fit.bands.iter().map(|b| b.psd.ln()).collect();
    let weights: Vec<f64> = fit.bands.iter().map(|b| b.bins as f64).collect();
    let abscissa = |nc: f64| -> Vec<f64> {
        let n0 = REFERENCE_SPATIAL_FREQUENCY;
        fit.bands
            .iter()
            .map(|b| 0.5 * ((b.centre * b.centre + nc * nc) / (n0 * n0)).ln())
            .collect()
    };
    let residual = |nc: f64| weighted_residual(&abscissa(nc), &y, &weights);
    let (lo, hi) = (fit.band.0 / 100.0, fit.band.1 / 2.0);
    let steps = 20.0 * (hi / lo).log10();
    let grid: Vec<f64> = (0..=steps.ceil() as usize)
        .map(|k| lo * 10f64.powf(k as f64 / 20.0))
        .collect();
    let values: Vec<f64> = grid.iter().map(|&nc| residual(nc)).collect();
    let best = (0..grid.len())
        .min_by(|&a, &b| values[a].total_cmp(&values[b]))
        .unwrap_or(0);
    // golden section in ln n_c between the grid neighbours of the best point
    let (mut a, mut b) = (
        grid[best.saturating_sub(1)].ln(),
        grid[(best + 1).min(grid.len() - 1)].ln(),
    );
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..40 {
        let (c, d) = (b - golden * (b - a), a + golden * (b - a));
        if residual(c.exp()) < residual(d.exp()) {
            b = d;
        } else {
            a = c;
        }
    }
    let nc = (0.5 * (a + b)).exp();
    let minimum = residual(nc).min(values[best]);
    let t = student_t(m - 3);
    let threshold = minimum * (1.0 + t * t / (m - 3) as f64);
    // each edge by bisection in ln n_c between the best point and the first grid point beyond
    // the threshold on its side (the grid's end when none is)
    let edge = |outside: Option<f64>, end: f64| -> f64 {
        let Some(out) = outside else { return end };
        let (mut inner, mut outer) = (nc.ln(), out.ln());
        for _ in 0..50 {
            let mid = 0.5 * (inner + outer);
            if residual(mid.exp()) <= threshold {
                inner = mid;
            } else {
                outer = mid;
            }
        }
        inner.exp()
    };
    let below = grid
        .iter()
        .zip(&values)
        .rev()
        .find(|(&g, &v)| g < nc && v > threshold);
    let above = grid
        .iter()
        .zip(&values)
        .find(|(&g, &v)| g > nc && v > threshold);
    let lower = if below.is_none() && residual(0.0) <= threshold {
        0.0
    } else {
        edge(below.map(|(&g, _)| g), lo)
    };
    let upper = edge(above.map(|(&g, _)| g), hi);
    let (_, gd_n0, waviness) = fit_lines(&abscissa(nc), &y, &weights);
    Ok(CutoffFit {
        gd_n0,
        waviness,
        cutoff: Estimate {
            value: nc,
            interval: (lower, upper),
        },
    })
}

/// The weighted residual sum of squares of the line $y = a - wx$ fitted to `(x, y)`.
fn weighted_residual(x: &[f64], y: &[f64], weights: &[f64]) -> f64 {
    let sw: f64 = weights.iter().sum();
    let mean = |v: &dyn Fn(usize) -> f64| (0..x.len()).map(|i| weights[i] * v(i)).sum::<f64>() / sw;
    let (mx, my) = (mean(&|i| x[i]), mean(&|i| y[i]));
    let sxx = mean(&|i| (x[i] - mx).powi(2));
    let slope = mean(&|i| (x[i] - mx) * (y[i] - my)) / sxx;
    mean(&|i| (y[i] - my - slope * (x[i] - mx)).powi(2)) * sw
}

/// The real coherence of two tracks in one third-octave band.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BandCoherence {
    /// Centre $n_b$ \[cycle/m\].
    pub centre: f64,
    /// $\gamma_b = \mathrm{Re}\sum G_{LR}/\sqrt{\sum G_{LL}\sum G_{RR}}$ over the band's bins.
    pub coherence: f64,
}

/// The coherence of the tracks `left` and `right` sampled every `dx` \[m\] in the third
/// octaves of `band` (ISO 8608's when `None`), with the Welch segment of [`fit_profile`]: 1 for
/// one track twice, near 0 for independent tracks.
///
/// # Errors
/// As [`fit_profile`].
pub fn fit_coherence(
    left: &[f64],
    right: &[f64],
    dx: f64,
    band: Option<(f64, f64)>,
) -> Result<Vec<BandCoherence>, RoadError> {
    let fit = fit_profile(left, dx, band)?;
    fit_profile(right, dx, band)?;
    let cross = crate::welch_cross(left, right, dx, fit.segment);
    Ok(fit
        .bands
        .iter()
        .map(|b| {
            let (lo, hi) = (
                b.centre * 2f64.powf(-1.0 / 6.0),
                b.centre * 2f64.powf(1.0 / 6.0),
            );
            let sums = cross
                .iter()
                .filter(|(n, _)| *n >= lo && *n < hi)
                .fold([0.0; 3], |s, (_, g)| {
                    [s[0] + g[0], s[1] + g[1], s[2] + g[2]]
                });
            BandCoherence {
                centre: b.centre,
                coherence: sums[2] / (sums[0] * sums[1]).sqrt(),
            }
        })
        .collect())
}

/// The Welch bins averaged in the third octaves $[n_b 2^{-1/6}, n_b 2^{1/6})$,
/// $n_b = n_0 2^{k/3}$, that lie wholly in `band` and hold a bin.
fn third_octaves(estimate: &[(f64, f64)], band: (f64, f64)) -> Vec<BandPower> {
    let n0 = REFERENCE_SPATIAL_FREQUENCY;
    let first = (3.0 * (band.0 / n0).log2() + 0.5).ceil() as i32;
    let last = (3.0 * (band.1 / n0).log2() - 0.5).floor() as i32;
    (first..=last)
        .filter_map(|k| {
            let centre = n0 * 2f64.powf(k as f64 / 3.0);
            let (a, b) = (
                centre * 2f64.powf(-1.0 / 6.0),
                centre * 2f64.powf(1.0 / 6.0),
            );
            let inside: Vec<f64> = estimate
                .iter()
                .filter(|(n, _)| *n >= a && *n < b)
                .map(|(_, g)| *g)
                .collect();
            let positive = inside.iter().sum::<f64>() > 0.0;
            (!inside.is_empty() && positive).then(|| BandPower {
                centre,
                psd: inside.iter().sum::<f64>() / inside.len() as f64,
                bins: inside.len(),
            })
        })
        .collect()
}

/// The two weighted least-squares fits of $y = \ln G$ against $x = \ln(n/n_0)$: $G_d(n_0)$
/// with slope $-2$, and $G_d(n_0)$ and $w$ with the slope free, each with its 95 % interval.
/// A band average of $B$ bins has $\mathrm{var}\,y \propto 1/B$ (a mean of $B$ scaled
/// $\chi^2$ values), so each band is weighted by its bins and the residual scatter sets the
/// scale.
fn fit_lines(x: &[f64], y: &[f64], weights: &[f64]) -> (Estimate, Estimate, Estimate) {
    let m = x.len() as f64;
    let sw: f64 = weights.iter().sum();
    let mean_of =
        |v: &dyn Fn(usize) -> f64| (0..x.len()).map(|i| weights[i] * v(i)).sum::<f64>() / sw;
    let fixed = |i: usize| y[i] + 2.0 * x[i];
    let level_mean = mean_of(&fixed);
    let scatter = mean_of(&|i| (fixed(i) - level_mean).powi(2)) * sw / (m - 1.0);
    let half = student_t(x.len() - 1) * (scatter / sw).sqrt();
    let level = Estimate {
        value: level_mean.exp(),
        interval: ((level_mean - half).exp(), (level_mean + half).exp()),
    };
    let (mx, my) = (mean_of(&|i| x[i]), mean_of(&|i| y[i]));
    let sxx = mean_of(&|i| (x[i] - mx).powi(2)) * sw;
    let slope = mean_of(&|i| (x[i] - mx) * (y[i] - my)) * sw / sxx;
    let intercept = my - slope * mx;
    let residual = mean_of(&|i| (y[i] - intercept - slope * x[i]).powi(2)) * sw;
    let s2 = residual / (m - 2.0);
    let t = student_t(x.len() - 2);
    let se_slope = (s2 / sxx).sqrt();
    let se_intercept = (s2 * (1.0 / sw + mx * mx / sxx)).sqrt();
    let shaped = Estimate {
        value: intercept.exp(),
        interval: (
            (intercept - t * se_intercept).exp(),
            (intercept + t * se_intercept).exp(),
        ),
    };
    let waviness = Estimate {
        value: -slope,
        interval: (-slope - t * se_slope, -slope + t * se_slope),
    };
    (level, shaped, waviness)
}

/// Student's $t$ quantile at 97.5 % for `dof` degrees of freedom (two-sided 95 %): the table
/// to 30, then $1.96 + 2.4/\nu$ (2.021 at 40, 2.000 at 60, 1.980 at 120, as tabulated).
fn student_t(dof: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match dof {
        0 => f64::INFINITY,
        1..=30 => T[dof - 1],
        _ => 1.96 + 2.4 / dof as f64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Road, RoadShape, RoadStream};

    fn profile(road: &Road, shape: RoadShape, length: f64, dx: f64, seed: u64) -> Vec<f64> {
        let stream = RoadStream::new(road, shape, dx, (0.005, 0.5 / dx), seed).unwrap();
        stream.take((length / dx) as usize).collect()
    }

    /// A 10 km class C road at 5 cm: the class, $G_d(n_0)$ within its interval of the class's
    /// 256e-6 m^3 (the interval a few per cent wide), and $w = 2$ within its interval.
    #[test]
    fn a_synthesised_class_c_road_is_classified_c() {
        let road = Road::from_class(Iso8608Class::C);
        let heights = profile(&road, RoadShape::white(), 10_000.0, 0.05, 4);
        let fit = fit_profile(&heights, 0.05, None).unwrap();
        assert_eq!(fit.class, Some(Iso8608Class::C));
        let (a, b) = fit.gd_n0.interval;
        assert!(a < 256e-6 && 256e-6 < b, "{:?}", fit.gd_n0);
        assert!(b / a < 1.3, "{:?}", fit.gd_n0);
        let (wa, wb) = fit.waviness.interval;
        assert!(wa < 2.0 && 2.0 < wb, "{:?}", fit.waviness);
        assert!(fit.bands.len() >= 20, "{} third octaves", fit.bands.len());
    }

    /// A road of waviness 2.5: the free fit finds it and its level, within intervals of
    /// about 0.02 and 5 %; the class fit ($w = 2$) is off the line, and its residual
    /// scatter makes its interval several times wider.
    #[test]
    fn the_free_fit_finds_the_waviness() {
        let road = Road::from_class(Iso8608Class::B);
        let shape = RoadShape::new(2.5, 0.0).unwrap();
        let heights = profile(&road, shape, 10_000.0, 0.05, 9);
        let fit = fit_profile(&heights, 0.05, None).unwrap();
        let (wa, wb) = fit.waviness.interval;
        assert!(wa < 2.5 && 2.5 < wb && wb - wa < 0.1, "{:?}", fit.waviness);
        let (a, b) = fit.shaped_gd_n0.interval;
        assert!(a < 64e-6 && 64e-6 < b, "{:?}", fit.shaped_gd_n0);
        let fixed = fit.gd_n0.interval;
        let width = |(a, b): (f64, f64)| (b / a).ln();
        assert!(
            width(fixed) > 4.0 * width((a, b)),
            "{fixed:?} against {:?}",
            (a, b)
        );
    }

    /// A road with a cut-off of 0.05 cycle/m: the three-parameter fit finds it within its
    /// interval, with $w = 2$ and the class level in theirs; on a road without one the interval
    /// reaches down to 0 or below the band, so no cut-off is claimed.
    #[test]
    fn the_cutoff_fit_finds_the_cutoff() {
        let road = Road::from_class(Iso8608Class::C);
        let shape = RoadShape::new(2.0, 0.05).unwrap();
        let heights = profile(&road, shape, 20_000.0, 0.05, 12);
        let fit = fit_profile(&heights, 0.05, None).unwrap();
        let c = fit_cutoff(&fit).unwrap();
        let (a, b) = c.cutoff.interval;
        assert!(
            a < 0.05 && 0.05 < b && b / a.max(1e-9) < 3.0,
            "{:?}",
            c.cutoff
        );
        let (wa, wb) = c.waviness.interval;
        assert!(wa < 2.0 && 2.0 < wb, "{:?}", c.waviness);
        let (ga, gb) = c.gd_n0.interval;
        assert!(ga < 256e-6 && 256e-6 < gb, "{:?}", c.gd_n0);
        let white = profile(&road, RoadShape::white(), 20_000.0, 0.05, 12);
        let none = fit_cutoff(&fit_profile(&white, 0.05, None).unwrap()).unwrap();
        assert!(none.cutoff.interval.0 < ISO_BAND.0, "{:?}", none.cutoff);
    }

    /// A grade and an offset do not change the fit (the linear detrend per segment).
    #[test]
    fn a_grade_does_not_leak_into_the_long_waves() {
        let road = Road::from_class(Iso8608Class::B);
        let heights = profile(&road, RoadShape::white(), 5_000.0, 0.1, 2);
        let graded: Vec<f64> = heights
            .iter()
            .enumerate()
            .map(|(i, h)| h + 3.0 + 0.04 * i as f64 * 0.1)
            .collect();
        let a = fit_profile(&heights, 0.1, None).unwrap();
        let b = fit_profile(&graded, 0.1, None).unwrap();
        assert!((a.gd_n0.value / b.gd_n0.value - 1.0).abs() < 1e-6);
    }

    /// One track twice is coherent (1 in every band), two independent tracks are not (within
    /// the spread of a coherence over $B$ bins of $K$ segments, about $1/\sqrt{KB}$), and a
    /// Welch cross-spectrum of a track with itself is its spectrum.
    #[test]
    fn the_coherence_of_two_tracks() {
        let road = Road::from_class(Iso8608Class::B);
        let a = profile(&road, RoadShape::white(), 10_000.0, 0.05, 1);
        let b = profile(&road, RoadShape::white(), 10_000.0, 0.05, 2);
        for c in fit_coherence(&a, &a, 0.05, None).unwrap() {
            assert!((c.coherence - 1.0).abs() < 1e-12, "{c:?}");
        }
        for c in fit_coherence(&a, &b, 0.05, None).unwrap() {
            assert!(c.coherence.abs() < 0.5, "{c:?}");
        }
        let own = crate::welch_cross(&a, &a, 0.05, 4096);
        let psd = welch_psd_detrended(&a, 0.05, 4096);
        for ((_, g), (_, p)) in own.iter().zip(&psd) {
            assert!((g[0] / p - 1.0).abs() < 1e-9 && (g[2] / p - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn bad_profiles_are_refused_naming_the_reason() {
        let road = Road::from_class(Iso8608Class::A);
        let mut heights = profile(&road, RoadShape::white(), 1_000.0, 0.05, 1);
        assert!(matches!(
            fit_profile(&heights, 0.05, None),
            Err(RoadError::ProfileTooShort { needed, .. }) if (needed - 819.2 * 2.0).abs() < 1e-9
        ));
        heights.extend(profile(&road, RoadShape::white(), 1_000.0, 0.05, 2));
        heights[17] = f64::NAN;
        assert!(matches!(
            fit_profile(&heights, 0.05, None),
            Err(RoadError::ProfileNotFinite { index: 17 })
        ));
        assert!(matches!(
            fit_profile(&heights, -1.0, None),
            Err(RoadError::NotPositive { field: "dx", .. })
        ));
    }
}
