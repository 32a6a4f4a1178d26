//! Time-domain simulation on a synthesised ISO 8608 road: the independent check of the
//! covariance analysis and of the white-noise intensity (errata E1).
//!
//! The road of each track is streamed ([`ridehold_road::RoadStream`], Gaussian, block by block)
//! at spacing $\Delta x = V\Delta t$ and read by each wheel with its delay, so that between
//! samples the road is linear and $\dot r$ is constant. The state space $\dot x = Ax + B\dot r$ is then
//! discretised *exactly*: $x_{k+1} = \Phi x_k + \Gamma\dot r_k$ with
//! $\begin{bmatrix}\Phi & \Gamma\\ 0 & I\end{bmatrix} = \exp\left(\begin{bmatrix}A & B\\ 0 & 0\end{bmatrix}\Delta t\right)$,
//! so the step size does not appear in the RMS values; what remains is the band limit of the
//! synthesised road and the finite record, whose standard error every value carries
//! ([`statistics`]: batch means). The memory is the road's kernel and the wheelbase, whatever
//! the duration; the time is bounded by [`MAX_STEPS`].

mod band;
mod discrete;
mod statistics;
mod wheel_roads;

pub use statistics::{Iso2631Error, BATCHES};

use ridehold_vehicle::VehicleModel;

use crate::lyapunov::RealSchur;
use crate::response::RideResponse;
use crate::{CoherentTracks, Interrupt, Iso2631, ResponseError, RoadExcitation, StateSpace};
use discrete::Discrete;
use statistics::MeanSquares;
use wheel_roads::WheelRoads;

/// What to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// Length of the record that is kept \[s\].
    pub duration: f64,
    /// Start-up transient that is discarded \[s\].
    pub transient: f64,
    /// Seed of the road generator (track `i` uses `seed + i`; run `r` of [`simulate_runs`]
    /// `seed + 16 r`).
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

/// The most time steps one call may take, runs included: $2^{31}$, about ten minutes of the
/// full car on one core. The memory does not grow with the steps.
pub const MAX_STEPS: f64 = 2_147_483_648.0;

/// The relative bias a simulation on the default band may show beside its standard error: the
/// road above forty times the highest natural frequency is missing and the linear road between
/// samples loses a little of the band's top, which lowers a tyre load's RMS by about 0.3 %
/// (the Table 5.2 car: -0.27 % over ten 1200 s drives, z = -4.4, and +0.02 % with a band four
/// times wider). A value within three standard errors plus this allowance agrees.
pub const BAND_ALLOWANCE: f64 = 5e-3;

/// A simulation and the covariance values it checks.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// RMS values measured on the time histories.
    pub simulated: RideResponse,
    /// The standard error of each of them, from [`BATCHES`] batch means.
    pub standard_error: RideResponse,
    /// The covariance analysis of the same vehicle and road.
    pub covariance: RideResponse,
    /// The spatial band synthesised \[cycle/m\].
    pub band: (f64, f64),
    /// Why the band cannot represent the road, when it cannot (`simulate/band.rs`).
    pub band_warning: Option<String>,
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
    /// Their standard errors, from the same batch means.
    pub iso2631_standard_error: Iso2631Error,
    /// The weighted values of the covariance analysis (`None` when they cannot be certified).
    pub iso2631_covariance: Option<Iso2631>,
}

/// Simulates `vehicle` on a synthesised realisation of `excitation`'s road.
///
/// # Errors
/// [`ResponseError::BadDuration`], [`ResponseError::DurationTooShort`] for a record shorter
/// than [`MIN_PERIODS`] periods of the slowest mode, [`ResponseError::BadTransient`],
/// [`ResponseError::BadBand`], [`ResponseError::BandMissesDynamics`],
/// [`ResponseError::SimulationTooLong`] beyond [`MAX_STEPS`]: a non-positive duration, a
/// negative transient, a band that does not contain the dynamics; the errors of the
/// covariance analysis and the road.
pub fn simulate<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    options: &SimulationOptions,
) -> Result<Simulation, ResponseError> {
    let plan = Plan::new(vehicle, excitation, options, 1)?;
    plan.run(vehicle, excitation, options, options.seed)
}

