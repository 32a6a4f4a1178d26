//! The exact gradient on the prepared path: any weighted sum of measures and its derivative
//! with respect to the evaluator's free parameters, at the last evaluated point, from the
//! evaluator's own $P$, $F$, $H$, $S$, lag integrals and prepared slopes of $C$ and $K$.
//!
//! The adjoint method of the module docs of `gradient.rs` ([`crate::measure_gradient`] runs on it;
//! `docs/theory.md` §7 and §9), arranged so that its cost does not grow with the number of
//! parameters and nothing allocates:
//!
//! 1. one adjoint Lyapunov solve $A^T\Lambda + \Lambda A + W = 0$ for the whole combination,
//!    through $\Lambda = TYT$, $T = \mathrm{diag}(K, -M)$, which turns it into
//!    $AY + YA^T + T^{-1}WT^{-1} = 0$ with the *same* $A$: the primal's factorisation of the
//!    reduced system is reused, one pair of triangular solves;
//! 2. every term of $\mathrm dJ$ written as a contraction with $\mathrm dA$ (whose only non-zero
//!    rows are $[-\mathrm dF, -\mathrm dH]$) and with $\mathrm dB$ (whose only non-zero rows are
//!    $K^{-1}\mathrm dK\,S$): two coefficient matrices $G_A$ ($n\times 2n$) and $G_B$
//!    ($n\times m$), the delayed terms' Fréchet derivatives by one adjoint Fréchet derivative
//!    per distinct delay ([`crate::expm`]'s `adjoint_frechet`, on the value's own Padé factor);
//! 3. those mapped to the coefficients of $\mathrm dK$ and $\mathrm dC$,
//!    $G_K = M^{-T}G_F + K^{-T}G_BS^T$, $G_C = M^{-T}G_H$ ($G_F$, $G_H$ the two halves of
//!    $-G_A$), and contracted with each parameter's sparse slopes.

use ridehold_vehicle::VehicleModel;

use super::gradient_work::{
    matvec, sandwich, sandwich_diagonal, stiffness_and_damping_coefficients, Coefficients,
};
use super::{Evaluator, Kind};
use crate::input::NoisePair;
use crate::linalg::{dot, lu_solve_rows};
use crate::{Measure, ResponseError, RideResponse};

