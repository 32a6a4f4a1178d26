//! Closed forms of the single-axle half car with anti-roll bar, section 4.4.
//!
//! Symbols: $m_s$ sprung mass, $I_x$ roll inertia, $m_u$ unsprung mass, $k_t$ tyre stiffness,
//! $a$ half track, $l$ head height, $k_s$, $c_s$ spring and damper per wheel, $k_r$ bar.
//! Covariance entries $P_{ij}$ refer to the thesis's state
//! $[\dot z_{ur}, \dot z_{ul}, \dot z_s, \dot\theta, \ddot z_{ur}, \ddot z_{ul}, \ddot z_s, \ddot\theta]$
//! (Eq. 4.3), numbered from 1.

use crate::RollHalfCarParameters;

struct S {
    ms: f64,
    ix: f64,
    mu: f64,
    kt: f64,
    a: f64,
    l: f64,
    ks: f64,
    cs: f64,
    kr: f64,
}

fn s(p: &RollHalfCarParameters) -> S {
    S {
        ms: p.sprung_mass,
        ix: p.roll_inertia,
        mu: p.unsprung_mass,
        kt: p.tyre_stiffness,
        a: p.half_track,
        l: p.head_height,
        ks: p.spring_stiffness,
        cs: p.damping,
        kr: p.anti_roll_bar_stiffness,
    }
}

/// $P_{77} = \sigma^2_{\ddot z_s} = q\,\dfrac{2c_s^2k_t + k_s^2(m_s+2m_u)}{2m_s^2c_s}$, section 4.4:
/// independent of the bar.
pub fn vertical_acceleration_variance(p: &RollHalfCarParameters, q: f64) -> f64 {
    let S {
        ms, mu, kt, ks, cs, ..
    } = s(p);
    q * (2.0 * cs * cs * kt + ks * ks * (ms + 2.0 * mu)) / (2.0 * ms * ms * cs)
}

/// $P_{88} = \sigma^2_{\ddot\theta} = q\,\dfrac{\tfrac12(k_s+2k_r)^2I_x + a^2(c_s^2k_t + m_u(k_s+2k_r)^2)}{I_x^2c_s}$, section 4.4.
pub fn roll_acceleration_variance(p: &RollHalfCarParameters, q: f64) -> f64 {
    let S {
        ix,
        mu,
        kt,
        a,
        ks,
        cs,
        kr,
        ..
    } = s(p);
    let k = ks + 2.0 * kr;
    q * (0.5 * k * k * ix + a * a * (cs * cs * kt + mu * k * k)) / (ix * ix * cs)
}

/// $P_{78} = 0$: vertical and roll accelerations are uncorrelated (section 4.4), which is what
/// makes Eq. (4.5) hold.
pub fn vertical_roll_covariance() -> f64 {
    0.0
}

/// $P_{57} = \mathrm{cov}(\ddot z_{ur}, \ddot z_s) = q\,\dfrac{2c_s^2k_t + k_s^2(m_s+2m_u) - k_sk_tm_s}{2c_sm_s^2}$, section 4.4.
pub fn wheel_vertical_covariance(p: &RollHalfCarParameters, q: f64) -> f64 {
    let S {
        ms, mu, kt, ks, cs, ..
    } = s(p);
    q * (2.0 * cs * cs * kt + ks * ks * (ms + 2.0 * mu) - ks * kt * ms) / (2.0 * cs * ms * ms)
}

/// $P_{58} = \mathrm{cov}(\ddot z_{ur}, \ddot\theta) = -q\,\dfrac{\tfrac12(k_s+2k_r)(k_s+2k_r-k_t)I_xa + a^3(c_s^2k_t + m_u(k_s+2k_r)^2)}{c_sI_x^2}$,
/// section 4.4 (and $P_{68} = -P_{58}$).
pub fn wheel_roll_covariance(p: &RollHalfCarParameters, q: f64) -> f64 {
    let S {
        ix,
        mu,
        kt,
        a,
        ks,
        cs,
        kr,
        ..
    } = s(p);
    let k = ks + 2.0 * kr;
    -q * (0.5 * k * (k - kt) * ix * a + a.powi(3) * (cs * cs * kt + mu * k * k)) / (cs * ix * ix)
}

