//! The spectral route: every output's variance as the frequency-domain integral
//!
//! $$ \sigma_y^2 = \frac{q}{\pi}\int_0^\infty \sum_\text{tracks}|H_t(i\omega)|^2\,d\omega, $$
//!
//! with $H_t$ of [`crate::frequency_response`] (the delays as $e^{-i\omega\tau_j}$, the warp's
//! road heights as $(e^{-i\omega\tau_j} - 1)/(i\omega)$), integrated with error control. It
//! shares no algorithm with the covariance route (no Lyapunov equation, no matrix
//! exponential), so the two check each other.
//!
//! **The slow tail.** An output that sees the road through a spring (a tyre load) has
//! $H_t \to \sum_jh_je^{-i\omega\tau_j}/(i\omega)$ with $h_j = c^Tb_j + g_j$, so its integrand
//! decays only as $\omega^{-2}$ and oscillates with the delays. That leading part,
//! $|\sum_jh_je^{-i\omega\tau_j}|^2/(\omega^2 + \omega_c^2)$, is subtracted and integrated in
//! closed form, $\int_0^\infty\cos(\omega\Delta)/(\omega^2 + \omega_c^2)\,d\omega =
//! \pi e^{-\omega_c\Delta}/(2\omega_c)$; the remainder decays as $\omega^{-3}$.
//!
//! **Quadrature.** The remainder is integrated over $[0, \omega_0]$ and octaves
//! $[2^k\omega_0, 2^{k+1}\omega_0]$ up to $10^6\omega_c$ ($\omega_0 = 10^{-4}\omega_c$), each by
//! Gauss-Kronrod (7, 15) with global adaptive bisection of the panel of largest error until
//! the estimated error of every output is below the tolerance relative to its variance. Beyond
//! the last octave an $\omega^{-3}$ remainder holds at most a third of the last octave's
//! absolute integral, which is added to the error estimate.
//!
//! **Other roads** ([`RoadShape`]: waviness $w \ne 2$, a cut-off): the integrand is multiplied
//! by the road velocity's PSD ratio $\rho(\omega)$, nothing is subtracted, the octaves go on to
//! $10^8\omega_c$ and the tail beyond them is the closed form of the leading part,
//! $\rho \approx (\omega_0/\omega)^{w-2}$ times $|\sum_jh_je^{-i\omega\tau_j}|^2/\omega^2$
//! (its oscillating terms bounded, its next order $\omega_c/\omega$ of it).

use nalgebra::DMatrix;
use num_complex::Complex;
use ridehold_vehicle::VehicleModel;

mod coherent;
mod resolvent;

use resolvent::Resolvent;

use crate::spectra::height_window;
use crate::RoadShape;
use crate::{
    CoherentTracks, ResponseError, RideResponse, RoadExcitation, RoadHeights, StateSpace, Track,
};

/// Gauss-Kronrod (7, 15) nodes on $[0, 1]$ (the rule is symmetric), as tabulated in
/// QUADPACK's `qk15`; the 7-point Gauss nodes are the odd entries.
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
/// Kronrod weights, in the order of [`XGK`].
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// Gauss weights of the 7-point rule, on the odd entries of [`XGK`] (and the centre).
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// The spectral route's tolerance: every variance to $10^{-10}$ relative (the adaptive
/// Gauss-Kronrod quadrature's error control). Measured against the same integral to
/// $10^{-12}$, the delayed pitch car on a road of waviness 2.5 is within $2\cdot10^{-11}$; at a
/// tolerance of $10^{-7}$ its error was $3.6\cdot10^{-7}$, so the error estimate is not trusted
/// near its limit and the one tolerance is kept well below what the results are certified to.
pub const SPECTRAL_TOLERANCE: f64 = 1e-10;

/// The most panels the adaptive quadrature may use before it refuses the result.
const MAX_PANELS: usize = 20_000;

/// Variances by the spectral route and their estimated errors.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralVariances {
    /// The variance of each output of the state space, in its order.
    pub variances: Vec<f64>,
    /// The estimated absolute error of each.
    pub errors: Vec<f64>,
    /// Frequency points evaluated.
    pub evaluations: usize,
}

