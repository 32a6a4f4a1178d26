//! The multi-case objective in the unconstrained variables, for argmin: each case's engine,
//! the mean or the epigraph's terms, and the augmented Lagrangian's.

use std::cell::{Cell, RefCell};

use argmin::core::{CostFunction, Error as ArgminError};
use ridehold_response::{Engine, Index, Measure, ResponseError, RideResponse};
use ridehold_vehicle::VehicleModel;

use super::Aggregate;
use crate::constraints::{Constraint, Penalty};
use crate::problem::{parameter_values, refused, Transform};
use crate::OptimError;

/// One case inside the problem: its engine, its constraints and its last response.
pub(super) struct Term<V: VehicleModel> {
    pub(super) name: String,
    pub(super) share: f64,
    pub(super) engine: Engine<V>,
    pub(super) constraints: Vec<Constraint>,
    pub(super) response: Option<RideResponse>,
}

/// What each case contributes to the objective: $\sum_k a_kI_k$ over indices $I_k$ (one index,
/// or a Pareto front's $wJ_c/r_1 + (1 - w)J_2/r_2$).
#[derive(Debug, Clone)]
pub(crate) struct CaseObjective(pub(crate) Vec<(Index, f64)>);

impl CaseObjective {
    /// The objective of one index.
    pub(crate) fn index(index: Index) -> Self {
        CaseObjective(vec![(index, 1.0)])
    }

    /// Its value for the response `r`.
    pub(crate) fn of(&self, r: &RideResponse) -> f64 {
        self.0.iter().map(|(i, a)| a * i.of(r)).sum()
    }

    /// Its measures, each with its coefficient times `factor`, onto `combination`.
    fn push_into(&self, combination: &mut Vec<(Measure, f64)>, factor: f64) {
        combination.extend(self.0.iter().map(|(i, a)| (Measure::Index(*i), a * factor)));
    }
}

/// The last point evaluated: (y, value, gradient).
pub(super) type Cached = (Vec<f64>, f64, Vec<f64>);

/// The multi-case objective (and its augmented Lagrangian) in the unconstrained variables $y$:
/// the transformed parameters, and $t$ last for the worst case.
pub(super) struct CasesProblem<'a, V: VehicleModel> {
    pub(super) objective: CaseObjective,
    pub(super) aggregate: Aggregate,
    pub(super) transforms: &'a [Transform],
    pub(super) terms: RefCell<Vec<Term<V>>>,
    /// The number of cases.
    pub(super) cases: usize,
    /// The number of limits in each case.
    pub(super) limits: usize,
    /// $J_0$.
    pub(super) scale: f64,
    pub(super) penalty: Option<Penalty>,
    pub(super) cache: RefCell<Option<Cached>>,
    pub(super) evaluations: Cell<u64>,
    /// $|f|$ of the last successful evaluation: the scale of a refused trial's value.
    pub(super) last_value: Cell<f64>,
}

/// The scaled value given to the line search at a trial point whose evaluation is refused as
/// numerically unsound, as a multiple of one plus the last value (as `problem.rs`).
pub(super) const REFUSED_TRIAL: f64 = 1e6;

