//! Frequency-domain view of the same model: the one-sided PSD of an output,
//! $G_y(f) = 2q\sum_\text{tracks}\big|c^T(i\omega I - A)^{-1}\sum_{j} b_je^{-i\omega\tau_j}\big|^2$,
//! whose integral over $f$ is the covariance variance $c^TPc$ (Eqs. 2.14, 2.15 with E1's $q$).

use nalgebra::{DMatrix, DVector};
use num_complex::Complex;

use crate::{ResponseError, StateSpace, Track};

/// The frequency response of output `output` of `state` to each track's road *velocity* at
/// frequency `f` \[Hz\]:
/// $H_t(i\omega) = \sum_{j\in t}e^{-i\omega\tau_j}\big[c^T(i\omega I - A)^{-1}b_j + g_j/(i\omega)\big]$,
/// one complex value per track, where $g$ are the output's road-height coefficients
/// ([`crate::RoadHeights`]; they sum to zero over a track, so the road part is
/// $\sum_jg_j(e^{-i\omega\tau_j} - 1)/(i\omega)$, finite at $\omega = 0$). For the quarter car these are Eqs. (3.22) and (3.23)
/// ($\ddot z_s/\dot r$, and $k_t$ times $(r - z_u)/\dot r$ for the tyre load).
///
/// # Errors
/// [`ResponseError::OutOfRange`] for an output or input index out of range,
/// [`ResponseError::SingularAtFrequency`] at an eigenfrequency of an undamped system.
pub fn frequency_response(
    state: &StateSpace,
    tracks: &[Track],
    output: usize,
    f: f64,
) -> Result<Vec<Complex<f64>>, ResponseError> {
    let out = state.outputs.get(output).ok_or(ResponseError::OutOfRange {
        item: "output",
        index: output,
        count: state.outputs.len(),
    })?;
    let row = &out.row;
    let n = state.a.nrows();
    let w = 2.0 * std::f64::consts::PI * f;
    let mut m: DMatrix<Complex<f64>> = state.a.map(|v| Complex::new(-v, 0.0));
    for k in 0..n {
        m[(k, k)] += Complex::new(0.0, w);
    }
    let lu = m.lu();
    let mut values = Vec::with_capacity(tracks.len());
    for track in tracks {
        let mut u = DVector::<Complex<f64>>::zeros(n);
        for &(j, tau) in track {
            if j >= state.b.ncols() {
                return Err(ResponseError::OutOfRange {
                    item: "input",
                    index: j,
                    count: state.b.ncols(),
                });
            }
            let phase = Complex::from_polar(1.0, -w * tau);
            for k in 0..n {
                u[k] += phase * state.b[(k, j)];
            }
        }
        let x = lu
            .solve(&u)
            .ok_or(ResponseError::SingularAtFrequency { frequency: f })?;
        let heights: Complex<f64> = track
            .iter()
            .map(|&(j, tau)| out.road[j] * height_window(w, tau))
            .sum();
        values.push(
            row.iter()
                .zip(x.iter())
                .map(|(c, xi)| xi * *c)
                .sum::<Complex<f64>>()
                + heights,
        );
    }
    Ok(values)
}

/// One-sided PSD [unit$^2$/Hz] of output `output` of `state` at frequency `f` \[Hz\] under white
/// road velocities of intensity `intensity` grouped in `tracks`:
/// $2q\sum_t|H_t(i\omega)|^2$ with [`frequency_response`].
///
/// # Errors
/// As [`frequency_response`].
pub fn output_psd(
    state: &StateSpace,
    tracks: &[Track],
    intensity: f64,
    output: usize,
    f: f64,
) -> Result<f64, ResponseError> {
    Ok(frequency_response(state, tracks, output, f)?
        .iter()
        .map(|h| 2.0 * intensity * h.norm_sqr())
        .sum())
}

/// $(e^{-i\omega\tau} - 1)/(i\omega) = -\tau\,\varphi_1(-i\omega\tau)$ with
/// $\varphi_1(-ix) = \sin x/x - 2i\sin^2(x/2)/x$, free of cancellation at small $\omega\tau$;
/// $-\tau$ at $\omega = 0$. The transfer function from a track's road velocity to the height
/// difference $r(t - \tau) - r(t)$.
pub(crate) fn height_window(w: f64, tau: f64) -> Complex<f64> {
    let x = w * tau;
    if x == 0.0 {
        return Complex::new(-tau, 0.0);
    }
    let half = (0.5 * x).sin();
    Complex::new(x.sin() / x, -2.0 * half * half / x) * -tau
}

