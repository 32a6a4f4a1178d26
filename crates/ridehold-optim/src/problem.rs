//! The problem argmin minimises: the varied parameters mapped to unconstrained variables
//! ([`Transform`]), $J/J_0$ (or a weighted sum, or an augmented Lagrangian) and its exact
//! gradient in those variables, with one evaluation cached for argmin's separate cost and
//! gradient calls (argmin's L-BFGS on it: `minimise.rs`).

use std::cell::{Cell, RefCell};
use std::marker::PhantomData;

use argmin::core::{CostFunction, Error as ArgminError, Gradient};
pub(crate) use ridehold_response::Engine;
use ridehold_response::{
    evaluate, evaluate_weighted, Index, Interrupt, Measure, ResponseError, RideResponse,
    RoadExcitation,
};
use ridehold_vehicle::{VehicleError, VehicleModel};

use crate::constraints::Penalty;
use crate::error::{refuse_repeats, NameList};
use crate::point::Coordinates;
use crate::OptimError;

mod setup;
pub(crate) use setup::{Kept, Setup};

/// The transforms of the varied `names` under `bounds`, validated: a lower bound finite and
/// $\ge 0$ (0 when none), an upper bound finite and above it.
///
/// # Errors
/// [`OptimError::BadBounds`].
pub(crate) fn transforms(
    names: &[String],
    bounds: &[(String, crate::Bounds)],
) -> Result<Vec<Transform>, OptimError> {
    let mut out = Vec::with_capacity(names.len());
    for n in names {
        let b = bounds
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
        out.push(Transform { lo, hi: b.max });
    }
    Ok(out)
}

/// The transforms of the varied `names` of `vehicle` under `options`' bounds, after the checks
/// every optimisation makes: something to vary, no name given twice (to vary, bound or
/// constrain), only design parameters varied, bounds only on varied parameters.
///
/// # Errors
/// [`OptimError::NothingToVary`], [`OptimError::Repeated`],
/// [`OptimError::NotADesignParameter`], [`OptimError::BoundOnFixedParameter`],
/// [`OptimError::BadBounds`].
pub(crate) fn checked_transforms<V: VehicleModel>(
    vehicle: &V,
    options: &crate::Options,
    names: &[String],
) -> Result<Vec<Transform>, OptimError> {
    if names.is_empty() {
        return Err(OptimError::NothingToVary);
    }
    refuse_repeats(NameList::Varied, names.iter().map(String::as_str))?;
    refuse_repeats(
        NameList::Bounds,
        options.bounds.iter().map(|(n, _)| n.as_str()),
    )?;
    refuse_repeats(
        NameList::Constraints,
        options.constraints.iter().map(|c| c.name.as_str()),
    )?;
    for n in names {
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
    transforms(names, &options.bounds)
}

/// The unconstrained start $x_0$ of the parameter values `start`, each moved strictly inside
/// its bounds first (by 0.1 % of the start's own scale, or of the interval when that is
/// smaller).
pub(crate) fn unconstrained_start(start: &[f64], transforms: &[Transform]) -> Vec<f64> {
    start
        .iter()
        .zip(transforms)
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
        .collect()
}

/// Maps an unconstrained $x$ to a parameter in its bounds: $\theta = l + e^x$ with only a lower
/// bound $l \ge 0$ (log-parameters for $l = 0$), $\theta = l + (u - l)/(1 + e^{-x})$ with both.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Transform {
    pub(crate) lo: f64,
    pub(crate) hi: Option<f64>,
}

