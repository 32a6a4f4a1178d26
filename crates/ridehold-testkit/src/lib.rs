//! # ridehold-testkit: what ridehold's tests share
//!
//! The relative error, composite Simpson quadrature (plain and on the
//! $\omega = \omega_s\tan\vartheta$ map of a half-line) and central differences, each defined once
//! with its error stated. A dev-dependency of the library crates; not published. It depends on
//! no ridehold crate, so the crates it tests do not depend on themselves through it (a road
//! is built with `RoadExcitation::from_class`).
//!
//! ```
//! use ridehold_testkit::{simpson, central_difference};
//! let i = simpson(|x| x * x, 0.0, 1.0, 100);
//! assert!((i - 1.0 / 3.0).abs() < 1e-15);
//! let d = central_difference(|x| x.exp(), 1.0);
//! assert!((d / 1f64.exp() - 1.0).abs() < 1e-9);
//! ```

/// $|a/b - 1|$.
pub fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// Composite Simpson's rule for $\int_a^b f$ on `panels` (even) panels: error
/// $-(b - a)h^4 f^{(4)}/180$ with $h = (b - a)/$`panels`.
///
/// # Panics
/// For an odd or zero number of panels.
pub fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    assert!(
        panels > 0 && panels.is_multiple_of(2),
        "Simpson needs an even number of panels"
    );
    let h = (b - a) / panels as f64;
    let mut s = f(a) + f(b);
    for i in 1..panels {
        s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// $\int_0^\infty g(\omega)\,d\omega$ by [`simpson`] in $\vartheta$ with
/// $\omega = \omega_s\tan\vartheta$, $d\omega = \omega_s\sec^2\vartheta\,d\vartheta$, which maps an
/// $\omega^{-2}$ tail to a finite integrand. The end point $\vartheta = \pi/2$ is taken just below
/// it (its limit), and $\omega = 0$ must contribute zero.
pub fn half_line_simpson(g: impl Fn(f64) -> f64, omega_s: f64, panels: usize) -> f64 {
    let h = std::f64::consts::FRAC_PI_2 / panels as f64;
    let end = (panels as f64 - 1e-6) * h;
    simpson(
        |th| {
            if th <= 0.0 {
                return 0.0;
            }
            let th = th.min(end);
            g(omega_s * th.tan()) * omega_s / th.cos().powi(2)
        },
        0.0,
        std::f64::consts::FRAC_PI_2,
        panels,
    )
}

/// $f'(x)$ by central differences with the relative step $h = 10^{-5}x$: truncation
/// $h^2f'''/6 \approx 10^{-10}$ relative, rounding $\varepsilon|f|/h \approx 10^{-11}$. At $x = 0$ (a
/// rate at its bound, such as an anti-roll bar of zero) the one-sided second-order difference
/// with the absolute step 0.1.
pub fn central_difference(f: impl Fn(f64) -> f64, x: f64) -> f64 {
    if x == 0.0 {
        let h = 0.1;
        return (-3.0 * f(0.0) + 4.0 * f(h) - f(2.0 * h)) / (2.0 * h);
    }
    let h = 1e-5 * x;
    (f(x + h) - f(x - h)) / (2.0 * h)
}

/// $x f'(x)$, the derivative with respect to $\ln x$, by central differences with the
/// relative step `h`: $(f(x(1 + h)) - f(x(1 - h)))/(2h)$.
pub fn log_derivative(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (f(x * (1.0 + h)) - f(x * (1.0 - h))) / (2.0 * h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadrature_and_differences_meet_their_error_bounds() {
        // int_0^inf w^2/(1 + w^2)^2 dw = pi/4 (zero at w = 0, a w^-2 tail)
        let i = half_line_simpson(|w| w * w / (1.0 + w * w).powi(2), 1.0, 2000);
        assert!(rel(i, std::f64::consts::FRAC_PI_4) < 1e-9, "{i}");
        assert!(rel(central_difference(|x| x.powi(3), 2.0), 12.0) < 1e-9);
        assert!(rel(central_difference(|x| x * x + x, 0.0), 1.0) < 1e-12);
        assert!(rel(log_derivative(|x| x * x, 3.0, 1e-6), 18.0) < 1e-9);
    }
}
