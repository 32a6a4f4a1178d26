//! The time-domain proof of issue 4: simulation against the covariance analysis.

use anyhow::Result;
use ridehold_response::{
    evaluate, output_psd, simulate, Correlation, RoadExcitation, SimulationOptions, StateSpace,
};
use ridehold_road::{welch_psd, Iso8608Class, Road};
use ridehold_vehicle::{thesis, RollHalfCar, RollHalfCarParameters, Vehicle, VehicleModel};

use crate::plot::{chart, log_grid, svg, Files, Line};
use crate::vehicles::{class_b, table_5_1_road_holding};
use crate::Artifact;

/// The figures of the simulation check, and the largest |simulated/covariance - 1| of
/// `fig-sim-rms.svg` with the largest |simulated - covariance| / standard error (quoted by the
/// README).
pub(crate) fn figures() -> Result<(Vec<Artifact>, (f64, f64))> {
    let mut out = Vec::new();
    let (files, largest) = simulated_rms()?;
    out.extend(files);
    out.extend(simulated_psd()?);
    out.extend(simulated_j2()?);
    Ok((out, largest))
}

/// The three models of the simulation check: the section 3.5 QCM, the Table 4.1 roll car with
/// the 7.5 kN/m bar, and the symmetric pitch car at its QCM road-holding rates with the delay.
fn models() -> Result<Vec<(&'static str, Vehicle, Correlation)>> {
    let base = *thesis::table_4_1(10e3, 1000.0, 0.0)?.parameters();
    let roll_car = RollHalfCar::new(RollHalfCarParameters {
        damping: 770.0,
        anti_roll_bar_stiffness: 7500.0,
        ..base
    })?;
    Ok(vec![
        (
            "QCM",
            thesis::section_3_5(16e3, 1200.0)?.into(),
            Correlation::Uncorrelated,
        ),
        ("roll half car", roll_car.into(), Correlation::Uncorrelated),
        (
            "pitch half car (delayed)",
            table_5_1_road_holding()?.into(),
            Correlation::Delayed,
        ),
    ])
}

/// Issue 4: every model, simulated against covariance, over speed; the largest relative
/// difference and the largest in standard errors.
fn simulated_rms() -> Result<(Vec<Artifact>, (f64, f64))> {
    let mut out = Files::default();
    let models = models()?;
    let mut dev = Vec::new();
    let mut largest = 0.0f64;
    let mut score = 0.0f64;
    for (mi, (name, car, corr)) in models.iter().enumerate() {
        let mut d1 = Vec::new();
        let mut d2 = Vec::new();
        for (i, v) in [5.0, 10.0, 20.0, 30.0, 45.0, 60.0].into_iter().enumerate() {
            let ex = RoadExcitation::new(Road::from_class(Iso8608Class::C), v, *corr)?;
            let s = simulate(
                car,
                &ex,
                &SimulationOptions {
                    duration: 300.0,
                    seed: 200 + 10 * mi as u64 + i as u64,
                    ..Default::default()
                },
            )?;
            d1.push((v, 100.0 * (s.simulated.j1 / s.covariance.j1 - 1.0)));
            d2.push((v, 100.0 * (s.simulated.j2 / s.covariance.j2 - 1.0)));
            largest = largest
                .max((s.simulated.j1 / s.covariance.j1 - 1.0).abs())
                .max((s.simulated.j2 / s.covariance.j2 - 1.0).abs());
            score = score
                .max((s.simulated.j1 - s.covariance.j1).abs() / s.standard_error.j1)
                .max((s.simulated.j2 - s.covariance.j2).abs() / s.standard_error.j2);
        }
        dev.push(Line {
            label: format!("{name}: J1"),
            points: d1,
            dashed: false,
        });
        dev.push(Line {
            label: format!("{name}: J2"),
            points: d2,
            dashed: true,
        });
    }
    out.push(svg(
        "fig-sim-rms.svg",
        chart(
            "Simulated (300 s) minus covariance RMS, class C, every model",
            "speed V [m/s]",
            "simulated / covariance - 1 [%]",
            &dev,
            &[],
            false,
            false,
        )?,
    ));

    Ok((out.0, (largest, score)))
}