impl Transform {
    /// $\theta(x)$ and $d\theta/dx$.
    pub(crate) fn parameter(self, x: f64) -> (f64, f64) {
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
    pub(crate) fn unconstrained(self, theta: f64) -> f64 {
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

/// What a [`Problem`] minimises (before scaling by $J_0$ and adding constraint terms).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Objective {
    /// One index.
    Index(Index),
    /// $wJ_c/r_1 + (1 - w)J_2/r_2$ (a point of the Pareto front), $J_c$ the comfort index
    /// `comfort` ($J_1$ or the ISO 2631-1 total).
    Weighted {
        comfort: Index,
        w: f64,
        r1: f64,
        r2: f64,
    },
}

/// The response of `vehicle` on `excitation` with what `index` needs: the ISO 2631-1 weighted
/// values for [`Index::ComfortIso2631`].
///
/// # Errors
/// The response's.
pub(crate) fn respond<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    index: Index,
) -> Result<RideResponse, ResponseError> {
    if index == Index::ComfortIso2631 {
        evaluate_weighted(vehicle, excitation)
    } else {
        evaluate(vehicle, excitation)
    }
}

/// The last point evaluated: (x, f, gradient).
pub(crate) type Cached = (Vec<f64>, f64, Vec<f64>);

pub(crate) struct Problem<'a, V: VehicleModel> {
    pub(crate) vehicle: &'a V,
    pub(crate) excitation: &'a RoadExcitation,
    pub(crate) objective: Objective,
    /// The varied parameters and their transforms, the [`Setup`]'s (borrowed: a speed sweep
    /// builds two problems at every speed).
    pub(crate) names: &'a [String],
    pub(crate) transforms: &'a [Transform],
    pub(crate) scale: f64,
    /// The augmented Lagrangian's constraint terms, if constrained.
    pub(crate) penalty: Option<Penalty>,
    pub(crate) cache: RefCell<Option<Cached>>,
    /// The response at the cached point.
    pub(crate) response: RefCell<Option<RideResponse>>,
    /// Whether the last trial point was refused (see [`Problem::trial`]).
    pub(crate) last_refused: Cell<bool>,
    /// $|f|$ of the last successful evaluation (1 before the first): the scale of a refused
    /// trial's value.
    pub(crate) last_value: Cell<f64>,
    /// The buffers of an evaluation, the [`Setup`]'s.
    pub(crate) buffers: &'a RefCell<Buffers>,
    pub(crate) evaluations: &'a Cell<u64>,
    /// The prepared engine, shared by every problem of the optimisation: every value and
    /// gradient.
    pub(crate) evaluator: &'a RefCell<Box<Engine<V>>>,
    /// The caller's interrupt, checked before every evaluation.
    pub(crate) interrupt: Option<Interrupt>,
}

/// The parameter values $\theta$ at the transformed parameters `x`.
pub(crate) fn parameter_values(transforms: &[Transform], x: &[f64]) -> Vec<f64> {
    let mut values = Vec::with_capacity(x.len());
    parameter_values_into(transforms, x, &mut values);
    values
}

/// [`parameter_values`] written into `values` (cleared first), without allocation once it has
/// the room.
pub(crate) fn parameter_values_into(transforms: &[Transform], x: &[f64], values: &mut Vec<f64>) {
    values.clear();
    values.extend(transforms.iter().zip(x).map(|(t, &xi)| t.parameter(xi).0));
}

