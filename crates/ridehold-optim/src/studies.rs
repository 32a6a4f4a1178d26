//! Studies built on [`crate::optimise`]: speed sweeps of the optima (Figs. 5.8, 5.10) and 2-D
//! grids of an index over two parameters (Figs. 3.3, 3.5, 5.2-5.9).

use rayon::prelude::*;
use ridehold_response::{Index, ResponseError, RoadExcitation};
use ridehold_vehicle::VehicleModel;

use crate::problem::{respond, Engine};
use crate::{OptimError, Optimum, Options};

/// The most points of one range (a sweep, one axis of a grid).
pub const MAX_RANGE_POINTS: usize = 100_000;

/// The most points of a grid, both axes together: $10^6$ (about 4 s on two cores, and a CSV of
/// some 50 MB).
pub const MAX_GRID_POINTS: usize = 1_000_000;

/// The most work one grid may take, estimated from its first point before the others start
/// \[s\]: a grid on the spectral route (a waviness other than 2, coherent tracks) costs
/// milliseconds a point, and $10^6$ of them would run for hours.
pub const GRID_TIME_BUDGET: f64 = 600.0;

/// One point of a speed sweep.
#[derive(Debug, Clone)]
pub struct SweepPoint<V> {
    /// Speed \[m/s\].
    pub speed: f64,
    /// The optimum at that speed.
    pub optimum: Optimum<V>,
}

/// The optimum at each speed, each step warm-started from its neighbour's optimum, on one
/// prepared engine moved from speed to speed (the same optima, to the bit, as [`crate::optimise`] at
/// each speed).
///
/// # Errors
/// The errors of [`crate::optimise`].
pub fn speed_sweep<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    options: &Options,
    speeds: &[f64],
) -> Result<Vec<SweepPoint<V>>, OptimError> {
    speed_sweep_with_progress(vehicle, excitation, options, speeds, &|| {})
}

/// [`speed_sweep`] calling `progress` after each speed (for a progress bar).
///
/// # Errors
/// The errors of [`crate::optimise`].
pub fn speed_sweep_with_progress<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    options: &Options,
    speeds: &[f64],
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<SweepPoint<V>>, OptimError> {
    let mut out: Vec<SweepPoint<V>> = Vec::with_capacity(speeds.len());
    speed_sweep_each(vehicle, excitation, options, speeds, |point| {
        out.push(point);
        progress();
        Ok::<(), OptimError>(())
    })?;
    Ok(out)
}

/// [`speed_sweep`] handing each point to `each` as soon as it is found, in the order of
/// `speeds`, instead of collecting them: the memory of a sweep does not grow with its number
/// of speeds, and a caller can write each point out as it comes. The same points, to the bit,
/// as [`speed_sweep`].
///
/// # Errors
/// The first error of an optimisation (as [`crate::optimise`]'s, converted into `E`) or of
/// `each`, which ends the sweep.
pub fn speed_sweep_each<V: VehicleModel, E: From<OptimError>>(
    vehicle: &V,
    excitation: &RoadExcitation,
    options: &Options,
    speeds: &[f64],
    mut each: impl FnMut(SweepPoint<V>) -> Result<(), E>,
) -> Result<(), E> {
    sweep_loop(vehicle, excitation, options, speeds, |speed, result| {
        each(SweepPoint {
            speed,
            optimum: result?,
        })
    })
}

/// One speed of a sweep that keeps going ([`speed_sweep_kept`]): its optimum, or why there is
/// none.
#[derive(Debug)]
pub struct SweepOutcome<V> {
    /// Speed \[m/s\].
    pub speed: f64,
    /// The optimum at that speed, or the optimisation's error.
    pub result: Result<Optimum<V>, OptimError>,
}

impl<V> SweepOutcome<V> {
    /// `converged`, `unconverged` (an optimum reported without stationarity shown),
    /// `infeasible` (limits that no design meets) or `failed` (any other error).
    pub fn status(&self) -> &'static str {
        status(self.result.as_ref().map(|o| o.converged))
    }
}

/// [`speed_sweep_each`] that keeps going past a speed whose optimisation fails: `each` gets
/// every speed, in order, with its optimum or its error. After a failure the next speed starts
/// from the last optimum found, on an engine prepared afresh; the points that succeed are
/// those [`speed_sweep`] would give when no speed fails.
///
/// # Errors
/// An input error (a name, a bound, a constraint), an interrupt
/// ([`ridehold_response::Interrupt`]) or a road the speeds do not make (as [`OptimError`],
/// converted into `E`), and `each`'s, which end the sweep.
pub fn speed_sweep_kept<V: VehicleModel, E: From<OptimError>>(
    vehicle: &V,
    excitation: &RoadExcitation,
    options: &Options,
    speeds: &[f64],
    mut each: impl FnMut(SweepOutcome<V>) -> Result<(), E>,
) -> Result<(), E> {
    sweep_loop(
        vehicle,
        excitation,
        options,
        speeds,
        |speed, result| match result {
            Err(e) if !of_the_speed(&e) => Err(e.into()),
            result => each(SweepOutcome { speed, result }),
        },
    )
}

