//! The static checks an engineer reads before any response ([`statics`]): each corner's sag,
//! tyre deflection and load, ride and wheel-hop frequencies, and the body's roll stiffness.
//!
//! Per corner $i$ (a wheel carrying the sprung mass $m_{s,i}$ of [`Corner`] on a spring $k_s$
//! and a tyre $k_t$, with the unsprung mass $m_u$), at $g$ = [`GRAVITY`]:
//!
//! - spring sag $m_{s,i}g/k_s$ \[m\] and tyre deflection $(m_{s,i} + m_u)g/k_t$ \[m\];
//! - ride frequency $f_r = \frac{1}{2\pi}\sqrt{k_r/m_{s,i}}$ with the ride rate
//!   $k_r = k_sk_t/(k_s + k_t)$, the spring and the tyre in series \[Hz\];
//! - wheel-hop frequency $f_w = \frac{1}{2\pi}\sqrt{(k_s + k_t)/m_u}$, the body held \[Hz\];
//! - the corner's damping ratio $\zeta = c_s/(2\sqrt{k_sm_{s,i}})$, its body mode's with the
//!   tyre rigid (the figure a damper is specified by; 0.2-0.4 on a road car).
//!
//! The roll stiffness is the stiffness matrix's entry on the roll coordinate, $K_{\phi\phi}$
//! \[N m/rad\]: the suspension's springs and bars with the wheels held. Its front share is the
//! part of $K_{\phi\phi}$ that the `front.` parameters carry: $K$ is linear in every spring and
//! bar rate, and only those connect the body, so $K_{\phi\phi} = \sum_p p\,\partial K_{\phi\phi}/\partial p$
//! over the design parameters. The model holds no centre-of-gravity height, so the roll
//! gradient is given per metre of roll arm $h$ (the height of the centre of gravity above the
//! roll axis): $\phi/(a_y/g) = m_sgh/K_{\phi\phi}$, in deg/g per metre.

use crate::{Corner, VehicleError, VehicleModel, GRAVITY};

/// The statics of one corner (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct CornerStatics {
    /// The corner: the prefix of its spring's name (`front`, `rear`), or `corner` for a model
    /// whose corners are all alike.
    pub corner: String,
    /// Spring sag $m_{s,i}g/k_s$ \[m\].
    pub spring_sag: f64,
    /// Tyre deflection $(m_{s,i} + m_u)g/k_t$ \[m\].
    pub tyre_deflection: f64,
    /// Static tyre load $(m_{s,i} + m_u)g$ \[N\].
    pub tyre_load: f64,
    /// Ride frequency $\sqrt{k_r/m_{s,i}}/2\pi$ \[Hz\].
    pub ride_frequency: f64,
    /// Wheel-hop frequency $\sqrt{(k_s + k_t)/m_u}/2\pi$ \[Hz\].
    pub wheel_hop_frequency: f64,
    /// Damping ratio $c_s/(2\sqrt{k_sm_{s,i}})$.
    pub damping_ratio: f64,
}

/// The body's roll stiffness (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct RollStatics {
    /// $K_{\phi\phi}$ \[N m/rad\], the wheels held.
    pub stiffness: f64,
    /// The share of $K_{\phi\phi}$ carried by the front axle's springs and bar (`None` for a
    /// model with one axle).
    pub front_share: Option<f64>,
    /// The roll gradient per metre of roll arm, $m_sg/K_{\phi\phi}$ in deg/g per m.
    pub gradient_per_metre: f64,
}

/// The static checks of a vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Statics {
    /// Every corner, in the order of [`VehicleModel::corners`].
    pub corners: Vec<CornerStatics>,
    /// The roll stiffness, for a model with a roll coordinate.
    pub roll: Option<RollStatics>,
}

/// The static checks of `vehicle` (module docs).
///
/// ```
/// use ridehold_vehicle::{statics::statics, thesis, GRAVITY};
///
/// let car = thesis::section_3_5(16e3, 1200.0)?;
/// let s = statics(&car)?;
/// // 250 kg on 16 kN/m
/// assert!((s.corners[0].spring_sag - 250.0 * GRAVITY / 16e3).abs() < 1e-15);
/// assert!(s.roll.is_none());
/// # Ok::<(), ridehold_vehicle::VehicleError>(())
/// ```
///
/// # Errors
/// The model's, reading a corner's spring.
pub fn statics<V: VehicleModel>(vehicle: &V) -> Result<Statics, VehicleError> {
    let corners = vehicle
        .corners()
        .iter()
        .map(|c| corner_statics(vehicle, c))
        .collect::<Result<_, _>>()?;
    Ok(Statics {
        corners,
        roll: roll_statics(vehicle)?,
    })
}

