//! Moving a prepared evaluator to another white-velocity road ([`Evaluator::set_excitation`]):
//! what a speed sweep does at every speed, without allocating.

use ridehold_vehicle::VehicleModel;

use super::Evaluator;
use crate::input::{noise_pairs_into, NoisePair, RoadExcitation};
use crate::road_height::input_delays_into;
use crate::ResponseError;

/// A road's tracks, noise pairs and input delays, built before they replace the evaluator's.
#[derive(Debug, Clone, Default)]
pub(super) struct SpareRoad {
    tracks: Vec<crate::Track>,
    noise: Vec<NoisePair>,
    delays: Vec<(usize, f64)>,
}

impl<V: VehicleModel> Evaluator<V> {
    /// Puts the prepared evaluator on another white-velocity road (another speed, class or
    /// correlation), keeping everything prepared from the model: the result is the same, to
    /// the bit, as [`Self::new`] on the new road, without the preparation (the slopes, the
    /// linearity rule, the solver's structure). A speed sweep does this at each speed.
    ///
    /// ```
    /// use ridehold_response::{Correlation, Evaluator, RoadExcitation};
    /// use ridehold_road::{Iso8608Class, Road};
    /// use ridehold_vehicle::{thesis, VehicleModel};
    ///
    /// let car = thesis::table_5_2_road_holding()?;
    /// let at = |v: f64| RoadExcitation::new(Road::from_class(Iso8608Class::B), v, Correlation::Delayed);
    /// let mut ev = Evaluator::new(&car, &at(10.0)?, &["front.damping", "rear.damping"])?;
    /// for speed in [10.0, 20.0, 30.0] {
    ///     ev.set_excitation(&at(speed)?)?;
    ///     let moved = ev.evaluate(&[1500.0, 2000.0])?;
    ///     let fresh = Evaluator::new(&car, &at(speed)?, &["front.damping", "rear.damping"])?
    ///         .evaluate(&[1500.0, 2000.0])?;
    ///     assert_eq!(moved, fresh);
    /// }
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// [`ResponseError::WhiteRoadOnly`] for a shaped road; [`ResponseError::BadDelay`],
    /// [`ResponseError::OutOfRange`] from the road's tracks.
    pub fn set_excitation(&mut self, excitation: &RoadExcitation) -> Result<(), ResponseError> {
        if !excitation.shape().is_white() {
            return Err(ResponseError::WhiteRoadOnly);
        }
        excitation.check_independent("the second-order evaluator")?;
        self.evaluated = false;
        let m = self.inputs;
        // the new road into the spare buffers, kept only when valid (no allocation once sized)
        let spare = &mut self.spare_road;
        excitation.tracks_into(&self.contacts, &mut spare.tracks);
        noise_pairs_into(&spare.tracks, m, &mut spare.noise)?;
        input_delays_into(&spare.tracks, m, &mut spare.delays);
        std::mem::swap(&mut self.tracks, &mut spare.tracks);
        std::mem::swap(&mut self.noise, &mut spare.noise);
        std::mem::swap(&mut self.delays, &mut spare.delays);
        let (noise, delays) = (&self.noise, &self.delays);
        let had_state_matrix = self.needs_state_matrix;
        self.needs_state_matrix = noise.iter().any(|p| matches!(p, NoisePair::Delayed { .. }));
        if self.needs_state_matrix && !had_state_matrix {
            // A was not built for the last values
            self.matrices_current = false;
        }
        self.gradient_work.set_road(noise, delays);
        let delayed = noise
            .iter()
            .filter(|p| matches!(p, NoisePair::Delayed { .. }))
            .count();
        self.ws.phi.clear();
        self.ws.phi.resize(delayed * 2 * self.n, 0.0);
        self.intensity = excitation.intensity();
        if self.needs_state_matrix && !self.ws.expm.has_fixed_balance() {
            // Balance e^{A t_d} once, at the prepared point (deterministic: independent of the
            // order of later evaluations and of the road).
            let values = self.base_values.clone();
            self.matrices_current = false;
            self.state_matrix(&values)?;
            let ws = &mut self.ws;
            ws.expm.fix_balance(&ws.a);
        }
        Ok(())
    }
}