/// The vehicle at transformed parameters `x`, and $d\theta/dx$.
pub(crate) fn vehicle_at<V: VehicleModel>(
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
    pub(crate) fn vehicle_at(&self, x: &[f64]) -> Result<(V, Vec<f64>), OptimError> {
        vehicle_at(self.vehicle, self.names, self.transforms, x)
    }

    /// Every measure at `x`, for the constraints of the augmented Lagrangian: by the engine on
    /// the second-order path (the rounding of the optimisation's own evaluations), else from
    /// the vehicle at `x` ([`evaluate`]).
    ///
    /// # Errors
    /// The vehicle's and the response's.
    pub(crate) fn response_at(&self, x: &[f64]) -> Result<RideResponse, OptimError> {
        if let Engine::SecondOrder(e) = &mut **self.evaluator.borrow_mut() {
            let values = parameter_values(self.transforms, x);
            return Ok(e.response(&values)?);
        }
        let (v, _) = self.vehicle_at(x)?;
        Ok(evaluate(&v, self.excitation)?)
    }

    /// The scaled objective and its gradient at `x` (the report's).
    ///
    /// # Errors
    /// As [`Self::value`].
    pub(crate) fn eval(&self, x: &[f64]) -> Result<(f64, Vec<f64>), OptimError> {
        let f = self.value(x)?;
        let g = self
            .cache
            .borrow()
            .as_ref()
            .map(|(_, _, g)| g.clone())
            .unwrap_or_default();
        Ok((f, g))
    }

    /// The scaled objective at `x`, its gradient and the response kept in [`Self::cache`] and
    /// [`Self::response`] (the previous point's buffers reused: an evaluation allocates nothing
    /// once the first has run). On an error both are cleared.
    ///
    /// # Errors
    /// The vehicle's and the response's, and [`ResponseError::OutOfRange`] for a measure of a
    /// wheel the model does not have.
    pub(crate) fn value(&self, x: &[f64]) -> Result<f64, OptimError> {
        if self.interrupt.is_some_and(Interrupt::requested) {
            return Err(ResponseError::Interrupted.into());
        }
        if let Some((cx, c, _)) = self.cache.borrow().as_ref() {
            if cx.as_slice() == x {
                return Ok(*c);
            }
        }
        let result = self.evaluate_into(x);
        if result.is_err() {
            *self.cache.borrow_mut() = None;
            *self.response.borrow_mut() = None;
        }
        result
    }

    fn evaluate_into(&self, x: &[f64]) -> Result<f64, OptimError> {
        let mut buffers = self.buffers.borrow_mut();
        let b = &mut *buffers;
        b.values.clear();
        b.dtheta.clear();
        for (t, &xi) in self.transforms.iter().zip(x) {
            let (theta, d) = t.parameter(xi);
            b.values.push(theta);
            b.dtheta.push(d);
        }
        let mut ev = self.evaluator.borrow_mut();
        let r = match self.response.borrow_mut().take() {
            Some(mut r) => {
                ev.response_into(&b.values, &mut r)?;
                r
            }
            None => ev.response(&b.values)?,
        };
        // the objective and the active constraint terms as one weighted sum of measures, so
        // that one adjoint solve gives the whole gradient
        let combination = &mut b.combination;
        combination.clear();
        match self.objective {
            Objective::Index(index) => combination.push((Measure::Index(index), 1.0 / self.scale)),
            Objective::Weighted { comfort, w, r1, r2 } => {
                combination.push((Measure::Index(comfort), w / (r1 * self.scale)));
                combination.push((
                    Measure::Index(Index::RoadHolding),
                    (1.0 - w) / (r2 * self.scale),
                ));
            }
        }
        let measure = |m: Measure| {
            m.of(&r).ok_or_else(|| {
                OptimError::from(ResponseError::OutOfRange {
                    item: "wheel",
                    index: m.wheel().unwrap_or(0),
                    count: r.wheels.len(),
                })
            })
        };
        let mut f = 0.0;
        for &(m, w) in combination.iter() {
            f += w * measure(m)?;
        }
        if let Some(penalty) = &self.penalty {
            for (i, c) in penalty.constraints.iter().enumerate() {
                let g = measure(c.measure())? * c.scale() - 1.0;
                let (psi, slope) = penalty.term(i, g);
                f += psi;
                if slope != 0.0 {
                    combination.push((c.measure(), slope * c.scale()));
                }
            }
        }
        b.gradient.clear();
        b.gradient.resize(x.len(), 0.0);
        ev.gradient_into(combination, &mut b.gradient)?;
        self.evaluations.set(self.evaluations.get() + 1);
        self.last_value.set(f.abs());
        let scaled = b.gradient.iter().zip(&b.dtheta).map(|(g, d)| g * d);
        let mut cache = self.cache.borrow_mut();
        match cache.as_mut() {
            Some((cx, cf, cg)) => {
                cx.clear();
                cx.extend_from_slice(x);
                *cf = f;
                cg.clear();
                cg.extend(scaled);
            }
            None => *cache = Some((x.to_vec(), f, scaled.collect())),
        }
        *self.response.borrow_mut() = Some(r);
        Ok(f)
    }
}

/// The buffers of [`Problem::value`], kept between evaluations.
#[derive(Debug, Default)]
pub(crate) struct Buffers {
    values: Vec<f64>,
    dtheta: Vec<f64>,
    combination: Vec<(Measure, f64)>,
    gradient: Vec<f64>,
}

