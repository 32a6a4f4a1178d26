//! Road excitation: the white-noise intensity and the correlation of the wheel inputs.

use nalgebra::DMatrix;
use ridehold_road::{Coherence, Road};
use ridehold_vehicle::Contact;
use serde::{Deserialize, Serialize};

use crate::expm::BlockExpm;
use crate::{ResponseError, RoadShape};

/// How the road inputs of wheels in the same track are related.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Correlation {
    /// Every wheel sees its own independent road (Eq. 4.22; the roll half car's left and right).
    Uncorrelated,
    /// Wheels in one track see the same road at the same time, $t_d = 0$ (Eq. 5.18).
    InPhase,
    /// Wheels in one track see the same road, a rear wheel $t_d = \Delta x / V$ later (Eq. 5.17).
    Delayed,
}

/// A road driven at a speed: everything the response needs about the excitation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadExcitation {
    road: Road,
    speed: f64,
    correlation: Correlation,
    shape: RoadShape,
    coherence: Coherence,
}

/// One statistically independent road track: the inputs on it and their delays \[s\].
pub type Track = Vec<(usize, f64)>;

impl RoadExcitation {
    /// A road driven at `speed` \[m/s\].
    ///
    /// # Errors
    /// [`ResponseError::Road`] unless `speed` is positive and finite.
    pub fn new(road: Road, speed: f64, correlation: Correlation) -> Result<Self, ResponseError> {
        road.velocity_intensity(speed)?;
        Ok(RoadExcitation {
            road,
            speed,
            correlation,
            shape: RoadShape::white(),
            coherence: Coherence::Independent,
        })
    }

    /// The ISO 8608 class road `class` (its geometric mean $G_d(n_0)$) driven at `speed`
    /// \[m/s\].
    ///
    /// ```
    /// use ridehold_response::{Correlation, RoadExcitation};
    /// use ridehold_road::Iso8608Class;
    ///
    /// let road = RoadExcitation::from_class(Iso8608Class::B, 25.0, Correlation::Delayed)?;
    /// // q = G_v / 2 = 2 pi^2 Gd(n0) n0^2 V: 64e-6 m^3 at n0 = 0.1 cycle/m and 25 m/s
    /// let q = 2.0 * std::f64::consts::PI.powi(2) * 64e-6 * 0.01 * 25.0;
    /// assert!((road.intensity() / q - 1.0).abs() < 1e-14);
    /// # Ok::<(), ridehold_response::ResponseError>(())
    /// ```
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn from_class(
        class: ridehold_road::Iso8608Class,
        speed: f64,
        correlation: Correlation,
    ) -> Result<Self, ResponseError> {
        Self::new(Road::from_class(class), speed, correlation)
    }

    /// The same road with the spectrum's shape `shape` (waviness and cut-off, ISO 8608 beyond
    /// the white velocity); the class's $G_d(n_0)$ is kept.
    pub fn with_shape(&self, shape: RoadShape) -> Self {
        RoadExcitation { shape, ..*self }
    }

    /// The same road with the tracks' coherence `coherence` ([`Coherence::Independent`], the
    /// thesis's assumption, unless set); [`crate::CoherentTracks`] groups the wheels for it.
    pub fn with_coherence(&self, coherence: Coherence) -> Self {
        RoadExcitation { coherence, ..*self }
    }

    /// The same road, correlation, shape and coherence at `speed` \[m/s\]: what a speed sweep
    /// moves, and nothing else.
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn at_speed(&self, speed: f64) -> Result<Self, ResponseError> {
        Ok(Self::new(self.road, speed, self.correlation)?
            .with_shape(self.shape)
            .with_coherence(self.coherence))
    }

    /// The coherence of the tracks.
    pub fn coherence(&self) -> Coherence {
        self.coherence
    }

    /// Whether a finite linear system realises this road, so that the composed engine computes
    /// it ([`crate::Composed`]): waviness 2 (with or without a cut-off), on independent tracks
    /// or with the rational coherence. The isotropic coherence and any other waviness are
    /// irrational in $\omega$: the spectral route's.
    pub fn has_shaping_filter(&self) -> bool {
        self.shape.is_rational()
            && matches!(
                self.coherence,
                Coherence::Independent | Coherence::Rational { .. }
            )
    }

    /// [`Self::tracks`] for a route that takes independent tracks only, named `route`.
    ///
    /// # Errors
    /// [`ResponseError::CoherentRoad`] on a coherent road.
    pub fn independent_tracks(
        &self,
        contacts: &[Contact],
        route: &'static str,
    ) -> Result<Vec<Track>, ResponseError> {
        self.check_independent(route)?;
        Ok(self.tracks(contacts))
    }

