use std::f64::consts::PI;

use crate::error::positive;
use crate::{Iso8608Class, RoadError};

/// Reference spatial frequency $n_0 = 0.1$ cycle/m (ISO 8608; thesis Eq. 2.5).
pub const REFERENCE_SPATIAL_FREQUENCY: f64 = 0.1;

/// Waviness $w = 2$ of the ISO 8608 displacement PSD (thesis Eq. 2.5): with it the road *slope*
/// has a flat spectrum, so the road velocity seen by a wheel is white noise (Eq. 2.7).
pub const WAVINESS: f64 = 2.0;

/// A random road: ISO 8608 displacement PSD with waviness 2, given by its level $G_d(n_0)$.
///
/// All densities are one-sided (defined for $n \ge 0$ and integrating to the variance).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Road {
    gd_n0: f64,
}

impl Road {
    /// The geometric-mean road of an ISO 8608 class (Table 2.1).
    pub fn from_class(class: Iso8608Class) -> Self {
        Road {
            gd_n0: class.gd_n0(),
        }
    }

    /// A road given by its own displacement PSD level $G_d(n_0)$ [m$^3$] at $n_0 = 0.1$ cycle/m.
    ///
    /// # Errors
    /// [`RoadError::NotPositive`] unless `gd_n0` is positive and finite.
    pub fn from_gd_n0(gd_n0: f64) -> Result<Self, RoadError> {
        Ok(Road {
            gd_n0: positive("gd_n0", gd_n0)?,
        })
    }

    /// Displacement PSD level $G_d(n_0)$ [m$^3$ = m$^2$/(cycle/m)].
    pub fn gd_n0(&self) -> f64 {
        self.gd_n0
    }

    /// The ISO 8608 class this road falls in, if any (above class H: `None`).
    pub fn class(&self) -> Option<Iso8608Class> {
        Iso8608Class::containing(self.gd_n0)
    }

    /// One-sided displacement PSD $G_d(n) = G_d(n_0)(n/n_0)^{-2}$ [m$^3$], Eq. (2.5), at spatial
    /// frequency `n` \[cycle/m\] (`n > 0`).
    pub fn displacement_psd(&self, n: f64) -> f64 {
        self.gd_n0 * (n / REFERENCE_SPATIAL_FREQUENCY).powf(-WAVINESS)
    }

    /// One-sided displacement PSD per angular spatial frequency, $G_d(\Omega) = G_d(n)/(2\pi)$
    /// with $\Omega = 2\pi n$ [m$^2$/(rad/m)], at `omega` [rad/m].
    pub fn displacement_psd_angular(&self, omega: f64) -> f64 {
        self.displacement_psd(omega / (2.0 * PI)) / (2.0 * PI)
    }

    /// Level of the angular displacement PSD at $\Omega_0 = 1$ rad/m, $G_d(\Omega_0) = 2\pi n_0^2 G_d(n_0)$
    /// [m$^3$/rad] (Table 2.1, column $G_{d0}$).
    pub fn gd_omega0(&self) -> f64 {
        self.displacement_psd_angular(1.0)
    }

    /// One-sided PSD of the road slope $dr/dx$ per cycle/m, $\hat G_{vv} = (2\pi n)^2 G_d(n)
    /// = (2\pi n_0)^2 G_d(n_0)$ \[m\]: flat for waviness 2 (Table 2.1, column $\hat G_{vv}$).
    pub fn slope_psd(&self) -> f64 {
        (2.0 * PI * REFERENCE_SPATIAL_FREQUENCY).powi(2) * self.gd_n0
    }

    /// One-sided PSD of the road slope per rad/m, $G_{vv} = \Omega^2 G_d(\Omega) = \hat G_{vv}/(2\pi)$
    /// [m/rad], Eq. (2.7) (Table 2.1, column $G_{vv}$).
    pub fn slope_psd_angular(&self) -> f64 {
        self.slope_psd() / (2.0 * PI)
    }

