//! The vibration modes of a vehicle ([`modes`]): the eigenvalues $\lambda$ of the first-order
//! system $\dot x = Ax$, $A = \begin{bmatrix}0 & I\\ -M^{-1}K & -M^{-1}C\end{bmatrix}$, with their
//! shapes.
//!
//! A complex pair $\lambda, \bar\lambda$ is one oscillatory mode: natural frequency
//! $|\lambda|/2\pi$ \[Hz\], damping ratio $\zeta = -\mathrm{Re}\,\lambda/|\lambda|$ and damped
//! frequency $\mathrm{Im}\,\lambda/2\pi$ (the conventions of MATLAB's `damp`). A real $\lambda$
//! is an overdamped mode, listed apart ($\zeta = 1$ by the same convention, a time constant
//! $1/|\lambda|$). The shape $\phi$ is the displacement part of the eigenvector, from inverse
//! iteration on $A - \lambda I$, checked by the residual of $(\lambda^2M + \lambda C + K)\phi = 0$.
//! Each coordinate's share of the mode is its share of the kinetic energy,
//! $\mathrm{Re}(\bar\phi_i(M\phi)_i)/\phi^HM\phi$, which compares metres with radians through the
//! masses and inertias; the mode is named for the coordinate of the largest share
//! ([`ridehold_vehicle::statics::coordinate_motion`]), with the second where it holds over a
//! third (`heave + pitch`); two wheels sharing a mode are named by their relative phase (a left
//! and a right wheel: axle hop or tramp; a front and a rear wheel: wheel hop in phase or in
//! antiphase).

use nalgebra::{DMatrix, DVector};
use num_complex::Complex;
use ridehold_vehicle::statics::coordinate_motion;
use ridehold_vehicle::VehicleModel;

use crate::lyapunov::RealSchur;
use crate::{ResponseError, StateSpace};

/// A share of the kinetic energy above which a second coordinate is named with the first.
const SECOND_SHARE: f64 = 1.0 / 3.0;
/// $|\mathrm{Im}\,\lambda| \le$ this fraction of $|\lambda|$: a real eigenvalue (an
/// overdamped mode), rounding aside.
const REAL: f64 = 1e-9;
/// The largest relative residual of $(\lambda^2M + \lambda C + K)\phi$ accepted.
const RESIDUAL: f64 = 1e-8;

/// One coordinate's part in a mode.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeEntry {
    /// The model's coordinate (`z_s`, `theta`, ...).
    pub coordinate: &'static str,
    /// The amplitude relative to the coordinate of the largest energy share, in the
    /// coordinate's own unit (m or rad) per unit of that one.
    pub amplitude: f64,
    /// The phase relative to that coordinate \[deg\], in $(-180, 180]$.
    pub phase: f64,
    /// The share of the mode's kinetic energy, in $[0, 1]$.
    pub energy: f64,
}

/// One vibration mode (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Its name, from its dominant coordinates (`heave`, `front wheel hop`, ...).
    pub name: String,
    /// The natural frequency $|\lambda|/2\pi$ \[Hz\].
    pub frequency: f64,
    /// The damping ratio $-\mathrm{Re}\,\lambda/|\lambda|$ (1 for an overdamped mode).
    pub damping_ratio: f64,
    /// The damped frequency $\mathrm{Im}\,\lambda/2\pi$ \[Hz\] (0 for an overdamped mode).
    pub damped_frequency: f64,
    /// Whether $\lambda$ is real (an overdamped mode).
    pub overdamped: bool,
    /// The shape, one entry per coordinate in the model's order.
    pub shape: Vec<ShapeEntry>,
}

/// Every mode of `vehicle`, oscillatory ones first, each group by rising frequency.
///
/// ```
/// use ridehold_response::modes;
/// use ridehold_vehicle::thesis;
///
/// let car = thesis::table_5_2_road_holding()?;
/// let m = modes(&car)?;
/// let heave = m.iter().find(|m| m.name.starts_with("heave")).unwrap();
/// assert!(heave.frequency > 0.8 && heave.frequency < 1.6 && heave.damping_ratio < 1.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// [`StateSpace::new`]'s; [`ResponseError::SchurDidNotConverge`]; [`ResponseError::Inaccurate`]
/// when a shape's residual exceeds $10^{-8}$ relative.
pub fn modes<V: VehicleModel>(vehicle: &V) -> Result<Vec<Mode>, ResponseError> {
    let system = vehicle.system();
    let state = StateSpace::new(&system, &[])?;
    let n = system.dof();
    let mut found = Vec::new();
    for lambda in RealSchur::new(&state.a)?.eigenvalues() {
        let overdamped = lambda.im.abs() <= REAL * lambda.norm();
        if !overdamped && lambda.im < 0.0 {
            continue;
        }
        let lambda = if overdamped {
            Complex::new(lambda.re, 0.0)
        } else {
            lambda
        };
        let vector = eigenvector(&state.a, lambda)?;
        let phi = vector.rows(0, n).into_owned();
        check_residual(&system, lambda, &phi)?;
        let shape = shape(&system.mass, &system.coordinates, &phi);
        let two_pi = 2.0 * std::f64::consts::PI;
        found.push(Mode {
            name: mode_name(vehicle.model_name(), &shape),
            frequency: lambda.norm() / two_pi,
            damping_ratio: -lambda.re / lambda.norm(),
            damped_frequency: lambda.im.abs() / two_pi,
            overdamped,
            shape,
        });
    }
    found.sort_by(|a, b| {
        a.overdamped
            .cmp(&b.overdamped)
            .then(a.frequency.total_cmp(&b.frequency))
    });
    Ok(found)
}

