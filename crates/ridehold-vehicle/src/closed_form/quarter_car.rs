//! Quarter car closed forms, section 3.3-3.5.

use crate::QuarterCarParameters;

/// Comfort index $J_1 = \sqrt{q\,\dfrac{k_s^2(m_s+m_u) + c_s^2k_t}{2c_sm_s^2}}$ [m/s$^2$], Eq. (3.16).
pub fn comfort_index(p: &QuarterCarParameters, q: f64) -> f64 {
    let (ms, mu, kt, ks, cs) = unpack(p);
    (q * (ks * ks * (ms + mu) + cs * cs * kt) / (2.0 * cs * ms * ms)).sqrt()
}

/// Road-holding index, Eq. (3.17):
/// $J_2 = \sqrt{q\,\dfrac{(m_s+m_u)^2(k_s^2(m_s+m_u) + c_s^2k_t) + k_tm_sm_u(k_tm_s - 2k_s(m_s+m_u))}{2c_sm_s^2}}$ \[N\].
pub fn road_holding_index(p: &QuarterCarParameters, q: f64) -> f64 {
    let (ms, mu, kt, ks, cs) = unpack(p);
    let m = ms + mu;
    let num = m * m * (ks * ks * m + cs * cs * kt) + kt * ms * mu * (kt * ms - 2.0 * ks * m);
    (q * num / (2.0 * cs * ms * ms)).sqrt()
}

/// Suspension-deflection variance $\sigma^2_{z_s - z_u} = q\,\dfrac{m_s+m_u}{2c_s}$ \[m$^2$\] on a
/// white road velocity of intensity $q$ (beyond the thesis, which gives no working-space form).
///
/// Derived from the quarter car's Lyapunov equation in the state
/// $(z_s - z_u,\ z_u - r,\ \dot z_s,\ \dot z_u)$, and tested against the numerics. It depends
/// on the damper alone, not on the spring or the tyre. So a limit on the RMS travel bounds $c_s$
/// below, $c_s \ge q(m_s+m_u)/(2\sigma^2_{max})$, and leaves $J_1^2$ of Eq. (3.16) falling
/// as $k_s^2$: under any travel limit the comfort-optimal spring is still 0. Only a floor on the
/// spring itself makes comfort well posed, as chapter 5 does with $k = \pi^2m_s$ (Eq. 5.24).
pub fn suspension_deflection_variance(p: &QuarterCarParameters, q: f64) -> f64 {
    let (ms, mu, _, _, cs) = unpack(p);
    q * (ms + mu) / (2.0 * cs)
}

/// Comfort-optimal stiffness $k^*_{s,J_1} = 0$, Eq. (3.29): $J_1$ falls monotonically as
/// $k_s \to 0$, so it is not a design answer; the damping below is.
pub fn comfort_optimal_stiffness() -> f64 {
    0.0
}

/// Comfort-optimal damping for a given stiffness, $c^*_{s,J_1} = k_s\sqrt{(m_s+m_u)/k_t}$ \[N s/m\], Eq. (3.30).
pub fn comfort_optimal_damping(
    sprung_mass: f64,
    unsprung_mass: f64,
    tyre_stiffness: f64,
    spring_stiffness: f64,
) -> f64 {
    spring_stiffness * ((sprung_mass + unsprung_mass) / tyre_stiffness).sqrt()
}

/// Road-holding-optimal stiffness $k^*_{s,J_2} = k_tm_sm_u/(m_s+m_u)^2$ \[N/m\], Eq. (3.34).
pub fn road_holding_optimal_stiffness(
    sprung_mass: f64,
    unsprung_mass: f64,
    tyre_stiffness: f64,
) -> f64 {
    let m = sprung_mass + unsprung_mass;
    tyre_stiffness * sprung_mass * unsprung_mass / (m * m)
}

/// Road-holding-optimal damping $c^*_{s,J_2} = \sqrt{k_tm_s^3m_u/(m_s+m_u)^3}$ \[N s/m\], Eq. (3.35),
/// independent of the stiffness.
pub fn road_holding_optimal_damping(
    sprung_mass: f64,
    unsprung_mass: f64,
    tyre_stiffness: f64,
) -> f64 {
    let m = sprung_mass + unsprung_mass;
    (tyre_stiffness * sprung_mass.powi(3) * unsprung_mass / m.powi(3)).sqrt()
}

/// Stiffness giving the sprung mass a natural frequency $f$ \[Hz\] as a one-degree-of-freedom
/// oscillator, $k = (2\pi f)^2 m_s$; Eq. (5.24) is $f = 0.5$ Hz, $k = \pi^2 m_s$.
pub fn stiffness_for_frequency(sprung_mass: f64, frequency: f64) -> f64 {
    (2.0 * std::f64::consts::PI * frequency).powi(2) * sprung_mass
}

fn unpack(p: &QuarterCarParameters) -> (f64, f64, f64, f64, f64) {
    (
        p.sprung_mass,
        p.unsprung_mass,
        p.tyre_stiffness,
        p.spring_stiffness,
        p.damping,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn car(ks: f64, cs: f64) -> QuarterCarParameters {
        *crate::thesis::section_3_5(ks, cs).unwrap().parameters()
    }

    #[test]
    fn optima_are_stationary_points() {
        // Central differences of the closed forms vanish at the closed-form optima.
        let q = 1e-3;
        let k = road_holding_optimal_stiffness(250.0, 35.0, 150e3);
        let c = road_holding_optimal_damping(250.0, 35.0, 150e3);
        let h = 1e-4;
        let dk = (road_holding_index(&car(k * (1.0 + h), c), q)
            - road_holding_index(&car(k * (1.0 - h), c), q))
            / (2.0 * h);
        let dc = (road_holding_index(&car(k, c * (1.0 + h)), q)
            - road_holding_index(&car(k, c * (1.0 - h)), q))
            / (2.0 * h);
        let j = road_holding_index(&car(k, c), q);
        assert!(dk.abs() < 1e-7 * j && dc.abs() < 1e-7 * j);
        let ks = 16e3;
        let c1 = comfort_optimal_damping(250.0, 35.0, 150e3, ks);
        let d1 = (comfort_index(&car(ks, c1 * (1.0 + h)), q)
            - comfort_index(&car(ks, c1 * (1.0 - h)), q))
            / (2.0 * h);
        assert!(d1.abs() < 1e-7 * comfort_index(&car(ks, c1), q));
    }

    #[test]
    fn section_3_5_values() {
        // m_u 35 kg, m_s 250 kg, k_t 150 kN/m: k* = 16158.8 N/m, c* = 1882.4 N s/m (hand-computed).
        assert_relative_eq!(
            road_holding_optimal_stiffness(250.0, 35.0, 150e3),
            16158.8,
            max_relative = 1e-5
        );
        assert_relative_eq!(
            road_holding_optimal_damping(250.0, 35.0, 150e3),
            1882.43,
            max_relative = 1e-5
        );
        assert_relative_eq!(
            stiffness_for_frequency(300.0, 0.5),
            std::f64::consts::PI.powi(2) * 300.0,
            max_relative = 1e-15
        );
    }
}
