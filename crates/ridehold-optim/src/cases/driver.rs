//! The augmented Lagrangian around L-BFGS on a [`CasesProblem`].

use argmin::core::{Executor, State, TerminationReason, TerminationStatus};
use ridehold_vehicle::VehicleModel;

use super::problem::CasesProblem;
use crate::constraints::{Penalty, FEASIBILITY, MAX_PENALTY, OUTER_ITERATIONS};
use crate::lbfgs::Lbfgs;
use crate::minimise::{typed, COST_TOLERANCE, GRADIENT_TOLERANCE};
use crate::OptimError;

/// What [`augmented_lagrangian`] found.
pub(super) struct Solved {
    pub(super) y: Vec<f64>,
    pub(super) iterations: u64,
    pub(super) termination: TerminationStatus,
    pub(super) multipliers: Vec<f64>,
    pub(super) kkt: bool,
}

/// L-BFGS on `problem` (its penalty as set) from `y`, restarted from its best point after a
/// failed line search while that lowers the value (as `minimise.rs`).
pub(super) fn inner<V: VehicleModel>(
    problem: &mut CasesProblem<'_, V>,
    mut y: Vec<f64>,
    max_iterations: u64,
) -> Result<(Vec<f64>, u64, TerminationStatus), OptimError> {
    let mut iterations = 0;
    let mut last_cost = f64::INFINITY;
    loop {
        *problem.cache.borrow_mut() = None;
        let solver: Lbfgs<Vec<f64>> = Lbfgs::new(GRADIENT_TOLERANCE, COST_TOLERANCE);
        let budget = max_iterations.saturating_sub(iterations);
        let start = y.clone();
        let result = Executor::new(&*problem, solver)
            .configure(|state| state.param(start).max_iters(budget))
            .run()
            .map_err(typed)?;
        let state = result.state();
        iterations += state.get_iter();
        if let Some(best) = state.get_best_param() {
            y.clone_from(best);
        }
        let termination = state.get_termination_status().clone();
        let cost = state.get_best_cost();
        let failed = matches!(&termination,
            TerminationStatus::Terminated(TerminationReason::SolverExit(why)) if why.starts_with("Line search"));
        let progressed = cost < last_cost;
        last_cost = last_cost.min(cost);
        if !failed || !progressed || iterations >= max_iterations {
            return Ok((y, iterations, termination));
        }
    }
}

/// The augmented Lagrangian of `constraints.rs` on `problem` from `y0`: no outer iteration
/// without constraints (the mean without limits).
pub(super) fn augmented_lagrangian<V: VehicleModel>(
    problem: &mut CasesProblem<'_, V>,
    y0: Vec<f64>,
    max_iterations: u64,
) -> Result<Solved, OptimError> {
    let count = problem.constraint_count();
    if count == 0 {
        let (y, iterations, termination) = inner(problem, y0, max_iterations)?;
        return Ok(Solved {
            y,
            iterations,
            termination,
            multipliers: Vec::new(),
            kkt: true,
        });
    }
    problem.penalty = Some(Penalty {
        constraints: Vec::new(),
        multipliers: vec![0.0; count],
        mu: 10.0,
    });
    let (mut y, mut iterations) = (y0, 0);
    let mut previous = f64::INFINITY;
    let mut termination = TerminationStatus::NotTerminated;
    for _ in 0..OUTER_ITERATIONS {
        let (next, its, why) = inner(problem, y, max_iterations)?;
        (y, termination) = (next, why);
        iterations += its;
        let g = problem.constraints_at(&y)?;
        let penalty = problem.penalty.as_mut().expect("set above");
        let violation = g.iter().fold(0.0f64, |m, &gi| m.max(gi));
        for (l, gi) in penalty.multipliers.iter_mut().zip(&g) {
            *l = (*l + penalty.mu * gi).max(0.0);
        }
        let complementarity = penalty
            .multipliers
            .iter()
            .zip(&g)
            .fold(0.0f64, |m, (l, gi)| m.max((l * gi).abs()));
        if violation <= FEASIBILITY && complementarity <= FEASIBILITY {
            let multipliers = penalty.multipliers.clone();
            return Ok(Solved {
                y,
                iterations,
                termination,
                multipliers,
                kkt: true,
            });
        }
        if violation > 0.25 * previous {
            penalty.mu = (penalty.mu * 10.0).min(MAX_PENALTY);
        }
        previous = violation;
    }
    let g = problem.constraints_at(&y)?;
    let multipliers = problem
        .penalty
        .as_ref()
        .map_or(Vec::new(), |p| p.multipliers.clone());
    let violation = g.iter().fold(0.0f64, |m, &gi| m.max(gi));
    if violation > FEASIBILITY {
        let worst =
            g.iter().enumerate().fold(
                (0, f64::NEG_INFINITY),
                |b, (i, &gi)| if gi > b.1 { (i, gi) } else { b },
            );
        return Err(infeasible(problem, worst.0, worst.1));
    }
    Ok(Solved {
        y,
        iterations,
        termination,
        multipliers,
        kkt: false,
    })
}

/// [`OptimError::Infeasible`] for the constraint `k` of [`CasesProblem::constraints_at`] at
/// `g` above its limit, named with its case.
pub(super) fn infeasible<V: VehicleModel>(
    problem: &CasesProblem<'_, V>,
    k: usize,
    g: f64,
) -> OptimError {
    let terms = problem.terms.borrow();
    let epigraph = problem.epigraph_count();
    if k < epigraph {
        return OptimError::Solver(format!(
            "the worst-case epigraph did not converge (case {k} is {g:.3e} above the bound)"
        ));
    }
    let (case, limit) = (
        (k - epigraph) / problem.limits,
        (k - epigraph) % problem.limits,
    );
    let c = &terms[case].constraints[limit];
    OptimError::Infeasible {
        name: format!("case {}: {}", terms[case].name, c.name),
        limit: c.limit,
        value: (1.0 + g) * c.limit,
        least: false,
    }
}
