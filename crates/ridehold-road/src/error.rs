use thiserror::Error;

/// Everything that can be wrong with a road description.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum RoadError {
    /// A quantity that must be a positive finite number is not.
    #[error("{field} must be a positive finite number, got {value}")]
    NotPositive {
        /// Name of the offending quantity, as a user would write it.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A quantity outside its range (ISO 8608's waviness in (1, 5), a cut-off >= 0).
    #[error("{field} must be {range}, got {value}")]
    OutOfRange {
        /// Name of the offending quantity, as a user would write it.
        field: &'static str,
        /// The range it must lie in, as a phrase: "in (1, 5)", "finite and >= 0".
        range: &'static str,
        /// The value given.
        value: f64,
    },
    /// A road class name that is not one of ISO 8608's A to H.
    #[error("unknown ISO 8608 road class {name:?}: expected one of A, B, C, D, E, F, G, H")]
    UnknownClass {
        /// The name given.
        name: String,
    },
    /// A profile longer than the synthesis limit ([`crate::MAX_SAMPLES`] samples on the FFT
    /// grid, about 200 MB of memory).
    #[error("a profile of {length} m at dx = {dx} m is {samples:.3e} samples, beyond the limit of {limit} samples ({:.4e} m at this spacing)", *limit as f64 * dx)]
    TooLong {
        /// Length asked for \[m\].
        length: f64,
        /// Spacing \[m\].
        dx: f64,
        /// Samples that would need, $L/\Delta x$.
        samples: f64,
        /// The limit.
        limit: usize,
    },
    /// A streamed road whose band reaches so far below the sampling rate that its kernel would
    /// exceed [`crate::MAX_SAMPLES`] taps ([`crate::RoadStream`]: $4/(n_\min\Delta x)$).
    #[error("a road band from n_min = {n_min} cycle/m at dx = {dx} m needs a kernel of {samples:.3e} samples, beyond the limit of {limit} (raise n_min or dx)")]
    KernelTooLong {
        /// Lower end of the band \[cycle/m\].
        n_min: f64,
        /// Spacing \[m\].
        dx: f64,
        /// Taps that would need.
        samples: f64,
        /// The limit.
        limit: usize,
    },
    /// A measured profile too short for the band: it must hold two Welch segments whose bins
    /// resolve the band's lowest third octave.
    #[error("a profile of {length:.2} m is too short for a band from {n_min} cycle/m: it needs at least {needed:.1} m at this spacing")]
    ProfileTooShort {
        /// The profile's length \[m\].
        length: f64,
        /// The length needed \[m\].
        needed: f64,
        /// The band's lower end \[cycle/m\].
        n_min: f64,
    },
    /// A profile height that is not a finite number.
    #[error("height {index} of the profile is not a finite number")]
    ProfileNotFinite {
        /// Its index, from 0.
        index: usize,
    },
    /// The white-noise intensity $q = 2\pi^2n_0^2G_d(n_0)V$ overflows double precision.
    #[error("the road velocity intensity 2 pi^2 n0^2 Gd(n0) V overflows: Gd(n0) = {gd_n0:e} m^3 at speed {speed:e} m/s is beyond the range of double precision")]
    IntensityOverflow {
        /// $G_d(n_0)$ [m$^3$].
        gd_n0: f64,
        /// $V$ \[m/s\].
        speed: f64,
    },
    /// A frequency band whose lower end is not below its upper end.
    #[error("frequency band [{low}, {high}] is empty: the lower end must be below the upper end")]
    EmptyBand {
        /// Lower end of the band \[cycle/m\].
        low: f64,
        /// Upper end of the band \[cycle/m\].
        high: f64,
    },
}

/// Checks that `value` is positive and finite.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, RoadError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(RoadError::NotPositive { field, value })
    }
}
