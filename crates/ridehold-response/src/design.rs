//! The design parameters as the prepared engines use them: the model's names, the slopes of
//! $C$ and $K$ ([`VehicleModel::sensitivity`]), the rule that they are affine (checked where
//! it is relied on), and the slopes of $F$, $H$, $S$ built from them.

use nalgebra::{DMatrix, DVector};
use ridehold_vehicle::VehicleModel;

use crate::ResponseError;

/// $(\partial C, \partial K)$ of one design parameter.
pub(crate) type Slope = (DMatrix<f64>, DMatrix<f64>);

/// `parameters` as the model's own names, each named once.
///
/// # Errors
/// [`ResponseError::NotADesignParameter`] for a name that is not one of the model's;
/// [`ResponseError::RepeatedParameter`] for a name given twice.
pub(crate) fn design_names<V: VehicleModel>(
    vehicle: &V,
    parameters: &[&str],
) -> Result<Vec<&'static str>, ResponseError> {
    let mut names: Vec<&'static str> = Vec::with_capacity(parameters.len());
    for p in parameters {
        let name = vehicle
            .design_parameters()
            .iter()
            .find(|d| *d == p)
            .copied()
            .ok_or_else(|| ResponseError::NotADesignParameter {
                name: (*p).to_string(),
                model: vehicle.model_name(),
                known: vehicle.design_parameters().join(", "),
            })?;
        if names.contains(&name) {
            return Err(ResponseError::RepeatedParameter {
                name: name.to_string(),
            });
        }
        names.push(name);
    }
    Ok(names)
}

/// The slopes of $F = M^{-1}K$, $H = M^{-1}C$ and $S = K^{-1}F_r$ in one design parameter
/// (rule 2 of [`VehicleModel`]: $\partial M = 0$, $\partial F_r = 0$), and of the state's parts
/// built from them.
#[allow(non_snake_case)]
pub(crate) struct RateSlope {
    pub(crate) dF: DMatrix<f64>,
    pub(crate) dH: DMatrix<f64>,
    pub(crate) dS: DMatrix<f64>,
}

impl RateSlope {
    /// From $(\partial C, \partial K)$, $M^{-1}$, the LU factors of $K$ and $S$:
    /// $\partial F = M^{-1}\partial K$, $\partial H = M^{-1}\partial C$,
    /// $\partial S = -K^{-1}\partial K\,S$.
    ///
    /// # Errors
    /// [`ResponseError::StiffnessSingular`].
    pub(crate) fn new(
        (dc, dk): &Slope,
        mass_inverse: &DMatrix<f64>,
        stiffness: &nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
        static_response: &DMatrix<f64>,
    ) -> Result<Self, ResponseError> {
        Ok(RateSlope {
            dF: mass_inverse * dk,
            dH: mass_inverse * dc,
            dS: -stiffness
                .solve(&(dk * static_response))
                .ok_or(ResponseError::StiffnessSingular)?,
        })
    }

    /// The slope of an acceleration's row $[-F^Tc;\ -H^Tc]$ ($2n$).
    pub(crate) fn acceleration_row(&self, c: &DVector<f64>) -> DVector<f64> {
        let n = self.dF.nrows();
        let mut r = DVector::zeros(2 * n);
        r.rows_mut(0, n).copy_from(&(-self.dF.transpose() * c));
        r.rows_mut(n, n).copy_from(&(-self.dH.transpose() * c));
        r
    }

    /// $\partial A$ and $\partial B$ of the plant, in the top left of $w\times w$ and $w\times m$.
    #[allow(non_snake_case)]
    pub(crate) fn plant(&self, w: usize) -> (DMatrix<f64>, DMatrix<f64>) {
        let (n, m) = (self.dF.nrows(), self.dS.ncols());
        let mut dA = DMatrix::<f64>::zeros(w, w);
        dA.view_mut((n, 0), (n, n)).copy_from(&(-&self.dF));
        dA.view_mut((n, n), (n, n)).copy_from(&(-&self.dH));
        let mut dB = DMatrix::<f64>::zeros(w, m);
        dB.view_mut((0, 0), (n, m)).copy_from(&(-&self.dS));
        (dA, dB)
    }
}

