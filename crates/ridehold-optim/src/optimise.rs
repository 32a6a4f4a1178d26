//! Single-objective optimisation of springs and dampers: argmin's L-BFGS on transformed
//! parameters with the exact gradients of `ridehold-response` (`problem.rs`), under bounds and
//! constraints (`solve.rs`); what it returns, and what it flags.

use std::cell::Cell;

use argmin::core::{TerminationReason, TerminationStatus};
use ridehold_response::{Index, Interrupt, Measure, RoadExcitation};
use ridehold_vehicle::VehicleModel;
use serde::Serialize;

use crate::constraints::{Constraint, ConstraintReport, Penalty, Quantity};
use crate::minimise::GRADIENT_TOLERANCE;
use crate::problem::{
    checked_transforms, refused, respond, unconstrained_start, Engine, Kept, Objective, Setup,
    Transform,
};
use crate::qcm::qcm_optimum;
use crate::solve::{reports, solve};
use crate::summary::DesignSummary;
use crate::OptimError;

/// Bounds on one varied parameter \[SI\]; `None` means none (the lower bound is then 0: rates are
/// positive).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Bounds {
    /// Lower bound.
    pub min: Option<f64>,
    /// Upper bound.
    pub max: Option<f64>,
}

/// What to optimise and how.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The index to minimise.
    pub index: Index,
    /// Parameters to vary; `None` for the default: every spring and damper for road holding,
    /// the dampers for comfort (the comfort-optimal spring is zero, Eqs. 3.29, 4.27).
    pub vary: Option<Vec<String>>,
    /// Bounds by parameter name.
    pub bounds: Vec<(String, Bounds)>,
    /// Iteration limit of L-BFGS.
    pub max_iterations: u64,
    /// Start point; `None` starts from the QCM closed-form optimum of every axle.
    pub start: Option<Vec<f64>>,
    /// Inequality constraints `value <= limit` on RMS outputs (travel, tyre loads, the other
    /// index), honoured by an augmented Lagrangian (`constraints.rs`).
    pub constraints: Vec<Constraint>,
    /// Whether to evaluate the vehicle's own design for the report ([`Optimum::initial`]);
    /// `true` by default. A speed sweep whose output does not show it saves one evaluation of
    /// a fixed design per speed (about 4 % of `ridehold sweep`'s time).
    pub report_initial: bool,
    /// Checked before every evaluation: `true` stops the optimisation with
    /// `ResponseError::Interrupted` (Python's Ctrl-C).
    pub interrupt: Option<Interrupt>,
}

impl Options {
    /// Defaults for an index: default parameters, no bounds, 200 iterations, QCM start.
    pub fn new(index: Index) -> Self {
        Options {
            index,
            vary: None,
            bounds: Vec::new(),
            max_iterations: 200,
            start: None,
            constraints: Vec::new(),
            report_initial: true,
            interrupt: None,
        }
    }
}

/// The QCM baseline carried by every result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QcmBaseline {
    /// The per-axle QCM optimum of each varied parameter (Eqs. 3.30, 3.34, 3.35 with 5.22-5.23).
    pub parameters: Vec<(String, f64)>,
    /// The index of *this* model at the QCM values.
    pub j: f64,
    /// Optimum over QCM value, per parameter.
    pub ratios: Vec<(String, f64)>,
    /// $J(\text{QCM values})/J^* - 1$: what using the QCM costs on this model.
    pub penalty: f64,
    /// The constraints the QCM values break (`name <= limit` with its value there): a baseline
    /// that beats a constrained optimum (a negative penalty) does so by breaking these.
    pub violated: Vec<(String, f64)>,
}

