//! The exact gradient on the prepared path: any weighted sum of measures and its derivative
//! with respect to the evaluator's free parameters, at the last evaluated point, from the
//! evaluator's own $P$, $F$, $H$, $S$, lag integrals and prepared slopes of $C$ and $K$.
//!
//! The adjoint method of the module docs of `gradient.rs` ([`crate::measure_gradient`] runs on it;
//! `docs/theory.md` §7 and §9): one adjoint Lyapunov solve in second-order form for the whole
//! combination, one block exponential per distinct delay for every Fréchet term, and the
//! parameters' sparse slopes contracted with the result.

use nalgebra::{DMatrix, DVector};
use ridehold_vehicle::VehicleModel;

use super::{Evaluator, Kind};
use crate::input::NoisePair;
use crate::{Measure, ResponseError, RideResponse};

impl<V: VehicleModel> Evaluator<V> {
    /// The value of $\sum_kw_kM_k$ for the `combination` of measures and weights $(M_k, w_k)$,
    /// and its exact gradient with respect to the free parameters, at the values of the last
    /// successful [`Self::evaluate`] (or [`Self::response`]).
    ///
    /// ```
    /// use ridehold_response::{evaluate, Correlation, Evaluator, Index, Measure, RoadExcitation};
    /// use ridehold_road::{Iso8608Class, Road};
    /// use ridehold_vehicle::{thesis, VehicleModel};
    ///
    /// let car = thesis::table_5_2_road_holding()?;
    /// let road = RoadExcitation::new(Road::from_class(Iso8608Class::B), 25.0, Correlation::Delayed)?;
    /// let names = car.design_parameters();
    /// let mut ev = Evaluator::new(&car, &road, names)?;
    /// let values: Vec<f64> = names.iter().map(|n| car.parameter(n)).collect::<Result<_, _>>()?;
    /// ev.evaluate(&values)?;
    /// let (j2, g) = ev.gradient(&[(Measure::Index(Index::RoadHolding), 1.0)])?;
    /// assert!((j2 - evaluate(&car, &road)?.j2).abs() < 1e-12 * j2);
    /// // dJ2/dc_f against a central difference of step 1e-5 c_f
    /// let cf = car.parameter("front.damping")?;
    /// let at = |c: f64| -> Result<f64, Box<dyn std::error::Error>> {
    ///     Ok(evaluate(&car.with_parameter("front.damping", c)?, &road)?.j2)
    /// };
    /// let numeric = (at(cf * (1.0 + 1e-5))? - at(cf * (1.0 - 1e-5))?) / (2e-5 * cf);
    /// assert!((g[1] - numeric).abs() < 1e-6 * j2 / cf);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// [`ResponseError::ZeroMeasure`] when a measure of non-zero weight is zero (its square
    /// root has no derivative); [`ResponseError::OutOfRange`] for a wheel the model does not
    /// have; [`ResponseError::NotEvaluated`] before any successful evaluation; the errors of
    /// the adjoint solve.
    #[allow(non_snake_case)]
    pub fn gradient(
        &mut self,
        combination: &[(Measure, f64)],
    ) -> Result<(f64, Vec<f64>), ResponseError> {
        if !self.evaluated {
            return Err(ResponseError::NotEvaluated);
        }
        let (n, m, w) = (self.n, self.inputs, 2 * self.n);
        let ws = &mut self.ws;
        // the response at unit intensity, for the weights
        let unit = RideResponse::assemble(
            self.outputs.iter().map(|o| o.role),
            &ws.unit_variances,
            &self.wheels,
            1.0,
        );
        let mut alpha = vec![0.0; self.outputs.len()];
        let mut value = 0.0;
        for &(measure, weight) in combination {
            if weight == 0.0 {
                continue;
            }
            value += measure.accumulate(
                weight,
                &unit,
                self.outputs.iter().map(|o| o.role),
                &mut alpha,
            )?;
        }
        let rows = DMatrix::from_row_slice(self.outputs.len(), w, &ws.rows);
        let row = |o: usize| rows.row(o).transpose();
        let P = DMatrix::from_row_slice(w, w, &ws.p);
        let H = DMatrix::from_row_slice(n, n, &ws.h);
        let K = DMatrix::from_row_slice(n, n, &ws.stiffness);
        let Minv = DMatrix::from_row_slice(n, n, &self.mass_inverse);
        let klu = K.clone().lu();
        let kinv = klu.try_inverse().ok_or(ResponseError::StiffnessSingular)?;
        let mut B = DMatrix::zeros(w, m);
        for j in 0..m {
            B.set_column(j, &DVector::from_column_slice(&ws.b[j * w..(j + 1) * w]));
        }
        let S = DMatrix::from_column_slice(n, m, &ws.static_response);

        // the adjoint A^T L + L A + W = 0 through T = diag(K, -M): L = T Y T with
        // A Y + Y A^T + T^-1 W T^-1 = 0
        let mut W = DMatrix::<f64>::zeros(w, w);
        for (o, &a) in alpha.iter().enumerate() {
            if a != 0.0 {
                let r = row(o);
                W.ger(a, &r, &r, 1.0);
            }
        }
        let mut Tinv = DMatrix::<f64>::zeros(w, w);
        Tinv.view_mut((0, 0), (n, n)).copy_from(&kinv);
        Tinv.view_mut((n, n), (n, n)).copy_from(&(-&Minv));
        let rhs = &Tinv * &W * &Tinv;
        let rhs_rows: Vec<f64> = (0..w * w).map(|k| rhs[(k / w, k % w)]).collect();
        let mut y = vec![0.0; w * w];
        ws.adjoint.solve(&ws.f, &ws.h, &rhs_rows, &mut y)?;
        let Y = DMatrix::from_row_slice(w, w, &y);
        let mut T = DMatrix::<f64>::zeros(w, w);
        T.view_mut((0, 0), (n, n)).copy_from(&K);
        T.view_mut((n, n), (n, n)).copy_from(&(-&self.mass));
        let Lambda = &T * Y * &T;
        let PL = &P * &Lambda;

        // warp: u_j = -2 sum_o alpha_o g_oj c_o, v_j = A^-T u_j
        let g_of = |o: usize, j: usize| ws.road[o * m + j];
        let lags = DMatrix::from_column_slice(w, m, &ws.lags);
        let mut warp_vectors: Vec<(usize, DVector<f64>)> = Vec::new();
        for j in 0..m {
            if self.delays[j].1 == 0.0 {
                continue;
            }
            let mut u = DVector::<f64>::zeros(w);
            for (o, &a) in alpha.iter().enumerate() {
                let g = g_of(o, j);
                if a != 0.0 && g != 0.0 {
                    u.axpy(-2.0 * a * g, &row(o), 1.0);
                }
            }
            if u.iter().all(|&x| x == 0.0) {
                continue;
            }
            // A^T v = u: v_2 = -F^-T u_1 = -M K^-1 u_1, v_1 = u_2 + H^T v_2
            let u1 = u.rows(0, n).into_owned();
            let v2 = -(&self.mass * (&kinv * u1));
            let v1 = u.rows(n, n) + H.transpose() * &v2;
            let mut v = DVector::zeros(w);
            v.rows_mut(0, n).copy_from(&v1);
            v.rows_mut(n, n).copy_from(&v2);
            warp_vectors.push((j, v));
        }

        // the delayed terms: one block exponential per distinct delay
        struct Delay {
            delta: f64,
            phi: DMatrix<f64>,
            g: DMatrix<f64>,
        }
        let mut delays: Vec<Delay> = Vec::new();
        let delayed: Vec<(usize, usize, f64)> = self
            .noise
            .iter()
            .filter_map(|p| match *p {
                NoisePair::Delayed { j, k, delay } => Some((j, k, delay)),
                NoisePair::Same { .. } => None,
            })
            .collect();
        let input_delays = &self.delays;
        let mut warp_pairs: Vec<(usize, usize, f64)> = Vec::new();
        for (j, _) in &warp_vectors {
            let (track, tau_j) = input_delays[*j];
            for (k, &(track_k, tau_k)) in input_delays.iter().enumerate() {
                if track_k == track && tau_k < tau_j {
                    warp_pairs.push((*j, k, tau_j - tau_k));
                }
            }
        }
        if !delayed.is_empty() || !warp_pairs.is_empty() {
            let A = DMatrix::from_row_slice(w, w, &ws.a);
            let mut distinct: Vec<f64> = delayed
                .iter()
                .map(|p| p.2)
                .chain(warp_pairs.iter().map(|p| p.2))
                .collect();
            distinct.sort_by(f64::total_cmp);
            distinct.dedup_by(|a, b| a.to_bits() == b.to_bits());
            for delta in distinct {
                let same = |d: f64| d.to_bits() == delta.to_bits();
                let mut e_sum = DMatrix::<f64>::zeros(w, w);
                for &(j, k, _) in delayed.iter().filter(|p| same(p.2)) {
                    let u = &Lambda * B.column(k);
                    e_sum.ger(2.0, &B.column(j), &u, 1.0);
                }
                for &(j, k, _) in warp_pairs.iter().filter(|p| same(p.2)) {
                    let v = &warp_vectors
                        .iter()
                        .find(|(jj, _)| *jj == j)
                        .expect("listed")
                        .1;
                    e_sum.ger(1.0, &B.column(k), v, 1.0);
                }
                // exp([[A Delta, E], [0, A Delta]]) in the evaluator's block exponential (no
                // allocation); E scaled to the size of A Delta, L being linear in it
                let (nx, ne) = (A.norm() * delta, e_sum.norm());
                let scale = if ne > 0.0 && nx > 0.0 { nx / ne } else { 1.0 };
                let w2 = 2 * w;
                let big = &mut ws.frechet_in;
                big.fill(0.0);
                for r in 0..w {
                    for c in 0..w {
                        let x = ws.a[r * w + c] * delta;
                        big[r * w2 + c] = x;
                        big[(w + r) * w2 + w + c] = x;
                        big[r * w2 + w + c] = e_sum[(r, c)] * scale;
                    }
                }
                ws.frechet.prepare(big, 1.0)?;
                ws.frechet.matrix(&mut ws.frechet_out);
                let e = &ws.frechet_out;
                if !e.iter().all(|v| v.is_finite()) {
                    return Err(ResponseError::NotFinite {
                        quantity: "the matrix exponential",
                    });
                }
                delays.push(Delay {
                    delta,
                    phi: DMatrix::from_fn(w, w, |r, c| e[r * w2 + c]),
                    g: DMatrix::from_fn(w, w, |r, c| e[r * w2 + w + c] * (delta / scale)),
                });
            }
        }
        let phi_of = |d: f64| -> &DMatrix<f64> {
            &delays
                .iter()
                .find(|x| x.delta.to_bits() == d.to_bits())
                .expect("every delay has its exponential")
                .phi
        };
        let pair_vectors: Vec<(usize, usize, DVector<f64>, DVector<f64>)> = delayed
            .iter()
            .map(|&(j, k, d)| {
                let phi = phi_of(d);
                let u = &Lambda * B.column(k);
                (j, k, &Lambda * (phi * B.column(j)), phi.transpose() * u)
            })
            .collect();
        let warp_db: Vec<(usize, DVector<f64>)> = warp_pairs
            .iter()
            .map(|&(j, k, d)| {
                let v = &warp_vectors
                    .iter()
                    .find(|(jj, _)| *jj == j)
                    .expect("listed")
                    .1;
                (k, phi_of(d).transpose() * v - v)
            })
            .collect();
        let same_pairs: Vec<(usize, usize)> = self
            .noise
            .iter()
            .filter_map(|p| match *p {
                NoisePair::Same { j, k } => Some((j, k)),
                NoisePair::Delayed { .. } => None,
            })
            .collect();
        let sees_road = (0..self.outputs.len()).any(|o| (0..m).any(|j| g_of(o, j) != 0.0));

        let mut gradient = Vec::with_capacity(self.names.len());
        for i in 0..self.names.len() {
            let mut dK = DMatrix::<f64>::zeros(n, n);
            let mut dC = DMatrix::<f64>::zeros(n, n);
            for &(e, s) in &self.stiffness_slopes[i] {
                dK[(e / n, e % n)] = s;
            }
            for &(e, s) in &self.damping_slopes[i] {
                dC[(e / n, e % n)] = s;
            }
            let dF = &Minv * &dK;
            let dH = &Minv * &dC;
            let mut dA = DMatrix::<f64>::zeros(w, w);
            dA.view_mut((n, 0), (n, n)).copy_from(&(-&dF));
            dA.view_mut((n, n), (n, n)).copy_from(&(-&dH));
            // dB = [K^-1 dK S; 0] (B = [-S; 0], dS = -K^-1 dK S)
            let dS_neg = &kinv * (&dK * &S);
            let mut dB = DMatrix::<f64>::zeros(w, m);
            dB.view_mut((0, 0), (n, m)).copy_from(&dS_neg);

            // 2 sum alpha c^T P dc for the acceleration outputs
            let mut g1 = 0.0;
            for (o, out) in self.outputs.iter().enumerate() {
                if alpha[o] == 0.0 {
                    continue;
                }
                if let Kind::Acceleration(c) = &out.kind {
                    let c = DVector::from_column_slice(c);
                    let mut dc = DVector::<f64>::zeros(w);
                    dc.rows_mut(0, n).copy_from(&(-dF.transpose() * &c));
                    dc.rows_mut(n, n).copy_from(&(-dH.transpose() * &c));
                    g1 += 2.0 * alpha[o] * (row(o).transpose() * &P * dc)[(0, 0)];
                }
            }
            // 2 tr(Lambda dA P)
            let g2 = 2.0 * dA.component_mul(&PL.transpose()).sum();
            // tr(Lambda dQ)
            let mut g3 = 0.0;
            for &(j, k) in &same_pairs {
                g3 += (B.column(k).transpose() * &Lambda * dB.column(j))[(0, 0)]
                    + (dB.column(k).transpose() * &Lambda * B.column(j))[(0, 0)];
            }
            for (j, k, lambda_v, phit_u) in &pair_vectors {
                g3 += 2.0 * (dB.column(*k).dot(lambda_v) + phit_u.dot(&dB.column(*j)));
            }
            for d in &delays {
                g3 += dA.component_mul(&d.g.transpose()).sum();
            }
            // the warp
            let mut g4 = 0.0;
            for (j, v) in &warp_vectors {
                g4 -= dA.component_mul(&(v * lags.column(*j).transpose())).sum();
            }
            for (k, t) in &warp_db {
                g4 += t.dot(&dB.column(*k));
            }
            if sees_road {
                for (o, &a) in alpha.iter().enumerate() {
                    if a == 0.0 || (0..m).all(|j| g_of(o, j) == 0.0) {
                        continue;
                    }
                    let cq = row(o).rows(0, n).into_owned();
                    for j in 0..m {
                        // dg_oj = dS_j^T c_q = -(K^-1 dK S)_j^T c_q
                        let dg = -dS_neg.column(j).dot(&cq);
                        if dg == 0.0 {
                            continue;
                        }
                        g4 -= 2.0 * a * dg * row(o).dot(&lags.column(j));
                        for k in 0..m {
                            let ((tj, dj), (tk, dk)) = (self.delays[j], self.delays[k]);
                            if tj == tk {
                                g4 += 2.0 * a * dg * g_of(o, k) * dj.min(dk);
                            }
                        }
                    }
                }
            }
            gradient.push(g1 + g2 + g3 + g4);
        }
        let scale = self.intensity.sqrt();
        let gradient: Vec<f64> = gradient.iter().map(|g| g * scale).collect();
        if !gradient.iter().all(|g| g.is_finite()) {
            return Err(ResponseError::NotFinite {
                quantity: "the gradient",
            });
        }
        Ok((value * scale, gradient))
    }
}
