//! The augmented-Lagrangian driver around L-BFGS (`constraints.rs` gives the terms), shared by
//! [`crate::optimise`] and [`crate::pareto_front`].

use argmin::core::TerminationStatus;
use ridehold_response::RideResponse;
use ridehold_vehicle::VehicleModel;

use crate::constraints::{
    Constraint, ConstraintReport, Penalty, ACTIVE, FEASIBILITY, MAX_PENALTY, OUTER_ITERATIONS,
};
use crate::minimise::minimise;
use crate::problem::{Cached, Problem};
use crate::OptimError;

/// What [`solve`] found.
pub(crate) struct Solved {
    pub(crate) x: Vec<f64>,
    pub(crate) iterations: u64,
    pub(crate) termination: TerminationStatus,
    /// The final augmented Lagrangian (its multipliers and penalty), if constrained.
    pub(crate) penalty: Option<Penalty>,
    pub(crate) multipliers: Vec<f64>,
    /// Feasibility and complementarity hold (always true without constraints).
    pub(crate) kkt: bool,
    /// The last inner problem's evaluation at `x` (the report's), when it was there.
    pub(crate) at_best: Option<(Cached, RideResponse)>,
}

/// Minimises the problem that `make` builds (with the augmented Lagrangian's terms when there are
/// constraints, `constraints.rs`) from `x0`, the multipliers starting at `warm` (one per
/// constraint: a neighbouring problem's, along a continuation such as a Pareto front) or at 0.
pub(crate) fn solve<'a, V: VehicleModel + 'a>(
    make: impl Fn(Option<Penalty>) -> Problem<'a, V>,
    x0: Vec<f64>,
    constraints: &[Constraint],
    max_iterations: u64,
    warm: Option<&[f64]>,
) -> Result<Solved, OptimError> {
    if constraints.is_empty() {
        let m = minimise(|| make(None), x0, max_iterations)?;
        return Ok(Solved {
            x: m.x,
            iterations: m.iterations,
            termination: m.termination,
            at_best: m.at_best,
            penalty: None,
            multipliers: Vec::new(),
            kkt: true,
        });
    }
    let multipliers = match warm {
        Some(w) if w.len() == constraints.len() && w.iter().all(|l| l.is_finite() && *l >= 0.0) => {
            w.to_vec()
        }
        _ => vec![0.0; constraints.len()],
    };
    let mut penalty = Penalty {
        constraints: constraints.to_vec(),
        multipliers,
        mu: 10.0,
    };
    let mut x = x0;
    let mut iterations = 0;
    let mut previous_violation = f64::INFINITY;
    let mut last = None;
    for _ in 0..OUTER_ITERATIONS {
        let m = minimise(|| make(Some(penalty.clone())), x, max_iterations)?;
        let (termination, at_best) = (m.termination, m.at_best);
        x = m.x;
        iterations += m.iterations;
        // the constraints at the inner optimum, from one evaluation of every measure
        let probe = make(None);
        let r = probe.response_at(&x)?;
        let g: Vec<f64> = constraints
            .iter()
            .map(|c| c.value(&r) / c.limit - 1.0)
            .collect();
        let violation = g.iter().fold(0.0f64, |m, &gi| m.max(gi));
        let updated: Vec<f64> = penalty
            .multipliers
            .iter()
            .zip(&g)
            .map(|(l, gi)| (l + penalty.mu * gi).max(0.0))
            .collect();
        let complementarity = updated
            .iter()
            .zip(&g)
            .fold(0.0f64, |m, (l, gi)| m.max((l * gi).abs()));
        let kkt = violation <= FEASIBILITY && complementarity <= FEASIBILITY;
        let at_inner = penalty.clone();
        penalty.multipliers = updated;
        last = Some((g, termination, at_inner, at_best));
        if kkt {
            break;
        }
        if violation > 0.25 * previous_violation {
            penalty.mu = (penalty.mu * 10.0).min(MAX_PENALTY);
        }
        previous_violation = violation;
    }
    let Some((g, termination, at_inner, at_best)) = last else {
        return Err(OptimError::Solver("no outer iteration ran".into()));
    };
    let violation = g.iter().fold(0.0f64, |m, &gi| m.max(gi));
    if violation > FEASIBILITY {
        // the constraint furthest from its limit cannot be met
        let (worst, _) = g
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |(bi, bg), (i, &gi)| {
                if gi > bg {
                    (i, gi)
                } else {
                    (bi, bg)
                }
            });
        let c = &constraints[worst];
        return Err(OptimError::Infeasible {
            name: c.name.clone(),
            limit: c.limit,
            value: (1.0 + g[worst]) * c.limit,
        });
    }
    let complementarity = penalty
        .multipliers
        .iter()
        .zip(&g)
        .fold(0.0f64, |m, (l, gi)| m.max((l * gi).abs()));
    Ok(Solved {
        x,
        iterations,
        termination,
        multipliers: penalty.multipliers.clone(),
        // the report evaluates the Lagrangian that the last inner solve minimised
        penalty: Some(at_inner),
        at_best,
        kkt: complementarity <= FEASIBILITY,
    })
}

/// The constraints at the final design.
pub(crate) fn reports(
    constraints: &[Constraint],
    multipliers: &[f64],
    r: &RideResponse,
) -> Vec<ConstraintReport> {
    constraints
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let value = c.value(r);
            let multiplier = multipliers.get(i).copied().unwrap_or(0.0);
            ConstraintReport {
                name: c.name.clone(),
                limit: c.limit,
                value,
                active: (value / c.limit - 1.0).abs() <= ACTIVE || multiplier > 0.0,
                multiplier,
            }
        })
        .collect()
}