/// One speed of [`cases_speed_sweep`]: the multi-case optimum there, or why there is none.
#[derive(Debug)]
pub struct CasesSweepOutcome {
    /// The speed \[m/s\], every case's.
    pub speed: f64,
    /// The optimum, or the error that belongs to this speed.
    pub result: Result<crate::CasesOptimum, OptimError>,
}

impl CasesSweepOutcome {
    /// `converged`, `unconverged`, `infeasible` or `failed`, as [`SweepOutcome::status`].
    pub fn status(&self) -> &'static str {
        status(self.result.as_ref().map(|o| o.converged))
    }
}

/// [`crate::optimise_cases`] at every speed of `speeds`, every case driven at that speed on its
/// own road, each speed warm-started from the last optimum found and handed to `each` with its
/// optimum or the error that belongs to it (as [`speed_sweep_kept`]).
///
/// # Errors
/// An input error or an interrupt, and `each`'s, which end the sweep.
pub fn cases_speed_sweep<V: VehicleModel, E: From<OptimError>>(
    cases: &[crate::LoadCase<V>],
    options: &Options,
    aggregate: crate::Aggregate,
    speeds: &[f64],
    mut each: impl FnMut(CasesSweepOutcome) -> Result<(), E>,
) -> Result<(), E> {
    let mut opts = options.clone();
    for &speed in speeds {
        let at_speed = cases
            .iter()
            .map(|c| {
                Ok(crate::LoadCase {
                    excitation: c.excitation.at_speed(speed)?,
                    ..c.clone()
                })
            })
            .collect::<Result<Vec<_>, ResponseError>>()
            .map_err(OptimError::from)?;
        let result = match crate::optimise_cases(&at_speed, &opts, aggregate) {
            Err(e) if !of_the_speed(&e) => return Err(e.into()),
            result => result,
        };
        if let Ok(o) = &result {
            // the next speed starts from this optimum, varying the same parameters
            opts.vary = Some(o.parameters.iter().map(|(n, _)| n.clone()).collect());
            opts.start = Some(o.parameters.iter().map(|(_, v)| *v).collect());
        }
        each(CasesSweepOutcome { speed, result })?;
    }
    Ok(())
}

/// A speed's status from whether its optimum converged, or its error.
pub(crate) fn status(result: Result<bool, &OptimError>) -> &'static str {
    match result {
        Ok(true) => "converged",
        Ok(false) => "unconverged",
        Err(OptimError::Infeasible { .. }) => "infeasible",
        Err(_) => "failed",
    }
}

/// Whether an optimisation's error belongs to its speed (limits not met there, a stall, a
/// solver failure, a response refused or missing there), so that a sweep goes on; an input
/// error (a name, a bound, a constraint) or an interrupt ends it.
pub(crate) fn of_the_speed(e: &OptimError) -> bool {
    use ridehold_response::ErrorKind;
    match e {
        OptimError::Infeasible { .. } | OptimError::Stalled { .. } | OptimError::Solver(_) => true,
        OptimError::Response(r) => {
            matches!(r.kind(), ErrorKind::Refusal | ErrorKind::NoSuchQuantity)
        }
        _ => false,
    }
}

/// The sweep: each speed's optimisation, warm-started from the last optimum found on one
/// engine moved from speed to speed, handed to `each`, which decides whether an error ends it.
fn sweep_loop<V: VehicleModel, E: From<OptimError>>(
    vehicle: &V,
    excitation: &RoadExcitation,
    options: &Options,
    speeds: &[f64],
    mut each: impl FnMut(f64, Result<Optimum<V>, OptimError>) -> Result<(), E>,
) -> Result<(), E> {
    let mut opts = options.clone();
    // one engine, prepared at the first speed and moved to each next one
    let mut engine = None;
    for &speed in speeds {
        // the file's road at this speed: its shape and coherence too
        let ex = excitation.at_speed(speed).map_err(OptimError::from)?;
        let result = crate::optimise::optimise_with(vehicle, &ex, &opts, Some(&mut engine));
        match &result {
            Ok(optimum) => {
                // the next speed starts from this optimum, varying the same parameters
                let start = opts.start.get_or_insert_with(Vec::new);
                start.clear();
                start.extend(optimum.parameters.iter().map(|(_, v)| *v));
                if opts.vary.is_none() {
                    opts.vary = Some(optimum.parameters.iter().map(|(n, _)| n.clone()).collect());
                }
            }
            // whatever state a failed optimisation left the engine in, the next speed
            // prepares its own
            Err(_) => engine = None,
        }
        each(speed, result)?;
    }
    Ok(())
}

