//! Exact gradients of $J_1$ and $J_2$ with respect to the design parameters: one adjoint
//! Lyapunov solve for all parameters, and the Fréchet derivative of $e^{At_d}$ for delayed inputs.
//!
//! With $\sigma_i^2 = w_i^TPw_i$ and $AP + PA^T + Q = 0$, for $J = \sum_i g(\sigma_i^2)$-type
//! indices write $dJ = \sum_i \alpha_i\,d\sigma_i^2$ ($\alpha_i = 1/(2J_1)$ for the comfort outputs,
//! $1/(2\sigma_i)$ for each tyre load). With $W = \sum_i\alpha_iw_iw_i^T$ and the adjoint
//! $A^T\Lambda + \Lambda A + W = 0$,
//!
//! $$ dJ = 2\sum_i\alpha_i w_i^TP\,dw_i + 2\,\mathrm{tr}(\Lambda\,dA\,P) + \mathrm{tr}(\Lambda\,dQ). $$
//!
//! The adjoint is brought to the second-order form: $T = \mathrm{diag}(K, -M)$ satisfies
//! $A^TT = TA$, so $\Lambda = TYT$ with $AY + YA^T + T^{-1}WT^{-1} = 0$. For a delayed pair,
//! $Q \ni q(vb_k^T + b_kv^T)$ with $v = e^{A\Delta}b_j$, and with $u = \Lambda b_k$,
//! $u^T L(A\Delta, \Delta\,dA)b_j = \Delta\,\mathrm{tr}(dA\,G)$, $G = L(A\Delta, b_ju^T)$, the
//! top-right block of $\exp\begin{bmatrix}A\Delta & b_ju^T\\ 0 & A\Delta\end{bmatrix}$: one block
//! exponential per distinct delay (the pairs' terms summed into one $E$), whatever the number of
//! parameters. The computation lives on the prepared evaluator ([`Evaluator::gradient`], with
//! the warp's road-height terms of `docs/theory.md` §9); [`measure_gradient`] prepares one.

use ridehold_vehicle::{Role, VehicleModel};

use crate::response::RideResponse;
use crate::{Evaluator, ResponseError, RoadExcitation};

/// Which performance index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Index {
    /// Comfort, $J_1$ [m/s$^2$].
    Comfort,
    /// Road holding, $J_2$ \[N\].
    RoadHolding,
    /// Comfort as ISO 2631-1 weighs it: the vibration total value of the weighted head
    /// accelerations [m/s$^2$] ([`crate::Iso2631::total`]).
    ComfortIso2631,
}

impl Index {
    /// The index's value in a response.
    pub fn of(self, r: &RideResponse) -> f64 {
        match self {
            Index::Comfort => r.j1,
            Index::RoadHolding => r.j2,
            // NaN when the response was computed without the weighting filters
            Index::ComfortIso2631 => r.iso2631.as_ref().map_or(f64::NAN, |w| w.total),
        }
    }
}

/// Any RMS quantity of the response that a design can be judged or constrained by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Measure {
    /// An index, $J_1$ or $J_2$.
    Index(Index),
    /// The RMS dynamic tyre load of wheel `i` (in the order of the model's contacts) \[N\].
    TyreLoad(usize),
    /// The RMS suspension deflection (working space) of wheel `i` \[m\].
    SuspensionDeflection(usize),
    /// The RMS output of the `k`-th [`crate::OutputFilter`] given to
    /// [`crate::Composed::with_filters`] (in the filter's own unit; only that engine has it).
    Filtered(usize),
}

impl Measure {
    /// The wheel a per-wheel measure names; `None` for an index.
    pub fn wheel(self) -> Option<usize> {
        match self {
            Measure::Index(_) | Measure::Filtered(_) => None,
            Measure::TyreLoad(w) | Measure::SuspensionDeflection(w) => Some(w),
        }
    }

    /// The measure's value in a response; `None` for a wheel the model does not have.
    pub fn of(self, r: &RideResponse) -> Option<f64> {
        match self {
            Measure::Index(i) => Some(i.of(r)),
            Measure::TyreLoad(w) => r.wheels.get(w).map(|w| w.tyre_load_rms),
            Measure::SuspensionDeflection(w) => {
                r.wheels.get(w).map(|w| w.suspension_deflection_rms)
            }
            // a filtered output is not part of the response (`Composed::filtered`)
            Measure::Filtered(_) => None,
        }
    }