/// Terms of another quantity's derivative that the plant's adjoint gathers with its own
/// ([`Evaluator::gradient_with`]), at unit road intensity and pre-multiplied by $\sqrt q$ (the
/// plant scales its gradient by $\sqrt q$ at the end): $\langle W, \mathrm dP\rangle$ with
/// $W = \sum\mathrm{sym}(xy^T)$, $\langle G_A, \mathrm dA\rangle$ on $\mathrm dA$'s lower rows,
/// $\langle G_B, \mathrm dB\rangle$ on $\mathrm dB$'s upper rows, and $r_p^T\,\mathrm d\phi_p$
/// for each delayed pair's $\phi_p = e^{A\tau}b_j$.
#[derive(Debug, Clone, Default)]
pub(crate) struct PlantTerms {
    /// The pairs $(x, y)$ of $W$, $2\cdot2n$ each.
    pub(crate) weight: Vec<f64>,
    /// $n\times2n$, the layout of the plant's $G_A$.
    pub(crate) ga: Vec<f64>,
    /// $n\times m$, the layout of the plant's $G_B$.
    pub(crate) gb: Vec<f64>,
    /// $r_p$ for each delayed pair in the order of the plant's pairs, $2n$ each.
    pub(crate) delayed: Vec<f64>,
}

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
    pub fn gradient(
        &mut self,
        combination: &[(Measure, f64)],
    ) -> Result<(f64, Vec<f64>), ResponseError> {
        let mut gradient = vec![0.0; self.names.len()];
        let value = self.gradient_into(combination, &mut gradient)?;
        Ok((value, gradient))
    }

    /// As [`Self::gradient`], writing the gradient into `gradient` (one entry per free
    /// parameter) and returning the value: the optimiser's path, free of allocation.
    ///
    /// # Errors
    /// As [`Self::gradient`]; [`ResponseError::Count`] for a `gradient` of the wrong length.
    pub fn gradient_into(
        &mut self,
        combination: &[(Measure, f64)],
        gradient: &mut [f64],
    ) -> Result<f64, ResponseError> {
        self.gradient_with(combination, None, gradient)
    }

    /// [`Self::gradient_into`] with the terms `extra` of another quantity's derivative
    /// gathered by the same adjoint solve (the weighted variances of the composed engine's
    /// fast path, `composed/modal/gradient.rs`), added to the gradient but not to the value.
    ///
    /// # Errors
    /// As [`Self::gradient_into`].
    pub(crate) fn gradient_with(
        &mut self,
        combination: &[(Measure, f64)],
        extra: Option<&PlantTerms>,
        gradient: &mut [f64],
    ) -> Result<f64, ResponseError> {
        if !self.evaluated {
            return Err(ResponseError::NotEvaluated);
        }
        if gradient.len() != self.names.len() {
            return Err(ResponseError::Count {
                quantity: "gradient entries",
                got: gradient.len(),
                expected: self.names.len(),
            });
        }
        let (n, m, w) = (self.n, self.inputs, 2 * self.n);
        if let Some(extra) = extra {
            let delayed = self.ws.phi.len();
            let sizes = [
                (extra.ga.len(), n * w),
                (extra.gb.len(), n * m),
                (extra.delayed.len(), delayed),
                (extra.weight.len() % (2 * w), 0),
            ];
            if let Some(&(got, expected)) = sizes.iter().find(|(got, want)| got != want) {
                return Err(ResponseError::Count {
                    quantity: "entries of another quantity's gradient terms",
                    got,
                    expected,
                });
            }
        }
        let (ws, gw) = (&mut self.ws, &mut self.gradient_work);
        // the weights of the output variances, from the response at unit intensity (kept
        // between calls: assembled again in place, without allocation)
        let roles = || self.outputs.iter().map(|o| o.role);
        let unit = match gw.unit.take() {
            Some(mut unit) => {
                unit.reassemble(roles(), &ws.unit_variances, 1.0);
                unit
            }
            None => RideResponse::assemble(roles(), &ws.unit_variances, &self.wheels, 1.0),
        };
        gw.alpha.fill(0.0);
        let mut value = 0.0;
        let mut weights = Ok(());
        for &(measure, weight) in combination {
            if weight != 0.0 {
                match measure.accumulate(weight, &unit, roles(), &mut gw.alpha) {
                    Ok(v) => value += v,
                    Err(e) => {
                        weights = Err(e);
                        break;
                    }
                }
            }
        }
        gw.unit = Some(unit);
        weights?;
        // K^-1 = K^-1 I, all columns in one solve
        gw.kinv.fill(0.0);
        for i in 0..n {
            gw.kinv[i * n + i] = 1.0;
        }
        lu_solve_rows(&ws.stiffness_lu, &ws.stiffness_piv, n, &mut gw.kinv);
        let (kinv, minv, mass) = (&gw.kinv, &self.mass_inverse, &self.mass_rows);
        let row = |o: usize| &ws.rows[o * w..(o + 1) * w];
        // t = T^-1 r = [K^-1 r_1; -M^-1 r_2]
        let minv_diagonal = self.mass_inverse_diagonal.as_deref();
        let t_inverse = |r: &[f64], t: &mut [f64]| {
            let (lo, hi) = t.split_at_mut(n);
            for (u, krow) in lo.iter_mut().zip(kinv.chunks_exact(n)) {
                *u = dot(krow, &r[..n]);
            }
            match minv_diagonal {
                Some(d) => {
                    for ((u, &di), &ri) in hi.iter_mut().zip(d).zip(&r[n..]) {
                        *u = -di * ri;
                    }
                }
                None => {
                    for (u, mrow) in hi.iter_mut().zip(minv.chunks_exact(n)) {
                        *u = -dot(mrow, &r[n..]);
                    }
                }
            }
        };

        // 1. the adjoint: right-hand side T^-1 W T^-1 = sum_o alpha_o t_o t_o^T with
        // t_o = T^-1 r_o (K, M symmetric: model rule 1), then Y, then Lambda = T Y T
        gw.rhs.fill(0.0);
        for (o, &a) in gw.alpha.iter().enumerate() {
            if a == 0.0 {
                continue;
            }
            t_inverse(row(o), &mut gw.u);
            for i in 0..w {
                let s = a * gw.u[i];
                if s != 0.0 {
                    for (x, &uj) in gw.rhs[i * w..(i + 1) * w].iter_mut().zip(&gw.u) {
                        *x += s * uj;
                    }
                }
            }
        }
        // another quantity's weights sym(x y^T) on P: T^-1 sym(x y^T) T^-1 = sym(t_x t_y^T)
        if let Some(extra) = extra {
            for pair in extra.weight.chunks_exact(2 * w) {
                let (x, y) = pair.split_at(w);
                t_inverse(x, &mut gw.u);
                t_inverse(y, &mut gw.v);
                for i in 0..w {
                    let (ui, vi) = (0.5 * gw.u[i], 0.5 * gw.v[i]);
                    for ((r, &uj), &vj) in
                        gw.rhs[i * w..(i + 1) * w].iter_mut().zip(&gw.u).zip(&gw.v)
                    {
                        *r += ui * vj + vi * uj;
                    }
                }
            }
        }
        ws.lyapunov.solve_again(&ws.f, &ws.h, &gw.rhs, &mut gw.y)?;
        match &self.mass_inverse_diagonal {
            Some(_) => {
                let d = &mut gw.u[..n];
                for (i, x) in d.iter_mut().enumerate() {
                    *x = -mass[i * n + i];
                }
                sandwich_diagonal(&ws.stiffness, d, &gw.y, &mut gw.product, &mut gw.lambda, n);
            }
            None => {
                for (d, &s) in gw.nn.iter_mut().zip(mass) {
                    *d = -s;
                }
                sandwich(
                    &ws.stiffness,
                    &gw.nn,
                    &gw.y,
                    &mut gw.product,
                    &mut gw.lambda,
                    n,
                );
            }
        }
        let lambda = &gw.lambda;

        // 2. the coefficients G_A of dA's lower rows and G_B of dB's upper rows
        let p = &ws.p;
        // 2 tr(Lambda dA P): G_A += 2 Lambda P
        for (ga, lrow) in gw
            .ga
            .chunks_exact_mut(w)
            .zip(lambda[n * w..].chunks_exact(w))
        {
            ga.fill(0.0);
            for (&l, prow) in lrow.iter().zip(p.chunks_exact(w)) {
                if l != 0.0 {
                    for (g, &pv) in ga.iter_mut().zip(prow) {
                        *g += 2.0 * l * pv;
                    }
                }
            }
        }
        // the acceleration rows r_o = [-F^T c; -H^T c]: 2 alpha_o (P r_o)^T dr_o
        for (o, out) in self.outputs.iter().enumerate() {
            let a = gw.alpha[o];
            if let (Kind::Acceleration(c), true) = (&out.kind, a != 0.0) {
                matvec(p, row(o), &mut gw.v);
                for (i, &ci) in c.iter().enumerate() {
                    if ci != 0.0 {
                        for b in 0..w {
                            gw.ga[i * w + b] += 2.0 * a * ci * gw.v[b];
                        }
                    }
                }
            }
        }
        if let Some(extra) = extra {
            for (g, &x) in gw.ga.iter_mut().zip(&extra.ga) {
                *g += x;
            }
        }
        // the noise of inputs seen together: tr(Lambda dQ), dQ = db_j b_k^T + b_j db_k^T
        for j in 0..m {
            let bj = &ws.b[j * w..(j + 1) * w];
            matvec(lambda, bj, &mut gw.lambda_b[j * w..(j + 1) * w]);
        }
        gw.gb.fill(0.0);
        if let Some(extra) = extra {
            gw.gb.copy_from_slice(&extra.gb);
        }
        for pair in &self.noise {
            if let NoisePair::Same { j, k } = *pair {
                for i in 0..n {
                    gw.gb[i * m + j] += gw.lambda_b[k * w + i];
                    gw.gb[i * m + k] += gw.lambda_b[j * w + i];
                }
            }
        }
        // the warp: u_j = -2 sum_o alpha_o g_oj r_o, v_j = A^-T u_j, whose term
        // -v_j^T dA X_j gives G_A -= v_j X_j^T (X_j the lag integrals)
        let g_of = |o: usize, j: usize| ws.road[o * m + j];
        for j in 0..m {
            gw.has_warp[j] = false;
            if self.delays[j].1 == 0.0 {
                continue;
            }
            gw.u.fill(0.0);
            for (o, &a) in gw.alpha.iter().enumerate() {
                let g = g_of(o, j);
                if a != 0.0 && g != 0.0 {
                    for (x, &r) in gw.u.iter_mut().zip(row(o)) {
                        *x -= 2.0 * a * g * r;
                    }
                }
            }
            if gw.u.iter().all(|&x| x == 0.0) {
                continue;
            }
            gw.has_warp[j] = true;
            // A^T v = u: v_2 = -F^-T u_1 = -M K^-1 u_1, v_1 = u_2 + H^T v_2
            let v = &mut gw.warp[j * w..(j + 1) * w];
            let (v1, v2) = v.split_at_mut(n);
            for (x, krow) in gw.v[..n].iter_mut().zip(kinv.chunks_exact(n)) {
                *x = dot(krow, &gw.u[..n]);
            }
            match &self.mass_inverse_diagonal {
                // M diagonal with M^-1
                Some(_) => {
                    for (i, x) in v2.iter_mut().enumerate() {
                        *x = -mass[i * n + i] * gw.v[i];
                    }
                }
                None => {
                    for (x, mrow) in v2.iter_mut().zip(mass.chunks_exact(n)) {
                        *x = -dot(mrow, &gw.v[..n]);
                    }
                }
            }
            // v_1 = u_2 + H^T v_2, by the rows of H
            v1.copy_from_slice(&gw.u[n..]);
            for (&vk, hrow) in v2.iter().zip(ws.h.chunks_exact(n)) {
                if vk != 0.0 {
                    for (x, &hv) in v1.iter_mut().zip(hrow) {
                        *x += hv * vk;
                    }
                }
            }
            let lags = &ws.lags[j * w..(j + 1) * w];
            for (garow, &va) in gw.ga.chunks_exact_mut(w).zip(v2.iter()) {
                if va != 0.0 {
                    for (g, &l) in garow.iter_mut().zip(lags) {
                        *g -= va * l;
                    }
                }
            }
        }
        // the delayed terms, one group per distinct delay
        for gi in 0..gw.groups.len() {
            let group = &gw.groups[gi];
            let live_warp = group.warp.iter().any(|&(j, _)| gw.has_warp[j]);
            if group.noise.is_empty() && !live_warp {
                continue;
            }
            let delay = group.delay;
            if ws.expm.prepared_time().to_bits() != delay.to_bits() {
                ws.expm.prepare(&ws.a, delay)?;
            }
            // one product with (e^{A tau})^T per delayed pair and per live warp pair
            let live = group.warp.iter().filter(|&&(j, _)| gw.has_warp[j]).count();
            ws.expm.expect_applications(group.noise.len() + live);
            let mut factors = 0;
            for &(j, k, d) in &group.noise {
                // 2 db_k . Lambda phi, phi = e^{A tau} b_j as the evaluation formed it, and
                // r^T d phi = r^T (d e^{A tau} b_j + e^{A tau} db_j) with r = 2 Lambda b_k (plus
                // another quantity's coefficient of d phi): E += b_j r^T
                matvec(lambda, &ws.phi[d * w..(d + 1) * w], &mut gw.v);
                for i in 0..n {
                    gw.gb[i * m + k] += 2.0 * gw.v[i];
                }
                let f = factors * w..(factors + 1) * w;
                let r = &mut gw.right[f.clone()];
                for (x, &l) in r.iter_mut().zip(&gw.lambda_b[k * w..(k + 1) * w]) {
                    *x = 2.0 * l;
                }
                if let Some(extra) = extra {
                    for (x, &e) in r.iter_mut().zip(&extra.delayed[d * w..(d + 1) * w]) {
                        *x += e;
                    }
                }
                ws.expm.apply_transpose(r, &mut gw.v)?;
                for i in 0..n {
                    gw.gb[i * m + j] += gw.v[i];
                }
                gw.left[f].copy_from_slice(&ws.b[j * w..(j + 1) * w]);
                factors += 1;
            }
            for &(j, k) in &group.warp {
                if !gw.has_warp[j] {
                    continue;
                }
                // (phi^T v_j - v_j) . db_k; E += b_k v_j^T
                let v = &gw.warp[j * w..(j + 1) * w];
                ws.expm.apply_transpose(v, &mut gw.u)?;
                for i in 0..n {
                    gw.gb[i * m + k] += gw.u[i] - v[i];
                }
                let f = factors * w..(factors + 1) * w;
                gw.left[f.clone()].copy_from_slice(&ws.b[k * w..(k + 1) * w]);
                gw.right[f].copy_from_slice(v);
                factors += 1;
            }
            // tr(E d e^{A tau}) = tr(G dA): G_A += G^T
            let f = ..factors * w;
            ws.expm
                .adjoint_frechet(&gw.left[f], &gw.right[f], &mut gw.frechet)?;
            for a in 0..n {
                for b in 0..w {
                    gw.ga[a * w + b] += gw.frechet[b * w + n + a];
                }
            }
        }
        // the outputs that see the road heights: their coefficients g_oj = S_j^T c_q + c_rj
        // move with S, dg_oj = -(db_j)^T c_q
        for (o, &a) in gw.alpha.iter().enumerate() {
            if a == 0.0 || (0..m).all(|j| g_of(o, j) == 0.0) {
                continue;
            }
            let r = row(o);
            for j in 0..m {
                let lags = &ws.lags[j * w..(j + 1) * w];
                let mut coefficient = -2.0 * a * crate::linalg::dot(r, lags);
                let (tj, dj) = self.delays[j];
                for k in 0..m {
                    let (tk, dk) = self.delays[k];
                    if tj == tk {
                        coefficient += 2.0 * a * g_of(o, k) * dj.min(dk);
                    }
                }
                for i in 0..n {
                    gw.gb[i * m + j] -= coefficient * r[i];
                }
            }
        }

        // 3. G_K = M^-T G_F + K^-T G_B S^T and G_C = M^-T G_H, G_F and G_H the halves of -G_A
        stiffness_and_damping_coefficients(
            &Coefficients {
                kinv,
                minv,
                minv_diagonal: self.mass_inverse_diagonal.as_deref(),
                gb: &gw.gb,
                static_response: &ws.static_response,
                ga: &gw.ga,
            },
            &mut gw.nn,
            &mut gw.gk,
            &mut gw.gc,
            n,
            m,
        );
        let scale = self.intensity.sqrt();
        for (i, g) in gradient.iter_mut().enumerate() {
            let mut acc = 0.0;
            for &(e, s) in &self.stiffness_slopes[i] {
                acc += s * gw.gk[e];
            }
            for &(e, s) in &self.damping_slopes[i] {
                acc += s * gw.gc[e];
            }
            *g = scale * acc;
        }
        if !gradient.iter().all(|g| g.is_finite()) {
            return Err(ResponseError::NotFinite {
                quantity: "the gradient",
            });
        }
        Ok(value * scale)
    }
}
