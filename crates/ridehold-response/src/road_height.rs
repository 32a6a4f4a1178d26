//! Outputs that see the road heights themselves: the warp of a statically indeterminate
//! support (the full car's four wheels on three body freedoms).
//!
//! In the state $x = [q - Sr;\ \dot q]$ a kinematic output $y = c_q^Tq + c_r^Tr$ reads
//! $y = c_x^Tx + g^Tr$ with $g = S^Tc_q + c_r$. A statically determinate support (quarter and
//! half cars) gives $g = 0$: raising a wheel's road moves the car without loading anything.
//! The full car gives $g \ne 0$ for its tyre loads. On a white-velocity road the heights $r$
//! are random walks, so $y$ is stationary only if, within every track, the $g_j$ sum to zero;
//! then, with $\tau_j$ the delay of input $j$ behind its track's lead input,
//!
//! $$ g^Tr = -\sum_j g_jD_j, \qquad D_j = r_\text{lead} - r_j = \int_0^{\tau_j} w(t - s)\,ds, $$
//!
//! a finite window of the track's white road velocity $w$ (intensity $q$), and
//!
//! $$ \sigma_y^2 = c_x^TPc_x - 2\sum_jg_j\,c_x^TX_j + \sum_{j,k}g_jg_k\,q\min(\tau_j, \tau_k), $$
//!
//! (the last sum over pairs in the same track), where
//!
//! $$ X_j = \mathbb E\[xD_j\] = q\sum_{k:\,\tau_k < \tau_j}\int_0^{\tau_j - \tau_k}e^{As}\,ds\;b_k
//!        = q\sum_{k:\,\tau_k < \tau_j}A^{-1}\big(e^{A(\tau_j - \tau_k)} - I\big)b_k. $$
//!
//! The vectors $e^{A\Delta}b_k$ are the ones the delayed noise term (Eq. 5.20) forms anyway,
//! so the warp costs one solve with $A$ per delayed input. $A^{-1}$ of
//! $A = [0, I; -M^{-1}K, -M^{-1}C]$ is applied as $u_2 = v_1$,
//! $u_1 = -K^{-1}(Mv_2 + Cv_1)$. Derivation and checks: `docs/theory.md`.

use nalgebra::DMatrix;

use crate::expm::expm;
use crate::{ResponseError, StateOutput, StateSpace, Track};

/// The relative size below which a road coefficient, or a track's sum of them, is rounding:
/// the scale of $g_j$'s rounding is $\|c_q\|\|S_{:,j}\| + |c_{r,j}|$ (an entry of $S$ that is
/// zero in exact arithmetic comes out as $10^{-17}$ of its column).
pub(crate) const ROUNDING: f64 = 1e-9;

