//! The coherence of two parallel wheel tracks: how much of one track's road the other sees.
//!
//! Two tracks with displacement PSD $G_d(n)$ each have the cross-spectrum $G_d(n)\,\gamma(n)$;
//! $\gamma \in [0, 1]$ is real for parallel tracks of one stationary surface (the surface's
//! spectrum is even in the lateral frequency).
//!
//! **Isotropic** (Dodds and Robson, 1973): every wheel path is a profile of one isotropic random
//! surface of two-dimensional PSD $G_2(\kappa)$, $\kappa = \sqrt{n^2 + m^2}$. A profile's PSD
//! is the surface's integrated over the lateral frequency $m$, and two profiles a lateral
//! distance $B$ apart differ by the phase $e^{{\rm i}2\pi mB}$:
//!
//! $$ G_d(n) = \int_{-\infty}^\infty G_2\big(\sqrt{n^2 + m^2}\big)\,dm, \qquad
//!    G_d(n)\,\gamma(n, B) = \int_{-\infty}^\infty G_2\big(\sqrt{n^2 + m^2}\big)
//!    \cos(2\pi mB)\,dm. $$
//!
//! The ISO 8608 profile $G_d \propto (n^2 + n_c^2)^{-w/2}$ ([`crate::RoadShape`]) is the profile
//! of $G_2 \propto (\kappa^2 + n_c^2)^{-(w+1)/2}$, since
//! $\int (a^2 + m^2)^{-(\nu + 1/2)}dm \propto a^{-2\nu}$ with $\nu = w/2$, $a^2 = n^2 + n_c^2$; and
//! $\int_0^\infty \cos(bm)(a^2 + m^2)^{-(\nu+1/2)}dm = \frac{\sqrt\pi}{\Gamma(\nu + 1/2)}
//! \left(\frac{b}{2a}\right)^\nu K_\nu(ab)$ (Gradshteyn and Ryzhik 3.771.2) divided by its value
//! at $b = 0$ gives, with $x = 2\pi B\sqrt{n^2 + n_c^2}$,
//!
//! $$ \gamma(n, B) = \frac{2^{1-\nu}}{\Gamma(\nu)}\,x^\nu K_\nu(x) \quad
//!    (w = 2:\ \gamma = xK_1(x)). $$
//!
//! The tests check it against the two integrals above, done by quadrature.
//!
//! **Rational**: $\gamma(n) = 1/(1 + (n/n_c)^2)$ with a corner $n_c$, whatever the separation.
//! The sum and the difference of the two tracks are then independent with the spectra
//! $G_d(1 \pm \gamma)/2$, each a first-order filter of the white road velocity.

use serde::{Deserialize, Serialize};

use crate::{RoadError, RoadShape};

/// Beyond this $x$, $x^\nu K_\nu(x) < 10^{-40}$ for every waviness up to 5: $\gamma = 0$.
const NEGLIGIBLE_ARGUMENT: f64 = 100.0;

/// How the road under two parallel wheel tracks is related (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "model", rename_all = "kebab-case")]
pub enum Coherence {
    /// Every track is its own independent road, $\gamma = 0$ (the thesis's assumption).
    #[default]
    Independent,
    /// One isotropic surface: $\gamma(n, B)$ of the tracks' separation $B$ (Dodds and Robson).
    Isotropic,
    /// $\gamma = 1/(1 + (n/n_c)^2)$ between the two tracks, with the corner $n_c$.
    Rational {
        /// The corner $n_c$ \[cycle/m\], where $\gamma = 1/2$.
        corner: f64,
    },
}

impl Coherence {
    /// The rational coherence of corner `corner` \[cycle/m\].
    ///
    /// # Errors
    /// [`RoadError::NotPositive`] (`coherence_corner`) unless `corner` is positive and finite.
    pub fn rational(corner: f64) -> Result<Self, RoadError> {
        if !(corner.is_finite() && corner > 0.0) {
            return Err(RoadError::NotPositive {
                field: "coherence_corner",
                value: corner,
            });
        }
        Ok(Coherence::Rational { corner })
    }

