//! Single-objective optimisation of springs and dampers: argmin's L-BFGS on transformed
//! parameters with the exact gradients of `ridehold-response`.

use std::cell::{Cell, RefCell};

use argmin::core::{
    CostFunction, Error as ArgminError, Executor, Gradient, State, TerminationReason,
    TerminationStatus,
};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use ridehold_response::{
    evaluate, index_gradient, measure_gradient, Index, ResponseError, RideResponse, RoadExcitation,
};
use ridehold_vehicle::VehicleModel;
use serde::Serialize;

use crate::constraints::{
    Constraint, ConstraintReport, Penalty, ACTIVE, FEASIBILITY, MAX_PENALTY, OUTER_ITERATIONS,
};
use crate::qcm::qcm_optimum;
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
    /// Norm of the gradient of $J^*/J_0$ with respect to the transformed parameters at the end.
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
    /// The same for the vehicle as given (the user's own design).
    pub initial: DesignSummary,
    /// The QCM baseline.
    pub qcm: QcmBaseline,
}

/// Maps an unconstrained $x$ to a parameter in its bounds: $\theta = l + e^x$ with only a lower
/// bound $l \ge 0$ (log-parameters for $l = 0$), $\theta = l + (u - l)/(1 + e^{-x})$ with both.
#[derive(Debug, Clone, Copy)]
struct Transform {
    lo: f64,
    hi: Option<f64>,
}

impl Transform {
    /// $\theta(x)$ and $d\theta/dx$.
    fn parameter(self, x: f64) -> (f64, f64) {
        match self.hi {
            None => {
                let e = x.exp();
                (self.lo + e, e)
            }
            Some(hi) => {
                // the logistic, from the nearer bound so that neither loses digits: near the
                // lower bound it is lo + (hi - lo) e^x, the log transform, however far hi is
                let w = hi - self.lo;
                let (s, c) = logistic(x);
                let theta = if x <= 0.0 {
                    self.lo + w * s
                } else {
                    hi - w * c
                };
                (theta, w * s * c)
            }
        }
    }

    /// $x(\theta)$, the inverse of [`Self::parameter`], for a start inside the bounds (a start
    /// on a bound moves inside by $10^{-12}$ of the interval or of $\theta$, the smaller).
    fn unconstrained(self, theta: f64) -> f64 {
        match self.hi {
            None => (theta - self.lo).max(1e-9 * theta.abs().max(1.0)).ln(),
            Some(hi) => {
                let floor = 1e-12 * (hi - self.lo).min(theta.abs().max(1.0));
                let below = (theta - self.lo).max(floor);
                let above = (hi - theta).max(floor);
                below.ln() - above.ln()
            }
        }
    }
}

/// $\sigma(x) = 1/(1 + e^{-x})$ and $1 - \sigma(x)$, each without cancellation.
fn logistic(x: f64) -> (f64, f64) {
    if x >= 0.0 {
        let e = (-x).exp();
        (1.0 / (1.0 + e), e / (1.0 + e))
    } else {
        let e = x.exp();
        (e / (1.0 + e), 1.0 / (1.0 + e))
    }
}

/// The last point evaluated: (x, f, gradient).
type Cached = (Vec<f64>, f64, Vec<f64>);

struct Problem<'a, V: VehicleModel> {
    vehicle: &'a V,
    excitation: &'a RoadExcitation,
    index: Index,
    /// `Some((w, r1, r2))`: minimise $wJ_1/r_1 + (1 - w)J_2/r_2$ instead of `index`.
    weighted: Option<(f64, f64, f64)>,
    names: Vec<String>,
    transforms: Vec<Transform>,
    scale: f64,
    /// The augmented Lagrangian's constraint terms, if constrained.
    penalty: Option<Penalty>,
    cache: RefCell<Option<Cached>>,
    evaluations: &'a Cell<u64>,
}

/// The vehicle at transformed parameters `x`, and $d\theta/dx$.
fn vehicle_at<V: VehicleModel>(
    vehicle: &V,
    names: &[String],
    transforms: &[Transform],
    x: &[f64],
) -> Result<(V, Vec<f64>), OptimError> {
    let mut v = vehicle.clone();
    let mut dtheta = Vec::with_capacity(x.len());
    for ((name, t), &xi) in names.iter().zip(transforms).zip(x) {
        let (theta, d) = t.parameter(xi);
        v = v.with_parameter(name, theta)?;
        dtheta.push(d);
    }
    Ok((v, dtheta))
}