struct Panel {
    a: f64,
    b: f64,
    values: Vec<f64>,
    errors: Vec<f64>,
    absolute: Vec<f64>,
}

/// The integrand's remainder after the closed-form leading part, for every output, at
/// $\omega$: $\sum_t|H_t|^2 - |\sum_jh_je^{-i\omega\tau_j}|^2/(\omega^2 + \omega_c^2)$.
struct Integrand<'a> {
    state: &'a StateSpace,
    tracks: &'a [Track],
    /// $h_{ij} = c_i^Tb_j + g_{ij}$.
    leading: DMatrix<f64>,
    omega_c: f64,
    /// A road beyond the white velocity, and the speed; `None` for white (the leading part is
    /// then subtracted in closed form).
    shape: Option<(RoadShape, f64)>,
    /// The lines of a coherent road (`tracks` are then theirs).
    coherent: Option<&'a CoherentTracks>,
    /// The plant's frequency response.
    resolvent: Resolvent,
}

impl Integrand<'_> {
    fn eval(&self, omega: f64, out: &mut [f64]) -> Result<(), ResponseError> {
        let state = self.state;
        out.fill(0.0);
        if let Some(c) = self.coherent {
            return self.eval_coherent(omega, c, out);
        }
        let denominator = omega * omega + self.omega_c * self.omega_c;
        let mut plant = vec![Complex::new(0.0, 0.0); state.outputs.len()];
        for track in self.tracks {
            self.resolvent.outputs(state, omega, track, &mut plant)?;
            // each wheel's phase and height window once per frequency, not per output
            let waves: Vec<(usize, Complex<f64>, Complex<f64>)> = track
                .iter()
                .map(|&(j, tau)| {
                    let phase = Complex::from_polar(1.0, -omega * tau);
                    (j, phase, height_window(omega, tau))
                })
                .collect();
            for (i, o) in state.outputs.iter().enumerate() {
                let mut h = plant[i];
                let mut lead = Complex::new(0.0, 0.0);
                let mut net = 0.0;
                for &(j, phase, window) in &waves {
                    if o.road[j] != 0.0 {
                        h += o.road[j] * window;
                        net += o.road[j];
                    }
                    lead += self.leading[(i, j)] * phase;
                }
                match self.shape {
                    None => out[i] += h.norm_sqr() - lead.norm_sqr() / denominator,
                    Some((shape, speed)) => {
                        // g r with sum g != 0 (a road with a cut-off): the track's own height
                        // (sum g) r_lead, r_lead = w / (i omega); without a cut-off the sums
                        // were certified to cancel (`RoadHeights::new`) and `net` is rounding,
                        // whose 1/omega would make a divergent integrand of nothing
                        if net != 0.0 && shape.cutoff() > 0.0 {
                            h += Complex::new(0.0, -net / omega);
                        }
                        out[i] += shape.velocity_ratio(omega, speed) * h.norm_sqr();
                    }
                }
            }
        }
        Ok(())
    }

    /// $\int_0^\infty$ of the subtracted leading part, per output; for a shaped road nothing is
    /// subtracted, and this is the closed-form tail beyond `top` of the leading part's
    /// non-oscillating terms (pairs of equal delay),
    /// $\sum_{j,k:\tau_j=\tau_k}h_jh_k\,\omega_0^{w-2}\,\mathrm{top}^{1-w}/(w-1)$ with
    /// $\omega_0 = 2\pi Vn_0$ (where $\rho \approx (\omega_0/\omega)^{w-2}$).
    fn leading_integral_or_tail(&self, top: f64) -> Vec<f64> {
        if let Some((shape, speed)) = self.shape {
            let w = shape.waviness();
            let omega0 = 2.0 * std::f64::consts::PI * speed * 0.1;
            return (0..self.state.outputs.len())
                .map(|i| {
                    let mut sum = 0.0;
                    for t in self.tracks {
                        for &(j, tj) in t {
                            for &(k, tk) in t {
                                if tj.to_bits() == tk.to_bits() {
                                    sum += self.leading[(i, j)] * self.leading[(i, k)];
                                }
                            }
                        }
                    }
                    sum * omega0.powf(w - 2.0) * top.powf(1.0 - w) / (w - 1.0)
                })
                .collect();
        }
        self.leading_integral()
    }

    /// $\int_0^\infty$ of the subtracted leading part, per output.
    fn leading_integral(&self) -> Vec<f64> {
        let pi = std::f64::consts::PI;
        let c = self.omega_c;
        (0..self.state.outputs.len())
            .map(|i| {
                let mut v = 0.0;
                for track in self.tracks {
                    for &(j, tj) in track {
                        for &(k, tk) in track {
                            let d = (tj - tk).abs();
                            v += self.leading[(i, j)] * self.leading[(i, k)] * pi * (-c * d).exp()
                                / (2.0 * c);
                        }
                    }
                }
                v
            })
            .collect()
    }

    /// The power $k$ of the substitution $\omega = b\,t^k$ on a panel $[0, b]$: on a road of
    /// waviness $w > 4$ without a cut-off the integrand of an output that follows the road's
    /// acceleration at long wavelengths (every output of a stationary variance) behaves as
    /// $\omega^{4-w}$ at $\omega \to 0$, an integrable singularity that bisection cannot
    /// resolve near $w = 5$; with $k = 1/(5 - w)$ it becomes $t^0$ in $t$. 1 otherwise.
    fn origin_power(&self) -> f64 {
        match self.shape {
            Some((shape, _)) if shape.cutoff() == 0.0 && shape.waviness() > 4.0 => {
                1.0 / (5.0 - shape.waviness())
            }
            _ => 1.0,
        }
    }

    fn panel(&self, a: f64, b: f64, evaluations: &mut usize) -> Result<Panel, ResponseError> {
        let n = self.state.outputs.len();
        let k = if a == 0.0 { self.origin_power() } else { 1.0 };
        // on [0, b] with k > 1 the rule runs over t in [0, 1], omega = b t^k, d omega =
        // b k t^(k-1) dt
        let (centre, half) = if k > 1.0 {
            (0.5, 0.5)
        } else {
            (0.5 * (a + b), 0.5 * (b - a))
        };
        let mut kronrod = vec![0.0; n];
        let mut gauss = vec![0.0; n];
        let mut absolute = vec![0.0; n];
        let mut f = vec![0.0; n];
        for (i, (&x, &wk)) in XGK.iter().zip(&WGK).enumerate() {
            let points: &[f64] = if x == 0.0 { &[0.0] } else { &[-x, x] };
            for &s in points {
                let node = centre + half * s;
                let (omega, mut jacobian) = if k > 1.0 {
                    (b * node.powf(k), b * k * node.powf(k - 1.0))
                } else {
                    (node, 1.0)
                };
                // far below the dynamics the integrand is its leading power omega^(4-w) times
                // 1 + O((omega / omega_body)^2), and evaluating it there would only return
                // the rounding of c^T A^-1 b times the road's omega^(2-w): it is scaled from
                // a floor of 1e-9 of the Gershgorin radius omega_c, which lies below the body
                // modes by 1e-5 or more (an error of 1e-10 at most) and above the frequencies
                // where rounding shows (about 1e-12 omega_c on the bundled cars)
                let floor = 1e-9 * self.omega_c;
                let omega = if k > 1.0 && omega < floor {
                    let w = self.shape.map_or(2.0, |(s, _)| s.waviness());
                    jacobian *= (omega / floor).powf(4.0 - w);
                    floor
                } else {
                    omega
                };
                self.eval(omega, &mut f)?;
                *evaluations += 1;
                for o in 0..n {
                    let v = jacobian * f[o];
                    kronrod[o] += wk * v;
                    absolute[o] += wk * v.abs();
                    if i % 2 == 1 {
                        gauss[o] += WG[i / 2] * v;
                    }
                }
            }
        }
        let values: Vec<f64> = kronrod.iter().map(|k| k * half).collect();
        let errors = kronrod
            .iter()
            .zip(&gauss)
            .map(|(k, g)| ((k - g) * half).abs())
            .collect();
        let absolute = absolute.iter().map(|v| v * half).collect();
        Ok(Panel {
            a,
            b,
            values,
            errors,
            absolute,
        })
    }
}