/// Drives `vehicle` at `excitation`'s speed over a measured road: `tracks` holds one profile of
/// heights \[m\] per track of the model (left then right for the roll half car and the full
/// car), sampled every `dx` \[m\]. The profile is resampled linearly to the largest spacing
/// at most `dx` that divides the wheelbase, so that a rear wheel reads exactly the heights its
/// front wheel read; the drive lasts the profile less the wheelbase, and
/// [`SimulationOptions::transient`] of it is discarded. The covariance fields are those of
/// `excitation`'s model road, for comparison.
///
/// # Errors
/// [`ResponseError::ProfileTracks`] when the profile has another number of tracks than the
/// model; [`ResponseError::BadTransient`]; [`ResponseError::DurationTooShort`] for a profile
/// shorter than [`MIN_PERIODS`] periods of the slowest mode after the start-up; the errors of
/// the covariance analysis.
pub fn simulate_profile<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    tracks: &[Vec<f64>],
    dx: f64,
    options: &SimulationOptions,
) -> Result<Simulation, ResponseError> {
    check_record(&SimulationOptions {
        duration: 1.0,
        ..options.clone()
    })?;
    let (state, covariance, model_tracks, (f_low, _)) = Plan::model(vehicle, excitation)?;
    if tracks.len() != model_tracks.len() || tracks.iter().any(|t| t.len() < 2) {
        return Err(ResponseError::ProfileTracks {
            model: vehicle.model_name(),
            needed: model_tracks.len(),
            given: tracks.len(),
        });
    }
    let speed = excitation.speed();
    let wheelbase = model_tracks
        .iter()
        .flatten()
        .map(|&(_, d)| d)
        .fold(0.0, f64::max)
        * speed;
    let (spacing, profiles): (f64, Vec<Vec<f64>>) = if wheelbase > 0.0 {
        let spacing = wheelbase / (wheelbase / dx).ceil();
        (
            spacing,
            tracks.iter().map(|t| resample(t, dx, spacing)).collect(),
        )
    } else {
        (dx, tracks.to_vec())
    };
    let dt = spacing / speed;
    let lead = (wheelbase / spacing).round() as usize;
    let total = profiles[0].len().saturating_sub(lead + 2);
    let transient = (options.transient / dt).ceil() as usize;
    let steps = total.saturating_sub(transient);
    check_periods(steps as f64 * dt, f_low)?;
    let plan = Plan {
        covariance,
        iso2631_covariance: crate::iso2631(vehicle, excitation).ok(),
        discrete: Discrete::new(&state, dt)?,
        state,
        tracks: model_tracks,
        coherent: None,
        band: (1.0 / (profiles[0].len() as f64 * spacing), 0.5 / spacing),
        band_warning: None,
        dt,
        transient,
        steps,
    };
    let roads = WheelRoads::measured(profiles, &plan.tracks, plan.state.inputs(), spacing, dt);
    plan.run_on(vehicle, excitation, options, roads)
}

/// `heights` at spacing `dx` linearly interpolated at spacing `spacing` $\le$ `dx`, over the
/// profile's length.
fn resample(heights: &[f64], dx: f64, spacing: f64) -> Vec<f64> {
    let end = (heights.len() - 1) as f64 * dx;
    let count = (end / spacing).floor() as usize + 1;
    (0..count)
        .map(|k| {
            let u = k as f64 * spacing / dx;
            let i = (u.floor() as usize).min(heights.len() - 2);
            let f = u - i as f64;
            heights[i] * (1.0 - f) + heights[i + 1] * f
        })
        .collect()
}

/// Simulated RMS values with their standard errors, and the covariance they check: of one
/// drive ([`Simulation::summary`], standard errors from [`BATCHES`] batch means) or of several
/// on independent roads ([`simulate_runs`], standard errors from the spread of the drives).
#[derive(Debug, Clone)]
pub struct SimulationSummary {
    /// The number of drives $N$.
    pub runs: usize,
    /// Each RMS value, the mean over the drives.
    pub simulated: RideResponse,
    /// The standard error of each.
    pub standard_error: RideResponse,
    /// Each weighted value, the mean over the drives.
    pub iso2631_simulated: Iso2631,
    /// Their standard errors.
    pub iso2631_standard_error: Iso2631Error,
    /// The covariance analysis of the same vehicle and road.
    pub covariance: RideResponse,
    /// Its weighted values (`None` when they cannot be certified).
    pub iso2631_covariance: Option<Iso2631>,
    /// The spatial band synthesised \[cycle/m\].
    pub band: (f64, f64),
    /// Why the band cannot represent the road, when it cannot.
    pub band_warning: Option<String>,
    /// The time step \[s\].
    pub dt: f64,
    /// Steps kept per drive.
    pub steps: usize,
}