/// An optimum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Optimum<V> {
    /// The index minimised.
    pub index: Index,
    /// Its optimal value $J^*$.
    pub j: f64,
    /// Optimal value of each varied parameter.
    pub parameters: Vec<(String, f64)>,
    /// The vehicle at the optimum.
    #[serde(skip)]
    pub vehicle: V,
    /// L-BFGS iterations.
    pub iterations: u64,
    /// Evaluations of $J$ and its gradient (one Lyapunov solve and one adjoint each).
    pub evaluations: u64,
    /// Norm of the gradient of $J^*/J_0$ with respect to the transformed parameters at the end;
    /// NaN when a constrained optimisation ended at a design whose response is certified but
    /// whose gradient is not (then never converged).
    pub gradient_norm: f64,
    /// Whether the first-order (KKT) conditions hold to tolerance: L-BFGS converged on the
    /// (augmented) objective, and with constraints every one is met to $10^{-6}$ of its limit
    /// with complementary multipliers.
    pub converged: bool,
    /// Why it stopped.
    pub termination: String,
    /// Parameters that ended on a bound: within 0.1 % of a given bound, or collapsed towards
    /// the implicit lower bound 0 of a rate.
    pub on_bound: Vec<String>,
    /// Why the optimum is degenerate, with advice; `None` when it is not.
    pub degenerate: Option<String>,
    /// The constraints at the optimum (empty without constraints).
    pub constraints: Vec<ConstraintReport>,
    /// Both indices and the per-wheel values at the optimum.
    pub design: DesignSummary,
    /// The same for the vehicle as given (the user's own design); `None` when
    /// [`Options::report_initial`] is `false`.
    pub initial: Option<DesignSummary>,
    /// The QCM baseline.
    pub qcm: QcmBaseline,
}

/// The default parameters to vary for an index (see [`Options::vary`]).
pub fn default_parameters<V: VehicleModel>(v: &V, index: Index) -> Vec<String> {
    v.design_parameters()
        .iter()
        .filter(|n| match index {
            Index::RoadHolding => n.ends_with("spring_stiffness") || n.ends_with("damping"),
            Index::Comfort | Index::ComfortIso2631 => n.ends_with("damping"),
        })
        .map(|n| n.to_string())
        .collect()
}

/// Minimises $J_1$ or $J_2$ over the chosen springs and dampers.
///
/// # Errors
/// [`OptimError::NotADesignParameter`], [`OptimError::BadBounds`],
/// [`OptimError::BoundOnFixedParameter`], [`OptimError::NothingToVary`],
/// [`OptimError::Repeated`] for a name given twice (to vary, bound or constrain), or the
/// response's errors.
pub fn optimise<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    options: &Options,
) -> Result<Optimum<V>, OptimError> {
    match optimise_with(vehicle, excitation, options, None) {
        Err(OptimError::Infeasible {
            name, limit, value, ..
        }) => least_reachable(vehicle, excitation, options, name, limit, value),
        other => other,
    }
}

/// The refusal of a limit on an index ($J_1$, $J_2$) that the constrained iteration could not
/// meet, with the least value of that index over the varied parameters and their bounds
/// (minimised alone): the augmented Lagrangian's best design is not the least reachable (it
/// weighs the objective too: $J_2$ = 709.6 N where 564.55 N is reached). When the least
/// reachable meets the limit, the limit is not impossible: the constrained optimisation runs
/// again from that design, and its answer stands.
fn least_reachable<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    options: &Options,
    name: String,
    limit: f64,
    value: f64,
) -> Result<Optimum<V>, OptimError> {
    let refusal = |value: f64, least: bool| {
        Err(OptimError::Infeasible {
            name: name.clone(),
            limit,
            value,
            least,
        })
    };
    let index = options
        .constraints
        .iter()
        .find(|c| c.name == name)
        .and_then(|c| match c.quantity {
            Quantity::Rms(Measure::Index(index)) => Some(index),
            _ => None,
        });
    let Some(index) = index else {
        return refusal(value, false);
    };
    let mut alone = options.clone();
    alone.index = index;
    alone.constraints.clear();
    alone.report_initial = false;
    let names: Option<Vec<String>> = Some(
        options
            .vary
            .clone()
            .unwrap_or_else(|| default_parameters(vehicle, options.index)),
    );
    alone.vary = names.clone();
    let Ok(least) = optimise_with(vehicle, excitation, &alone, None) else {
        return refusal(value, false);
    };
    if least.j > limit {
        return refusal(least.j.min(value), true);
    }
    let mut again = options.clone();
    again.vary = names;
    again.start = Some(least.parameters.iter().map(|(_, v)| *v).collect());
    optimise_with(vehicle, excitation, &again, None)
}

