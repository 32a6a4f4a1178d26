//! The composed engine: a vehicle's plant, the shaping filters of a road with a cut-off and the
//! ISO 2631-1 weighting filters on its head accelerations, as one first-order linear system
//! driven by white noise, with its covariance, an independent certificate and the exact
//! adjoint gradient.
//!
//! # How the parts compose
//! The state is $z = [x;\ r;\ x_{f,1};\ \dots]$:
//!
//! - the plant $\dot x = Ax + B\dot r$ of [`StateSpace`] ($x = [q - Sr;\ \dot q]$);
//! - with a cut-off $n_c > 0$ on a road of waviness 2, one road height per contact, each an
//!   Ornstein-Uhlenbeck state $\dot r_j = -\omega_c r_j + v_j$ with $\omega_c = 2\pi n_cV$ and
//!   $v_j$ the white velocity of the uncut road (same intensity $q$), delayed per track like the
//!   white road: $|{\rm j}\omega/({\rm j}\omega + \omega_c)|^2 = n^2/(n^2 + n_c^2)$ is the
//!   spectrum's factor ([`RoadShape`]). The plant then sees $\dot r = -\omega_cr + v$, so
//!   $A_z$ gains the block $-\omega_cB$, and an output's road heights $g^Tr$ are states: the
//!   warp of unequal half tracks, which has no stationary variance on a white velocity, is
//!   finite and exact;
//! - one weighting filter $\dot x_f = A_fx_f + b_fc^Tx$ per comfort output ([`Weighting`]),
//!   driven by that head acceleration, strictly proper (no direct term).
//!
//! $A_z$ is block lower triangular, so its spectrum is the plant's, $-\omega_c$ and the fixed
//! filters' poles; the noise term of the delayed inputs is [`crate::noise_term`] of
//! $(A_z, B_z)$, $B_z = [B;\ I;\ 0]$, with $e^{A_z\tau}$.
//!
//! # The covariance and its certificate
//! $A_zP + PA_z^T + Q = 0$ is solved by Bartels-Stewart. The certificate is the dual: with
//! $A_z^TL + LA_z + W = 0$ for $W = \sum_g \big(\sum_{o\in g} c_oc_o^T\big)/v_g$ (each group $g$ of
//! outputs, the ISO total, $J_1$'s accelerations, each tyre load and working space, normalised
//! by its primal variance $v_g$), $\mathrm{tr}(LQ)$ must equal the number of groups: the primal
//! and the dual solution are two solves whose rounding errors differ, and their disagreement
//! estimates the error of both. Beyond [`CERTIFIED_TOLERANCE`] the result is refused.
//!
//! # The gradient
//! For $V = \sum_o\alpha_o c_o^TPc_o$ and $L$ the adjoint solution for $W = \sum_o\alpha_oc_oc_o^T$,
//!
//! $$ \frac{\partial V}{\partial\theta} = \sum_o 2\alpha_o\,\partial c_o^TPc_o
//!    + 2\,\mathrm{tr}(L\,\partial A_z\,P) + \mathrm{tr}(L\,\partial Q), $$
//!
//! and the delayed part of $\partial Q$, through $\partial e^{A_z\tau}$, is
//! $\tau\,\mathrm{tr}(\partial A_z\,Z_\tau)$ with $Z_\tau = L_{\exp}(A_z\tau, N_\tau)$, the
//! Fréchet derivative's adjoint, $N_\tau = \sum 2q\,b_jb_k^TL$ over the pairs of that delay: the
//! upper right block of $\exp\begin{bmatrix}A_z\tau & N_\tau\\ 0 & A_z\tau\end{bmatrix}$. The
//! design parameters enter $C$ and $K$ only (affinely, [`VehicleModel::sensitivity`]), so
//! $\partial F = M^{-1}\partial K$, $\partial H = M^{-1}\partial C$, $\partial S = -K^{-1}\partial KS$.

mod dense;
mod filter;
mod gradient;
mod modal;
mod road;

pub use filter::OutputFilter;
use filter::{Filter, CUSTOM};
use road::RoadStates;

