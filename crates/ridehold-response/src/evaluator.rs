//! The prepared evaluator: $J_1$, $J_2$ and every output's variance over a model's design
//! parameters, with no allocation per evaluation. The hot path of `evaluate`, the optimiser's
//! line searches, the sweeps and the grids.
#![allow(clippy::needless_range_loop)] // index loops over small matrices read as the formulas

use nalgebra::DMatrix;
use ridehold_vehicle::{Quantity, Role, VehicleModel};

use crate::expm::BlockExpm;
use crate::input::{NoisePair, RoadExcitation};
use crate::lyapunov::BlockSecondOrder;
use crate::{ResponseError, RideResponse};

mod adjoint;
pub(crate) use adjoint::PlantTerms;
mod covariance;
mod gradient_work;
mod road;
mod state;
use road::SpareRoad;

/// $J_1$ and $J_2$ of one evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Indices {
    /// Comfort index $J_1$ [m/s$^2$] (Eqs. 3.6, 4.7, 5.6).
    pub j1: f64,
    /// Road-holding index $J_2$ \[N\] (Eqs. 3.7, 4.8, 5.7).
    pub j2: f64,
}

/// An output prepared once: what does not change with the design parameters.
#[derive(Debug, Clone)]
struct PreparedOutput {
    name: &'static str,
    role: Role,
    kind: Kind,
}

#[derive(Debug, Clone)]
enum Kind {
    /// $y = c_q^Tq + c_r^Tr$: row $[c_q; 0]$, stationary only if $S^Tc_q + c_r = 0$.
    Kinematic {
        coordinates: Vec<f64>,
        /// $\|c_q\|$, for the rounding scales of the road coefficients.
        coordinate_norm: f64,
        road: Vec<f64>,
    },
    /// $y = c^T\dot q$: row $[0; c]$.
    Velocity(Vec<f64>),
    /// $y = c^T\ddot q$: row $[-F^Tc; -H^Tc]$.
    Acceleration(Vec<f64>),
}

/// Buffers of one evaluation, reused.
#[derive(Debug, Clone)]
struct Workspace {
    damping: Vec<f64>,
    stiffness: Vec<f64>,
    f: Vec<f64>,
    h: Vec<f64>,
    stiffness_lu: Vec<f64>,
    stiffness_piv: Vec<usize>,
    /// Static response $S = K^{-1}F_r$, one column per input (`m` blocks of `n`).
    static_response: Vec<f64>,
    /// The Euclidean norm of each column of $S$ (for the road coefficients' rounding scales).
    column_norms: Vec<f64>,
    /// $B = [-S; 0]$, one column per input (`m` blocks of $2n$).
    b: Vec<f64>,
    a: Vec<f64>,
    q: Vec<f64>,
    /// $e^{A\tau}b_j$ of each delayed noise pair (blocks of $2n$, in the order of the pairs).
    phi: Vec<f64>,
    /// $P$ at unit intensity, and at the road's.
    p: Vec<f64>,
    p_scaled: Vec<f64>,
    chol: Vec<f64>,
    rows: Vec<f64>,
    /// The road coefficients $g$ of every output ($m$ per output, [`crate::RoadHeights`]) and
    /// their rounding scales.
    road: Vec<f64>,
    road_scale: Vec<f64>,
    /// The lag integrals $X_j$ at unit intensity ($m$ blocks of $2n$).
    lags: Vec<f64>,
    /// $n$ of work space.
    work: Vec<f64>,
    /// Output variances for a unit road intensity.
    unit_variances: Vec<f64>,
    /// Output variances at the road's intensity (may overflow where the RMS values do not).
    variances: Vec<f64>,
    /// $e^{A\tau}$ block by block over the independent groups of coordinates.
    expm: BlockExpm,
    /// The covariance's solver; the gradient's adjoint equation reuses its factorisation.
    lyapunov: BlockSecondOrder,
}

