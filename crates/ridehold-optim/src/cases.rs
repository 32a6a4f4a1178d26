//! One design for several load cases: the duty cycle's weighted mean of the index, or its worst
//! case, with the constraints held in every case.
//!
//! With cases $i$ of shares $s_i = w_i/\sum_j w_j$, vehicles $V_i$ (the same design parameters
//! $\theta$) and roads, [`Aggregate::Mean`] minimises $\sum_i s_iJ_i(\theta)$ and
//! [`Aggregate::Worst`] minimises $\max_iJ_i(\theta)$ as the epigraph problem
//! $$\min_{\theta,\,t}\ t \quad\text{subject to}\quad J_i(\theta)/J_0 - t \le 0 \ \text{for every } i,$$
//! smooth where the maximum is not ($J_0$ the largest $J_i$ at the start). Every limit
//! $c_k \le \ell_k$ of the options holds in every case: $c_{k,i}(\theta)/\ell_k - 1 \le 0$.
//! Both are solved by the augmented Lagrangian of `constraints.rs` around the L-BFGS of
//! `lbfgs.rs`, with the exact gradient of each case's engine (one adjoint solve per case per
//! evaluation, of the case's weighted sum of measures). At a KKT point of the epigraph problem
//! the multipliers of the cases are the weights of the active cases, summing to 1.

use std::cell::{Cell, RefCell};

use argmin::core::{TerminationReason, TerminationStatus};
use ridehold_response::{Engine, Index, RoadExcitation};
use ridehold_vehicle::VehicleModel;
use serde::Serialize;

use crate::constraints::{Constraint, ConstraintReport};
use crate::error::{refuse_repeats, NameList};
use crate::optimise::{default_parameters, on_bound};
use crate::problem::{checked_transforms, parameter_values, unconstrained_start};
use crate::qcm::qcm_optimum;
use crate::solve::reports;
use crate::summary::DesignSummary;
use crate::{OptimError, Options};

mod driver;
mod front;
mod problem;

use driver::{augmented_lagrangian, Solved};
pub use front::{cases_pareto_front, CasesParetoOutcome, CasesParetoPoint};
pub(crate) use problem::CaseObjective;
use problem::{CasesProblem, Term};

/// One load case: a vehicle (the design's parameters shared with every case) on a road, with its
/// share of the duty cycle.
#[derive(Debug, Clone)]
pub struct LoadCase<V> {
    /// The case's name.
    pub name: String,
    /// Its weight $w_i > 0$ in the duty cycle.
    pub weight: f64,
    /// The vehicle as loaded in this case.
    pub vehicle: V,
    /// The road and speed of this case.
    pub excitation: RoadExcitation,
}

/// How the cases' indices combine into the objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Aggregate {
    /// The weighted mean $\sum_i s_iJ_i$ over the duty cycle.
    Mean,
    /// The worst case $\max_iJ_i$, by its epigraph.
    Worst,
}

/// One case at the multi-case optimum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseOptimum {
    /// The case's name.
    pub name: String,
    /// Its weight.
    pub weight: f64,
    /// Its index at the optimum.
    pub j: f64,
    /// Both indices and the per-wheel values at the optimum.
    pub design: DesignSummary,
    /// The ISO 2631-1 vibration total value [m/s$^2$] at the optimum, when the objective
    /// weighs it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iso2631_total: Option<f64>,
    /// Its index at the vehicle's own design.
    pub j_initial: f64,
    /// The same at the vehicle's own design.
    pub initial: DesignSummary,
    /// The constraints in this case at the optimum.
    pub constraints: Vec<ConstraintReport>,
}

/// The design that minimises the aggregate of the cases' indices.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CasesOptimum {
    /// The index of every case.
    pub index: Index,
    /// How the cases combine.
    pub aggregate: Aggregate,
    /// The aggregate at the optimum: the weighted mean, or the largest case's index.
    pub j: f64,
    /// The aggregate at the vehicles' own design.
    pub j_initial: f64,
    /// The optimal value of each varied parameter.
    pub parameters: Vec<(String, f64)>,
    /// Every case at the optimum.
    pub cases: Vec<CaseOptimum>,
    /// L-BFGS iterations over every inner solve.
    pub iterations: u64,
    /// Evaluations (each one response and one adjoint per case).
    pub evaluations: u64,
    /// Whether the first-order (KKT) conditions hold: every inner solve converged, every
    /// constraint is met to $10^{-6}$, with complementary multipliers.
    pub converged: bool,
    /// Why the last inner solve stopped.
    pub termination: String,
    /// Parameters that ended on a bound.
    pub on_bound: Vec<String>,
}

