//! The augmented-Lagrangian driver around L-BFGS (`constraints.rs` gives the terms), shared by
//! [`crate::optimise`] and [`crate::pareto_front`].

use argmin::core::{TerminationReason, TerminationStatus};
use ridehold_response::RideResponse;
use ridehold_vehicle::VehicleModel;

use crate::constraints::{
    Constraint, ConstraintReport, Penalty, ACTIVE, FEASIBILITY, MAX_PENALTY, OUTER_ITERATIONS,
};
use crate::minimise::minimise;
use crate::optimise::on_bound;
use crate::problem::{parameter_values, refused, Cached, Problem};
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
    // the scaled constraints g at a design, from one evaluation of every measure
    let constraints_at = |x: &[f64]| -> Result<Vec<f64>, OptimError> {
        let r = make(None).response_at(x)?;
        Ok(constraints
            .iter()
            .map(|c| c.value(&r) / c.limit - 1.0)
            .collect())
    };
    // The best design met that honours every limit (the objective without the constraint
    // terms, and the design), the start included: what is reported, unconverged, when the
    // iteration ends outside the limits. A comfort objective can pull an axle whose travel is
    // free towards springs and dampers of 0, a degenerate problem whose inner solves then stall
    // among designs whose accuracy cannot be certified; the limits are not then impossible.
    let mut best_feasible: Option<(f64, Vec<f64>)> = None;
    let mut consider = |x: &[f64], g: &[f64]| -> Result<(), OptimError> {
        if g.iter().all(|&gi| gi <= FEASIBILITY) {
            let f = match make(None).value(x) {
                Ok(f) => f,
                // a design whose objective cannot be certified is no candidate
                Err(e) if refused(&e) => return Ok(()),
                Err(e) => return Err(e),
            };
            if best_feasible.as_ref().is_none_or(|(b, _)| f < *b) {
                best_feasible = Some((f, x.to_vec()));
            }
        }
        Ok(())
    };
    let g0 = match constraints_at(&x0) {
        Ok(g) => {
            consider(&x0, &g)?;
            Some(g)
        }
        // a start whose accuracy cannot be certified is no candidate
        Err(e) if refused(&e) => None,
        Err(e) => return Err(e),
    };
    let start = x0.clone();
    let mut x = x0;
    let mut iterations = 0;
    let mut previous_violation = f64::INFINITY;
    let mut last = None;
    let mut stalled = None;
    for _ in 0..OUTER_ITERATIONS {
        let m = match minimise(|| make(Some(penalty.clone())), x.clone(), max_iterations) {
            Ok(m) => m,
            // an inner solve that met a design it cannot certify outside its line search
            Err(e) if refused(&e) => {
                stalled = Some(e);
                break;
            }
            Err(e) => return Err(e),
        };
        let (termination, at_best) = (m.termination, m.at_best);
        x = m.x;
        iterations += m.iterations;
        let g = match constraints_at(&x) {
            Ok(g) => g,
            // the inner optimum itself cannot be certified: the iteration cannot go on from it
            Err(e) if refused(&e) => {
                stalled = Some(e);
                break;
            }
            Err(e) => return Err(e),
        };
        consider(&x, &g)?;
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
    let violation = last.as_ref().map_or(f64::INFINITY, |(g, ..)| {
        g.iter().fold(0.0f64, |m: f64, &gi| m.max(gi))
    });
    if stalled.is_some() || violation > FEASIBILITY {
        if let Some((_, best)) = best_feasible {
            // not a KKT point: its multipliers are unknown, and reported as 0
            return Ok(Solved {
                x: best,
                iterations,
                termination: TerminationStatus::Terminated(TerminationReason::SolverExit(
                    "Constraints: the iteration ended outside the limits (a rate run towards 0 \
                     by the objective?); the best design met within them is reported"
                        .into(),
                )),
                penalty: Some(penalty),
                multipliers: vec![0.0; constraints.len()],
                kkt: false,
                at_best: None,
            });
        }
        // the last constraints known: the last outer iterate's, else (stalled at the first
        // inner optimum) the start's
        let Some(g) = last.as_ref().map(|(g, ..)| g).or(g0.as_ref()) else {
            return Err(stalled.unwrap_or(OptimError::Solver("no outer iteration ran".into())));
        };
        // the constraint furthest from its limit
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
        let (name, limit, value) = (c.name.clone(), c.limit, (1.0 + g[worst]) * c.limit);
        // the rates that ran towards 0 by the end
        let collapsed = collapsed(&make(None), &start, &x);
        return Err(match (collapsed.is_empty(), stalled) {
            // an uncertifiable design with no rate gone: the refusal itself
            (true, Some(refusal)) => refusal,
            (true, None) => OptimError::Infeasible {
                name,
                limit,
                value,
                least: false,
            },
            _ => OptimError::Stalled {
                name,
                limit,
                value,
                collapsed,
            },
        });
    }
    let Some((g, termination, at_inner, at_best)) = last else {
        return Err(OptimError::Solver("no outer iteration ran".into()));
    };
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

/// The varied rates with no lower bound but 0 that ran towards it between the designs `from`
/// and `to`: those of [`on_bound`] (below $10^{-3}$ of their start) whose transform has no
/// other bound.
fn collapsed<V: VehicleModel>(problem: &Problem<'_, V>, from: &[f64], to: &[f64]) -> Vec<String> {
    let (ts, names) = (problem.transforms, problem.names);
    let reached: Vec<(String, f64)> = names
        .iter()
        .cloned()
        .zip(parameter_values(ts, to))
        .collect();
    let on = on_bound(&reached, ts, &parameter_values(ts, from));
    names
        .iter()
        .zip(ts)
        .filter(|(n, t)| t.lo == 0.0 && t.hi.is_none() && on.contains(n))
        .map(|(n, _)| n.clone())
        .collect()
}
