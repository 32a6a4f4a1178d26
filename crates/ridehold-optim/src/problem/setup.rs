//! What every [`Problem`] of one optimisation shares ([`Setup`]): the vehicle, the road, the
//! varied parameters, the prepared engine and the evaluations' buffers, which a speed sweep moves
//! from speed to speed ([`Kept`]); and the values without gradient of the reports.

use std::cell::{Cell, RefCell};

use ridehold_response::{Index, Interrupt, Measure, ResponseError, RideResponse, RoadExcitation};
use ridehold_vehicle::VehicleModel;

use super::{parameter_values_into, respond, Buffers, Engine, Objective, Problem, Transform};
use crate::constraints::Penalty;
use crate::OptimError;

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
    /// The caller's interrupt, checked before every evaluation of its problems.
    pub(crate) interrupt: Option<Interrupt>,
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
            interrupt: None,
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
        parameter_values_into(self.transforms, x, values);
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
            interrupt: self.interrupt,
        }
    }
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
