//! argmin's L-BFGS, step for step, as an argmin [`Solver`] whose More-Thuente line search runs
//! in place instead of through a nested [`argmin::core::Executor`].
//!
//! argmin's `LBFGS::next_iter` (argmin 0.11, `solver/quasinewton/lbfgs.rs`) starts a new
//! executor for its line search at every iteration: a new state, a shared interrupt flag and a
//! map of call counts on the heap, a copy of the line search, the counts merged back; and it
//! allocates its two-loop coefficients ($\alpha_i$, $\rho_i$) and a key-value map of $\gamma$
//! that nobody observes. That bookkeeping was about 0.3 µs an iteration, against some 4 µs for
//! a pitch car's value and gradient: 4 % of a speed sweep (`docs/performance.md`). [`Lbfgs`]
//! does the same arithmetic in the same order on the same types:
//! - the direction by the two-loop recursion with memory [`MEMORY`] and $\gamma_k =
//!   s_k^Ty_k/y_k^Ty_k$;
//! - argmin's [`MoreThuenteLineSearch`] with its default settings, driven by the loop of
//!   argmin's executor (its `init`, then `next_iter`, `update` and `increment_iter` until it
//!   terminates), on the same [`Problem`];
//! - the curvature pair stored, the oldest dropped from iteration [`MEMORY`] on, with the
//!   gradient at the accepted point that the line search evaluated (argmin's `LBFGS` asks the
//!   problem for it once more, which costs an evaluation on a problem that does not cache);
//! - argmin's stopping rules (gradient norm, cost change) and its line-search failure, a
//!   `SolverExit` whose message starts "Line search terminated with".
//!
//! So it gives argmin's iterates to the bit: the tests (`lbfgs/tests.rs`) hold it to argmin's
//! `LBFGS` on test functions and on the problems that [`crate::minimise`] solves for the thesis's
//! pitch car.

use std::collections::VecDeque;

use argmin::core::{
    ArgminError, CostFunction, Error, Gradient, IterState, Problem, Solver, State,
    TerminationReason, TerminationStatus, KV,
};
use argmin::solver::linesearch::{LineSearch, MoreThuenteLineSearch};
use argmin_math::{ArgminAdd, ArgminDot, ArgminL2Norm, ArgminMul, ArgminScaledAdd, ArgminSub};

/// The number of curvature pairs kept (argmin's `m`).
pub(crate) const MEMORY: usize = 8;

/// argmin's state of an L-BFGS run on parameter and gradient type `P`.
pub(crate) type LbfgsState<P> = IterState<P, P, (), (), (), f64>;

/// L-BFGS with memory [`MEMORY`] and argmin's More-Thuente line search (see the module).
#[derive(Clone)]
pub(crate) struct Lbfgs<P> {
    linesearch: MoreThuenteLineSearch<P, P, f64>,
    tol_grad: f64,
    tol_cost: f64,
    /// The last [`MEMORY`] steps $s_k$ and gradient changes $y_k$, oldest first.
    s: VecDeque<P>,
    y: VecDeque<P>,
}

impl<P> Lbfgs<P> {
    /// Stops when the gradient's norm is below `tol_grad` or the cost changes by less than
    /// `tol_cost` (argmin's `with_tolerance_grad` and `with_tolerance_cost`).
    pub(crate) fn new(tol_grad: f64, tol_cost: f64) -> Self {
        Lbfgs {
            linesearch: MoreThuenteLineSearch::new(),
            tol_grad,
            tol_cost,
            s: VecDeque::with_capacity(MEMORY),
            y: VecDeque::with_capacity(MEMORY),
        }
    }
}

/// argmin's `PotentialBug` error with `text`.
fn bug(text: &str) -> Error {
    ArgminError::PotentialBug { text: text.into() }.into()
}

/// The line search `ls` from `state`, by the loop of argmin's executor (without its timer,
/// observers, checkpoints and interrupt flag, none of which a line search inside L-BFGS uses,
/// and with counting off, argmin's default).
fn line_search<O, P>(
    ls: &mut MoreThuenteLineSearch<P, P, f64>,
    problem: &mut Problem<O>,
    state: LbfgsState<P>,
) -> Result<LbfgsState<P>, Error>
where
    MoreThuenteLineSearch<P, P, f64>: Solver<O, LbfgsState<P>>,
    P: Clone,
{
    let (mut state, _) = ls.init(problem, state)?;
    state.update();
    loop {
        if !state.terminated() {
            if let TerminationStatus::Terminated(reason) = ls.terminate_internal(&state) {
                state = state.terminate_with(reason);
            }
        }
        if state.terminated() {
            return Ok(state);
        }
        let (next, _) = ls.next_iter(problem, state)?;
        state = next;
        state.update();
        state.increment_iter();
        if state.terminated() {
            return Ok(state);
        }
    }
}

