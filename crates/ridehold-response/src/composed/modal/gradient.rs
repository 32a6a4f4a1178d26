//! The exact gradient of the fast path's weighted variances (`docs/theory.md` 12.5), without the
//! composed state: each filter's derivative as terms that the plant's own adjoint gathers
//! ([`PlantTerms`]), so that the ISO 2631-1 total costs the plant's one adjoint solve and four
//! complex solves per pole of positive imaginary part.
//!
//! With $(A^T + \mu_rI)v_r = a$, $(A^T - \mu_rI)u_r = a$ and
//! $\psi_{r,p} = e^{A\tau}b_j - e^{\mu_r\tau}b_j$ for each delayed pair $p = (j, k, \tau)$, a
//! filter's variance at unit intensity is
//! $s = 4\,\mathrm{Re}\sum_r\kappa_r\big[a^TPv_r + \sum_p(u_r^T\psi_{r,p})(b_k^Tv_r)\big]$ over the
//! poles of positive imaginary part (the conjugates give the conjugate terms). With
//! $(A + \mu_rI)\tilde y_r = \kappa_r(Pa + \sum_p(u_r^T\psi_{r,p})b_k)$ and
//! $(A - \mu_rI)\tilde z_r = \kappa_r\sum_p(b_k^Tv_r)\psi_{r,p}$ its derivative is
//! $\langle W, \mathrm dP\rangle + \langle C_A, \mathrm dA\rangle + w_a^T\mathrm da
//! + \sum_p(w_k^T\mathrm db_k + w_j^T\mathrm db_j + r_p^T\,\mathrm d e^{A\tau}\,b_j)$, where
//!
//! - $W = \mathrm{sym}(xa^T)$, $x = 4\,\mathrm{Re}\sum_r\kappa_rv_r$;
//! - $C_A = -4\,\mathrm{Re}\sum_r(v_r\tilde y_r^T + u_r\tilde z_r^T)$;
//! - $w_a = 4\,\mathrm{Re}\sum_r(\kappa_rPv_r + \tilde y_r + \tilde z_r)$, with
//!   $a = [-F^Tc;\ -H^Tc]$, so $w_a^T\mathrm da = \sum_ic_i\,w_a^T\mathrm dA_{n+i,\cdot}$;
//! - $w_k = 4\,\mathrm{Re}\sum_r\kappa_r(u_r^T\psi_{r,p})v_r$;
//! - $r_p = 4\,\mathrm{Re}\sum_r\kappa_r(b_k^Tv_r)u_r$, and
//!   $w_j = (e^{A\tau})^Tr_p - 4\,\mathrm{Re}\sum_r\kappa_r(b_k^Tv_r)e^{\mu_r\tau}u_r$: the plant
//!   forms the first part with the Fréchet term, from $r_p$.

use ridehold_vehicle::VehicleModel;

use super::{
    acceleration_row, delayed_pairs as delayed, dot_real, FastWork, Kept, ModalFilter, ModalWork, C,
};
use crate::composed::Composed;
use crate::evaluator::PlantTerms;
use crate::input::NoisePair;
use crate::{Index, Measure, ResponseError};

/// How far the gradient's formula for a filter's variance may be from the value's double sum,
/// relative: both are exact, and they differ by rounding (about $10^{-14}$ on the bundled
/// models); beyond this the kept solves are not this point's, and the dense route takes over.
const GRADIENT_CHECK: f64 = 1e-9;

/// The buffers of the fast gradient, kept by the engine between calls.
#[derive(Debug, Clone, Default)]
pub(crate) struct GradientWork {
    y: Vec<C>,
    z: Vec<C>,
    pa: Vec<f64>,
    pv: Vec<C>,
    x: Vec<f64>,
    wa: Vec<f64>,
    /// $\psi_{r,p}$ for each delayed pair ($2n$ each), $u_r^T\psi_{r,p}$ and $b_k^Tv_r$.
    psi: Vec<C>,
    u_psi: Vec<C>,
    b_v: Vec<C>,
    terms: PlantTerms,
    plant_part: Vec<(Measure, f64)>,
}

