//! Inequality constraints on RMS outputs, `value <= limit`, and the augmented Lagrangian that
//! [`crate::optimise`] wraps around L-BFGS to honour them.
//!
//! Each constraint is scaled to $g_i(\theta) = c_i(\theta)/\ell_i - 1 \le 0$ (dimensionless). For
//! multipliers $\lambda_i \ge 0$ and a penalty $\mu > 0$ the inner problem minimises
//!
//! $$ L_A = \frac{J}{J_0} + \sum_i \psi(g_i, \lambda_i, \mu), \qquad
//! \psi = \begin{cases}\lambda g + \tfrac{\mu}{2}g^2 & \lambda + \mu g > 0\\
//! -\lambda^2/(2\mu) & \text{otherwise}\end{cases} $$
//!
//! (Nocedal & Wright, *Numerical Optimization*, 2nd ed., Eq. 17.65), with the exact gradient
//! $\partial\psi/\partial\theta = \max(0, \lambda + \mu g)\,\partial g/\partial\theta$ from the
//! adjoint gradients of every output ([`ridehold_response::measure_gradient`]). After each inner
//! solve $\lambda_i \leftarrow \max(0, \lambda_i + \mu g_i)$, and $\mu$ grows tenfold when the
//! violation did not fall by a factor of four. The result is reported converged when the
//! first-order (KKT) conditions hold: the inner gradient below tolerance (stationarity of the
//! Lagrangian), $g_i \le 10^{-6}$ (feasibility), $\lambda_i \ge 0$ by construction, and
//! $|\lambda_ig_i| \le 10^{-6}$ (complementarity).
//!
//! A comfort objective can pull rates that no limit holds towards 0 (one axle's travel limited,
//! the other's free): a degenerate problem, whose inner solves then stall among designs whose
//! accuracy cannot be certified, outside the limits. When the iteration ends outside them, the
//! best design met within them (the start included) is reported, unconverged; with none, the
//! error is [`OptimError::Stalled`] naming the rates that ran towards 0 when some did (the
//! limits are not shown impossible), and [`OptimError::Infeasible`] only when none did.

use ridehold_response::{Index, Measure, RideResponse};
use ridehold_vehicle::VehicleModel;
use serde::Serialize;

use crate::OptimError;

/// What a constraint limits.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Quantity {
    /// An RMS measure of the response, in its own unit.
    Rms(Measure),
    /// The RMS dynamic tyre load of a wheel over its static load
    /// ([`VehicleModel::static_wheel_loads`]), dimensionless.
    TyreLoadRatio(usize),
}

/// `name <= limit` on an RMS output of the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// The name as the user wrote it: `j1` [m/s$^2$], `j2` \[N\], `suspension_deflection.WHEEL`
    /// \[m\], `tyre_load.WHEEL` \[N\], `tyre_load_ratio.WHEEL` (dimensionless).
    pub name: String,
    /// What it limits.
    pub quantity: Quantity,
    /// The upper limit, in the quantity's unit.
    pub limit: f64,
    /// For a tyre-load ratio, the static load it divides by \[N\]; 1 otherwise.
    divisor: f64,
}

/// The names of the constrainable outputs of `vehicle`, for messages.
pub fn constraint_names<V: VehicleModel>(vehicle: &V) -> Vec<String> {
    let mut out = vec!["j1".to_string(), "j2".to_string()];
    for c in vehicle.contacts() {
        for q in ["suspension_deflection", "tyre_load", "tyre_load_ratio"] {
            out.push(format!("{q}.{}", c.wheel));
        }
    }
    out
}