/// The ratio of the pitch mode's natural frequency to the heave mode's (Olley's pitch/bounce
/// ratio), for a model with both among its oscillatory modes.
pub fn pitch_bounce_ratio(modes: &[Mode]) -> Option<f64> {
    let first = |name: &str| {
        modes
            .iter()
            .find(|m| !m.overdamped && m.name.split(" + ").next() == Some(name))
            .map(|m| m.frequency)
    };
    Some(first("pitch")? / first("heave")?)
}

/// The eigenvector of `a` for `lambda` by inverse iteration on $A - \mu I$, $\mu$ a shift of
/// $\lambda$ by $10^{-10}$ of $\|A\|$ (the exact eigenvalue would make the matrix singular).
fn eigenvector(
    a: &DMatrix<f64>,
    lambda: Complex<f64>,
) -> Result<DVector<Complex<f64>>, ResponseError> {
    let w = a.nrows();
    let scale = a.norm().max(lambda.norm()).max(f64::MIN_POSITIVE);
    let mu = lambda + Complex::new(1e-10 * scale, 1e-10 * scale);
    let mut m: DMatrix<Complex<f64>> = a.map(|v| Complex::new(v, 0.0));
    for k in 0..w {
        m[(k, k)] -= mu;
    }
    let lu = m.lu();
    let mut x = DVector::from_fn(w, |k, _| Complex::new(1.0 + 0.1 * k as f64, 0.0));
    for _ in 0..3 {
        x = lu.solve(&x).ok_or(ResponseError::Singular)?;
        let norm = x.norm();
        if !norm.is_finite() || norm == 0.0 {
            return Err(ResponseError::NotFinite {
                quantity: "a mode shape",
            });
        }
        x /= Complex::new(norm, 0.0);
    }
    Ok(x)
}

/// $\|(\lambda^2M + \lambda C + K)\phi\| \le$ [`RESIDUAL`]
/// $(|\lambda|^2\|M\| + |\lambda|\|C\| + \|K\|)\|\phi\|$, or the shape is refused.
fn check_residual(
    system: &ridehold_vehicle::MechanicalSystem,
    lambda: Complex<f64>,
    phi: &DVector<Complex<f64>>,
) -> Result<(), ResponseError> {
    let c = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
    let (m, d, k) = (c(&system.mass), c(&system.damping), c(&system.stiffness));
    let r = (&m * phi) * (lambda * lambda) + (&d * phi) * lambda + &k * phi;
    let l = lambda.norm();
    let bound = (l * l * system.mass.norm() + l * system.damping.norm() + system.stiffness.norm())
        * phi.norm();
    let estimate = r.norm() / bound;
    if estimate <= RESIDUAL {
        Ok(())
    } else {
        Err(ResponseError::Inaccurate {
            estimate,
            tolerance: RESIDUAL,
        })
    }
}

/// The shape of `phi`: energy shares, amplitudes and phases relative to the dominant coordinate.
fn shape(
    mass: &DMatrix<f64>,
    coordinates: &[&'static str],
    phi: &DVector<Complex<f64>>,
) -> Vec<ShapeEntry> {
    let m_phi = mass.map(|v| Complex::new(v, 0.0)) * phi;
    let energies: Vec<f64> = (0..phi.len())
        .map(|i| (phi[i].conj() * m_phi[i]).re)
        .collect();
    let total: f64 = energies.iter().sum();
    let dominant = (0..phi.len())
        .max_by(|&a, &b| energies[a].total_cmp(&energies[b]))
        .unwrap_or(0);
    let reference = phi[dominant];
    (0..phi.len())
        .map(|i| {
            let relative = phi[i] / reference;
            ShapeEntry {
                coordinate: coordinates[i],
                amplitude: relative.norm(),
                phase: relative.arg().to_degrees(),
                energy: (energies[i] / total).clamp(0.0, 1.0),
            }
        })
        .collect()
}

/// The mode's name from its shape (module docs).
fn mode_name(model: &str, shape: &[ShapeEntry]) -> String {
    let mut order: Vec<&ShapeEntry> = shape.iter().collect();
    order.sort_by(|a, b| b.energy.total_cmp(&a.energy));
    let first = coordinate_motion(model, order[0].coordinate);
    let Some(second) = order.get(1).filter(|s| s.energy > SECOND_SHARE) else {
        return first.to_string();
    };
    let other = coordinate_motion(model, second.coordinate);
    // two wheels of one model sharing a mode: named by their relative phase (to the dominant
    // coordinate), together or against each other
    let together = second.phase.abs() < 90.0;
    let pair = [first, other];
    if pair.contains(&"left wheel hop") && pair.contains(&"right wheel hop") {
        return if together { "axle hop" } else { "axle tramp" }.to_string();
    }
    if pair.contains(&"front wheel hop") && pair.contains(&"rear wheel hop") {
        return if together {
            "wheel hop, in phase"
        } else {
            "wheel hop, in antiphase"
        }
        .to_string();
    }
    format!("{first} + {other}")
}
