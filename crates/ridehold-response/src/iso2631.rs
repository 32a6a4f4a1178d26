//! Comfort as ISO 2631-1:1997 weighs it: the frequency weightings $W_k$ (vertical) and $W_d$
//! (horizontal) of Annex A as rational filters appended to the state, so that the weighted RMS
//! accelerations are exact covariances, with no frequency sampling.
//!
//! Each weighting is the product of four second-order sections (ISO 2631-1, Annex A, Table A.2;
//! the same parameters in ISO 8041),
//!
//! $$ W(s) = K\,\underbrace{\frac{s^2}{s^2 + \omega_1s/Q_1 + \omega_1^2}}_{\text{high pass}}\,
//!    \underbrace{\frac{\omega_2^2}{s^2 + \omega_2s/Q_2 + \omega_2^2}}_{\text{low pass}}\,
//!    \underbrace{\frac{1 + s/\omega_3}{1 + s/(Q_4\omega_4) + s^2/\omega_4^2}}_{\text{a-v transition}}\,
//!    \underbrace{\frac{s^2 + \omega_5s/Q_5 + \omega_5^2}{s^2 + \omega_6s/Q_6 + \omega_6^2}}_{\text{upward step}}, $$
//!
//! $\omega_i = 2\pi f_i$, with the band limits $f_1$ = 0.4 Hz, $f_2$ = 100 Hz and
//! $Q_1 = Q_2 = 1/\sqrt2$ (Butterworth), and
//!
//! | | $f_3$ | $f_4$ | $Q_4$ | $f_5$ | $Q_5$ | $f_6$ | $Q_6$ | $K$ |
//! |---|---|---|---|---|---|---|---|---|
//! | $W_k$ | 12.5 | 12.5 | 0.63 | 2.37 | 0.91 | 3.35 | 0.91 | 1 |
//! | $W_d$ | 2.0 | 2.0 | 0.63 | - | - | - | - | 1 |
//!
//! ($W_d$ has no upward step.) The low pass makes $W$ strictly proper, so the cascade has a
//! realisation $\dot x_f = A_fx_f + b_fu$, $y_w = c_f^Tx_f$ with no direct term: driven by an
//! acceleration $u = c^Tx$ of the vehicle's state, the augmented system
//! $\begin{bmatrix}A & 0\\ b_fc^T & A_f\end{bmatrix}$ is again linear with white inputs, and the
//! weighted variance is a Lyapunov solution. It is solved by Bartels-Stewart and certified by
//! the spectral route of the same augmented system (the two share nothing but the matrices),
//! which must agree to [`crate::lyapunov::CERTIFIED_TOLERANCE`].

use nalgebra::{DMatrix, DVector};
use num_complex::Complex;
use ridehold_vehicle::{Role, VehicleModel};
use serde::Serialize;

use crate::lyapunov::CERTIFIED_TOLERANCE;
use crate::{
    noise_term, spectral_variances, ResponseError, RideResponse, RoadExcitation, StateOutput,
    StateSpace,
};

/// One of ISO 2631-1's frequency weightings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[non_exhaustive]
pub enum Weighting {
    /// $W_k$: vertical acceleration (z axis), seated, standing or recumbent.
    Wk,
    /// $W_d$: horizontal acceleration (x and y axes).
    Wd,
}

/// A second-order section $(b_2s^2 + b_1s + b_0)/(s^2 + a_1s + a_0)$.
#[derive(Debug, Clone, Copy)]
struct Section {
    b: [f64; 3],
    a: [f64; 2],
}

impl Section {
    fn at(&self, s: Complex<f64>) -> Complex<f64> {
        (s * s * self.b[2] + s * self.b[1] + self.b[0]) / (s * s + s * self.a[1] + self.a[0])
    }
}

impl Weighting {
    /// The comfort axis (0 vertical, 1 fore-aft, 2 lateral) and the weighting of an output of
    /// role `role`; `None` for an output that is not a head acceleration.
    pub(crate) fn of_role(role: Role) -> Option<(usize, Weighting)> {
        match role {
            Role::ComfortVertical => Some((0, Weighting::Wk)),
            Role::ComfortForeAft => Some((1, Weighting::Wd)),
            Role::ComfortLateral => Some((2, Weighting::Wd)),
            _ => None,
        }
    }