/// Whether an output of this role is one of the head accelerations of $J_1$.
fn is_comfort(role: ridehold_vehicle::Role) -> bool {
    use ridehold_vehicle::Role;
    matches!(
        role,
        Role::ComfortVertical | Role::ComfortForeAft | Role::ComfortLateral
    )
}

/// Every output variance of `state` under white road velocities of unit intensity on
/// `tracks`, by the spectral route, each to `tolerance` relative (module docs; a head
/// acceleration to `tolerance` relative to the sum of the head accelerations' variances).
///
/// # Errors
/// [`ResponseError::Inaccurate`] when the quadrature does not reach `tolerance` within its
/// panel budget; [`ResponseError::SingularAtFrequency`] for an undamped system;
/// [`ResponseError::NonStationaryOutput`] for an output without a stationary variance.
pub fn spectral_variances(
    state: &StateSpace,
    tracks: &[Track],
    tolerance: f64,
) -> Result<SpectralVariances, ResponseError> {
    // stationarity of the road parts on these tracks
    RoadHeights::new(state, tracks, 1.0)?;
    variances(state, tracks, tolerance, None, None)
}

/// [`spectral_variances`] on a road of any [`RoadShape`] at `speed` \[m/s\]: the integrand is
/// the white one times the shape's velocity ratio $\rho$, the tail beyond the last octave is
/// closed form ($\rho \approx (\omega_0/\omega)^{w-2}$ there), and with a cut-off an output
/// whose road heights do not cancel within a track (the warp of unequal half tracks) is
/// stationary and computed.
///
/// # Errors
/// As [`spectral_variances`]; [`ResponseError::NonStationaryOutput`] for such an output
/// without a cut-off.
pub fn spectral_variances_on(
    state: &StateSpace,
    tracks: &[Track],
    shape: RoadShape,
    speed: f64,
    tolerance: f64,
) -> Result<SpectralVariances, ResponseError> {
    stationary_on(state, tracks, shape)?;
    if !(speed.is_finite() && speed > 0.0) {
        return Err(ResponseError::Road(ridehold_road::RoadError::NotPositive {
            field: "speed",
            value: speed,
        }));
    }
    variances(state, tracks, tolerance, Some((shape, speed)), None)
}

