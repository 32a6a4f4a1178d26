//! argmin's L-BFGS on a [`Problem`] (run by [`Lbfgs`], which gives argmin's iterates to the bit
//! without its per-iteration line-search executor: `lbfgs.rs`): the tolerances, the restarts
//! after a failed line search, and the typed errors out of argmin.

use argmin::core::{Error as ArgminError, Executor, State, TerminationReason, TerminationStatus};
use argmin_math::{
    ArgminAdd, ArgminDot, ArgminL1Norm, ArgminL2Norm, ArgminMinMax, ArgminMul, ArgminSignum,
    ArgminSub, ArgminZeroLike,
};
use ridehold_response::RideResponse;
use ridehold_vehicle::VehicleModel;

use crate::lbfgs::Lbfgs;
use crate::point::{Coordinates, Point, CAPACITY};
use crate::problem::{Boxed, Cached, Problem};
use crate::OptimError;

/// Stop when the scaled objective ($J/J_0 \approx 1$) changes by less than this between
/// iterations: about 450 ulps, above the rounding noise of one evaluation (a few ulps, which
/// depends on the kernels' summation order) and below any change that moves the optimum in its
/// seventh significant digit. A tolerance at the noise level makes the line search hunt in the
/// noise: 37 evaluations instead of 15 for the Table 5.2 optimum.
pub(crate) const COST_TOLERANCE: f64 = 1e-13;

/// Stop when the gradient of $J/J_0$ in the transformed parameters is below this. A step that
/// lowers $J/J_0$ by its rounding noise $\varepsilon_f \approx 10^{-15}$ needs a gradient of at
/// least $\sqrt{2h\varepsilon_f}$, about $4\times10^{-8}$ for a curvature $h \approx 1$: below
/// that the line search cannot see a decrease and bisects in the noise (36 evaluations instead of
/// 9 for the case-3 comfort optimum of Fig. 5.7). At $10^{-7}$ the parameters are within about
/// $10^{-7}/h$ of the optimum in log scale; `converged` uses the same bound.
pub(crate) const GRADIENT_TOLERANCE: f64 = 1e-7;

/// An error out of argmin as the [`OptimError`] that caused it (a failed evaluation passes
/// through argmin unchanged, argmin's `Error` being anyhow's), or argmin's own failure.
pub(crate) fn typed(e: ArgminError) -> OptimError {
    match e.downcast::<OptimError>() {
        Ok(o) => o,
        Err(e) => OptimError::Solver(e.to_string()),
    }
}

/// What [`minimise`] found: the best point, the iterations, why it stopped, and the problem's last
/// evaluation (scaled value, gradient, response) when that was at the best point.
pub(crate) struct Minimised {
    pub(crate) x: Vec<f64>,
    pub(crate) iterations: u64,
    pub(crate) termination: TerminationStatus,
    pub(crate) at_best: Option<(Cached, RideResponse)>,
}

/// Why a run stopped, given whether its last trial point was refused ([`Problem::trial`]): the
/// zero slope given to a refused point is not a stationary point, so a convergence claimed
/// there is a line-search failure against points whose accuracy cannot be certified (which
/// [`minimise`] restarts from, and which is never reported as converged).
fn unrefused(termination: TerminationStatus, last_refused: bool) -> TerminationStatus {
    if last_refused
        && matches!(
            termination,
            TerminationStatus::Terminated(TerminationReason::SolverConverged)
        )
    {
        TerminationStatus::Terminated(TerminationReason::SolverExit(
            "Line search met only points whose accuracy cannot be certified".into(),
        ))
    } else {
        termination
    }
}

/// How often an L-BFGS run that stopped in its line search restarts (see [`minimise`]).
const RESTARTS: usize = 3;

/// argmin's L-BFGS (memory 8, More-Thuente line search, by [`Lbfgs`]) on the problem that `make`
/// builds, from `x0`: the best point, the number of iterations and why it stopped.
///
/// A run whose line search fails ("search direction must be a descent direction": a curvature
/// pair spoiled by rounding, at the ill-conditioned penalty of a constrained problem) restarts
/// from its best point with an empty memory (a steepest-descent step first), up to [`RESTARTS`]
/// times and only while a run lowers the cost; the iterations of every run count against
/// `max_iterations`. A run that claims convergence on the zero slope of a refused trial point
/// ([`Problem::trial`]) is a line-search failure, not a convergence.
pub(crate) fn minimise<'a, V: VehicleModel + 'a>(
    make: impl Fn() -> Problem<'a, V>,
    x0: Vec<f64>,
    max_iterations: u64,
) -> Result<Minimised, OptimError> {
    // argmin's vectors on the stack when they fit (`point.rs`): the same bits, no allocation
    if x0.len() <= 4 {
        minimise_in::<V, Point<4>>(make, x0, max_iterations)
    } else if x0.len() <= CAPACITY {
        minimise_in::<V, Point>(make, x0, max_iterations)
    } else {
        minimise_in::<V, Vec<f64>>(make, x0, max_iterations)
    }
}