fn corner_statics<V: VehicleModel>(vehicle: &V, c: &Corner) -> Result<CornerStatics, VehicleError> {
    let ks = vehicle.parameter(c.spring)?;
    let cs = vehicle.parameter(c.damper)?;
    let kt = c.tyre_stiffness;
    let ride_rate = ks * kt / (ks + kt);
    let two_pi = 2.0 * std::f64::consts::PI;
    let corner = match c.spring.split_once('.') {
        Some((prefix, _)) => prefix.to_string(),
        None => "corner".to_string(),
    };
    Ok(CornerStatics {
        corner,
        spring_sag: c.sprung_mass * GRAVITY / ks,
        tyre_deflection: (c.sprung_mass + c.unsprung_mass) * GRAVITY / kt,
        tyre_load: (c.sprung_mass + c.unsprung_mass) * GRAVITY,
        ride_frequency: (ride_rate / c.sprung_mass).sqrt() / two_pi,
        wheel_hop_frequency: ((ks + kt) / c.unsprung_mass).sqrt() / two_pi,
        damping_ratio: cs / (2.0 * (ks * c.sprung_mass).sqrt()),
    })
}

/// The largest spring sag \[m\] below which a file is plausible.
pub const PLAUSIBLE_SAG: f64 = 0.5;
/// The range of corner damping ratios within which a file is plausible.
pub const PLAUSIBLE_DAMPING: (f64, f64) = (0.05, 2.0);

/// One line for each implausible value of a vehicle file (a spring sag over
/// [`PLAUSIBLE_SAG`], a corner damping ratio outside [`PLAUSIBLE_DAMPING`]): the likely typo of
/// a unit (a spring in kN/m, a damper in kN s/m), to warn about, not to refuse.
pub fn implausible(statics: &Statics) -> Vec<String> {
    let mut out = Vec::new();
    for c in &statics.corners {
        if c.spring_sag > PLAUSIBLE_SAG {
            out.push(format!(
                "{}: the spring sags {:.3} m under its static load (over {PLAUSIBLE_SAG} m): is the spring stiffness in N/m?",
                c.corner, c.spring_sag
            ));
            // the damping ratio of so soft a spring says nothing more
            continue;
        }
        let (low, high) = PLAUSIBLE_DAMPING;
        if !(low..=high).contains(&c.damping_ratio) {
            out.push(format!(
                "{}: the damping ratio is {:.3} (outside {low} to {high}): is the damping in N s/m?",
                c.corner, c.damping_ratio
            ));
        }
    }
    out
}

/// The index of the roll coordinate, if the model has one.
pub fn roll_coordinate<V: VehicleModel>(vehicle: &V) -> Option<usize> {
    let system = vehicle.system();
    system
        .coordinates
        .iter()
        .position(|c| coordinate_motion(vehicle.model_name(), c) == "roll")
}

fn roll_statics<V: VehicleModel>(vehicle: &V) -> Result<Option<RollStatics>, VehicleError> {
    let Some(r) = roll_coordinate(vehicle) else {
        return Ok(None);
    };
    let stiffness = vehicle.system().stiffness[(r, r)];
    let mut front = 0.0;
    let mut axles = false;
    for name in vehicle.design_parameters() {
        let (_, dk) = vehicle.sensitivity(name)?;
        if let Some(("front", _)) = name.split_once('.') {
            front += vehicle.parameter(name)? * dk[(r, r)];
        }
        axles |= name.starts_with("rear.");
    }
    let sprung_mass = vehicle.parameter("sprung_mass")?;
    Ok(Some(RollStatics {
        stiffness,
        front_share: axles.then_some(front / stiffness),
        gradient_per_metre: (sprung_mass * GRAVITY / stiffness).to_degrees(),
    }))
}

/// The motion a model's coordinate stands for, in words (`heave`, `pitch`, `roll`,
/// `front wheel hop`, `front axle tramp`, ...): the name of a mode that coordinate dominates.
/// An unknown coordinate is named by itself.
pub fn coordinate_motion(model: &str, coordinate: &'static str) -> &'static str {
    match (model, coordinate) {
        (_, "z_s" | "z") => "heave",
        ("half-car-roll", "theta") => "roll",
        (_, "theta") => "pitch",
        (_, "phi") => "roll",
        (_, "z_u") => "wheel hop",
        (_, "z_f") => "front wheel hop",
        (_, "z_r") => "rear wheel hop",
        (_, "z_ur") => "right wheel hop",
        (_, "z_ul") => "left wheel hop",
        (_, "z_front_mean") => "front axle hop",
        (_, "z_rear_mean") => "rear axle hop",
        (_, "z_front_half_difference") => "front axle tramp",
        (_, "z_rear_half_difference") => "rear axle tramp",
        (_, other) => other,
    }
}
