//! The spectral engine: values and exact gradients on a road of any waviness, where no finite
//! state realises the spectrum and only the spectral route computes the response.
//!
//! # Values
//! The plant's state, with the ISO 2631-1 weighting filters appended when asked
//! ($z = [x;\ x_{f,1};\ \dots]$, as in [`crate::Composed`]), integrated by
//! [`crate::spectral_variances_on`] on the road's shape with error control to
//! [`SPECTRAL_TOLERANCE`].
//!
//! # Gradients by the tangent system
//! For a rate $\theta$ the tangent system $\dot z = A z + B\dot r$,
//! $\dot{\delta z} = A\,\delta z + \partial A\,z + \partial B\,\dot r$ is again linear in the road,
//! with state matrix $\begin{bmatrix}A & 0\\ \partial A & A\end{bmatrix}$ and input
//! $[B;\ \partial B]$, and the derivative of an output $y = c^Tz + g^Tr$ is its output
//! $\delta y = \partial c^Tz + c^T\delta z + \partial g^Tr$. Then
//! $\partial\sigma_y^2 = 2E[y\,\delta y]$, and by polarisation
//!
//! $$ \partial\sigma_y^2 = \frac{\sigma^2(y + \theta\,\delta y) - \sigma^2(y - \theta\,\delta y)}{2\theta}, $$
//!
//! two variances of the tangent system, computed by the same spectral route with the same
//! error control. The scale $\theta$ makes $\theta\,\delta y$ (a relative sensitivity) of the
//! order of $y$, so the difference loses no more digits than the gradient's own size relative to
//! $\sigma_y\sigma_{\delta y}$. Nothing is differenced in $\theta$: the gradient is exact up to the
//! quadrature's tolerance.

use nalgebra::{DMatrix, DVector};
use ridehold_vehicle::{Quantity, VehicleModel};

use crate::design::{slopes, with_values, RateSlope, Slope};
use crate::lyapunov::RealSchur;
use crate::stability::{modal_certificate, Modal};
use crate::{
    spectral_variances_coherent, spectral_variances_on, CoherentTracks, Index, Iso2631, Measure,
    ResponseError, RideResponse, RoadExcitation, RoadShape, SpectralVariances, StateOutput,
    StateSpace, Track, Weighting, SPECTRAL_TOLERANCE,
};

/// One weighting filter on one head acceleration: (output, axis, $A_f$, $b_f$, $c_f$, offset).
type Filter = (
    usize,
    usize,
    DMatrix<f64>,
    DVector<f64>,
    DVector<f64>,
    usize,
);

#[derive(Debug, Clone)]
struct Solved {
    state: StateSpace,
    stiffness: DMatrix<f64>,
    z: StateSpace,
    response: RideResponse,
}

/// Values and exact gradients of a vehicle on a road of any [`RoadShape`] by the spectral
/// route (module docs); the engine of the optimiser when the waviness is not 2.
#[derive(Debug, Clone)]
pub struct SpectralEngine<V: VehicleModel> {
    vehicle: V,
    names: Vec<&'static str>,
    slopes: Vec<Slope>,
    mass_inverse: DMatrix<f64>,
    tracks: Vec<Track>,
    /// The lines of a coherent road, `None` on independent tracks.
    coherent: Option<CoherentTracks>,
    wheels: Vec<&'static str>,
    intensity: f64,
    shape: RoadShape,
    speed: f64,
    weighted: bool,
    last: Option<Solved>,
}

impl<V: VehicleModel> SpectralEngine<V> {
    /// Prepares `vehicle` on `excitation` (any shape) with `parameters` free, with the ISO
    /// 2631-1 weighting filters when `weighted`.
    ///
    /// # Errors
    /// [`ResponseError::NotADesignParameter`], [`ResponseError::MassNotPositiveDefinite`].
    pub fn new(
        vehicle: &V,
        excitation: &RoadExcitation,
        parameters: &[&str],
        weighted: bool,
    ) -> Result<Self, ResponseError> {
        let names = crate::design::design_names(vehicle, parameters)?;
        crate::design::check_design_linearity(vehicle, &names)?;
        let system = vehicle.system();
        let mass_inverse = crate::design::mass_inverse(&system.mass)?;
        let contacts = vehicle.contacts();
        Ok(SpectralEngine {
            vehicle: vehicle.clone(),
            slopes: slopes(vehicle, &names)?,
            names,
            mass_inverse,
            tracks: excitation.tracks(&contacts),
            coherent: CoherentTracks::new(excitation, &contacts)?,
            wheels: contacts.iter().map(|c| c.wheel).collect(),
            intensity: excitation.intensity(),
            shape: excitation.shape(),
            speed: excitation.speed(),
            weighted,
            last: None,
        })
    }

    /// The free parameters, in the order [`Self::response`] takes their values.
    pub fn parameters(&self) -> &[&'static str] {
        &self.names
    }

