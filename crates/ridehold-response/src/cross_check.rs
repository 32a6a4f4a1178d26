//! The cross-check of a response against a second route ([`cross_check`]): what
//! `ridehold eval --verify` prints.
//!
//! On a road of waviness 2 (white, or with a cut-off) the response comes from the covariance of
//! the composed state (a Lyapunov solve). The second route is the spectral integral
//! $\sigma^2 = \int_0^\infty |H(\mathrm{j}\omega)|^2\,S(\omega)\,\mathrm{d}\omega/\pi$ of every
//! output ([`crate::spectral_response`]), and for the ISO 2631-1 values the per-axis weighted
//! covariance with its own spectral check ([`crate::iso2631`]). The two share only the model's
//! matrices.
//!
//! On any other waviness the spectral integral is the only route there is; the check computes
//! it again to a tolerance a hundred times tighter than [`SPECTRAL_TOLERANCE`], which tests the
//! quadrature's error control but not the integrand.
//!
//! Either way the check holds every variance to [`CERTIFIED_TOLERANCE`] relative to its group's
//! variance ([`Check::relative_difference`]): the accuracy every printed number is certified to.

use ridehold_vehicle::VehicleModel;

use crate::lyapunov::CERTIFIED_TOLERANCE;
use crate::{ResponseError, RideResponse, RoadExcitation, SPECTRAL_TOLERANCE};

/// One RMS quantity computed by two routes.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// What it is: `"j1"`, `"iso2631.total"`, `"tyre_load_rms.front_left"`, ...
    pub quantity: String,
    /// The response's value $\sigma_1$.
    pub value: f64,
    /// The second route's value $\sigma_2$.
    pub second: f64,
    /// The RMS value $\sigma_g$ of the quantity's group (the head accelerations are held
    /// relative to $J_1$, the ISO axes to the ISO total, any other quantity to itself): both
    /// routes bound a variance's error relative to its group's variance, so a component that
    /// is rounding next to its group (pitch on a car in phase) is not held to its own digits.
    pub group: f64,
}

impl Check {
    /// The difference of the variances relative to the group's,
    /// $|\sigma_1^2 - \sigma_2^2| / \max(\sigma_2^2, \sigma_g^2)$ (0 when both are 0).
    pub fn relative_difference(&self) -> f64 {
        let d = (self.value * self.value - self.second * self.second).abs();
        if d == 0.0 {
            0.0
        } else {
            d / (self.second * self.second).max(self.group * self.group)
        }
    }
}

/// A response checked against a second route, variance by variance.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossCheck {
    /// The second route, in words.
    pub route: &'static str,
    /// The largest relative difference of a variance the check accepts
    /// ([`CERTIFIED_TOLERANCE`]).
    pub tolerance: f64,
    /// Every quantity of the response.
    pub checks: Vec<Check>,
}

impl CrossCheck {
    /// The check with the largest relative difference.
    pub fn worst(&self) -> Option<&Check> {
        self.checks
            .iter()
            .max_by(|a, b| a.relative_difference().total_cmp(&b.relative_difference()))
    }

    /// Whether every quantity agrees within [`Self::tolerance`].
    pub fn passed(&self) -> bool {
        self.checks
            .iter()
            .all(|c| c.relative_difference() <= self.tolerance)
    }
}

/// `response` of `vehicle` on `excitation` (with its ISO 2631-1 values when it has them)
/// checked against the second route of the module docs.
///
/// # Errors
/// The second route's: [`crate::spectral_response`], [`crate::iso2631`].
pub fn cross_check<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    response: &RideResponse,
) -> Result<CrossCheck, ResponseError> {
    let rational = excitation.shape().is_rational();
    let (route, quadrature) = if rational {
        ("the spectral integral of every output", SPECTRAL_TOLERANCE)
    } else {
        (
            "the spectral integral again, to a tolerance 100 times tighter",
            SPECTRAL_TOLERANCE / 100.0,
        )
    };
    let second = crate::spectral_response(vehicle, excitation, quadrature)?;
    let mut checks = response_checks(response, &second);
    if let Some(iso) = &response.iso2631 {
        let other = crate::iso2631(vehicle, excitation)?;
        for (axis, a, b) in [
            ("total", iso.total, other.total),
            ("vertical", iso.vertical, other.vertical),
            ("fore_aft", iso.fore_aft, other.fore_aft),
            ("lateral", iso.lateral, other.lateral),
        ] {
            checks.push(check(format!("iso2631.{axis}"), a, b, other.total));
        }
    }
    Ok(CrossCheck {
        route,
        tolerance: CERTIFIED_TOLERANCE,
        checks,
    })
}

/// The unweighted quantities of `a` against those of `b`.
fn response_checks(a: &RideResponse, b: &RideResponse) -> Vec<Check> {
    let mut checks = vec![
        check("j1".into(), a.j1, b.j1, b.j1),
        check("j2".into(), a.j2, b.j2, b.j2),
    ];
    for (name, va, vb) in [
        (
            "vertical_acceleration_rms",
            a.vertical_acceleration_rms,
            b.vertical_acceleration_rms,
        ),
        (
            "angular_acceleration_rms",
            a.angular_acceleration_rms,
            b.angular_acceleration_rms,
        ),
        (
            "fore_aft_acceleration_rms",
            a.fore_aft_acceleration_rms,
            b.fore_aft_acceleration_rms,
        ),
        (
            "lateral_acceleration_rms",
            a.lateral_acceleration_rms,
            b.lateral_acceleration_rms,
        ),
    ] {
        checks.push(check(name.into(), va, vb, b.j1));
    }
    for (wa, wb) in a.wheels.iter().zip(&b.wheels) {
        checks.push(check(
            format!("tyre_load_rms.{}", wa.wheel),
            wa.tyre_load_rms,
            wb.tyre_load_rms,
            wb.tyre_load_rms,
        ));
        checks.push(check(
            format!("suspension_deflection_rms.{}", wa.wheel),
            wa.suspension_deflection_rms,
            wb.suspension_deflection_rms,
            wb.suspension_deflection_rms,
        ));
    }
    checks
}

fn check(quantity: String, value: f64, second: f64, group: f64) -> Check {
    Check {
        quantity,
        value,
        second,
        group,
    }
}