/// [`spectral_variances_on`] on a coherent road: the cross-spectra between the lines of
/// `coherent` enter the integrand with their coherence, on the road's shape and speed; an
/// output whose road heights cancel over the whole vehicle is stationary (on the isotropic
/// surface the warp of unequal half tracks is, module docs of [`crate::CoherentTracks`]).
///
/// # Errors
/// As [`spectral_variances_on`]; [`ResponseError::NonStationaryOutput`] for an output whose
/// road heights do not cancel over the vehicle.
pub fn spectral_variances_coherent(
    state: &StateSpace,
    coherent: &CoherentTracks,
    tolerance: f64,
) -> Result<SpectralVariances, ResponseError> {
    let merged = [coherent.merged()];
    let (shape, speed) = (coherent.shape, coherent.speed);
    stationary_on(state, &merged, shape)?;
    // a white road takes the subtracted leading part (the lines' cross terms decay with the
    // coherence, as omega^-4 at least)
    let shaped = (!shape.is_white()).then_some((shape, speed));
    variances(state, &coherent.tracks, tolerance, shaped, Some(coherent))
}

/// Checks that every output of `state` has a stationary variance on `tracks` of a road of
/// shape `shape`: without a cut-off its road heights cancel within every track, and from
/// waviness 3 on it sees no road height at all (a height difference $r(t) - r(t - \tau)$ has
/// the PSD $|1 - e^{-{\rm i}\omega\tau}|^2G_d \sim \tau^2\omega^{2-w}$ as $\omega \to 0$).
///
/// # Errors
/// [`ResponseError::NonStationaryOutput`], [`ResponseError::NonStationaryOnWaviness`].
fn stationary_on(
    state: &StateSpace,
    tracks: &[Track],
    shape: RoadShape,
) -> Result<(), ResponseError> {
    if shape.cutoff() > 0.0 {
        return Ok(());
    }
    RoadHeights::new(state, tracks, 1.0)?;
    if shape.waviness() >= 3.0 {
        if let Some(o) = state
            .outputs
            .iter()
            .find(|o| o.road.iter().any(|&g| g != 0.0))
        {
            return Err(ResponseError::NonStationaryOnWaviness {
                name: o.name.to_string(),
                waviness: shape.waviness(),
            });
        }
    }
    Ok(())
}

