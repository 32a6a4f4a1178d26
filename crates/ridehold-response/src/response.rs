//! Stationary covariance and the comfort and road-holding indices of a vehicle on a road.

use nalgebra::DMatrix;
use num_complex::Complex;
use ridehold_vehicle::{Role, VehicleModel};
use serde::Serialize;

use crate::input::{noise_term, RoadExcitation};
use crate::linalg::positive_definite_in_place;
#[cfg(feature = "direct")]
use crate::lyapunov::direct;
use crate::lyapunov::{bartels_stewart, second_order, RealSchur};
use crate::stability::{modal_certificate, Modal};
use crate::{Evaluator, ResponseError, RoadHeights, StateSpace};

/// Which Lyapunov solver to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Solver {
    /// [`second_order`]: the reduced $n^2$ system, with a positive-definiteness certificate of
    /// stability and an eigenvalue check when the certificate does not apply. The default.
    #[default]
    SecondOrder,
    /// [`bartels_stewart`] on nalgebra's real Schur form.
    BartelsStewart,
    /// The thesis's direct method, [`crate::lyapunov::direct`], with faer's LU (feature
    /// `direct`, on by default).
    #[cfg(feature = "direct")]
    Direct,
}

/// The stationary state covariance $P = \mathbb{E}\{xx^T\}$ of `state` under the noise term `q`.
///
/// # Errors
/// [`ResponseError::Unstable`] with the offending eigenvalue when $A$ is not asymptotically
/// stable: there is then no stationary covariance. Never a NaN.
pub fn stationary_covariance(
    state: &StateSpace,
    q: &DMatrix<f64>,
    solver: Solver,
) -> Result<DMatrix<f64>, ResponseError> {
    match solver {
        Solver::BartelsStewart => bartels_stewart(&state.a, q),
        #[cfg(feature = "direct")]
        Solver::Direct => direct(&state.a, q),
        Solver::SecondOrder => {
            let w = state.a.nrows();
            let solved = second_order(&state.f, &state.h, q);
            certify_stable(
                solved.as_ref().map(|p| p.as_slice()).map_err(Clone::clone),
                w,
                &mut vec![0.0; w * w],
                || state.a.clone(),
                || {
                    (
                        state.mass.clone(),
                        &state.mass * &state.h,
                        &state.mass * &state.f,
                    )
                },
            )?;
            solved
        }
    }
}

/// Stability after a second-order solve (which does not test it), from its `solution` ($P$,
/// symmetric $w\times w$), the `state_matrix` and the `mechanical` matrices $(M, C, K)$, both
/// built only when needed:
///
/// - the certificate: $Q \succeq 0$ and a positive-definite solution of the uniquely solvable
///   equation imply $\mathrm{Re}\,\lambda < 0$ for every eigenvalue (Lyapunov's theorem; the
///   imaginary axis is excluded by uniqueness), checked by the pivots of an $LDL^T$ factor
///   in `chol` ([`crate::linalg::positive_definite_in_place`]);
/// - when some mode is not excited (in-phase inputs on a symmetric car) $P$ is only
///   semi-definite, and a singular reduced system means an eigenvalue pair on the imaginary
///   axis or worse: then the mode-wise damping certificate decides (`stability.rs`: exact for
///   nearly undamped modes, and it names an undamped one), and where it does not apply (a
///   negative damper) the eigenvalues of $A$ do ([`ResponseError::Unstable`],
///   [`ResponseError::StabilityUncertain`]).
pub(crate) fn certify_stable(
    solution: Result<&[f64], ResponseError>,
    w: usize,
    chol: &mut [f64],
    state_matrix: impl Fn() -> DMatrix<f64>,
    mechanical: impl Fn() -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>),
) -> Result<(), ResponseError> {
    let decide = || -> Result<(), ResponseError> {
        let (m, c, k) = mechanical();
        match modal_certificate(&m, &c, &k) {
            Modal::Stable => Ok(()),
            Modal::Undamped { frequency } => Err(ResponseError::Unstable {
                eigenvalue: Complex::new(0.0, frequency),
            }),
            Modal::Undecided => RealSchur::new(&state_matrix())?.check_stable(),
        }
    };
    match solution {
        Ok(p) => {
            chol[..w * w].copy_from_slice(&p[..w * w]);
            if !positive_definite_in_place(chol, w) {
                decide()?;
            }
            Ok(())
        }
        Err(ResponseError::Singular) => {
            decide()?;
            Err(ResponseError::Singular)
        }
        Err(e) => Err(e),
    }
}