impl Simulation {
    /// This drive's values, their batch-means standard errors and the covariance.
    pub fn summary(&self) -> SimulationSummary {
        SimulationSummary {
            runs: 1,
            simulated: self.simulated.clone(),
            standard_error: self.standard_error.clone(),
            iso2631_simulated: self.iso2631_simulated.clone(),
            iso2631_standard_error: self.iso2631_standard_error,
            covariance: self.covariance.clone(),
            iso2631_covariance: self.iso2631_covariance.clone(),
            band: self.band,
            band_warning: self.band_warning.clone(),
            dt: self.dt,
            steps: self.steps,
        }
    }
}

/// `runs` drives of [`simulate`], run `r` on the roads seeded `seed + 16 r`.
///
/// # Errors
/// [`ResponseError::BadRuns`] for fewer than two runs; [`ResponseError::SimulationTooLong`]
/// when the runs' steps together exceed [`MAX_STEPS`]; as [`simulate`].
pub fn simulate_runs<V: VehicleModel>(
    vehicle: &V,
    excitation: &RoadExcitation,
    options: &SimulationOptions,
    runs: usize,
) -> Result<SimulationSummary, ResponseError> {
    if runs < 2 {
        return Err(ResponseError::BadRuns { value: runs });
    }
    let plan = Plan::new(vehicle, excitation, options, runs)?;
    let mut values = Vec::with_capacity(runs);
    let mut weighted = Vec::with_capacity(runs);
    let mut last = None;
    for r in 0..runs {
        let seed = options.seed.wrapping_add(16 * r as u64);
        let s = plan.run(vehicle, excitation, options, seed)?;
        values.push(s.simulated.values());
        weighted.push(statistics::iso_values(&s.iso2631_simulated));
        last = Some(s);
    }
    let last = last.expect("at least two runs");
    let (simulated, standard_error) = statistics::mean_and_error(&last.simulated, &values);
    let (iso2631_simulated, iso2631_standard_error) = statistics::iso_mean_and_error(&weighted);
    Ok(SimulationSummary {
        runs,
        simulated,
        standard_error,
        iso2631_simulated,
        iso2631_standard_error,
        covariance: last.covariance,
        iso2631_covariance: last.iso2631_covariance,
        band: last.band,
        band_warning: last.band_warning,
        dt: last.dt,
        steps: last.steps,
    })
}

/// The state space, the certified covariance, the tracks and the natural-frequency range
/// \[Hz\] of a simulated model.
type Model = (
    StateSpace,
    RideResponse,
    Vec<crate::input::Track>,
    (f64, f64),
);

/// An output's non-zero road-height weights $(j, g_j)$.
type HeightWeights = Vec<(usize, f64)>;

/// What every drive of one simulation shares: the checked options, the band, the step and the
/// discretised system.
struct Plan {
    covariance: RideResponse,
    iso2631_covariance: Option<Iso2631>,
    state: StateSpace,
    tracks: Vec<crate::input::Track>,
    /// The lines of a coherent road (`tracks` are then theirs).
    coherent: Option<CoherentTracks>,
    band: (f64, f64),
    band_warning: Option<String>,
    dt: f64,
    transient: usize,
    steps: usize,
    discrete: Discrete,
}