    /// The poles of the weighting, those of its sections' denominators $s^2 + a_1s + a_0$ (the
    /// eigenvalues of [`Self::realisation`]'s block triangular $A_f$, in its state order).
    pub(crate) fn poles(self) -> Vec<Complex<f64>> {
        self.sections()
            .iter()
            .flat_map(|s| {
                let (a1, a0) = (s.a[1], s.a[0]);
                let d = Complex::new(a1 * a1 - 4.0 * a0, 0.0).sqrt();
                [(-a1 + d) * 0.5, (-a1 - d) * 0.5]
            })
            .collect()
    }

    /// The four (or three) sections of the weighting (module docs).
    fn sections(self) -> Vec<Section> {
        let w = |f: f64| 2.0 * std::f64::consts::PI * f;
        let q1 = std::f64::consts::FRAC_1_SQRT_2;
        let (w1, w2) = (w(0.4), w(100.0));
        let mut out = vec![
            Section {
                b: [0.0, 0.0, 1.0],
                a: [w1 * w1, w1 / q1],
            },
            Section {
                b: [w2 * w2, 0.0, 0.0],
                a: [w2 * w2, w2 / q1],
            },
        ];
        let (f3, f4, q4) = match self {
            Weighting::Wk => (12.5, 12.5, 0.63),
            Weighting::Wd => (2.0, 2.0, 0.63),
        };
        let (w3, w4) = (w(f3), w(f4));
        // (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2) = (w4^2/w3 s + w4^2) / (s^2 + w4/Q4 s + w4^2)
        out.push(Section {
            b: [w4 * w4, w4 * w4 / w3, 0.0],
            a: [w4 * w4, w4 / q4],
        });
        if self == Weighting::Wk {
            let (w5, q5, w6, q6) = (w(2.37), 0.91, w(3.35), 0.91);
            out.push(Section {
                b: [w5 * w5, w5 / q5, 1.0],
                a: [w6 * w6, w6 / q6],
            });
        }
        out
    }

    /// $W(i2\pi f)$ at frequency `f` \[Hz\] (the gain $K$ = 1 for both).
    pub fn response(self, f: f64) -> Complex<f64> {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        self.sections()
            .iter()
            .fold(Complex::new(1.0, 0.0), |acc, sec| acc * sec.at(s))
    }

    /// The magnitude $|W(i2\pi f)|$.
    pub fn magnitude(self, f: f64) -> f64 {
        self.response(f).norm()
    }

    /// A state-space realisation $(A_f, b_f, c_f)$ of the cascade, with no direct term: each
    /// section in controllable canonical form, in series (the low pass, strictly proper,
    /// removes the direct term of the product).
    pub fn realisation(self) -> (DMatrix<f64>, DVector<f64>, DVector<f64>) {
        let sections = self.sections();
        let n = 2 * sections.len();
        let mut a = DMatrix::zeros(n, n);
        let mut b = DVector::zeros(n);
        // the input of section k is the output of section k - 1: y_k = c_k x_k + d_k u_k
        // with, for (b2 s^2 + b1 s + b0)/(s^2 + a1 s + a0), x' = [[0, 1], [-a0, -a1]] x + [0; 1] u,
        // c = [b0 - b2 a0, b1 - b2 a1], d = b2
        let mut c_prev = DVector::<f64>::zeros(n); // the previous output as a row of the state
        let mut d_prev = 1.0; // ... and its direct term in the cascade's input
        for (k, sec) in sections.iter().enumerate() {
            let i = 2 * k;
            a[(i, i + 1)] = 1.0;
            a[(i + 1, i)] = -sec.a[0];
            a[(i + 1, i + 1)] = -sec.a[1];
            // u_k = c_prev^T x + d_prev u: enters row i + 1
            for j in 0..n {
                a[(i + 1, j)] += c_prev[j];
            }
            b[i + 1] += d_prev;
            let (b0, b1, b2) = (sec.b[0], sec.b[1], sec.b[2]);
            let mut c = c_prev.clone() * b2;
            c[i] += b0 - b2 * sec.a[0];
            c[i + 1] += b1 - b2 * sec.a[1];
            d_prev *= b2;
            c_prev = c;
        }
        debug_assert!(
            d_prev == 0.0,
            "the low pass makes the cascade strictly proper"
        );
        (a, b, c_prev)
    }
}