    /// The model's name as the vehicle file writes it: `independent`, `isotropic`, `rational`.
    pub fn name(&self) -> &'static str {
        match self {
            Coherence::Independent => "independent",
            Coherence::Isotropic => "isotropic",
            Coherence::Rational { .. } => "rational",
        }
    }

    /// Whether the tracks are independent.
    pub fn is_independent(&self) -> bool {
        matches!(self, Coherence::Independent)
    }

    /// $\gamma(n, B)$ between two tracks `separation` $B$ \[m\] apart at spatial frequency `n`
    /// \[cycle/m\], on a road of shape `shape` (its waviness and cut-off, for the isotropic
    /// surface). Tracks at $B = 0$ are one track: $\gamma = 1$.
    pub fn value(&self, n: f64, separation: f64, shape: RoadShape) -> f64 {
        self.value_and_complement(n, separation, shape).0
    }

    /// $(\gamma,\ 1 - \gamma)$, the complement to full accuracy where $\gamma$ is close to 1
    /// (a warp between two close tracks is made of it).
    pub fn value_and_complement(&self, n: f64, separation: f64, shape: RoadShape) -> (f64, f64) {
        if separation == 0.0 {
            return (1.0, 0.0);
        }
        match *self {
            Coherence::Independent => (0.0, 1.0),
            Coherence::Isotropic => isotropic(n, separation, shape),
            Coherence::Rational { corner } => {
                let s = (n / corner).powi(2);
                (1.0 / (1.0 + s), s / (1.0 + s))
            }
        }
    }
}

