use nalgebra::DMatrix;

use crate::error::count;
use crate::{Contact, MechanicalSystem, Output, VehicleError};

/// Standard gravity $g$ [m/s$^2$], as ISO 8608 users and tyre data sheets use it (9.81).
pub const GRAVITY: f64 = 9.81;

/// The SI unit of a parameter of the bundled models, from its name (`front.damping` is
/// N s/m): `kg` for masses, `kg m^2` for inertias, `N/m` for stiffnesses (springs, tyres,
/// bars), `N s/m` for dampers, `m` for lengths; `""` for a name it does not know.
pub fn parameter_unit(name: &str) -> &'static str {
    let base = name.rsplit('.').next().unwrap_or(name);
    if base.ends_with("_mass") {
        "kg"
    } else if base.ends_with("_inertia") {
        "kg m^2"
    } else if base.ends_with("stiffness") {
        "N/m"
    } else if base == "damping" {
        "N s/m"
    } else if base.starts_with("cg_to_") || base == "half_track" || base.starts_with("head_") {
        "m"
    } else {
        ""
    }
}

/// One corner of a vehicle seen as a quarter car: which spring and damper parameter it stands
/// for, and the masses and tyre it carries. The QCM baselines of the optimiser (Eqs. 3.30, 3.34,
/// 3.35) are computed per corner.
#[derive(Debug, Clone, PartialEq)]
pub struct Corner {
    /// Name of the spring parameter (`front.spring_stiffness`, ...).
    pub spring: &'static str,
    /// Name of the damper parameter.
    pub damper: &'static str,
    /// The sprung mass $m_{s,i}$ \[kg\] the corner carries.
    pub sprung_mass: f64,
    /// Unsprung mass \[kg\].
    pub unsprung_mass: f64,
    /// Tyre stiffness \[N/m\].
    pub tyre_stiffness: f64,
}

/// What every vehicle model offers the response and optimisation layers: the extension point of
/// ridehold. A new model (the full car) implements this trait and every layer above works on it.
///
/// # The rules a model obeys
///
/// The layers above rely on these; [`crate::check_model`] tests them, and every bundled model is
/// held to it (`tests/model_rules.rs`).
///
/// 1. **Mechanics.** [`Self::system`] gives $M\ddot q + C\dot q + Kq = F_rr$ with $n$ degrees of
///    freedom and $m$ road inputs: $M$ symmetric positive definite; $C$ and $K$ symmetric and
///    positive semi-definite (assembled from springs and dampers, $\sum_e k_ed_ed_e^T$); $K$
///    nonsingular (the vehicle has a static equilibrium on any road); $F_r$ is $n\times m$.
/// 2. **Linearity in the design.** $C$ and $K$ are affine in every design parameter (the
///    prepared evaluator and the exact gradients use the slopes of [`Self::sensitivity`]);
///    $M$ and $F_r$ do not depend on them.
/// 3. **Outputs.** Every [`Output`] has $n$ coefficients ($m$ more for a kinematic output's road
///    part); a [`crate::Role`] that names a wheel indexes [`Self::contacts`]. An output must not
///    depend on road heights that have no stationary variance: its road part
///    $g = S^Tc_q + c_r$ must cancel within every track (the warp of a statically
///    indeterminate support is allowed and computed exactly; the engine refuses the rest by
///    name).
/// 4. **Contacts.** One [`Contact`] per road input, in the order of the columns of $F_r$, with
///    its track and its position along the car (forward positive) \[m\]: the delays come from
///    the positions.
/// 5. **Parameters.** [`Self::design_parameters`] is a subset of [`Self::parameter_names`];
///    [`Self::with_parameter`] validates like the constructor; [`Self::corners`] names design
///    parameters; [`Self::static_wheel_loads`] has one entry per contact (and they sum to the
///    vehicle's weight, which each model's tests check).
pub trait VehicleModel: Clone + std::fmt::Debug {
    /// The model's name as written in a vehicle file (`quarter-car`, ...).
    fn model_name(&self) -> &'static str;

    /// Mass, damping, stiffness and road-input matrices.
    fn system(&self) -> MechanicalSystem;