/// $J_1$, $J_2$ and the variance of every output of one vehicle on one road, as functions of a
/// chosen set of its design parameters (springs, dampers, bars).
///
/// Prepared once from the model: the mass matrix and its inverse, the road-input matrix, the
/// output definitions, the noise structure of the road, and, because $C$ and $K$ are affine in
/// every rate, their value and slope in each chosen parameter. Each evaluation then builds
/// $C$, $K$, $F = M^{-1}K$, $H = M^{-1}C$, $S = K^{-1}F_r$ and $A$ from the parameter values,
/// forms $e^{At_d}b_1$ for the delayed inputs (Eq. 5.20), solves the Lyapunov equation with the
/// second-order reduction, certifies stability by an $LDL^T$ factor of $P$ and weights $P$ into
/// the outputs: the same algorithms as [`crate::evaluate`] (which is built on it), in buffers
/// allocated once. Every value is validated by the model's own rules
/// ([`VehicleModel::with_parameter`]).
///
/// ```
/// use ridehold_response::{evaluate, Correlation, Evaluator, RoadExcitation};
/// use ridehold_road::{Iso8608Class, Road};
/// use ridehold_vehicle::{QuarterCar, QuarterCarParameters, VehicleModel};
///
/// let car = QuarterCar::new(QuarterCarParameters {
///     sprung_mass: 250.0, unsprung_mass: 35.0, tyre_stiffness: 150e3,
///     spring_stiffness: 16e3, damping: 1200.0,
/// })?;
/// let road = RoadExcitation::new(Road::from_class(Iso8608Class::C), 25.0, Correlation::Uncorrelated)?;
/// let mut eval = Evaluator::new(&car, &road, &["spring_stiffness", "damping"])?;
/// let fast = eval.evaluate(&[20e3, 900.0])?;
/// let slow = evaluate(&car.with_parameter("spring_stiffness", 20e3)?.with_parameter("damping", 900.0)?, &road)?;
/// assert!((fast.j1 - slow.j1).abs() < 1e-12 * slow.j1);
/// assert!((fast.j2 - slow.j2).abs() < 1e-12 * slow.j2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Evaluator<V: VehicleModel> {
    vehicle: V,
    names: Vec<&'static str>,
    base_values: Vec<f64>,
    n: usize,
    inputs: usize,
    mass: DMatrix<f64>,
    mass_inverse: Vec<f64>,
    road_input: Vec<f64>,
    damping_base: Vec<f64>,
    stiffness_base: Vec<f64>,
    /// Non-zero entries `(index, value)` of $\partial C/\partial\theta_i$ and $\partial K/\partial\theta_i$.
    damping_slopes: Vec<Vec<(usize, f64)>>,
    stiffness_slopes: Vec<Vec<(usize, f64)>>,
    /// The diagonal of $M^{-1}$ when $M$ is diagonal (every bundled model): row scalings.
    mass_inverse_diagonal: Option<Vec<f64>>,
    outputs: Vec<PreparedOutput>,
    wheels: Vec<&'static str>,
    /// Where the wheels meet the road (for the tracks of a road).
    contacts: Vec<ridehold_vehicle::Contact>,
    noise: Vec<NoisePair>,
    /// The independent tracks of the road and, per input, its track and delay.
    tracks: Vec<crate::Track>,
    delays: Vec<(usize, f64)>,
    /// The buffers [`Self::set_excitation`] builds the next road in.
    spare_road: SpareRoad,
    mass_rows: Vec<f64>,
    needs_state_matrix: bool,
    intensity: f64,
    /// Whether the buffers hold a successful evaluation (for [`Self::gradient`]), and at
    /// which values.
    evaluated: bool,
    last_values: Vec<f64>,
    /// Whether $C$, $K$, $F$, $H$, $S$, $B$, $A$ and the Lyapunov factors are those of
    /// `last_values` (kept by [`Self::set_excitation`]: the road does not enter them).
    matrices_current: bool,
    ws: Workspace,
    gradient_work: gradient_work::GradientWork,
}

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    let c = m.ncols();
    (0..m.nrows() * c).map(|k| m[(k / c, k % c)]).collect()
}