/// RMS response of one wheel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelResponse {
    /// The wheel's name (`front`, `left`, ...).
    pub wheel: String,
    /// RMS dynamic tyre load $\sigma_{k_t(r - z_u)}$ \[N\] (Eqs. 3.7, 4.6, 5.7).
    pub tyre_load_rms: f64,
    /// RMS suspension deflection (working space) \[m\].
    pub suspension_deflection_rms: f64,
}

impl WheelResponse {
    /// The probability that the tyre leaves the road, $P(F_d < -F_s) = \Phi(-F_s/\sigma)
    /// = \tfrac12\,\mathrm{erfc}\big(F_s/(\sqrt2\,\sigma)\big)$, for a Gaussian dynamic tyre
    /// load of RMS $\sigma$ = [`Self::tyre_load_rms`] on the static load $F_s$ = `static_load`
    /// \[N\] ([`ridehold_vehicle::VehicleModel::static_wheel_loads`]); 0 without a dynamic load.
    ///
    /// ```
    /// use ridehold_response::WheelResponse;
    ///
    /// let w = WheelResponse { wheel: "front".into(), tyre_load_rms: 1000.0, suspension_deflection_rms: 0.01 };
    /// // a ratio of 1/3: three sigma, 0.135 % of the time
    /// assert!((w.lift_off_probability(3000.0) - 1.349_898_031_630_094_6e-3).abs() < 1e-15);
    /// ```
    pub fn lift_off_probability(&self, static_load: f64) -> f64 {
        if self.tyre_load_rms > 0.0 {
            0.5 * libm::erfc(static_load / (std::f64::consts::SQRT_2 * self.tyre_load_rms))
        } else {
            0.0
        }
    }
}

/// The stationary RMS response of a vehicle on a random road.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RideResponse {
    /// Comfort index $J_1 = \sqrt{\sigma^2_{\ddot z_s} + \sigma^2_{l\ddot\theta}}$ [m/s$^2$]
    /// (Eqs. 3.6, 4.7, 5.6).
    pub j1: f64,
    /// Road-holding index $J_2 = \sum_i \sigma_{F_{t,i}}$ \[N\] (Eqs. 3.7, 4.8, 5.7).
    pub j2: f64,
    /// RMS vertical acceleration at the head $\sigma_{\ddot z_s}$ [m/s$^2$].
    pub vertical_acceleration_rms: f64,
    /// RMS horizontal acceleration at the head from body rotation,
    /// $\sqrt{\sigma^2_{l\ddot\theta} + \sigma^2_{l\ddot\phi}}$ [m/s$^2$]; zero for the quarter
    /// car.
    pub angular_acceleration_rms: f64,
    /// Its fore-aft part from pitch, $\sigma_{l\ddot\theta}$ [m/s$^2$] (zero without pitch).
    pub fore_aft_acceleration_rms: f64,
    /// Its lateral part from roll, $\sigma_{l\ddot\phi}$ [m/s$^2$] (zero without roll).
    pub lateral_acceleration_rms: f64,
    /// Per-wheel tyre loads and working spaces.
    pub wheels: Vec<WheelResponse>,
    /// White-noise intensity $q$ of each wheel's road velocity [m$^2$/s].
    pub intensity: f64,
    /// The ISO 2631-1 weighted values, when the engine that computed the response had the
    /// weighting filters ([`crate::Composed`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iso2631: Option<crate::Iso2631>,
}

impl RideResponse {
    /// Assembles the indices from the state covariance `p` and the road-height terms
    /// `heights` at the same intensity (which add the warp of a statically indeterminate
    /// support, [`RoadHeights`]).
    pub fn from_covariance(
        state: &StateSpace,
        p: &DMatrix<f64>,
        heights: &RoadHeights,
        wheel_names: &[&str],
        intensity: f64,
    ) -> Self {
        let variances: Vec<f64> = state
            .outputs
            .iter()
            .map(|o| heights.variance(p, o))
            .collect();
        Self::from_variances(state, &variances, wheel_names, intensity)
    }

