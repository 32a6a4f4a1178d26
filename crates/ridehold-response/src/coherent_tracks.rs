//! The wheel tracks of a coherent road: which wheels share a line, their delays on one time
//! axis, and the coherence matrix $\Gamma(\omega)$ between the lines.
//!
//! On an independent road ([`RoadExcitation::tracks`]) a track's delays are taken behind its
//! own lead, since the tracks never meet. On a coherent road the cross-spectrum between a
//! wheel $j$ and a wheel $k$ is $G(\omega)\,\Gamma_{t(j)t(k)}(\omega)\,e^{-{\rm i}\omega(\tau_j -
//! \tau_k)}$, so every delay is taken behind the vehicle's front-most wheel.
//!
//! **Lines.** On the isotropic surface every distinct lateral position is its own line: with
//! unequal front and rear half tracks the four wheels run on four lines, and the front and rear
//! wheel of one side see two profiles $|t_f - t_r|$ apart, nearly one at long wavelengths.
//! The rational coherence is defined between the vehicle's two tracks (left and right), the
//! rear wheels on the front wheels' tracks, as on the independent road.

use ridehold_road::{Coherence, RoadShape};
use ridehold_vehicle::Contact;

use crate::{Correlation, ResponseError, RoadExcitation, Track};

/// The lines of a coherent road and their coherence (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct CoherentTracks {
    /// The lines, each with its inputs and their delays behind the front-most wheel \[s\].
    pub tracks: Vec<Track>,
    /// Each line's lateral position, left of the centre line \[m\].
    pub lateral: Vec<f64>,
    /// The coherence model.
    pub coherence: Coherence,
    /// The road's shape (the isotropic coherence depends on its waviness and cut-off).
    pub shape: RoadShape,
    /// The speed $V$ \[m/s\].
    pub speed: f64,
}

impl CoherentTracks {
    /// The lines of `excitation` for `contacts`, `None` on an independent road.
    ///
    /// # Errors
    /// [`ResponseError::CoherenceUncorrelated`] with uncorrelated wheels that share a track;
    /// [`ResponseError::CoherenceOnOneTrack`] when the wheels run on one line.
    pub fn new(
        excitation: &RoadExcitation,
        contacts: &[Contact],
    ) -> Result<Option<Self>, ResponseError> {
        let coherence = excitation.coherence();
        if coherence.is_independent() {
            return Ok(None);
        }
        let shared = contacts
            .iter()
            .enumerate()
            .any(|(i, a)| contacts[i + 1..].iter().any(|b| b.track == a.track));
        if shared && excitation.correlation() == Correlation::Uncorrelated {
            return Err(ResponseError::CoherenceUncorrelated);
        }
        let front = contacts
            .iter()
            .map(|c| c.position)
            .fold(f64::NEG_INFINITY, f64::max);
        let delay = |c: &Contact| match excitation.correlation() {
            Correlation::Delayed => (front - c.position) / excitation.speed(),
            _ => 0.0,
        };
        // the line of a contact: its lateral position (isotropic) or its track (rational)
        let same_line = |a: &Contact, b: &Contact| match coherence {
            Coherence::Isotropic => a.lateral.to_bits() == b.lateral.to_bits(),
            _ => a.track == b.track,
        };
        let mut tracks: Vec<Track> = Vec::new();
        let mut lateral = Vec::new();
        let mut firsts: Vec<usize> = Vec::new();
        for (j, c) in contacts.iter().enumerate() {
            match firsts.iter().position(|&f| same_line(&contacts[f], c)) {
                Some(t) => tracks[t].push((j, delay(c))),
                None => {
                    firsts.push(j);
                    tracks.push(vec![(j, delay(c))]);
                    lateral.push(c.lateral);
                }
            }
        }
        if tracks.len() < 2 {
            return Err(ResponseError::CoherenceOnOneTrack {
                tracks: tracks.len(),
            });
        }
        Ok(Some(CoherentTracks {
            tracks,
            lateral,
            coherence,
            shape: excitation.shape(),
            speed: excitation.speed(),
        }))
    }

    /// All inputs as one track with their delays: the stationarity of an output on a coherent
    /// road is that of the road heights summed over every wheel.
    pub(crate) fn merged(&self) -> Track {
        self.tracks.iter().flatten().copied().collect()
    }

    /// $\Gamma_{tu}$ and $1 - \Gamma_{tu}$ between every pair of lines at angular frequency
    /// `omega` [rad/s] ($n = \omega/(2\pi V)$), row-major into `gamma` and `complement`.
    pub(crate) fn matrices(&self, omega: f64, gamma: &mut [f64], complement: &mut [f64]) {
        let lines = self.tracks.len();
        let n = omega / (2.0 * std::f64::consts::PI * self.speed);
        for t in 0..lines {
            gamma[t * lines + t] = 1.0;
            complement[t * lines + t] = 0.0;
            for u in t + 1..lines {
                let separation = (self.lateral[t] - self.lateral[u])
                    .abs()
                    .max(f64::MIN_POSITIVE);
                let (g, d) = self
                    .coherence
                    .value_and_complement(n, separation, self.shape);
                gamma[t * lines + u] = g;
                gamma[u * lines + t] = g;
                complement[t * lines + u] = d;
                complement[u * lines + t] = d;
            }
        }
    }
}