use nalgebra::{DMatrix, DVector};
use ridehold_vehicle::{Quantity, Role, VehicleModel};

use crate::design::{
    check_design_linearity, design_names, mass_inverse, slopes, with_values, Slope,
};
use crate::input::{noise_pairs, NoisePair};
use crate::lyapunov::{RealSchur, CERTIFIED_TOLERANCE};
use crate::stability::{modal_certificate, Modal};
use crate::{
    noise_term, Evaluator, Iso2631, ResponseError, RideResponse, RoadExcitation, RoadShape,
    StateSpace, Track, Weighting,
};

/// One solved point.
#[derive(Debug, Clone)]
struct Solved {
    state: StateSpace,
    stiffness: DMatrix<f64>,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    p: DMatrix<f64>,
    schur: RealSchur,
    /// The rows in $z$ of the plant outputs (road-height mode only) and of the filters.
    plant_rows: Vec<DVector<f64>>,
    filter_rows: Vec<DVector<f64>>,
    /// The plant outputs' variances (road-height mode) at the road's intensity.
    plant_variances: Vec<f64>,
    /// The weighted variances per axis at the road's intensity.
    weighted: [f64; 3],
    /// The user's filters' variances at the road's intensity.
    custom: Vec<f64>,
    response: RideResponse,
}

/// The composed engine of one vehicle on one road over a chosen set of design parameters
/// (module docs): $J_1$, $J_2$, every output and, when asked, the ISO 2631-1 weighted values,
/// on a white road velocity or on a road of waviness 2 with a cut-off, with exact gradients.
///
/// On a white road the plant's outputs come from the prepared second-order [`Evaluator`] (which
/// also certifies stability) and only the weighting filters are composed; with a cut-off every
/// output is a row of the composed state.
///
/// ```
/// use ridehold_response::{Composed, Correlation, RoadExcitation, RoadShape};
/// use ridehold_road::{Iso8608Class, Road};
/// use ridehold_vehicle::thesis;
///
/// let car = thesis::table_5_2_road_holding()?;
/// let road = RoadExcitation::new(Road::from_class(Iso8608Class::B), 25.0, Correlation::Delayed)?
///     .with_shape(RoadShape::new(2.0, 0.011)?);
/// let mut engine = Composed::new(&car, &road, &["front.damping"], true)?;
/// let r = engine.response(&[1500.0])?;
/// assert!(r.iso2631.unwrap().total > 0.0 && r.j2 > 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Composed<V: VehicleModel> {
    vehicle: V,
    names: Vec<&'static str>,
    slopes: Vec<Slope>,
    mass_inverse: DMatrix<f64>,
    /// The tracks of the noise channels: the plant's inputs on a white road, the road states'
    /// channels otherwise.
    tracks: Vec<Track>,
    pairs: Vec<NoisePair>,
    wheels: Vec<&'static str>,
    intensity: f64,
    /// The road's shaping filters when the road is not the white velocity of independent
    /// tracks ([`road`]).
    road: Option<RoadStates>,
    /// The plant's own evaluator on a white road.
    plant: Option<Evaluator<V>>,
    filters: Vec<Filter>,
    width: usize,
    /// The diagonal similarity $z = D\tilde z$ that balances $A_z$ at the prepared point
    /// (the weighting filters' states span ten orders of magnitude unscaled); every solve
    /// runs on $\tilde A = D^{-1}A_zD$, $\tilde B = D^{-1}B_z$, $\tilde c = Dc$.
    scaling: DVector<f64>,
    /// On a white road: each filter in modal coordinates with its output's acceleration
    /// coefficients, for the fast path of the values ([`modal`]).
    modal: Vec<(modal::ModalFilter, Vec<f64>)>,
    /// The names of the user's filters ([`OutputFilter::name`]).
    custom_names: Vec<String>,
    last: Option<Solved>,
    /// The point and response of a fast-path evaluation, solved densely only if a gradient is
    /// asked (the gradient then reports the fast path's values, which the caller saw); kept
    /// between evaluations, current when `pending_valid`.
    pending: Option<(Vec<f64>, RideResponse)>,
    pending_valid: bool,
    /// The fast path's buffers.
    fast_work: modal::FastWork,
}