/// The engines one optimisation leaves for the next on the same vehicle over the same
/// parameters (a speed sweep's next speed): the optimiser's, and one for each fixed design of
/// the report, the QCM values and the vehicle's own ([`Setup::respond_fixed`]). Boxed: an
/// engine is kilobytes, and the sweep moves them at every speed.
pub(crate) struct Engines<V: VehicleModel> {
    optimiser: Box<Engine<V>>,
    qcm: Option<Box<Engine<V>>>,
    own: Option<Box<Engine<V>>>,
    /// The evaluations' buffers.
    kept: Kept,
}

/// [`optimise`] with the engines in `slot` when it holds them prepared for `vehicle` over the
/// same parameters (moved to `excitation`, [`Engine::set_excitation`]), leaving them in `slot`
/// for the next call: a speed sweep prepares its engines once. Without a slot (one
/// optimisation) the report's fixed designs take the optimiser's engine, and no engine is
/// copied for them.
///
/// # Errors
/// As [`optimise`].
pub(crate) fn optimise_with<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    options: &Options,
    mut slot: Option<&mut Option<Engines<V>>>,
) -> Result<Optimum<V>, OptimError> {
    // the varied names, borrowed from the options when given (a sweep gives them at every
    // speed)
    let default_names;
    let names: &[String] = match &options.vary {
        Some(v) => v,
        None => {
            default_names = default_parameters(vehicle, options.index);
            &default_names
        }
    };
    let transforms = checked_transforms(vehicle, options, names)?;
    let qcm_values = qcm_optimum(vehicle, options.index, names)?;
    let start = match &options.start {
        Some(s) => s.clone(),
        None => qcm_values.clone(),
    };
    let x0 = unconstrained_start(&start, &transforms);
    let weighted = options.index == Index::ComfortIso2631;
    let (mut setup, mut qcm_engine, mut own_engine) = match slot.as_mut().and_then(|s| s.take()) {
        Some(Engines {
            mut optimiser,
            qcm,
            own,
            kept,
        }) if optimiser.parameters().iter().eq(names.iter()) => {
            optimiser.set_excitation(vehicle, excitation, weighted)?;
            let setup =
                Setup::with_engine(vehicle, excitation, names, &transforms, optimiser, kept);
            (setup, qcm, own)
        }
        _ => {
            let setup = Setup::new(vehicle, excitation, names, &transforms, weighted)?;
            (setup, None, None)
        }
    };
    setup.interrupt = options.interrupt;
    // the QCM rates, each at least its lower bound and positive
    let qcm_clamped: Vec<f64> = qcm_values
        .iter()
        .zip(&transforms)
        .map(|(&v, t)| v.max(t.lo).max(f64::MIN_POSITIVE))
        .collect();
    let sweeping = slot.is_some();
    let fixed = |engine: &mut Option<Box<Engine<V>>>, values: &[f64]| {
        if sweeping {
            setup.respond_fixed(engine, values, options.index)
        } else {
            setup.respond_at(values, options.index)
        }
    };
    let j_qcm = if sweeping {
        setup.respond_fixed_index(&mut qcm_engine, &qcm_clamped, options.index)?
    } else {
        options
            .index
            .of(&setup.respond_at(&qcm_clamped, options.index)?)
    };

    // the baseline against the limits: one more evaluation, only when there are limits
    let violated = if options.constraints.is_empty() {
        Vec::new()
    } else {
        let r = setup.respond_at(&qcm_clamped, options.index)?;
        options
            .constraints
            .iter()
            .filter(|c| c.value(&r) > c.limit * (1.0 + 1e-9))
            .map(|c| (c.name.clone(), c.value(&r)))
            .collect()
    };

    let counter = Cell::new(0);
    let objective = Objective::Index(options.index);
    let problem =
        |scale: f64, penalty: Option<Penalty>| setup.problem(objective, scale, penalty, &counter);
    let f0 = setup.value_at(&x0, options.index)?;
    let solved = solve(
        |penalty| problem(f0, penalty),
        x0,
        &options.constraints,
        options.max_iterations,
        None,
    )?;
    let evaluations = counter.get();
    // The final gradient for the report, outside argmin (which may keep its problem).
    let report_counter = Cell::new(0);
    let report = setup.problem(objective, f0, solved.penalty.clone(), &report_counter);
    let x = solved.x;
    // the last inner problem is the report's (the same scale and terms): its evaluation at the
    // optimum when it has one, else one more
    let (g, engine_response) = match solved.at_best {
        Some(((_, _, g), r)) => (g, r),
        None => match report.eval(&x) {
            Ok((_, g)) => {
                let r = report.response.borrow_mut().take();
                (
                    g,
                    r.ok_or(OptimError::Solver("the report has no response".into()))?,
                )
            }
            // the design's response is certified (the constraints were evaluated there), its
            // gradient is not: stationarity cannot be shown, and the design is reported
            // unconverged with an unknown (NaN) gradient norm
            Err(e) if solved.penalty.is_some() && refused(&e) => {
                (vec![f64::NAN; x.len()], report.response_at(&x)?)
            }
            Err(e) => return Err(e),
        },
    };
    let (best, _) = report.vehicle_at(&x)?;
    let best_response = if !weighted && setup.is_second_order() {
        // the engine's own response at the optimum, on the second-order path
        engine_response
    } else {
        respond(&best, excitation, options.index)?
    };
    let j = options.index.of(&best_response);
    let gradient_norm = g.iter().map(|v| v * v).sum::<f64>().sqrt();
    let termination = solved.termination;
    // an uncertified gradient (NaN) shows no stationarity, whatever argmin claimed
    let inner_converged = gradient_norm.is_finite()
        && (matches!(
            termination,
            TerminationStatus::Terminated(TerminationReason::SolverConverged)
        ) || gradient_norm < GRADIENT_TOLERANCE);
    let converged = inner_converged && solved.kkt;
    let parameters: Vec<(String, f64)> = names
        .iter()
        .map(|n| Ok((n.clone(), best.parameter(n)?)))
        .collect::<Result<_, OptimError>>()?;
    let on_bound = on_bound(&parameters, &transforms, &start);
    let comfort = matches!(options.index, Index::Comfort | Index::ComfortIso2631);
    let ratios = parameters
        .iter()
        .zip(&qcm_values)
        .map(|((n, v), q)| (n.clone(), v / q))
        .collect();
    let degenerate = degenerate(vehicle, options, comfort, &on_bound);
    let initial = if options.report_initial {
        let own: Vec<f64> = names
            .iter()
            .map(|n| vehicle.parameter(n))
            .collect::<Result<_, _>>()?;
        Some(DesignSummary::new(vehicle, &fixed(&mut own_engine, &own)?))
    } else {
        None
    };
    drop(report);
    let constraints = reports(&options.constraints, &solved.multipliers, &best_response);
    let design = DesignSummary::new(&best, &best_response);
    if let Some(slot) = slot {
        // the optimum's response, done with: the next speed's evaluations assemble into it
        setup.keep(best_response);
        let (optimiser, kept) = setup.into_engine();
        *slot = Some(Engines {
            optimiser,
            qcm: qcm_engine,
            own: own_engine,
            kept,
        });
    }
    Ok(Optimum {
        index: options.index,
        j,
        parameters,
        vehicle: best.clone(),
        iterations: solved.iterations,
        evaluations,
        gradient_norm,
        converged,
        termination: format!("{termination}"),
        on_bound,
        degenerate,
        constraints,
        design,
        initial,
        qcm: QcmBaseline {
            parameters: names.iter().cloned().zip(qcm_values).collect(),
            j: j_qcm,
            ratios,
            penalty: j_qcm / j - 1.0,
            violated,
        },
    })
}

