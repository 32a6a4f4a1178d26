//! The full car beyond the thesis (issue 11): the full car against the half cars built from
//! it, the front/rear roll-stiffness map of its two bars, and its optima against speed.

use anyhow::{Context, Result};
use ridehold_optim::studies::{speed_sweep, SweepPoint};
use ridehold_optim::{optimise, Options};
use ridehold_response::{evaluate, Correlation, Evaluator, Index, RideResponse};
use ridehold_vehicle::{
    AxleParameters, FullCar, PitchHalfCar, PitchHalfCarParameters, RollHalfCar,
    RollHalfCarParameters, VehicleModel,
};

use crate::heat_map::{heat_map, linspace, MapStyle};
use crate::plot::FigureFiles;
use crate::plot::{chart, Line};
use crate::vehicles::class_b;
use crate::Artifact;

/// Speeds of the comparison and of the optimum sweep \[m/s\].
const SPEEDS: [f64; 8] = [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0];
/// Grid of each bar rate in the roll-stiffness map.
const BAR_POINTS: usize = 41;
/// The largest bar rate of the map \[N/m\].
const BAR_MAX: f64 = 40e3;

/// The half cars an engineer would build from the full car: the pitch half car of one side
/// (half the body's mass and pitch inertia, one wheel's values per axle), and a roll half car
/// per axle carrying that axle's share of the body (lever rule) and of its roll inertia.
pub(crate) fn half_cars(car: &FullCar) -> Result<(PitchHalfCar, RollHalfCar, RollHalfCar)> {
    let p = car.parameters();
    let l = car.wheelbase();
    let axle = |a: &ridehold_vehicle::FullCarAxle| AxleParameters {
        unsprung_mass: a.unsprung_mass,
        tyre_stiffness: a.tyre_stiffness,
        spring_stiffness: a.spring_stiffness,
        damping: a.damping,
    };
    let pitch = PitchHalfCar::new(PitchHalfCarParameters {
        sprung_mass: p.sprung_mass / 2.0,
        pitch_inertia: p.pitch_inertia / 2.0,
        cg_to_front_axle: p.cg_to_front_axle,
        cg_to_rear_axle: p.cg_to_rear_axle,
        head_height: p.head_height,
        // the thesis's comfort point, above the centre of gravity (the comparison's)
        head_ahead: 0.0,
        front: axle(&p.front),
        rear: axle(&p.rear),
    })?;
    let roll = |a: &ridehold_vehicle::FullCarAxle, share: f64| {
        RollHalfCar::new(RollHalfCarParameters {
            sprung_mass: p.sprung_mass * share,
            roll_inertia: p.roll_inertia * share,
            unsprung_mass: a.unsprung_mass,
            tyre_stiffness: a.tyre_stiffness,
            half_track: a.half_track,
            head_height: p.head_height,
            spring_stiffness: a.spring_stiffness,
            damping: a.damping,
            anti_roll_bar_stiffness: a.anti_roll_bar_stiffness,
        })
    };
    Ok((
        pitch,
        roll(&p.front, p.cg_to_rear_axle / l)?,
        roll(&p.rear, p.cg_to_front_axle / l)?,
    ))
}

/// The full car's response with the head moved to the centre of gravity (the half cars'
/// comfort point).
fn at_centre(car: &FullCar) -> Result<FullCar> {
    Ok(car
        .with_parameter("head_ahead", 0.0)?
        .with_parameter("head_left", 0.0)?)
}

/// One speed of the comparison: the full car (head at the centre of gravity) and the
/// half-car estimates of the same quantities.
struct Comparison {
    speed: f64,
    full: RideResponse,
    /// $2J_{2,\text{pitch}}$ (both sides).
    j2_pitch: f64,
    /// $J_{2,\text{roll,front}} + J_{2,\text{roll,rear}}$.
    j2_roll: f64,
    /// The pitch car's vertical and fore-aft head accelerations.
    pitch: RideResponse,
    /// The roll cars' lateral head accelerations.
    lateral_front: f64,
    lateral_rear: f64,
}

fn compare(car: &FullCar) -> Result<Vec<Comparison>> {
    let centre = at_centre(car)?;
    let (pitch, front, rear) = half_cars(car)?;
    SPEEDS
        .iter()
        .map(|&v| {
            let delayed = class_b(v, Correlation::Delayed)?;
            let independent = class_b(v, Correlation::Uncorrelated)?;
            let full = evaluate(&centre, &delayed)?;
            let p = evaluate(&pitch, &delayed)?;
            let (f, r) = (
                evaluate(&front, &independent)?,
                evaluate(&rear, &independent)?,
            );
            Ok(Comparison {
                speed: v,
                full,
                j2_pitch: 2.0 * p.j2,
                j2_roll: f.j2 + r.j2,
                pitch: p,
                lateral_front: f.lateral_acceleration_rms,
                lateral_rear: r.lateral_acceleration_rms,
            })
        })
        .collect()
}