/// Comfort index $J_1 = \sqrt{q\mathcal N_1/(2I_x^2c_sm_s^2)}$ [m/s$^2$], Eq. (4.24), with
/// $\mathcal N_1 = 2\big(2(k_r + k_s/2)^2I_x + a^2(c_s^2k_t + (k_s+2k_r)^2m_u)\big)l^2m_s^2 + I_x^2(2c_s^2k_t + k_s^2(m_s+2m_u))$.
pub fn comfort_index(p: &RollHalfCarParameters, q: f64) -> f64 {
    let S {
        ms,
        ix,
        mu,
        kt,
        a,
        l,
        ks,
        cs,
        kr,
    } = s(p);
    let n1 = 2.0
        * (2.0 * (kr + ks / 2.0).powi(2) * ix
            + a * a * (cs * cs * kt + (ks + 2.0 * kr).powi(2) * mu))
        * l
        * l
        * ms
        * ms
        + ix * ix * (2.0 * cs * cs * kt + ks * ks * (ms + 2.0 * mu));
    (q * n1 / (2.0 * ix * ix * cs * ms * ms)).sqrt()
}

/// Variance of one wheel's dynamic tyre load, $J_{2,r}^2 = J_{2,l}^2$ (Eqs. 4.20, 4.21), from
/// $\mathcal N_2$ of Eq. (4.25): $J_{2,r}^2 = q\mathcal N_2/(I_x^2c_sm_s^2a^2)$.
///
/// Eq. (4.25) prints $J_2 = \sqrt{q\mathcal N_2/(I_x^2c_sm_s^2a^2)}$ for the *sum* of the two
/// wheels; the numerics show that this is one wheel's RMS load, so $J_2$ is twice it
/// (errata E6).
pub fn tyre_load_variance(p: &RollHalfCarParameters, q: f64) -> f64 {
    let S {
        ms,
        ix,
        mu,
        kt,
        a,
        ks,
        cs,
        kr,
        ..
    } = s(p);
    let (a2, a4, a6) = (a * a, a.powi(4), a.powi(6));
    let c2 = cs * cs;
    let n2 = 0.125 * ix * ix * a2 * ks * ks * ms.powi(3)
        + (((4.0 * kr * ks + 4.0 * kr * kr + ks * ks) * mu.powi(3) + c2 * kt * mu * mu) * a6
            + ((1.5 * ks * ks + (6.0 * kr - kt) * ks + 6.0 * kr * kr - 2.0 * kr * kt) * mu * mu
                + c2 * kt * mu)
                * ix
                * a4
            + ((1.5 * ks * ks + (3.0 * kr - kt) * ks + 0.5 * kt * kt + 3.0 * kr * kr - kr * kt)
                * mu
                + 0.5 * c2 * kt)
                * ix
                * ix
                * a2
            + (0.5 * kr * ks + 0.125 * ks * ks + 0.5 * kr * kr) * ix.powi(3))
            * ms
            * ms
        + ((1.5 * ks * ks - ks * kt) * mu * mu + c2 * kt * mu) * ix * ix * a2 * ms
        + a2 * ix * ix * mu * mu * (c2 * kt + ks * ks * mu);
    q * n2 / (ix * ix * cs * ms * ms * a2)
}

/// Road-holding index $J_2 = J_{2,r} + J_{2,l} = 2\sqrt{q\mathcal N_2/(I_x^2c_sm_s^2a^2)}$ \[N\],
/// Eqs. (4.8), (4.25) corrected by the factor 2 (errata E6).
pub fn road_holding_index(p: &RollHalfCarParameters, q: f64) -> f64 {
    2.0 * tyre_load_variance(p, q).sqrt()
}

