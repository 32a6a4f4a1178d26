use nalgebra::DMatrix;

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

/// What every vehicle model offers the response and optimisation layers.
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