impl ModalFilter {
    /// Adds `scale` times the derivative terms of this filter's variance (module docs) to
    /// `work.terms`, for the acceleration row `acc` $= [-F^Tc;\ -H^Tc]$ of the coefficients `c`
    /// of a plant with unit-intensity covariance `p`, input columns `b` and
    /// the noise `pairs` with the delayed actions `actions` (as [`Self::variance`]), from the
    /// solves and factors `kept` of the variance at the same point; returns the variance at
    /// unit intensity by the formula of the module docs.
    ///
    /// # Errors
    /// [`ResponseError::NotEvaluated`] when `kept` does not hold this filter's solves.
    #[allow(clippy::too_many_arguments)]
    fn gradient_terms(
        &self,
        p: &[f64],
        b: &[f64],
        acc: &[f64],
        c: &[f64],
        pairs: &[NoisePair],
        actions: &[f64],
        scale: f64,
        kept: &[Kept],
        work: &mut GradientWork,
    ) -> Result<f64, ResponseError> {
        let w = acc.len();
        let (n, m) = (w / 2, b.len() / w);
        let zero = C::new(0.0, 0.0);
        let count = delayed(pairs).count();
        if kept.len() != self.mu.len() {
            return Err(ResponseError::NotEvaluated);
        }
        let GradientWork {
            y,
            z,
            pa,
            pv,
            x,
            wa,
            psi,
            u_psi,
            b_v,
            terms,
            ..
        } = work;
        let column = |j: usize| &b[j * w..(j + 1) * w];
        pa.clear();
        pa.extend((0..w).map(|i| (0..w).map(|j| p[i * w + j] * acc[j]).sum::<f64>()));
        for buffer in [&mut *x, &mut *wa] {
            buffer.clear();
            buffer.resize(w, 0.0);
        }
        psi.clear();
        psi.resize(count * w, zero);
        u_psi.clear();
        u_psi.resize(count, zero);
        b_v.clear();
        b_v.resize(count, zero);
        // 2 Re over every pole = 4 Re over those of positive imaginary part
        let k4 = 4.0 * scale;
        let mut value = 0.0;
        for ((&mu, &kappa), Kept { plus, minus }) in self.mu.iter().zip(&self.kappa).zip(kept) {
            let (v, u) = (&plus.x, &minus.x);
            for (d, (j, k, tau)) in delayed(pairs) {
                let growth = (mu * tau).exp();
                let (phi, bj) = (&actions[d * w..(d + 1) * w], column(j));
                let mut up = zero;
                for i in 0..w {
                    let ps = phi[i] - growth * bj[i];
                    psi[d * w + i] = ps;
                    up += u[i] * ps;
                }
                u_psi[d] = up;
                let bv = dot_real(column(k), v);
                b_v[d] = bv;
                // the pair's inputs and its Fréchet coefficient
                let (on_k, on_j) = (kappa * up, kappa * bv);
                for i in 0..n {
                    terms.gb[i * m + k] += k4 * (on_k * v[i]).re;
                    terms.gb[i * m + j] -= k4 * (on_j * growth * u[i]).re;
                }
                for (r, &ui) in terms.delayed[d * w..(d + 1) * w].iter_mut().zip(u.iter()) {
                    *r += k4 * (on_j * ui).re;
                }
            }
            let mut t = dot_real(pa, v);
            for (&up, &bv) in u_psi.iter().zip(b_v.iter()) {
                t += up * bv;
            }
            value += 4.0 * (kappa * t).re;
            // P v, and x += 4 Re kappa v
            pv.clear();
            pv.extend((0..w).map(|i| dot_real(&p[i * w..(i + 1) * w], v)));
            for (xi, &vi) in x.iter_mut().zip(v.iter()) {
                *xi += k4 * (kappa * vi).re;
            }
            // (A + mu I) y~ = kappa (P a + sum_p (u^T psi) b_k)
            y.clear();
            y.extend(pa.iter().map(|&v| kappa * v));
            for (d, (_, k, _)) in delayed(pairs) {
                let f = kappa * u_psi[d];
                for (yi, &bk) in y.iter_mut().zip(column(k)) {
                    *yi += f * bk;
                }
            }
            plus.solve_transposed(y);
            // (A - mu I) z~ = kappa sum_p (b_k^T v) psi
            z.clear();
            z.resize(w, zero);
            if count > 0 {
                for d in 0..count {
                    let f = kappa * b_v[d];
                    for (zi, &ps) in z.iter_mut().zip(&psi[d * w..(d + 1) * w]) {
                        *zi += f * ps;
                    }
                }
                minus.solve_transposed(z);
            }
            // w_a, and C_A on the lower rows of dA
            for i in 0..w {
                wa[i] += k4 * (kappa * pv[i] + y[i] + z[i]).re;
            }
            for r in 0..n {
                let (vr, ur) = (v[n + r], if count > 0 { u[n + r] } else { zero });
                let row = &mut terms.ga[r * w..(r + 1) * w];
                for ((g, &yb), &zb) in row.iter_mut().zip(y.iter()).zip(z.iter()) {
                    *g -= k4 * (vr * yb + ur * zb).re;
                }
            }
        }
        // W = sym(x a^T); w_a^T da through the rows of dA that a reads
        terms.weight.extend_from_slice(x);
        terms.weight.extend_from_slice(acc);
        for (i, &ci) in c.iter().enumerate() {
            if ci != 0.0 {
                for (g, &wv) in terms.ga[i * w..(i + 1) * w].iter_mut().zip(wa.iter()) {
                    *g += ci * wv;
                }
            }
        }
        Ok(value)
    }
}

