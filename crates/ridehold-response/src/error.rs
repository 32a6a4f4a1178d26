use num_complex::Complex;
use ridehold_road::RoadError;
use ridehold_vehicle::VehicleError;
use thiserror::Error;

/// What kind of error a [`ResponseError`] is ([`ResponseError::kind`]): what a front end tells
/// its user, and whether another route could still answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The input is invalid: a value out of its range, a name the model does not have, a
    /// duration too short for the dynamics. The user's to change.
    Input,
    /// The input is valid but the quantity asked does not exist: an unstable system, an output
    /// without a stationary variance, a zero measure's gradient.
    NoSuchQuantity,
    /// The quantity exists but its accuracy cannot be certified in double precision (a
    /// numerical refusal): not finite, inaccurate, stability undecidable, a singular solve, an
    /// eigenvalue computation that does not converge. Another route may still answer.
    Refusal,
    /// The library was called out of its contract (a road an engine does not take, a gradient
    /// before an evaluation, matrices of inconsistent shapes, a model breaking its rules): a
    /// caller's bug, not the user's.
    Usage,
    /// Stopped by the caller's [`crate::Interrupt`].
    Interrupted,
}

/// Everything that can go wrong computing a stationary response.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ResponseError {
    /// The state matrix has an eigenvalue with non-negative real part: there is no stationary
    /// covariance (for example a mode without damping).
    #[error("the system is not asymptotically stable (eigenvalue {:.6e} {:+.6e}i): it has no stationary covariance", eigenvalue.re, eigenvalue.im)]
    Unstable {
        /// The eigenvalue with the largest real part.
        eigenvalue: Complex<f64>,
    },
    /// Stability cannot be decided in floating point: the rightmost eigenvalue lies within the
    /// rounding margin of the imaginary axis and no mode-wise damping certificate holds (an
    /// undamped mode, or one too nearly undamped to tell apart from one).
    #[error("stability cannot be certified: eigenvalue {:.6e} {:+.6e}i lies within the rounding margin {margin:.1e} of the imaginary axis (an undamped or nearly undamped mode)", eigenvalue.re, eigenvalue.im)]
    StabilityUncertain {
        /// The eigenvalue with the largest real part.
        eigenvalue: Complex<f64>,
        /// The rounding margin $100\,\varepsilon\|A\|_F$ \[1/s\].
        margin: f64,
    },
    /// A matrix of the model or a result holds an infinite or NaN entry: the parameters are
    /// beyond the range of double precision (for example a stiffness of 1e300 N/m on a wheel
    /// of 1 mg), or an input was NaN.
    #[error("{quantity} is not finite: the parameters are beyond the range of double precision")]
    NotFinite {
        /// What overflowed, for example `"M^-1 K"`.
        quantity: &'static str,
    },
    /// The computed covariance cannot be certified to the working accuracy: the a-posteriori
    /// estimate of its relative error exceeds the tolerance (a stiff or badly scaled model,
    /// for example a body of a few milligrams on a road-car suspension).
    #[error("the result cannot be certified: its estimated relative error {} exceeds {tolerance:.0e} (the model is too stiff or too badly scaled for double precision)", relative_error(*estimate))]
    Inaccurate {
        /// The a-posteriori estimate of the relative error of the covariance.
        estimate: f64,
        /// The tolerance it was held to.
        tolerance: f64,
    },
    /// The road's waviness is not 2: no finite state realises its spectrum, so only the
    /// spectral route computes it.
    #[error("a road of waviness {waviness} has no finite shaping filter: only the spectral route computes it")]
    NeedsSpectralRoute {
        /// The waviness $w$.
        waviness: f64,
    },
    /// A route that takes independent tracks was given a coherent road
    /// ([`crate::RoadExcitation::coherence`]).
    #[error("{route} supports independent left and right tracks only, not coherence = \"{coherence}\" (only the spectral route has their cross-spectra)")]
    CoherentRoad {
        /// The route, e.g. `"the covariance route"`.
        route: &'static str,
        /// The coherence model's name.
        coherence: &'static str,
    },
    /// A coherence between tracks on a model whose wheels all run in one track.
    #[error("a coherence between wheel tracks needs a model with two tracks (the roll half car or the full car); this one has {tracks}")]
    CoherenceOnOneTrack {
        /// The model's tracks.
        tracks: usize,
    },
    /// A coherence between tracks with every wheel on its own uncorrelated road.
    #[error("a coherence between wheel tracks needs the wheels of a track to share its road (correlation delayed or in-phase, not uncorrelated)")]
    CoherenceUncorrelated,
    /// The prepared second-order evaluator was given a road beyond the white velocity.
    #[error("the prepared second-order evaluator takes a white road velocity: a road with a waviness other than 2 or a cut-off goes through the composed engine or the spectral route")]
    WhiteRoadOnly,
    /// A prepared evaluator was asked for the ISO 2631-1 weighted total without its filters.
    #[error("the ISO 2631-1 weighted comfort was asked of an engine prepared without the weighting filters")]
    NotWeighted,
    /// The Lyapunov operator is singular to working precision although no eigenvalue was found
    /// on or right of the imaginary axis.
    #[error("the Lyapunov equation is singular to working precision")]
    Singular,
    /// $J = 0$: no excitation reaches the measure, so the gradient of its square root is
    /// undefined.
    #[error("the measure is zero (no road input reaches it): its gradient is undefined")]
    ZeroMeasure,
    /// $i\omega I - A$ is singular at the frequency asked for: an eigenvalue of an undamped
    /// system lies exactly there.
    #[error("the frequency response is singular at {frequency} Hz (an undamped eigenfrequency)")]
    SingularAtFrequency {
        /// The frequency \[Hz\].
        frequency: f64,
    },
    /// The real Schur decomposition did not converge in the allowed iterations (a finite
    /// matrix; non-finite ones are [`ResponseError::NotFinite`]).
    #[error(
        "the eigenvalue computation (real Schur form) did not converge in {iterations} iterations"
    )]
    SchurDidNotConverge {
        /// The iteration limit.
        iterations: usize,
    },
    /// A matrix whose size does not fit the others.
    #[error("{quantity} is {rows}x{cols}, expected {expected_rows}x{expected_cols}")]
    Shape {
        /// Which matrix (`"the damping matrix"`, `"Q"`, ...).
        quantity: &'static str,
        /// Its rows.
        rows: usize,
        /// Its columns.
        cols: usize,
        /// The rows it must have.
        expected_rows: usize,
        /// The columns it must have.
        expected_cols: usize,
    },
    /// A list of values of the wrong length (the values of an evaluator's free parameters).
    #[error("{got} {quantity} given, expected {expected}")]
    Count {
        /// What was counted (`"parameter values"`).
        quantity: &'static str,
        /// How many were given.
        got: usize,
        /// How many are needed.
        expected: usize,
    },
    /// A model's output with the wrong number of coefficients.
    #[error("output {name:?} has {got} coefficients, expected {expected}")]
    OutputLength {
        /// The output's name.
        name: String,
        /// Its number of coefficients.
        got: usize,
        /// The number the model's coordinates (or road inputs) call for.
        expected: usize,
    },
    /// A wheel, output or road input that the model does not have.
    #[error("{item} {index} does not exist: the model has {count}")]
    OutOfRange {
        /// `"wheel"`, `"output"` or `"input"`.
        item: &'static str,
        /// The index asked for.
        index: usize,
        /// How many the model has.
        count: usize,
    },
    /// A gradient asked of a prepared evaluator before any successful evaluation.
    #[error("no successful evaluation yet: evaluate a point before asking for its gradient")]
    NotEvaluated,
    /// The mass matrix is not symmetric positive definite.
    #[error("the mass matrix is not positive definite")]
    MassNotPositiveDefinite,
    /// The stiffness matrix is singular: the vehicle has no static equilibrium on the road.
    #[error("the stiffness matrix is singular: the vehicle has a free rigid-body motion")]
    StiffnessSingular,
    /// An output depends on road heights that follow a random walk on a white-velocity road
    /// (ISO 8608, waviness 2), so it has no stationary variance: the absolute road height, or
    /// height differences between independent tracks (the warp of a full car whose front and
    /// rear half tracks differ, [`crate::RoadHeights`]).
    #[error(
        "output {name:?} has no stationary variance on a white-velocity road: it depends on road heights that follow a random walk (an absolute height, or the warp between independent tracks, as with unequal front and rear half tracks)"
    )]
    NonStationaryOutput {
        /// The output's name.
        name: String,
    },
    /// An output of road-height differences (the full car's warp) on a road of waviness
    /// $w \ge 3$ without a cut-off: the difference's PSD $\propto \omega^{2-w}$ at
    /// $\omega \to 0$ has no finite integral.
    #[error("output {name:?} has no stationary variance on a road of waviness {waviness} without a cut-off: its road-height difference has a spectrum ~ omega^(2 - w) at long wavelengths (set road.cutoff, or a waviness below 3)")]
    NonStationaryOnWaviness {
        /// The output's name.
        name: String,
        /// The waviness $w$.
        waviness: f64,
    },
    /// A vehicle model breaks a rule of [`ridehold_vehicle::VehicleModel`] that the engine
    /// relies on (a model of one's own, for example with a mass that depends on a spring).
    #[error(
        "the model breaks a rule the engine relies on, at design parameter {parameter:?}: {rule}"
    )]
    ModelRule {
        /// The design parameter at which it was found.
        parameter: String,
        /// The rule.
        rule: &'static str,
    },
    /// A filter was asked on an output the model does not have.
    #[error("no output {name:?}: the model's outputs are {known}")]
    UnknownOutput {
        /// The name asked for.
        name: String,
        /// The model's output names.
        known: String,
    },
    /// An output of a kind this version of the engine does not know (the model's quantity
    /// enum is non-exhaustive).
    #[error("output {name:?} is of a kind this engine cannot evaluate")]
    UnsupportedOutput {
        /// The output's name.
        name: String,
    },
    /// A delay that is negative or not finite.
    #[error("input delay must be finite and >= 0, got {value}")]
    BadDelay {
        /// The value given.
        value: f64,
    },
    /// A simulation's duration that is not positive and finite.
    #[error("duration must be positive, got {value}")]
    BadDuration {
        /// The duration given \[s\].
        value: f64,
    },
    /// A simulation's record too short to estimate an RMS value: fewer than
    /// [`crate::MIN_PERIODS`] periods of the slowest mode. The relative standard
    /// error of a mean square measured over $T$ on a process of bandwidth $B$ is about
    /// $1/\sqrt{BT}$; a record of a few periods measures the start of one realisation.
    #[error("{duration} s is shorter than {periods} periods of the slowest mode ({frequency:.3} Hz): give at least {minimum:.1} s")]
    DurationTooShort {
        /// The duration given \[s\].
        duration: f64,
        /// The slowest natural frequency \[Hz\].
        frequency: f64,
        /// The periods required.
        periods: f64,
        /// The shortest duration accepted \[s\].
        minimum: f64,
    },
    /// A simulation's start-up transient that is negative or not finite.
    #[error("transient must be >= 0, got {value}")]
    BadTransient {
        /// The transient given \[s\].
        value: f64,
    },
    /// A simulation band that is not an interval of positive spatial frequencies.
    #[error("band [{low}, {high}] must satisfy 0 < n_min < n_max")]
    BadBand {
        /// $n_\min$ \[cycle/m\].
        low: f64,
        /// $n_\max$ \[cycle/m\].
        high: f64,
    },
    /// A simulation band that does not contain the vehicle's dynamics at the speed.
    #[error("band [{low}, {high}] cycle/m is [{:.3}, {:.1}] Hz at {speed} m/s and does not contain the dynamics ({lowest:.3} to {highest:.1} Hz): it needs n_min <= {:.4} and n_max >= {:.2} cycle/m", low * speed, high * speed, lowest / 2.0 / speed, 5.0 * highest / speed)]
    BandMissesDynamics {
        /// $n_\min$ \[cycle/m\].
        low: f64,
        /// $n_\max$ \[cycle/m\].
        high: f64,
        /// The speed \[m/s\].
        speed: f64,
        /// The lowest natural frequency \[Hz\].
        lowest: f64,
        /// The highest natural frequency \[Hz\].
        highest: f64,
    },
    /// A simulation beyond the step budget [`crate::MAX_STEPS`] (the time it would take, not
    /// memory: the road is streamed).
    #[error("duration {duration} s at the time step dt = {dt:.3e} s is {needed:.3e} steps with the start-up, beyond the budget of {limit:.3e} steps: at most {available:.4e} s at this time step (the step is set by the stiffest mode)")]
    SimulationTooLong {
        /// The duration asked for \[s\].
        duration: f64,
        /// The time step \[s\].
        dt: f64,
        /// The steps it needs.
        needed: f64,
        /// The most steps a simulation may take.
        limit: f64,
        /// The longest duration that fits at this step \[s\].
        available: f64,
    },
    /// A measured profile with another number of tracks than the model drives on.
    #[error("the {model} model drives on {needed} track(s) (x,z for one; x,z_left,z_right for two), the profile has {given}")]
    ProfileTracks {
        /// The model.
        model: &'static str,
        /// The tracks it needs.
        needed: usize,
        /// The tracks given.
        given: usize,
    },
    /// A study of fewer than two simulated drives.
    #[error(
        "runs must be at least 2 (a standard error needs two independent drives), got {value}"
    )]
    BadRuns {
        /// The number given.
        value: usize,
    },
    /// A parameter that is not one of the model's design parameters (springs, dampers, bars).
    #[error("{name:?} is not a design parameter of the {model} model; design parameters: {known}")]
    NotADesignParameter {
        /// The name asked for.
        name: String,
        /// The model's name.
        model: &'static str,
        /// The model's design parameters, comma separated.
        known: String,
    },
    /// A design parameter named more than once: a prepared engine moves each named parameter
    /// once per occurrence, so a repeated name would apply its change twice.
    #[error("{name:?} is named more than once among the design parameters")]
    RepeatedParameter {
        /// The name given twice.
        name: String,
    },
    /// Stopped by the caller's [`crate::Interrupt`].
    #[error("interrupted")]
    Interrupted,
    /// A vehicle error.
    #[error(transparent)]
    Vehicle(#[from] VehicleError),
    /// A road error.
    #[error(transparent)]
    Road(#[from] RoadError),
}

impl ResponseError {
    /// The error's kind.
    pub fn kind(&self) -> ErrorKind {
        use ResponseError as E;
        match self {
            E::StabilityUncertain { .. }
            | E::NotFinite { .. }
            | E::Inaccurate { .. }
            | E::Singular
            | E::SchurDidNotConverge { .. } => ErrorKind::Refusal,
            E::Unstable { .. }
            | E::ZeroMeasure
            | E::SingularAtFrequency { .. }
            | E::NonStationaryOutput { .. }
            | E::NonStationaryOnWaviness { .. } => ErrorKind::NoSuchQuantity,
            E::NeedsSpectralRoute { .. }
            | E::CoherentRoad { .. }
            | E::WhiteRoadOnly
            | E::NotWeighted
            | E::Shape { .. }
            | E::Count { .. }
            | E::OutputLength { .. }
            | E::OutOfRange { .. }
            | E::NotEvaluated
            | E::ModelRule { .. }
            | E::UnsupportedOutput { .. } => ErrorKind::Usage,
            E::Interrupted => ErrorKind::Interrupted,
            E::UnknownOutput { .. }
            | E::BadDelay { .. }
            | E::BadDuration { .. }
            | E::DurationTooShort { .. }
            | E::BadTransient { .. }
            | E::BadBand { .. }
            | E::BandMissesDynamics { .. }
            | E::SimulationTooLong { .. }
            | E::BadRuns { .. }
            | E::ProfileTracks { .. }
            | E::CoherenceOnOneTrack { .. }
            | E::CoherenceUncorrelated
            | E::NotADesignParameter { .. }
            | E::RepeatedParameter { .. }
            | E::MassNotPositiveDefinite
            | E::StiffnessSingular
            | E::Vehicle(_)
            | E::Road(_) => ErrorKind::Input,
        }
    }

    /// Whether the error is a numerical refusal ([`ErrorKind::Refusal`]).
    pub fn is_refusal(&self) -> bool {
        self.kind() == ErrorKind::Refusal
    }
}

/// An error estimate as printed: beyond 1e100 (the estimate saturates near the largest double)
/// no digit of the result stands, and the number says nothing more.
fn relative_error(estimate: f64) -> String {
    if estimate.is_finite() && estimate < 1e100 {
        format!("{estimate:.1e}")
    } else {
        ">1e100".into()
    }
}