    /// One-sided PSD of the road *velocity* $\dot r(t)$ seen by a wheel at speed $V$, per Hz of
    /// temporal frequency: $G_{\dot r}(f) = V \hat G_{vv}$ [m$^2$ s$^{-2}$/Hz].
    ///
    /// # Errors
    /// [`RoadError::NotPositive`] unless `speed` is positive and finite.
    pub fn velocity_psd(&self, speed: f64) -> Result<f64, RoadError> {
        Ok(positive("speed", speed)? * self.slope_psd())
    }

    /// Intensity $q$ [m$^2$/s] of the white noise $\dot r(t)$, $\mathbb{E}\{\dot r(t)\dot r(t+\tau)\}
    /// = q\,\delta(\tau)$, for a wheel at speed $V$ \[m/s\]:
    ///
    /// $$ q = \tfrac12 G_{\dot r}(f) = \tfrac12 \hat G_{vv} V = \pi G_{vv} V = 2\pi^2 n_0^2 G_d(n_0) V. $$
    ///
    /// This is the $q$ of the Lyapunov equation $AP + PA^T + q\,bb^T = 0$ (Eqs. 3.10, 4.22, 5.16).
    /// The thesis prints $\pi G_{dd} V_x$ (3.10), $\pi G_{vv} V_x$ and $2\pi G_{vv} V_x$ (5.17):
    /// only $\pi G_{vv} V$ with the one-sided rad/m slope PSD is right (errata E1); a time-domain
    /// simulation confirms it.
    ///
    /// # Errors
    /// [`RoadError::NotPositive`] unless `speed` is positive and finite;
    /// [`RoadError::IntensityOverflow`] when $q$ exceeds the range of double precision.
    pub fn velocity_intensity(&self, speed: f64) -> Result<f64, RoadError> {
        let q = 0.5 * self.velocity_psd(speed)?;
        if q.is_finite() {
            Ok(q)
        } else {
            Err(RoadError::IntensityOverflow {
                gd_n0: self.gd_n0(),
                speed,
            })
        }
    }

    /// Variance of the road displacement in the band $[n_\min, n_\max]$ \[cycle/m\], Eq. (2.6):
    /// $\int G_d(n)\,dn = G_d(n_0) n_0^2 (1/n_\min - 1/n_\max)$ [m$^2$].
    ///
    /// # Errors
    /// [`RoadError::NotPositive`] for a non-positive end, [`RoadError::EmptyBand`] when
    /// `n_min >= n_max`.
    pub fn displacement_variance(&self, n_min: f64, n_max: f64) -> Result<f64, RoadError> {
        positive("n_min", n_min)?;
        positive("n_max", n_max)?;
        if n_min >= n_max {
            return Err(RoadError::EmptyBand {
                low: n_min,
                high: n_max,
            });
        }
        Ok(self.gd_n0 * REFERENCE_SPATIAL_FREQUENCY.powi(2) * (1.0 / n_min - 1.0 / n_max))
    }
}

/// The spatial band of ISO 8608's classification, $[0.011, 2.83]$ cycle/m, over which Table 2.1's
/// RMS displacements are taken.
pub const ISO_BAND: (f64, f64) = (0.011, 2.83);

/// $G_d(n) = G_d(n_0)\,\big(n_0^2/(n^2 + n_c^2)\big)^{w/2}$ with $n_0$ = 0.1 cycle/m: the waviness
/// $w$ (ISO 8608's; 2 is a white road velocity) and a low-frequency cut-off $n_c$
/// \[cycle/m\] (real roads flatten at long wavelengths). The road velocity's PSD is then the
/// white one times $\rho(n) = n^2n_0^{w-2}/(n^2 + n_c^2)^{w/2}$, $n = \omega/(2\pi V)$.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadShape {
    waviness: f64,
    cutoff: f64,
}