fn variances(
    state: &StateSpace,
    tracks: &[Track],
    tolerance: f64,
    shape: Option<(RoadShape, f64)>,
    coherent: Option<&CoherentTracks>,
) -> Result<SpectralVariances, ResponseError> {
    let (w, outputs) = (state.a.nrows(), state.outputs.len());
    let mut leading = DMatrix::zeros(outputs, state.inputs());
    for (i, o) in state.outputs.iter().enumerate() {
        for j in 0..state.inputs() {
            leading[(i, j)] = o.row.dot(&state.b.column(j)) + o.road[j];
        }
    }
    // a frequency above the dynamics: the largest Gershgorin radius of A
    let omega_c = (0..w)
        .map(|i| (0..w).map(|j| state.a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let integrand = Integrand {
        state,
        tracks,
        leading,
        omega_c,
        shape,
        coherent,
        resolvent: Resolvent::new(state),
    };
    let mut evaluations = 0;
    let mut panels = Vec::new();
    let mut a = 0.0;
    let mut b = 1e-4 * omega_c;
    // a shaped road's integrand decays only as omega^-w beyond the dynamics (w down to 1):
    // its octaves go on to 1e8 omega_c, where the closed-form tail's next order is 1e-8 of it
    let top = if shape.is_some() { 1e8 } else { 1e6 } * omega_c;
    while a < top {
        panels.push(integrand.panel(a, b, &mut evaluations)?);
        a = b;
        b *= 2.0;
    }
    let closed = integrand.leading_integral_or_tail(a);
    let tail: Vec<f64> = match shape {
        // white: the remainder decays as omega^-3, a third of the last octave's beyond it
        None => panels
            .last()
            .map(|p| p.absolute.iter().map(|v| v / 3.0).collect())
            .unwrap_or_default(),
        // shaped: the oscillating cross terms beyond `a` (|int cos(omega D) omega^-w| <=
        // 2 a^-w / D), and omega_c / a of the closed tail for its next order (the dynamics lie
        // below omega_c, the largest Gershgorin radius of A)
        Some((s, speed)) => {
            let omega0 = 2.0 * std::f64::consts::PI * speed * 0.1;
            (0..outputs)
                .map(|i| {
                    let mut bound = 0.0;
                    for t in tracks {
                        for &(j, tj) in t {
                            for &(k, tk) in t {
                                let d = (tj - tk).abs();
                                if d > 0.0 {
                                    bound += (integrand.leading[(i, j)]
                                        * integrand.leading[(i, k)])
                                        .abs()
                                        * 2.0
                                        * a.powf(-s.waviness())
                                        / d;
                                }
                            }
                        }
                    }
                    bound * omega0.powf(s.waviness() - 2.0) + omega_c / a * closed[i].abs()
                })
                .collect()
        }
    };
    loop {
        let totals: Vec<f64> = (0..outputs)
            .map(|o| closed[o] + panels.iter().map(|p| p.values[o]).sum::<f64>())
            .collect();
        let errors: Vec<f64> = (0..outputs)
            .map(|o| tail[o] + panels.iter().map(|p| p.errors[o]).sum::<f64>())
            .collect();
        // the rounding floor of an output: the integral of |f| at double precision
        let floors: Vec<f64> = (0..outputs)
            .map(|o| 1e-14 * (closed[o].abs() + panels.iter().map(|p| p.absolute[o]).sum::<f64>()))
            .collect();
        // the head accelerations are one group (J1's): a component that is rounding next to
        // the others (pitch of a symmetric car on in-phase inputs) is held to the group's
        // variance, as the covariance's certificate holds it
        let comfort: f64 = (0..outputs)
            .filter(|&o| is_comfort(state.outputs[o].role))
            .map(|o| totals[o].abs())
            .sum();
        let allowed = |o: usize| {
            let scale = if is_comfort(state.outputs[o].role) {
                comfort
            } else {
                totals[o].abs()
            };
            tolerance * scale + floors[o]
        };
        if (0..outputs).all(|o| errors[o] <= allowed(o)) {
            let scale = 1.0 / std::f64::consts::PI;
            return Ok(SpectralVariances {
                variances: totals.iter().map(|v| v * scale).collect(),
                errors: errors.iter().map(|v| v * scale).collect(),
                evaluations,
            });
        }
        if panels.len() >= MAX_PANELS {
            let worst = (0..outputs)
                .map(|o| errors[o] / totals[o].abs().max(f64::MIN_POSITIVE))
                .fold(0.0, f64::max);
            return Err(ResponseError::Inaccurate {
                estimate: worst,
                tolerance,
            });
        }
        // bisect the panel that contributes most to the worst relative error
        let (index, _) = panels
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let share = (0..outputs)
                    .map(|o| p.errors[o] / allowed(o).max(f64::MIN_POSITIVE))
                    .fold(0.0, f64::max);
                (k, share)
            })
            .fold(
                (0, f64::NEG_INFINITY),
                |best, x| if x.1 > best.1 { x } else { best },
            );
        let p = panels.swap_remove(index);
        let mid = 0.5 * (p.a + p.b);
        panels.push(integrand.panel(p.a, mid, &mut evaluations)?);
        panels.push(integrand.panel(mid, p.b, &mut evaluations)?);
    }
}