/// `vehicle` with the design parameters `names` at `values`, each validated by the model.
///
/// # Errors
/// [`ResponseError::Count`] for a wrong number of values; the model's validation error.
pub(crate) fn with_values<V: VehicleModel>(
    vehicle: &V,
    names: &[&'static str],
    values: &[f64],
) -> Result<V, ResponseError> {
    if values.len() != names.len() {
        return Err(ResponseError::Count {
            quantity: "parameter values",
            got: values.len(),
            expected: names.len(),
        });
    }
    let mut out = vehicle.clone();
    for (name, &v) in names.iter().zip(values) {
        out = out.with_parameter(name, v)?;
    }
    Ok(out)
}

/// $M^{-1}$ of a positive definite mass matrix.
///
/// # Errors
/// [`ResponseError::MassNotPositiveDefinite`].
pub(crate) fn mass_inverse(mass: &DMatrix<f64>) -> Result<DMatrix<f64>, ResponseError> {
    Ok(mass
        .clone()
        .cholesky()
        .ok_or(ResponseError::MassNotPositiveDefinite)?
        .inverse())
}

/// Checks the rule the prepared engines rely on (rule 2 of [`VehicleModel`]): along each design
/// parameter $C$ and $K$ move by their slopes ([`VehicleModel::sensitivity`]) and $M$, $F_r$ do
/// not move. One step of half the parameter's value (at least 0.5 in SI), to $10^{-9}$.
///
/// # Errors
/// [`ResponseError::ModelRule`] naming the parameter and the broken rule; the model's own
/// validation error for the step.
pub(crate) fn check_design_linearity<V: VehicleModel>(
    vehicle: &V,
    names: &[&'static str],
) -> Result<(), ResponseError> {
    let base = vehicle.system();
    let size = |m: &DMatrix<f64>| m.norm().max(f64::MIN_POSITIVE);
    for &name in names {
        let (dc, dk) = vehicle.sensitivity(name)?;
        let v = vehicle.parameter(name)?;
        let step = 0.5 * v.abs().max(1.0);
        let moved = vehicle.with_parameter(name, v + step)?.system();
        let broken = |rule: &'static str| ResponseError::ModelRule {
            parameter: name.to_string(),
            rule,
        };
        if moved.mass.shape() != base.mass.shape()
            || (&moved.mass - &base.mass).norm() > 1e-12 * size(&base.mass)
        {
            return Err(broken(
                "the mass matrix must not depend on a design parameter",
            ));
        }
        if moved.road_input.shape() != base.road_input.shape()
            || (&moved.road_input - &base.road_input).norm() > 1e-12 * size(&base.road_input)
        {
            return Err(broken(
                "the road-input matrix must not depend on a design parameter",
            ));
        }
        let off = |now: &DMatrix<f64>, was: &DMatrix<f64>, slope: &DMatrix<f64>| {
            now.shape() != was.shape()
                || slope.shape() != was.shape()
                || (now - was - slope * step).norm() > 1e-9 * size(was).max(size(now))
        };
        if off(&moved.damping, &base.damping, &dc) || off(&moved.stiffness, &base.stiffness, &dk) {
            return Err(broken(
                "C and K must be affine in a design parameter, with the slopes its sensitivity gives",
            ));
        }
    }
    Ok(())
}

/// The design slopes of `vehicle` in `names`.
pub(crate) fn slopes<V: VehicleModel>(
    vehicle: &V,
    names: &[&'static str],
) -> Result<Vec<Slope>, ResponseError> {
    names
        .iter()
        .map(|n| vehicle.sensitivity(n).map_err(ResponseError::from))
        .collect()
}