impl<V: VehicleModel> Problem<'_, V> {
    fn vehicle_at(&self, x: &[f64]) -> Result<(V, Vec<f64>), OptimError> {
        vehicle_at(self.vehicle, &self.names, &self.transforms, x)
    }

    fn eval(&self, x: &[f64]) -> Result<(f64, Vec<f64>), OptimError> {
        if let Some((cx, c, g)) = self.cache.borrow().as_ref() {
            if cx.as_slice() == x {
                return Ok((*c, g.clone()));
            }
        }
        let (v, dtheta) = self.vehicle_at(x)?;
        let names: Vec<&str> = self.names.iter().map(String::as_str).collect();
        let (value, gradient) = match self.weighted {
            None => {
                let ig = index_gradient(&v, self.excitation, self.index, &names)?;
                (ig.value, ig.gradient)
            }
            Some((w, r1, r2)) => {
                let g1 = index_gradient(&v, self.excitation, Index::Comfort, &names)?;
                let g2 = index_gradient(&v, self.excitation, Index::RoadHolding, &names)?;
                let grad = g1
                    .gradient
                    .iter()
                    .zip(&g2.gradient)
                    .map(|(a, b)| w * a / r1 + (1.0 - w) * b / r2)
                    .collect();
                (w * g1.value / r1 + (1.0 - w) * g2.value / r2, grad)
            }
        };
        self.evaluations.set(self.evaluations.get() + 1);
        let mut f = value / self.scale;
        let mut gradient: Vec<f64> = gradient.iter().map(|g| g / self.scale).collect();
        if let Some(penalty) = &self.penalty {
            for (i, c) in penalty.constraints.iter().enumerate() {
                let m = measure_gradient(&v, self.excitation, c.measure(), &names)?;
                let g = m.value * c.scale() - 1.0;
                let (psi, slope) = penalty.term(i, g);
                f += psi;
                if slope != 0.0 {
                    for (acc, dm) in gradient.iter_mut().zip(&m.gradient) {
                        *acc += slope * c.scale() * dm;
                    }
                }
            }
        }
        let g: Vec<f64> = gradient.iter().zip(&dtheta).map(|(g, d)| g * d).collect();
        *self.cache.borrow_mut() = Some((x.to_vec(), f, g.clone()));
        Ok((f, g))
    }
}

/// The scaled objective ($J/J_0 \approx 1$) given to the line search at a trial point whose
/// evaluation is refused as numerically unsound (see [`Problem::trial`]).
const REFUSED_TRIAL: f64 = 1e6;

impl<V: VehicleModel> Problem<'_, V> {
    /// [`Self::eval`] for the line search: a trial point far outside the physical range (a
    /// step to a damper of $10^{14}$ N s/m under a loose bound) may be refused by the
    /// response as uncertifiable or overflowing; it is then a very bad point with zero slope,
    /// so the line search steps back, instead of ending the optimisation. The optimum itself
    /// is evaluated again for the report, where a refusal is an error.
    fn trial(&self, x: &[f64]) -> Result<(f64, Vec<f64>), ArgminError> {
        match self.eval(x) {
            Ok(v) => Ok(v),
            Err(OptimError::Response(
                ResponseError::Inaccurate { .. }
                | ResponseError::NotFinite { .. }
                | ResponseError::StabilityUncertain { .. }
                | ResponseError::Singular,
            )) => Ok((REFUSED_TRIAL, vec![0.0; x.len()])),
            Err(e) => Err(ArgminError::msg(e.to_string())),
        }
    }
}

impl<V: VehicleModel> CostFunction for Problem<'_, V> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Self::Param) -> Result<f64, ArgminError> {
        Ok(self.trial(x)?.0)
    }
}

impl<V: VehicleModel> Gradient for Problem<'_, V> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, x: &Self::Param) -> Result<Vec<f64>, ArgminError> {
        Ok(self.trial(x)?.1)
    }
}

/// Stop when the scaled objective ($J/J_0 \approx 1$) changes by less than this between
/// iterations: about 450 ulps, above the rounding noise of one evaluation (a few ulps, which
/// depends on the kernels' summation order) and below any change that moves the optimum in its
/// seventh significant digit. A tolerance at the noise level makes the line search hunt in the
/// noise: 37 evaluations instead of 15 for the Table 5.2 optimum.
const COST_TOLERANCE: f64 = 1e-13;

