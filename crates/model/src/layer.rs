//! The five levels of the layered light field by range (paper Section II-A, docs/model.md §2).

use uwllf_optics::Level;

use crate::error::Error;

/// The boundaries between the levels, in attenuation lengths of `c_ref`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Levels {
    boundaries_al: [f64; 4],
}

impl Default for Levels {
    /// The paper's: LILF [0, 3.5), HCLF [3.5, 5.25), RDLF [5.25, 7), PPLF [7, 10), BLF [10, ∞).
    fn default() -> Self {
        Levels { boundaries_al: [3.5, 5.25, 7.0, 10.0] }
    }
}

impl Levels {
    /// Levels with the given upper boundaries of LILF, HCLF, RDLF and PPLF \[AL\]; they must be
    /// positive and strictly increasing.
    pub fn new(boundaries_al: [f64; 4]) -> Result<Self, Error> {
        let mut prev = 0.0;
        for (i, b) in boundaries_al.into_iter().enumerate() {
            if !(b.is_finite() && b > prev) {
                return Err(Error::LevelBoundaries { index: i, value_al: b, previous_al: prev });
            }
            prev = b;
        }
        Ok(Levels { boundaries_al })
    }

    /// The boundaries \[AL\].
    pub fn boundaries_al(&self) -> [f64; 4] {
        self.boundaries_al
    }

    /// The range \[AL\] where `level` begins and ends (`∞` for BLF).
    pub fn span_al(&self, level: Level) -> (f64, f64) {
        let i = level.index();
        let lo = if i == 0 { 0.0 } else { self.boundaries_al[i - 1] };
        let hi = if i == 4 { f64::INFINITY } else { self.boundaries_al[i] };
        (lo, hi)
    }

    /// The level a range of `range_al` attenuation lengths falls in (lower bounds inclusive).
    pub fn classify(&self, range_al: f64) -> Level {
        let i = self.boundaries_al.iter().take_while(|&&b| range_al >= b).count();
        Level::ALL[i]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_levels() {
        let l = Levels::default();
        assert_eq!(l.classify(0.0), Level::Lilf);
        assert_eq!(l.classify(3.49), Level::Lilf);
        assert_eq!(l.classify(3.5), Level::Hclf);
        assert_eq!(l.classify(5.25), Level::Rdlf);
        assert_eq!(l.classify(7.293), Level::Pplf); // the design range 5.10 m at c_ref 1.43 /m
        assert_eq!(l.classify(10.0), Level::Blf);
        assert_eq!(l.span_al(Level::Rdlf), (5.25, 7.0));
    }

    #[test]
    fn boundaries_must_increase() {
        assert!(Levels::new([3.5, 3.0, 7.0, 10.0]).is_err());
        assert!(Levels::new([0.0, 3.0, 7.0, 10.0]).is_err());
        assert!(Levels::new([1.0, 2.0, 3.0, f64::NAN]).is_err());
    }
}