    /// Assembles the indices from the variance of each output of `state` (in order).
    pub fn from_variances(
        state: &StateSpace,
        variances: &[f64],
        wheel_names: &[&str],
        intensity: f64,
    ) -> Self {
        Self::assemble(
            state.outputs.iter().map(|o| o.role),
            variances,
            wheel_names,
            intensity,
        )
    }

    /// The RMS values as one list: $J_1$, $J_2$, the four head accelerations, then each
    /// wheel's tyre load and deflection (the fields [`Self::with_values`] reads back).
    pub(crate) fn values(&self) -> Vec<f64> {
        self.rms_values().collect()
    }

    /// [`Self::values`] without allocating.
    fn rms_values(&self) -> impl Iterator<Item = f64> + '_ {
        [
            self.j1,
            self.j2,
            self.vertical_acceleration_rms,
            self.angular_acceleration_rms,
            self.fore_aft_acceleration_rms,
            self.lateral_acceleration_rms,
        ]
        .into_iter()
        .chain(
            self.wheels
                .iter()
                .flat_map(|w| [w.tyre_load_rms, w.suspension_deflection_rms]),
        )
    }

    /// This response's wheels and intensity with the RMS values `v` ([`Self::values`]' order);
    /// the weighted values are left out.
    pub(crate) fn with_values(&self, v: &[f64]) -> RideResponse {
        RideResponse {
            j1: v[0],
            j2: v[1],
            vertical_acceleration_rms: v[2],
            angular_acceleration_rms: v[3],
            fore_aft_acceleration_rms: v[4],
            lateral_acceleration_rms: v[5],
            wheels: self
                .wheels
                .iter()
                .zip(v[6..].chunks(2))
                .map(|(w, p)| WheelResponse {
                    wheel: w.wheel.clone(),
                    tyre_load_rms: p[0],
                    suspension_deflection_rms: p[1],
                })
                .collect(),
            intensity: self.intensity,
            iso2631: None,
        }
    }

    /// `Ok` when every value is finite.
    ///
    /// # Errors
    /// [`ResponseError::NotFinite`] naming the output variances otherwise.
    pub(crate) fn check_finite(&self) -> Result<(), ResponseError> {
        let finite = self.rms_values().all(f64::is_finite);
        if finite {
            Ok(())
        } else {
            Err(ResponseError::NotFinite {
                quantity: "an output variance",
            })
        }
    }

    /// Multiplies every RMS value by `factor` (the response to a road of `intensity`, from the
    /// response to a unit intensity with `factor` $= \sqrt{q}$: every RMS value is
    /// proportional to $\sqrt q$).
    pub(crate) fn scale_rms(&mut self, factor: f64, intensity: f64) {
        self.j1 *= factor;
        self.j2 *= factor;
        self.vertical_acceleration_rms *= factor;
        self.angular_acceleration_rms *= factor;
        self.fore_aft_acceleration_rms *= factor;
        self.lateral_acceleration_rms *= factor;
        for w in &mut self.wheels {
            w.tyre_load_rms *= factor;
            w.suspension_deflection_rms *= factor;
        }
        self.intensity = intensity;
    }

    /// A response of no wheels and zero values, to be written into
    /// (the `response_into` methods assemble it on their first use).
    pub(crate) fn empty() -> Self {
        RideResponse {
            j1: 0.0,
            j2: 0.0,
            vertical_acceleration_rms: 0.0,
            angular_acceleration_rms: 0.0,
            fore_aft_acceleration_rms: 0.0,
            lateral_acceleration_rms: 0.0,
            wheels: Vec::new(),
            intensity: 0.0,
            iso2631: None,
        }
    }

    /// Makes this response equal to `other`, in place when both have the same wheels and
    /// weighted values (no allocation), else by a clone.
    pub(crate) fn copy_values_from(&mut self, other: &RideResponse) {
        let same_wheels = self.wheels.len() == other.wheels.len()
            && self
                .wheels
                .iter()
                .zip(&other.wheels)
                .all(|(a, b)| a.wheel == b.wheel);
        if !same_wheels {
            *self = other.clone();
            return;
        }
        self.j1 = other.j1;
        self.j2 = other.j2;
        self.vertical_acceleration_rms = other.vertical_acceleration_rms;
        self.angular_acceleration_rms = other.angular_acceleration_rms;
        self.fore_aft_acceleration_rms = other.fore_aft_acceleration_rms;
        self.lateral_acceleration_rms = other.lateral_acceleration_rms;
        self.intensity = other.intensity;
        for (a, b) in self.wheels.iter_mut().zip(&other.wheels) {
            a.tyre_load_rms = b.tyre_load_rms;
            a.suspension_deflection_rms = b.suspension_deflection_rms;
        }
        match (&mut self.iso2631, &other.iso2631) {
            (Some(a), Some(b)) => {
                (a.vertical, a.fore_aft, a.lateral, a.total) =
                    (b.vertical, b.fore_aft, b.lateral, b.total);
                a.comfort.clear();
                a.comfort.push_str(&b.comfort);
            }
            (a, b) => a.clone_from(b),
        }
    }

    /// Assembles the indices from the roles of the outputs and their variances.
    pub(crate) fn assemble(
        roles: impl Iterator<Item = Role>,
        variances: &[f64],
        wheel_names: &[&str],
        intensity: f64,
    ) -> Self {
        let mut r = RideResponse {
            wheels: wheel_names
                .iter()
                .map(|w| WheelResponse {
                    wheel: (*w).to_string(),
                    tyre_load_rms: 0.0,
                    suspension_deflection_rms: 0.0,
                })
                .collect(),
            ..RideResponse::empty()
        };
        r.reassemble(roles, variances, intensity);
        r
    }

    /// [`Self::assemble`] again into this response, for the same outputs and wheels (its
    /// wheels' names kept): no allocation, for the gradient's weights at every evaluation.
    pub(crate) fn reassemble(
        &mut self,
        roles: impl Iterator<Item = Role>,
        variances: &[f64],
        intensity: f64,
    ) {
        let mut vertical = 0.0;
        let mut fore_aft = 0.0;
        let mut lateral = 0.0;
        let wheels = &mut self.wheels;
        for w in wheels.iter_mut() {
            w.tyre_load_rms = 0.0;
            w.suspension_deflection_rms = 0.0;
        }
        for (role, &v) in roles.zip(variances) {
            // rounding may leave a zero variance slightly negative; NaN stays NaN (callers check)
            let var = if v < 0.0 { 0.0 } else { v };
            match role {
                Role::ComfortVertical => vertical += var,
                Role::ComfortForeAft => fore_aft += var,
                Role::ComfortLateral => lateral += var,
                Role::TyreLoad(i) => {
                    if let Some(w) = wheels.get_mut(i) {
                        w.tyre_load_rms = var.sqrt();
                    }
                }
                Role::SuspensionDeflection(i) => {
                    if let Some(w) = wheels.get_mut(i) {
                        w.suspension_deflection_rms = var.sqrt();
                    }
                }
                _ => {}
            }
        }
        self.j1 = (vertical + fore_aft + lateral).sqrt();
        self.j2 = wheels.iter().map(|w| w.tyre_load_rms).sum();
        self.vertical_acceleration_rms = vertical.sqrt();
        self.angular_acceleration_rms = (fore_aft + lateral).sqrt();
        self.fore_aft_acceleration_rms = fore_aft.sqrt();
        self.lateral_acceleration_rms = lateral.sqrt();
        self.intensity = intensity;
        self.iso2631 = None;
    }
}

