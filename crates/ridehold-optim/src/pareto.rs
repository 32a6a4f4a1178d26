//! The $J_1$-$J_2$ Pareto front (Fig. 3.6).

use std::cell::Cell;

use argmin::core::{TerminationReason, TerminationStatus};
use ridehold_response::{Index, RoadExcitation};
use ridehold_vehicle::VehicleModel;
use serde::Serialize;

use crate::constraints::ConstraintReport;
use crate::optimise::{degenerate, on_bound};
use crate::problem::{parameter_values, respond, transforms, vehicle_at, Objective, Setup};
use crate::solve::{reports, solve};
use crate::summary::DesignSummary;
use crate::{optimise, OptimError, Options};

/// One point of a Pareto front.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParetoPoint {
    /// Weight $w$ of the comfort term in $wJ_1/r_1 + (1 - w)J_2/r_2$.
    pub weight: f64,
    /// $J_1$ [m/s$^2$] at the point.
    pub j1: f64,
    /// $J_2$ \[N\] at the point.
    pub j2: f64,
    /// The ISO 2631-1 vibration total value [m/s$^2$] at the point, when the front's comfort
    /// measure is [`Index::ComfortIso2631`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iso2631_total: Option<f64>,
    /// The varied parameters at the point.
    pub parameters: Vec<(String, f64)>,
    /// Whether L-BFGS reported convergence (and, with constraints, the KKT conditions hold).
    pub converged: bool,
    /// The varied parameters that end on a bound (as [`crate::Optimum::on_bound`], the
    /// road-holding optimum at the front's $w = 0$ end standing for the start).
    pub on_bound: Vec<String>,
    /// Why the point is degenerate, with advice (as [`crate::Optimum::degenerate`]: a spring
    /// gone to 0 under a comfort weight $w > 0$ without a travel limit, or a bar gone to 0);
    /// `None` when it is not.
    pub degenerate: Option<String>,
    /// The constraints at the point.
    pub constraints: Vec<ConstraintReport>,
    /// Per-wheel travel and tyre-load ratio at the point.
    pub design: DesignSummary,
}

/// The $J_1$-$J_2$ Pareto front (Fig. 3.6) by the weighted-sum method on normalised indices:
/// for $w = 0, 1/(N-1), \dots, 1$ minimise $wJ_1/r_1 + (1 - w)J_2/r_2$, both ends included,
/// with $r_1$, $r_2$ the indices at the road-holding optimum (the front's $w = 0$ end), each
/// point warm-started from its neighbour: its design and, under constraints, its augmented
/// Lagrangian's multipliers. `options.index` chooses the comfort measure:
/// [`Index::ComfortIso2631`] puts the ISO 2631-1 weighted total in place of $J_1$ (exact
/// gradients by the composed engine), any other index keeps $J_1$; `options.vary` defaults to
/// the road-holding set. The comfort end without a travel limit is often degenerate (springs
/// towards 0: [`ParetoPoint::degenerate`] says so).
///
/// # Errors
/// Those of [`optimise`]; [`OptimError::BadRange`] for fewer than 2 points; the first point's
/// error (see [`pareto_front_kept`] to keep the others).
pub fn pareto_front<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    options: &Options,
    points: usize,
) -> Result<Vec<ParetoPoint>, OptimError> {
    let mut out = Vec::with_capacity(points);
    pareto_front_kept(vehicle, excitation, options, points, |outcome| {
        out.push(outcome.result?);
        Ok::<(), OptimError>(())
    })?;
    Ok(out)
}

/// One weight of a front and what it gave.
#[derive(Debug)]
pub struct ParetoOutcome {
    /// The comfort weight $w$.
    pub weight: f64,
    /// The point, or the error of its optimisation.
    pub result: Result<ParetoPoint, OptimError>,
}

impl ParetoOutcome {
    /// `converged`, `unconverged`, `infeasible` or `failed`, as a sweep's speeds.
    pub fn status(&self) -> &'static str {
        crate::studies::status(self.result.as_ref().map(|p| p.converged))
    }
}

