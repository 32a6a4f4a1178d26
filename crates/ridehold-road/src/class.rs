use std::fmt;
use std::str::FromStr;

use crate::RoadError;

/// ISO 8608 road class, A (very good) to H (very poor), thesis Table 2.1.
///
/// Class $k$ (A = 0, ..., H = 7) has the geometric-mean displacement PSD
/// $G_d(n_0) = 16\cdot 10^{-6}\cdot 4^k$ m$^3$ at $n_0 = 0.1$ cycle/m; its bounds lie a factor
/// two below and above (class A has no lower bound).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub enum Iso8608Class {
    /// Class A, $G_d(n_0) = 16\cdot10^{-6}$ m$^3$.
    A,
    /// Class B, $G_d(n_0) = 64\cdot10^{-6}$ m$^3$.
    B,
    /// Class C, $G_d(n_0) = 256\cdot10^{-6}$ m$^3$.
    C,
    /// Class D, $G_d(n_0) = 1024\cdot10^{-6}$ m$^3$.
    D,
    /// Class E, $G_d(n_0) = 4096\cdot10^{-6}$ m$^3$.
    E,
    /// Class F, $G_d(n_0) = 16384\cdot10^{-6}$ m$^3$.
    F,
    /// Class G, $G_d(n_0) = 65536\cdot10^{-6}$ m$^3$.
    G,
    /// Class H, $G_d(n_0) = 262144\cdot10^{-6}$ m$^3$.
    H,
}

impl Iso8608Class {
    /// All eight classes, A to H.
    pub const ALL: [Iso8608Class; 8] = [
        Iso8608Class::A,
        Iso8608Class::B,
        Iso8608Class::C,
        Iso8608Class::D,
        Iso8608Class::E,
        Iso8608Class::F,
        Iso8608Class::G,
        Iso8608Class::H,
    ];

    /// Index $k$ of the class: A = 0, ..., H = 7.
    pub fn index(self) -> u32 {
        self as u32
    }

    /// Geometric-mean displacement PSD $G_d(n_0) = 16\cdot10^{-6}\cdot 4^k$ [m$^3$] (ISO 8608, Table 2.1).
    pub fn gd_n0(self) -> f64 {
        16e-6 * 4f64.powi(self.index() as i32)
    }

    /// Lower bound of $G_d(n_0)$ for the class [m$^3$]; zero for class A.
    pub fn lower_bound(self) -> f64 {
        if self == Iso8608Class::A {
            0.0
        } else {
            self.gd_n0() / 2.0
        }
    }

    /// Upper bound of $G_d(n_0)$ for the class [m$^3$].
    pub fn upper_bound(self) -> f64 {
        self.gd_n0() * 2.0
    }

    /// The class whose bounds contain `gd_n0` [m$^3$] (a value on a bound belongs to the lower
    /// class), or `None` above class H's upper bound or for a non-positive value.
    pub fn containing(gd_n0: f64) -> Option<Iso8608Class> {
        if !(gd_n0.is_finite() && gd_n0 > 0.0) {
            return None;
        }
        Self::ALL.into_iter().find(|c| gd_n0 <= c.upper_bound())
    }

    /// The class letter.
    pub fn letter(self) -> char {
        (b'A' + self.index() as u8) as char
    }
}

impl fmt::Display for Iso8608Class {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.letter())
    }
}

impl FromStr for Iso8608Class {
    type Err = RoadError;

    /// Parses one letter A to H (case-insensitive).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim();
        let mut chars = t.chars();
        match (chars.next(), chars.next()) {
            (Some(c), None) => {
                let c = c.to_ascii_uppercase();
                Self::ALL
                    .into_iter()
                    .find(|k| k.letter() == c)
                    .ok_or_else(|| RoadError::UnknownClass {
                        name: s.to_string(),
                    })
            }
            _ => Err(RoadError::UnknownClass {
                name: s.to_string(),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn gd_n0_matches_table_2_1() {
        // Table 2.1, column \hat G_d0 [mm^2/(cycle/m)] = 1e-6 m^3 units; exact integers.
        let printed = [
            16.0, 64.0, 256.0, 1024.0, 4096.0, 16384.0, 65536.0, 262144.0,
        ];
        for (c, p) in Iso8608Class::ALL.into_iter().zip(printed) {
            assert_relative_eq!(c.gd_n0(), p * 1e-6, max_relative = 1e-15);
        }
    }

    #[test]
    fn bounds_tile_the_axis() {
        for w in Iso8608Class::ALL.windows(2) {
            assert_relative_eq!(w[0].upper_bound(), w[1].lower_bound(), max_relative = 1e-15);
        }
        assert_eq!(Iso8608Class::containing(256e-6), Some(Iso8608Class::C));
        assert_eq!(Iso8608Class::containing(128e-6), Some(Iso8608Class::B));
        assert_eq!(Iso8608Class::containing(129e-6), Some(Iso8608Class::C));
        assert_eq!(Iso8608Class::containing(1e-9), Some(Iso8608Class::A));
        assert_eq!(Iso8608Class::containing(1.0), None);
        assert_eq!(Iso8608Class::containing(-1.0), None);
    }

    #[test]
    fn parses_letters_and_rejects_others() {
        assert_eq!("c".parse::<Iso8608Class>(), Ok(Iso8608Class::C));
        assert_eq!(" H ".parse::<Iso8608Class>(), Ok(Iso8608Class::H));
        for bad in ["I", "", "AB", "1", "Z"] {
            assert!(matches!(
                bad.parse::<Iso8608Class>(),
                Err(RoadError::UnknownClass { .. })
            ));
        }
        for c in Iso8608Class::ALL {
            assert_eq!(c.to_string().parse::<Iso8608Class>(), Ok(c));
        }
    }
}
