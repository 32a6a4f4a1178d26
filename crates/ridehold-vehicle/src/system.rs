//! The model-independent description every vehicle model produces: a linear second-order
//! mechanical system driven by road displacements, with named outputs.

use nalgebra::{DMatrix, DVector};

/// $M\ddot q + C\dot q + Kq = F r$ (Eqs. 2.10, 3.3, 4.1, 5.5): the mass, damping and stiffness
/// matrices of $n$ generalised coordinates $q$ and the road-input matrix $F$ that maps the $m$
/// road displacements $r$ under the tyres to generalised forces.
#[derive(Debug, Clone, PartialEq)]
pub struct MechanicalSystem {
    /// Mass matrix $M$ ($n\times n$) [kg, kg m$^2$].
    pub mass: DMatrix<f64>,
    /// Damping matrix $C$ ($n\times n$) [N s/m, N m s/rad, ...].
    pub damping: DMatrix<f64>,
    /// Stiffness matrix $K$ ($n\times n$) [N/m, N m/rad, ...].
    pub stiffness: DMatrix<f64>,
    /// Road-input matrix $F$ ($n\times m$): column $j$ holds the generalised forces of a unit
    /// displacement of road input $j$ \[N/m\].
    pub road_input: DMatrix<f64>,
    /// Names of the generalised coordinates, in order (`z_s`, `theta`, ...).
    pub coordinates: Vec<&'static str>,
}

impl MechanicalSystem {
    /// Number of degrees of freedom $n$.
    pub fn dof(&self) -> usize {
        self.mass.nrows()
    }

    /// Number of road inputs $m$.
    pub fn inputs(&self) -> usize {
        self.road_input.ncols()
    }
}

/// What an output is, in terms of the coordinates $q$, their accelerations and the road $r$.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Quantity {
    /// $y = c_q^T q + c_r^T r$: a force or deflection of a spring (tyre load, working space).
    Kinematic {
        /// Coefficients of the coordinates $q$.
        coordinates: DVector<f64>,
        /// Coefficients of the road displacements $r$.
        road: DVector<f64>,
    },
    /// $y = c^T \dot q$: a velocity.
    Velocity(DVector<f64>),
    /// $y = c^T \ddot q$: an acceleration.
    Acceleration(DVector<f64>),
}

/// The part an output plays in the performance indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Role {
    /// Vertical acceleration at the driver's head, $\ddot z_s$ [m/s$^2$] (first part of $J_1$).
    ComfortVertical,
    /// Fore-aft acceleration at the driver's head from pitch, $l\ddot\theta$ [m/s$^2$]
    /// (second part of $J_1$, Eq. 5.6).
    ComfortForeAft,
    /// Lateral acceleration at the driver's head from roll, $l\ddot\phi$ [m/s$^2$] (second
    /// part of $J_1$, Eq. 4.5).
    ComfortLateral,
    /// Dynamic tyre load of wheel `i` \[N\]; $J_2$ sums their RMS values (Eqs. 4.8, 5.7).
    TyreLoad(usize),
    /// Suspension deflection (working space) of wheel `i` \[m\], positive in extension.
    SuspensionDeflection(usize),
}

/// One named output $y$ of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// Name, for reports (`tyre_load.front`, ...).
    pub name: &'static str,
    /// Its role in $J_1$ and $J_2$.
    pub role: Role,
    /// Its definition.
    pub quantity: Quantity,
}

/// Where a wheel meets the road: which track it runs in and how far ahead of the centre of
/// gravity it is. Wheels in the same track see the same road, the rear ones later.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// Name of the wheel (`front`, `left`, ...).
    pub wheel: &'static str,
    /// Index of the wheel track; different tracks are statistically independent roads.
    pub track: usize,
    /// Longitudinal position ahead of the centre of gravity \[m\]; a wheel at $x$ reaches a road
    /// feature $(x_\text{front} - x)/V$ after the front-most wheel of its track.
    pub position: f64,
    /// Lateral position left of the centre line \[m\]: the wheel path on a coherent road
    /// (`ridehold_road::Coherence`).
    pub lateral: f64,
}

/// Accumulates $K = \sum_e k_e d_e d_e^T$ from elements acting on a deflection $d_e^T q$.
pub(crate) fn add_element(matrix: &mut DMatrix<f64>, rate: f64, deflection: &DVector<f64>) {
    matrix.ger(rate, deflection, deflection, 1.0);
}

/// Adds a grounded element (a tyre) of rate `rate` on coordinate `i`: $K_{ii} \mathrel{+}= k$.
pub(crate) fn add_grounded(matrix: &mut DMatrix<f64>, rate: f64, i: usize) {
    matrix[(i, i)] += rate;
}

/// Unit vector $e_i$ of length $n$.
pub(crate) fn unit(n: usize, i: usize) -> DVector<f64> {
    let mut v = DVector::zeros(n);
    v[i] = 1.0;
    v
}