    /// Every output variance of `z` at unit intensity by the spectral route, on the road's
    /// tracks or its coherent lines.
    fn unit_variances(&self, z: &StateSpace) -> Result<SpectralVariances, ResponseError> {
        match &self.coherent {
            Some(c) => spectral_variances_coherent(z, c, SPECTRAL_TOLERANCE),
            None => {
                spectral_variances_on(z, &self.tracks, self.shape, self.speed, SPECTRAL_TOLERANCE)
            }
        }
    }

    /// The filters of `state`'s comfort outputs, with their offsets after the plant.
    fn filters(&self, state: &StateSpace) -> (Vec<Filter>, usize) {
        let mut width = state.a.nrows();
        let mut out = Vec::new();
        if self.weighted {
            for (o, s) in state.outputs.iter().enumerate() {
                let Some((axis, weighting)) = Weighting::of_role(s.role) else {
                    continue;
                };
                let (a, b, c) = weighting.realisation();
                let nf = a.nrows();
                out.push((o, axis, a, b, c, width));
                width += nf;
            }
        }
        (out, width)
    }

    /// The composed state of `state` with the filters: every plant output (its road part kept)
    /// and every filter output as rows.
    fn compose(&self, state: &StateSpace) -> StateSpace {
        let (filters, w) = self.filters(state);
        let (n2, m) = (state.a.nrows(), state.inputs());
        let mut a = DMatrix::<f64>::zeros(w, w);
        a.view_mut((0, 0), (n2, n2)).copy_from(&state.a);
        let mut b = DMatrix::<f64>::zeros(w, m);
        b.view_mut((0, 0), (n2, m)).copy_from(&state.b);
        let mut outputs: Vec<StateOutput> = state
            .outputs
            .iter()
            .map(|o| {
                let mut row = DVector::zeros(w);
                row.rows_mut(0, n2).copy_from(&o.row);
                StateOutput { row, ..o.clone() }
            })
            .collect();
        for (o, _, af, bf, cf, offset) in &filters {
            let nf = af.nrows();
            a.view_mut((*offset, *offset), (nf, nf)).copy_from(af);
            a.view_mut((*offset, 0), (nf, n2))
                .copy_from(&(bf * state.outputs[*o].row.transpose()));
            let mut row = DVector::zeros(w);
            row.rows_mut(*offset, nf).copy_from(cf);
            outputs.push(StateOutput {
                name: "weighted",
                role: state.outputs[*o].role,
                row,
                road: DVector::zeros(m),
                road_scale: DVector::zeros(m),
            });
        }
        StateSpace {
            a,
            b,
            outputs,
            ..state.clone()
        }
    }

    /// The response at `values` of the free parameters \[SI\], with
    /// [`RideResponse::iso2631`] when the engine is weighted.
    ///
    /// # Errors
    /// [`ResponseError::Count`]; the model's validation error; [`ResponseError::Unstable`];
    /// the spectral route's errors ([`ResponseError::Inaccurate`] when its error control
    /// fails, [`ResponseError::NonStationaryOnWaviness`]).
    pub fn response(&mut self, values: &[f64]) -> Result<RideResponse, ResponseError> {
        self.last = None;
        let vehicle = with_values(&self.vehicle, &self.names, values)?;
        let system = vehicle.system();
        let state = StateSpace::new(&system, &vehicle.outputs())?;
        match modal_certificate(&system.mass, &system.damping, &system.stiffness) {
            Modal::Stable => {}
            Modal::Undamped { frequency } => {
                return Err(ResponseError::Unstable {
                    eigenvalue: num_complex::Complex::new(0.0, frequency),
                })
            }
            Modal::Undecided => RealSchur::new(&state.a)?.check_stable()?,
        }
        let z = self.compose(&state);
        let unit = self.unit_variances(&z)?;
        let variances: Vec<f64> = unit.variances.iter().map(|v| v * self.intensity).collect();
        let plant = state.outputs.len();
        let response =
            RideResponse::from_variances(&state, &variances[..plant], &self.wheels, self.intensity);
        response.check_finite()?;
        let mut response = response;
        if self.weighted {
            let mut axes = [0.0f64; 3];
            let (filters, _) = self.filters(&state);
            for (k, f) in filters.iter().enumerate() {
                axes[f.1] += variances[plant + k].max(0.0);
            }
            response.iso2631 = Some(Iso2631::from_rms(axes.map(f64::sqrt)));
        }
        self.last = Some(Solved {
            stiffness: system.stiffness.clone(),
            state,
            z,
            response: response.clone(),
        });
        self.vehicle = vehicle;
        Ok(response)
    }