/// The one-sided PSD of one output over a frequency grid, with what an engineer reads from it.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSpectrum {
    /// The output: `vertical_acceleration`, `fore_aft_acceleration`, `lateral_acceleration`
    /// (at the head), their ISO 2631-1 weighted forms (`..._weighted`, $W_k$ on the vertical,
    /// $W_d$ on the others), `tyre_load.WHEEL`, `suspension_deflection.WHEEL`.
    pub name: String,
    /// The output's unit (`m/s^2`, `N`, `m`); the PSD is in unit$^2$/Hz.
    pub unit: &'static str,
    /// $G_y(f)$ at each frequency \[unit$^2$/Hz\].
    pub psd: Vec<f64>,
    /// $\sqrt{\int_{f_0}^{f}G_y\,df}$ from the grid's first frequency (trapezoids on the grid)
    /// \[unit\].
    pub cumulative_rms: Vec<f64>,
    /// The transmissibility $|y/r|$ from the road height, $\omega\sqrt{\sum_t|H_t|^2}$ over the
    /// tracks \[unit/m\] (for a travel, dimensionless).
    pub transmissibility: Vec<f64>,
}

/// Every output's spectrum of `vehicle` on `excitation` at `frequencies` \[Hz\] (positive,
/// rising): $G_y(f) = 2q\,\rho(\omega)\sum_t|H_t(i\omega)|^2$ with [`frequency_response`] and the
/// road's shape factor $\rho$ ([`crate::RoadShape`]; 1 on a white road velocity); on coherent
/// tracks $\sum_{tu}\Gamma_{tu}{\rm Re}\,H_t\bar H_u$ over their lines ([`crate::CoherentTracks`]).
/// Its integral over all $f$ is the variance of the covariance (or spectral) route.
///
/// # Errors
/// [`StateSpace::new`]'s; [`ResponseError::SingularAtFrequency`] at an undamped eigenfrequency;
/// [`ResponseError::BadBand`] for a grid that is not positive and rising.
pub fn output_spectra<V: ridehold_vehicle::VehicleModel>(
    vehicle: &V,
    excitation: &crate::RoadExcitation,
    frequencies: &[f64],
) -> Result<Vec<OutputSpectrum>, ResponseError> {
    let rising = frequencies.windows(2).all(|w| w[0] < w[1]);
    if frequencies.is_empty()
        || !rising
        || frequencies[0].partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
    {
        return Err(ResponseError::BadBand {
            low: frequencies.first().copied().unwrap_or(f64::NAN),
            high: frequencies.last().copied().unwrap_or(f64::NAN),
        });
    }
    let state = StateSpace::new(&vehicle.system(), &vehicle.outputs())?;
    let contacts = vehicle.contacts();
    let coherent = crate::CoherentTracks::new(excitation, &contacts)?;
    let tracks = match &coherent {
        Some(c) => c.tracks.clone(),
        None => excitation.tracks(&contacts),
    };
    let lines = tracks.len();
    let (mut gamma, mut complement) = (vec![0.0; lines * lines], vec![0.0; lines * lines]);
    let (shape, speed, q) = (
        excitation.shape(),
        excitation.speed(),
        excitation.intensity(),
    );
    let mut spectra = Vec::new();
    for (index, out) in state.outputs.iter().enumerate() {
        let Some((name, unit, weighting)) = spectrum_name(out.role, &contacts) else {
            continue;
        };
        let mut psd = Vec::with_capacity(frequencies.len());
        let mut transmissibility = Vec::with_capacity(frequencies.len());
        for &f in frequencies {
            let omega = 2.0 * std::f64::consts::PI * f;
            let mut h = frequency_response(&state, &tracks, index, f)?;
            if shape.cutoff() > 0.0 || coherent.is_some() {
                // road heights that do not cancel within a track (the warp of unequal half
                // tracks, stationary with a cut-off or on a coherent road): their own
                // r = v / (i omega)
                for (value, track) in h.iter_mut().zip(&tracks) {
                    let net: f64 = track.iter().map(|&(j, _)| out.road[j]).sum();
                    *value += Complex::new(0.0, -net / omega);
                }
            }
            let power: f64 = match &coherent {
                // sum_tu Gamma_tu Re h_t conj(h_u) over the coherent lines
                Some(c) => {
                    c.matrices(omega, &mut gamma, &mut complement);
                    let mut p = 0.0;
                    for (t, ht) in h.iter().enumerate() {
                        for (u, hu) in h.iter().enumerate() {
                            p += gamma[t * lines + u] * (ht * hu.conj()).re;
                        }
                    }
                    p.max(0.0)
                }
                None => h.iter().map(|v| v.norm_sqr()).sum(),
            };
            let rho = if shape.is_white() {
                1.0
            } else {
                shape.velocity_ratio(omega, speed)
            };
            psd.push(2.0 * q * rho * power);
            transmissibility.push(omega * power.sqrt());
        }
        if let Some(w) = weighting {
            let weighted: Vec<f64> = frequencies
                .iter()
                .zip(&psd)
                .map(|(&f, g)| w.magnitude(f).powi(2) * g)
                .collect();
            spectra.push(spectrum(
                format!("{name}_weighted"),
                unit,
                frequencies,
                weighted,
                Vec::new(),
            ));
        }
        spectra.push(spectrum(name, unit, frequencies, psd, transmissibility));
    }
    // the unweighted forms first, in the model's order of outputs
    spectra.sort_by_key(|s| s.name.ends_with("_weighted"));
    Ok(spectra)
}

