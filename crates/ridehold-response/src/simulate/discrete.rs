//! The simulated system: the plant with the ISO 2631-1 weighting filters appended, each driven
//! by its head acceleration, discretised exactly for an input held constant over a step,
//! $\begin{bmatrix}\Phi & \Gamma\\ 0 & I\end{bmatrix} = \exp\left(\begin{bmatrix}A & B\\ 0 & 0\end{bmatrix}\Delta t\right)$.

use nalgebra::{DMatrix, DVector};

use crate::expm::expm;
use crate::{ResponseError, StateSpace, Weighting};

/// One weighting filter in the simulated state: its axis (0 vertical, 1 fore-aft, 2 lateral),
/// its first state and its output row $c_f$.
pub(super) struct WeightedAxis {
    pub(super) axis: usize,
    pub(super) start: usize,
    pub(super) row: DVector<f64>,
}

/// $x_{k+1} = \Phi x_k + \Gamma u_k$, with $\Phi$ stored row by row without its structural
/// zeros (a filter's rows see the plant and itself).
pub(super) struct Discrete {
    phi: Vec<Vec<(usize, f64)>>,
    gamma: DMatrix<f64>,
    pub(super) weighted: Vec<WeightedAxis>,
}

impl Discrete {
    /// The plant of `state` with its weighting filters, at the step `dt` \[s\].
    ///
    /// # Errors
    /// The matrix exponential's.
    pub(super) fn new(state: &StateSpace, dt: f64) -> Result<Self, ResponseError> {
        let (a, weighted) = with_weightings(state);
        let (n, plant, m) = (a.nrows(), state.a.nrows(), state.inputs());
        let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
        aug.view_mut((0, 0), (n, n)).copy_from(&(&a * dt));
        aug.view_mut((0, n), (plant, m)).copy_from(&(&state.b * dt));
        let e = expm(&aug)?;
        let phi = (0..n)
            .map(|i| {
                (0..n)
                    .filter(|&j| e[(i, j)] != 0.0)
                    .map(|j| (j, e[(i, j)]))
                    .collect()
            })
            .collect();
        Ok(Discrete {
            phi,
            gamma: e.view((0, n), (n, m)).into_owned(),
            weighted,
        })
    }

    /// The state's size: the plant's and the filters'.
    pub(super) fn states(&self) -> usize {
        self.phi.len()
    }

    /// `next` $= \Phi x + \Gamma u$.
    pub(super) fn step(&self, x: &[f64], u: &[f64], next: &mut [f64]) {
        for (i, (row, out)) in self.phi.iter().zip(next.iter_mut()).enumerate() {
            let free: f64 = row.iter().map(|&(j, a)| a * x[j]).sum();
            let forced: f64 = u
                .iter()
                .enumerate()
                .map(|(j, uj)| self.gamma[(i, j)] * uj)
                .sum();
            *out = free + forced;
        }
    }
}

/// $A$ with a block $\big[\begin{smallmatrix}A & 0\\ b_f c^T & A_f\end{smallmatrix}\big]$ for
/// every head acceleration that has an ISO 2631-1 weighting and a non-zero row $c$.
fn with_weightings(state: &StateSpace) -> (DMatrix<f64>, Vec<WeightedAxis>) {
    let plant = state.a.nrows();
    let mut blocks = Vec::new();
    let mut weighted = Vec::new();
    let mut n = plant;
    for out in &state.outputs {
        let Some((axis, weighting)) = Weighting::of_role(out.role) else {
            continue;
        };
        if out.row.iter().all(|&v| v == 0.0) {
            continue;
        }
        let (af, bf, cf) = weighting.realisation();
        let size = af.nrows();
        blocks.push((n, &out.row, af, bf));
        weighted.push(WeightedAxis {
            axis,
            start: n,
            row: cf,
        });
        n += size;
    }
    let mut a = DMatrix::<f64>::zeros(n, n);
    a.view_mut((0, 0), (plant, plant)).copy_from(&state.a);
    for (start, row, af, bf) in blocks {
        let size = af.nrows();
        a.view_mut((start, start), (size, size)).copy_from(&af);
        a.view_mut((start, 0), (size, plant))
            .copy_from(&(bf * row.transpose()));
    }
    (a, weighted)
}