    /// # Errors
    /// [`ResponseError::CoherentRoad`] on a coherent road.
    pub(crate) fn check_independent(&self, route: &'static str) -> Result<(), ResponseError> {
        if self.coherence.is_independent() {
            Ok(())
        } else {
            Err(ResponseError::CoherentRoad {
                route,
                coherence: self.coherence.name(),
            })
        }
    }

    /// The spectrum's shape ([`RoadShape::white`] unless set).
    pub fn shape(&self) -> RoadShape {
        self.shape
    }

    /// The road.
    pub fn road(&self) -> &Road {
        &self.road
    }

    /// Speed $V$ \[m/s\].
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The correlation of the wheel inputs.
    pub fn correlation(&self) -> Correlation {
        self.correlation
    }

    /// White-noise intensity $q$ of each wheel's road velocity [m$^2$/s], see
    /// [`Road::velocity_intensity`].
    pub fn intensity(&self) -> f64 {
        self.road
            .velocity_intensity(self.speed)
            .expect("speed validated at construction")
    }

    /// Groups the inputs into independent tracks with their delays behind the track's first wheel.
    pub fn tracks(&self, contacts: &[Contact]) -> Vec<Track> {
        let mut tracks = Vec::new();
        self.tracks_into(contacts, &mut tracks);
        tracks
    }

    /// [`Self::tracks`] written into `tracks`, reusing its vectors (a speed sweep moves its
    /// engines to every speed without allocating).
    pub(crate) fn tracks_into(&self, contacts: &[Contact], tracks: &mut Vec<Track>) {
        let key = |j: usize| match self.correlation {
            Correlation::Uncorrelated => j,
            _ => contacts[j].track,
        };
        // first the inputs of each track with their positions, in the order of first contact
        let mut used = 0;
        for (j, c) in contacts.iter().enumerate() {
            match tracks[..used].iter_mut().find(|t| key(t[0].0) == key(j)) {
                Some(t) => t.push((j, c.position)),
                None => {
                    if used == tracks.len() {
                        tracks.push(Vec::new());
                    }
                    tracks[used].clear();
                    tracks[used].push((j, c.position));
                    used += 1;
                }
            }
        }
        tracks.truncate(used);
        // then each position as the delay behind the track's lead
        for t in tracks.iter_mut() {
            let lead = t.iter().map(|&(_, x)| x).fold(f64::NEG_INFINITY, f64::max);
            for (_, x) in t.iter_mut() {
                *x = match self.correlation {
                    Correlation::Delayed => (lead - *x) / self.speed,
                    _ => 0.0,
                };
            }
        }
    }
}

/// The noise term $Q$ of $AP + PA^T + Q = 0$ for white inputs of intensity $q$ grouped in
/// `tracks`; inputs of one track are one road seen with delays $\tau_j$:
///
/// $$ Q = q \sum_\text{tracks} \sum_{j,k} e^{A(\tau_k-\tau_j)^+}\, b_j b_k^T\, e^{A^T(\tau_j-\tau_k)^+}, $$
///
/// which for two wheels, $\tau = (0, t_d)$, is Eq. (5.20):
/// $q[b_1b_1^T + b_2b_2^T + e^{At_d}b_1b_2^T + b_2b_1^Te^{A^Tt_d}]$. Derivation in
/// `docs/design.md`: the cross term is $e^{At_d}X$ with $AX + XA^T + b_1b_2^T = 0$, and
/// $e^{At_d}$ commutes with $A$. Only the vectors $e^{At_d}b_j$ are formed ([`crate::expm`]).
///
/// # Errors
/// [`ResponseError::BadDelay`] for a negative or non-finite delay, [`ResponseError::Shape`], [`ResponseError::OutOfRange`].
pub fn noise_term(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    intensity: f64,
    tracks: &[Track],
) -> Result<DMatrix<f64>, ResponseError> {
    let w = a.nrows();
    if !a.is_square() {
        return Err(ResponseError::Shape {
            quantity: "A",
            rows: a.nrows(),
            cols: a.ncols(),
            expected_rows: w,
            expected_cols: w,
        });
    }
    if b.nrows() != w {
        return Err(ResponseError::Shape {
            quantity: "B",
            rows: b.nrows(),
            cols: b.ncols(),
            expected_rows: w,
            expected_cols: b.ncols(),
        });
    }
    let pairs = noise_pairs(tracks, b.ncols())?;
    let a_rows: Vec<f64> = (0..w * w).map(|k| a[(k / w, k % w)]).collect();
    let mut q = vec![0.0; w * w];
    // B column-major is one block of w per input, as `accumulate_noise` takes it
    accumulate_noise(
        &pairs,
        &a_rows,
        b.as_slice(),
        intensity,
        &mut BlockExpm::new(w, &[]),
        &mut vec![0.0; w * pairs.len()],
        &mut q,
        None,
    )?;
    Ok(DMatrix::from_row_slice(w, w, &q))
}