impl RoadShape {
    /// A shape of waviness `waviness` (in (1, 5)) and cut-off `cutoff` \[cycle/m\] (finite,
    /// $\ge 0$).
    ///
    /// # Errors
    /// [`RoadError::OutOfRange`] naming the field that is out of range.
    pub fn new(waviness: f64, cutoff: f64) -> Result<Self, RoadError> {
        if !(waviness.is_finite() && waviness > 1.0 && waviness < 5.0) {
            return Err(RoadError::OutOfRange {
                field: "waviness",
                range: "in (1, 5) (ISO 8608's w; 2 is a white road velocity)",
                value: waviness,
            });
        }
        if !(cutoff.is_finite() && cutoff >= 0.0) {
            return Err(RoadError::OutOfRange {
                field: "cutoff",
                range: "finite and >= 0 [cycle/m]",
                value: cutoff,
            });
        }
        Ok(RoadShape { waviness, cutoff })
    }

    /// The white road velocity: waviness 2, no cut-off (the thesis's road).
    pub fn white() -> Self {
        RoadShape {
            waviness: 2.0,
            cutoff: 0.0,
        }
    }

    /// Whether this is the white road velocity.
    pub fn is_white(&self) -> bool {
        self.is_rational() && self.cutoff == 0.0
    }

    /// Whether a finite shaping filter realises the spectrum: waviness exactly 2 (with or
    /// without a cut-off). Any other waviness is irrational in $\omega$.
    #[allow(clippy::float_cmp)] // the defining value, not a computed one
    pub fn is_rational(&self) -> bool {
        self.waviness == 2.0
    }

    /// The waviness $w$.
    pub fn waviness(&self) -> f64 {
        self.waviness
    }

    /// The cut-off $n_c$ \[cycle/m\].
    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }

    /// $\rho$ at angular frequency `omega` [rad/s] and speed `speed` \[m/s\].
    pub fn velocity_ratio(&self, omega: f64, speed: f64) -> f64 {
        let n = omega / (2.0 * std::f64::consts::PI * speed);
        let n0: f64 = 0.1;
        n * n * n0.powf(self.waviness - 2.0)
            / (n * n + self.cutoff * self.cutoff).powf(0.5 * self.waviness)
    }
}

