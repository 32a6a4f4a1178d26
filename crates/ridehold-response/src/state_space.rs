//! The state-space form of a mechanical system in relative coordinates.

use nalgebra::{DMatrix, DVector};
use ridehold_vehicle::{MechanicalSystem, Output, Quantity, Role};

use crate::ResponseError;

/// One output as a row of the state: $y = c^T x$.
#[derive(Debug, Clone, PartialEq)]
pub struct StateOutput {
    /// The output's name.
    pub name: &'static str,
    /// Its role in $J_1$, $J_2$.
    pub role: Role,
    /// The row $c$ ($2n$).
    pub row: DVector<f64>,
}

/// $\dot x = Ax + B\dot r$ with the state $x = [q - S r;\ \dot q]$, where $S = K^{-1}F$ is the
/// static response of the coordinates to road displacements.
///
/// Why this state and not the thesis's $[\dot q; \ddot q]$ (Eq. 3.4): both are driven by the
/// white road *velocity*, and both have the same $A$, but $q - Sr$ is the deflection of every
/// spring from its static position, so tyre loads and suspension working space are rows of the
/// state, and the thesis's state is exactly $x_\text{thesis} = Ax$, hence
/// $P_\text{thesis} = APA^T$ (tested). $B = [-S;\ 0]$.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// $A = \begin{bmatrix}0 & I\\ -M^{-1}K & -M^{-1}C\end{bmatrix}$ (Eq. 2.12), $2n\times 2n$.
    pub a: DMatrix<f64>,
    /// $B = [-S;\ 0]$, $2n\times m$: column $j$ is the state jump of a unit step of road $j$.
    pub b: DMatrix<f64>,
    /// $F = M^{-1}K$.
    pub f: DMatrix<f64>,
    /// $H = M^{-1}C$.
    pub h: DMatrix<f64>,
    /// $S = K^{-1}F_r$, the static response of $q$ to the road displacements ($n\times m$).
    pub static_response: DMatrix<f64>,
    /// $M^{-1}F_r$, the thesis's input matrix block (Eq. 3.4).
    pub force_input: DMatrix<f64>,
    /// The outputs as state rows.
    pub outputs: Vec<StateOutput>,
}

impl StateSpace {
    /// Builds the state space of `system` with `outputs`.
    ///
    /// # Errors
    /// [`ResponseError::MassNotPositiveDefinite`], [`ResponseError::StiffnessSingular`],
    /// [`ResponseError::Dimension`], or [`ResponseError::NonStationaryOutput`] for an output that
    /// depends on the absolute road height.
    pub fn new(system: &MechanicalSystem, outputs: &[Output]) -> Result<Self, ResponseError> {
        let n = system.dof();
        let m = system.inputs();
        for (what, mat) in [
            ("damping", &system.damping),
            ("stiffness", &system.stiffness),
        ] {
            if mat.shape() != (n, n) {
                return Err(ResponseError::Dimension {
                    what: format!("{what} matrix is {:?}, mass is {n}x{n}", mat.shape()),
                });
            }
        }
        if system.road_input.nrows() != n {
            return Err(ResponseError::Dimension {
                what: format!(
                    "road input has {} rows, expected {n}",
                    system.road_input.nrows()
                ),
            });
        }
        let chol = system
            .mass
            .clone()
            .cholesky()
            .ok_or(ResponseError::MassNotPositiveDefinite)?;
        let f = chol.solve(&system.stiffness);
        let h = chol.solve(&system.damping);
        let force_input = chol.solve(&system.road_input);
        let static_response = system
            .stiffness
            .clone()
            .lu()
            .solve(&system.road_input)
            .ok_or(ResponseError::StiffnessSingular)?;
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n)).copy_from(&(-&f));
        a.view_mut((n, n), (n, n)).copy_from(&(-&h));
        let mut b = DMatrix::zeros(2 * n, m);
        b.view_mut((0, 0), (n, m)).copy_from(&(-&static_response));

        let mut rows = Vec::with_capacity(outputs.len());
        for out in outputs {
            let row = match &out.quantity {
                Quantity::Kinematic { coordinates, road } => {
                    check_len(out.name, coordinates.len(), n)?;
                    check_len(out.name, road.len(), m)?;
                    // y = c_q^T (e + S r) + c_r^T r: stationary only if S^T c_q + c_r = 0.
                    let leak = static_response.transpose() * coordinates + road;
                    let scale = coordinates.norm() * static_response.norm() + road.norm();
                    if leak.norm() > 1e-9 * scale.max(f64::MIN_POSITIVE) {
                        return Err(ResponseError::NonStationaryOutput {
                            name: out.name.to_string(),
                        });
                    }
                    let mut r = DVector::zeros(2 * n);
                    r.rows_mut(0, n).copy_from(coordinates);
                    r
                }
                Quantity::Velocity(c) => {
                    check_len(out.name, c.len(), n)?;
                    let mut r = DVector::zeros(2 * n);
                    r.rows_mut(n, n).copy_from(c);
                    r
                }
                Quantity::Acceleration(c) => {
                    check_len(out.name, c.len(), n)?;
                    // qdd = -F e - H v
                    let mut r = DVector::zeros(2 * n);
                    r.rows_mut(0, n).copy_from(&(-f.transpose() * c));
                    r.rows_mut(n, n).copy_from(&(-h.transpose() * c));
                    r
                }
            };
            rows.push(StateOutput {
                name: out.name,
                role: out.role,
                row,
            });
        }
        Ok(StateSpace {
            a,
            b,
            f,
            h,
            static_response,
            force_input,
            outputs: rows,
        })
    }

    /// Number of degrees of freedom $n$ (the state has $2n$).
    pub fn dof(&self) -> usize {
        self.f.nrows()
    }

    /// Number of road inputs $m$.
    pub fn inputs(&self) -> usize {
        self.b.ncols()
    }
}

fn check_len(name: &str, got: usize, want: usize) -> Result<(), ResponseError> {
    if got == want {
        Ok(())
    } else {
        Err(ResponseError::Dimension {
            what: format!("output {name:?} has {got} coefficients, expected {want}"),
        })
    }
}