    /// The value and exact gradient of $\sum_i w_i\,\text{measure}_i$ at the last point, in the
    /// order of [`Self::parameters`] (module docs: the tangent system and polarisation).
    ///
    /// # Errors
    /// [`ResponseError::NotEvaluated`]; [`ResponseError::ZeroMeasure`];
    /// [`ResponseError::NotWeighted`]; the spectral route's errors.
    #[allow(non_snake_case)]
    pub fn gradient(
        &mut self,
        combination: &[(Measure, f64)],
    ) -> Result<(f64, Vec<f64>), ResponseError> {
        let Some(s) = self.last.as_ref() else {
            return Err(ResponseError::NotEvaluated);
        };
        let plant = s.state.outputs.len();
        let mut alpha = vec![0.0; s.z.outputs.len()];
        let mut value = 0.0;
        for &(measure, weight) in combination {
            if weight == 0.0 {
                continue;
            }
            if measure == Measure::Index(Index::ComfortIso2631) {
                let total = s
                    .response
                    .iso2631
                    .as_ref()
                    .ok_or(ResponseError::NotWeighted)?
                    .total;
                if total.is_nan() || total <= 0.0 {
                    return Err(ResponseError::ZeroMeasure);
                }
                value += weight * total;
                for a in alpha[plant..].iter_mut() {
                    *a += weight / (2.0 * total);
                }
                continue;
            }
            value += measure.accumulate(
                weight,
                &s.response,
                s.state.outputs.iter().map(|o| o.role),
                &mut alpha,
            )?;
        }
        let active: Vec<usize> = (0..alpha.len()).filter(|&o| alpha[o] != 0.0).collect();
        let mut grad = vec![0.0; self.names.len()];
        if active.is_empty() {
            return Ok((value, grad));
        }
        let (n2, m, w) = (s.state.a.nrows(), s.state.inputs(), s.z.a.nrows());
        let lu = s.stiffness.clone().lu();
        let S = &s.state.static_response;
        let outputs = self.vehicle.outputs();
        let (filters, _) = self.filters(&s.state);
        let theta: Vec<f64> = self
            .names
            .iter()
            .map(|name| self.vehicle.parameter(name))
            .collect::<Result<_, _>>()?;
        for (k, slope) in self.slopes.iter().enumerate() {
            let rate = RateSlope::new(slope, &self.mass_inverse, &lu, S)?;
            let dS = &rate.dS;
            let d_acc = |c: &DVector<f64>| rate.acceleration_row(c);
            let (mut dA, dB) = rate.plant(w);
            for (o, _, af, bf, _, offset) in &filters {
                if let Quantity::Acceleration(c) = &outputs[*o].quantity {
                    dA.view_mut((*offset, 0), (af.nrows(), n2))
                        .copy_from(&(bf * d_acc(c).transpose()));
                }
            }
            // the tangent system [z; dz]
            let mut a = DMatrix::<f64>::zeros(2 * w, 2 * w);
            a.view_mut((0, 0), (w, w)).copy_from(&s.z.a);
            a.view_mut((w, w), (w, w)).copy_from(&s.z.a);
            a.view_mut((w, 0), (w, w)).copy_from(&dA);
            let mut b = DMatrix::<f64>::zeros(2 * w, m);
            b.view_mut((0, 0), (w, m)).copy_from(&s.z.b);
            b.view_mut((w, 0), (w, m)).copy_from(&dB);
            // the polarisation's scale: the rate itself (a relative sensitivity), 1 in SI
            // for a rate at 0 (a bar left out)
            let t = theta[k].abs().max(1.0);
            let mut tangent_outputs = Vec::with_capacity(2 * active.len());
            for &o in &active {
                let out = &s.z.outputs[o];
                // the slopes of the row and of the road coefficients (plant outputs only)
                let mut d_row = DVector::<f64>::zeros(w);
                let mut d_road = DVector::<f64>::zeros(m);
                if o < plant {
                    match &outputs[o].quantity {
                        Quantity::Kinematic { coordinates, .. } => {
                            d_road = dS.transpose() * coordinates;
                        }
                        Quantity::Acceleration(c) => {
                            d_row.rows_mut(0, n2).copy_from(&d_acc(c));
                        }
                        _ => {}
                    }
                }
                for sign in [1.0, -1.0] {
                    let mut row = DVector::<f64>::zeros(2 * w);
                    row.rows_mut(0, w)
                        .copy_from(&(&out.row + &d_row * (sign * t)));
                    row.rows_mut(w, w).copy_from(&(&out.row * (sign * t)));
                    let road = &out.road + &d_road * (sign * t);
                    let road_scale = &out.road_scale + d_road.abs() * t.abs();
                    tangent_outputs.push(StateOutput {
                        name: out.name,
                        role: out.role,
                        row,
                        road,
                        road_scale,
                    });
                }
            }
            let tangent = StateSpace {
                a,
                b,
                outputs: tangent_outputs,
                ..s.state.clone()
            };
            let v = self.unit_variances(&tangent)?;
            let mut d = 0.0;
            for (i, &o) in active.iter().enumerate() {
                let (plus, minus) = (v.variances[2 * i], v.variances[2 * i + 1]);
                d += alpha[o] * self.intensity * (plus - minus) / (2.0 * t);
            }
            grad[k] = d;
        }
        Ok((value, grad))
    }
}