    /// The outputs: comfort accelerations, tyre loads and suspension deflections.
    fn outputs(&self) -> Vec<Output>;

    /// Where the wheels meet the road, in the order of the road inputs.
    fn contacts(&self) -> Vec<Contact>;

    /// Every named scalar parameter, as written in a vehicle file.
    fn parameter_names(&self) -> &'static [&'static str];

    /// The suspension design parameters (springs, dampers, bars) an optimiser may vary.
    fn design_parameters(&self) -> &'static [&'static str];

    /// Value of the named parameter \[SI\].
    ///
    /// # Errors
    /// [`VehicleError::UnknownParameter`] for a name the model does not have.
    fn parameter(&self, name: &str) -> Result<f64, VehicleError>;

    /// A copy with the named parameter set to `value`, validated like the constructor.
    ///
    /// # Errors
    /// [`VehicleError::UnknownParameter`], or the validation error of the new value.
    fn with_parameter(&self, name: &str, value: f64) -> Result<Self, VehicleError>;

    /// A copy with each of the named parameters set to its value, validated like the
    /// constructor: [`Self::with_parameter`] for each pair in turn (a model may set them all
    /// and validate once, the evaluators' hot path).
    ///
    /// # Errors
    /// As [`Self::with_parameter`]; `names` and `values` of different lengths are
    /// [`VehicleError::Count`].
    fn with_parameters(&self, names: &[&str], values: &[f64]) -> Result<Self, VehicleError> {
        count(names, values)?;
        let mut v = self.clone();
        for (name, &x) in names.iter().zip(values) {
            v = v.with_parameter(name, x)?;
        }
        Ok(v)
    }

    /// The model's equivalent quarter cars, one per distinct spring and damper: itself for the
    /// quarter car, one corner with $m_s/2$ for the roll half car (both sides share the
    /// parameters), front and rear with $m_{s,f} = m_sb_1/L$ and $m_{s,r} = m_sb_2/L$ (Eqs. 5.22,
    /// 5.23) for the pitch half car.
    fn corners(&self) -> Vec<Corner>;

    /// The static load of each wheel on the road under gravity $g$ = [`GRAVITY`] \[N\], in the
    /// order of [`Self::contacts`]: the wheel's own weight plus its share of the body's, from
    /// the body's centre of gravity (the lever rule for a two-axle car). The reference of the
    /// tyre-load ratio $\sigma_{F_t}/F_\text{static}$ (a ratio near 1/3 means the tyre lifts
    /// off about 0.1 % of the time on a Gaussian road).
    fn static_wheel_loads(&self) -> Vec<f64>;

    /// Derivatives $(\partial C/\partial\theta, \partial K/\partial\theta)$ of the damping and
    /// stiffness matrices with respect to a design parameter $\theta$. Both matrices are linear in
    /// every spring and damper rate, so these are constant.
    ///
    /// # Errors
    /// [`VehicleError::UnknownParameter`] unless `name` is one of [`Self::design_parameters`].
    fn sensitivity(&self, name: &str) -> Result<(DMatrix<f64>, DMatrix<f64>), VehicleError> {
        if !self.design_parameters().contains(&name) {
            return Err(self.unknown(name));
        }
        // C and K are affine in each rate: the difference of two evaluations is exact.
        let at = |v: f64| -> Result<MechanicalSystem, VehicleError> {
            Ok(self.with_parameter(name, v)?.system())
        };
        // a step of the value's own size, or 1 for a rate at zero (an anti-roll bar of 0)
        let value = self.parameter(name)?;
        let step = if value > 0.0 { value } else { 1.0 };
        let (s1, s0) = (at(value + step)?, at(value)?);
        Ok((
            (s1.damping - s0.damping) / step,
            (s1.stiffness - s0.stiffness) / step,
        ))
    }

    /// The error for a parameter name this model does not know.
    fn unknown(&self, name: &str) -> VehicleError {
        VehicleError::UnknownParameter {
            name: name.to_string(),
            model: self.model_name(),
            known: self.parameter_names().join(", "),
        }
    }
}

