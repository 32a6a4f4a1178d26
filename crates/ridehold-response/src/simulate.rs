//! Time-domain simulation on a synthesised ISO 8608 road: the independent check of the
//! covariance analysis and of the white-noise intensity (errata E1).
//!
//! The road of each track is synthesised (`ridehold_road::synthesize`) at spacing
//! $\Delta x = V\Delta t$ and read by each wheel with its delay, so that between samples the road
//! is linear and $\dot r$ is constant. The state space $\dot x = Ax + B\dot r$ is then
//! discretised *exactly*: $x_{k+1} = \Phi x_k + \Gamma\dot r_k$ with
//! $\begin{bmatrix}\Phi & \Gamma\\ 0 & I\end{bmatrix} = \exp\left(\begin{bmatrix}A & B\\ 0 & 0\end{bmatrix}\Delta t\right)$,
//! so the step size does not appear in the RMS values; what remains is the band limit of the
//! synthesised road and the finite record.

use nalgebra::{DMatrix, DVector};
use ridehold_road::{synthesize_shaped, MAX_SAMPLES};
use ridehold_vehicle::VehicleModel;

use crate::expm::expm;
use crate::lyapunov::RealSchur;
use crate::response::RideResponse;
use crate::{Interrupt, Iso2631, ResponseError, RoadExcitation, StateSpace, Weighting};

/// What to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// Length of the record that is kept \[s\].
    pub duration: f64,
    /// Start-up transient that is discarded \[s\].
    pub transient: f64,
    /// Seed of the road generator (track `i` uses `seed + i`).
    pub seed: u64,
    /// Spatial band \[cycle/m\]; `None` chooses one that contains the dynamics: from a tenth of the
    /// lowest natural frequency to forty times the highest, at the given speed.
    pub band: Option<(f64, f64)>,
    /// Keep every `k`-th sample of every output (0: keep none).
    pub history_every: usize,
    /// Checked every [`INTERRUPT_STEPS`] steps: `true` stops with
    /// [`ResponseError::Interrupted`].
    pub interrupt: Option<Interrupt>,
}

/// How many time steps run between two checks of [`SimulationOptions::interrupt`]: a few
/// milliseconds of the full car.
pub const INTERRUPT_STEPS: usize = 1 << 14;

impl Default for SimulationOptions {
    fn default() -> Self {
        SimulationOptions {
            duration: 1200.0,
            transient: 20.0,
            seed: 1,
            band: None,
            history_every: 0,
            interrupt: None,
        }
    }
}

/// The fewest periods of the slowest mode a simulated record spans: below that an RMS value
/// measured on it is the start of one realisation, not an estimate (a record shorter than one
/// time step was run as one step and printed 66 % off the covariance).
pub const MIN_PERIODS: f64 = 10.0;

/// A simulation and the covariance values it checks.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// RMS values measured on the time histories.
    pub simulated: RideResponse,
    /// The covariance analysis of the same vehicle and road.
    pub covariance: RideResponse,
    /// The spatial band synthesised \[cycle/m\].
    pub band: (f64, f64),
    /// The time step \[s\].
    pub dt: f64,
    /// Steps kept.
    pub steps: usize,
    /// Output names, in the order of `histories`' columns.
    pub output_names: Vec<&'static str>,
    /// Sampled histories: `(t, outputs)` every `history_every` steps.
    pub histories: Vec<(f64, Vec<f64>)>,
    /// The ISO 2631-1 weighted values measured on the time histories: the weighting filters
    /// run in the simulated state, discretised exactly with it.
    pub iso2631_simulated: Iso2631,
    /// The weighted values of the covariance analysis (`None` when they cannot be certified).
    pub iso2631_covariance: Option<Iso2631>,
}