impl<O, P> Solver<O, LbfgsState<P>> for Lbfgs<P>
where
    O: CostFunction<Param = P, Output = f64> + Gradient<Param = P, Gradient = P>,
    P: Clone
        + ArgminSub<P, P>
        + ArgminAdd<P, P>
        + ArgminDot<P, f64>
        + ArgminMul<f64, P>
        + ArgminL2Norm<f64>
        + ArgminScaledAdd<P, f64, P>,
{
    fn name(&self) -> &str {
        "L-BFGS"
    }

    fn init(
        &mut self,
        problem: &mut Problem<O>,
        mut state: LbfgsState<P>,
    ) -> Result<(LbfgsState<P>, Option<KV>), Error> {
        let param = state.take_param().ok_or_else(|| {
            Error::from(ArgminError::NotInitialized {
                text: "L-BFGS requires an initial parameter vector".into(),
            })
        })?;
        let cost = state.get_cost();
        let cost = if cost.is_infinite() {
            problem.cost(&param)?
        } else {
            cost
        };
        let grad = match state.take_gradient() {
            Some(g) => g,
            None => problem.gradient(&param)?,
        };
        Ok((state.param(param).cost(cost).gradient(grad), None))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        mut state: LbfgsState<P>,
    ) -> Result<(LbfgsState<P>, Option<KV>), Error> {
        let param = state
            .take_param()
            .ok_or_else(|| bug("L-BFGS: no parameter vector in the state"))?;
        let cur_cost = state.get_cost();
        let prev_grad = state
            .take_gradient()
            .ok_or_else(|| bug("L-BFGS: no gradient in the state"))?;

        let gamma = match (self.s.back(), self.y.back()) {
            (Some(sk), Some(yk)) => sk.dot(yk) / yk.dot(yk),
            _ => 1.0,
        };
        // the two-loop recursion, newest pair first, then oldest first
        let m = self.s.len();
        let mut q = prev_grad.clone();
        let (mut alpha, mut rho) = ([0.0; MEMORY], [0.0; MEMORY]);
        for i in (0..m).rev() {
            let (sk, yk) = (&self.s[i], &self.y[i]);
            let rho_t = 1.0 / yk.dot(sk);
            let alpha_t = sk.dot(&q) * rho_t;
            q = q.sub(&yk.mul(&alpha_t));
            rho[i] = rho_t;
            alpha[i] = alpha_t;
        }
        let mut r = q.mul(&gamma);
        for i in 0..m {
            let (sk, yk) = (&self.s[i], &self.y[i]);
            let beta = yk.dot(&r) * rho[i];
            r = r.add(&sk.mul(&(alpha[i] - beta)));
        }
        let d = r.mul(&-1.0);

        // argmin sets the direction on its template and runs a copy: the same search
        let mut ls = self.linesearch.clone();
        ls.search_direction(d);
        let start = LbfgsState::new()
            .param(param.clone())
            .gradient(prev_grad.clone())
            .cost(cur_cost);
        let mut searched = match line_search(&mut ls, problem, start) {
            Ok(s) => s,
            // the caller's interrupt ends the optimisation, not the line search
            Err(e) if interrupted(&e) => return Err(e),
            Err(e) => {
                return Ok((
                    state.terminate_with(TerminationReason::SolverExit(format!(
                        "Line search terminated with: '{e}'"
                    ))),
                    None,
                ))
            }
        };
        let xk1 = searched
            .take_param()
            .ok_or_else(|| bug("L-BFGS: the line search returned no point"))?;
        let next_cost = searched.get_cost();

        if state.get_iter() >= MEMORY as u64 {
            self.s.pop_front();
            self.y.pop_front();
        }
        // the gradient at the accepted point, which the line search evaluated there (argmin's
        // `LBFGS` asks the problem for it again: the same vector, one more gradient call)
        let grad = match searched.take_gradient() {
            Some(g) => g,
            None => problem.gradient(&xk1)?,
        };
        self.s.push_back(xk1.sub(&param));
        self.y.push_back(grad.sub(&prev_grad));
        Ok((state.param(xk1).cost(next_cost).gradient(grad), None))
    }

    fn terminate(&mut self, state: &LbfgsState<P>) -> TerminationStatus {
        if state
            .get_gradient()
            .is_some_and(|g| g.l2_norm() < self.tol_grad)
        {
            return TerminationStatus::Terminated(TerminationReason::SolverConverged);
        }
        if (state.get_prev_cost() - state.get_cost()).abs() < self.tol_cost {
            return TerminationStatus::Terminated(TerminationReason::SolverConverged);
        }
        TerminationStatus::NotTerminated
    }
}

/// Whether an error out of an evaluation is the caller's interrupt.
fn interrupted(e: &argmin::core::Error) -> bool {
    matches!(
        e.downcast_ref::<crate::OptimError>(),
        Some(crate::OptimError::Response(
            ridehold_response::ResponseError::Interrupted
        ))
    )
}

#[cfg(test)]
mod tests;
