//! Values the thesis prints for its roads, kept here once so that the tests and the
//! reproduction (`cargo xtask reproduce`) compare against the same numbers.

/// Table 2.1 as printed, per ISO 8608 class A to H, in the thesis's units:
/// $r_\mathrm{rms}$ \[mm\], $G_{d0}$ [mm$^2$/(rad/m)], $G_{vv}$ [mm/rad],
/// $\hat G_{d0}$ [mm$^2$/(cycle/m)], $\hat G_{vv}$ [mm/cycle]. Class G's $\hat G_{vv}$ is a
/// misprint (25.84 for 25.87, errata E3); $G_{d0}$ and $G_{vv}$ are ISO's rounded $4^k$ values
/// (errata E2).
pub const TABLE_2_1: [(f64, f64, f64, f64, f64); 8] = [
    (4.0, 1.0, 0.001, 16.0, 0.006),
    (8.0, 4.0, 0.004, 64.0, 0.025),
    (15.0, 16.0, 0.016, 256.0, 0.101),
    (30.0, 64.0, 0.064, 1024.0, 0.404),
    (60.0, 256.0, 0.256, 4096.0, 1.617),
    (120.0, 1024.0, 1.024, 16384.0, 6.47),
    (250.0, 4096.0, 4.096, 65536.0, 25.84),
    (500.0, 16384.0, 16.38, 262144.0, 103.49),
];