impl Road {
    /// The displacement PSD of this road's level on a spectrum of shape `shape` [m$^3$]:
    /// $G_d(n) = G_d(n_0)\,\big(n_0^2/(n^2 + n_c^2)\big)^{w/2}$ (`n > 0` \[cycle/m\]); the
    /// white shape gives [`Road::displacement_psd`].
    pub fn shaped_displacement_psd(&self, n: f64, shape: RoadShape) -> f64 {
        if shape.is_white() {
            // the same rounding as the classes' own spectrum
            return self.displacement_psd(n);
        }
        let n0 = REFERENCE_SPATIAL_FREQUENCY;
        self.gd_n0() * (n0 * n0 / (n * n + shape.cutoff * shape.cutoff)).powf(0.5 * shape.waviness)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    use crate::thesis::TABLE_2_1;

    #[test]
    fn slope_psd_matches_table_2_1() {
        for (class, row) in Iso8608Class::ALL.into_iter().zip(TABLE_2_1) {
            let road = Road::from_class(class);
            // \hat G_vv is printed with 3 decimals in mm up to class E, 2 decimals after: the
            // tolerance is half a unit of the last printed digit.
            let half_unit = if class <= Iso8608Class::E {
                0.5e-3
            } else {
                0.5e-2
            };
            let computed = road.slope_psd() * 1e3;
            if class == Iso8608Class::G {
                // Errata E3: the table prints 25.84 for class G; (2 pi 0.1)^2 * 65536e-6 m
                // is 25.873 mm, so the entry should read 25.87.
                assert!((computed - 25.87).abs() <= half_unit);
                assert!((computed - row.4).abs() > half_unit);
            } else {
                assert!((computed - row.4).abs() <= half_unit, "{class}: {computed}");
            }
            // G_d0 in rad/m: ISO rounds 2*pi*n0^2*16e-6 = 1.0053e-6 to 1e-6 (errata E2): 0.6 %.
            assert_relative_eq!(road.gd_omega0(), row.1 * 1e-6, max_relative = 0.006);
            // G_vv = Omega_0^2 G_d0 [m/rad]: same rounding.
            assert_relative_eq!(road.slope_psd_angular(), row.2 * 1e-3, max_relative = 0.006);
        }
    }

    #[test]
    fn rms_matches_table_2_1_over_iso_band() {
        for (class, row) in Iso8608Class::ALL.into_iter().zip(TABLE_2_1) {
            let road = Road::from_class(class);
            let rms = road
                .displacement_variance(ISO_BAND.0, ISO_BAND.1)
                .unwrap()
                .sqrt();
            // Printed to 1-2 significant digits (3.8 mm -> "4", 244 mm -> "250"): 6 %.
            assert_relative_eq!(rms, row.0 * 1e-3, max_relative = 0.06);
        }
    }

    /// Variance of y' = -a y + r_dot computed two ways: from the intensity (q / 2a) and from a
    /// frequency-domain integral of the temporal velocity PSD built from the displacement PSD.
    fn filtered_variance_by_integral(road: &Road, speed: f64, a: f64) -> f64 {
        // G_rdot(f) = (2 pi f)^2 G_d(f/V) / V, one-sided in Hz; |H|^2 = 1/((2 pi f)^2 + a^2).
        // Substituting f = e^u, integrate with composite Simpson on a wide log grid; the
        // truncated tail above 1e10 Hz is below 1e-9 of the total for a <= 120 1/s.
        let (u0, u1, m) = ((1e-8f64).ln(), (1e10f64).ln(), 400_000usize);
        let g = |u: f64| {
            let f = u.exp();
            let w = 2.0 * PI * f;
            let psd = w * w * road.displacement_psd(f / speed) / speed;
            psd / (w * w + a * a) * f
        };
        ridehold_testkit::simpson(g, u0, u1, m)
    }

    #[test]
    fn intensity_matches_psd_integral() {
        let road = Road::from_class(Iso8608Class::C);
        for (speed, a) in [(25.0, 7.0), (3.0, 0.5), (60.0, 120.0)] {
            let q = road.velocity_intensity(speed).unwrap();
            let exact = q / (2.0 * a);
            let numeric = filtered_variance_by_integral(&road, speed, a);
            assert_relative_eq!(numeric, exact, max_relative = 1e-6);
        }
    }

    #[test]
    fn intensity_forms_agree() {
        let road = Road::from_gd_n0(123e-6).unwrap();
        let v = 17.0;
        let q = road.velocity_intensity(v).unwrap();
        assert_relative_eq!(q, PI * road.slope_psd_angular() * v, max_relative = 1e-14);
        assert_relative_eq!(q, 0.5 * road.slope_psd() * v, max_relative = 1e-14);
        assert_relative_eq!(q, 2.0 * PI * PI * 0.01 * 123e-6 * v, max_relative = 1e-14);
    }

    #[test]
    fn rejects_bad_values() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                Road::from_gd_n0(bad),
                Err(RoadError::NotPositive { field: "gd_n0", .. })
            ));
            let road = Road::from_class(Iso8608Class::A);
            assert!(matches!(
                road.velocity_intensity(bad),
                Err(RoadError::NotPositive { field: "speed", .. })
            ));
        }
        let road = Road::from_class(Iso8608Class::A);
        assert!(matches!(
            road.displacement_variance(2.0, 1.0),
            Err(RoadError::EmptyBand { .. })
        ));
    }

    proptest! {
        #[test]
        fn psd_scales_as_n_to_minus_two(gd in 1e-7f64..1e-2, n in 1e-3f64..10.0) {
            let road = Road::from_gd_n0(gd).unwrap();
            let ratio = road.displacement_psd(2.0 * n) / road.displacement_psd(n);
            prop_assert!((ratio - 0.25).abs() < 1e-12);
            // Slope PSD is flat: (2 pi n)^2 G_d(n) is the same at every n.
            let slope = (2.0 * PI * n).powi(2) * road.displacement_psd(n);
            prop_assert!((slope / road.slope_psd() - 1.0).abs() < 1e-12);
        }
    }
}