/// Simulates `vehicle` on a synthesised realisation of `excitation`'s road.
///
/// # Errors
/// [`ResponseError::BadDuration`], [`ResponseError::DurationTooShort`] for a record shorter
/// than [`MIN_PERIODS`] periods of the slowest mode, [`ResponseError::BadTransient`],
/// [`ResponseError::BadBand`], [`ResponseError::BandMissesDynamics`],
/// [`ResponseError::SimulationTooLong`] for a non-positive duration, a negative transient, a band
/// that does not contain the dynamics; the errors of the covariance analysis and the road.
#[allow(non_snake_case)]
pub fn simulate<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    options: &SimulationOptions,
) -> Result<Simulation, ResponseError> {
    if !(options.duration.is_finite() && options.duration > 0.0) {
        return Err(ResponseError::BadDuration {
            value: options.duration,
        });
    }
    if !(options.transient.is_finite() && options.transient >= 0.0) {
        return Err(ResponseError::BadTransient {
            value: options.transient,
        });
    }
    let state = StateSpace::new(&vehicle.system(), &vehicle.outputs())?;
    let contacts = vehicle.contacts();
    let tracks = excitation.tracks(&contacts);
    let speed = excitation.speed();
    let q = excitation.intensity();
    let names: Vec<&str> = contacts.iter().map(|c| c.wheel).collect();
    // the certified covariance analysis (it also proves the system stable)
    let covariance = crate::evaluate(vehicle, excitation)?;

    // natural frequencies [Hz] from the eigenvalues
    let eig = RealSchur::new(&state.a)?.eigenvalues();
    let f_low =
        eig.iter().map(|z| z.norm()).fold(f64::INFINITY, f64::min) / (2.0 * std::f64::consts::PI);
    let f_high = eig.iter().map(|z| z.norm()).fold(0.0, f64::max) / (2.0 * std::f64::consts::PI);
    let minimum = MIN_PERIODS / f_low;
    if options.duration < minimum {
        return Err(ResponseError::DurationTooShort {
            duration: options.duration,
            frequency: f_low,
            periods: MIN_PERIODS,
            minimum,
        });
    }
    let band = match options.band {
        Some((lo, hi)) => {
            if !(lo > 0.0 && hi > lo && lo.is_finite() && hi.is_finite()) {
                return Err(ResponseError::BadBand { low: lo, high: hi });
            }
            if lo * speed > f_low / 2.0 || hi * speed < 5.0 * f_high {
                return Err(ResponseError::BandMissesDynamics {
                    low: lo,
                    high: hi,
                    speed,
                    lowest: f_low,
                    highest: f_high,
                });
            }
            (lo, hi)
        }
        None => (f_low / 10.0 / speed, 40.0 * f_high / speed),
    };
    // time step: four samples per period at the band's top, adjusted so that every delay is a
    // whole number of steps
    let mut dt = 1.0 / (4.0 * band.1 * speed);
    let max_delay = tracks.iter().flatten().map(|&(_, d)| d).fold(0.0, f64::max);
    if max_delay > 0.0 {
        let m = (max_delay / dt).ceil();
        dt = max_delay / m;
    }
    let dx = speed * dt;
    let plant = state.a.nrows();
    let m = state.inputs();
    // the ISO 2631-1 weightings appended to the state, each driven by its head acceleration, so
    // that the weighted values are measured on the same histories (the time-domain check of
    // the weighted covariance): (axis, first state, c_f)
    let mut filters: Vec<(usize, usize, DVector<f64>)> = Vec::new();
    let mut blocks = Vec::new();
    let mut n = plant;
    for out in &state.outputs {
        let Some((axis, weighting)) = Weighting::of_role(out.role) else {
            continue;
        };
        if out.row.iter().all(|&v| v == 0.0) {
            continue;
        }
        let (af, bf, cf) = weighting.realisation();
        let size = af.nrows();
        blocks.push((n, out.row.clone(), af, bf));
        filters.push((axis, n, cf));
        n += size;
    }
    let mut a_sim = DMatrix::<f64>::zeros(n, n);
    a_sim.view_mut((0, 0), (plant, plant)).copy_from(&state.a);
    for (start, row, af, bf) in &blocks {
        let size = af.nrows();
        a_sim.view_mut((*start, *start), (size, size)).copy_from(af);
        a_sim
            .view_mut((*start, 0), (size, plant))
            .copy_from(&(bf * row.transpose()));
    }
    // exact discretisation with the input held constant over a step
    let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(&a_sim * dt));
    aug.view_mut((0, n), (plant, m)).copy_from(&(&state.b * dt));
    let e = expm(&aug)?;
    // Phi row by row without its structural zeros (a filter's rows see the plant and itself)
    let phi: Vec<Vec<(usize, f64)>> = (0..n)
        .map(|i| {
            (0..n)
                .filter(|&j| e[(i, j)] != 0.0)
                .map(|j| (j, e[(i, j)]))
                .collect()
        })
        .collect();
    let gamma: Vec<f64> = (0..n * m).map(|k| e[(k / m, n + k % m)]).collect();

    // the record's size, checked in floating point before any count is formed: the road is
    // synthesised in one piece, so the steps plus the wheelbase delay must fit MAX_SAMPLES
    let steps_f = (options.duration / dt).ceil();
    let needed = (options.transient / dt).ceil() + steps_f + (max_delay / dt).round() + 2.0;
    if needed.is_nan() || needed > MAX_SAMPLES as f64 {
        let available = MAX_SAMPLES as f64 - (options.transient + max_delay) / dt - 2.0;
        return Err(ResponseError::SimulationTooLong {
            duration: options.duration,
            dt,
            needed,
            limit: MAX_SAMPLES,
            available: (available * dt).max(0.0),
        });
    }
    let transient = (options.transient / dt).ceil() as usize;
    let steps = steps_f as usize;
    let total = transient + steps;
    // per input: its track's profile and its sample offset
    let mut input_track = vec![0usize; m];
    let mut input_offset = vec![0usize; m];
    let mut max_offset = 0usize;
    for (ti, track) in tracks.iter().enumerate() {
        for &(j, delay) in track {
            input_track[j] = ti;
            let off = (delay / dt).round() as usize;
            input_offset[j] = off;
            max_offset = max_offset.max(off);
        }
    }
    let length = (total + max_offset + 2) as f64 * dx;
    let mut profiles = Vec::with_capacity(tracks.len());
    for ti in 0..tracks.len() {
        profiles.push(synthesize_shaped(
            excitation.road(),
            excitation.shape(),
            length,
            dx,
            band,
            options.seed.wrapping_add(ti as u64),
        )?);
    }
    let synthesised = profiles[0].band;
    // road index read by input j at step k: the lead wheel is max_offset samples ahead
    let height =
        |j: usize, k: usize| profiles[input_track[j]].heights[k + max_offset - input_offset[j]];

    let rows: Vec<Vec<f64>> = state
        .outputs
        .iter()
        .map(|o| o.row.iter().copied().collect())
        .collect();
    // y = c_x^T x + g^T r: the road heights of the warp (zero but for the full car)
    let roads: Vec<Vec<(usize, f64)>> = state
        .outputs
        .iter()
        .map(|o| {
            o.road
                .iter()
                .enumerate()
                .filter(|(_, g)| **g != 0.0)
                .map(|(j, g)| (j, *g))
                .collect()
        })
        .collect();
    let mut sums = vec![0.0; rows.len()];
    let mut weighted_sums = [0.0f64; 3];
    let mut x = vec![0.0; n];
    let mut next = vec![0.0; n];
    let mut u = vec![0.0; m];
    let mut histories = Vec::new();
    for k in 0..total {
        if k % INTERRUPT_STEPS == 0 && crate::interrupt::requested(options.interrupt) {
            return Err(ResponseError::Interrupted);
        }
        if k >= transient {
            let kept = k - transient;
            let take = options.history_every > 0 && kept.is_multiple_of(options.history_every);
            let mut sample = Vec::new();
            for ((r, g), s) in rows.iter().zip(&roads).zip(sums.iter_mut()) {
                let y: f64 = r.iter().zip(&x).map(|(a, b)| a * b).sum::<f64>()
                    + g.iter().map(|&(j, gj)| gj * height(j, k)).sum::<f64>();
                *s += y * y;
                if take {
                    sample.push(y);
                }
            }
            if take {
                histories.push((kept as f64 * dt, sample));
            }
            for (axis, start, cf) in &filters {
                let y: f64 = cf
                    .iter()
                    .zip(&x[*start..*start + cf.len()])
                    .map(|(a, b)| a * b)
                    .sum();
                weighted_sums[*axis] += y * y;
            }
        }
        for (j, uj) in u.iter_mut().enumerate() {
            *uj = (height(j, k + 1) - height(j, k)) / dt;
        }
        for i in 0..n {
            let mut acc: f64 = phi[i].iter().map(|&(j, a)| a * x[j]).sum();
            acc += gamma[i * m..(i + 1) * m]
                .iter()
                .zip(&u)
                .map(|(a, b)| a * b)
                .sum::<f64>();
            next[i] = acc;
        }
        std::mem::swap(&mut x, &mut next);
    }
    let variances: Vec<f64> = sums.iter().map(|s| s / steps as f64).collect();
    let simulated = RideResponse::from_variances(&state, &variances, &names, q);
    simulated.check_finite()?;
    let iso2631_simulated = Iso2631::from_rms(weighted_sums.map(|s| (s / steps as f64).sqrt()));
    let iso2631_covariance = crate::iso2631(vehicle, excitation).ok();
    Ok(Simulation {
        simulated,
        covariance,
        band: synthesised,
        dt,
        steps,
        output_names: state.outputs.iter().map(|o| o.name).collect(),
        histories,
        iso2631_simulated,
        iso2631_covariance,
    })
}