/// Checks the rules of [`VehicleModel`] on `model` (see its documentation), for tests of a new
/// model: returns the first rule broken, as a sentence.
///
/// # Errors
/// A description of the broken rule.
pub fn check_model<V: VehicleModel>(model: &V) -> Result<(), String> {
    let s = model.system();
    let n = s.dof();
    let m = s.inputs();
    let symmetric = |a: &DMatrix<f64>| {
        let scale = a.norm().max(f64::MIN_POSITIVE);
        (a - a.transpose()).norm() <= 1e-12 * scale
    };
    if s.mass.shape() != (n, n) || s.damping.shape() != (n, n) || s.stiffness.shape() != (n, n) {
        return Err("M, C and K must be n x n".into());
    }
    if !symmetric(&s.mass) || s.mass.clone().cholesky().is_none() {
        return Err("M must be symmetric positive definite".into());
    }
    for (name, a) in [("C", &s.damping), ("K", &s.stiffness)] {
        if !symmetric(a) {
            return Err(format!("{name} must be symmetric"));
        }
        let smallest = a
            .clone()
            .symmetric_eigen()
            .eigenvalues
            .iter()
            .fold(f64::INFINITY, |x, &y| x.min(y));
        if smallest < -1e-10 * a.norm() {
            return Err(format!("{name} must be positive semi-definite"));
        }
    }
    if s.stiffness.clone().lu().try_inverse().is_none() {
        return Err("K must be nonsingular".into());
    }
    if s.road_input.nrows() != n {
        return Err("F_r must have n rows".into());
    }
    let contacts = model.contacts();
    if contacts.len() != m {
        return Err(format!("{} contacts for {m} road inputs", contacts.len()));
    }
    for out in model.outputs() {
        let ok = match &out.quantity {
            crate::Quantity::Kinematic { coordinates, road } => {
                coordinates.len() == n && road.len() == m
            }
            crate::Quantity::Velocity(c) | crate::Quantity::Acceleration(c) => c.len() == n,
        };
        if !ok {
            return Err(format!(
                "output {} has the wrong number of coefficients",
                out.name
            ));
        }
        if let crate::Role::TyreLoad(w) | crate::Role::SuspensionDeflection(w) = out.role {
            if w >= contacts.len() {
                return Err(format!(
                    "output {} names wheel {w} of {}",
                    out.name,
                    contacts.len()
                ));
            }
        }
    }
    let names = model.parameter_names();
    for d in model.design_parameters() {
        if !names.contains(d) {
            return Err(format!("design parameter {d} is not a parameter"));
        }
        // affine: the slope from two steps agrees
        let (dc, dk) = model.sensitivity(d).map_err(|e| e.to_string())?;
        let v = model.parameter(d).map_err(|e| e.to_string())?;
        let moved = model
            .with_parameter(d, 3.0 * v.max(1.0))
            .map_err(|e| e.to_string())?;
        let step = 3.0 * v.max(1.0) - v;
        let sm = moved.system();
        let predicted_c = &s.damping + &dc * step;
        let predicted_k = &s.stiffness + &dk * step;
        if (sm.damping - predicted_c).norm() > 1e-9 * s.damping.norm().max(1.0)
            || (sm.stiffness - predicted_k).norm() > 1e-9 * s.stiffness.norm().max(1.0)
        {
            return Err(format!("C and K must be affine in {d}"));
        }
        if (sm.mass - &s.mass).norm() > 0.0 || (sm.road_input - &s.road_input).norm() > 0.0 {
            return Err(format!("M and F_r must not depend on {d}"));
        }
    }
    for c in model.corners() {
        if !model.design_parameters().contains(&c.spring)
            || !model.design_parameters().contains(&c.damper)
        {
            return Err(format!(
                "corner {}/{} names no design parameter",
                c.spring, c.damper
            ));
        }
    }
    let loads = model.static_wheel_loads();
    if loads.len() != contacts.len() {
        return Err(format!(
            "{} static loads for {} contacts",
            loads.len(),
            contacts.len()
        ));
    }
    Ok(())
}
