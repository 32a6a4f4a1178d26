//! # ridehold-road: ISO 8608 random roads (thesis chapter 2)
//!
//! The bottom layer of ridehold, beside `ridehold-vehicle`; it depends on no other ridehold crate.
//! It describes a road by its one-sided displacement power spectral density (PSD) in spatial
//! frequency $n$ \[cycle/m\], Eq. (2.5) with waviness $w = 2$,
//!
//! $$ G_d(n) = G_d(n_0) \left(\frac{n}{n_0}\right)^{-2}, \qquad n_0 = 0.1\ \text{cycle/m}, $$
//!
//! and turns it into what the covariance analysis needs: the intensity $q$ of the white noise
//! that the road *velocity* $\dot r(t)$ is for a wheel rolling at speed $V$,
//!
//! $$ \mathbb{E}\{\dot r(t)\,\dot r(t+\tau)\} = q\,\delta(\tau), \qquad
//!    q = 2\pi^2 n_0^2\, G_d(n_0)\, V = \pi\, G_{vv}\, V = \tfrac12 \hat G_{vv} V, $$
//!
//! where $G_{vv} = \Omega^2 G_d(\Omega)$ is the one-sided slope PSD per rad/m (Eq. 2.7) and
//! $\hat G_{vv} = (2\pi n)^2 G_d(n)$ the one-sided slope PSD per cycle/m. The derivation, and the
//! three ways the thesis writes $q$, are in `docs/errata.md` (E1).
//!
//! ```
//! use ridehold_road::{Iso8608Class, Road};
//!
//! let road = Road::from_class(Iso8608Class::C);
//! // Class C: G_d(n0) = 256e-6 m^3 (ISO 8608, Table 2.1).
//! assert!((road.gd_n0() - 256e-6).abs() < 1e-18);
//! // White-noise intensity of the road velocity at 25 m/s [m^2/s].
//! let q = road.velocity_intensity(25.0).unwrap();
//! assert!((q - 2.0 * std::f64::consts::PI.powi(2) * 0.01 * 256e-6 * 25.0).abs() < 1e-15);
//! ```

mod class;
mod coherence;
mod coherent_stream;
mod error;
mod fit;
mod spectrum;
mod stream;
mod synthesis;
pub mod thesis;
mod welch;

pub use class::Iso8608Class;
pub use coherence::Coherence;
pub use coherent_stream::CoherentStream;
pub use error::RoadError;
pub use fit::{
    fit_coherence, fit_cutoff, fit_profile, fit_segment, BandCoherence, BandPower, CutoffFit,
    Estimate, ProfileFit,
};
pub use spectrum::{Road, RoadShape, ISO_BAND, REFERENCE_SPATIAL_FREQUENCY, WAVINESS};
pub use stream::{RoadStream, KERNEL_WAVELENGTHS};
pub use synthesis::{synthesize, synthesize_shaped, RoadProfile, MAX_SAMPLES};
pub use welch::{welch_cross, welch_psd, welch_psd_detrended};
