//! A quantity split over the five levels of the light field (paper Eq. 1–2 sum over levels).

use std::ops::{Add, AddAssign, Index, Mul, Sub};

use uwllf_optics::Level;

/// One value per level, indexed by [`Level`]; the paper's sums `Σ_i` are [`PerLevel::total`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PerLevel(pub [f64; 5]);

impl PerLevel {
    /// All zero.
    pub const ZERO: PerLevel = PerLevel([0.0; 5]);

    /// The sum over levels.
    pub fn total(&self) -> f64 {
        self.0.iter().sum()
    }

    /// Adds `v` to the level `level`.
    pub fn add_to(&mut self, level: Level, v: f64) {
        self.0[level.index()] += v;
    }

    /// Sum of the absolute values (an error norm).
    pub fn abs_sum(&self) -> f64 {
        self.0.iter().map(|v| v.abs()).sum()
    }

    /// The level with the most (the first of equals; LILF when all are zero).
    pub fn largest(&self) -> Level {
        self.iter().fold((Level::Lilf, f64::NEG_INFINITY), |b, (l, v)| if v > b.1 { (l, v) } else { b }).0
    }

    /// `(level, value)` pairs.
    pub fn iter(&self) -> impl Iterator<Item = (Level, f64)> + '_ {
        Level::ALL.into_iter().zip(self.0.iter().copied())
    }
}

impl Index<Level> for PerLevel {
    type Output = f64;
    fn index(&self, level: Level) -> &f64 {
        &self.0[level.index()]
    }
}

impl Add for PerLevel {
    type Output = PerLevel;
    fn add(mut self, rhs: PerLevel) -> PerLevel {
        self += rhs;
        self
    }
}

impl Sub for PerLevel {
    type Output = PerLevel;
    fn sub(mut self, rhs: PerLevel) -> PerLevel {
        for (a, b) in self.0.iter_mut().zip(rhs.0) {
            *a -= b;
        }
        self
    }
}

impl AddAssign for PerLevel {
    fn add_assign(&mut self, rhs: PerLevel) {
        for (a, b) in self.0.iter_mut().zip(rhs.0) {
            *a += b;
        }
    }
}

impl Mul<f64> for PerLevel {
    type Output = PerLevel;
    fn mul(mut self, k: f64) -> PerLevel {
        for a in &mut self.0 {
            *a *= k;
        }
        self
    }
}
