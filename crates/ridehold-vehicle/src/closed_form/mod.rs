//! Closed-form results of chapters 3 and 4, each citing its equation.
//!
//! Every function takes the white-noise intensity $q$ [m$^2$/s] of the road velocity
//! (`ridehold_road::Road::velocity_intensity`), not a displacement PSD: the thesis's
//! $\pi G_{dd} V_x$ is that $q$ (errata E1). The tests of `ridehold-response` compare each
//! closed form with both Lyapunov solvers over wide random ranges; where a printed expression
//! disagrees with the numerics, the corrected one is used here and the evidence is in
//! `docs/errata.md`.

pub mod quarter_car;
pub mod roll_half_car;
