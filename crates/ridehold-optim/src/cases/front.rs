//! The $J_1$-$J_2$ Pareto front of one design over several load cases: each point the
//! multi-case optimum of the front's weighted sum in every case, aggregated as the cases are.

use ridehold_response::Index;
use ridehold_vehicle::VehicleModel;
use serde::Serialize;

use super::{optimise_cases, optimise_cases_of, Aggregate, CaseObjective, CaseOptimum, LoadCase};
use crate::{OptimError, Options};

/// One point of a multi-case front.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CasesParetoPoint {
    /// The comfort weight $w$.
    pub weight: f64,
    /// The comfort measure aggregated over the cases ($J_1$ or the ISO 2631-1 total): the
    /// weighted mean, or the largest case's.
    pub comfort: f64,
    /// $J_2$ aggregated likewise \[N\].
    pub j2: f64,
    /// The varied parameters at the point.
    pub parameters: Vec<(String, f64)>,
    /// Whether the multi-case optimum is a KKT point.
    pub converged: bool,
    /// Every case at the point (its `j` the front's weighted sum).
    pub cases: Vec<CaseOptimum>,
}

/// One weight of a multi-case front and what it gave.
#[derive(Debug)]
pub struct CasesParetoOutcome {
    /// The comfort weight $w$.
    pub weight: f64,
    /// The point, or the error of its optimisation.
    pub result: Result<CasesParetoPoint, OptimError>,
}

impl CasesParetoOutcome {
    /// `converged`, `unconverged`, `infeasible` or `failed`, as a sweep's speeds.
    pub fn status(&self) -> &'static str {
        crate::studies::status(self.result.as_ref().map(|p| p.converged))
    }
}

/// The multi-case front: for $w = 0, 1/(N-1), \dots, 1$ the design that minimises the
/// aggregate (`aggregate`) over `cases` of $wJ_c/r_1 + (1 - w)J_2/r_2$, with $r_1$, $r_2$ the
/// aggregated comfort measure and $J_2$ at the multi-case road-holding optimum (the $w = 0$
/// end), each point started from the last one found; the limits of `options` hold in every
/// case. `options.index` chooses the comfort measure as [`crate::pareto_front`] does. `each` gets
/// every weight with its point or its error (as [`crate::pareto_front_kept`]).
///
/// # Errors
/// [`OptimError::BadRange`] for fewer than 2 or more than 10 000 points; the road-holding
/// end's errors; an input error or an interrupt at any weight; `each`'s.
pub fn cases_pareto_front<V: VehicleModel, E: From<OptimError>>(
    cases: &[LoadCase<V>],
    options: &Options,
    aggregate: Aggregate,
    points: usize,
    mut each: impl FnMut(CasesParetoOutcome) -> Result<(), E>,
) -> Result<(), E> {
    if !(2..=10_000).contains(&points) {
        return Err(E::from(OptimError::BadRange {
            what: "points".into(),
            reason: format!("needs 2 <= N <= 10000, got {points}"),
        }));
    }
    let comfort = if options.index == Index::ComfortIso2631 {
        Index::ComfortIso2631
    } else {
        Index::Comfort
    };
    let mut road_holding = options.clone();
    road_holding.index = Index::RoadHolding;
    let anchor = optimise_cases(cases, &road_holding, aggregate)?;
    let mut opts = options.clone();
    opts.vary = Some(anchor.parameters.iter().map(|(n, _)| n.clone()).collect());
    opts.start = Some(anchor.parameters.iter().map(|(_, v)| *v).collect());
    // the aggregated comfort measure at the anchor's design
    let names: Vec<&str> = anchor.parameters.iter().map(|(n, _)| n.as_str()).collect();
    let values: Vec<f64> = anchor.parameters.iter().map(|(_, v)| *v).collect();
    let mut comforts = Vec::with_capacity(cases.len());
    for c in cases {
        let v = c
            .vehicle
            .with_parameters(&names, &values)
            .map_err(OptimError::from)?;
        let r = crate::problem::respond(&v, &c.excitation, comfort).map_err(OptimError::from)?;
        comforts.push((c.weight, comfort.of(&r)));
    }
    let r1 = aggregated(aggregate, &comforts);
    let r2 = anchor.j;
    for i in 0..points {
        let weight = i as f64 / (points - 1) as f64;
        let objective = CaseObjective(vec![
            (comfort, weight / r1),
            (Index::RoadHolding, (1.0 - weight) / r2),
        ]);
        let result = optimise_cases_of(cases, &opts, aggregate, objective).map(|o| {
            let of = |m: &dyn Fn(&CaseOptimum) -> f64| {
                let weighted: Vec<(f64, f64)> = o.cases.iter().map(|c| (c.weight, m(c))).collect();
                aggregated(aggregate, &weighted)
            };
            CasesParetoPoint {
                weight,
                comfort: of(&|c| match comfort {
                    Index::ComfortIso2631 => c.iso2631_total.unwrap_or(f64::NAN),
                    _ => c.design.j1,
                }),
                j2: of(&|c| c.design.j2),
                parameters: o.parameters.clone(),
                converged: o.converged,
                cases: o.cases,
            }
        });
        match result {
            Err(e) if i == 0 || !crate::studies::of_the_speed(&e) => return Err(e.into()),
            Ok(p) => {
                opts.start = Some(p.parameters.iter().map(|(_, v)| *v).collect());
                each(CasesParetoOutcome {
                    weight,
                    result: Ok(p),
                })?;
            }
            Err(e) => each(CasesParetoOutcome {
                weight,
                result: Err(e),
            })?,
        }
    }
    Ok(())
}

/// The values of `weighted` (weight, value) as `aggregate` combines the cases: the mean with
/// the cases' shares, or the largest.
fn aggregated(aggregate: Aggregate, weighted: &[(f64, f64)]) -> f64 {
    match aggregate {
        Aggregate::Mean => {
            let total: f64 = weighted.iter().map(|(w, _)| w).sum();
            weighted.iter().map(|(w, j)| w / total * j).sum()
        }
        Aggregate::Worst => weighted
            .iter()
            .map(|(_, j)| *j)
            .fold(f64::NEG_INFINITY, f64::max),
    }
}