/// Comfort-optimal stiffness, Eq. (4.27):
/// $k^*_{s,J_1} = -\dfrac{2k_rl^2m_s^2(2a^2m_u + I_x)}{(m_s+2m_u)I_x^2 + l^2m_s^2I_x + 2a^2l^2m_s^2m_u} \le 0$.
pub fn comfort_optimal_stiffness(p: &RollHalfCarParameters) -> f64 {
    let S {
        ms,
        ix,
        mu,
        a,
        l,
        kr,
        ..
    } = s(p);
    -2.0 * kr * l * l * ms * ms * (2.0 * a * a * mu + ix)
        / ((ms + 2.0 * mu) * ix * ix + l * l * ms * ms * ix + 2.0 * a * a * l * l * ms * ms * mu)
}

/// Comfort-optimal damping for the given $k_s$ and $k_r$, Eq. (4.28):
/// $c^*_{s,J_1} = \dfrac{2\sqrt{k_t(a^2l^2m_s^2 + I_x^2)\big((a^2m_u + \tfrac12I_x)(k_r + \tfrac12k_s)^2l^2m_s^2 + I_x^2k_s^2(\tfrac{m_s}{8} + \tfrac{m_u}{4})\big)}}{k_t(a^2l^2m_s^2 + I_x^2)}$.
/// For $l = 0$ it is $k_s\sqrt{(m_s + 2m_u)/(2k_t)}$, Eq. (4.29): the QCM's (3.30) with $m_s/2$.
pub fn comfort_optimal_damping(p: &RollHalfCarParameters) -> f64 {
    let S {
        ms,
        ix,
        mu,
        kt,
        a,
        l,
        ks,
        kr,
        ..
    } = s(p);
    let d = a * a * l * l * ms * ms + ix * ix;
    let x = (a * a * mu + 0.5 * ix) * (kr + 0.5 * ks).powi(2) * l * l * ms * ms
        + ix * ix * ks * ks * (ms / 8.0 + mu / 4.0);
    2.0 * (kt * d * x).sqrt() / (kt * d)
}

/// Road-holding-optimal stiffness for the given bar, Eq. (4.31); negative above
/// [`critical_anti_roll_bar_stiffness`].
pub fn road_holding_optimal_stiffness(p: &RollHalfCarParameters) -> f64 {
    let S {
        ms,
        ix,
        mu,
        kt,
        a,
        kr,
        ..
    } = s(p);
    let (a2, a4, a6) = (a * a, a.powi(4), a.powi(6));
    let num = 4.0 * mu * mu * ix * ix * a2 * ms * kt
        - 2.0
            * (kr * ix.powi(3)
                - (2.0 * kt - 6.0 * kr) * mu * a2 * ix * ix
                - (2.0 * kt - 12.0 * kr) * mu * mu * a4 * ix
                + 8.0 * kr * mu.powi(3) * a6)
            * ms
            * ms;
    let den = ix * ix * a2 * ms.powi(3)
        + (8.0 * mu.powi(3) * a6
            + 12.0 * mu * mu * ix * a4
            + 12.0 * ix * ix * a2 * mu
            + ix.powi(3))
            * ms
            * ms
        + 12.0 * ix * ix * a2 * ms * mu * mu
        + 8.0 * ix * ix * a2 * mu.powi(3);
    num / den
}