impl<V: VehicleModel> Composed<V> {
    /// The value of `combination` at the point of the last fast-path response, and its exact
    /// gradient written into `gradient` (module docs): the ISO 2631-1 total's filters as terms
    /// of the plant's adjoint, the plant's own measures in the same solve; no allocation once
    /// the buffers have grown.
    ///
    /// # Errors
    /// [`ResponseError::ZeroMeasure`] for a total of 0; [`ResponseError::OutOfRange`] for a
    /// user's filter (the fast path has none); [`ResponseError::Inaccurate`] for a shifted
    /// solve too near singular (the dense route then takes over); the plant's errors,
    /// [`ResponseError::Count`] for a `gradient` of the wrong length among them.
    pub(in crate::composed) fn fast_gradient_into(
        &mut self,
        combination: &[(Measure, f64)],
        gradient: &mut [f64],
    ) -> Result<f64, ResponseError> {
        let (Some(plant), Some((_, response))) = (self.plant.as_mut(), self.pending.as_ref())
        else {
            return Err(ResponseError::NotEvaluated);
        };
        let FastWork {
            acc,
            gradient: work,
            modal: works,
            ..
        } = &mut self.fast_work;
        work.plant_part.clear();
        let mut iso = 0.0;
        for &(measure, weight) in combination {
            if weight == 0.0 {
                continue;
            }
            match measure {
                Measure::Index(Index::ComfortIso2631) => iso += weight,
                Measure::Filtered(k) => {
                    return Err(ResponseError::OutOfRange {
                        item: "filter",
                        index: k,
                        count: self.custom_names.len(),
                    })
                }
                _ => work.plant_part.push((measure, weight)),
            }
        }
        let (f, h) = plant.f_and_h();
        let n = plant.dof();
        let w = 2 * n;
        let (b, p, pairs) = (
            plant.input_columns(),
            plant.unit_covariance(),
            plant.noise(),
        );
        let actions = plant.delayed_actions();
        let m = b.len() / w;
        let terms = &mut work.terms;
        terms.weight.clear();
        for (buffer, size) in [
            (&mut terms.ga, n * w),
            (&mut terms.gb, n * m),
            (&mut terms.delayed, delayed(pairs).count() * w),
        ] {
            buffer.clear();
            buffer.resize(size, 0.0);
        }
        let mut value = 0.0;
        if iso != 0.0 {
            let total = response.iso2631.as_ref().map_or(0.0, |w| w.total);
            if total.is_nan() || total <= 0.0 {
                return Err(ResponseError::ZeroMeasure);
            }
            value += iso * total;
            // d total = sum_f d sigma_f^2 / (2 total), sigma_f^2 = q s_f, and the plant scales
            // its terms by sqrt(q)
            let scale = iso / (2.0 * total) * plant.intensity().sqrt();
            if works.len() != self.modal.len() {
                return Err(ResponseError::NotEvaluated);
            }
            for ((modal, c), ModalWork { kept, variance, .. }) in
                self.modal.iter().zip(works.iter())
            {
                acceleration_row(f, h, c, acc);
                let unit = modal.gradient_terms(p, b, acc, c, pairs, actions, scale, kept, work)?;
                // the terms come from the value's own solves: their formula must give the
                // value's variance (the double sum) to rounding, or the dense route decides
                let again = plant.intensity() * unit;
                let allowed = GRADIENT_CHECK * variance.abs().max(f64::MIN_POSITIVE);
                if !again.is_finite() || (again - variance).abs() > allowed {
                    return Err(ResponseError::Inaccurate {
                        estimate: (again - variance).abs() / variance.abs().max(f64::MIN_POSITIVE),
                        tolerance: GRADIENT_CHECK,
                    });
                }
            }
        }
        value += plant.gradient_with(&work.plant_part, Some(&work.terms), gradient)?;
        Ok(value)
    }
}

#[cfg(test)]
mod tests {
    use ridehold_road::{Iso8608Class, Road};
    use ridehold_vehicle::{thesis, FullCar, Vehicle, VehicleModel};

    use crate::{Composed, Correlation, Index, Measure, RoadExcitation};