/// Issue 4: PSD of the body acceleration of every model, simulated against |H|^2 S.
fn simulated_psd() -> Result<Vec<Artifact>> {
    let mut out = Files::default();
    let models = models()?;
    for (mi, (name, car, corr)) in models.iter().enumerate() {
        let ex25 = RoadExcitation::new(Road::from_class(Iso8608Class::C), 25.0, *corr)?;
        let s = simulate(
            car,
            &ex25,
            &SimulationOptions {
                duration: 600.0,
                seed: 5 + mi as u64,
                history_every: 1,
                ..Default::default()
            },
        )?;
        let acc: Vec<f64> = s.histories.iter().map(|(_, y)| y[0]).collect();
        let est: Vec<(f64, f64)> = welch_psd(&acc, s.dt, 16384)
            .into_iter()
            .filter(|(f, _)| *f >= 0.2 && *f <= 100.0)
            .collect();
        let state = StateSpace::new(&car.system(), &car.outputs())?;
        let tracks = ex25.tracks(&car.contacts());
        let model: Vec<(f64, f64)> = log_grid(0.2, 100.0, 300)
            .into_iter()
            .map(|f| Ok((f, output_psd(&state, &tracks, ex25.intensity(), 0, f)?)))
            .collect::<Result<_>>()?;
        let file = [
            "fig-sim-psd-qcm.svg",
            "fig-sim-psd-roll.svg",
            "fig-sim-psd-pitch.svg",
        ][mi];
        out.push(svg(
            file,
            chart(
                &format!(
                    "{name}: vertical acceleration PSD, simulation (600 s) against |H(i w)|^2 S"
                ),
                "frequency f [Hz]",
                "PSD of vertical acceleration [(m/s^2)^2/Hz]",
                &[
                    Line {
                        label: "simulation, Welch estimate".into(),
                        points: est,
                        dashed: false,
                    },
                    Line {
                        label: "covariance model |H|^2 2q".into(),
                        points: model,
                        dashed: true,
                    },
                ],
                &[],
                true,
                true,
            )?,
        ));
    }

    Ok(out.0)
}

/// Issue 4: simulated against covariance RMS over speed, Table 5.2 delayed.
fn simulated_j2() -> Result<Vec<Artifact>> {
    let mut out = Files::default();
    let t52 = thesis::table_5_2_road_holding()?;
    let mut simd = Vec::new();
    for (i, v) in [5.0, 10.0, 20.0, 30.0, 45.0, 60.0].into_iter().enumerate() {
        let ex = class_b(v, Correlation::Delayed)?;
        let s = simulate(
            &t52,
            &ex,
            &SimulationOptions {
                duration: 300.0,
                seed: 100 + i as u64,
                ..Default::default()
            },
        )?;
        simd.push((
            format!("{:+.1} %", 100.0 * (s.simulated.j2 / s.covariance.j2 - 1.0)),
            (v, s.simulated.j2 / v.sqrt()),
        ));
    }
    let cov_line = (2..=70)
        .map(|v| {
            let v = f64::from(v);
            Ok((
                v,
                evaluate(&t52, &class_b(v, Correlation::Delayed)?)?.j2 / v.sqrt(),
            ))
        })
        .collect::<Result<Vec<(f64, f64)>>>()?;
    out.push(svg(
        "fig-sim-j2.svg",
        chart(
            "Simulated (dots, 300 s) against covariance J2, Table 5.2, class B, delayed",
            "speed V [m/s]",
            "J2 / sqrt(V) [N s^0.5 m^-0.5]",
            &[Line {
                label: "covariance analysis".into(),
                points: cov_line,
                dashed: false,
            }],
            &simd,
            false,
            false,
        )?,
    ));
    Ok(out.0)
}
