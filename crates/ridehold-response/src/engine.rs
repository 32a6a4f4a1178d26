//! The one front of the engines ([`Engine`]).

use ridehold_vehicle::VehicleModel;

use crate::{
    Composed, Evaluator, Measure, ResponseError, RideResponse, RoadExcitation, SpectralEngine,
};

/// The one front of the engines: the prepared second-order [`Evaluator`] on a white road, the
/// [`Composed`] engine when the ISO 2631-1 weighting is asked, the road has a cut-off or the
/// rational coherence, the [`SpectralEngine`] for a waviness other than 2 or the isotropic
/// coherence. All give values and exact gradients over a
/// chosen set of design parameters; the optimiser, the sweeps, the grids and the Python
/// evaluator all go through it.
///
/// ```
/// use ridehold_response::{Correlation, Engine, Index, Measure, RoadExcitation, RoadShape};
/// use ridehold_road::{Iso8608Class, Road};
/// use ridehold_vehicle::thesis;
///
/// let car = thesis::table_5_2_road_holding()?;
/// let road = RoadExcitation::new(Road::from_class(Iso8608Class::B), 25.0, Correlation::Delayed)?;
/// for shape in [RoadShape::white(), RoadShape::new(2.0, 0.011)?, RoadShape::new(2.5, 0.0)?] {
///     let mut e = Engine::new(&car, &road.with_shape(shape), &["front.damping"], true)?;
///     let r = e.response(&[1400.0])?;
///     let (total, g) = e.gradient(&[(Measure::Index(Index::ComfortIso2631), 1.0)])?;
///     assert!(total == r.iso2631.unwrap().total && g[0].is_finite());
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // one per optimisation or per grid thread, never in bulk
#[non_exhaustive]
pub enum Engine<V: VehicleModel> {
    /// The prepared second-order evaluator (a white road, unweighted).
    SecondOrder(Evaluator<V>),
    /// The composed state (weighting filters, a road cut-off).
    Composed(Composed<V>),
    /// The spectral route (any other waviness).
    Spectral(SpectralEngine<V>),
}

impl<V: VehicleModel> Engine<V> {
    /// The engine for `vehicle` on `excitation` over `names`, with the weighting filters when
    /// `weighted`.
    ///
    /// # Errors
    /// The engines' own ([`Evaluator::new`], [`Composed::new`], [`SpectralEngine::new`]).
    pub fn new(
        vehicle: &V,
        excitation: &RoadExcitation,
        names: &[&str],
        weighted: bool,
    ) -> Result<Self, ResponseError> {
        if !excitation.has_shaping_filter() {
            Ok(Engine::Spectral(SpectralEngine::new(
                vehicle, excitation, names, weighted,
            )?))
        } else if weighted
            || !excitation.shape().is_white()
            || !excitation.coherence().is_independent()
        {
            Ok(Engine::Composed(Composed::new(
                vehicle, excitation, names, weighted,
            )?))
        } else {
            Ok(Engine::SecondOrder(Evaluator::new(
                vehicle, excitation, names,
            )?))
        }
    }

    /// Puts the engine on another road: the prepared second-order evaluator moves
    /// ([`Evaluator::set_excitation`], the same result as preparing it there, without the
    /// preparation); any other engine, or a road that needs another one, is prepared again for
    /// `vehicle`, which must be the vehicle the engine was prepared for.
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn set_excitation(
        &mut self,
        vehicle: &V,
        excitation: &RoadExcitation,
        weighted: bool,
    ) -> Result<(), ResponseError> {
        if let Engine::SecondOrder(e) = self {
            if !weighted && excitation.shape().is_white() && excitation.coherence().is_independent()
            {
                return e.set_excitation(excitation);
            }
        }
        let names: Vec<&'static str> = self.parameters().to_vec();
        *self = Engine::new(vehicle, excitation, &names, weighted)?;
        Ok(())
    }

    /// The response at `values`.
    ///
    /// # Errors
    /// The engine's.
    pub fn response(&mut self, values: &[f64]) -> Result<RideResponse, ResponseError> {
        match self {
            Engine::SecondOrder(e) => e.response(values),
            Engine::Composed(e) => e.response(values),
            Engine::Spectral(e) => e.response(values),
        }
    }

    /// [`Self::response`] written into `out`, in place and without allocation on the
    /// second-order path and on the composed engine's white-road fast path when `out` holds a
    /// response of the same engine ([`Evaluator::response_into`],
    /// [`Composed::response_into`]); after an error `out` holds no meaningful value.
    ///
    /// # Errors
    /// The engine's.
    pub fn response_into(
        &mut self,
        values: &[f64],
        out: &mut RideResponse,
    ) -> Result<(), ResponseError> {
        match self {
            Engine::SecondOrder(e) => e.response_into(values, out),
            Engine::Composed(e) => e.response_into(values, out),
            other => {
                *out = other.response(values)?;
                Ok(())
            }
        }
    }

    /// [`Self::gradient`] written into `gradient` (one entry per free parameter), returning
    /// the value: without allocation on the second-order path ([`Evaluator::gradient_into`])
    /// and on the composed engine's white-road fast path ([`Composed::gradient_into`]).
    ///
    /// # Errors
    /// The engine's; [`ResponseError::Count`] for a `gradient` of the wrong length.
    pub fn gradient_into(
        &mut self,
        combination: &[(Measure, f64)],
        gradient: &mut [f64],
    ) -> Result<f64, ResponseError> {
        match self {
            Engine::SecondOrder(e) => return e.gradient_into(combination, gradient),
            Engine::Composed(e) => return e.gradient_into(combination, gradient),
            Engine::Spectral(_) => {}
        }
        copy_gradient(self.gradient(combination)?, gradient)
    }

    /// The value and exact gradient of a weighted sum of measures at the last point.
    ///
    /// # Errors
    /// The engine's.
    pub fn gradient(
        &mut self,
        combination: &[(Measure, f64)],
    ) -> Result<(f64, Vec<f64>), ResponseError> {
        match self {
            Engine::SecondOrder(e) => e.gradient(combination),
            Engine::Composed(e) => e.gradient(combination),
            Engine::Spectral(e) => e.gradient(combination),
        }
    }
}

impl<V: VehicleModel> Engine<V> {
    /// The free parameters, in the order [`Self::response`] takes their values.
    pub fn parameters(&self) -> &[&'static str] {
        match self {
            Engine::SecondOrder(e) => e.parameters(),
            Engine::Composed(e) => e.parameters(),
            Engine::Spectral(e) => e.parameters(),
        }
    }

    /// $J_1$ and $J_2$ at `values` (on the second-order path without assembling the wheels).
    ///
    /// # Errors
    /// The engine's.
    pub fn evaluate(&mut self, values: &[f64]) -> Result<crate::Indices, ResponseError> {
        match self {
            Engine::SecondOrder(e) => e.evaluate(values),
            other => other
                .response(values)
                .map(|r| crate::Indices { j1: r.j1, j2: r.j2 }),
        }
    }
}

/// A value and its gradient as the `_into` methods return them: the gradient copied into
/// `gradient`, the value returned.
///
/// # Errors
/// [`ResponseError::Count`] for a `gradient` of another length.
pub(crate) fn copy_gradient(
    (value, g): (f64, Vec<f64>),
    gradient: &mut [f64],
) -> Result<f64, ResponseError> {
    if g.len() != gradient.len() {
        return Err(ResponseError::Count {
            quantity: "gradient entries",
            got: gradient.len(),
            expected: g.len(),
        });
    }
    gradient.copy_from_slice(&g);
    Ok(value)
}
