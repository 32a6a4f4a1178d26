//! Manufacturing tolerances: what a spread of the design parameters does to $J_1$, $J_2$ and the
//! ISO 2631-1 total.
//!
//! Each parameter $p_k$ with relative tolerance $t_k \in (0, 1)$ lies anywhere in
//! $p_k(1 \pm t_k)$. The linearised bound is
//! $$J \lessgtr J_0\Big(1 \pm \sum_k |e_k|\,t_k\Big), \qquad e_k = \frac{p_k}{J}\frac{\partial J}{\partial p_k},$$
//! from the exact adjoint elasticities ([`ridehold_response::sensitivities`]); it is the extreme
//! of the box to first order in $t$. The Monte Carlo draws each parameter uniformly and
//! independently in its band (a seeded ChaCha8 stream: the same designs on every machine and
//! thread count) and evaluates every design with one prepared engine per thread: the mean, the
//! standard deviation, the 95th percentile (nearest rank) and the range of each index, and the
//! yield, the share of designs that meet every constraint given.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use ridehold_response::{
    sensitivities, Engine, Index, Interrupt, ResponseError, RideResponse, RoadExcitation,
};
use ridehold_vehicle::VehicleModel;
use serde::Serialize;

use crate::constraints::Constraint;
use crate::error::{refuse_repeats, NameList};
use crate::OptimError;

/// The most Monte Carlo samples of one study: a million designs of eight parameters is 64 MB of
/// designs and a few minutes of one core.
pub const MAX_SAMPLES: usize = 1_000_000;

/// What a tolerance study draws and checks.
#[derive(Debug, Clone)]
pub struct ToleranceOptions {
    /// Monte Carlo samples, 1 to [`MAX_SAMPLES`].
    pub samples: usize,
    /// The seed of the samples.
    pub seed: u64,
    /// The limits whose yield is counted.
    pub constraints: Vec<Constraint>,
    /// Checked between blocks of samples.
    pub interrupt: Option<Interrupt>,
}

/// One index under the tolerances.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spread {
    /// At the nominal design.
    pub nominal: f64,
    /// The linearised upper bound $J_0(1 + \sum_k |e_k|t_k)$.
    pub linear_worst: f64,
    /// The linearised lower bound $J_0(1 - \sum_k |e_k|t_k)$.
    pub linear_best: f64,
    /// The Monte Carlo mean.
    pub mean: f64,
    /// The Monte Carlo standard deviation (of the samples, $N - 1$ in the denominator).
    pub std: f64,
    /// The 95th percentile (nearest rank).
    pub p95: f64,
    /// The smallest sample.
    pub min: f64,
    /// The largest sample.
    pub max: f64,
}

/// A tolerance study's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ToleranceStudy {
    /// Each toleranced parameter, its nominal value and its relative tolerance.
    pub tolerances: Vec<(String, f64, f64)>,
    /// The samples drawn.
    pub samples: usize,
    /// Their seed.
    pub seed: u64,
    /// $J_1$ [m/s$^2$].
    pub j1: Spread,
    /// $J_2$ \[N\].
    pub j2: Spread,
    /// The ISO 2631-1 total [m/s$^2$].
    pub iso2631: Spread,
    /// The share of designs that meet every constraint (1 without constraints).
    pub yield_all: f64,
    /// The share that meets each constraint, by name.
    pub yield_each: Vec<(String, f64)>,
}

/// The tolerance study of `vehicle` on `excitation` for `tolerances` (design-parameter name,
/// relative tolerance).
///
/// # Errors
/// [`OptimError::NotADesignParameter`], [`OptimError::Repeated`], [`OptimError::BadTolerance`]
/// for a tolerance outside (0, 1) or a sample count outside 1 to [`MAX_SAMPLES`], and the
/// response's errors at the nominal design or at any sample (a design in the band whose response
/// is refused refuses the study: its statistics would be silently wrong).
pub fn tolerance_study<V: VehicleModel + Send + Sync>(
    vehicle: &V,
    excitation: &RoadExcitation,
    tolerances: &[(String, f64)],
    options: &ToleranceOptions,
) -> Result<ToleranceStudy, OptimError> {
    let names = check(vehicle, tolerances, options)?;
    let refs: Vec<&str> = names.iter().map(|n| n.as_str()).collect();
    let nominal: Vec<f64> = refs
        .iter()
        .map(|n| vehicle.parameter(n))
        .collect::<Result<_, _>>()?;
    let spreads: Vec<f64> = tolerances.iter().map(|t| t.1).collect();
    let elasticities = sensitivities(vehicle, excitation)?;
    let bound = |of: fn(&ridehold_response::Sensitivity) -> f64| -> f64 {
        elasticities
            .iter()
            .filter_map(|s| {
                let k = refs.iter().position(|n| *n == s.name)?;
                Some(of(s).abs() * spreads[k])
            })
            .sum()
    };
    let designs = draw(&nominal, &spreads, options);
    let engine = Engine::new(vehicle, excitation, &refs, true)?;
    let centre = engine.clone().response(&nominal)?;
    let responses = sample(&engine, &designs, nominal.len(), options.interrupt)?;
    let column = |f: &dyn Fn(&RideResponse) -> f64| responses.iter().map(f).collect::<Vec<f64>>();
    let iso = |r: &RideResponse| Index::ComfortIso2631.of(r);
    let spread = |values: Vec<f64>, nominal: f64, linear: f64| statistics(values, nominal, linear);
    let meets = |c: &Constraint| responses.iter().filter(|r| c.value(r) <= c.limit).count();
    let n = responses.len() as f64;
    Ok(ToleranceStudy {
        tolerances: tolerances
            .iter()
            .zip(&nominal)
            .map(|((name, t), p)| (name.clone(), *p, *t))
            .collect(),
        samples: options.samples,
        seed: options.seed,
        j1: spread(column(&|r| r.j1), centre.j1, bound(|s| s.j1)),
        j2: spread(column(&|r| r.j2), centre.j2, bound(|s| s.j2)),
        iso2631: spread(column(&iso), iso(&centre), bound(|s| s.iso2631)),
        yield_all: responses
            .iter()
            .filter(|r| options.constraints.iter().all(|c| c.value(r) <= c.limit))
            .count() as f64
            / n,
        yield_each: options
            .constraints
            .iter()
            .map(|c| (c.name.clone(), meets(c) as f64 / n))
            .collect(),
    })
}