/// Stop when the gradient of $J/J_0$ in the transformed parameters is below this. A step that
/// lowers $J/J_0$ by its rounding noise $\varepsilon_f \approx 10^{-15}$ needs a gradient of at
/// least $\sqrt{2h\varepsilon_f}$, about $4\times10^{-8}$ for a curvature $h \approx 1$: below
/// that the line search cannot see a decrease and bisects in the noise (36 evaluations instead of
/// 9 for the case-3 comfort optimum of Fig. 5.7). At $10^{-7}$ the parameters are within about
/// $10^{-7}/h$ of the optimum in log scale; `converged` uses the same bound.
const GRADIENT_TOLERANCE: f64 = 1e-7;

/// argmin's L-BFGS (memory 8, More-Thuente line search) on `problem` from `x0`: the best point,
/// the number of iterations and why it stopped.
fn minimise<V: VehicleModel>(
    problem: Problem<'_, V>,
    x0: Vec<f64>,
    max_iterations: u64,
) -> Result<(Vec<f64>, u64, TerminationStatus), OptimError> {
    let solver = LBFGS::new(MoreThuenteLineSearch::new(), 8)
        .with_tolerance_grad(GRADIENT_TOLERANCE)
        .map_err(|e| OptimError::Solver(e.to_string()))?
        .with_tolerance_cost(COST_TOLERANCE)
        .map_err(|e| OptimError::Solver(e.to_string()))?;
    let result = Executor::new(problem, solver)
        .configure(|state| state.param(x0.clone()).max_iters(max_iterations))
        .run()
        .map_err(|e| OptimError::Solver(e.to_string()))?;
    let state = result.state();
    Ok((
        state.get_best_param().cloned().unwrap_or(x0),
        state.get_iter(),
        state.get_termination_status().clone(),
    ))
}

/// The default parameters to vary for an index (see [`Options::vary`]).
pub fn default_parameters<V: VehicleModel>(v: &V, index: Index) -> Vec<String> {
    v.design_parameters()
        .iter()
        .filter(|n| match index {
            Index::RoadHolding => n.ends_with("spring_stiffness") || n.ends_with("damping"),
            Index::Comfort => n.ends_with("damping"),
        })
        .map(|n| n.to_string())
        .collect()
}

