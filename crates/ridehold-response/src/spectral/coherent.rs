//! The spectral route's integrand on a coherent road: the lines' cross-spectra with their
//! coherence, free of the cancellation of the road heights at long wavelengths.

use num_complex::Complex;

use super::Integrand;
use crate::spectra::height_window;
use crate::{CoherentTracks, ResponseError};

impl Integrand<'_> {
    /// The integrand on a coherent road (module docs): with $h_t = \tilde a_t + n_t/({\rm i}\omega)$
    /// the transfer of line $t$ ($n_t = \sum_{j\in t}g_j$ its net road height, $\tilde a_t$ the
    /// rest, bounded at $\omega \to 0$), $\Gamma$ the coherence, $D = 1 - \Gamma$ and
    /// $\sum_t n_t = 0$ (stationarity),
    ///
    /// $$ \sum_{tu}\Gamma_{tu}\,{\rm Re}\,h_t\bar h_u = \sum_{tu}\Gamma_{tu}\,{\rm Re}\,
    ///    \tilde a_t\bar{\tilde a}_u + \frac2\omega\sum_t m_t\,{\rm Im}\,\tilde a_t
    ///    - \frac1{\omega^2}\sum_t n_tm_t, \qquad m_t = \sum_u D_{tu}n_u, $$
    ///
    /// free of the cancellation of the $n_t^2/\omega^2$ terms, times the shape's $\rho$.
    pub(super) fn eval_coherent(
        &self,
        omega: f64,
        c: &CoherentTracks,
        out: &mut [f64],
    ) -> Result<(), ResponseError> {
        let state = self.state;
        let (lines, outputs) = (self.tracks.len(), state.outputs.len());
        let mut gamma = vec![0.0; lines * lines];
        let mut complement = vec![0.0; lines * lines];
        c.matrices(omega, &mut gamma, &mut complement);
        let mut a = vec![Complex::new(0.0, 0.0); lines * outputs];
        let mut net = vec![0.0; lines * outputs];
        let mut plant = vec![Complex::new(0.0, 0.0); outputs];
        for (t, track) in self.tracks.iter().enumerate() {
            self.resolvent.outputs(state, omega, track, &mut plant)?;
            let windows: Vec<(usize, Complex<f64>)> = track
                .iter()
                .map(|&(j, tau)| (j, height_window(omega, tau)))
                .collect();
            for (i, o) in state.outputs.iter().enumerate() {
                let mut h = plant[i];
                for &(j, window) in &windows {
                    if o.road[j] != 0.0 {
                        h += o.road[j] * window;
                        net[t * outputs + i] += o.road[j];
                    }
                }
                a[t * outputs + i] = h;
            }
        }
        let rho = self
            .shape
            .map_or(1.0, |(shape, speed)| shape.velocity_ratio(omega, speed));
        let denominator = omega * omega + self.omega_c * self.omega_c;
        let phases: Vec<Vec<Complex<f64>>> = self
            .tracks
            .iter()
            .map(|t| {
                t.iter()
                    .map(|&(_, tau)| Complex::from_polar(1.0, -omega * tau))
                    .collect()
            })
            .collect();
        for (i, value) in out.iter_mut().enumerate() {
            let mut v = 0.0;
            for t in 0..lines {
                let (at, nt) = (a[t * outputs + i], net[t * outputs + i]);
                let mut m = 0.0;
                for u in 0..lines {
                    let au = a[u * outputs + i];
                    v += gamma[t * lines + u] * (at * au.conj()).re;
                    m += complement[t * lines + u] * net[u * outputs + i];
                }
                v += 2.0 / omega * m * at.im - m * nt / (omega * omega);
                if self.shape.is_none() {
                    // a white road: the line's own leading part, integrated in closed form
                    let lead: Complex<f64> = self.tracks[t]
                        .iter()
                        .zip(&phases[t])
                        .map(|(&(j, _), phase)| self.leading[(i, j)] * phase)
                        .sum();
                    v -= lead.norm_sqr() / denominator;
                }
            }
            *value = rho * v;
        }
        Ok(())
    }
}