/// The spectrum's name, unit and ISO 2631-1 weighting of an output role; `None` for a role
/// this view does not show.
fn spectrum_name(
    role: ridehold_vehicle::Role,
    contacts: &[ridehold_vehicle::Contact],
) -> Option<(String, &'static str, Option<crate::Weighting>)> {
    use ridehold_vehicle::Role;
    let wheel = |i: usize| contacts.get(i).map(|c| c.wheel).unwrap_or("?");
    Some(match role {
        Role::ComfortVertical => (
            "vertical_acceleration".into(),
            "m/s^2",
            Some(crate::Weighting::Wk),
        ),
        Role::ComfortForeAft => (
            "fore_aft_acceleration".into(),
            "m/s^2",
            Some(crate::Weighting::Wd),
        ),
        Role::ComfortLateral => (
            "lateral_acceleration".into(),
            "m/s^2",
            Some(crate::Weighting::Wd),
        ),
        Role::TyreLoad(i) => (format!("tyre_load.{}", wheel(i)), "N", None),
        Role::SuspensionDeflection(i) => (format!("suspension_deflection.{}", wheel(i)), "m", None),
        #[allow(unreachable_patterns)]
        _ => return None,
    })
}

/// An [`OutputSpectrum`] with its cumulative RMS by trapezoids.
fn spectrum(
    name: String,
    unit: &'static str,
    frequencies: &[f64],
    psd: Vec<f64>,
    transmissibility: Vec<f64>,
) -> OutputSpectrum {
    let mut cumulative = Vec::with_capacity(psd.len());
    let mut sum = 0.0;
    for k in 0..psd.len() {
        if k > 0 {
            sum += 0.5 * (psd[k] + psd[k - 1]) * (frequencies[k] - frequencies[k - 1]);
        }
        cumulative.push(sum.sqrt());
    }
    OutputSpectrum {
        name,
        unit,
        psd,
        cumulative_rms: cumulative,
        transmissibility,
    }
}

/// `points` frequencies from `low` to `high` \[Hz\], evenly spaced on a log scale.
///
/// # Errors
/// [`ResponseError::BadBand`] unless $0 < $ `low` $<$ `high`, both finite, and
/// `points` $\ge 2$.
pub fn log_frequencies(low: f64, high: f64, points: usize) -> Result<Vec<f64>, ResponseError> {
    if !(low > 0.0 && high > low && high.is_finite()) || points < 2 {
        return Err(ResponseError::BadBand { low, high });
    }
    let ratio = (high / low).ln() / (points - 1) as f64;
    Ok((0..points)
        .map(|k| {
            if k == points - 1 {
                high
            } else {
                low * (ratio * k as f64).exp()
            }
        })
        .collect())
}