/// Minimises the weighted mean or the worst case of `options.index` over `cases`, honouring
/// `options.constraints` in every case. `options.start` is the start; without it the start is
/// the cases' QCM values, averaged geometrically with the cases' shares.
///
/// # Errors
/// [`OptimError::BadCase`] without cases, for a weight that is not positive and finite, or for
/// cases of different models; [`OptimError::Repeated`] for a case named twice; the checks and
/// errors of [`crate::optimise`].
pub fn optimise_cases<V: VehicleModel>(
    cases: &[LoadCase<V>],
    options: &Options,
    aggregate: Aggregate,
) -> Result<CasesOptimum, OptimError> {
    optimise_cases_of(
        cases,
        options,
        aggregate,
        CaseObjective::index(options.index),
    )
}

/// [`optimise_cases`] of `objective` in every case (the index of `options.index` decides the
/// engines' weighting and the default parameters only).
pub(crate) fn optimise_cases_of<V: VehicleModel>(
    cases: &[LoadCase<V>],
    options: &Options,
    aggregate: Aggregate,
    objective: CaseObjective,
) -> Result<CasesOptimum, OptimError> {
    let first = check_cases(cases)?;
    let names: Vec<String> = options
        .vary
        .clone()
        .unwrap_or_else(|| default_parameters(first, options.index));
    let transforms = checked_transforms(first, options, &names)?;
    for c in cases {
        for n in &names {
            // exactly the first case's value: the one design every case shares
            if c.vehicle.parameter(n)?.to_bits() != first.parameter(n)?.to_bits() {
                return Err(OptimError::BadCase {
                    name: c.name.clone(),
                    reason: format!(
                        "sets {n} to {}, where the first case has {}: a varied parameter is one design for every case",
                        c.vehicle.parameter(n)?,
                        first.parameter(n)?
                    ),
                });
            }
        }
    }
    let shares = shares(cases);
    let start = match &options.start {
        Some(s) => s.clone(),
        None => qcm_start(cases, &shares, options.index, &names)?,
    };
    let x0 = unconstrained_start(&start, &transforms);
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let weighted = objective.0.iter().any(|(i, _)| *i == Index::ComfortIso2631);
    let terms = cases
        .iter()
        .zip(&shares)
        .map(|(c, &share)| {
            let constraints = options
                .constraints
                .iter()
                .map(|k| Constraint::new(&c.vehicle, &k.name, k.limit))
                .collect::<Result<_, _>>()?;
            Ok(Term {
                name: c.name.clone(),
                share,
                engine: Engine::new(&c.vehicle, &c.excitation, &refs, weighted)?,
                constraints,
                response: None,
            })
        })
        .collect::<Result<Vec<_>, OptimError>>()?;
    let mut problem = CasesProblem {
        objective,
        aggregate,
        transforms: &transforms,
        terms: RefCell::new(terms),
        cases: cases.len(),
        limits: options.constraints.len(),
        scale: 1.0,
        penalty: None,
        cache: RefCell::new(None),
        evaluations: Cell::new(0),
        last_value: Cell::new(1.0),
    };
    let j0 = problem.indices(&x0)?;
    problem.scale = match aggregate {
        Aggregate::Mean => j0.iter().zip(&shares).map(|(j, s)| j * s).sum(),
        Aggregate::Worst => j0.iter().copied().fold(0.0, f64::max),
    };
    let mut y0 = x0;
    if aggregate == Aggregate::Worst {
        // t starts at the largest scaled index: the start is feasible
        y0.push(1.0);
    }
    let solved = augmented_lagrangian(&mut problem, y0, options.max_iterations)?;
    report(cases, &names, &start, &problem, solved, options.index)
}