/// What the line search gets at a trial point ([`Problem::trial`]).
enum Trial {
    /// Evaluated: the value and gradient are in the cache.
    Evaluated(f64),
    /// Refused: a very bad value with zero slope.
    Refused(f64),
}

/// The scaled objective ($J/J_0 \approx 1$) given to the line search at a trial point whose
/// evaluation is refused as numerically unsound (see [`Problem::trial`]), as a multiple of
/// one plus the last value evaluated (an augmented objective can grow large).
const REFUSED_TRIAL: f64 = 1e6;

/// Whether `e` refuses a design as numerically unsound (uncertifiable, overflowing, not
/// stable to certainty, singular, or a step so long that a rate's transform underflows to
/// exactly 0) rather than reporting a bad input: the line search steps back from such a trial
/// point ([`Problem::trial`]), and the constrained driver ends its iteration there.
pub(crate) fn refused(e: &OptimError) -> bool {
    matches!(
        e,
        OptimError::Response(
            ResponseError::Inaccurate { .. }
                | ResponseError::NotFinite { .. }
                | ResponseError::StabilityUncertain { .. }
                | ResponseError::Singular
                | ResponseError::Vehicle(VehicleError::NotPositive { .. }),
        )
    )
}

impl<V: VehicleModel> Problem<'_, V> {
    /// [`Self::value`] for the line search: a trial point far outside the physical range (a
    /// step to a damper of $10^{14}$ N s/m under a loose bound) may be refused by the
    /// response as uncertifiable or overflowing; it is then a very bad point with zero slope,
    /// so the line search steps back, instead of ending the optimisation. The optimum itself
    /// is evaluated again for the report, where a refusal is an error.
    fn trial(&self, x: &[f64]) -> Result<Trial, ArgminError> {
        let result = self.value(x);
        self.last_refused.set(false);
        match result {
            Ok(f) => Ok(Trial::Evaluated(f)),
            Err(e) if refused(&e) => {
                // far above the last value evaluated, however large the augmented objective
                // has grown: the line search must step back
                self.last_refused.set(true);
                Ok(Trial::Refused(
                    REFUSED_TRIAL * (1.0 + self.last_value.get()),
                ))
            }
            // the typed error travels through argmin (its Error is anyhow's) and is recovered
            // by `minimise`
            Err(e) => Err(ArgminError::from(e)),
        }
    }
}

/// argmin's problem: a [`Problem`] behind a pointer, with `P` (a [`Point`](crate::point::Point) or a `Vec<f64>`)
/// argmin's parameter and gradient type. argmin's executor and its result move the problem by
/// value, and a [`Problem`] with its buffers is hundreds of bytes (argmin's own `LBFGS` moved it
/// into a line-search executor and back at every iteration; [`crate::lbfgs::Lbfgs`] does not).
pub(crate) struct Boxed<'a, V: VehicleModel, P>(
    pub(crate) Box<Problem<'a, V>>,
    pub(crate) PhantomData<P>,
);

impl<'a, V: VehicleModel, P> Boxed<'a, V, P> {
    pub(crate) fn new(problem: Problem<'a, V>) -> Self {
        Boxed(Box::new(problem), PhantomData)
    }
}

impl<V: VehicleModel, P: Coordinates> CostFunction for Boxed<'_, V, P> {
    type Param = P;
    type Output = f64;
    fn cost(&self, x: &P) -> Result<f64, ArgminError> {
        Ok(match self.0.trial(x.as_slice())? {
            Trial::Evaluated(f) | Trial::Refused(f) => f,
        })
    }
}

impl<V: VehicleModel, P: Coordinates> Gradient for Boxed<'_, V, P> {
    type Param = P;
    type Gradient = P;
    fn gradient(&self, x: &P) -> Result<P, ArgminError> {
        let zero = || P::from_slice(&vec![0.0; x.as_slice().len()]);
        Ok(match self.0.trial(x.as_slice())? {
            Trial::Evaluated(_) => self
                .0
                .cache
                .borrow()
                .as_ref()
                .map(|(_, _, g)| P::from_slice(g))
                .unwrap_or_else(zero),
            Trial::Refused(_) => zero(),
        })
    }
}