/// [`pareto_front`] that keeps going past a weight whose optimisation fails: `each` gets every
/// weight, in order, with its point or its error; the next weight starts from the last point
/// found. The road-holding end normalises the front, so its failure ends it.
///
/// # Errors
/// As [`pareto_front`] for the road-holding end; an input error or an interrupt at any weight;
/// `each`'s, which end the front.
pub fn pareto_front_kept<V: VehicleModel, E: From<OptimError>>(
    vehicle: &V,
    excitation: &RoadExcitation,
    options: &Options,
    points: usize,
    mut each: impl FnMut(ParetoOutcome) -> Result<(), E>,
) -> Result<(), E> {
    if !(2..=10_000).contains(&points) {
        return Err(E::from(OptimError::BadRange {
            what: "points".into(),
            reason: format!("needs 2 <= N <= 10000, got {points}"),
        }));
    }
    let mut rh = options.clone();
    rh.index = Index::RoadHolding;
    let anchor = optimise(vehicle, excitation, &rh).map_err(E::from)?;
    let comfort = if options.index == Index::ComfortIso2631 {
        Index::ComfortIso2631
    } else {
        Index::Comfort
    };
    let r = respond(&anchor.vehicle, excitation, comfort).map_err(OptimError::from)?;
    let (r1, r2) = (comfort.of(&r), r.j2);
    let names: Vec<String> = anchor.parameters.iter().map(|(n, _)| n.clone()).collect();
    let anchor_values: Vec<f64> = anchor.parameters.iter().map(|(_, v)| *v).collect();
    let transforms = transforms(&names, &options.bounds)?;
    let mut x: Vec<f64> = anchor
        .parameters
        .iter()
        .zip(&transforms)
        .map(|((_, v), t)| t.unconstrained(*v))
        .collect();
    let pareto_counter = Cell::new(0);
    let mut setup = Setup::new(
        vehicle,
        excitation,
        &names,
        &transforms,
        comfort == Index::ComfortIso2631,
    )?;
    setup.interrupt = options.interrupt;
    // each point starts from the last one's design and multipliers: the front is a continuation
    // in w, and multipliers restarted at 0 let the comfort weight pull a constrained design far
    // off its active limits first (a spring towards 0, where accuracy cannot be certified)
    let mut multipliers: Option<Vec<f64>> = None;
    for i in 0..points {
        let weight = i as f64 / (points - 1) as f64;
        let point = |x: &mut Vec<f64>,
                     multipliers: &mut Option<Vec<f64>>|
         -> Result<ParetoPoint, OptimError> {
            let w = weight;
            let objective = Objective::Weighted { comfort, w, r1, r2 };
            let make = |penalty| setup.problem(objective, 1.0, penalty, &pareto_counter);
            let solved = solve(
                make,
                x.clone(),
                &options.constraints,
                options.max_iterations,
                multipliers.as_deref(),
            )?;
            *multipliers = Some(solved.multipliers.clone());
            let termination = solved.termination;
            *x = solved.x;
            let converged = solved.kkt
                && matches!(
                    termination,
                    TerminationStatus::Terminated(TerminationReason::SolverConverged)
                );
            let (v, _) = vehicle_at(vehicle, &names, &transforms, x)?;
            // by the engine that found the point (the same rounding as the optimisation's own
            // evaluations) on the second-order path
            let rr = setup.respond_at(&parameter_values(&transforms, x), comfort)?;
            let parameters: Vec<(String, f64)> = names
                .iter()
                .map(|n| Ok((n.clone(), v.parameter(n)?)))
                .collect::<Result<_, OptimError>>()?;
            let on_bound = on_bound(&parameters, &transforms, &anchor_values);
            let degenerate = degenerate(vehicle, options, w > 0.0, &on_bound);
            Ok(ParetoPoint {
                weight: w,
                j1: rr.j1,
                j2: rr.j2,
                iso2631_total: rr.iso2631.as_ref().map(|w| w.total),
                parameters,
                converged,
                on_bound,
                degenerate,
                constraints: reports(&options.constraints, &solved.multipliers, &rr),
                design: DesignSummary::new(&v, &rr),
            })
        };
        match point(&mut x, &mut multipliers) {
            Err(e) if i == 0 || !crate::studies::of_the_speed(&e) => return Err(e.into()),
            result => each(ParetoOutcome { weight, result })?,
        }
    }
    Ok(())
}
