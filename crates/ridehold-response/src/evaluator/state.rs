//! The matrices of one prepared evaluation from the parameter values: $C$ and $K$ by their
//! prepared slopes, $F = M^{-1}K$, $H = M^{-1}C$, $S = K^{-1}F_r$, $B$ and (for delays) $A$.
#![allow(clippy::needless_range_loop)] // index loops over small matrices read as the formulas

use ridehold_vehicle::VehicleModel;

use super::Evaluator;
use crate::linalg::{lu_factor_into, lu_solve, matmul_into, second_order_state_into};
use crate::simd::sized;
use crate::ResponseError;

impl<V: VehicleModel> Evaluator<V> {
    /// Validates `values` and builds $C$, $K$, $F$, $H$, $S$, $B$ and (for delays) $A$.
    pub(super) fn state_matrix(&mut self, values: &[f64]) -> Result<(), ResponseError> {
        // the bundled models' sizes as constants (`crate::simd::sized`)
        let n = self.n;
        sized!(n in [4, 7] => self.state_matrix_sized(values, n))
    }

    #[inline(always)]
    fn state_matrix_sized(&mut self, values: &[f64], n: usize) -> Result<(), ResponseError> {
        if values.len() != self.names.len() {
            return Err(ResponseError::Count {
                quantity: "parameter values",
                got: values.len(),
                expected: self.names.len(),
            });
        }
        // validated like the model's constructor, once for all the values
        self.vehicle = self.vehicle.with_parameters(&self.names, values)?;
        let (m, w) = (self.inputs, 2 * n);
        let ws = &mut self.ws;
        // C and K are affine in every rate: value at the prepared point plus slopes.
        ws.damping.copy_from_slice(&self.damping_base);
        ws.stiffness.copy_from_slice(&self.stiffness_base);
        for (i, &v) in values.iter().enumerate() {
            let dv = v - self.base_values[i];
            if dv != 0.0 {
                for &(e, s) in &self.damping_slopes[i] {
                    ws.damping[e] += dv * s;
                }
                for &(e, s) in &self.stiffness_slopes[i] {
                    ws.stiffness[e] += dv * s;
                }
            }
        }
        // F = M^-1 K, H = M^-1 C
        match &self.mass_inverse_diagonal {
            Some(d) => {
                for i in 0..n {
                    for j in 0..n {
                        ws.f[i * n + j] = d[i] * ws.stiffness[i * n + j];
                        ws.h[i * n + j] = d[i] * ws.damping[i * n + j];
                    }
                }
            }
            None => {
                matmul_into(&self.mass_inverse, &ws.stiffness, &mut ws.f, n);
                matmul_into(&self.mass_inverse, &ws.damping, &mut ws.h, n);
            }
        }
        if !ws.f.iter().chain(&ws.h).all(|v| v.is_finite()) {
            return Err(ResponseError::NotFinite {
                quantity: "M^-1 K or M^-1 C",
            });
        }
        // S = K^-1 F_r and B = [-S; 0]
        ws.stiffness_lu.copy_from_slice(&ws.stiffness);
        lu_factor_into(&mut ws.stiffness_lu, n, &mut ws.stiffness_piv)
            .map_err(|_| ResponseError::StiffnessSingular)?;
        ws.b.fill(0.0);
        for j in 0..m {
            let s = &mut ws.static_response[j * n..(j + 1) * n];
            for i in 0..n {
                s[i] = self.road_input[i * m + j];
            }
            lu_solve(&ws.stiffness_lu, &ws.stiffness_piv, n, s);
            for i in 0..n {
                ws.b[j * w + i] = -s[i];
            }
        }
        if !ws.static_response.iter().all(|v| v.is_finite()) {
            return Err(ResponseError::NotFinite {
                quantity: "the static response K^-1 F_r",
            });
        }
        // A = [0 I; -F -H]
        if self.needs_state_matrix {
            second_order_state_into(&ws.f, &ws.h, n, &mut ws.a);
        }
        Ok(())
    }
}
