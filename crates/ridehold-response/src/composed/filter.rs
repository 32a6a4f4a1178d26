//! The filters of the composed state: the ISO 2631-1 weightings and the user's
//! [`OutputFilter`]s, each driven by one of the model's outputs.

use nalgebra::{DMatrix, DVector};

use crate::lyapunov::RealSchur;
use crate::{ResponseError, StateSpace};

/// One weighting filter on one head acceleration.
#[derive(Debug, Clone)]
pub(super) struct Filter {
    /// The plant output it weighs.
    pub(super) output: usize,
    /// 0 vertical, 1 fore-aft, 2 lateral, for an ISO 2631-1 weighting; 3 + k for the k-th
    /// [`OutputFilter`] of [`crate::Composed::with_filters`].
    pub(super) axis: usize,
    pub(super) a: DMatrix<f64>,
    pub(super) b: DVector<f64>,
    pub(super) c: DVector<f64>,
    /// Its first state in $z$.
    pub(super) offset: usize,
}

/// The first axis number of a user's filter ([`Filter::axis`]).
pub(super) const CUSTOM: usize = 3;

/// A strictly proper linear filter on one of the model's outputs $y$:
/// $\dot x_f = A_fx_f + b_fy$, $y_f = c_f^Tx_f$, appended to the composed state
/// ([`crate::Composed::with_filters`]): a seat, a human-body model, a sensor. $y_f$'s RMS is
/// [`crate::Composed::filtered`] and its gradient [`crate::Measure::Filtered`].
#[derive(Debug, Clone, PartialEq)]
pub struct OutputFilter {
    /// The filtered output's name.
    pub name: String,
    /// The name of the model's output that drives it (one of [`ridehold_vehicle::VehicleModel::outputs`]).
    pub output: String,
    /// $A_f$ ($n_f\times n_f$, asymptotically stable).
    pub a: DMatrix<f64>,
    /// $b_f$ ($n_f$).
    pub b: DVector<f64>,
    /// $c_f$ ($n_f$).
    pub c: DVector<f64>,
}

impl OutputFilter {
    /// The filter on its output of the plant `state`, as the composed state's `axis`-th block
    /// at `offset`; `roads_are_states` when a cut-off makes the road heights states.
    ///
    /// # Errors
    /// The shape and stability errors of [`Self::check`]; [`ResponseError::UnknownOutput`];
    /// [`ResponseError::NonStationaryOutput`] for a filter on the warp of a white road.
    pub(super) fn resolve(
        &self,
        state: &StateSpace,
        axis: usize,
        offset: usize,
        roads_are_states: bool,
    ) -> Result<Filter, ResponseError> {
        self.check()?;
        let o = state
            .outputs
            .iter()
            .position(|s| s.name == self.output)
            .ok_or_else(|| ResponseError::UnknownOutput {
                name: self.output.clone(),
                known: state
                    .outputs
                    .iter()
                    .map(|s| s.name)
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        if !roads_are_states && state.outputs[o].road.iter().any(|&g| g != 0.0) {
            return Err(ResponseError::NonStationaryOutput {
                name: self.output.clone(),
            });
        }
        Ok(Filter {
            output: o,
            axis,
            a: self.a.clone(),
            b: self.b.clone(),
            c: self.c.clone(),
            offset,
        })
    }

    /// Checks the shapes and that $A_f$ is asymptotically stable.
    ///
    /// # Errors
    /// [`ResponseError::Shape`]; [`ResponseError::Unstable`] or
    /// [`ResponseError::StabilityUncertain`] for $A_f$.
    fn check(&self) -> Result<(), ResponseError> {
        let n = self.a.nrows();
        for (quantity, rows, cols) in [
            ("the filter's A_f", self.a.nrows(), self.a.ncols()),
            ("the filter's b_f", self.b.nrows(), 1),
            ("the filter's c_f", self.c.nrows(), 1),
        ] {
            let expected_cols = if quantity == "the filter's A_f" { n } else { 1 };
            if rows != n || cols != expected_cols || n == 0 {
                return Err(ResponseError::Shape {
                    quantity,
                    rows,
                    cols,
                    expected_rows: n.max(1),
                    expected_cols,
                });
            }
        }
        RealSchur::new(&self.a)?.check_stable()
    }
}