impl<V: VehicleModel> Evaluator<V> {
    /// Prepares `vehicle` on `excitation` with the design parameters `parameters` free.
    ///
    /// # Errors
    /// [`ResponseError::NotADesignParameter`] for a name that is not one of the model's
    /// [`VehicleModel::design_parameters`]; [`ResponseError::RepeatedParameter`] for a name
    /// given twice; [`ResponseError::MassNotPositiveDefinite`],
    /// [`ResponseError::Shape`], [`ResponseError::OutputLength`], [`ResponseError::BadDelay`];
    /// [`ResponseError::WhiteRoadOnly`] for a road beyond the white velocity (see
    /// [`crate::Composed`] and [`crate::spectral_response`]).
    pub fn new(
        vehicle: &V,
        excitation: &RoadExcitation,
        parameters: &[&str],
    ) -> Result<Self, ResponseError> {
        if !excitation.shape().is_white() {
            return Err(ResponseError::WhiteRoadOnly);
        }
        excitation.check_independent("the second-order evaluator")?;
        let names = crate::design::design_names(vehicle, parameters)?;
        let base_values = names
            .iter()
            .map(|n| vehicle.parameter(n))
            .collect::<Result<Vec<f64>, _>>()?;
        let system = vehicle.system();
        let n = system.dof();
        let m = system.inputs();
        crate::state_space::check_shapes(&system)?;
        let mass_inverse = crate::design::mass_inverse(&system.mass)?;
        let mut damping_slopes = Vec::with_capacity(names.len());
        let mut stiffness_slopes = Vec::with_capacity(names.len());
        for name in &names {
            let (dc, dk) = vehicle.sensitivity(name)?;
            let sparse = |m: &DMatrix<f64>| -> Vec<(usize, f64)> {
                row_major(m)
                    .into_iter()
                    .enumerate()
                    .filter(|(_, v)| *v != 0.0)
                    .collect()
            };
            damping_slopes.push(sparse(&dc));
            stiffness_slopes.push(sparse(&dk));
        }
        // the rule the affine update and the gradients rely on, checked where it is relied on
        crate::design::check_design_linearity(vehicle, &names)?;
        let check = |name: &'static str, got: usize, want: usize| {
            if got == want {
                Ok(())
            } else {
                Err(ResponseError::OutputLength {
                    name: name.to_string(),
                    got,
                    expected: want,
                })
            }
        };
        let mut outputs = Vec::new();
        for out in vehicle.outputs() {
            let kind = match &out.quantity {
                Quantity::Kinematic { coordinates, road } => {
                    check(out.name, coordinates.len(), n)?;
                    check(out.name, road.len(), m)?;
                    let coordinates: Vec<f64> = coordinates.iter().copied().collect();
                    Kind::Kinematic {
                        coordinate_norm: crate::road_height::euclidean(&coordinates),
                        coordinates,
                        road: road.iter().copied().collect(),
                    }
                }
                Quantity::Velocity(c) => {
                    check(out.name, c.len(), n)?;
                    Kind::Velocity(c.iter().copied().collect())
                }
                Quantity::Acceleration(c) => {
                    check(out.name, c.len(), n)?;
                    Kind::Acceleration(c.iter().copied().collect())
                }
                _ => {
                    return Err(ResponseError::UnsupportedOutput {
                        name: out.name.to_string(),
                    })
                }
            };
            outputs.push(PreparedOutput {
                name: out.name,
                role: out.role,
                kind,
            });
        }
        let contacts = vehicle.contacts();
        // The coordinates that a mass, damper or spring joins at any design value: groups that
        // nothing joins are solved as separate blocks (`lyapunov/blocks.rs`).
        let mut connected = Vec::new();
        for (mat, slopes) in [
            (&system.mass, &Vec::new()),
            (&system.damping, &damping_slopes),
            (&system.stiffness, &stiffness_slopes),
        ] {
            for i in 0..n {
                for j in 0..n {
                    if mat[(i, j)] != 0.0 {
                        connected.push((i, j));
                    }
                }
            }
            for slope in slopes.iter() {
                connected.extend(slope.iter().map(|&(e, _)| (e / n, e % n)));
            }
        }
        let w = 2 * n;
        let nn = vec![0.0; n * n];
        let ww = vec![0.0; w * w];
        let ws = Workspace {
            damping: nn.clone(),
            stiffness: nn.clone(),
            f: nn.clone(),
            h: nn.clone(),
            stiffness_lu: nn,
            stiffness_piv: vec![0; n],
            static_response: vec![0.0; n * m],
            column_norms: vec![0.0; m],
            b: vec![0.0; w * m],
            a: ww.clone(),
            q: ww.clone(),
            phi: Vec::new(),
            p: ww.clone(),
            p_scaled: ww.clone(),
            chol: ww,
            rows: vec![0.0; w * outputs.len()],
            road: vec![0.0; m * outputs.len()],
            road_scale: vec![0.0; m * outputs.len()],
            lags: vec![0.0; m * w],
            work: vec![0.0; n],
            unit_variances: vec![0.0; outputs.len()],
            variances: vec![0.0; outputs.len()],
            expm: BlockExpm::new(w, &[]),
            lyapunov: BlockSecondOrder::new(n, connected),
        };
        let gradient_work = gradient_work::GradientWork::new(n, m, outputs.len(), &[], &[]);
        let is_diagonal = (0..n).all(|i| (0..n).all(|j| i == j || system.mass[(i, j)] == 0.0));
        let mass_inverse_diagonal =
            is_diagonal.then(|| (0..n).map(|i| 1.0 / system.mass[(i, i)]).collect());
        let mut ws = ws;
        // the exponential by the same independent groups as the Lyapunov solve
        ws.expm = BlockExpm::new(w, &ws.lyapunov.groups());
        if is_diagonal {
            // the cross-check of an ill-conditioned solve runs in mass-normalised coordinates
            let d: Vec<f64> = (0..n).map(|i| system.mass[(i, i)].sqrt()).collect();
            ws.lyapunov.set_cross_check_scaling(&d);
        }
        let mut evaluator = Evaluator {
            vehicle: vehicle.clone(),
            mass_inverse_diagonal,
            names,
            base_values,
            n,
            inputs: m,
            mass: system.mass.clone(),
            mass_inverse: row_major(&mass_inverse),
            road_input: row_major(&system.road_input),
            damping_base: row_major(&system.damping),
            stiffness_base: row_major(&system.stiffness),
            damping_slopes,
            stiffness_slopes,
            outputs,
            wheels: contacts.iter().map(|c| c.wheel).collect(),
            contacts,
            noise: Vec::new(),
            tracks: Vec::new(),
            delays: Vec::new(),
            spare_road: SpareRoad::default(),
            mass_rows: row_major(&system.mass),
            needs_state_matrix: false,
            intensity: excitation.intensity(),
            evaluated: false,
            matrices_current: false,
            last_values: Vec::new(),
            ws,
            gradient_work,
        };
        evaluator.set_excitation(excitation)?;
        Ok(evaluator)
    }

    /// The free parameters, in the order [`Self::evaluate`] takes their values.
    pub fn parameters(&self) -> &[&'static str] {
        &self.names
    }

    /// The vehicle at the values of the last evaluation (as prepared before the first).
    pub fn vehicle(&self) -> &V {
        &self.vehicle
    }

    /// Number of degrees of freedom $n$ (the state has $2n$).
    pub fn dof(&self) -> usize {
        self.n
    }

    /// The number of groups of coordinates that no mass, damper or spring joins, which the
    /// Lyapunov equation is solved for separately when the road does not couple them either
    /// (2 for the full car: bounce and pitch, roll and warp; 1 for the half cars).
    pub fn independent_blocks(&self) -> usize {
        self.ws.lyapunov.blocks()
    }

    /// $J_1$ and $J_2$ with the free parameters at `values` \[SI\].
    ///
    /// # Errors
    /// [`ResponseError::Count`] for a wrong number of values; the model's validation error
    /// for a value it rejects; [`ResponseError::StiffnessSingular`],
    /// [`ResponseError::NonStationaryOutput`]; [`ResponseError::Unstable`] with the offending
    /// eigenvalue when $A$ is not asymptotically stable (never a NaN).
    pub fn evaluate(&mut self, values: &[f64]) -> Result<Indices, ResponseError> {
        self.solve(values)?;
        let (mut comfort, mut j2) = (0.0, 0.0);
        for (out, &v) in self.outputs.iter().zip(&self.ws.unit_variances) {
            match out.role {
                Role::ComfortVertical | Role::ComfortForeAft | Role::ComfortLateral => comfort += v,
                Role::TyreLoad(_) => j2 += v.sqrt(),
                _ => {}
            }
        }
        let scale = self.intensity.sqrt();
        Ok(Indices {
            j1: scale * comfort.sqrt(),
            j2: scale * j2,
        })
    }

    /// The full [`RideResponse`] (per-wheel loads and working spaces) at `values`.
    ///
    /// # Errors
    /// As [`Self::evaluate`].
    pub fn response(&mut self, values: &[f64]) -> Result<RideResponse, ResponseError> {
        let mut r = RideResponse::empty();
        self.response_into(values, &mut r)?;
        Ok(r)
    }

    /// [`Self::response`] written into `out`: in place, without allocation, when `out` holds a
    /// response of this evaluator's wheels (the optimiser's path, which keeps one response
    /// between evaluations); assembled afresh otherwise. `out` is unchanged on an error.
    ///
    /// ```
    /// use ridehold_response::{Correlation, Evaluator, RoadExcitation};
    /// use ridehold_road::{Iso8608Class, Road};
    /// use ridehold_vehicle::thesis;
    ///
    /// let car = thesis::table_5_2_road_holding()?;
    /// let road = RoadExcitation::new(Road::from_class(Iso8608Class::B), 25.0, Correlation::Delayed)?;
    /// let mut ev = Evaluator::new(&car, &road, &["front.damping", "rear.damping"])?;
    /// let mut kept = ev.response(&[1500.0, 2000.0])?;
    /// ev.response_into(&[1200.0, 2500.0], &mut kept)?;
    /// assert_eq!(kept, ev.response(&[1200.0, 2500.0])?);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// As [`Self::evaluate`].
    pub fn response_into(
        &mut self,
        values: &[f64],
        out: &mut RideResponse,
    ) -> Result<(), ResponseError> {
        self.solve(values)?;
        let roles = self.outputs.iter().map(|o| o.role);
        let same_wheels = out.wheels.len() == self.wheels.len()
            && out
                .wheels
                .iter()
                .zip(&self.wheels)
                .all(|(w, n)| w.wheel == *n);
        if same_wheels {
            out.reassemble(roles, &self.ws.unit_variances, 1.0);
        } else {
            *out = RideResponse::assemble(roles, &self.ws.unit_variances, &self.wheels, 1.0);
        }
        out.scale_rms(self.intensity.sqrt(), self.intensity);
        Ok(())
    }

    /// The variance of each output (in the model's order, see [`Self::output_names`]) of the
    /// last successful evaluation. On a road so rough that a variance exceeds the range of
    /// double precision it is infinite, while the RMS values of [`Self::evaluate`] stay finite.
    pub fn variances(&self) -> &[f64] {
        &self.ws.variances
    }

    /// $F = M^{-1}K$ and $H = M^{-1}C$ of the last evaluation, row-major $n\times n$.
    pub(crate) fn f_and_h(&self) -> (&[f64], &[f64]) {
        (&self.ws.f, &self.ws.h)
    }

    /// $B = [-S; 0]$ of the last evaluation, one column of $2n$ per input.
    pub(crate) fn input_columns(&self) -> &[f64] {
        &self.ws.b
    }

    /// $e^{A\tau}b_j$ of every delayed noise pair of the last evaluation, in the order of
    /// [`Self::noise`]'s delayed pairs (blocks of $2n$).
    pub(crate) fn delayed_actions(&self) -> &[f64] {
        &self.ws.phi
    }

    /// The noise pairs of the road's tracks.
    pub(crate) fn noise(&self) -> &[NoisePair] {
        &self.noise
    }

    /// The names of the outputs.
    pub fn output_names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.outputs.iter().map(|o| o.name)
    }

    /// The state covariance $P$ of the last successful evaluation, row-major $2n\times 2n$, in
    /// the state $x = [q - Sr;\ \dot q]$ of [`crate::StateSpace`].
    pub fn covariance(&self) -> &[f64] {
        &self.ws.p_scaled
    }

    /// [`Self::covariance`] at unit road intensity (what the gradients differentiate).
    pub(crate) fn unit_covariance(&self) -> &[f64] {
        &self.ws.p
    }

    /// The road's intensity $q$ of the last [`Self::set_excitation`] (or preparation).
    pub(crate) fn intensity(&self) -> f64 {
        self.intensity
    }

    fn solve(&mut self, values: &[f64]) -> Result<(), ResponseError> {
        // the same values as the last successful evaluation: its buffers are the answer (an
        // optimiser asks for the value and then the value and gradient at one point)
        let same = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        };
        if self.matrices_current && same(values, &self.last_values) {
            if !self.evaluated {
                // the same design on another road (`set_excitation`): only the noise term and
                // what follows it change, and the Lyapunov solve keeps its factor (the same
                // bits as a fresh evaluation)
                self.covariance_and_outputs(true)?;
                self.evaluated = true;
            }
            return Ok(());
        }
        self.evaluated = false;
        self.matrices_current = false;
        self.state_matrix(values)?;
        self.covariance_and_outputs(false)?;
        self.last_values.clear();
        self.last_values.extend_from_slice(values);
        self.evaluated = true;
        self.matrices_current = true;
        Ok(())
    }
}
