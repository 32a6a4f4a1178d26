//! The composed engine's exact gradient: one adjoint solve of the composed state, the delayed
//! noise term's Fréchet derivative by one block exponential per delay, and the slopes of the
//! state's parts (module docs of [`super`]).

use nalgebra::{DMatrix, DVector};
use ridehold_vehicle::{Quantity, VehicleModel};

use super::{Composed, CUSTOM};
use crate::design::RateSlope;
use crate::input::NoisePair;
use crate::{Index, Measure, ResponseError};

impl<V: VehicleModel> Composed<V> {
    /// [`Self::gradient`] written into `gradient` (one entry per free parameter), returning
    /// the value: without allocation on the white road's fast path.
    ///
    /// # Errors
    /// As [`Self::gradient`]; [`ResponseError::Count`] for a `gradient` of the wrong length.
    pub fn gradient_into(
        &mut self,
        combination: &[(Measure, f64)],
        gradient: &mut [f64],
    ) -> Result<f64, ResponseError> {
        if self.last.is_none() && self.pending_valid {
            match self.fast_gradient_into(combination, gradient) {
                Err(ResponseError::Inaccurate { .. }) => {}
                other => return other,
            }
        }
        crate::engine::copy_gradient(self.gradient(combination)?, gradient)
    }

    /// The value and exact gradient of $\sum_i w_i\,\text{measure}_i$ at the last
    /// evaluation's point, in the order of [`Self::parameters`]; the measures may include
    /// [`Index::ComfortIso2631`] when the engine is weighted.
    ///
    /// # Errors
    /// [`ResponseError::NotEvaluated`] before a successful [`Self::response`];
    /// [`ResponseError::ZeroMeasure`]; [`ResponseError::NotWeighted`] for the ISO total of an
    /// engine without the filters; the adjoint solve's errors.
    #[allow(non_snake_case)]
    pub fn gradient(
        &mut self,
        combination: &[(Measure, f64)],
    ) -> Result<(f64, Vec<f64>), ResponseError> {
        if self.last.is_none() && self.pending_valid {
            // the fast path's own derivative, or the dense state's where a shifted solve of
            // the derivative is too near singular
            let mut gradient = vec![0.0; self.names.len()];
            match self.fast_gradient_into(combination, &mut gradient) {
                Err(ResponseError::Inaccurate { .. }) => {}
                other => return other.map(|value| (value, gradient)),
            }
            if let Some((values, fast)) = self.pending.clone() {
                self.dense_response(&values)?;
                if let Some(s) = self.last.as_mut() {
                    s.response = fast;
                }
            }
        }
        let Some(s) = self.last.as_ref() else {
            return Err(ResponseError::NotEvaluated);
        };
        let np = self.names.len();
        let mut value = 0.0;
        let mut grad = vec![0.0; np];
        // the weights alpha of each composed row's variance
        let mut plant_alpha = vec![0.0; s.plant_rows.len()];
        let mut filter_alpha = vec![0.0; s.filter_rows.len()];
        let mut plant_part = Vec::new();
        for &(measure, weight) in combination {
            if weight == 0.0 {
                continue;
            }
            match measure {
                Measure::Filtered(k) => {
                    let Some((i, _)) = self
                        .filters
                        .iter()
                        .enumerate()
                        .find(|(_, f)| f.axis == CUSTOM + k)
                    else {
                        return Err(ResponseError::OutOfRange {
                            item: "filter",
                            index: k,
                            count: self.custom_names.len(),
                        });
                    };
                    let sigma = s.custom[k].max(0.0).sqrt();
                    if sigma.is_nan() || sigma <= 0.0 {
                        return Err(ResponseError::ZeroMeasure);
                    }
                    value += weight * sigma;
                    filter_alpha[i] += weight / (2.0 * sigma);
                }
                Measure::Index(Index::ComfortIso2631) => {
                    if !self.filters.iter().any(|f| f.axis < CUSTOM) {
                        return Err(ResponseError::NotWeighted);
                    }
                    let total = s.response.iso2631.as_ref().map_or(0.0, |w| w.total);
                    if total.is_nan() || total <= 0.0 {
                        return Err(ResponseError::ZeroMeasure);
                    }
                    value += weight * total;
                    for (a, f) in filter_alpha.iter_mut().zip(&self.filters) {
                        if f.axis < CUSTOM {
                            *a += weight / (2.0 * total);
                        }
                    }
                }
                _ if self.plant.is_some() => plant_part.push((measure, weight)),
                _ => {
                    value += measure.accumulate(
                        weight,
                        &s.response,
                        s.state.outputs.iter().map(|o| o.role),
                        &mut plant_alpha,
                    )?;
                }
            }
        }
        if let Some(plant) = self.plant.as_mut() {
            if !plant_part.is_empty() {
                let (v, g) = plant.gradient(&plant_part)?;
                value += v;
                for (x, y) in grad.iter_mut().zip(g) {
                    *x += y;
                }
            }
        }
        let rows: Vec<(&DVector<f64>, f64)> = s
            .plant_rows
            .iter()
            .zip(&plant_alpha)
            .chain(s.filter_rows.iter().zip(&filter_alpha))
            .filter(|(_, a)| **a != 0.0)
            .map(|(r, a)| (r, *a))
            .collect();
        if rows.is_empty() {
            return Ok((value, grad));
        }
        let w = self.width;
        let n2 = s.state.a.nrows();
        let n = n2 / 2;
        let mut W = DMatrix::<f64>::zeros(w, w);
        for (c, alpha) in &rows {
            W += (*c * c.transpose()) * *alpha;
        }
        let L = s.schur.solve_adjoint(&W)?;
        let P = &s.p;
        let q = self.intensity;
        // G collects tr(dA G^T-pairing): dV += sum_ab dA_ab G_ba
        let mut G = (P * &L) * 2.0;
        // the delayed pairs: the adjoint derivative of e^{A tau} per delay, and e^{A tau}
        let mut exps: Vec<(f64, DMatrix<f64>)> = Vec::new();
        let mut delays: Vec<f64> = self
            .pairs
            .iter()
            .filter_map(|p| match p {
                NoisePair::Delayed { delay, .. } => Some(*delay),
                NoisePair::Same { .. } => None,
            })
            .collect();
        delays.dedup_by(|x, y| x.to_bits() == y.to_bits());
        let a_rows: Vec<f64> = (0..w * w).map(|k| s.a[(k / w, k % w)]).collect();
        let mut work = crate::expm::ExpmWork::new(w);
        let mut out = vec![0.0; w * w];
        for &tau in &delays {
            // N = sum 2q b_j (L b_k)^T (L symmetric), by its factors: the adjoint derivative of
            // e^{A tau} (`expm/frechet.rs`) gives tau L(A tau, N), what the top-right block of
            // exp([[A tau, N], [0, A tau]]) times tau gave, at a fraction of the cost
            let (mut left, mut right) = (Vec::new(), Vec::new());
            for p in &self.pairs {
                if let NoisePair::Delayed { j, k, delay } = *p {
                    if delay.to_bits() == tau.to_bits() {
                        left.extend(s.b.column(j).iter().map(|v| 2.0 * q * v));
                        right.extend((&L * s.b.column(k)).iter());
                    }
                }
            }
            work.prepare(&a_rows, tau)?;
            work.adjoint_frechet(&left, &right, &mut out)?;
            G += DMatrix::from_row_slice(w, w, &out);
            work.matrix(&mut out);
            if !out.iter().all(|v| v.is_finite()) {
                return Err(ResponseError::NotFinite {
                    quantity: "the matrix exponential",
                });
            }
            exps.push((tau, DMatrix::from_row_slice(w, w, &out)));
        }
        let exp_of = |tau: f64| -> &DMatrix<f64> {
            &exps
                .iter()
                .find(|(t, _)| t.to_bits() == tau.to_bits())
                .expect("every delay has its exponential")
                .1
        };
        let lu = s.stiffness.clone().lu();
        let S = &s.state.static_response;
        for (k, slope) in self.slopes.iter().enumerate() {
            let rate = RateSlope::new(slope, &self.mass_inverse, &lu, S)?;
            let dS = &rate.dS;
            let (mut dA, plant_dB) = rate.plant(w);
            let dB = match &self.road {
                // A_z[x, rho] = B G and B_z[x, u] = B E, with B = [-S; 0]
                Some(road) => {
                    let nr = road.states();
                    dA.view_mut((0, n2), (n, nr)).copy_from(&(-dS * &road.g));
                    plant_dB * &road.e
                }
                None => plant_dB,
            };
            let d_acc = |c: &DVector<f64>| rate.acceleration_row(c);
            let outputs = self.vehicle.outputs();
            for f in &self.filters {
                let nf = f.a.nrows();
                match &outputs[f.output].quantity {
                    Quantity::Acceleration(c) => {
                        dA.view_mut((f.offset, 0), (nf, n2))
                            .copy_from(&(&f.b * d_acc(c).transpose()));
                    }
                    Quantity::Kinematic { coordinates, .. } if self.road.is_some() => {
                        // the road part g = S^T c_q + c_r of its input, on the road's states
                        let road = self.road.as_ref().expect("matched");
                        let dg = road.heights.transpose() * (dS.transpose() * coordinates);
                        dA.view_mut((f.offset, n2), (nf, road.states()))
                            .copy_from(&(&f.b * dg.transpose()));
                    }
                    _ => {}
                }
            }
            let dA = self.similar(&dA);
            let dB = self.scale_inputs(&dB);
            let mut d = (dA.component_mul(&G.transpose())).sum();
            // the rows' own slopes (plant outputs in the road-height mode)
            for ((c, alpha), out) in s.plant_rows.iter().zip(&plant_alpha).zip(&outputs) {
                if *alpha == 0.0 {
                    continue;
                }
                let mut dc_row = DVector::<f64>::zeros(w);
                match &out.quantity {
                    Quantity::Kinematic { coordinates, .. } => {
                        if let Some(road) = &self.road {
                            dc_row.rows_mut(n2, road.states()).copy_from(
                                &(road.heights.transpose() * (dS.transpose() * coordinates)),
                            );
                        }
                    }
                    Quantity::Acceleration(cq) => {
                        dc_row.rows_mut(0, n2).copy_from(&d_acc(cq));
                    }
                    _ => {}
                }
                let dc_row = self.scale_row(dc_row);
                d += 2.0 * alpha * (dc_row.transpose() * P * c)[(0, 0)];
            }
            // the noise term's input slopes
            for p in &self.pairs {
                match *p {
                    NoisePair::Same { j, k: kk } => {
                        let (bj, bk) = (s.b.column(j), s.b.column(kk));
                        let (dbj, dbk) = (dB.column(j), dB.column(kk));
                        d += q
                            * ((bk.transpose() * &L * dbj)[(0, 0)]
                                + (dbk.transpose() * &L * bj)[(0, 0)]);
                    }
                    NoisePair::Delayed { j, k: kk, delay } => {
                        let e = exp_of(delay);
                        let phi = e * s.b.column(j);
                        let bk = s.b.column(kk);
                        let dphi = e * dB.column(j);
                        d += 2.0
                            * q
                            * ((bk.transpose() * &L * dphi)[(0, 0)]
                                + (dB.column(kk).transpose() * &L * phi)[(0, 0)]);
                    }
                }
            }
            grad[k] += d;
        }
        // the variance-weighted sum: value so far holds the measures; the gradient of each
        // measure is sum alpha dV
        Ok((value, grad))
    }
}