/// The varied parameters that end on a bound: within 0.1 % of a given bound, or, for the implicit
/// lower bound 0 of a rate, within 0.1 % of their start, or of 1 for a start at 0 (the
/// optimiser's log parameter ran away towards 0).
pub(crate) fn on_bound(
    parameters: &[(String, f64)],
    transforms: &[Transform],
    start: &[f64],
) -> Vec<String> {
    parameters
        .iter()
        .zip(transforms)
        .zip(start)
        .filter(|(((_, v), t), &s)| {
            let near_lo = if t.lo > 0.0 {
                (*v - t.lo) <= 1e-3 * t.lo
            } else {
                // 0.1 % of the start, as for a given bound, or of 1 (SI) for a rate that
                // starts at 0 (a bar), whose start the optimiser moves to 1e-3
                *v <= 1e-3 * s.abs().max(1.0)
            };
            let near_hi = t.hi.is_some_and(|hi| (hi - *v) <= 1e-3 * hi.abs());
            near_lo || near_hi
        })
        .map(|(((n, _), _), _)| n.clone())
        .collect()
}

/// Why an optimum is degenerate, with the advice: an optimum of an objective with a comfort term
/// (`comfort`: $J_1$ or the ISO 2631-1 total, alone or in a Pareto point's weighted sum) whose
/// springs collapse to 0 (the comfort index falls towards 0 as the springs and dampers go to 0
/// while the travel grows without bound; under a travel limit the dampers may hold the travel
/// while a spring still goes to 0), or an anti-roll bar that goes to 0. A rate on a lower bound
/// the user gave is not degenerate.
pub(crate) fn degenerate<V: VehicleModel>(
    vehicle: &V,
    options: &Options,
    comfort: bool,
    on_bound: &[String],
) -> Option<String> {
    let limits_travel = options.constraints.iter().any(|c| {
        matches!(
            c.quantity,
            crate::Quantity::Rms(ridehold_response::Measure::SuspensionDeflection(_))
        )
    });
    let collapsed = |n: &String| {
        options
            .bounds
            .iter()
            .all(|(m, b)| m != n || b.min.is_none_or(|l| l == 0.0))
    };
    let springs: Vec<&String> = on_bound
        .iter()
        .filter(|n| n.ends_with("spring_stiffness") && collapsed(n))
        .collect();
    let wheel = vehicle.contacts().first().map_or("front", |c| c.wheel);
    if comfort && !springs.is_empty() {
        let names = springs
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join(", ");
        let bound = format!("--min {}=VALUE", springs[0]);
        return Some(if limits_travel {
            // the dampers can hold the travel while a spring still goes to 0 (the full car's
            // front spring under a limit on the front travel)
            format!(
                "degenerate: {names} went to 0 although the travel is limited: the dampers hold \
                 the travel and the comfort index still falls as the spring softens; give the \
                 spring a lower bound such as {bound} (from the static sag you accept: the \
                 corner's sprung weight over the sag)"
            )
        } else {
            format!(
                "degenerate: {names} went to 0; the comfort index falls towards 0 as the springs \
                 and dampers soften while the suspension travel grows without bound; give the \
                 springs a lower bound such as {bound} (from the static sag you accept: the \
                 corner's sprung weight over the sag) and limit the travel, such as \
                 --constraint 'suspension_deflection.{wheel}<=0.03' (3 sigma within a 90 mm \
                 bump-stop clearance); a travel limit alone raises the dampers and leaves the \
                 springs at 0"
            )
        });
    }
    let bars: Vec<&String> = on_bound
        .iter()
        .filter(|n| n.ends_with("anti_roll_bar_stiffness") && collapsed(n))
        .collect();
    if !bars.is_empty() {
        return Some(format!(
            "degenerate: {} went to 0: without a bar this index is best, but roll stiffness \
             then comes from the springs alone; give the bar a lower bound (--min) or constrain \
             another output",
            bars.iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    None
}