/// The state space, noise term and covariance of a vehicle on a road, kept for inspection.
#[derive(Debug, Clone)]
pub struct Covariance {
    /// The state space.
    pub state: StateSpace,
    /// The noise term $Q$.
    pub noise: DMatrix<f64>,
    /// The stationary covariance $P$.
    pub p: DMatrix<f64>,
    /// The road-height terms of outputs that see the road (the full car's warp).
    pub heights: RoadHeights,
}

/// Computes the stationary covariance of `vehicle` on `excitation` with `solver`.
///
/// # Errors
/// See [`stationary_covariance`] and [`StateSpace::new`].
pub fn covariance<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    solver: Solver,
) -> Result<Covariance, ResponseError> {
    let state = StateSpace::new(&vehicle.system(), &vehicle.outputs())?;
    let tracks = excitation.independent_tracks(&vehicle.contacts(), "the covariance route")?;
    let heights = RoadHeights::new(&state, &tracks, excitation.intensity())?;
    let noise = noise_term(&state.a, &state.b, excitation.intensity(), &tracks)?;
    let p = stationary_covariance(&state, &noise, solver)?;
    Ok(Covariance {
        state,
        noise,
        p,
        heights,
    })
}

/// $J_1$, $J_2$ and the per-wheel RMS values of `vehicle` on `excitation`.
///
/// ```
/// use ridehold_response::{evaluate, Correlation, RoadExcitation};
/// use ridehold_road::{Iso8608Class, Road};
/// use ridehold_vehicle::{QuarterCar, QuarterCarParameters};
///
/// let car = QuarterCar::new(QuarterCarParameters {
///     sprung_mass: 250.0, unsprung_mass: 35.0, tyre_stiffness: 150e3,
///     spring_stiffness: 16e3, damping: 1200.0,
/// })?;
/// let road = RoadExcitation::new(Road::from_class(Iso8608Class::C), 25.0, Correlation::Uncorrelated)?;
/// let r = evaluate(&car, &road)?;
/// // Eq. (3.16): J1^2 = q (k_s^2 (m_s + m_u) + c_s^2 k_t) / (2 c_s m_s^2)
/// let q = road.intensity();
/// let j1 = (q * (16e3f64.powi(2) * 285.0 + 1200f64.powi(2) * 150e3) / (2.0 * 1200.0 * 250f64.powi(2))).sqrt();
/// assert!((r.j1 - j1).abs() < 1e-12 * j1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// See [`covariance`].
pub fn evaluate<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
) -> Result<RideResponse, ResponseError> {
    evaluate_with(vehicle, excitation, Solver::default())
}

