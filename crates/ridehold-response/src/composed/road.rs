//! The road as states of the composed engine: the shaping filters that turn white channels
//! into the plant's input $\dot r$, for a cut-off and for the rational coherence.
//!
//! $$ \dot\rho = A_\rho\rho + B_\rho u, \qquad \dot r = G\rho + Eu, \qquad
//!    r_\text{stationary} = H\rho, $$
//!
//! with $u$ white channels of the road's velocity intensity $q$, grouped in tracks with their
//! delays as the plant's inputs are on an independent road ([`crate::noise_term`]).
//!
//! **A cut-off** $n_c$ on waviness 2: one height per contact, $\dot r_j = -\omega_cr_j + u_j$,
//! $\omega_c = 2\pi n_cV$, so $A_\rho = G = -\omega_cI$, $B_\rho = E = H = I$ (module docs of
//! [`super`]).
//!
//! **The rational coherence** $\gamma = 1/(1 + (n/n_k)^2)$ between the left and the right track
//! is exact in the covariance through the sum and the difference of the tracks, $r_{L,R} =
//! s \pm d$: with equal spectra $G_d$ and the real cross-spectrum $\gamma G_d$, $s$ and $d$ are
//! uncorrelated with the spectra $G_d(1 \pm \gamma)/2$. On the white velocity ($G_d \propto
//! 1/n^2$, velocity intensity $q$), with $\omega_k = 2\pi n_kV$ and
//! $\omega^2/\omega_k^2 = n^2/n_k^2$,
//!
//! $$ S_{\dot d} = \frac q2\,\frac{\omega^2}{\omega^2 + \omega_k^2}, \qquad
//!    S_{\dot s} = \frac q2\,\frac{\omega^2 + 2\omega_k^2}{\omega^2 + \omega_k^2}, $$
//!
//! realised on two white channels $u_s, u_d$ of intensity $q$ by $\dot d = -\omega_kd +
//! u_d/\sqrt2$ and $\dot s = u_s/\sqrt2 + (\sqrt2 - 1)\omega_ky$ with $\dot y = -\omega_ky +
//! u_s/\sqrt2$: $\big|({\rm j}\omega + \sqrt2\omega_k)/({\rm j}\omega + \omega_k)\big|^2$ is
//! $S_{\dot s}$'s factor. One $(y, d)$ pair serves every axle (the wheels of one delay), driven
//! by the channels at that delay. With a cut-off as well, the cut-off's heights follow as
//! above, driven by these $\dot r$ (the same filter on both tracks scales the auto- and
//! cross-spectra alike).
//!
//! Without a cut-off the sum $s$ is a random walk: its heights are no state, and an output
//! that reads road heights is stationary only if its coefficients cancel on every axle (the
//! warp of the full car: opposite on the left and the right); then its road part is the
//! difference's, $H = \pm1$ on $d$.

use nalgebra::DMatrix;
use ridehold_road::Coherence;
use ridehold_vehicle::Contact;

use crate::{CoherentTracks, ResponseError, RoadExcitation, StateSpace, Track};

/// The road's states (module docs).
#[derive(Debug, Clone)]
pub(super) struct RoadStates {
    /// $A_\rho$ ($n_\rho\times n_\rho$).
    pub a: DMatrix<f64>,
    /// $B_\rho$ ($n_\rho\times n_u$).
    pub b: DMatrix<f64>,
    /// $G$ ($m\times n_\rho$).
    pub g: DMatrix<f64>,
    /// $E$ ($m\times n_u$).
    pub e: DMatrix<f64>,
    /// $H$ ($m\times n_\rho$): the stationary part of the road heights.
    pub heights: DMatrix<f64>,
    /// The groups of contacts (axles) on which a height coefficient must cancel: empty when
    /// the heights are states.
    pub axles: Vec<Track>,
    /// The channels in tracks with their delays.
    pub tracks: Vec<Track>,
}

impl RoadStates {
    /// The road states of `excitation` for the `contacts` of the plant `state`: none on the
    /// white velocity of independent tracks (the plant's own evaluator takes it), a cut-off's
    /// heights, or the rational coherence's filters (with a cut-off's heights after them).
    ///
    /// # Errors
    /// [`ResponseError::CoherentRoad`] for the isotropic coherence (no finite state) or other
    /// than two tracks; the errors of [`CoherentTracks::new`];
    /// [`ResponseError::NonStationaryOutput`] for an output whose road heights do not cancel
    /// on every axle where the heights are no state.
    pub fn of(
        excitation: &RoadExcitation,
        contacts: &[Contact],
        state: &StateSpace,
    ) -> Result<Option<Self>, ResponseError> {
        let m = state.inputs();
        let rate = |n: f64| 2.0 * std::f64::consts::PI * n * excitation.speed();
        let shape = excitation.shape();
        let cutoff = (shape.cutoff() > 0.0).then(|| rate(shape.cutoff()));
        let refused = |coherence: Coherence| ResponseError::CoherentRoad {
            route: "the composed engine",
            coherence: coherence.name(),
        };
        let road = match (excitation.coherence(), cutoff) {
            (Coherence::Independent, None) => return Ok(None),
            (Coherence::Independent, Some(wc)) => {
                RoadStates::cutoff(m, excitation.tracks(contacts), wc)
            }
            (coherence @ Coherence::Rational { corner }, cutoff) => {
                let lines = CoherentTracks::new(excitation, contacts)?.ok_or(refused(coherence))?;
                RoadStates::rational(&lines, m, rate(corner), cutoff)?
            }
            (coherence, _) => return Err(refused(coherence)),
        };
        // where the heights are no state an output's must cancel on every axle
        for o in &state.outputs {
            let stationary = crate::road_height::stationary_on(
                o.road.as_slice(),
                o.road_scale.as_slice(),
                &road.axles,
            );
            if !stationary {
                return Err(ResponseError::NonStationaryOutput {
                    name: o.name.to_string(),
                });
            }
        }
        Ok(Some(road))
    }

