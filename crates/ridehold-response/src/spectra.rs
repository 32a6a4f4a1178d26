//! Frequency-domain view of the same model: the one-sided PSD of an output,
//! $G_y(f) = 2q\sum_\text{tracks}\big|c^T(i\omega I - A)^{-1}\sum_{j} b_je^{-i\omega\tau_j}\big|^2$,
//! whose integral over $f$ is the covariance variance $c^TPc$ (Eqs. 2.14, 2.15 with E1's $q$).

use nalgebra::{DMatrix, DVector};
use num_complex::Complex;

use crate::{ResponseError, StateSpace, Track};

/// The frequency response of output `output` of `state` to each track's road *velocity* at
/// frequency `f` \[Hz\]: $H_t(i\omega) = c^T(i\omega I - A)^{-1}\sum_{j\in t} b_je^{-i\omega\tau_j}$,
/// one complex value per track. For the quarter car these are Eqs. (3.22) and (3.23)
/// ($\ddot z_s/\dot r$, and $k_t$ times $(r - z_u)/\dot r$ for the tyre load).
///
/// # Errors
/// [`ResponseError::Dimension`] for an output index out of range,
/// [`ResponseError::SingularAtFrequency`] at an eigenfrequency of an undamped system.
pub fn frequency_response(
    state: &StateSpace,
    tracks: &[Track],
    output: usize,
    f: f64,
) -> Result<Vec<Complex<f64>>, ResponseError> {
    let row = &state
        .outputs
        .get(output)
        .ok_or_else(|| ResponseError::Dimension {
            what: format!("output {output} of {}", state.outputs.len()),
        })?
        .row;
    let n = state.a.nrows();
    let w = 2.0 * std::f64::consts::PI * f;
    let mut m: DMatrix<Complex<f64>> = state.a.map(|v| Complex::new(-v, 0.0));
    for k in 0..n {
        m[(k, k)] += Complex::new(0.0, w);
    }
    let lu = m.lu();
    let mut out = Vec::with_capacity(tracks.len());
    for track in tracks {
        let mut u = DVector::<Complex<f64>>::zeros(n);
        for &(j, tau) in track {
            if j >= state.b.ncols() {
                return Err(ResponseError::Dimension {
                    what: format!("input {j} of {}", state.b.ncols()),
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
        out.push(row.iter().zip(x.iter()).map(|(c, xi)| xi * *c).sum());
    }
    Ok(out)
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