/// ISO 2631-1's likely reaction to a vibration total value in public transport (Annex C.2.3):
/// the bands that contain `total` \[m/s$^2$\], which overlap ("a little uncomfortable / fairly
/// uncomfortable" for 0.55 m/s$^2$).
pub fn comfort_reaction(total: f64) -> String {
    let mut out = String::with_capacity(REACTION_CAPACITY);
    write_comfort_reaction(total, &mut out);
    out
}

/// The longest reaction [`comfort_reaction`] writes (two overlapping bands) fits this.
const REACTION_CAPACITY: usize = 64;

/// [`comfort_reaction`] written into `out` (cleared first): no allocation when `out` has the
/// capacity of [`REACTION_CAPACITY`].
fn write_comfort_reaction(total: f64, out: &mut String) {
    const BANDS: [(f64, f64, &str); 6] = [
        (0.0, 0.315, "not uncomfortable"),
        (0.315, 0.63, "a little uncomfortable"),
        (0.5, 1.0, "fairly uncomfortable"),
        (0.8, 1.6, "uncomfortable"),
        (1.25, 2.5, "very uncomfortable"),
        (2.0, f64::INFINITY, "extremely uncomfortable"),
    ];
    out.clear();
    for (_, _, name) in BANDS
        .iter()
        .filter(|(lo, hi, _)| total >= *lo && (total < *hi || hi.is_infinite()))
    {
        if !out.is_empty() {
            out.push_str(" / ");
        }
        out.push_str(name);
    }
}

/// The ISO 2631-1 weighted RMS accelerations at the driver's head [m/s$^2$].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Iso2631 {
    /// $W_k$ on the vertical acceleration at the head.
    pub vertical: f64,
    /// $W_d$ on the fore-aft acceleration $h\ddot\theta$ (0 without pitch).
    pub fore_aft: f64,
    /// $W_d$ on the lateral acceleration $h\ddot\phi$ (0 without roll).
    pub lateral: f64,
    /// The vibration total value $\sqrt{a_x^2 + a_y^2 + a_z^2}$ (Eq. 9, multiplying factors 1
    /// for seated comfort).
    pub total: f64,
    /// The likely reaction of ISO 2631-1 Annex C ([`comfort_reaction`]).
    pub comfort: String,
}

impl Iso2631 {
    /// The weighted values from the axes' RMS values (vertical, fore-aft, lateral)
    /// [m/s$^2$]: their vibration total value and its likely reaction.
    pub(crate) fn from_rms([vertical, fore_aft, lateral]: [f64; 3]) -> Self {
        let total = (vertical * vertical + fore_aft * fore_aft + lateral * lateral).sqrt();
        Iso2631 {
            vertical,
            fore_aft,
            lateral,
            total,
            comfort: comfort_reaction(total),
        }
    }

    /// [`Self::from_rms`] into this value, its reaction's text rewritten in place (no
    /// allocation: the text keeps its capacity).
    pub(crate) fn set_from_rms(&mut self, [vertical, fore_aft, lateral]: [f64; 3]) {
        self.total = (vertical * vertical + fore_aft * fore_aft + lateral * lateral).sqrt();
        (self.vertical, self.fore_aft, self.lateral) = (vertical, fore_aft, lateral);
        write_comfort_reaction(self.total, &mut self.comfort);
    }
}