/// The names of `tolerances`, after checking them and the sample count.
fn check<V: VehicleModel>(
    vehicle: &V,
    tolerances: &[(String, f64)],
    options: &ToleranceOptions,
) -> Result<Vec<String>, OptimError> {
    if !(1..=MAX_SAMPLES).contains(&options.samples) {
        return Err(OptimError::BadTolerance {
            name: "samples".into(),
            reason: format!("must be 1 to {MAX_SAMPLES}, got {}", options.samples),
        });
    }
    if tolerances.is_empty() {
        return Err(OptimError::BadTolerance {
            name: "tolerance".into(),
            reason: "no tolerance given (a [tolerance] table such as \"front.damping\" = 0.1)"
                .into(),
        });
    }
    refuse_repeats(
        NameList::Tolerances,
        tolerances.iter().map(|t| t.0.as_str()),
    )?;
    for (name, t) in tolerances {
        if !vehicle.design_parameters().contains(&name.as_str()) {
            return Err(OptimError::NotADesignParameter {
                name: name.clone(),
                model: vehicle.model_name(),
                known: vehicle.design_parameters().join(", "),
            });
        }
        if !(t.is_finite() && *t > 0.0 && *t < 1.0) {
            return Err(OptimError::BadTolerance {
                name: name.clone(),
                reason: format!(
                    "a relative tolerance must be above 0 and below 1 (0.1 is 10 %), got {t}"
                ),
            });
        }
    }
    Ok(tolerances.iter().map(|t| t.0.clone()).collect())
}

/// The sampled designs, row after row: $p_k(1 + t_k(2u - 1))$, $u$ uniform on $[0, 1)$.
fn draw(nominal: &[f64], spreads: &[f64], options: &ToleranceOptions) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let mut out = Vec::with_capacity(options.samples * nominal.len());
    for _ in 0..options.samples {
        for (p, t) in nominal.iter().zip(spreads) {
            let u: f64 = rng.gen();
            out.push(p * (1.0 + t * (2.0 * u - 1.0)));
        }
    }
    out
}

/// Designs evaluated per block: the interrupt is checked between blocks.
const BLOCK: usize = 256;

/// The response of every design of `designs` (rows of `width`), by clones of `engine` on the
/// threads of rayon's pool, in order.
fn sample<V: VehicleModel + Send + Sync>(
    engine: &Engine<V>,
    designs: &[f64],
    width: usize,
    interrupt: Option<Interrupt>,
) -> Result<Vec<RideResponse>, OptimError> {
    let blocks: Vec<Vec<RideResponse>> = designs
        .par_chunks(BLOCK * width)
        .map_init(
            || engine.clone(),
            |e, block| {
                if interrupt.is_some_and(Interrupt::requested) {
                    return Err(ResponseError::Interrupted.into());
                }
                block
                    .chunks(width)
                    .map(|values| e.response(values).map_err(OptimError::from))
                    .collect::<Result<Vec<_>, _>>()
            },
        )
        .collect::<Result<_, OptimError>>()?;
    Ok(blocks.into_iter().flatten().collect())
}

/// The [`Spread`] of `values` about `nominal` with linearised half-width `linear` (relative).
fn statistics(mut values: Vec<f64>, nominal: f64, linear: f64) -> Spread {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = if values.len() > 1 {
        values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    values.sort_by(f64::total_cmp);
    let rank = ((0.95 * n).ceil() as usize).clamp(1, values.len());
    Spread {
        nominal,
        linear_worst: nominal * (1.0 + linear),
        linear_best: nominal * (1.0 - linear),
        mean,
        std: var.sqrt(),
        p95: values[rank - 1],
        min: values[0],
        max: values[values.len() - 1],
    }
}