/// The figures, their CSVs and the section of `beyond-thesis.md` (returned as markdown).
pub fn all() -> Result<(Vec<Artifact>, String)> {
    let car = FullCar::example();
    let mut artifacts = Vec::new();

    // 1. the full car against its half cars
    let rows = compare(&car).context("while comparing the full car with its half cars")?;
    let ratio = |f: &dyn Fn(&Comparison) -> (f64, f64)| -> Vec<(f64, f64)> {
        rows.iter()
            .map(|c| {
                let (est, full) = f(c);
                (c.speed, est / full)
            })
            .collect()
    };
    let lines = [
        (
            "J2: pitch half car, both sides",
            ratio(&|c| (c.j2_pitch, c.full.j2)),
            false,
        ),
        (
            "J2: roll half cars, front + rear",
            ratio(&|c| (c.j2_roll, c.full.j2)),
            true,
        ),
        (
            "vertical acceleration: pitch half car",
            ratio(&|c| {
                (
                    c.pitch.vertical_acceleration_rms,
                    c.full.vertical_acceleration_rms,
                )
            }),
            false,
        ),
        (
            "fore-aft h theta'': pitch half car",
            ratio(&|c| {
                (
                    c.pitch.fore_aft_acceleration_rms,
                    c.full.fore_aft_acceleration_rms,
                )
            }),
            true,
        ),
        (
            "lateral h phi'': front roll half car",
            ratio(&|c| (c.lateral_front, c.full.lateral_acceleration_rms)),
            false,
        ),
    ];
    let fig = chart(
        "Full car (class B, delayed) against the half cars built from it",
        "speed V [m/s]",
        "half-car value / full-car value",
        &lines
            .iter()
            .map(|(label, points, dashed)| Line {
                label: label.to_string(),
                points: points.clone(),
                dashed: *dashed,
            })
            .collect::<Vec<_>>(),
        &[],
        false,
        false,
    )?;
    artifacts.extend(fig.artifacts("fig-full-car-vs-half-cars.svg"));
    let mut csv = String::from(
        "speed,full_j1_at_cg,full_j2,full_vertical,full_fore_aft,full_lateral,pitch_2x_j2,roll_front_plus_rear_j2,pitch_vertical,pitch_fore_aft,roll_front_lateral,roll_rear_lateral\n",
    );
    for c in &rows {
        csv += &format!(
            "{},{:.9},{:.6},{:.9},{:.9},{:.9},{:.6},{:.6},{:.9},{:.9},{:.9},{:.9}\n",
            c.speed,
            c.full.j1,
            c.full.j2,
            c.full.vertical_acceleration_rms,
            c.full.fore_aft_acceleration_rms,
            c.full.lateral_acceleration_rms,
            c.j2_pitch,
            c.j2_roll,
            c.pitch.vertical_acceleration_rms,
            c.pitch.fore_aft_acceleration_rms,
            c.lateral_front,
            c.lateral_rear
        );
    }
    artifacts.push(Artifact {
        name: "full-car-vs-half-cars.csv".into(),
        contents: csv.into(),
    });
    let at25 = rows
        .iter()
        .find(|c| (c.speed - 25.0).abs() < 1e-9)
        .context("the comparison includes 25 m/s")?;
    let pct = |est: f64, full: f64| 100.0 * (est / full - 1.0);
    let spread = |f: &dyn Fn(&Comparison) -> f64| {
        let v: Vec<f64> = rows.iter().map(f).collect();
        (
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let (j2p_lo, j2p_hi) = spread(&|c| pct(c.j2_pitch, c.full.j2));
    let (j2r_lo, j2r_hi) = spread(&|c| pct(c.j2_roll, c.full.j2));
    let driver = evaluate(&car, &class_b(25.0, Correlation::Delayed)?)?;

    // 2. the two bars: J1 and J2 over the front and rear bar rates
    let road = class_b(25.0, Correlation::Delayed)?;
    let bars = linspace(0.0, BAR_MAX, BAR_POINTS);
    let names = [
        "front.anti_roll_bar_stiffness",
        "rear.anti_roll_bar_stiffness",
    ];
    let mut ev = Evaluator::new(&car, &road, &names)?;
    let (mut j1s, mut j2s) = (Vec::new(), Vec::new());
    for &kr in &bars {
        for &kf in &bars {
            let r = ev.evaluate(&[kf, kr])?;
            j1s.push(r.j1);
            j2s.push(r.j2);
        }
    }
    let t = car.parameters().front.half_track;
    let spring_roll = |a: &ridehold_vehicle::FullCarAxle| 2.0 * a.spring_stiffness * t * t;
    let p = car.parameters();
    let mut map_notes = Vec::new();
    for (index, values, file, what) in [
        (Index::RoadHolding, &j2s, "fig-full-car-bars-j2.svg", "J2"),
        (Index::Comfort, &j1s, "fig-full-car-bars-j1.svg", "J1"),
    ] {
        let mut opts = Options::new(index);
        opts.vary = Some(names.iter().map(|s| s.to_string()).collect());
        let best = optimise(&car, &road, &opts)
            .with_context(|| format!("while optimising the bars for {what}"))?;
        let (bf, br) = (best.parameters[0].1, best.parameters[1].1);
        let inside = |v: f64| (0.0..=BAR_MAX).contains(&v);
        let fig = heat_map(
            &format!("Full car, class B at 25 m/s: {what} / {what}_min over the two bars"),
            "front bar k_b,f [kN/m]",
            "rear bar k_b,r [kN/m]",
            &bars.iter().map(|v| v / 1e3).collect::<Vec<_>>(),
            &bars.iter().map(|v| v / 1e3).collect::<Vec<_>>(),
            values,
            (inside(bf) && inside(br)).then_some((bf / 1e3, br / 1e3)),
            Some((
                p.front.anti_roll_bar_stiffness / 1e3,
                p.rear.anti_roll_bar_stiffness / 1e3,
            )),
            &MapStyle {
                reference_label: "file",
                ..MapStyle::default()
            },
        )?;
        artifacts.extend(fig.artifacts(file));
        let roll = |kf: f64, kr: f64| {
            let front = spring_roll(&p.front) + 4.0 * kf * t * t;
            let rear = spring_roll(&p.rear) + 4.0 * kr * t * t;
            100.0 * front / (front + rear)
        };
        let file_value = index.of(&driver);
        map_notes.push(format!(
            "- {what}: optimum bars {:.2} kN/m front, {:.2} kN/m rear ({}; {:.1} % of the roll stiffness on the front axle), {what} = {:.6} against {:.6} with the file's bars ({:.1} % front), {:.3} % lower; {} evaluations. [map]({file}) ([csv]({csv}))",
            bf / 1e3,
            br / 1e3,
            if best.on_bound.is_empty() { "interior".to_string() } else { format!("on the bound: {}", best.on_bound.join(", ")) },
            roll(bf, br),
            best.j,
            file_value,
            roll(p.front.anti_roll_bar_stiffness, p.rear.anti_roll_bar_stiffness),
            100.0 * (1.0 - best.j / file_value),
            best.evaluations,
            csv = file.replace(".svg", ".csv"),
        ));
    }

    // 3. the optima against speed
    let sweep = |index: Index| {
        speed_sweep(&car, &road, &Options::new(index), &SPEEDS)
            .with_context(|| format!("while sweeping the {index:?} optimum"))
    };
    let holding = sweep(Index::RoadHolding)?;
    let comfort = sweep(Index::Comfort)?;
    let mut lines = Vec::new();
    let mut csv = String::from("index,speed,j,qcm_penalty");
    let names_of = |s: &[SweepPoint<FullCar>]| -> Vec<String> {
        s[0].optimum
            .parameters
            .iter()
            .map(|(n, _)| n.clone())
            .collect()
    };
    for n in names_of(&holding) {
        csv += &format!(",road_holding.{n}");
    }
    csv += "\n";
    for (label, s, dashed) in [
        ("road holding", &holding, false),
        ("comfort", &comfort, true),
    ] {
        for (k, (name, _)) in s[0].optimum.parameters.iter().enumerate() {
            lines.push(Line {
                label: format!("{label}: {name}"),
                points: s
                    .iter()
                    .map(|p| (p.speed, p.optimum.qcm.ratios[k].1))
                    .collect(),
                dashed,
            });
        }
        for p in s.iter() {
            csv += &format!(
                "{label},{},{:.9e},{:.6e}",
                p.speed, p.optimum.j, p.optimum.qcm.penalty
            );
            for (_, v) in &p.optimum.parameters {
                csv += &format!(",{v:.6e}");
            }
            csv += "\n";
        }
    }
    let fig = chart(
        "Full car, class B, delayed: optimum / per-corner QCM optimum against speed",
        "speed V [m/s]",
        "optimum / QCM value",
        &lines,
        &[],
        false,
        false,
    )?;
    let mut fig = fig;
    fig.csv = csv;
    artifacts.extend(fig.artifacts("fig-full-car-optimum-speed.svg"));
    let worst_penalty = holding
        .iter()
        .map(|p| p.optimum.qcm.penalty)
        .fold(0.0f64, f64::max);

    let md = format!(
        "## The full car\n\n\
         The bundled compact hatchback (`examples/vehicles/full-car.toml`, 7 degrees of freedom, \
         two bars, four wheels on two tracks delayed by $L/V$) on class B roads. At 25 m/s and \
         the driver's seat it has $J_1$ = {dj1:.4} m/s$^2$ (vertical {dv:.4}, fore-aft {dfa:.4}, \
         lateral {dlat:.4}) and $J_2$ = {dj2:.1} N; with the head moved to the centre of gravity \
         $J_1$ = {cj1:.4} m/s$^2$: sitting 0.37 m off the centre line and 0.3 m behind the \
         centre of gravity adds roll and pitch to the vertical acceleration.\n\n\
         ### Against the half cars built from it\n\n\
         ![full car against half cars](fig-full-car-vs-half-cars.svg) \
         ([csv](full-car-vs-half-cars.csv))\n\n\
         The half cars: the pitch half car of one side (half the body's mass and pitch inertia, \
         one wheel per axle) on one delayed track, and a roll half car per axle (the axle's \
         lever-rule share of the body's mass and roll inertia, its bar) on independent left and \
         right roads. At 25 m/s the pitch car's $2J_2$ is {j2p:+.2} % off the full car's $J_2$ \
         and the roll cars' front + rear {j2r:+.2} % (over 5-40 m/s: {j2p_lo:+.2} to \
         {j2p_hi:+.2} % and {j2r_lo:+.2} to {j2r_hi:+.2} %); the pitch car's vertical and \
         fore-aft accelerations are {vz:+.2} % and {vfa:+.2} % off at every speed: the factor \
         is $\\sqrt 2$ (to {sqrt2:.1e}), because the half car's one track stands for both sides \
         in phase, while the full car's bounce and pitch, decoupled from roll by symmetry, \
         respond to the mean of two independent tracks, a road of half the intensity. The front \
         roll car's lateral acceleration is {vlat:+.2} % off: one axle's share of the body does \
         not roll like the whole body on two unequal axles. The tyre loads see their own track \
         in every model, so $J_2$ is close; what remains is the warp of the four-point support \
         (tyre loads that depend on the road heights themselves), which no half car has.\n\n\
         ### The two anti-roll bars\n\n\
         $J_1$ and $J_2$ over the front and rear bar rates (0-{bar_max:.0} kN/m each, \
         {BAR_POINTS} x {BAR_POINTS}), with the optimum of the two bars (L-BFGS, exact \
         gradients) and the file's bars marked:\n\n{maps}\n\n\
         ### The optima against speed\n\n\
         ![optima against speed](fig-full-car-optimum-speed.svg) \
         ([csv](fig-full-car-optimum-speed.csv))\n\n\
         Road holding (four springs and dampers) and comfort (the two dampers), each as a ratio \
         to the per-corner QCM optimum (Eqs. 3.30, 3.34, 3.35 with each corner's static load), \
         from 5 to 40 m/s. The QCM values cost at most {worst:.2} % of road holding over this \
         range.\n",
        dj1 = driver.j1,
        dv = driver.vertical_acceleration_rms,
        dfa = driver.fore_aft_acceleration_rms,
        dlat = driver.lateral_acceleration_rms,
        dj2 = driver.j2,
        cj1 = at25.full.j1,
        j2p = pct(at25.j2_pitch, at25.full.j2),
        j2r = pct(at25.j2_roll, at25.full.j2),
        vz = pct(
            at25.pitch.vertical_acceleration_rms,
            at25.full.vertical_acceleration_rms
        ),
        vfa = pct(
            at25.pitch.fore_aft_acceleration_rms,
            at25.full.fore_aft_acceleration_rms
        ),
        vlat = pct(at25.lateral_front, at25.full.lateral_acceleration_rms),
        sqrt2 = rows
            .iter()
            .map(|c| {
                (c.pitch.vertical_acceleration_rms
                    / c.full.vertical_acceleration_rms
                    / std::f64::consts::SQRT_2
                    - 1.0)
                    .abs()
            })
            .fold(0.0f64, f64::max),
        bar_max = BAR_MAX / 1e3,
        maps = map_notes.join("\n"),
        worst = 100.0 * worst_penalty,
    );
    Ok((artifacts, md))
}