impl Plan {
    /// Checks `options` for `runs` drives and discretises the system.
    fn new<V: VehicleModel>(
        vehicle: &V,
        excitation: &RoadExcitation,
        options: &SimulationOptions,
        runs: usize,
    ) -> Result<Self, ResponseError> {
        check_record(options)?;
        let (state, covariance, tracks, (f_low, f_high)) = Self::model(vehicle, excitation)?;
        // on a coherent road the wheels read its lines, with delays behind the front-most wheel
        let coherent = CoherentTracks::new(excitation, &vehicle.contacts())?;
        let tracks = coherent.as_ref().map_or(tracks, |c| c.tracks.clone());
        check_periods(options.duration, f_low)?;
        let speed = excitation.speed();
        let (band, band_warning) =
            band::band(options.band, speed, (f_low, f_high), excitation.shape())?;
        let max_delay = tracks.iter().flatten().map(|&(_, d)| d).fold(0.0, f64::max);
        let dt = time_step(band.1 * speed, max_delay);
        let (transient, steps) = step_counts(options, dt, runs)?;
        let discrete = Discrete::new(&state, dt)?;
        Ok(Plan {
            covariance,
            iso2631_covariance: crate::iso2631(vehicle, excitation).ok(),
            state,
            tracks,
            coherent,
            band,
            band_warning,
            dt,
            transient,
            steps,
            discrete,
        })
    }

    /// The state space, the certified covariance analysis (it also proves the system stable),
    /// the tracks and the lowest and highest natural frequencies.
    fn model<V: VehicleModel>(
        vehicle: &V,
        excitation: &RoadExcitation,
    ) -> Result<Model, ResponseError> {
        let state = StateSpace::new(&vehicle.system(), &vehicle.outputs())?;
        let covariance = crate::evaluate(vehicle, excitation)?;
        let tracks = excitation.tracks(&vehicle.contacts());
        let frequencies = natural_frequencies(&state)?;
        Ok((state, covariance, tracks, frequencies))
    }

    /// One drive on the roads seeded `seed`.
    fn run<V: VehicleModel>(
        &self,
        vehicle: &V,
        excitation: &RoadExcitation,
        options: &SimulationOptions,
        seed: u64,
    ) -> Result<Simulation, ResponseError> {
        let roads = WheelRoads::new(
            excitation,
            &self.tracks,
            self.coherent.as_ref(),
            self.state.inputs(),
            self.band,
            self.dt,
            seed,
        )?;
        self.run_on(vehicle, excitation, options, roads)
    }

    /// One drive on `roads`.
    fn run_on<V: VehicleModel>(
        &self,
        vehicle: &V,
        excitation: &RoadExcitation,
        options: &SimulationOptions,
        mut roads: WheelRoads,
    ) -> Result<Simulation, ResponseError> {
        let state = &self.state;
        let mut squares = MeanSquares::new(state.outputs.len(), self.steps);
        let histories = self.drive(&mut roads, &mut squares, options)?;
        let names: Vec<&str> = vehicle.contacts().iter().map(|c| c.wheel).collect();
        let q = excitation.intensity();
        let from = |(variances, weighted): (Vec<f64>, [f64; 3])| {
            (
                RideResponse::from_variances(state, &variances, &names, q),
                Iso2631::from_rms(weighted.map(f64::sqrt)),
            )
        };
        let (simulated, iso2631_simulated) = from(squares.means(None));
        simulated.check_finite()?;
        let batches: Vec<_> = (0..BATCHES).map(|b| from(squares.means(Some(b)))).collect();
        let values: Vec<Vec<f64>> = batches.iter().map(|(r, _)| r.values()).collect();
        let weighted: Vec<[f64; 4]> = batches
            .iter()
            .map(|(_, w)| statistics::iso_values(w))
            .collect();
        let (_, standard_error) = statistics::mean_and_error(&simulated, &values);
        let (_, iso2631_standard_error) = statistics::iso_mean_and_error(&weighted);
        Ok(Simulation {
            simulated,
            standard_error,
            covariance: self.covariance.clone(),
            band: roads.band(),
            band_warning: self.band_warning.clone(),
            dt: self.dt,
            steps: self.steps,
            output_names: state.outputs.iter().map(|o| o.name).collect(),
            histories,
            iso2631_simulated,
            iso2631_standard_error,
            iso2631_covariance: self.iso2631_covariance.clone(),
        })
    }