/// $(\gamma, 1 - \gamma)$ of the isotropic surface (module docs), $K_\nu$ by Temme's method
/// ([`puruspe::besselik`], about $10^{-15}$ relative): the complement is good to about
/// $10^{-15}$ absolute, which is what a warp between two close tracks needs (its spectrum is
/// $(1 - \gamma)\,G_d$ with $G_d \propto n^{-w}$ and the error's share of the integral is
/// that of the lowest frequencies).
fn isotropic(n: f64, separation: f64, shape: RoadShape) -> (f64, f64) {
    let nu = 0.5 * shape.waviness();
    let x = 2.0 * std::f64::consts::PI * separation.abs() * n.hypot(shape.cutoff());
    if x == 0.0 {
        return (1.0, 0.0);
    }
    if x > NEGLIGIBLE_ARGUMENT {
        return (0.0, 1.0);
    }
    let (_, k, _, _) = puruspe::besselik(nu, x);
    let g = (2f64.powf(1.0 - nu) / puruspe::gamma(nu) * x.powf(nu) * k).clamp(0.0, 1.0);
    (g, 1.0 - g)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// $\int_0^\infty f$ of a smooth integrand decaying at least as $m^{-2}$, by the
    /// trapezoidal rule on $m = \sinh(u)$ (double-exponential convergence).
    fn integral(f: impl Fn(f64) -> f64) -> f64 {
        let h = 1e-3;
        let mut sum = 0.5 * f(0.0);
        let mut k = 1;
        loop {
            let u = k as f64 * h;
            let m = u.sinh();
            let term = f(m) * u.cosh();
            sum += term;
            if u > 30.0 || (term.abs() < 1e-18 * sum.abs() && k > 100) {
                break;
            }
            k += 1;
        }
        sum * h
    }

    /// $\gamma$ as the ratio of the cross- and auto-spectrum integrals of the surface's PSD
    /// (module docs), by quadrature: the derivation's independent check.
    fn surface_coherence(n: f64, separation: f64, shape: RoadShape) -> f64 {
        let a2 = n * n + shape.cutoff().powi(2);
        let g2 = |m: f64| (a2 + m * m).powf(-(shape.waviness() + 1.0) / 2.0);
        let cross = integral(|m| g2(m) * (2.0 * std::f64::consts::PI * m * separation).cos());
        cross / integral(g2)
    }

    #[test]
    fn isotropic_coherence_is_the_surface_integral() {
        // the closed form against the two integrals of the surface spectrum; the quadrature's
        // cosine is resolved by h = 1e-3 up to m = 30 / (2 pi B) at these separations
        for (w, nc) in [(2.0, 0.0), (2.0, 0.01), (2.5, 0.0), (3.0, 0.02), (1.5, 0.0)] {
            let shape = RoadShape::new(w, nc).unwrap();
            for n in [0.005, 0.05, 0.2, 1.0] {
                for b in [0.05, 1.5] {
                    let closed = Coherence::Isotropic.value(n, b, shape);
                    let direct = surface_coherence(n, b, shape);
                    assert!(
                        (closed - direct).abs() < 2e-6,
                        "w {w} nc {nc} n {n} B {b}: {closed} against {direct}"
                    );
                }
            }
        }
    }

    #[test]
    fn waviness_two_is_x_k1() {
        // x K_1(x) at x = 1 and 2: 0.601907230197235 and 0.279731763633045 (K_1(1) =
        // 0.6019072301972346, K_1(2) = 0.1398658818165224, Abramowitz and Stegun Table 9.8)
        let shape = RoadShape::white();
        let n_of = |x: f64| x / (2.0 * std::f64::consts::PI * 1.0);
        assert_relative_eq!(
            Coherence::Isotropic.value(n_of(1.0), 1.0, shape),
            0.601_907_230_197_234_6,
            max_relative = 1e-13
        );
        assert_relative_eq!(
            Coherence::Isotropic.value(n_of(2.0), 1.0, shape),
            2.0 * 0.139_865_881_816_522_4,
            max_relative = 1e-13
        );
    }

    #[test]
    fn complement_near_zero_is_the_series() {
        // w = 2, x -> 0: 1 - x K_1(x) = (x^2/2)(ln(2/x) + 1/2 - gamma_E) + O(x^4 ln x)
        // (Abramowitz and Stegun 9.6.11); at x = 1e-3 the next order is 1e-6 of it and the
        // rounding of 1 - gamma 1e-15 / 3.8e-6
        let x: f64 = 1e-3;
        let euler = 0.577_215_664_901_532_9;
        let leading = 0.5 * x * x * ((2.0 / x).ln() + 0.5 - euler);
        let (g, d) = Coherence::Isotropic.value_and_complement(
            x / (2.0 * std::f64::consts::PI),
            1.0,
            RoadShape::white(),
        );
        assert_relative_eq!(d, leading, max_relative = 1e-5);
        assert!((g + d - 1.0).abs() <= f64::EPSILON);
    }

    #[test]
    fn rational_sum_and_difference() {
        let c = Coherence::rational(0.05).unwrap();
        let (g, d) = c.value_and_complement(0.05, 1.5, RoadShape::white());
        assert_relative_eq!(g, 0.5, max_relative = 1e-15);
        assert_relative_eq!(d, 0.5, max_relative = 1e-15);
        assert_relative_eq!(c.value(0.5, 0.3, RoadShape::white()), 1.0 / 101.0);
        assert!(Coherence::rational(0.0).is_err() && Coherence::rational(f64::NAN).is_err());
        assert!(
            Coherence::Independent
                .value(0.1, 1.0, RoadShape::white())
                .abs()
                < f64::MIN_POSITIVE
        );
    }

    #[test]
    fn coherence_is_one_at_zero_and_decays() {
        let shape = RoadShape::new(2.0, 0.01).unwrap();
        let mut last = 1.0;
        for k in 0..60 {
            let n = 1e-4 * 1.3f64.powi(k);
            let g = Coherence::Isotropic.value(n, 1.5, shape);
            assert!(g <= last && g >= 0.0, "n {n}: {g} after {last}");
            last = g;
        }
        assert!(last < 1e-30);
    }
}