/// Adds the noise term of `pairs` to the row-major $w\times w$ `q`, for the row-major state
/// matrix `a` and the input columns `b` (one block of $w$ per input), with `expm` as work space;
/// `phi` receives $e^{A\tau}b_j$ of the $d$-th delayed pair in its block $d$ (blocks of $w$, at
/// least one per delayed pair). One Padé factor serves every pair with the same delay (`pairs` are
/// sorted by delay, [`noise_pairs`]). With `lags` ($m$ blocks of $w$), it also adds
/// $e^{A\tau}b_j - b_j$ to block $k$ of every delayed pair, the lag integrals of
/// [`crate::RoadHeights`] before the solve with $A$.
#[allow(clippy::too_many_arguments)]
pub(crate) fn accumulate_noise(
    pairs: &[NoisePair],
    a: &[f64],
    b: &[f64],
    intensity: f64,
    expm: &mut BlockExpm,
    phi: &mut [f64],
    q: &mut [f64],
    mut lags: Option<&mut [f64]>,
) -> Result<(), ResponseError> {
    let w = q.len().isqrt();
    let column = |j: usize| &b[j * w..(j + 1) * w];
    let mut prepared_delay = f64::NAN;
    let mut delayed = 0;
    for pair in pairs {
        match *pair {
            NoisePair::Same { j, k } => {
                let (bj, bk) = (column(j), column(k));
                for r in 0..w {
                    if bj[r] != 0.0 {
                        for c in 0..w {
                            q[r * w + c] += intensity * bj[r] * bk[c];
                        }
                    }
                }
            }
            NoisePair::Delayed { j, k, delay } => {
                if delay.to_bits() != prepared_delay.to_bits() {
                    expm.prepare(a, delay)?;
                    prepared_delay = delay;
                }
                let phi = &mut phi[delayed * w..(delayed + 1) * w];
                delayed += 1;
                expm.apply(column(j), phi)?;
                if let Some(lags) = lags.as_deref_mut() {
                    let bj = column(j);
                    for (x, (p, b)) in lags[k * w..(k + 1) * w].iter_mut().zip(phi.iter().zip(bj)) {
                        *x += p - b;
                    }
                }
                let bk = column(k);
                for r in 0..w {
                    for c in 0..w {
                        q[r * w + c] += intensity * (phi[r] * bk[c] + bk[r] * phi[c]);
                    }
                }
            }
        }
    }
    Ok(())
}

/// One term of the noise sum of [`noise_term`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum NoisePair {
    /// $q\,b_jb_k^T$: inputs $j$ and $k$ see the road at the same time (for $j = k$, a wheel
    /// with itself).
    Same { j: usize, k: usize },
    /// $q\,(e^{A\tau}b_j b_k^T + b_k b_j^T e^{A^T\tau})$: input $k$ sees input $j$'s road
    /// `delay` $= \tau > 0$ later.
    Delayed { j: usize, k: usize, delay: f64 },
}

/// The terms of the noise sum over `tracks` of `inputs` inputs, delays validated.
pub(crate) fn noise_pairs(
    tracks: &[Track],
    inputs: usize,
) -> Result<Vec<NoisePair>, ResponseError> {
    let mut pairs = Vec::new();
    noise_pairs_into(tracks, inputs, &mut pairs)?;
    Ok(pairs)
}

/// [`noise_pairs`] written into `pairs`, reusing it.
pub(crate) fn noise_pairs_into(
    tracks: &[Track],
    inputs: usize,
    pairs: &mut Vec<NoisePair>,
) -> Result<(), ResponseError> {
    pairs.clear();
    for track in tracks {
        for &(j, tj) in track {
            for &(k, tk) in track {
                for t in [tj, tk] {
                    if !(t.is_finite() && t >= 0.0) {
                        return Err(ResponseError::BadDelay { value: t });
                    }
                }
                if j >= inputs || k >= inputs {
                    return Err(ResponseError::OutOfRange {
                        item: "input",
                        index: j.max(k),
                        count: inputs,
                    });
                }
                let delay = tk - tj;
                if delay > 0.0 {
                    // input k lags input j: e^{A delay} b_j b_k^T, and its transpose from (k, j)
                    pairs.push(NoisePair::Delayed { j, k, delay });
                } else if delay == 0.0 {
                    pairs.push(NoisePair::Same { j, k });
                }
                // delay < 0: added as the transpose of the (k, j) term
            }
        }
    }
    // group equal delays so that one Padé factor serves them all
    pairs.sort_by(|x, y| {
        let d = |p: &NoisePair| match p {
            NoisePair::Same { .. } => 0.0,
            NoisePair::Delayed { delay, .. } => *delay,
        };
        d(x).total_cmp(&d(y))
    });
    Ok(())
}