/// [`evaluate`] with a chosen solver (on a road beyond the white velocity the solver is the
/// composed engine's or the spectral route's, whatever `solver` says).
///
/// # Errors
/// See [`covariance`].
pub fn evaluate_with<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    solver: Solver,
) -> Result<RideResponse, ResponseError> {
    let shape = excitation.shape();
    if !shape.is_white() || !excitation.coherence().is_independent() {
        // beyond the white velocity of independent tracks: a cut-off on waviness 2 and the
        // rational coherence are exact in the composed state, any other waviness and the
        // isotropic coherence go through the spectral route
        return if excitation.has_shaping_filter() {
            crate::Composed::new(vehicle, excitation, &[], false)?.response(&[])
        } else {
            crate::spectral_response(vehicle, excitation, crate::SPECTRAL_TOLERANCE)
        };
    }
    if solver == Solver::SecondOrder {
        let r = Evaluator::new(vehicle, excitation, &[])?.response(&[])?;
        // the outputs' own accuracy, where their variances cancel (`output_check`)
        return match crate::output_check::certified_outputs(vehicle, excitation, r)? {
            crate::output_check::Checked::Primary(r)
            | crate::output_check::Checked::Replaced(r, _) => Ok(r),
        };
    }
    let contacts = vehicle.contacts();
    let state = StateSpace::new(&vehicle.system(), &vehicle.outputs())?;
    let tracks = excitation.tracks(&contacts);
    // Solved for a unit intensity and scaled by sqrt(q): no overflow for extreme road levels.
    let heights = RoadHeights::new(&state, &tracks, 1.0)?;
    let noise = noise_term(&state.a, &state.b, 1.0, &tracks)?;
    let p = stationary_covariance(&state, &noise, solver)?;
    let names: Vec<&str> = contacts.iter().map(|c| c.wheel).collect();
    let mut r = RideResponse::from_covariance(&state, &p, &heights, &names, 1.0);
    r.check_finite()?;
    r.scale_rms(excitation.intensity().sqrt(), excitation.intensity());
    Ok(r)
}
