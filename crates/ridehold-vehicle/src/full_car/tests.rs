//! The full car's own tests: the model rules, the parameters, the geometry.

use super::*;
use approx::assert_relative_eq;

fn car() -> FullCar {
    FullCar::example()
}

/// The bundled rules, and every parameter round-trips by name.
#[test]
fn obeys_the_model_rules() {
    let c = car();
    crate::check_model(&c).unwrap();
    for name in NAMES {
        let v = c.parameter(name).unwrap();
        let moved = c.with_parameter(name, v * 1.5 + 0.1).unwrap();
        assert_relative_eq!(moved.parameter(name).unwrap(), v * 1.5 + 0.1);
    }
    assert!(matches!(
        c.with_parameter("front.anti_roll_bar_stiffness", -1.0),
        Err(VehicleError::Negative { ref field, .. }) if field == "front.anti_roll_bar_stiffness"
    ));
    assert!(c
        .with_parameter("rear.anti_roll_bar_stiffness", 0.0)
        .is_ok());
    assert!(matches!(
        c.with_parameter("head_left", f64::NAN),
        Err(VehicleError::NotFinite { ref field, .. }) if field == "head_left"
    ));
    assert!(c.with_parameter("head_ahead", -0.4).is_ok());
    assert!(matches!(
        c.parameter("middle.damping"),
        Err(VehicleError::UnknownParameter { .. })
    ));
}

/// The bundled example's derivations (its file's comments): corner loads m_s b/(2L) =
/// 349.8 kg and m_s a/(2L) = 225.2 kg; ride frequencies sqrt(k k_t/(k + k_t)/m)/(2 pi) of
/// 1.25 and 1.45 Hz and damping ratios c/(2 sqrt(k m)) of 0.30, to the rounding of the
/// file's rates (0.5 %); the roll stiffness at fixed wheels, K_phi,phi of the model's own
/// matrix, 1640 N m/deg with 67 % on the front axle.
#[test]
fn the_examples_derivations_hold() {
    let c = car();
    let corners = c.corners();
    assert!((corners[0].sprung_mass - 349.8).abs() < 0.05);
    assert!((corners[1].sprung_mass - 225.2).abs() < 0.05);
    let p = *c.parameters();
    for (corner, axle, f, zeta) in [
        (&corners[0], &p.front, 1.25, 0.30),
        (&corners[1], &p.rear, 1.45, 0.30),
    ] {
        let (k, kt, m) = (
            axle.spring_stiffness,
            axle.tyre_stiffness,
            corner.sprung_mass,
        );
        let ride = (k * kt / (k + kt) / m).sqrt() / (2.0 * std::f64::consts::PI);
        assert!((ride / f - 1.0).abs() < 5e-3, "ride frequency {ride}");
        let ratio = axle.damping / (2.0 * (k * m).sqrt());
        assert!((ratio / zeta - 1.0).abs() < 5e-3, "damping ratio {ratio}");
    }
    // roll with the wheels held: the phi-phi entry of K, and each axle's share of it
    let k = c.system().stiffness;
    let per_degree = k[(6, 6)] * std::f64::consts::PI / 180.0;
    assert!((per_degree - 1640.0).abs() < 5.0, "{per_degree} N m/deg");
    let t = p.front.half_track;
    let front =
        2.0 * p.front.spring_stiffness * t * t + 4.0 * p.front.anti_roll_bar_stiffness * t * t;
    let rear = 2.0 * p.rear.spring_stiffness * t * t + 4.0 * p.rear.anti_roll_bar_stiffness * t * t;
    assert_relative_eq!(front + rear, k[(6, 6)], max_relative = 1e-12);
    assert!((front / (front + rear) - 0.67).abs() < 0.005);
}

/// Gravity on the stiffness matrix: $Kq_0 = -g[m_{u,i}, m_s, 0, 0]$ compresses tyre $i$ by
/// $-z_{u,i,0}$, whose load $-k_tz_{u,i,0}$ is the lever rule's, and the loads sum to the
/// weight.
#[test]
fn static_wheel_loads_match_k() {
    let c = car().with_parameter("rear.half_track", 0.7).unwrap();
    let s = c.system();
    let p = c.parameters();
    // generalised gravity forces: sum over the wheels of -m_u g u_i, and -m_s g on z
    let mut weights = DVector::zeros(7);
    for i in 0..4 {
        weights -= FullCar::wheel_height(i) * (c.axle(i).unsprung_mass * crate::GRAVITY);
    }
    weights[2] = -p.sprung_mass * crate::GRAVITY;
    let q0 = s.stiffness.clone().lu().solve(&weights).unwrap();
    for (i, load) in c.static_wheel_loads().into_iter().enumerate() {
        assert_relative_eq!(
            load,
            -c.axle(i).tyre_stiffness * FullCar::wheel_height(i).dot(&q0),
            max_relative = 1e-12
        );
    }
    let total = p.sprung_mass + 2.0 * (p.front.unsprung_mass + p.rear.unsprung_mass);
    assert_relative_eq!(
        c.static_wheel_loads().iter().sum::<f64>(),
        total * crate::GRAVITY,
        max_relative = 1e-14
    );
}

/// The bar's energy: a unit front warp of the wheels ($z_{u,fl} = 1$, the rest 0, body
/// fixed) stores $\tfrac12(k_t + k + k_b)$, and lifting both front wheels together stores no
/// bar energy.
#[test]
fn anti_roll_bar_acts_on_the_deflection_difference() {
    let c = car();
    let p = *c.parameters();
    let k = c.system().stiffness;
    let e = |q: &DVector<f64>| 0.5 * (q.transpose() * &k * q)[(0, 0)];
    // z_fl = 1: mean 1/2, half difference 1/2
    let one = (unit(7, 0) + unit(7, 4)) * 0.5;
    assert_relative_eq!(
        e(&one),
        0.5 * (p.front.tyre_stiffness + p.front.spring_stiffness + p.front.anti_roll_bar_stiffness),
        max_relative = 1e-14
    );
    let both = unit(7, 0);
    assert_relative_eq!(
        e(&both),
        p.front.tyre_stiffness + p.front.spring_stiffness,
        max_relative = 1e-14
    );
}

/// Raising a whole track moves the car rigidly when the half tracks are equal (no tyre
/// load changes), and warps it when they are not.
#[test]
fn a_raised_track_warps_only_unequal_half_tracks() {
    for (rear_half_track, warps) in [(0.76, false), (0.70, true)] {
        let c = car()
            .with_parameter("front.half_track", 0.76)
            .unwrap()
            .with_parameter("rear.half_track", rear_half_track)
            .unwrap();
        let s = c.system();
        let left = DVector::from_vec(vec![1.0, 0.0, 1.0, 0.0]);
        let q = s
            .stiffness
            .clone()
            .lu()
            .solve(&(&s.road_input * &left))
            .unwrap();
        let load = c.axle(0).tyre_stiffness * (left[0] - FullCar::wheel_height(0).dot(&q));
        assert_eq!(load.abs() > 1e-6 * c.axle(0).tyre_stiffness, warps);
    }
}