impl Constraint {
    /// `name <= limit` for `vehicle`. A model with one wheel also takes the names without the
    /// wheel (`suspension_deflection`).
    ///
    /// # Errors
    /// [`OptimError::BadConstraint`] for an unknown name or a limit that is not positive and
    /// finite.
    pub fn new<V: VehicleModel>(vehicle: &V, name: &str, limit: f64) -> Result<Self, OptimError> {
        let bad = |reason: String| OptimError::BadConstraint {
            name: name.to_string(),
            reason,
        };
        if !(limit.is_finite() && limit > 0.0) {
            return Err(bad(format!(
                "the limit must be a positive finite number, got {limit}"
            )));
        }
        let contacts = vehicle.contacts();
        let wheel = |w: &str| -> Result<usize, OptimError> {
            contacts.iter().position(|c| c.wheel == w).ok_or_else(|| {
                bad(format!(
                    "unknown output; constrainable outputs: {}",
                    constraint_names(vehicle).join(", ")
                ))
            })
        };
        let (kind, at) = match name.split_once('.') {
            Some((k, w)) => (k, Some(w)),
            None => (name, None),
        };
        let index = |at: Option<&str>| -> Result<usize, OptimError> {
            match at {
                Some(w) => wheel(w),
                None if contacts.len() == 1 => Ok(0),
                None => Err(bad(format!(
                    "name the wheel, for example {kind}.{}; constrainable outputs: {}",
                    contacts.first().map_or("front", |c| c.wheel),
                    constraint_names(vehicle).join(", ")
                ))),
            }
        };
        let (quantity, divisor) = match (kind, at) {
            ("j1", None) => (Quantity::Rms(Measure::Index(Index::Comfort)), 1.0),
            ("j2", None) => (Quantity::Rms(Measure::Index(Index::RoadHolding)), 1.0),
            ("suspension_deflection", _) => (
                Quantity::Rms(Measure::SuspensionDeflection(index(at)?)),
                1.0,
            ),
            ("tyre_load", _) => (Quantity::Rms(Measure::TyreLoad(index(at)?)), 1.0),
            ("tyre_load_ratio", _) => {
                let i = index(at)?;
                let load = vehicle.static_wheel_loads()[i];
                (Quantity::TyreLoadRatio(i), load)
            }
            _ => {
                return Err(bad(format!(
                    "unknown output; constrainable outputs: {}",
                    constraint_names(vehicle).join(", ")
                )))
            }
        };
        Ok(Constraint {
            name: name.to_string(),
            quantity,
            limit,
            divisor,
        })
    }

    /// The measure whose gradient this constraint needs.
    pub(crate) fn measure(&self) -> Measure {
        match self.quantity {
            Quantity::Rms(m) => m,
            Quantity::TyreLoadRatio(i) => Measure::TyreLoad(i),
        }
    }

    /// The constrained value in a response, in the constraint's unit.
    pub fn value(&self, r: &RideResponse) -> f64 {
        self.measure().of(r).unwrap_or(f64::NAN) / self.divisor
    }

    /// $1/(\ell_i\cdot\text{divisor})$: the factor from the measure to $g_i + 1$.
    pub(crate) fn scale(&self) -> f64 {
        1.0 / (self.limit * self.divisor)
    }
}

/// A constraint at the reported design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConstraintReport {
    /// The constraint's name.
    pub name: String,
    /// Its limit.
    pub limit: f64,
    /// Its value at the design.
    pub value: f64,
    /// Whether it binds: within $10^{-4}$ of the limit, or with a positive multiplier.
    pub active: bool,
    /// The Lagrange multiplier of the scaled constraint $g = c/\ell - 1$ in $J/J_0$ units:
    /// how much $J/J_0$ would fall per unit relaxation of $c/\ell$.
    pub multiplier: f64,
}

/// The state of the augmented Lagrangian: one multiplier per constraint and the penalty.
#[derive(Debug, Clone)]
pub(crate) struct Penalty {
    pub constraints: Vec<Constraint>,
    pub multipliers: Vec<f64>,
    pub mu: f64,
}

impl Penalty {
    /// $\psi(g, \lambda, \mu)$ and $\partial\psi/\partial g$ of constraint `i`.
    pub fn term(&self, i: usize, g: f64) -> (f64, f64) {
        let (l, mu) = (self.multipliers[i], self.mu);
        if l + mu * g > 0.0 {
            (l * g + 0.5 * mu * g * g, l + mu * g)
        } else {
            (-l * l / (2.0 * mu), 0.0)
        }
    }
}

/// Feasibility tolerance on $g_i = c_i/\ell_i - 1$, and of complementarity $|\lambda_ig_i|$.
pub(crate) const FEASIBILITY: f64 = 1e-6;
/// A constraint within this of its limit ($|g_i|$) is reported active.
pub(crate) const ACTIVE: f64 = 1e-4;
/// Outer iterations of the augmented Lagrangian.
pub(crate) const OUTER_ITERATIONS: usize = 40;
/// The largest penalty.
pub(crate) const MAX_PENALTY: f64 = 1e12;