impl<V: VehicleModel> Composed<V> {
    /// Prepares `vehicle` on `excitation` with `parameters` free, and the ISO 2631-1 weighting
    /// filters when `weighted`.
    ///
    /// # Errors
    /// [`ResponseError::NotADesignParameter`]; [`ResponseError::NeedsSpectralRoute`] for a
    /// waviness other than 2 (no finite state realises it); the errors of [`StateSpace::new`]
    /// and [`Evaluator::new`].
    pub fn new(
        vehicle: &V,
        excitation: &RoadExcitation,
        parameters: &[&str],
        weighted: bool,
    ) -> Result<Self, ResponseError> {
        Self::with_filters(vehicle, excitation, parameters, weighted, &[])
    }

    /// [`Self::new`] with the user's `filters` appended, each on one of the model's outputs
    /// (module docs: how a filter plugs in). On a white road a filter's output must be a row
    /// of the state (not the warp's road heights, which only a cut-off makes states).
    ///
    /// ```
    /// use nalgebra::{DMatrix, DVector};
    /// use ridehold_response::{Composed, Correlation, Measure, OutputFilter, RoadExcitation};
    /// use ridehold_road::{Iso8608Class, Road};
    /// use ridehold_vehicle::thesis;
    ///
    /// // a first-order seat low pass at 4 Hz on the head's vertical acceleration
    /// let wc = 2.0 * std::f64::consts::PI * 4.0;
    /// let seat = OutputFilter {
    ///     name: "seat".into(),
    ///     output: "vertical_acceleration".into(),
    ///     a: DMatrix::from_element(1, 1, -wc),
    ///     b: DVector::from_element(1, wc),
    ///     c: DVector::from_element(1, 1.0),
    /// };
    /// let car = thesis::table_5_2_road_holding()?;
    /// let road = RoadExcitation::new(Road::from_class(Iso8608Class::B), 25.0, Correlation::Delayed)?;
    /// let mut e = Composed::with_filters(&car, &road, &["front.damping"], false, &[seat])?;
    /// let r = e.response(&[1400.0])?;
    /// let rms = e.filtered()[0].1;
    /// assert!(rms > 0.0 && rms < r.vertical_acceleration_rms);
    /// let (v, g) = e.gradient(&[(Measure::Filtered(0), 1.0)])?;
    /// assert!(v == rms && g[0].is_finite());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// As [`Self::new`]; [`ResponseError::UnknownOutput`] for a filter on an output the model
    /// does not have; [`ResponseError::NonStationaryOutput`] for one on the warp of a white
    /// road; the filter's own shape and stability errors.
    pub fn with_filters(
        vehicle: &V,
        excitation: &RoadExcitation,
        parameters: &[&str],
        weighted: bool,
        custom: &[OutputFilter],
    ) -> Result<Self, ResponseError> {
        let shape = excitation.shape();
        if !shape.is_rational() {
            return Err(ResponseError::NeedsSpectralRoute {
                waviness: shape.waviness(),
            });
        }
        let names = design_names(vehicle, parameters)?;
        let system = vehicle.system();
        let state = StateSpace::new(&system, &vehicle.outputs())?;
        let mass_inverse = mass_inverse(&system.mass)?;
        let contacts = vehicle.contacts();
        let (n2, m) = (state.a.nrows(), state.inputs());
        let road = RoadStates::of(excitation, &contacts, &state)?;
        let tracks = match &road {
            Some(r) => r.tracks.clone(),
            None => excitation.tracks(&contacts),
        };
        let pairs = noise_pairs(&tracks, road.as_ref().map_or(m, RoadStates::channels))?;
        let plant = match &road {
            None => Some(Evaluator::new(
                vehicle,
                &excitation.with_shape(RoadShape::white()),
                parameters,
            )?),
            // with the road as states the plant's evaluator is not built: check here the rule
            // it would have checked
            Some(_) => {
                check_design_linearity(vehicle, &names)?;
                None
            }
        };
        let mut width = n2 + road.as_ref().map_or(0, RoadStates::states);
        let mut filters = Vec::new();
        if weighted {
            for (o, out) in state.outputs.iter().enumerate() {
                let Some((axis, weighting)) = Weighting::of_role(out.role) else {
                    continue;
                };
                let (a, b, c) = weighting.realisation();
                let nf = a.nrows();
                filters.push(Filter {
                    output: o,
                    axis,
                    a,
                    b,
                    c,
                    offset: width,
                });
                width += nf;
            }
        }
        for (k, f) in custom.iter().enumerate() {
            let filter = f.resolve(&state, CUSTOM + k, width, road.is_some())?;
            width += filter.a.nrows();
            filters.push(filter);
        }
        let mut engine = Composed {
            vehicle: vehicle.clone(),
            slopes: slopes(vehicle, &names)?,
            names,
            mass_inverse,
            tracks,
            pairs,
            wheels: contacts.iter().map(|c| c.wheel).collect(),
            intensity: excitation.intensity(),
            road,
            plant,
            filters,
            width,
            scaling: DVector::from_element(width, 1.0),
            modal: Vec::new(),
            custom_names: custom.iter().map(|f| f.name.clone()).collect(),
            last: None,
            pending: None,
            pending_valid: false,
            fast_work: modal::FastWork::default(),
        };
        // the outputs' kinds are checked once here
        for out in vehicle.outputs() {
            if !matches!(
                out.quantity,
                Quantity::Kinematic { .. } | Quantity::Velocity(_) | Quantity::Acceleration(_)
            ) {
                return Err(ResponseError::UnsupportedOutput {
                    name: out.name.to_string(),
                });
            }
        }
        let (a, _) = engine.assemble(&state);
        engine.scaling = crate::expm::balance(&a).1;
        if engine.plant.is_some() && custom.is_empty() {
            let outputs = vehicle.outputs();
            let mut modal = Vec::with_capacity(engine.filters.len());
            for f in &engine.filters {
                let weighting = if f.axis == 0 {
                    Weighting::Wk
                } else {
                    Weighting::Wd
                };
                let Quantity::Acceleration(c) = &outputs[f.output].quantity else {
                    modal.clear();
                    break;
                };
                modal.push((
                    modal::ModalFilter::new(weighting)?,
                    c.iter().copied().collect(),
                ));
            }
            engine.modal = modal;
        }
        Ok(engine)
    }

