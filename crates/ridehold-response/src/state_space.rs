//! The state-space form of a mechanical system in relative coordinates.

use nalgebra::{DMatrix, DVector};
use ridehold_vehicle::{MechanicalSystem, Output, Quantity, Role};

use crate::road_height::{euclidean, road_coefficients, stationary_on};
use crate::ResponseError;

/// One output as a row of the state: $y = c^T x$.
#[derive(Debug, Clone, PartialEq)]
pub struct StateOutput {
    /// The output's name.
    pub name: &'static str,
    /// Its role in $J_1$, $J_2$.
    pub role: Role,
    /// The row $c_x$ ($2n$).
    pub row: DVector<f64>,
    /// The coefficients $g = S^Tc_q + c_r$ of the road heights ($m$): $y = c_x^Tx + g^Tr$.
    /// Zero except for the warp of a statically indeterminate support (the full car's tyre
    /// loads, [`crate::RoadHeights`]); entries at the level of rounding are exactly zero.
    pub road: DVector<f64>,
    /// The rounding scale of each entry of `road`.
    pub(crate) road_scale: DVector<f64>,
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
    /// The mass matrix $M$ [kg, kg m$^2$].
    pub mass: DMatrix<f64>,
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
    /// [`ResponseError::Shape`], [`ResponseError::OutputLength`], or [`ResponseError::NonStationaryOutput`] for an output that
    /// depends on the absolute road height.
    pub fn new(system: &MechanicalSystem, outputs: &[Output]) -> Result<Self, ResponseError> {
        let n = system.dof();
        let m = system.inputs();
        check_shapes(system)?;
        let chol = system
            .mass
            .clone()
            .cholesky()
            .ok_or(ResponseError::MassNotPositiveDefinite)?;
        let f = chol.solve(&system.stiffness);
        let h = chol.solve(&system.damping);
        let force_input = chol.solve(&system.road_input);
        if !(f.iter().chain(h.iter()).all(|v| v.is_finite())) {
            return Err(ResponseError::NotFinite {
                quantity: "M^-1 K or M^-1 C",
            });
        }
        let static_response = system
            .stiffness
            .clone()
            .lu()
            .solve(&system.road_input)
            .ok_or(ResponseError::StiffnessSingular)?;
        if !static_response.iter().all(|v| v.is_finite()) {
            return Err(ResponseError::NotFinite {
                quantity: "the static response K^-1 F_r",
            });
        }
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n)).copy_from(&(-&f));
        a.view_mut((n, n), (n, n)).copy_from(&(-&h));
        let mut b = DMatrix::zeros(2 * n, m);
        b.view_mut((0, 0), (n, m)).copy_from(&(-&static_response));

        let mut rows = Vec::with_capacity(outputs.len());
        for out in outputs {
            let mut g = DVector::zeros(m);
            let mut scale = DVector::zeros(m);
            let row = match &out.quantity {
                Quantity::Kinematic { coordinates, road } => {
                    check_len(out.name, coordinates.len(), n)?;
                    check_len(out.name, road.len(), m)?;
                    let (c, s) = (coordinates.as_slice(), static_response.as_slice());
                    road_coefficients(
                        c,
                        euclidean(c),
                        road.as_slice(),
                        s,
                        |j| euclidean(&s[j * n..(j + 1) * n]),
                        g.as_mut_slice(),
                        scale.as_mut_slice(),
                    );
                    // stationary on some grouping of the inputs only if the g sum to zero
                    // over all of them (each track's sum must vanish); the tracks are checked
                    // with the road (`RoadHeights`)
                    if !stationary_on(
                        g.as_slice(),
                        scale.as_slice(),
                        &[(0..m).map(|j| (j, 0.0)).collect()],
                    ) {
                        let k: Vec<f64> = (0..n * n)
                            .map(|i| system.stiffness[(i / n, i % n)])
                            .collect();
                        return Err(crate::road_height::not_stationary(out.name, &k, n));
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
                _ => {
                    return Err(ResponseError::UnsupportedOutput {
                        name: out.name.to_string(),
                    })
                }
            };
            rows.push(StateOutput {
                name: out.name,
                role: out.role,
                row,
                road: g,
                road_scale: scale,
            });
        }
        Ok(StateSpace {
            a,
            b,
            mass: system.mass.clone(),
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
        Err(ResponseError::OutputLength {
            name: name.to_string(),
            got,
            expected: want,
        })
    }
}

/// $C$ and $K$ are $n\times n$ like $M$, and $F_r$ has $n$ rows.
///
/// # Errors
/// [`ResponseError::Shape`] naming the matrix that does not fit.
pub(crate) fn check_shapes(system: &MechanicalSystem) -> Result<(), ResponseError> {
    let n = system.dof();
    let m = system.inputs();
    for (quantity, mat, cols) in [
        ("the mass matrix", &system.mass, n),
        ("the damping matrix", &system.damping, n),
        ("the stiffness matrix", &system.stiffness, n),
        ("the road-input matrix", &system.road_input, m),
    ] {
        if mat.shape() != (n, cols) {
            return Err(ResponseError::Shape {
                quantity,
                rows: mat.nrows(),
                cols: mat.ncols(),
                expected_rows: n,
                expected_cols: cols,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;
    use ridehold_vehicle::{thesis, VehicleModel};

    /// Tyre loads and working spaces of a statically determinate car see no road height
    /// ($g = 0$); the body's absolute height does (it follows the road's random walk), and
    /// `StateSpace::new` refuses it by name.
    #[test]
    fn absolute_height_is_not_stationary() {
        let car = thesis::table_4_1(10e3, 1000.0, 7500.0).unwrap();
        let system = car.system();
        let mut outputs = car.outputs();
        let state = StateSpace::new(&system, &outputs).unwrap();
        for o in &state.outputs {
            assert!(o.road.iter().all(|&g| g == 0.0), "{}", o.name);
        }
        let mut height = DVector::zeros(4);
        height[2] = 1.0;
        outputs.push(Output {
            name: "body_height",
            role: Role::SuspensionDeflection(0),
            quantity: Quantity::Kinematic {
                coordinates: height,
                road: DVector::zeros(2),
            },
        });
        assert!(matches!(
            StateSpace::new(&system, &outputs),
            Err(ResponseError::NonStationaryOutput { ref name }) if name == "body_height"
        ));
    }
}