/// Road-holding-optimal damping, Eq. (4.32): $c^*_{s,J_2} = m_sI_x\sqrt{\mathcal N_3/(k_t\mathcal D_1\mathcal D_2)}$,
/// independent of $k_s$.
pub fn road_holding_optimal_damping(p: &RollHalfCarParameters) -> f64 {
    let S {
        ms,
        ix,
        mu,
        kt,
        a,
        kr,
        ..
    } = s(p);
    let (a2, a4, a6) = (a * a, a.powi(4), a.powi(6));
    let (kr2, kt2) = (kr * kr, kt * kt);
    let n3 = -4.0 * ix * a4 * kr * kt * ms.powi(3) * mu * mu
        - 2.0 * ix * ix * a2 * kr * kt * ms.powi(3) * mu
        + 12.0 * ix.powi(3) * kr2 * ms * mu * mu
        + ix.powi(3) * kt2 * ms * ms * mu
        + 8.0 * a6 * kr2 * ms.powi(3) * mu.powi(3)
        + 48.0 * a6 * kr2 * ms * ms * mu.powi(4)
        + 96.0 * a6 * kr2 * ms * mu.powi(5)
        + 4.0 * a6 * kt2 * ms * ms * mu.powi(4)
        + 96.0 * ix * a4 * kr2 * mu.powi(5)
        + 48.0 * ix * ix * a2 * kr2 * mu.powi(4)
        + 4.0 * ix * ix * a2 * kt2 * mu.powi(4)
        + 6.0 * ix.powi(3) * kr2 * ms * ms * mu
        + 64.0 * a6 * kr2 * mu.powi(6)
        + ix.powi(3) * kr2 * ms.powi(3)
        + 8.0 * ix.powi(3) * kr2 * mu.powi(3)
        + 16.0 * a6 * kr * kt * ms * ms * mu.powi(4)
        + 32.0 * a6 * kr * kt * ms * mu.powi(5)
        + 12.0 * ix * a4 * kr2 * ms.powi(3) * mu * mu
        + 72.0 * ix * a4 * kr2 * ms * ms * mu.powi(3)
        + 144.0 * ix * a4 * kr2 * ms * mu.powi(4)
        - 32.0 * ix * a4 * kr * kt * mu.powi(5)
        + 4.0 * ix * a4 * kt2 * ms * ms * mu.powi(3)
        - 8.0 * ix * a4 * kt2 * ms * mu.powi(4)
        + 6.0 * ix * ix * a2 * kr2 * ms.powi(3) * mu
        + 36.0 * ix * ix * a2 * kr2 * ms * ms * mu * mu
        + 72.0 * ix * ix * a2 * kr2 * ms * mu.powi(3)
        - 16.0 * ix * ix * a2 * kr * kt * mu.powi(4)
        + ix * ix * a2 * kt2 * ms.powi(3) * mu
        + 8.0 * ix * ix * a2 * kt2 * ms * ms * mu * mu
        + 4.0 * ix * ix * a2 * kt2 * ms * mu.powi(3)
        + 2.0 * ix.powi(3) * kr * kt * ms * ms * mu
        + 4.0 * ix.powi(3) * kr * kt * ms * mu * mu;
    let d1 = ix.powi(3) * ms * ms
        + a2 * (ms.powi(3) + 12.0 * ms * ms * mu + 12.0 * mu * mu * ms + 8.0 * mu.powi(3))
            * ix
            * ix
        + 12.0 * ms * ms * mu * mu * a4 * ix
        + 8.0 * a6 * ms * ms * mu.powi(3);
    let d2 = 2.0 * ms * ms * mu * mu * a4
        + 2.0 * ms * ms * mu * ix * a2
        + ms * ms * ix * ix
        + 2.0 * mu * ix * ix * ms
        + 2.0 * ix * ix * mu * mu;
    ms * ix * (n3 / (kt * d1 * d2)).sqrt()
}

/// Critical anti-roll-bar stiffness, Eq. (4.33), at which $k^*_{s,J_2}$ of Eq. (4.31) reaches
/// zero: $k_{r,\text{crit}} = \dfrac{2((m_s+m_u)I_x + a^2m_sm_u)I_xm_uk_ta^2}{m_s(I_x + 2m_ua^2)^3}$ \[N/m\].
pub fn critical_anti_roll_bar_stiffness(p: &RollHalfCarParameters) -> f64 {
    let S {
        ms, ix, mu, kt, a, ..
    } = s(p);
    2.0 * ((ms + mu) * ix + a * a * ms * mu) * ix * mu * kt * a * a
        / (ms * (ix + 2.0 * mu * a * a).powi(3))
}