    /// The free parameters, in the order [`Self::response`] takes their values.
    pub fn parameters(&self) -> &[&'static str] {
        &self.names
    }

    /// The size of the composed state $z$.
    pub fn states(&self) -> usize {
        self.width
    }

    /// The response at `values` of the free parameters \[SI\], with
    /// [`RideResponse::iso2631`] when the engine is weighted.
    ///
    /// # Errors
    /// [`ResponseError::Count`]; the model's validation error; [`ResponseError::Unstable`];
    /// [`ResponseError::Inaccurate`] when the primal and the dual solution disagree beyond
    /// [`CERTIFIED_TOLERANCE`]; the errors of the plant's evaluator.
    pub fn response(&mut self, values: &[f64]) -> Result<RideResponse, ResponseError> {
        let mut out = match &self.pending {
            Some((_, r)) => r.clone(),
            None => RideResponse::empty(),
        };
        self.response_into(values, &mut out)?;
        Ok(out)
    }

    /// [`Self::response`] written into `out`: on the white road's fast path without
    /// allocation once `out` holds a response of this engine; `out` holds no meaningful value
    /// after an error.
    ///
    /// # Errors
    /// As [`Self::response`].
    pub fn response_into(
        &mut self,
        values: &[f64],
        out: &mut RideResponse,
    ) -> Result<(), ResponseError> {
        self.last = None;
        self.pending_valid = false;
        if !self.modal.is_empty() {
            match self.fast_response_into(values, out) {
                Ok(()) => {
                    match &mut self.pending {
                        Some((v, r)) => {
                            v.clear();
                            v.extend_from_slice(values);
                            r.copy_values_from(out);
                        }
                        None => self.pending = Some((values.to_vec(), out.clone())),
                    }
                    self.pending_valid = true;
                    return Ok(());
                }
                // a filter pole on a plant pole: the dense route
                Err(ResponseError::Inaccurate { .. }) => {}
                Err(e) => return Err(e),
            }
        }
        *out = self.dense_response(values)?;
        Ok(())
    }