    /// The cut-off's heights on `m` contacts in `tracks`, at the corner `wc` \[rad/s\].
    pub fn cutoff(m: usize, tracks: Vec<Track>, wc: f64) -> Self {
        let identity = DMatrix::<f64>::identity(m, m);
        RoadStates {
            a: &identity * -wc,
            b: identity.clone(),
            g: &identity * -wc,
            e: identity.clone(),
            heights: identity,
            axles: Vec::new(),
            tracks,
        }
    }

    /// The rational coherence of corner rate `wk` \[rad/s\] on the two `lines` of a coherent
    /// road over `m` contacts, with the cut-off's heights after it when `cutoff` is some corner
    /// \[rad/s\].
    ///
    /// # Errors
    /// [`ResponseError::CoherentRoad`] for other than two lines.
    pub fn rational(
        lines: &CoherentTracks,
        m: usize,
        wk: f64,
        cutoff: Option<f64>,
    ) -> Result<Self, ResponseError> {
        if lines.tracks.len() != 2 {
            return Err(ResponseError::CoherentRoad {
                route: "the composed engine (two tracks only)",
                coherence: lines.coherence.name(),
            });
        }
        let axles = axles(&lines.tracks);
        let (na, k) = (axles.len(), std::f64::consts::FRAC_1_SQRT_2);
        let (mut a, mut b) = (
            DMatrix::zeros(2 * na, 2 * na),
            DMatrix::zeros(2 * na, 2 * na),
        );
        let (mut g, mut e) = (DMatrix::zeros(m, 2 * na), DMatrix::zeros(m, 2 * na));
        let mut heights = DMatrix::zeros(m, 2 * na);
        let mut tracks: Vec<Track> = vec![Vec::new(), Vec::new()];
        for (axle, contacts) in axles.iter().enumerate() {
            // y at 2 axle, d at 2 axle + 1; the channels u_s, u_d likewise
            let (y, d) = (2 * axle, 2 * axle + 1);
            a[(y, y)] = -wk;
            a[(d, d)] = -wk;
            b[(y, y)] = k;
            b[(d, d)] = k;
            let delay = contacts[0].1;
            tracks[0].push((y, delay));
            tracks[1].push((d, delay));
            for &(j, _) in contacts {
                let side = if lines.tracks[0].iter().any(|&(i, _)| i == j) {
                    1.0
                } else {
                    -1.0
                };
                g[(j, y)] = (std::f64::consts::SQRT_2 - 1.0) * wk;
                g[(j, d)] = -side * wk;
                e[(j, y)] = k;
                e[(j, d)] = side * k;
                heights[(j, d)] = side;
            }
        }
        let coherent = RoadStates {
            a,
            b,
            g,
            e,
            heights,
            axles,
            tracks,
        };
        Ok(match cutoff {
            Some(wc) => coherent.then_cutoff(wc),
            None => coherent,
        })
    }

    /// These states followed by a cut-off's heights driven by their $\dot r$: $\dot r_c =
    /// -\omega_cr_c + G\rho + Eu$.
    fn then_cutoff(self, wc: f64) -> Self {
        let (m, n) = (self.g.nrows(), self.a.nrows());
        let mut a = DMatrix::zeros(n + m, n + m);
        a.view_mut((0, 0), (n, n)).copy_from(&self.a);
        a.view_mut((n, 0), (m, n)).copy_from(&self.g);
        let mut b = DMatrix::zeros(n + m, self.b.ncols());
        b.view_mut((0, 0), (n, self.b.ncols())).copy_from(&self.b);
        b.view_mut((n, 0), (m, self.b.ncols())).copy_from(&self.e);
        let mut g = DMatrix::zeros(m, n + m);
        g.view_mut((0, 0), (m, n)).copy_from(&self.g);
        let mut heights = DMatrix::zeros(m, n + m);
        for j in 0..m {
            a[(n + j, n + j)] = -wc;
            g[(j, n + j)] = -wc;
            heights[(j, n + j)] = 1.0;
        }
        RoadStates {
            a,
            b,
            g,
            e: self.e,
            heights,
            axles: Vec::new(),
            tracks: self.tracks,
        }
    }

    /// The number of states $n_\rho$.
    pub fn states(&self) -> usize {
        self.a.nrows()
    }

    /// The number of channels $n_u$.
    pub fn channels(&self) -> usize {
        self.e.ncols()
    }
}

/// The contacts of `tracks` grouped by delay (bit for bit), in the order of first appearance.
fn axles(tracks: &[Track]) -> Vec<Track> {
    let mut axles: Vec<Track> = Vec::new();
    for &(j, delay) in tracks.iter().flatten() {
        match axles
            .iter_mut()
            .find(|a| a[0].1.to_bits() == delay.to_bits())
        {
            Some(a) => a.push((j, delay)),
            None => axles.push(vec![(j, delay)]),
        }
    }
    axles
}
