//! The spatial band a simulation synthesises: wide enough for the dynamics and for the road.
//!
//! Every output (an acceleration, a travel, a tyre load) follows a road displacement at long
//! wavelengths, so its PSD below the lowest natural frequency $f_1$ falls as $n^4G_d \propto
//! n^{4-w}$: the share of its variance below $n_\text{lo}$ is about $(n_\text{lo}V/f_1)^{5-w}$.
//! Above the highest one $f_2$ a tyre load follows the road itself, $G_d \propto n^{-w}$, a share
//! of about $(n_\text{hi}V/f_2)^{1-w}$ beyond $n_\text{hi}$. With a cut-off $n_c$ the road is
//! flat below it, and the outputs fall as $n^4$ from there.
//!
//! The default band keeps both shares at those of the thesis's road with the band of a tenth of
//! $f_1$ to forty times $f_2$ ($w = 2$: $10^{-3}$ and $1/40$ of the leading order, which the
//! simulations show as the 0.3 % of [`super::BAND_ALLOWANCE`]):
//! $n_\text{lo} = (f_1/V)\,10^{-3/(5-w)}$ (or the cut-off's $\min(f_1/V, n_c)/10$ when higher)
//! and $n_\text{hi} = (f_2/V)\,40^{\max(1, 1/(w-1))}$, within [`WIDEST`] decades of the
//! dynamics on each side. A band that cannot hold the road within those shares (a steep road
//! without a cut-off, a waviness near 1, a user's narrow band) is run with a warning naming it.

use ridehold_road::RoadShape;

use crate::ResponseError;

/// The most the default band reaches beyond the dynamics, in factors of ten: below
/// $f_1/V$ by $10^{3}$, above $f_2/V$ by $10^{1.5}\cdot 40$ (the kernel and the time step).
const WIDEST: (f64, f64) = (3.0, 1.5);

/// The largest share of a variance the band may miss before the simulation warns.
const MISSING: f64 = 5e-3;

/// The band \[cycle/m\] and a warning when it cannot represent the road (module docs): the
/// user's, checked to contain the dynamics (half the lowest frequency to five times the
/// highest), or the default of the road's shape.
///
/// # Errors
/// [`ResponseError::BadBand`], [`ResponseError::BandMissesDynamics`] for a user's band.
pub(super) fn band(
    user: Option<(f64, f64)>,
    speed: f64,
    (f_low, f_high): (f64, f64),
    shape: RoadShape,
) -> Result<((f64, f64), Option<String>), ResponseError> {
    let (n1, n2) = (f_low / speed, f_high / speed);
    let w = shape.waviness();
    let band = match user {
        None => {
            // in Hz, then over the speed: at w = 2 the band of a tenth of f1 to forty times f2
            // to the bit, as the thesis road's figures were made
            let mut lo = f_low / 10f64.powf(3.0 / (5.0 - w)) / speed;
            if shape.cutoff() > 0.0 {
                lo = lo.max(n1.min(shape.cutoff()) / 10.0);
            }
            let hi = 40f64.powf((1.0 / (w - 1.0)).max(1.0)) * f_high / speed;
            (
                lo.max(n1 * 10f64.powf(-WIDEST.0)),
                hi.min(n2 * 40.0 * 10f64.powf(WIDEST.1)),
            )
        }
        Some((lo, hi)) => {
            if !(lo > 0.0 && hi > lo && lo.is_finite() && hi.is_finite()) {
                return Err(ResponseError::BadBand { low: lo, high: hi });
            }
            if lo * speed > f_low / 2.0 || hi * speed < 5.0 * f_high {
                return Err(ResponseError::BandMissesDynamics {
                    low: lo,
                    high: hi,
                    speed,
                    lowest: f_low,
                    highest: f_high,
                });
            }
            (lo, hi)
        }
    };
    let (below, above) = missing(band, (n1, n2), shape);
    // the thesis's road on the default band is the reference: a share beyond it warns
    let (ref_below, ref_above) = missing((n1 / 10.0, 40.0 * n2), (n1, n2), RoadShape::white());
    let warning = (below > MISSING.max(ref_below) || above > ref_above * 1.01).then(|| {
        format!(
            "the band {:.3e}-{:.3e} cycle/m cannot represent a road of waviness {w}{}: it misses about {:.1} % of the variance below it and {:.1} % above it (the thesis road on the default band: {:.1} % and {:.1} %); widen it with --band",
            band.0,
            band.1,
            if shape.cutoff() > 0.0 {
                format!(" and cut-off {} cycle/m", shape.cutoff())
            } else {
                String::new()
            },
            100.0 * below,
            100.0 * above,
            100.0 * ref_below,
            100.0 * ref_above
        )
    });
    Ok((band, warning))
}

/// The leading-order shares of a variance below and above `band` (module docs).
fn missing((lo, hi): (f64, f64), (n1, n2): (f64, f64), shape: RoadShape) -> (f64, f64) {
    let w = shape.waviness();
    let nc = shape.cutoff();
    let below = if nc > 0.0 && lo < nc {
        // flat below the cut-off: n^4 from there
        (lo / n1).powi(5) * (nc / n1).powf(-w).min(1.0)
    } else {
        (lo / n1).powf(5.0 - w)
    };
    (below.min(1.0), (hi / n2).powf(1.0 - w).min(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_thesis_road_keeps_its_band_and_no_warning() {
        let ((lo, hi), warning) = band(None, 25.0, (1.0, 10.0), RoadShape::white()).unwrap();
        assert!((lo - 0.1 / 25.0).abs() < 1e-15 && (hi - 400.0 / 25.0).abs() < 1e-12);
        assert!(warning.is_none());
    }

    #[test]
    fn a_steep_road_reaches_lower_and_a_rough_one_higher() {
        let steep = RoadShape::new(3.0, 0.0).unwrap();
        let ((lo, _), warning) = band(None, 25.0, (1.0, 10.0), steep).unwrap();
        assert!(lo < 0.1 / 25.0 / 3.0 && warning.is_none());
        let rough = RoadShape::new(1.5, 0.0).unwrap();
        let ((_, hi), _) = band(None, 25.0, (1.0, 10.0), rough).unwrap();
        assert!(hi > 10.0 * 400.0 / 25.0);
        // a cut-off flattens the long waves: the band stops near it
        let cut = RoadShape::new(3.0, 0.03).unwrap();
        let ((lo_cut, _), _) = band(None, 25.0, (1.0, 10.0), cut).unwrap();
        assert!(lo_cut > lo);
    }

    #[test]
    fn a_band_that_misses_the_road_warns_naming_it() {
        let steep = RoadShape::new(4.5, 0.0).unwrap();
        let (_, warning) = band(None, 25.0, (1.0, 10.0), steep).unwrap();
        let w = warning.expect("a warning");
        assert!(w.contains("cycle/m") && w.contains("waviness 4.5"), "{w}");
        let near_one = RoadShape::new(1.1, 0.0).unwrap();
        assert!(band(None, 25.0, (1.0, 10.0), near_one).unwrap().1.is_some());
        // a user's band just containing the dynamics on the thesis road
        let (_, w) = band(
            Some((0.5 / 25.0, 50.0 / 25.0)),
            25.0,
            (1.0, 10.0),
            RoadShape::white(),
        )
        .unwrap();
        assert!(w.is_some());
    }
}