    /// $A_z$ and $B_z$ of the plant `state` (module docs).
    fn assemble(&self, state: &StateSpace) -> (DMatrix<f64>, DMatrix<f64>) {
        let (n2, m, w) = (state.a.nrows(), state.inputs(), self.width);
        let mut a = DMatrix::<f64>::zeros(w, w);
        a.view_mut((0, 0), (n2, n2)).copy_from(&state.a);
        let Some(road) = &self.road else {
            let mut b = DMatrix::<f64>::zeros(w, m);
            b.view_mut((0, 0), (n2, m)).copy_from(&state.b);
            for f in &self.filters {
                let nf = f.a.nrows();
                a.view_mut((f.offset, f.offset), (nf, nf)).copy_from(&f.a);
                a.view_mut((f.offset, 0), (nf, n2))
                    .copy_from(&(&f.b * state.outputs[f.output].row.transpose()));
            }
            return (self.similar(&a), self.scale_inputs(&b));
        };
        // the plant sees r' = G rho + E u
        let (nr, nu) = (road.states(), road.channels());
        a.view_mut((0, n2), (n2, nr))
            .copy_from(&(&state.b * &road.g));
        a.view_mut((n2, n2), (nr, nr)).copy_from(&road.a);
        let mut b = DMatrix::<f64>::zeros(w, nu);
        b.view_mut((0, 0), (n2, nu))
            .copy_from(&(&state.b * &road.e));
        b.view_mut((n2, 0), (nr, nu)).copy_from(&road.b);
        for f in &self.filters {
            let nf = f.a.nrows();
            a.view_mut((f.offset, f.offset), (nf, nf)).copy_from(&f.a);
            let out = &state.outputs[f.output];
            a.view_mut((f.offset, 0), (nf, n2))
                .copy_from(&(&f.b * out.row.transpose()));
            // the output's road heights (the warp) drive the filter too
            a.view_mut((f.offset, n2), (nf, nr))
                .copy_from(&(&f.b * (road.heights.transpose() * &out.road).transpose()));
        }
        (self.similar(&a), self.scale_inputs(&b))
    }

    /// $D^{-1}XD$.
    fn similar(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        let d = &self.scaling;
        DMatrix::from_fn(x.nrows(), x.ncols(), |i, j| x[(i, j)] * d[j] / d[i])
    }

    /// $D^{-1}X$.
    fn scale_inputs(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        let d = &self.scaling;
        DMatrix::from_fn(x.nrows(), x.ncols(), |i, j| x[(i, j)] / d[i])
    }

    /// $Dc$.
    fn scale_row(&self, c: DVector<f64>) -> DVector<f64> {
        c.component_mul(&self.scaling)
    }

    /// The name and RMS value of every user's filter ([`Self::with_filters`]) at the last
    /// evaluation, in their order (empty before one).
    pub fn filtered(&self) -> Vec<(&str, f64)> {
        match &self.last {
            Some(s) => self
                .custom_names
                .iter()
                .zip(&s.custom)
                .map(|(n, v)| (n.as_str(), v.max(0.0).sqrt()))
                .collect(),
            None => Vec::new(),
        }
    }

    /// The weighted variances per axis (vertical, fore-aft, lateral) of the last evaluation
    /// at the road's intensity \[m$^2$/s$^4$\].
    pub fn weighted_variances(&self) -> Option<[f64; 3]> {
        self.last.as_ref().map(|s| s.weighted)
    }

    /// The plant outputs' variances of the last evaluation when the road heights are states.
    pub fn plant_variances(&self) -> Option<&[f64]> {
        self.last
            .as_ref()
            .filter(|_| self.road.is_some())
            .map(|s| s.plant_variances.as_slice())
    }
}
