//! Normalised sensitivities of the indices to the design parameters: the elasticity
//! $S_p = (p/J)\,\partial J/\partial p$ of $J_1$, $J_2$ and the ISO 2631-1 total, each from the
//! engine's exact adjoint gradient ([`Engine::gradient`]). A parameter with $S_p = 0.3$ raises
//! $J$ by about 0.3 % for each 1 % it grows.

use ridehold_vehicle::VehicleModel;

use crate::{Engine, Index, Measure, ResponseError, RoadExcitation};

/// The elasticities of one design parameter.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Sensitivity {
    /// The parameter's name.
    pub name: &'static str,
    /// Its value (SI).
    pub value: f64,
    /// $(p/J_1)\,\partial J_1/\partial p$.
    pub j1: f64,
    /// $(p/J_2)\,\partial J_2/\partial p$.
    pub j2: f64,
    /// $(p/a_v)\,\partial a_v/\partial p$ of the ISO 2631-1 vibration total value $a_v$.
    pub iso2631: f64,
}

/// The elasticities of $J_1$, $J_2$ and the ISO 2631-1 total to every design parameter of
/// `vehicle` on `excitation`, in the model's order.
///
/// # Errors
/// The engine's ([`Engine::new`], its response and gradients); [`ResponseError::ZeroMeasure`]
/// for an index the road does not excite.
pub fn sensitivities<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
) -> Result<Vec<Sensitivity>, ResponseError> {
    let names = vehicle.design_parameters();
    let values = names
        .iter()
        .map(|n| vehicle.parameter(n))
        .collect::<Result<Vec<f64>, _>>()?;
    let mut engine = Engine::new(vehicle, excitation, names, true)?;
    engine.response(&values)?;
    let mut elasticity = |index: Index| -> Result<Vec<f64>, ResponseError> {
        let (j, gradient) = engine.gradient(&[(Measure::Index(index), 1.0)])?;
        Ok(gradient
            .iter()
            .zip(&values)
            .map(|(g, p)| p / j * g)
            .collect())
    };
    let j1 = elasticity(Index::Comfort)?;
    let j2 = elasticity(Index::RoadHolding)?;
    let iso = elasticity(Index::ComfortIso2631)?;
    Ok(names
        .iter()
        .enumerate()
        .map(|(k, &name)| Sensitivity {
            name,
            value: values[k],
            j1: j1[k],
            j2: j2[k],
            iso2631: iso[k],
        })
        .collect())
}