/// The Euclidean norm of `v`, as the rounding scales of [`road_coefficients`] take it.
pub(crate) fn euclidean(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// $g = S^Tc_q + c_r$ of a kinematic output into `g` (one entry per input), each entry at the
/// rounding level of its terms set to zero, and the scales of the entries into `scale`.
/// `static_response` is $S$ column-major ($n\times m$); `coordinate_norm` is $\|c_q\|$ and
/// `column_norm(j)` $\|S_{:,j}\|$ ([`euclidean`]), which the prepared evaluator forms once
/// per evaluation rather than per output.
pub(crate) fn road_coefficients(
    coordinates: &[f64],
    coordinate_norm: f64,
    road: &[f64],
    static_response: &[f64],
    column_norm: impl Fn(usize) -> f64,
    g: &mut [f64],
    scale: &mut [f64],
) {
    let n = coordinates.len();
    let c = coordinate_norm;
    for (j, &r) in road.iter().enumerate() {
        let s = &static_response[j * n..(j + 1) * n];
        let sum = r + coordinates.iter().zip(s).map(|(c, s)| c * s).sum::<f64>();
        scale[j] = c * column_norm(j) + r.abs();
        g[j] = if sum.abs() <= ROUNDING * scale[j] {
            0.0
        } else {
            sum
        };
    }
}

/// The refusal of an output whose road part does not cancel: [`ResponseError::Inaccurate`]
/// when the stiffness matrix (row-major $n\times n$) is so ill-conditioned that the rounding of
/// $S = K^{-1}F_r$ could explain the failed cancellation ($\kappa_1(K)\,\varepsilon$ above
/// [`ROUNDING`]: a spring of $10^{-300}$ N/m), else [`ResponseError::NonStationaryOutput`] naming
/// it. The condition number is computed only on this rare path.
pub(crate) fn not_stationary(name: &str, stiffness: &[f64], n: usize) -> ResponseError {
    let k = nalgebra::DMatrix::from_row_slice(n, n, &stiffness[..n * n]);
    let norm1 = |m: &nalgebra::DMatrix<f64>| {
        (0..m.ncols())
            .map(|j| m.column(j).iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let condition = k
        .clone()
        .lu()
        .try_inverse()
        .map_or(f64::INFINITY, |inv| norm1(&k) * norm1(&inv));
    let estimate = condition * f64::EPSILON;
    if !(estimate.is_finite() && estimate <= ROUNDING) {
        ResponseError::Inaccurate {
            estimate: if estimate.is_finite() {
                estimate
            } else {
                f64::MAX
            },
            tolerance: ROUNDING,
        }
    } else {
        ResponseError::NonStationaryOutput {
            name: name.to_string(),
        }
    }
}

/// Whether the road part $g^Tr$ is stationary: within every track the $g_j$ sum to zero to
/// the rounding of their terms.
pub(crate) fn stationary_on(g: &[f64], scale: &[f64], tracks: &[Track]) -> bool {
    tracks.iter().all(|track| {
        let (sum, size) = track
            .iter()
            .fold((0.0, 0.0), |(s, z), &(j, _)| (s + g[j], z + scale[j]));
        sum.abs() <= ROUNDING * size
    })
}

/// The track and the delay behind the track's lead of every input (`m` entries).
pub(crate) fn input_delays(tracks: &[Track], inputs: usize) -> Vec<(usize, f64)> {
    let mut out = Vec::new();
    input_delays_into(tracks, inputs, &mut out);
    out
}

/// [`input_delays`] written into `out`, reusing it.
pub(crate) fn input_delays_into(tracks: &[Track], inputs: usize, out: &mut Vec<(usize, f64)>) {
    out.clear();
    out.resize(inputs, (usize::MAX, 0.0));
    for (t, track) in tracks.iter().enumerate() {
        for &(j, delay) in track {
            if let Some(slot) = out.get_mut(j) {
                *slot = (t, delay);
            }
        }
    }
}

/// The road-height part of an output's variance at unit intensity,
/// $-2\sum_jg_jc_x^TX_j + \sum_{j,k}g_jg_k\min(\tau_j,\tau_k)$, from the row $c_x$, the
/// coefficients $g$, the lag integrals $X_j$ (`lags`, one block of $w$ per input) and the
/// inputs' tracks and delays.
pub(crate) fn height_variance(
    row: &[f64],
    g: &[f64],
    lags: &[f64],
    delays: &[(usize, f64)],
) -> f64 {
    let w = row.len();
    let mut v = 0.0;
    for (j, &gj) in g.iter().enumerate() {
        if gj == 0.0 {
            continue;
        }
        let (tj, dj) = delays[j];
        if dj > 0.0 {
            let x = &lags[j * w..(j + 1) * w];
            v -= 2.0 * gj * row.iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
        }
        for (k, &gk) in g.iter().enumerate() {
            let (tk, dk) = delays[k];
            if gk != 0.0 && tk == tj {
                v += gj * gk * dj.min(dk);
            }
        }
    }
    v
}

/// Applies $A^{-1}$ in place to `v` ($2n$) for $A = [0, I; -M^{-1}K, -M^{-1}C]$:
/// $u_2 = v_1$, $u_1 = -K^{-1}(Mv_2 + Cv_1)$, with row-major $M$ and $C$ and `solve_k`
/// applying $K^{-1}$ in place; `work` holds $n$.
pub(crate) fn apply_state_inverse(
    v: &mut [f64],
    mass: &[f64],
    damping: &[f64],
    solve_k: impl Fn(&mut [f64]),
    work: &mut [f64],
) {
    let n = work.len();
    for i in 0..n {
        let mut acc = 0.0;
        for j in 0..n {
            acc += mass[i * n + j] * v[n + j] + damping[i * n + j] * v[j];
        }
        work[i] = acc;
    }
    solve_k(work);
    for i in 0..n {
        v[n + i] = v[i];
        v[i] = -work[i];
    }
}

/// The road-height terms of a state space on a set of tracks, for the allocating routes
/// ([`crate::covariance`], the gradients): the lag integrals $X_j$ at the road's intensity
/// (column $j$ of [`Self::lags`]) and the inputs' delays.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadHeights {
    /// $X_j = \mathbb E\[xD_j\]$ at unit intensity, one column per input ($2n\times m$); zero
    /// for a lead input.
    unit_lags: DMatrix<f64>,
    /// Track and delay \[s\] of each input.
    delays: Vec<(usize, f64)>,
    /// The intensity $q$ the lags are computed at.
    intensity: f64,
}

impl RoadHeights {
    /// Checks that every output of `state` is stationary on `tracks` and computes the lag
    /// integrals for the road velocity's `intensity` when an output needs them.
    ///
    /// # Errors
    /// [`ResponseError::NonStationaryOutput`] for an output whose road part does not cancel
    /// within a track; the errors of [`expm`].
    pub fn new(
        state: &StateSpace,
        tracks: &[Track],
        intensity: f64,
    ) -> Result<Self, ResponseError> {
        let (w, m) = (state.a.nrows(), state.inputs());
        for out in &state.outputs {
            if !stationary_on(out.road.as_slice(), out.road_scale.as_slice(), tracks) {
                let k = &state.mass * &state.f;
                let rows: Vec<f64> = (0..k.len())
                    .map(|i| k[(i / k.ncols(), i % k.ncols())])
                    .collect();
                return Err(not_stationary(out.name, &rows, k.nrows()));
            }
        }
        let delays = input_delays(tracks, m);
        let mut lags = DMatrix::zeros(w, m);
        let sees_road = state
            .outputs
            .iter()
            .any(|o| o.road.iter().any(|&g| g != 0.0));
        if sees_road {
            let lu = state.a.clone().lu();
            // one exponential per distinct delay (the full car's two tracks share theirs)
            let mut exponentials: Vec<(f64, DMatrix<f64>)> = Vec::new();
            for track in tracks {
                for &(k, tk) in track {
                    for &(j, tj) in track {
                        let delta = tj - tk;
                        if delta > 0.0 {
                            let bk = state.b.column(k);
                            let known = exponentials
                                .iter()
                                .position(|(d, _)| d.to_bits() == delta.to_bits());
                            let index = match known {
                                Some(i) => i,
                                None => {
                                    exponentials.push((delta, expm(&(&state.a * delta))?));
                                    exponentials.len() - 1
                                }
                            };
                            let v = &exponentials[index].1 * bk - bk;
                            let x = lu.solve(&v).ok_or(ResponseError::Singular)?;
                            let mut col = lags.column_mut(j);
                            col += x;
                        }
                    }
                }
            }
        }
        Ok(RoadHeights {
            unit_lags: lags,
            delays,
            intensity,
        })
    }

    /// The variance of `output` from the state covariance `p` (at the same intensity):
    /// $c_x^TPc_x$ plus the road-height terms of the module docs.
    pub fn variance(&self, p: &DMatrix<f64>, output: &StateOutput) -> f64 {
        let row = &output.row;
        let quadratic = (row.transpose() * p * row)[(0, 0)];
        if output.road.iter().all(|&g| g == 0.0) {
            return quadratic;
        }
        quadratic
            + self.intensity
                * height_variance(
                    row.as_slice(),
                    output.road.as_slice(),
                    self.unit_lags.as_slice(),
                    &self.delays,
                )
    }

    /// The lag integrals $X_j = \mathbb E\[xD_j\]$ at the road's intensity, one column per input.
    pub fn lags(&self) -> DMatrix<f64> {
        &self.unit_lags * self.intensity
    }

    /// $\mathbb E\[D_jD_k\] = q\min(\tau_j, \tau_k)$ for inputs in the same track, else 0.
    pub fn window_covariance(&self, j: usize, k: usize) -> f64 {
        let ((tj, dj), (tk, dk)) = (self.delays[j], self.delays[k]);
        if tj == tk {
            self.intensity * dj.min(dk)
        } else {
            0.0
        }
    }

    /// Track and delay \[s\] behind the track's lead of input `j`.
    pub fn delay(&self, j: usize) -> (usize, f64) {
        self.delays[j]
    }
}
