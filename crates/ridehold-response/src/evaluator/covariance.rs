//! The covariance and the output variances of one prepared evaluation: the noise term with its
//! delays (Eq. 5.20) and the warp's lag integrals, the second-order Lyapunov solve and its
//! certificate, and every output's variance with its road-height terms.
#![allow(clippy::needless_range_loop)] // index loops over small matrices read as the formulas

use nalgebra::DMatrix;
use ridehold_vehicle::VehicleModel;

use super::{Evaluator, Kind};
use crate::input::accumulate_noise;
use crate::linalg::{dot, lu_solve};
use crate::lyapunov::CERTIFIED_TOLERANCE;
use crate::response::certify_stable;
use crate::road_height::{
    apply_state_inverse, euclidean, height_variance, not_stationary, road_coefficients,
    stationary_on,
};
use crate::ResponseError;

impl<V: VehicleModel> Evaluator<V> {
    /// The noise term, $P$, its certificate and the output variances; with `same_matrices`
    /// for the matrices of the last successful evaluation on a new road, whose Lyapunov
    /// factors the solve reuses.
    pub(super) fn covariance_and_outputs(
        &mut self,
        same_matrices: bool,
    ) -> Result<(), ResponseError> {
        let (n, m, w) = (self.n, self.inputs, 2 * self.n);
        let ws = &mut self.ws;
        // The road coefficients g = S^T c_q + c_r of the kinematic outputs (S changes with the
        // springs: checked at every evaluation), stationary only if they cancel per track.
        let mut sees_road = false;
        for (norm, column) in ws
            .column_norms
            .iter_mut()
            .zip(ws.static_response.chunks_exact(n))
        {
            *norm = euclidean(column);
        }
        for (o, out) in self.outputs.iter().enumerate() {
            let (g, scale) = (
                &mut ws.road[o * m..(o + 1) * m],
                &mut ws.road_scale[o * m..(o + 1) * m],
            );
            match &out.kind {
                Kind::Kinematic {
                    coordinates,
                    coordinate_norm,
                    road,
                } => {
                    let norms = &ws.column_norms;
                    road_coefficients(
                        coordinates,
                        *coordinate_norm,
                        road,
                        &ws.static_response,
                        |j| norms[j],
                        g,
                        scale,
                    );
                    if !stationary_on(g, scale, &self.tracks) {
                        return Err(not_stationary(out.name, &ws.stiffness, n));
                    }
                    sees_road |= g.iter().any(|&v| v != 0.0);
                }
                _ => g.fill(0.0),
            }
        }
        let need_lags = sees_road && self.needs_state_matrix;
        // The noise term Q (Eq. 5.20), see `noise_term`.
        ws.q.fill(0.0);
        ws.lags.fill(0.0);
        // A unit intensity: every RMS value is proportional to sqrt(q), applied at the end, so
        // an extreme road level cannot overflow the covariance.
        accumulate_noise(
            &self.noise,
            &ws.a,
            &ws.b,
            1.0,
            &mut ws.expm,
            &mut ws.phi,
            &mut ws.q,
            need_lags.then_some(&mut ws.lags[..]),
        )?;
        if need_lags {
            let (lu, piv) = (&ws.stiffness_lu, &ws.stiffness_piv);
            for j in 0..m {
                if self.delays[j].1 > 0.0 {
                    apply_state_inverse(
                        &mut ws.lags[j * w..(j + 1) * w],
                        &self.mass_rows,
                        &ws.damping,
                        |v| lu_solve(lu, piv, n, v),
                        &mut ws.work,
                    );
                }
            }
        }
        let solved = if same_matrices {
            ws.lyapunov
                .solve_same_matrix(&ws.f, &ws.h, &ws.q, &mut ws.p)
        } else {
            ws.lyapunov.solve(&ws.f, &ws.h, &ws.q, &mut ws.p)
        };
        certify_stable(
            solved.map(|()| &ws.p[..]),
            w,
            &mut ws.chol,
            || state_matrix(n, &ws.f, &ws.h),
            || {
                (
                    self.mass.clone(),
                    DMatrix::from_row_slice(n, n, &ws.damping),
                    DMatrix::from_row_slice(n, n, &ws.stiffness),
                )
            },
        )?;
        for (o, out) in self.outputs.iter().enumerate() {
            let row = &mut ws.rows[o * w..(o + 1) * w];
            row.fill(0.0);
            match &out.kind {
                Kind::Kinematic { coordinates, .. } => row[..n].copy_from_slice(coordinates),
                Kind::Velocity(c) => row[n..].copy_from_slice(c),
                Kind::Acceleration(c) => {
                    // qdd = -F e - H v
                    for i in 0..n {
                        if c[i] != 0.0 {
                            for j in 0..n {
                                row[j] -= ws.f[i * n + j] * c[i];
                                row[n + j] -= ws.h[i * n + j] * c[i];
                            }
                        }
                    }
                }
            }
            let g = &ws.road[o * m..(o + 1) * m];
            // the warp of a statically indeterminate support (`road_height.rs`)
            let heights = if g.iter().any(|&v| v != 0.0) {
                height_variance(row, g, &ws.lags, &self.delays)
            } else {
                0.0
            };
            let mut var = heights;
            for r in 0..w {
                if row[r] != 0.0 {
                    var += row[r] * dot(&ws.p[r * w..(r + 1) * w], row);
                }
            }
            if !var.is_finite() {
                return Err(ResponseError::NotFinite {
                    quantity: "an output variance",
                });
            }
            if let Some(p2) = ws.lyapunov.cross_checked() {
                // an ill-conditioned solve: the output itself must agree between the two
                // solutions, to the certified tolerance of its value, above the rounding floor
                // of its row (a variance that is zero by symmetry is rounding noise in both)
                let (mut other, mut spread) = (heights, 0.0);
                for r in 0..w {
                    if row[r] != 0.0 {
                        other += row[r] * dot(&p2[r * w..(r + 1) * w], row);
                        spread += row[r].abs() * ws.p[r * w + r].abs().sqrt();
                    }
                }
                let allowed =
                    CERTIFIED_TOLERANCE * var.abs().max(other.abs()) + 1e-12 * spread * spread;
                let diff = (var - other).abs();
                if diff.is_nan() || diff > allowed {
                    return Err(ResponseError::Inaccurate {
                        estimate: diff / var.abs().max(other.abs()).max(f64::MIN_POSITIVE),
                        tolerance: CERTIFIED_TOLERANCE,
                    });
                }
            }
            // rounding may leave a zero variance slightly negative
            ws.unit_variances[o] = var.max(0.0);
            ws.variances[o] = self.intensity * ws.unit_variances[o];
        }
        for (scaled, v) in ws.p_scaled.iter_mut().zip(&ws.p) {
            *scaled = self.intensity * v;
        }
        Ok(())
    }
}

/// $A = [0, I; -F, -H]$ from the row-major $F$ and $H$ of $n$ degrees of freedom (for the rare
/// eigenvalue test of stability).
fn state_matrix(n: usize, f: &[f64], h: &[f64]) -> DMatrix<f64> {
    let mut a = vec![0.0; 4 * n * n];
    crate::linalg::second_order_state_into(f, h, n, &mut a);
    DMatrix::from_row_slice(2 * n, 2 * n, &a)
}