/// The optimum's report: every case at the optimum `solved` and at its own design.
///
/// # Errors
/// The vehicles' and the engines'.
fn report<V: VehicleModel>(
    cases: &[LoadCase<V>],
    names: &[String],
    start: &[f64],
    problem: &CasesProblem<'_, V>,
    solved: Solved,
    index: Index,
) -> Result<CasesOptimum, OptimError> {
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let values = parameter_values(problem.transforms, &solved.y[..names.len()]);
    let own: Vec<f64> = refs
        .iter()
        .map(|n| cases[0].vehicle.parameter(n))
        .collect::<Result<_, _>>()?;
    let mut terms = problem.terms.borrow_mut();
    let mut out = Vec::with_capacity(cases.len());
    for (i, (c, t)) in cases.iter().zip(terms.iter_mut()).enumerate() {
        let r = t.engine.response(&values)?;
        let r0 = t.engine.response(&own)?;
        let k0 = problem.epigraph_count() + i * problem.limits;
        let multipliers = solved
            .multipliers
            .get(k0..k0 + problem.limits)
            .unwrap_or(&[]);
        out.push(CaseOptimum {
            name: c.name.clone(),
            weight: c.weight,
            j: problem.objective.of(&r),
            design: DesignSummary::new(&c.vehicle.with_parameters(&refs, &values)?, &r),
            iso2631_total: r.iso2631.as_ref().map(|w| w.total),
            j_initial: problem.objective.of(&r0),
            initial: DesignSummary::new(&c.vehicle, &r0),
            constraints: reports(&t.constraints, multipliers, &r),
        });
    }
    let shares = shares(cases);
    let aggregate = |j: &dyn Fn(&CaseOptimum) -> f64| match problem.aggregate {
        Aggregate::Mean => out.iter().zip(&shares).map(|(c, s)| s * j(c)).sum(),
        Aggregate::Worst => out.iter().map(j).fold(f64::NEG_INFINITY, f64::max),
    };
    let parameters: Vec<(String, f64)> = names.iter().cloned().zip(values).collect();
    let converged = solved.kkt
        && matches!(
            solved.termination,
            TerminationStatus::Terminated(TerminationReason::SolverConverged)
        );
    Ok(CasesOptimum {
        index,
        aggregate: problem.aggregate,
        j: aggregate(&|c| c.j),
        j_initial: aggregate(&|c| c.j_initial),
        on_bound: on_bound(&parameters, problem.transforms, start),
        parameters,
        iterations: solved.iterations,
        evaluations: problem.evaluations.get(),
        converged,
        termination: format!("{}", solved.termination),
        cases: out,
    })
}

/// The first case's vehicle, after checking that there are cases, each with a positive weight,
/// a name of its own and the first case's model.
fn check_cases<V: VehicleModel>(cases: &[LoadCase<V>]) -> Result<&V, OptimError> {
    let first = cases.first().ok_or_else(|| OptimError::BadCase {
        name: String::new(),
        reason: "no load case given".into(),
    })?;
    refuse_repeats(NameList::Cases, cases.iter().map(|c| c.name.as_str()))?;
    for c in cases {
        if !(c.weight.is_finite() && c.weight > 0.0) {
            return Err(OptimError::BadCase {
                name: c.name.clone(),
                reason: format!(
                    "the weight must be a positive finite number, got {}",
                    c.weight
                ),
            });
        }
        if c.vehicle.model_name() != first.vehicle.model_name() {
            return Err(OptimError::BadCase {
                name: c.name.clone(),
                reason: format!(
                    "a {} among {} cases: every case is one model",
                    c.vehicle.model_name(),
                    first.vehicle.model_name()
                ),
            });
        }
    }
    Ok(&first.vehicle)
}

/// The shares $s_i = w_i/\sum_j w_j$.
fn shares<V>(cases: &[LoadCase<V>]) -> Vec<f64> {
    let total: f64 = cases.iter().map(|c| c.weight).sum();
    cases.iter().map(|c| c.weight / total).collect()
}

/// The start without one: each parameter's QCM value in every case, averaged geometrically with
/// the cases' shares (a rate whose QCM value is 0, the comfort spring, starts at 0).
fn qcm_start<V: VehicleModel>(
    cases: &[LoadCase<V>],
    shares: &[f64],
    index: Index,
    names: &[String],
) -> Result<Vec<f64>, OptimError> {
    let mut log = vec![0.0; names.len()];
    for (c, s) in cases.iter().zip(shares) {
        for (l, q) in log.iter_mut().zip(qcm_optimum(&c.vehicle, index, names)?) {
            *l += s * q.max(f64::MIN_POSITIVE).ln();
        }
    }
    Ok(log.into_iter().map(f64::exp).collect())
}
