//! The problem argmin minimises: the varied parameters mapped to unconstrained variables
//! ([`Transform`]), $J/J_0$ (or a weighted sum, or an augmented Lagrangian) and its exact
//! gradient in those variables, with one evaluation cached for argmin's separate cost and
//! gradient calls (argmin's L-BFGS on it: `minimise.rs`).

use std::cell::{Cell, RefCell};
use std::marker::PhantomData;

use argmin::core::{CostFunction, Error as ArgminError, Gradient};
pub(crate) use ridehold_response::Engine;
use ridehold_response::{
    evaluate, evaluate_weighted, Index, Measure, ResponseError, RideResponse, RoadExcitation,
};
use ridehold_vehicle::{VehicleError, VehicleModel};

use crate::constraints::Penalty;
use crate::point::Coordinates;
use crate::OptimError;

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

/// What every [`Problem`] of one optimisation shares: the vehicle, the road, the varied
/// parameters with their transforms, and the prepared engine of the vehicle on the road over
/// those parameters (values and exact gradients, `ridehold_response::Engine`), which every
/// problem borrows (none copies it).
pub(crate) struct Setup<'a, V: VehicleModel> {
    pub(crate) vehicle: &'a V,
    pub(crate) excitation: &'a RoadExcitation,
    pub(crate) names: &'a [String],
    pub(crate) transforms: &'a [Transform],
    evaluator: RefCell<Box<Engine<V>>>,
    /// The buffers of the problems' evaluations, shared by the problems (which run one at a
    /// time) and moved from speed to speed with the engine.
    buffers: RefCell<Buffers>,
    /// The parameter values and the response of the values without gradient.
    fixed: RefCell<(Vec<f64>, Option<RideResponse>)>,
    /// A response for the next problem's evaluations to assemble in place ([`Self::keep`]).
    spare: RefCell<Option<RideResponse>>,
}

/// The buffers an optimisation's evaluations write in place: the problems' ([`Buffers`]),
/// and a response with its parameter values for the values without gradient
/// ([`Setup::value_at`], [`Setup::respond_fixed_index`]). A speed sweep moves them from speed to
/// speed with its engines, so that no speed allocates them again.
#[derive(Debug, Default)]
pub(crate) struct Kept {
    buffers: Buffers,
    values: Vec<f64>,
    response: Option<RideResponse>,
    spare: Option<RideResponse>,
}

impl<'a, V: VehicleModel> Setup<'a, V> {
    /// Prepares the engine of `vehicle` on `excitation` over `names`, with the ISO 2631-1
    /// weighting filters when `weighted`.
    ///
    /// # Errors
    /// The engine's ([`Engine::new`]).
    pub(crate) fn new(
        vehicle: &'a V,
        excitation: &'a RoadExcitation,
        names: &'a [String],
        transforms: &'a [Transform],
        weighted: bool,
    ) -> Result<Self, OptimError> {
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let evaluator = Box::new(Engine::new(vehicle, excitation, &refs, weighted)?);
        Ok(Self::with_engine(
            vehicle,
            excitation,
            names,
            transforms,
            evaluator,
            Kept::default(),
        ))
    }

    /// As [`Self::new`] with an engine already prepared for `vehicle` on `excitation` over
    /// `names` and the buffers `kept` of an earlier optimisation (a speed sweep moves both from
    /// speed to speed).
    pub(crate) fn with_engine(
        vehicle: &'a V,
        excitation: &'a RoadExcitation,
        names: &'a [String],
        transforms: &'a [Transform],
        engine: Box<Engine<V>>,
        kept: Kept,
    ) -> Self {
        Setup {
            vehicle,
            excitation,
            names,
            transforms,
            evaluator: RefCell::new(engine),
            buffers: RefCell::new(kept.buffers),
            fixed: RefCell::new((kept.values, kept.response)),
            spare: RefCell::new(kept.spare),
        }
    }

    /// Whether the engine is the prepared second-order evaluator.
    pub(crate) fn is_second_order(&self) -> bool {
        matches!(**self.evaluator.borrow(), Engine::SecondOrder(_))
    }

    /// The engine and the buffers, for the next optimisation.
    pub(crate) fn into_engine(self) -> (Box<Engine<V>>, Kept) {
        let (values, response) = self.fixed.into_inner();
        let kept = Kept {
            buffers: self.buffers.into_inner(),
            values,
            response,
            spare: self.spare.into_inner(),
        };
        (self.evaluator.into_inner(), kept)
    }

    /// Keeps `response` (done with) for the next problem's evaluations to assemble in place.
    pub(crate) fn keep(&self, response: RideResponse) {
        *self.spare.borrow_mut() = Some(response);
    }

    /// The response at the fixed parameter `values` of a report (the QCM design, the
    /// vehicle's own) by the engine in `slot`, kept for those values: on the second-order path
    /// a copy of this setup's engine at the first call, moved to this setup's road at every
    /// later one ([`Engine::set_excitation`]), so that a speed sweep keeps the design's
    /// matrices and Lyapunov factors from speed to speed (the same bits as
    /// [`Self::respond_at`]); on any other path [`Self::respond_at`].
    ///
    /// # Errors
    /// As [`Self::respond_at`].
    pub(crate) fn respond_fixed(
        &self,
        slot: &mut Option<Box<Engine<V>>>,
        values: &[f64],
        index: Index,
    ) -> Result<RideResponse, OptimError> {
        match self.fixed_engine(slot, index)? {
            Some(engine) => Ok(engine.response(values)?),
            None => self.respond_at(values, index),
        }
    }

