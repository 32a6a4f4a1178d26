//! The composed engine's dense route: the whole composed state's Lyapunov equation, certified
//! by its dual (every road shape, and the fallback of the white road's fast path, `modal.rs`).

use ridehold_vehicle::VehicleModel;

use super::*;

impl<V: VehicleModel> Composed<V> {
    /// [`Self::response`] by the dense composed state, certified by its dual.
    pub(super) fn dense_response(&mut self, values: &[f64]) -> Result<RideResponse, ResponseError> {
        let vehicle = with_values(&self.vehicle, &self.names, values)?;
        let mut plant_response = match &mut self.plant {
            Some(e) => Some(e.response(values)?),
            None => None,
        };
        let system = vehicle.system();
        // with the road as states the plant's stability is certified here: by the
        // modal certificate, or else by the Schur form's eigenvalues
        let modal = self
            .plant
            .is_none()
            .then(|| modal_certificate(&system.mass, &system.damping, &system.stiffness));
        if let Some(Modal::Undamped { frequency }) = modal {
            return Err(ResponseError::Unstable {
                eigenvalue: num_complex::Complex::new(0.0, frequency),
            });
        }
        let state = StateSpace::new(&system, &vehicle.outputs())?;
        let (a, b) = self.assemble(&state);
        let q = noise_term(&a, &b, self.intensity, &self.tracks)?;
        let schur = RealSchur::new(&a)?;
        if matches!(modal, Some(Modal::Undecided)) {
            schur.check_stable()?;
        }
        let p = schur.solve_stable(&q)?;
        let n2 = state.a.nrows();
        let plant_rows: Vec<DVector<f64>> = match &self.road {
            Some(road) => state
                .outputs
                .iter()
                .map(|o| {
                    let mut c = DVector::zeros(self.width);
                    c.rows_mut(0, n2).copy_from(&o.row);
                    c.rows_mut(n2, road.states())
                        .copy_from(&(road.heights.transpose() * &o.road));
                    self.scale_row(c)
                })
                .collect(),
            None => Vec::new(),
        };
        let filter_rows: Vec<DVector<f64>> = self
            .filters
            .iter()
            .map(|f| {
                let mut c = DVector::zeros(self.width);
                c.rows_mut(f.offset, f.c.len()).copy_from(&f.c);
                self.scale_row(c)
            })
            .collect();
        let quad = |c: &DVector<f64>| (c.transpose() * &p * c)[(0, 0)];
        let plant_variances: Vec<f64> = plant_rows.iter().map(quad).collect();
        let mut weighted = [0.0f64; 3];
        let mut custom = vec![0.0; self.filters.len()];
        for (f, c) in self.filters.iter().zip(&filter_rows) {
            match f.axis {
                axis @ 0..CUSTOM => weighted[axis] += quad(c),
                k => custom[k - CUSTOM] = quad(c),
            }
        }
        custom.truncate(self.filters.iter().filter(|f| f.axis >= CUSTOM).count());
        // the dual certificate over groups of outputs
        let mut groups: Vec<(Vec<&DVector<f64>>, f64)> = Vec::new();
        let iso_total: f64 = weighted.iter().sum();
        let iso_rows: Vec<&DVector<f64>> = self
            .filters
            .iter()
            .zip(&filter_rows)
            .filter(|(f, _)| f.axis < CUSTOM)
            .map(|(_, c)| c)
            .collect();
        if !iso_rows.is_empty() {
            groups.push((iso_rows, iso_total));
        }
        for (f, c) in self.filters.iter().zip(&filter_rows) {
            if f.axis >= CUSTOM {
                groups.push((vec![c], custom[f.axis - CUSTOM]));
            }
        }
        if !plant_rows.is_empty() {
            let comfort: Vec<usize> = (0..state.outputs.len())
                .filter(|&o| {
                    matches!(
                        state.outputs[o].role,
                        Role::ComfortVertical | Role::ComfortForeAft | Role::ComfortLateral
                    )
                })
                .collect();
            let v: f64 = comfort.iter().map(|&o| plant_variances[o]).sum();
            groups.push((comfort.iter().map(|&o| &plant_rows[o]).collect(), v));
            for (o, out) in state.outputs.iter().enumerate() {
                if matches!(out.role, Role::TyreLoad(_) | Role::SuspensionDeflection(_)) {
                    groups.push((vec![&plant_rows[o]], plant_variances[o]));
                }
            }
        }
        let all = [
            plant_variances.as_slice(),
            weighted.as_slice(),
            custom.as_slice(),
        ]
        .concat();
        if !all.iter().all(|v| v.is_finite()) {
            return Err(ResponseError::NotFinite {
                quantity: "a composed variance",
            });
        }
        let mut w = DMatrix::<f64>::zeros(self.width, self.width);
        let mut count = 0.0;
        for (rows, v) in &groups {
            if *v > 0.0 {
                count += 1.0;
                for c in rows {
                    w += (*c * c.transpose()) / *v;
                }
            }
        }
        if count > 0.0 {
            let l = schur.solve_adjoint(&w)?;
            let dual = (l.component_mul(&q)).sum();
            let estimate = (dual - count).abs() / count;
            if estimate.is_nan() || estimate > CERTIFIED_TOLERANCE {
                return Err(ResponseError::Inaccurate {
                    estimate,
                    tolerance: CERTIFIED_TOLERANCE,
                });
            }
        }
        let mut response = match plant_response.take() {
            Some(r) => r,
            None => {
                let r = RideResponse::from_variances(
                    &state,
                    &plant_variances,
                    &self.wheels,
                    self.intensity,
                );
                r.check_finite()?;
                r
            }
        };
        if self.filters.iter().any(|f| f.axis < CUSTOM) {
            response.iso2631 = Some(Iso2631::from_rms(weighted.map(|v| v.max(0.0).sqrt())));
        }
        self.last = Some(Solved {
            stiffness: system.stiffness.clone(),
            state,
            a,
            b,
            p,
            schur,
            plant_rows,
            filter_rows,
            plant_variances,
            weighted,
            custom,
            response: response.clone(),
        });
        self.vehicle = vehicle;
        Ok(response)
    }
}