impl<V: VehicleModel> CasesProblem<'_, V> {
    /// The number of constraints: the epigraph's one per case (worst case), then each limit in
    /// each case.
    pub(super) fn constraint_count(&self) -> usize {
        self.epigraph_count() + self.cases * self.limits
    }

    /// The epigraph's constraints: one per case for the worst case, none for the mean.
    pub(super) fn epigraph_count(&self) -> usize {
        match self.aggregate {
            Aggregate::Worst => self.cases,
            Aggregate::Mean => 0,
        }
    }

    /// Every case's index at the transformed parameters `x` (no gradient).
    pub(super) fn indices(&self, x: &[f64]) -> Result<Vec<f64>, OptimError> {
        let values = parameter_values(self.transforms, x);
        let mut terms = self.terms.borrow_mut();
        terms
            .iter_mut()
            .map(|t| Ok(self.objective.of(&t.engine.response(&values)?)))
            .collect()
    }

    /// The constraints $g \le 0$ at `y`, in [`Self::constraint_count`]'s order.
    pub(super) fn constraints_at(&self, y: &[f64]) -> Result<Vec<f64>, OptimError> {
        let n = self.transforms.len();
        let values = parameter_values(self.transforms, &y[..n]);
        let mut terms = self.terms.borrow_mut();
        let mut epigraph = Vec::new();
        let mut limits = Vec::new();
        for t in terms.iter_mut() {
            let r = t.engine.response(&values)?;
            if self.aggregate == Aggregate::Worst {
                epigraph.push(self.objective.of(&r) / self.scale - y[n]);
            }
            for c in &t.constraints {
                limits.push(c.value(&r) / c.limit - 1.0);
            }
        }
        epigraph.extend(limits);
        Ok(epigraph)
    }

    /// The objective (with the augmented Lagrangian's terms) and its gradient at `y`, cached.
    pub(super) fn evaluate(&self, y: &[f64]) -> Result<(f64, Vec<f64>), OptimError> {
        if let Some((cy, f, g)) = self.cache.borrow().as_ref() {
            if cy.as_slice() == y {
                return Ok((*f, g.clone()));
            }
        }
        let n = self.transforms.len();
        let (values, dtheta): (Vec<f64>, Vec<f64>) = self
            .transforms
            .iter()
            .zip(y)
            .map(|(t, &x)| t.parameter(x))
            .unzip();
        let mut gradient = vec![0.0; y.len()];
        let mut f = if self.aggregate == Aggregate::Worst {
            gradient[n] = 1.0;
            y[n]
        } else {
            0.0
        };
        let mut terms = self.terms.borrow_mut();
        let mut case_gradient = vec![0.0; n];
        for (i, term) in terms.iter_mut().enumerate() {
            let r = term.engine.response(&values)?;
            let j = self.objective.of(&r) / self.scale;
            let mut combination: Vec<(Measure, f64)> = Vec::new();
            match (self.aggregate, &self.penalty) {
                (Aggregate::Mean, _) => {
                    f += term.share * j;
                    self.objective
                        .push_into(&mut combination, term.share / self.scale);
                }
                (Aggregate::Worst, Some(p)) => {
                    let (psi, slope) = p.term(i, j - y[n]);
                    f += psi;
                    gradient[n] -= slope;
                    self.objective
                        .push_into(&mut combination, slope / self.scale);
                }
                (Aggregate::Worst, None) => {}
            }
            if let Some(p) = &self.penalty {
                let k0 = self.epigraph_count() + i * self.limits;
                for (k, c) in term.constraints.iter().enumerate() {
                    let measure = c.measure().of(&r).ok_or(ResponseError::OutOfRange {
                        item: "wheel",
                        index: c.measure().wheel().unwrap_or(0),
                        count: r.wheels.len(),
                    })?;
                    let (psi, slope) = p.term(k0 + k, measure * c.scale() - 1.0);
                    f += psi;
                    if slope != 0.0 {
                        combination.push((c.measure(), slope * c.scale()));
                    }
                }
            }
            combination.retain(|(_, w)| *w != 0.0);
            if !combination.is_empty() {
                term.engine
                    .gradient_into(&combination, &mut case_gradient)?;
                for (g, (cg, d)) in gradient.iter_mut().zip(case_gradient.iter().zip(&dtheta)) {
                    *g += cg * d;
                }
            }
            term.response = Some(r);
        }
        self.evaluations.set(self.evaluations.get() + 1);
        self.last_value.set(f.abs());
        *self.cache.borrow_mut() = Some((y.to_vec(), f, gradient.clone()));
        Ok((f, gradient))
    }

    /// [`Self::evaluate`] for the line search: a refused trial point is a very bad value with
    /// zero slope, so the line search steps back.
    pub(super) fn trial(&self, y: &[f64]) -> Result<(f64, Vec<f64>), ArgminError> {
        match self.evaluate(y) {
            Ok(v) => Ok(v),
            Err(e) if refused(&e) => Ok((
                REFUSED_TRIAL * (1.0 + self.last_value.get()),
                vec![0.0; y.len()],
            )),
            Err(e) => Err(ArgminError::from(e)),
        }
    }
}

impl<V: VehicleModel> CostFunction for &CasesProblem<'_, V> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, y: &Vec<f64>) -> Result<f64, ArgminError> {
        Ok(self.trial(y)?.0)
    }
}

impl<V: VehicleModel> argmin::core::Gradient for &CasesProblem<'_, V> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, y: &Vec<f64>) -> Result<Vec<f64>, ArgminError> {
        Ok(self.trial(y)?.1)
    }
}