    /// The fast gradient against the dense composed state's (one adjoint of the 22- to
    /// 30-state system, the block Fréchet derivative of its exponential: no code shared but
    /// the plant's matrices), for the ISO total alone and in a sum with J1, J2 and a tyre
    /// load, on the delayed and the in-phase pitch car and on the full car, at designs from
    /// 0.3 to 3 times the file's: to 1e-8 of the largest entry (both are exact; the dense
    /// solve's rounding on 30 states is about 1e-12).
    #[test]
    fn the_fast_gradient_equals_the_dense_one() {
        let cases: Vec<(Vehicle, Vec<&str>)> = vec![
            (
                thesis::table_5_2_road_holding().unwrap().into(),
                vec![
                    "front.spring_stiffness",
                    "front.damping",
                    "rear.spring_stiffness",
                    "rear.damping",
                ],
            ),
            (
                FullCar::example().into(),
                vec![
                    "front.damping",
                    "rear.spring_stiffness",
                    "front.anti_roll_bar_stiffness",
                    "rear.damping",
                ],
            ),
        ];
        let combinations = [
            vec![(Measure::Index(Index::ComfortIso2631), 1.0)],
            vec![
                (Measure::Index(Index::ComfortIso2631), 1.0),
                (Measure::Index(Index::Comfort), 0.3),
                (Measure::Index(Index::RoadHolding), 2e-4),
                (Measure::TyreLoad(1), 1e-4),
            ],
        ];
        for (car, names) in &cases {
            for corr in [Correlation::Delayed, Correlation::InPhase] {
                let road =
                    RoadExcitation::new(Road::from_class(Iso8608Class::C), 18.0, corr).unwrap();
                let mut engine = Composed::new(car, &road, names, true).unwrap();
                let x0: Vec<f64> = names.iter().map(|n| car.parameter(n).unwrap()).collect();
                for factors in [
                    [1.0, 1.0, 1.0, 1.0],
                    [0.3, 3.0, 2.0, 0.5],
                    [2.5, 0.4, 0.7, 3.0],
                ] {
                    let x: Vec<f64> = x0.iter().zip(factors).map(|(v, f)| v * f).collect();
                    for combination in &combinations {
                        engine.response(&x).unwrap();
                        assert!(engine.pending_valid, "the fast path");
                        let (vf, gf) = engine.gradient(combination).unwrap();
                        // the fast gradient, not the dense fallback (which solves the state)
                        assert!(engine.last.is_none(), "the fast gradient was refused");
                        engine.dense_response(&x).unwrap();
                        let (vd, gd) = engine.gradient(combination).unwrap();
                        assert!((vf - vd).abs() <= 1e-9 * vd.abs(), "value {vf} {vd}");
                        let largest = gd.iter().fold(0.0f64, |a, g| a.max(g.abs()));
                        for (k, (a, b)) in gf.iter().zip(&gd).enumerate() {
                            assert!(
                                (a - b).abs() <= 1e-8 * largest,
                                "{} {corr:?} {} at {factors:?}: fast {a:e} dense {b:e}",
                                car.model_name(),
                                names[k]
                            );
                        }
                    }
                }
            }
        }
    }

    /// The gradient's check: terms whose formula does not give the value's variance (here a
    /// kept variance spoiled by 1e-6) are refused as inaccurate, and `gradient` then answers
    /// by the dense state.
    #[test]
    fn terms_that_miss_the_value_are_refused() {
        let car = thesis::table_5_2_road_holding().unwrap();
        let road = RoadExcitation::new(
            Road::from_class(Iso8608Class::C),
            18.0,
            Correlation::Delayed,
        )
        .unwrap();
        let names = ["front.damping", "rear.damping"];
        let mut engine = Composed::new(&car, &road, &names, true).unwrap();
        let x: Vec<f64> = names.iter().map(|n| car.parameter(n).unwrap()).collect();
        let iso = [(Measure::Index(Index::ComfortIso2631), 1.0)];
        engine.response(&x).unwrap();
        engine.fast_work.modal[0].variance *= 1.0 + 1e-6;
        let mut g = vec![0.0; 2];
        assert!(matches!(
            engine.fast_gradient_into(&iso, &mut g),
            Err(crate::ResponseError::Inaccurate { .. })
        ));
        let (_, dense) = engine.gradient(&iso).unwrap();
        assert!(engine.last.is_some(), "answered by the dense state");
        engine.response(&x).unwrap();
        let (_, fast) = engine.gradient(&iso).unwrap();
        for (a, b) in fast.iter().zip(&dense) {
            assert!((a - b).abs() <= 1e-8 * b.abs(), "{a} {b}");
        }
    }
}