    /// Adds `weight` times this measure of `r` to a gradient's combination: returns
    /// `weight` $\times$ its value and adds to `alpha` (one entry per output, of the roles
    /// `roles`) the weights of the outputs' variances ([`Self::weight`]).
    ///
    /// # Errors
    /// [`ResponseError::OutOfRange`] for a wheel `r` does not have (or a measure it does not
    /// carry); [`ResponseError::ZeroMeasure`] for a zero or NaN measure (its square root has no
    /// derivative).
    pub(crate) fn accumulate(
        self,
        weight: f64,
        r: &RideResponse,
        roles: impl Iterator<Item = Role>,
        alpha: &mut [f64],
    ) -> Result<f64, ResponseError> {
        let v = self.of(r).ok_or(ResponseError::OutOfRange {
            item: "wheel",
            index: self.wheel().unwrap_or(0),
            count: r.wheels.len(),
        })?;
        if v.is_nan() || v <= 0.0 {
            return Err(ResponseError::ZeroMeasure);
        }
        for (a, role) in alpha.iter_mut().zip(roles) {
            *a += weight * self.weight(role, v, r);
        }
        Ok(weight * v)
    }

    /// The weight $\alpha$ of an output's variance in $d\,$measure: the measure is a sum of
    /// square roots of sums of variances, $d\sqrt{v} = dv/(2\sqrt v)$.
    pub(crate) fn weight(self, role: Role, value: f64, r: &RideResponse) -> f64 {
        let half_inverse = |sigma: f64| {
            if sigma > 0.0 {
                1.0 / (2.0 * sigma)
            } else {
                0.0
            }
        };
        match (self, role) {
            (
                Measure::Index(Index::Comfort),
                Role::ComfortVertical | Role::ComfortForeAft | Role::ComfortLateral,
            ) => half_inverse(value),
            (Measure::Index(Index::RoadHolding), Role::TyreLoad(w)) => r
                .wheels
                .get(w)
                .map_or(0.0, |w| half_inverse(w.tyre_load_rms)),
            (Measure::TyreLoad(i), Role::TyreLoad(w)) if i == w => half_inverse(value),
            (Measure::SuspensionDeflection(i), Role::SuspensionDeflection(w)) if i == w => {
                half_inverse(value)
            }
            _ => 0.0,
        }
    }
}

/// An index, its gradient and the full response at one point.
#[derive(Debug, Clone)]
pub struct IndexGradient {
    /// $J$.
    pub value: f64,
    /// $\partial J/\partial\theta_k$ for each requested parameter, in SI units of $J$ per unit of
    /// the parameter.
    pub gradient: Vec<f64>,
    /// The full response.
    pub response: RideResponse,
}

/// $J$ and its exact gradient with respect to the named design parameters.
///
/// # Errors
/// [`ResponseError::Vehicle`] for a name that is not a design parameter; the errors of
/// [`crate::covariance`]; [`ResponseError::ZeroMeasure`] when $J = 0$ (no excitation reaches the
/// outputs, so the gradient of the square root is undefined).
pub fn index_gradient<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    index: Index,
    names: &[&str],
) -> Result<IndexGradient, ResponseError> {
    measure_gradient(vehicle, excitation, Measure::Index(index), names)
}

/// Any [`Measure`] and its exact gradient with respect to the named design parameters: the
/// adjoint method of the module docs, on a prepared [`Evaluator`] of the vehicle over `names`
/// ([`Evaluator::gradient`]), with the measure's weights on the output variances.
///
/// # Errors
/// As [`index_gradient`]; [`ResponseError::OutOfRange`] for a wheel the model does not have;
/// [`ResponseError::NotADesignParameter`] for a name that is not a design parameter.
pub fn measure_gradient<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    measure: Measure,
    names: &[&str],
) -> Result<IndexGradient, ResponseError> {
    let mut evaluator = Evaluator::new(vehicle, excitation, names)?;
    let values = names
        .iter()
        .map(|n| vehicle.parameter(n))
        .collect::<Result<Vec<f64>, _>>()?;
    let response = evaluator.response(&values)?;
    let (value, gradient) = evaluator.gradient(&[(measure, 1.0)])?;
    Ok(IndexGradient {
        value,
        gradient,
        response,
    })
}