    /// `index` of [`Self::respond_fixed`]'s response, assembled in place (the same bits).
    ///
    /// # Errors
    /// As [`Self::respond_at`].
    pub(crate) fn respond_fixed_index(
        &self,
        slot: &mut Option<Box<Engine<V>>>,
        values: &[f64],
        index: Index,
    ) -> Result<f64, OptimError> {
        match self.fixed_engine(slot, index)? {
            Some(engine) => {
                let kept = &mut self.fixed.borrow_mut().1;
                index_of(engine, values, index, kept)
            }
            None => Ok(index.of(&self.respond_at(values, index)?)),
        }
    }

    /// The engine in `slot` for a fixed design of [`Self::respond_fixed`], moved to this
    /// setup's road or copied from this setup's; `None` off the second-order path.
    ///
    /// # Errors
    /// [`Engine::set_excitation`]'s.
    fn fixed_engine<'s>(
        &self,
        slot: &'s mut Option<Box<Engine<V>>>,
        index: Index,
    ) -> Result<Option<&'s mut Box<Engine<V>>>, OptimError> {
        if index == Index::ComfortIso2631 || !self.is_second_order() {
            return Ok(None);
        }
        Ok(Some(match slot {
            Some(engine) => {
                engine.set_excitation(self.vehicle, self.excitation, false)?;
                engine
            }
            None => slot.insert(self.evaluator.borrow().clone()),
        }))
    }

    /// The response at the parameter `values` (in the order of the names), for the reports:
    /// by the prepared engine on the second-order path (no preparation, no allocation of an
    /// evaluator), else by [`respond`] on the vehicle at those values (the ISO 2631-1 total
    /// with its spectral certificate).
    ///
    /// # Errors
    /// The vehicle's and the response's.
    pub(crate) fn respond_at(
        &self,
        values: &[f64],
        index: Index,
    ) -> Result<RideResponse, OptimError> {
        let mut engine = self.evaluator.borrow_mut();
        if index != Index::ComfortIso2631 {
            if let Engine::SecondOrder(e) = &mut **engine {
                return Ok(e.response(values)?);
            }
        }
        let mut v = self.vehicle.clone();
        for (n, &x) in self.names.iter().zip(values) {
            v = v.with_parameter(n, x)?;
        }
        Ok(respond(&v, self.excitation, index)?)
    }

    /// The scaled objective's value alone at `x` (no gradient): the scale $J_0$ of a problem.
    ///
    /// # Errors
    /// The response's.
    pub(crate) fn value_at(&self, x: &[f64], index: Index) -> Result<f64, OptimError> {
        let (values, kept) = &mut *self.fixed.borrow_mut();
        values.clear();
        values.extend(
            self.transforms
                .iter()
                .zip(x)
                .map(|(t, &xi)| t.parameter(xi).0),
        );
        index_of(&mut self.evaluator.borrow_mut(), values, index, kept)
    }

    /// The problem of `objective` scaled by `scale`, with the constraint terms `penalty`,
    /// counting its evaluations in `evaluations`.
    pub(crate) fn problem<'b>(
        &'b self,
        objective: Objective,
        scale: f64,
        penalty: Option<Penalty>,
        evaluations: &'b Cell<u64>,
    ) -> Problem<'b, V> {
        Problem {
            vehicle: self.vehicle,
            excitation: self.excitation,
            objective,
            names: self.names,
            transforms: self.transforms,
            scale,
            penalty,
            cache: RefCell::new(None),
            // a response of an earlier problem, overwritten in place by the first evaluation
            // (`cache` says whether `response` is that of a point)
            response: RefCell::new(self.spare.borrow_mut().take()),
            last_refused: Cell::new(false),
            last_value: Cell::new(1.0),
            buffers: &self.buffers,
            evaluations,
            evaluator: &self.evaluator,
        }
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
}

/// The parameter values $\theta$ at the transformed parameters `x`.
pub(crate) fn parameter_values(transforms: &[Transform], x: &[f64]) -> Vec<f64> {
    transforms
        .iter()
        .zip(x)
        .map(|(t, &xi)| t.parameter(xi).0)
        .collect()
}

/// `index` of `engine`'s response at `values`, assembled into `kept` in place once it holds a
/// response (the same bits as a new one).
///
/// # Errors
/// The response's; [`ResponseError::OutOfRange`] for a model without wheels.
fn index_of<V: VehicleModel>(
    engine: &mut Engine<V>,
    values: &[f64],
    index: Index,
    kept: &mut Option<RideResponse>,
) -> Result<f64, OptimError> {
    let r = match kept {
        Some(r) => {
            engine.response_into(values, r)?;
            r
        }
        None => kept.insert(engine.response(values)?),
    };
    Measure::Index(index)
        .of(r)
        .ok_or(OptimError::Response(ResponseError::OutOfRange {
            item: "wheel",
            index: 0,
            count: r.wheels.len(),
        }))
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
/// argmin's parameter and gradient type. argmin moves its problem by value at every iteration
/// (into the line search's executor and back), and a [`Problem`] with its buffers is hundreds of
/// bytes.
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
