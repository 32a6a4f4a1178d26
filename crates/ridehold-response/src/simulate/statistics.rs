//! Mean squares accumulated as a simulation runs, in [`BATCHES`] consecutive batches, and the
//! standard error of every RMS value from the batch means.
//!
//! A record of $T$ split into $B$ batches much longer than the outputs' correlation times gives
//! $B$ nearly independent estimates $v_b$ of any value; its standard error is
//! $s_v/\sqrt B$ with $s_v$ their sample standard deviation (the method of batch means). The
//! value itself is taken from the whole record.

use crate::response::RideResponse;
use crate::Iso2631;

/// Batches of a record: 20, each at least half a period of the slowest mode
/// ([`super::MIN_PERIODS`] periods in all).
pub const BATCHES: usize = 20;

/// Sums of squares per batch: every output, and the three weighted axes.
pub(super) struct MeanSquares {
    outputs: usize,
    batch_steps: usize,
    sums: Vec<f64>,
    weighted: Vec<[f64; 3]>,
    counts: Vec<usize>,
}

impl MeanSquares {
    /// For `outputs` outputs over a record of `steps` steps.
    pub(super) fn new(outputs: usize, steps: usize) -> Self {
        MeanSquares {
            outputs,
            batch_steps: steps.div_ceil(BATCHES).max(1),
            sums: vec![0.0; outputs * BATCHES],
            weighted: vec![[0.0; 3]; BATCHES],
            counts: vec![0; BATCHES],
        }
    }

    /// The sums of the batch that step `kept` of the record falls in: its outputs' and its
    /// weighted axes'.
    pub(super) fn batch(&mut self, kept: usize) -> (&mut [f64], &mut [f64; 3]) {
        let b = (kept / self.batch_steps).min(BATCHES - 1);
        self.counts[b] += 1;
        let sums = &mut self.sums[b * self.outputs..(b + 1) * self.outputs];
        (sums, &mut self.weighted[b])
    }

    /// The mean squares of the outputs and of the weighted axes over the whole record
    /// (`None`) or over batch `b`.
    pub(super) fn means(&self, batch: Option<usize>) -> (Vec<f64>, [f64; 3]) {
        let batches = batch.map_or(0..BATCHES, |b| b..b + 1);
        let count: usize = self.counts[batches.clone()].iter().sum();
        let mut outputs = vec![0.0; self.outputs];
        let mut weighted = [0.0; 3];
        for b in batches {
            for (o, s) in outputs
                .iter_mut()
                .zip(&self.sums[b * self.outputs..(b + 1) * self.outputs])
            {
                *o += s;
            }
            for (w, s) in weighted.iter_mut().zip(&self.weighted[b]) {
                *w += s;
            }
        }
        let n = count.max(1) as f64;
        (
            outputs.iter().map(|s| s / n).collect(),
            weighted.map(|s| s / n),
        )
    }
}

/// The sample mean and the standard error of the mean, $s/\sqrt N$, of `values` field by
/// field ([`RideResponse::values`]), as responses shaped like `template`.
pub(crate) fn mean_and_error(
    template: &RideResponse,
    values: &[Vec<f64>],
) -> (RideResponse, RideResponse) {
    let (mean, error) = column_statistics(values);
    (template.with_values(&mean), template.with_values(&error))
}

/// Standard errors of the ISO 2631-1 weighted values [m/s$^2$].
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Iso2631Error {
    /// Of the $W_k$-weighted vertical value.
    pub vertical: f64,
    /// Of the $W_d$-weighted fore-aft value.
    pub fore_aft: f64,
    /// Of the $W_d$-weighted lateral value.
    pub lateral: f64,
    /// Of the vibration total value.
    pub total: f64,
}

/// The same for the weighted values: their means (each run's total value averaged, and its
/// reaction) and their standard errors.
pub(crate) fn iso_mean_and_error(values: &[[f64; 4]]) -> (Iso2631, Iso2631Error) {
    let rows: Vec<Vec<f64>> = values.iter().map(|v| v.to_vec()).collect();
    let (m, e) = column_statistics(&rows);
    let mean = Iso2631 {
        total: m[3],
        comfort: crate::comfort_reaction(m[3]),
        ..Iso2631::from_rms([m[0], m[1], m[2]])
    };
    let error = Iso2631Error {
        vertical: e[0],
        fore_aft: e[1],
        lateral: e[2],
        total: e[3],
    };
    (mean, error)
}

/// The four weighted values of `w`.
pub(crate) fn iso_values(w: &Iso2631) -> [f64; 4] {
    [w.vertical, w.fore_aft, w.lateral, w.total]
}

/// Column means and standard errors of the mean of equally long rows.
fn column_statistics(rows: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let n = rows.len() as f64;
    let width = rows.first().map_or(0, Vec::len);
    let mut mean = vec![0.0; width];
    let mut error = vec![0.0; width];
    for c in 0..width {
        let m = rows.iter().map(|r| r[c]).sum::<f64>() / n;
        let ss: f64 = rows.iter().map(|r| (r[c] - m).powi(2)).sum();
        mean[c] = m;
        error[c] = if rows.len() > 1 {
            (ss / (n - 1.0) / n).sqrt()
        } else {
            0.0
        };
    }
    (mean, error)
}