/// The weighted variance of the acceleration `row` (a row of `state`) under `weighting`, at
/// unit intensity, by two routes: the augmented Lyapunov equation by Bartels-Stewart, and the
/// spectral route of the same augmented system (the caller certifies their agreement).
fn weighted_variance(
    state: &StateSpace,
    row: &DVector<f64>,
    weighting: Weighting,
    tracks: &[crate::Track],
) -> Result<(f64, f64), ResponseError> {
    let (augmented, q) = augmented(state, row, weighting, tracks)?;
    // stability: the plant's is certified by the unweighted evaluation, the filters' poles are
    // fixed in the left half-plane, and the augmented matrix is block triangular
    let p = crate::lyapunov::RealSchur::new(&augmented.a)?.solve_stable(&q)?;
    let c = &augmented.outputs[0].row;
    let variance = (c.transpose() * &p * c)[(0, 0)];
    // the certificate: the spectral route of the augmented system
    let spectral = spectral_variances(&augmented, tracks, 1e-10)?.variances[0];
    if !(variance.is_finite() && spectral.is_finite()) {
        return Err(ResponseError::NotFinite {
            quantity: "a weighted variance",
        });
    }
    Ok((variance.max(0.0), spectral.max(0.0)))
}

/// The plant `state` with the weighting's filter on the acceleration `row` appended, its one
/// output the weighted acceleration, and the noise term of the white road on `tracks` at unit
/// intensity.
fn augmented(
    state: &StateSpace,
    row: &DVector<f64>,
    weighting: Weighting,
    tracks: &[crate::Track],
) -> Result<(StateSpace, DMatrix<f64>), ResponseError> {
    let (af, bf, cf) = weighting.realisation();
    let (n, nf, m) = (state.a.nrows(), af.nrows(), state.inputs());
    let w = n + nf;
    let mut a = DMatrix::<f64>::zeros(w, w);
    a.view_mut((0, 0), (n, n)).copy_from(&state.a);
    a.view_mut((n, n), (nf, nf)).copy_from(&af);
    a.view_mut((n, 0), (nf, n))
        .copy_from(&(&bf * row.transpose()));
    let mut b = DMatrix::<f64>::zeros(w, m);
    b.view_mut((0, 0), (n, m)).copy_from(&state.b);
    let mut c = DVector::<f64>::zeros(w);
    c.rows_mut(n, nf).copy_from(&cf);
    let q = noise_term(&a, &b, 1.0, tracks)?;
    let augmented = StateSpace {
        a,
        b,
        mass: state.mass.clone(),
        f: state.f.clone(),
        h: state.h.clone(),
        static_response: state.static_response.clone(),
        force_input: state.force_input.clone(),
        outputs: vec![StateOutput {
            name: "weighted",
            role: Role::ComfortVertical,
            row: c,
            road: DVector::zeros(m),
            road_scale: DVector::zeros(m),
        }],
    };
    Ok((augmented, q))
}

