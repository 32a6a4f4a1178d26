//! Frequency-domain view of the same model: the one-sided PSD of an output,
//! $G_y(f) = 2q\sum_\text{tracks}\big|c^T(i\omega I - A)^{-1}\sum_{j} b_je^{-i\omega\tau_j}\big|^2$,
//! whose integral over $f$ is the covariance variance $c^TPc$ (Eqs. 2.14, 2.15 with E1's $q$).

use nalgebra::{DMatrix, DVector};
use num_complex::Complex;

use crate::{ResponseError, StateSpace, Track};

/// One-sided PSD [unit$^2$/Hz] of output `output` of `state` at frequency `f` [Hz] under white
/// road velocities of intensity `intensity` grouped in `tracks`.
///
/// # Errors
/// [`ResponseError::Dimension`] for an output index out of range, [`ResponseError::Singular`] at
/// an eigenfrequency of an undamped system.
pub fn output_psd(
    state: &StateSpace,
    tracks: &[Track],
    intensity: f64,
    output: usize,
    f: f64,
) -> Result<f64, ResponseError> {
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
    let mut total = 0.0;
    for track in tracks {
        let mut u = DVector::<Complex<f64>>::zeros(n);
        for &(j, tau) in track {
            let phase = Complex::from_polar(1.0, -w * tau);
            for k in 0..n {
                u[k] += phase * state.b[(k, j)];
            }
        }
        let x = lu.solve(&u).ok_or(ResponseError::Singular)?;
        let y: Complex<f64> = row.iter().zip(x.iter()).map(|(c, xi)| xi * *c).sum();
        total += 2.0 * intensity * y.norm_sqr();
    }
    Ok(total)
}