/// $J$ over the grid `xs` x `ys` of two named parameters, in parallel (rayon); row-major in `ys`
/// then `xs`: element `[iy * xs.len() + ix]`.
///
/// # Errors
/// [`OptimError::Vehicle`] for an unknown name or a value the model rejects;
/// [`OptimError::BadRange`] for the same parameter on both axes or more than
/// [`MAX_GRID_POINTS`] points; the response's errors.
pub fn grid<V: VehicleModel + Sync>(
    vehicle: &V,
    excitation: &RoadExcitation,
    index: Index,
    x: (&str, &[f64]),
    y: (&str, &[f64]),
) -> Result<Vec<f64>, OptimError> {
    grid_with_progress(vehicle, excitation, index, x, y, &|| {})
}

/// Refuses a grid whose estimated work exceeds [`GRID_TIME_BUDGET`]: on the spectral route
/// (the only one that costs more than microseconds a point) the first point is timed and the
/// estimate is that time, times the points, over the threads.
///
/// # Errors
/// [`OptimError::BadRange`] naming the estimate; the first point's errors.
fn check_grid_cost<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    index: Index,
    x: (&str, &[f64]),
    y: (&str, &[f64]),
    points: f64,
) -> Result<(), OptimError> {
    let spectral = !excitation.has_shaping_filter();
    let (Some(&xv), Some(&yv)) = (x.1.first(), y.1.first()) else {
        return Ok(());
    };
    if !spectral || points < 100.0 {
        return Ok(());
    }
    let start = std::time::Instant::now();
    let v = vehicle.with_parameter(x.0, xv)?.with_parameter(y.0, yv)?;
    respond(&v, excitation, index)?;
    let per_point = start.elapsed().as_secs_f64();
    let estimate = per_point * points / rayon::current_num_threads() as f64;
    if estimate > GRID_TIME_BUDGET {
        return Err(OptimError::BadRange {
            what: "grid".into(),
            reason: format!(
                "{points:.0} points at {:.1} ms each on the spectral route (this road) are about {:.0} s of work on {} threads, more than the budget of {GRID_TIME_BUDGET} s: use fewer points",
                1e3 * per_point,
                estimate,
                rayon::current_num_threads()
            ),
        });
    }
    Ok(())
}

/// [`grid`] calling `progress` after each row of `x` values (from any rayon thread).
///
/// # Errors
/// As [`grid`].
pub fn grid_with_progress<V: VehicleModel + Sync>(
    vehicle: &V,
    excitation: &RoadExcitation,
    index: Index,
    x: (&str, &[f64]),
    y: (&str, &[f64]),
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<f64>, OptimError> {
    vehicle.parameter(x.0)?;
    vehicle.parameter(y.0)?;
    if x.0 == y.0 {
        return Err(OptimError::BadRange {
            what: "grid".into(),
            reason: format!("both axes vary {:?}: choose two different parameters", x.0),
        });
    }
    let points = x.1.len() as f64 * y.1.len() as f64;
    if points > MAX_GRID_POINTS as f64 {
        return Err(OptimError::BadRange {
            what: "grid".into(),
            reason: format!(
                "{} x {} = {points:.3e} points, more than the limit of {MAX_GRID_POINTS}",
                x.1.len(),
                y.1.len()
            ),
        });
    }
    check_grid_cost(vehicle, excitation, index, x, y, points)?;
    let design = vehicle.design_parameters();
    let rows: Vec<Result<Vec<f64>, OptimError>> =
        if design.contains(&x.0) && design.contains(&y.0) && x.0 != y.0 {
            // Springs and dampers: one prepared evaluator, cloned per thread. Every point is
            // computed from the same prepared state, so the result does not depend on the threads.
            let prepared = Engine::new(
                vehicle,
                excitation,
                &[x.0, y.0],
                index == Index::ComfortIso2631,
            )?;
            y.1.par_iter()
                .map_init(
                    || prepared.clone(),
                    |eval, &yv| {
                        let row =
                            x.1.iter()
                                .map(|&xv| {
                                    // a value the model rejects is a vehicle error, as on the
                                    // general path
                                    let typed = |e| match e {
                                        ResponseError::Vehicle(v) => OptimError::Vehicle(v),
                                        e => OptimError::Response(e),
                                    };
                                    if index == Index::ComfortIso2631 {
                                        Ok(index.of(&eval.response(&[xv, yv]).map_err(typed)?))
                                    } else {
                                        // the indices alone, without assembling the wheels
                                        let j = eval.evaluate(&[xv, yv]).map_err(typed)?;
                                        Ok(if index == Index::Comfort { j.j1 } else { j.j2 })
                                    }
                                })
                                .collect::<Result<Vec<f64>, OptimError>>();
                        progress();
                        row
                    },
                )
                .collect()
        } else {
            y.1.par_iter()
                .map(|&yv| {
                    let base = vehicle.with_parameter(y.0, yv)?;
                    let row =
                        x.1.iter()
                            .map(|&xv| {
                                let v = base.with_parameter(x.0, xv)?;
                                Ok(index.of(&respond(&v, excitation, index)?))
                            })
                            .collect::<Result<Vec<f64>, OptimError>>();
                    progress();
                    row
                })
                .collect()
        };
    let mut out = Vec::with_capacity(x.1.len() * y.1.len());
    for r in rows {
        out.extend(r?);
    }
    Ok(out)
}