/// Minimises $J_1$ or $J_2$ over the chosen springs and dampers.
///
/// # Errors
/// [`OptimError::NotADesignParameter`], [`OptimError::BadBounds`],
/// [`OptimError::BoundOnFixedParameter`], [`OptimError::NothingToVary`], or the response's errors.
pub fn optimise<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    options: &Options,
) -> Result<Optimum<V>, OptimError> {
    let names = match &options.vary {
        Some(v) => v.clone(),
        None => default_parameters(vehicle, options.index),
    };
    if names.is_empty() {
        return Err(OptimError::NothingToVary);
    }
    for n in &names {
        if !vehicle.design_parameters().contains(&n.as_str()) {
            return Err(OptimError::NotADesignParameter {
                name: n.clone(),
                model: vehicle.model_name(),
                known: vehicle.design_parameters().join(", "),
            });
        }
    }
    for (n, _) in &options.bounds {
        if !names.contains(n) {
            return Err(OptimError::BoundOnFixedParameter { name: n.clone() });
        }
    }
    let mut transforms = Vec::with_capacity(names.len());
    for n in &names {
        let b = options
            .bounds
            .iter()
            .find(|(m, _)| m == n)
            .map(|(_, b)| *b)
            .unwrap_or_default();
        let lo = b.min.unwrap_or(0.0);
        let bad = |reason: &str| OptimError::BadBounds {
            name: n.clone(),
            reason: reason.into(),
        };
        if !(lo.is_finite() && lo >= 0.0) {
            return Err(bad("the lower bound must be finite and >= 0"));
        }
        if let Some(hi) = b.max {
            if !hi.is_finite() {
                return Err(bad("the upper bound must be finite"));
            }
            if hi <= lo {
                return Err(bad(&format!("min {lo} is not below max {hi}")));
            }
        }
        transforms.push(Transform { lo, hi: b.max });
    }
    let qcm_values = qcm_optimum(vehicle, options.index, &names)?;
    let start = match &options.start {
        Some(s) => s.clone(),
        None => qcm_values.clone(),
    };
    // keep the start strictly inside the bounds
    let x0: Vec<f64> = start
        .iter()
        .zip(&transforms)
        .map(|(&s, t)| {
            let hi = t.hi.unwrap_or(f64::INFINITY);
            // a margin of 0.1 % of the start's own scale, not of the interval: a loose bound
            // (1e12) must not move a start of 1440 to 1e9
            let span = if hi.is_finite() {
                (hi - t.lo).min(s.abs().max(1.0))
            } else {
                s.abs().max(1.0)
            };
            let inside = s.clamp(
                t.lo + 1e-3 * span,
                if hi.is_finite() {
                    hi - 1e-3 * span
                } else {
                    f64::INFINITY
                },
            );
            t.unconstrained(inside)
        })
        .collect();
    let mut qcm_vehicle = vehicle.clone();
    for (n, &v) in names.iter().zip(&qcm_values) {
        let lo = transforms[names.iter().position(|m| m == n).unwrap_or(0)].lo;
        qcm_vehicle = qcm_vehicle.with_parameter(n, v.max(lo).max(f64::MIN_POSITIVE))?;
    }
    let j_qcm = options.index.of(&evaluate(&qcm_vehicle, excitation)?);

    let counter = Cell::new(0);
    let problem = |scale: f64, penalty: Option<Penalty>| Problem {
        vehicle,
        excitation,
        index: options.index,
        weighted: None,
        names: names.clone(),
        transforms: transforms.clone(),
        scale,
        penalty,
        cache: RefCell::new(None),
        evaluations: &counter,
    };
    let (f0, _) = problem(1.0, None).eval(&x0)?;
    let solved = solve(
        |penalty| problem(f0, penalty),
        x0,
        &options.constraints,
        options.max_iterations,
    )?;
    let evaluations = counter.get();
    // The final gradient for the report, outside argmin (which may keep its problem).
    let report_counter = Cell::new(0);
    let report = Problem {
        vehicle,
        excitation,
        index: options.index,
        weighted: None,
        names: names.clone(),
        transforms: transforms.clone(),
        scale: f0,
        penalty: solved.penalty.clone(),
        cache: RefCell::new(None),
        evaluations: &report_counter,
    };
    let x = solved.x;
    let (_, g) = report.eval(&x)?;
    let (best, _) = report.vehicle_at(&x)?;
    let best_response = evaluate(&best, excitation)?;
    let j = options.index.of(&best_response);
    let gradient_norm = g.iter().map(|v| v * v).sum::<f64>().sqrt();
    let termination = solved.termination;
    let inner_converged = matches!(
        termination,
        TerminationStatus::Terminated(TerminationReason::SolverConverged)
    ) || gradient_norm < GRADIENT_TOLERANCE;
    let converged = inner_converged && solved.kkt;
    let parameters: Vec<(String, f64)> = names
        .iter()
        .map(|n| Ok((n.clone(), best.parameter(n)?)))
        .collect::<Result<_, OptimError>>()?;
    let on_bound = on_bound(&parameters, &transforms, &start);
    let ratios = parameters
        .iter()
        .zip(&qcm_values)
        .map(|((n, v), q)| (n.clone(), v / q))
        .collect();
    let degenerate = degenerate(vehicle, options, &on_bound);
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
        constraints: reports(&options.constraints, &solved.multipliers, &best_response),
        design: DesignSummary::new(&best, &best_response),
        initial: DesignSummary::new(vehicle, &evaluate(vehicle, excitation)?),
        qcm: QcmBaseline {
            parameters: names.iter().cloned().zip(qcm_values).collect(),
            j: j_qcm,
            ratios,
            penalty: j_qcm / j - 1.0,
        },
    })
}

/// J1, J2 and the per-wheel RMS values of one design: what every result reports for its optimum
/// and for the user's own design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignSummary {
    /// $J_1$ [m/s$^2$].
    pub j1: f64,
    /// $J_2$ \[N\].
    pub j2: f64,
    /// Per wheel: RMS travel, RMS dynamic tyre load and its ratio to the static load.
    pub wheels: Vec<WheelSummary>,
}

/// The per-wheel part of a [`DesignSummary`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelSummary {
    /// The wheel's name.
    pub wheel: String,
    /// RMS suspension deflection (travel) \[m\].
    pub suspension_deflection_rms: f64,
    /// RMS dynamic tyre load \[N\].
    pub tyre_load_rms: f64,
    /// RMS dynamic tyre load over the static wheel load ([`VehicleModel::static_wheel_loads`]).
    pub tyre_load_ratio: f64,
}