    /// The time loop: the outputs $y = c_x^Tx + g^Tr$ (the road heights of the warp, zero but
    /// for the full car) and the weighted axes squared into `squares` after the start-up,
    /// every `history_every`-th sample kept.
    fn drive(
        &self,
        roads: &mut WheelRoads,
        squares: &mut MeanSquares,
        options: &SimulationOptions,
    ) -> Result<Vec<(f64, Vec<f64>)>, ResponseError> {
        // per output: its state row and its road heights' non-zero weights
        let outputs: Vec<(&[f64], HeightWeights)> = self
            .state
            .outputs
            .iter()
            .map(|o| {
                let g = o.road.iter().enumerate().filter(|(_, g)| **g != 0.0);
                (o.row.as_slice(), g.map(|(j, g)| (j, *g)).collect())
            })
            .collect();
        let n = self.discrete.states();
        let (mut x, mut next) = (vec![0.0; n], vec![0.0; n]);
        let mut u = vec![0.0; self.state.inputs()];
        let mut histories = Vec::new();
        for k in 0..self.transient + self.steps {
            if k % INTERRUPT_STEPS == 0 && crate::interrupt::requested(options.interrupt) {
                return Err(ResponseError::Interrupted);
            }
            if let Some(kept) = k.checked_sub(self.transient) {
                let take = options.history_every > 0 && kept.is_multiple_of(options.history_every);
                let mut sample = Vec::new();
                let (sums, weighted) = squares.batch(kept);
                for ((row, g), s) in outputs.iter().zip(sums.iter_mut()) {
                    let y = row.iter().zip(&x).map(|(a, b)| a * b).sum::<f64>()
                        + g.iter()
                            .map(|&(j, gj)| gj * roads.height(j, 0))
                            .sum::<f64>();
                    *s += y * y;
                    if take {
                        sample.push(y);
                    }
                }
                if take {
                    histories.push((kept as f64 * self.dt, sample));
                }
                for w in &self.discrete.weighted {
                    let y: f64 = w.row.iter().zip(&x[w.start..]).map(|(a, b)| a * b).sum();
                    weighted[w.axis] += y * y;
                }
            }
            roads.velocities(self.dt, &mut u);
            self.discrete.step(&x, &u, &mut next);
            std::mem::swap(&mut x, &mut next);
            roads.advance();
        }
        Ok(histories)
    }
}

/// A record of at least [`MIN_PERIODS`] periods of the slowest mode, at `f_low` \[Hz\].
fn check_periods(duration: f64, f_low: f64) -> Result<(), ResponseError> {
    let minimum = MIN_PERIODS / f_low;
    if duration < minimum {
        return Err(ResponseError::DurationTooShort {
            duration,
            frequency: f_low,
            periods: MIN_PERIODS,
            minimum,
        });
    }
    Ok(())
}

/// A positive finite duration and a non-negative finite start-up.
fn check_record(options: &SimulationOptions) -> Result<(), ResponseError> {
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
    Ok(())
}

/// The lowest and the highest natural frequency $|\lambda|/2\pi$ \[Hz\].
fn natural_frequencies(state: &StateSpace) -> Result<(f64, f64), ResponseError> {
    let eig = RealSchur::new(&state.a)?.eigenvalues();
    let radians = |f: fn(f64, f64) -> f64, start| eig.iter().map(|z| z.norm()).fold(start, f);
    let hz = 2.0 * std::f64::consts::PI;
    Ok((
        radians(f64::min, f64::INFINITY) / hz,
        radians(f64::max, 0.0) / hz,
    ))
}

/// Four samples per period at the band's top `f_max` \[Hz\], shortened so that the longest
/// delay `max_delay` \[s\] is a whole number of steps.
fn time_step(f_max: f64, max_delay: f64) -> f64 {
    let dt = 1.0 / (4.0 * f_max);
    if max_delay > 0.0 {
        max_delay / (max_delay / dt).ceil()
    } else {
        dt
    }
}

/// The start-up's and the record's steps, checked in floating point against [`MAX_STEPS`]
/// for `runs` drives before any count is formed.
fn step_counts(
    options: &SimulationOptions,
    dt: f64,
    runs: usize,
) -> Result<(usize, usize), ResponseError> {
    let transient = (options.transient / dt).ceil();
    let steps = (options.duration / dt).ceil();
    let needed = (transient + steps) * runs as f64;
    if needed.is_nan() || needed > MAX_STEPS {
        let available = (MAX_STEPS / runs as f64 - transient) * dt;
        return Err(ResponseError::SimulationTooLong {
            duration: options.duration,
            dt,
            needed,
            limit: MAX_STEPS,
            available: available.max(0.0),
        });
    }
    Ok((transient as usize, steps as usize))
}