/// The ISO 2631-1 weighted comfort of `vehicle` on `excitation`: $W_k$ on the vertical
/// acceleration at the head, $W_d$ on the fore-aft and lateral ones from pitch and roll, their
/// vibration total value and the likely reaction. An axis the model does not have is 0.
///
/// ```
/// use ridehold_response::{iso2631, Correlation, RoadExcitation};
/// use ridehold_road::{Iso8608Class, Road};
/// use ridehold_vehicle::thesis;
///
/// let car = thesis::table_5_2_road_holding()?;
/// let road = RoadExcitation::new(Road::from_class(Iso8608Class::B), 25.0, Correlation::Delayed)?;
/// let w = iso2631(&car, &road)?;
/// assert!(w.vertical > 0.0 && w.fore_aft > 0.0 && w.lateral == 0.0);
/// assert!((w.total - w.vertical.hypot(w.fore_aft)).abs() < 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// The errors of [`StateSpace::new`] and the Lyapunov solve; [`ResponseError::Inaccurate`]
/// when the covariance and the spectral route disagree beyond the certified tolerance.
pub fn iso2631<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
) -> Result<Iso2631, ResponseError> {
    if !excitation.has_shaping_filter() {
        return crate::SpectralEngine::new(vehicle, excitation, &[], true)?
            .response(&[])?
            .iso2631
            .ok_or(ResponseError::NotWeighted);
    }
    if !excitation.coherence().is_independent() {
        return crate::Composed::new(vehicle, excitation, &[], true)?
            .response(&[])?
            .iso2631
            .ok_or(ResponseError::NotWeighted);
    }
    if !excitation.shape().is_white() {
        return iso2631_shaped(vehicle, excitation);
    }
    let state = StateSpace::new(&vehicle.system(), &vehicle.outputs())?;
    let tracks = excitation.tracks(&vehicle.contacts());
    // the unweighted route certifies stability and the outputs first
    let unweighted = crate::evaluate(vehicle, excitation)?;
    let q = excitation.intensity();
    // an axis whose unweighted variance is rounding (pitch on a symmetric car in phase) is 0:
    // its weighted integrand would be pure rounding noise
    let unexcited = |rms: f64| rms * rms <= 1e-20 * unweighted.j1 * unweighted.j1;
    let mut axes = [0.0f64; 3];
    let mut other = [0.0f64; 3];
    for out in &state.outputs {
        let (axis, weighting, rms) = match out.role {
            Role::ComfortVertical => (0, Weighting::Wk, unweighted.vertical_acceleration_rms),
            Role::ComfortForeAft => (1, Weighting::Wd, unweighted.fore_aft_acceleration_rms),
            Role::ComfortLateral => (2, Weighting::Wd, unweighted.lateral_acceleration_rms),
            _ => continue,
        };
        if out.row.iter().all(|&v| v == 0.0) || unexcited(rms) {
            continue;
        }
        let (covariance, spectral) = weighted_variance(&state, &out.row, weighting, &tracks)?;
        axes[axis] += covariance;
        other[axis] += spectral;
    }
    // the certificate: each axis to the certified tolerance of itself, or, for an axis that is
    // nearly unexcited (pitch on a car whose axles balance in phase), to 1e-13 of the total
    // (its digits below that are rounding in a solution of the total's scale)
    let total_variance: f64 = axes.iter().sum();
    for (a, b) in axes.iter().zip(&other) {
        let allowed = CERTIFIED_TOLERANCE * a.max(*b) + 1e-13 * total_variance;
        if (a - b).abs() > allowed {
            return Err(ResponseError::Inaccurate {
                estimate: (a - b).abs() / a.max(*b).max(f64::MIN_POSITIVE),
                tolerance: CERTIFIED_TOLERANCE,
            });
        }
    }
    Ok(Iso2631::from_rms(axes.map(|v| (q.sqrt()) * v.sqrt())))
}

/// [`iso2631`] on a road beyond the white velocity: the spectral route of each augmented
/// system on the road's shape (error control to $10^{-10}$), and for waviness 2 with a cut-off
/// also the composed engine's exact covariance, which must agree to the certified tolerance.
fn iso2631_shaped<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
) -> Result<Iso2631, ResponseError> {
    let shape = excitation.shape();
    // stability and the plant's outputs, by the route the road needs
    crate::evaluate(vehicle, excitation)?;
    let state = StateSpace::new(&vehicle.system(), &vehicle.outputs())?;
    let tracks = excitation.tracks(&vehicle.contacts());
    let mut axes = [0.0f64; 3];
    for out in &state.outputs {
        let Some((axis, weighting)) = Weighting::of_role(out.role) else {
            continue;
        };
        if out.row.iter().all(|&v| v == 0.0) {
            continue;
        }
        let (aug, _) = augmented(&state, &out.row, weighting, &tracks)?;
        let s = crate::spectral_variances_on(&aug, &tracks, shape, excitation.speed(), 1e-10)?;
        axes[axis] += s.variances[0].max(0.0);
    }
    let q = excitation.intensity();
    let weighted = Iso2631::from_rms(axes.map(|v| (q * v).sqrt()));
    let total = weighted.total;
    if shape.is_rational() {
        let exact = crate::Composed::new(vehicle, excitation, &[], true)?
            .response(&[])?
            .iso2631
            .ok_or(ResponseError::NotWeighted)?;
        let estimate = (exact.total - total).abs() / exact.total.max(f64::MIN_POSITIVE);
        if estimate > CERTIFIED_TOLERANCE {
            return Err(ResponseError::Inaccurate {
                estimate,
                tolerance: CERTIFIED_TOLERANCE,
            });
        }
    }
    Ok(weighted)
}