impl DesignSummary {
    /// The summary of `vehicle` from its response `r`.
    pub fn new<V: VehicleModel>(vehicle: &V, r: &RideResponse) -> Self {
        let loads = vehicle.static_wheel_loads();
        DesignSummary {
            j1: r.j1,
            j2: r.j2,
            wheels: r
                .wheels
                .iter()
                .enumerate()
                .map(|(i, w)| WheelSummary {
                    wheel: w.wheel.clone(),
                    suspension_deflection_rms: w.suspension_deflection_rms,
                    tyre_load_rms: w.tyre_load_rms,
                    tyre_load_ratio: w.tyre_load_rms / loads.get(i).copied().unwrap_or(f64::NAN),
                })
                .collect(),
        }
    }
}

/// What [`solve`] found.
struct Solved {
    x: Vec<f64>,
    iterations: u64,
    termination: TerminationStatus,
    /// The final augmented Lagrangian (its multipliers and penalty), if constrained.
    penalty: Option<Penalty>,
    multipliers: Vec<f64>,
    /// Feasibility and complementarity hold (always true without constraints).
    kkt: bool,
}

/// Minimises the problem that `make` builds (with the augmented Lagrangian's terms when there are
/// constraints, `constraints.rs`) from `x0`.
fn solve<'a, V: VehicleModel + 'a>(
    make: impl Fn(Option<Penalty>) -> Problem<'a, V>,
    x0: Vec<f64>,
    constraints: &[Constraint],
    max_iterations: u64,
) -> Result<Solved, OptimError> {
    if constraints.is_empty() {
        let (x, iterations, termination) = minimise(make(None), x0, max_iterations)?;
        return Ok(Solved {
            x,
            iterations,
            termination,
            penalty: None,
            multipliers: Vec::new(),
            kkt: true,
        });
    }
    let mut penalty = Penalty {
        constraints: constraints.to_vec(),
        multipliers: vec![0.0; constraints.len()],
        mu: 10.0,
    };
    let mut x = x0;
    let mut iterations = 0;
    let mut previous_violation = f64::INFINITY;
    let mut last = None;
    for _ in 0..OUTER_ITERATIONS {
        let (next, its, termination) = minimise(make(Some(penalty.clone())), x, max_iterations)?;
        x = next;
        iterations += its;
        // the constraints at the inner optimum, from one evaluation of every measure
        let probe = make(None);
        let (v, _) = probe.vehicle_at(&x)?;
        let r = evaluate(&v, probe.excitation)?;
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
        last = Some((g, termination, at_inner));
        if kkt {
            break;
        }
        if violation > 0.25 * previous_violation {
            penalty.mu = (penalty.mu * 10.0).min(MAX_PENALTY);
        }
        previous_violation = violation;
    }
    let Some((g, termination, at_inner)) = last else {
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
        kkt: complementarity <= FEASIBILITY,
    })
}