/// The response of `vehicle` on `excitation` by the spectral route, every variance to
/// `tolerance` relative, on the excitation's road shape ([`RoadExcitation::shape`]): the
/// independent check of [`crate::evaluate`] on a white road, and the only route for a waviness
/// other than 2.
///
/// # Errors
/// As [`spectral_variances_on`] and [`StateSpace::new`]; [`ResponseError::Unstable`] or
/// [`ResponseError::StabilityUncertain`] (an unstable system has a finite but meaningless
/// integral): stability is certified by the modal certificate or the Schur form.
pub fn spectral_response<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    tolerance: f64,
) -> Result<RideResponse, ResponseError> {
    let system = vehicle.system();
    let state = StateSpace::new(&system, &vehicle.outputs())?;
    match crate::stability::modal_certificate(&system.mass, &system.damping, &system.stiffness) {
        crate::stability::Modal::Stable => {}
        crate::stability::Modal::Undamped { frequency } => {
            return Err(ResponseError::Unstable {
                eigenvalue: num_complex::Complex::new(0.0, frequency),
            })
        }
        crate::stability::Modal::Undecided => {
            crate::lyapunov::RealSchur::new(&state.a)?.check_stable()?;
        }
    }
    let contacts = vehicle.contacts();
    let tracks = excitation.tracks(&contacts);
    let shape = excitation.shape();
    let s = if let Some(c) = CoherentTracks::new(excitation, &contacts)? {
        spectral_variances_coherent(&state, &c, tolerance)?
    } else if shape.is_white() {
        spectral_variances(&state, &tracks, tolerance)?
    } else {
        spectral_variances_on(&state, &tracks, shape, excitation.speed(), tolerance)?
    };
    let names: Vec<&str> = contacts.iter().map(|c| c.wheel).collect();
    let mut r = RideResponse::from_variances(&state, &s.variances, &names, 1.0);
    r.check_finite()?;
    r.scale_rms(excitation.intensity().sqrt(), excitation.intensity());
    Ok(r)
}