/// The response of `vehicle` on `excitation` with the ISO 2631-1 weighted values
/// ([`RideResponse::iso2631`]): by the composed engine for waviness 2 (white or with a
/// cut-off, certified by its dual), by the spectral route otherwise.
///
/// # Errors
/// The errors of [`crate::evaluate`], [`crate::Composed`] and [`iso2631`].
pub fn evaluate_weighted<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
) -> Result<RideResponse, ResponseError> {
    if !excitation.has_shaping_filter() {
        // the isotropic coherence or a waviness other than 2: the spectral engine, weighted
        crate::SpectralEngine::new(vehicle, excitation, &[], true)?.response(&[])
    } else if !excitation.coherence().is_independent() {
        // the rational coherence: the composed state, certified by its dual
        crate::Composed::new(vehicle, excitation, &[], true)?.response(&[])
    } else if excitation.shape().is_rational() {
        let r = crate::Composed::new(vehicle, excitation, &[], true)?.response(&[])?;
        if excitation.shape().is_white() {
            // the plant's outputs by the second-order solver: their own accuracy where their
            // variances cancel; the weighted values share their covariance
            if let crate::output_check::Checked::Replaced(_, gap) =
                crate::output_check::certified_outputs(vehicle, excitation, r.clone())?
            {
                return Err(ResponseError::Inaccurate {
                    estimate: gap,
                    tolerance: CERTIFIED_TOLERANCE,
                });
            }
        }
        Ok(r)
    } else {
        let mut r = crate::evaluate(vehicle, excitation)?;
        r.iso2631 = Some(iso2631(vehicle, excitation)?);
        Ok(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ISO 2631-1:1997 Table 3 (weighting factors to three significant digits, at the nominal
    /// one-third-octave frequencies), the values quoted in issue 12: Wk = 0.482 at 1 Hz, 0.967
    /// at 4 Hz and 1.036 at 8 Hz; Wd = 1.011 at 1 Hz and 0.512 at 4 Hz. The filters' magnitudes
    /// round to the printed digits, so they agree to half a unit of the last one.
    #[test]
    fn magnitudes_match_the_standards_table() {
        let table = [
            (Weighting::Wk, 1.0, 0.482),
            (Weighting::Wk, 4.0, 0.967),
            (Weighting::Wk, 8.0, 1.036),
            (Weighting::Wd, 1.0, 1.011),
            (Weighting::Wd, 4.0, 0.512),
        ];
        for (w, f, printed) in table {
            let got = w.magnitude(f);
            assert!(
                (got - printed).abs() <= 5e-4,
                "{w:?} at {f} Hz: {got} vs {printed}"
            );
        }
        // the band limits: -3 dB at 0.4 Hz and 100 Hz relative to the Butterworth sections alone
        let s = |f: f64| {
            Weighting::Wd.sections()[0]
                .at(Complex::new(0.0, 2.0 * std::f64::consts::PI * f))
                .norm()
        };
        assert!((s(0.4) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-14);
    }

    /// The state-space realisation has the transfer function of the sections, to rounding.
    #[test]
    fn realisation_matches_the_transfer_function() {
        for w in [Weighting::Wk, Weighting::Wd] {
            let (a, b, c) = w.realisation();
            let n = a.nrows();
            for f in [0.1, 0.4, 1.0, 3.0, 12.5, 80.0, 300.0] {
                let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
                let mut m: DMatrix<Complex<f64>> = a.map(|v| Complex::new(-v, 0.0));
                for k in 0..n {
                    m[(k, k)] += s;
                }
                let x = m.lu().solve(&b.map(|v| Complex::new(v, 0.0))).unwrap();
                let h: Complex<f64> = c.iter().zip(x.iter()).map(|(c, x)| x * *c).sum();
                let want = w.response(f);
                assert!((h - want).norm() <= 1e-10 * want.norm(), "{w:?} at {f} Hz");
            }
        }
    }

    #[test]
    fn comfort_bands_overlap_as_annex_c_prints_them() {
        assert_eq!(comfort_reaction(0.2), "not uncomfortable");
        assert_eq!(
            comfort_reaction(0.55),
            "a little uncomfortable / fairly uncomfortable"
        );
        assert_eq!(
            comfort_reaction(0.9),
            "fairly uncomfortable / uncomfortable"
        );
        assert_eq!(comfort_reaction(3.0), "extremely uncomfortable");
    }
}
