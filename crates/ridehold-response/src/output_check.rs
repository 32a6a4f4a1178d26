//! The accuracy of the outputs, not only of the covariance: a second and a third solver where
//! an output's variance cancels.
//!
//! The covariance is certified entrywise relative to $\sqrt{P_{ii}P_{jj}}$
//! ([`crate::lyapunov::CERTIFIED_TOLERANCE`]), so an output $y = c^Tx$ is certified only to
//! that accuracy times its cancellation factor
//!
//! $$ \kappa_y = \frac{\big(\sum_i|c_i|\sqrt{P_{ii}}\big)^2}{c^TPc} \ge 1. $$
//!
//! A body whose pitch inertia is small beside $ma^2$ has a pitch acceleration row of order
//! $ka^2/I$ that cancels to a variance of order 1: $\kappa$ of $10^{10}$, and the second-order
//! solver's $J_1$ wrong by 1e-3 at $I = 10^{-3}$ kg m$^2$ and by orders of magnitude below it,
//! with every entry of $P$ certified. Above [`CHECK_ABOVE`] the response is solved again by
//! Bartels-Stewart on the first-order system, whose rounding differs: the two agree (the result
//! stands), or the direct method decides (the one it agrees with stands), or the response is
//! refused, with the disagreement as the estimate. A solver that refuses confirms nothing.

use ridehold_vehicle::VehicleModel;

use crate::lyapunov::CERTIFIED_TOLERANCE;
use crate::{covariance, evaluate_with, ResponseError, RideResponse, RoadExcitation, Solver};

/// The cancellation factor above which an output is checked by a second solver: a covariance
/// accurate to $10^{-12}$ entrywise then still gives the output to $10^{-7}$.
pub const CHECK_ABOVE: f64 = 1e5;

/// The largest cancellation factor $\kappa_y$ over the outputs of `vehicle` on `excitation`
/// (module docs), from the second-order covariance.
///
/// # Errors
/// The covariance's ([`covariance`]).
pub fn cancellation<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
) -> Result<f64, ResponseError> {
    let cov = covariance(vehicle, excitation, Solver::SecondOrder)?;
    let p = &cov.p;
    let sigma: Vec<f64> = (0..p.nrows()).map(|i| p[(i, i)].max(0.0).sqrt()).collect();
    let outputs = &cov.state.outputs;
    let variances: Vec<f64> = outputs
        .iter()
        .map(|o| (o.row.transpose() * p * &o.row)[(0, 0)])
        .collect();
    // the head's components are held to J1's variance, as the certificates hold them: a
    // component that is nothing beside the others (pitch on in-phase inputs) cancels to zero
    let comfort: f64 = outputs
        .iter()
        .zip(&variances)
        .filter(|(o, _)| is_comfort(o.role))
        .map(|(_, v)| v.max(0.0))
        .sum();
    let mut worst: f64 = 1.0;
    for (o, &variance) in outputs.iter().zip(&variances) {
        let bound: f64 = o.row.iter().zip(&sigma).map(|(c, s)| c.abs() * s).sum();
        let scale = if is_comfort(o.role) {
            comfort
        } else {
            variance
        };
        if bound > 0.0 {
            worst = worst.max(bound * bound / scale.max(f64::MIN_POSITIVE));
        }
    }
    Ok(worst)
}

/// `primary`, the second-order response of `vehicle` on `excitation` (a white road, independent
/// tracks), when its outputs are certified; else the route that is (module docs).
///
/// # Errors
/// [`ResponseError::Inaccurate`] when no two solvers agree; the solvers' own.
pub(crate) fn certified_outputs<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    primary: RideResponse,
) -> Result<Checked, ResponseError> {
    if cancellation(vehicle, excitation)? <= CHECK_ABOVE {
        return Ok(Checked::Primary(primary));
    }
    // a solver that refuses (its own certificate) confirms nothing, and is not the answer
    let second = evaluate_with(vehicle, excitation, Solver::BartelsStewart).ok();
    let third = || evaluate_with(vehicle, excitation, Solver::Direct).ok();
    let gap = second
        .as_ref()
        .map_or(f64::INFINITY, |s| disagreement(&primary, s));
    if gap <= CERTIFIED_TOLERANCE {
        return Ok(Checked::Primary(primary));
    }
    let third = third();
    match (second, third) {
        (_, Some(t)) if disagreement(&primary, &t) <= CERTIFIED_TOLERANCE => {
            Ok(Checked::Primary(primary))
        }
        (Some(s), Some(t)) if disagreement(&s, &t) <= CERTIFIED_TOLERANCE => {
            Ok(Checked::Replaced(s, gap))
        }
        (_, t) => Err(ResponseError::Inaccurate {
            estimate: if gap.is_finite() {
                gap
            } else {
                t.map_or(f64::MAX, |t| disagreement(&primary, &t))
            },
            tolerance: CERTIFIED_TOLERANCE,
        }),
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

/// What [`certified_outputs`] found.
#[derive(Debug)]
pub(crate) enum Checked {
    /// The second-order response, certified.
    Primary(RideResponse),
    /// Bartels-Stewart's, which the direct method confirms, and how far the second-order one
    /// was from it.
    Replaced(RideResponse, f64),
}

/// The largest relative difference of the two responses' values, the head's components
/// relative to $J_1$ (a component that is rounding beside the others is held to the group).
fn disagreement(a: &RideResponse, b: &RideResponse) -> f64 {
    let (va, vb) = (a.values(), b.values());
    let j1 = a.j1.abs().max(f64::MIN_POSITIVE);
    va.iter()
        .zip(&vb)
        .enumerate()
        .map(|(k, (x, y))| {
            // j1, j2 and every wheel value relative to itself, the head's components to J1
            let scale = if (2..6).contains(&k) { j1 } else { x.abs() };
            (x - y).abs() / scale.max(f64::MIN_POSITIVE)
        })
        .fold(0.0, f64::max)
}