/// The constraints at the final design.
fn reports(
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

/// The varied parameters that end on a bound: within 0.1 % of a given bound, or, for the implicit
/// lower bound 0 of a rate, collapsed below $10^{-6}$ of their start (the optimiser's log
/// parameter ran away towards 0).
fn on_bound(parameters: &[(String, f64)], transforms: &[Transform], start: &[f64]) -> Vec<String> {
    parameters
        .iter()
        .zip(transforms)
        .zip(start)
        .filter(|(((_, v), t), &s)| {
            let near_lo = if t.lo > 0.0 {
                (*v - t.lo) <= 1e-3 * t.lo
            } else {
                *v <= 1e-6 * s.abs().max(f64::MIN_POSITIVE)
            };
            let near_hi = t.hi.is_some_and(|hi| (hi - *v) <= 1e-3 * hi.abs());
            near_lo || near_hi
        })
        .map(|(((n, _), _), _)| n.clone())
        .collect()
}

/// Why an optimum is degenerate, with the advice: a comfort optimum whose springs collapse to 0
/// without a travel constraint ($J_1 \to 0$ as the springs and dampers go to 0 while the travel
/// grows without bound), or an anti-roll bar that goes to 0.
fn degenerate<V: VehicleModel>(
    vehicle: &V,
    options: &Options,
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
    if options.index == Index::Comfort && !springs.is_empty() && !limits_travel {
        return Some(format!(
            "degenerate: {} went to 0; J1 falls towards 0 as the springs and dampers soften while \
             the suspension travel grows without bound; add a travel limit such as \
             --constraint 'suspension_deflection.{wheel}<=0.03' (3 sigma within a 90 mm bump-stop \
             clearance)",
            springs
                .iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ));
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

/// One point of a Pareto front.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParetoPoint {
    /// Weight $w$ of the comfort term in $wJ_1/r_1 + (1 - w)J_2/r_2$.
    pub weight: f64,
    /// $J_1$ [m/s$^2$] at the point.
    pub j1: f64,
    /// $J_2$ \[N\] at the point.
    pub j2: f64,
    /// The varied parameters at the point.
    pub parameters: Vec<(String, f64)>,
    /// Whether L-BFGS reported convergence (and, with constraints, the KKT conditions hold).
    pub converged: bool,
    /// The constraints at the point.
    pub constraints: Vec<ConstraintReport>,
    /// Per-wheel travel and tyre-load ratio at the point.
    pub design: DesignSummary,
}

/// The $J_1$-$J_2$ Pareto front (Fig. 3.6) by the weighted-sum method on normalised indices:
/// for $w = 0, 1/N, \dots, (N-1)/N$ minimise $wJ_1/r_1 + (1 - w)J_2/r_2$, with $r_1$, $r_2$ the
/// indices at the road-holding optimum (the front's $w = 0$ end), each point warm-started from
/// its neighbour. `options.index` is ignored; `options.vary` defaults to the road-holding set.
///
/// # Errors
/// Those of [`optimise`]; [`OptimError::BadRange`] for fewer than 2 points.
pub fn pareto_front<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    options: &Options,
    points: usize,
) -> Result<Vec<ParetoPoint>, OptimError> {
    if !(2..=10_000).contains(&points) {
        return Err(OptimError::BadRange {
            what: "--points".into(),
            reason: format!("needs 2 <= N <= 10000, got {points}"),
        });
    }
    let mut rh = options.clone();
    rh.index = Index::RoadHolding;
    let anchor = optimise(vehicle, excitation, &rh)?;
    let r = evaluate(&anchor.vehicle, excitation)?;
    let (r1, r2) = (r.j1, r.j2);
    let names: Vec<String> = anchor.parameters.iter().map(|(n, _)| n.clone()).collect();
    let transforms: Vec<Transform> = names
        .iter()
        .map(|n| {
            let b = options
                .bounds
                .iter()
                .find(|(m, _)| m == n)
                .map(|(_, b)| *b)
                .unwrap_or_default();
            Transform {
                lo: b.min.unwrap_or(0.0),
                hi: b.max,
            }
        })
        .collect();
    let mut x: Vec<f64> = anchor
        .parameters
        .iter()
        .zip(&transforms)
        .map(|((_, v), t)| t.unconstrained(*v))
        .collect();
    let mut out = Vec::with_capacity(points);
    let pareto_counter = Cell::new(0);
    for i in 0..points {
        let w = i as f64 / points as f64;
        let make = |penalty| Problem {
            vehicle,
            excitation,
            index: Index::RoadHolding,
            weighted: Some((w, r1, r2)),
            names: names.clone(),
            transforms: transforms.clone(),
            scale: 1.0,
            penalty,
            cache: RefCell::new(None),
            evaluations: &pareto_counter,
        };
        let solved = solve(make, x, &options.constraints, options.max_iterations)?;
        let (best, termination) = (solved.x, solved.termination);
        x = best;
        let converged = solved.kkt
            && matches!(
                termination,
                TerminationStatus::Terminated(TerminationReason::SolverConverged)
            );
        let (v, _) = vehicle_at(vehicle, &names, &transforms, &x)?;
        let rr = evaluate(&v, excitation)?;
        let parameters = names
            .iter()
            .map(|n| Ok((n.clone(), v.parameter(n)?)))
            .collect::<Result<_, OptimError>>()?;
        out.push(ParetoPoint {
            weight: w,
            j1: rr.j1,
            j2: rr.j2,
            parameters,
            converged,
            constraints: reports(&options.constraints, &solved.multipliers, &rr),
            design: DesignSummary::new(&v, &rr),
        });
    }
    Ok(out)
}