/// [`minimise`] with `P` argmin's parameter and gradient type.
fn minimise_in<'a, V: VehicleModel + 'a, P>(
    make: impl Fn() -> Problem<'a, V>,
    x0: Vec<f64>,
    max_iterations: u64,
) -> Result<Minimised, OptimError>
where
    P: Coordinates
        + ArgminAdd<P, P>
        + ArgminAdd<f64, P>
        + ArgminSub<P, P>
        + ArgminSub<f64, P>
        + ArgminMul<P, P>
        + ArgminMul<f64, P>
        + ArgminDot<P, f64>
        + ArgminL1Norm<f64>
        + ArgminL2Norm<f64>
        + ArgminSignum
        + ArgminZeroLike
        + ArgminMinMax,
    f64: ArgminMul<P, P>,
{
    let mut x = x0;
    let mut iterations = 0;
    let mut last_cost = f64::INFINITY;
    for restart in 0..=RESTARTS {
        let solver = Lbfgs::new(GRADIENT_TOLERANCE, COST_TOLERANCE);
        let budget = max_iterations.saturating_sub(iterations);
        let start = P::from_slice(&x);
        let mut result = Executor::new(Boxed::<V, P>::new(make()), solver)
            .configure(|state| state.param(start).max_iters(budget))
            .run()
            .map_err(typed)?;
        let (last, refused) = match result.problem.take_problem() {
            Some(Boxed(p, _)) => {
                let refused = p.last_refused.get();
                let (cached, response) = (p.cache.into_inner(), p.response.into_inner());
                (cached.zip(response), refused)
            }
            None => (None, false),
        };
        let state = result.state();
        iterations += state.get_iter();
        if let Some(best) = state.get_best_param() {
            x = best.as_slice().to_vec();
        }
        let termination = unrefused(state.get_termination_status().clone(), refused);
        let cost = state.get_best_cost();
        let line_search_failed = matches!(
            &termination,
            TerminationStatus::Terminated(TerminationReason::SolverExit(why))
                if why.starts_with("Line search")
        );
        let progressed = cost < last_cost;
        last_cost = last_cost.min(cost);
        if !line_search_failed || !progressed || restart == RESTARTS || iterations >= max_iterations
        {
            // the last evaluation, when it is the best point (the report's value and gradient)
            let at_best = last.filter(|((cx, _, _), _)| {
                cx.len() == x.len() && cx.iter().zip(&x).all(|(a, b)| a.to_bits() == b.to_bits())
            });
            return Ok(Minimised {
                x,
                iterations,
                termination,
                at_best,
            });
        }
    }
    unreachable!("the loop returns on its last pass")
}

#[cfg(test)]
mod tests {
    use super::*;
    use ridehold_response::ResponseError;

    /// A convergence claimed on a refused trial point becomes a line-search failure (which
    /// `minimise` treats as one: its message starts "Line search"); any other stop, and a
    /// convergence on an evaluated point, pass unchanged.
    #[test]
    fn a_convergence_on_a_refused_point_is_a_line_search_failure() {
        let converged = || TerminationStatus::Terminated(TerminationReason::SolverConverged);
        match unrefused(converged(), true) {
            TerminationStatus::Terminated(TerminationReason::SolverExit(why)) => {
                assert!(why.starts_with("Line search"), "{why}")
            }
            other => panic!("expected a line-search failure, got {other:?}"),
        }
        assert_eq!(unrefused(converged(), false), converged());
        let budget = TerminationStatus::Terminated(TerminationReason::MaxItersReached);
        assert_eq!(unrefused(budget.clone(), true), budget);
    }

    /// A typed error of an evaluation comes out of argmin as itself, not as a string.
    #[test]
    fn errors_pass_through_argmin_typed() {
        let through = ArgminError::from(OptimError::Response(ResponseError::ZeroMeasure));
        assert!(matches!(
            typed(through),
            OptimError::Response(ResponseError::ZeroMeasure)
        ));
        assert!(matches!(
            typed(ArgminError::msg("line search failed")),
            OptimError::Solver(_)
        ));
    }
}
