//! Adaptive Gauss–Kronrod quadrature of per-level integrands (docs/model.md §6 accuracy), and
//! fixed 8-point Gauss–Legendre for smooth scalar pieces.
//!
//! The path integral of Eq. 6 is split at every discontinuity before it gets here, so each
//! piece is smooth and the 7/15-point Gauss–Kronrod pair (Piessens et al., QUADPACK 1983)
//! converges quickly. The recursion keeps its state on the stack: no allocation in the hot
//! loop. Integrands are non-negative, so a relative tolerance on each piece is a relative
//! tolerance on their sum.

use crate::per_level::PerLevel;

/// Kronrod abscissae on [−1, 1], the positive half; odd indices are the Gauss points.
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];

/// Kronrod weights matching [`XGK`].
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];

/// Gauss 7-point weights for XGK[1], XGK[3], XGK[5], XGK[7].
const WG: [f64; 4] =
    [0.129_484_966_168_869_7, 0.279_705_391_489_276_7, 0.381_830_050_505_118_9, 0.417_959_183_673_469_4];

/// 8-point Gauss–Legendre nodes (positive half) and weights on [−1, 1] (Abramowitz & Stegun
/// 25.4.30), exact for polynomials of degree 15.
const GL8: [(f64, f64); 4] = [
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
];

/// `∫_a^b f(x) dx` by 8-point Gauss–Legendre (a smooth piece, no error estimate). The Monte
/// Carlo, which shares no code with the model it checks, has its own.
pub fn gauss_legendre8(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    GL8.iter().map(|&(x, w)| w * (f(mid - half * x) + f(mid + half * x))).sum::<f64>() * half
}

/// 4-point Gauss–Legendre nodes (positive half) and weights on [−1, 1] (Abramowitz & Stegun
/// 25.4.30), exact for polynomials of degree 7.
const GL4: [(f64, f64); 2] =
    [(0.339_981_043_584_856_3, 0.652_145_154_862_546_1), (0.861_136_311_594_052_6, 0.347_854_845_137_453_9)];

/// `∫_a^b f(x) dx` by 4-point Gauss–Legendre (a short smooth piece, no error estimate).
pub fn gauss_legendre4(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    GL4.iter().map(|&(x, w)| w * (f(mid - half * x) + f(mid + half * x))).sum::<f64>() * half
}

/// Deepest bisection: 2^-40 of the starting interval, far below any geometry of interest.
const MAX_DEPTH: u32 = 40;

/// One 15-point Kronrod estimate of `∫_a^b f` and its error estimate: QUADPACK's (QK15)
/// scaling of the difference from the embedded 7-point Gauss rule,
/// `resasc · min(1, (200 |K − G| / resasc)^1.5)`, with `resasc` the integral of `|f − mean|`.
/// The raw difference overstates the error of a smooth piece by orders of magnitude.
pub fn gauss_kronrod_15(f: &impl Fn(f64) -> PerLevel, a: f64, b: f64) -> (PerLevel, f64) {
    let half = 0.5 * (b - a);
    let mid = 0.5 * (a + b);
    let fc = f(mid);
    let mut values = [(0.0f64, 0.0f64); 7];
    let mut kronrod = fc * WGK[7];
    let mut gauss = fc * WG[3];
    for j in 0..7 {
        let dx = half * XGK[j];
        let (lo, hi) = (f(mid - dx), f(mid + dx));
        values[j] = (lo.total(), hi.total());
        let pair = lo + hi;
        kronrod += pair * WGK[j];
        if j % 2 == 1 {
            gauss += pair * WG[j / 2];
        }
    }
    let mean = 0.5 * kronrod.total();
    let mut resasc = WGK[7] * (fc.total() - mean).abs();
    for (j, (lo, hi)) in values.iter().enumerate() {
        resasc += WGK[j] * ((lo - mean).abs() + (hi - mean).abs());
    }
    let resasc = resasc * half.abs();
    let kronrod = kronrod * half;
    let gauss = gauss * half;
    let mut err = (kronrod - gauss).abs_sum();
    if resasc != 0.0 && err != 0.0 {
        err = resasc * (200.0 * err / resasc).powf(1.5).min(1.0);
    }
    (kronrod, err)
}

/// Most 15-point rules one call of [`integrate`] may spend (30 000 evaluations of the
/// integrand). A smooth piece of the path integral needs a few dozen even at `rel_tol` 1e-12;
/// the budget only ends a recursion that cannot converge (an integrand too peaked for the
/// arithmetic, a tolerance below rounding), which [`Integral::budget_reached`] reports.
pub const MAX_RULES: u32 = 2000;

/// An integral and whether its error estimate was met.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integral {
    /// The estimate.
    pub value: PerLevel,
    /// The bisection used up [`MAX_RULES`] before the error estimate met the tolerance: the
    /// value is the best estimate reached, less accurate than asked. (A piece that reaches
    /// [`MAX_DEPTH`], 2^-40 of the interval, ends there unreported, as it always has.)
    pub budget_reached: bool,
}

/// The absolute error an integral of about `value` may keep: `rel_tol` of it, or `abs_floor`
/// if more ([`integrate`]'s test of its first rule).
pub fn tolerance(value: &PerLevel, rel_tol: f64, abs_floor: f64) -> f64 {
    (rel_tol * value.total().abs()).max(abs_floor)
}

/// `∫_a^b f` to a relative accuracy `rel_tol` of the result (for non-negative `f`), with an
/// absolute floor `abs_floor` below which no more bisection is spent. The bisection is bounded
/// by a depth ([`MAX_DEPTH`]) and a budget of rules ([`MAX_RULES`]): it always ends, and says
/// when it ended before the tolerance was met.
pub fn integrate(f: &impl Fn(f64) -> PerLevel, a: f64, b: f64, rel_tol: f64, abs_floor: f64) -> Integral {
    if b <= a {
        return Integral { value: PerLevel::ZERO, budget_reached: false };
    }
    let (first, err) = gauss_kronrod_15(f, a, b);
    let tol = tolerance(&first, rel_tol, abs_floor);
    if err <= tol {
        return Integral { value: first, budget_reached: false };
    }
    let mut budget = Budget { rules_left: MAX_RULES - 1, reached: false };
    let value = refine(f, a, b, tol, MAX_DEPTH, &mut budget);
    Integral { value, budget_reached: budget.reached }
}

struct Budget {
    rules_left: u32,
    reached: bool,
}

fn refine(
    f: &impl Fn(f64) -> PerLevel,
    a: f64,
    b: f64,
    tol: f64,
    depth: u32,
    budget: &mut Budget,
) -> PerLevel {
    let m = 0.5 * (a + b);
    let (left, el) = gauss_kronrod_15(f, a, m);
    let (right, er) = gauss_kronrod_15(f, m, b);
    budget.rules_left = budget.rules_left.saturating_sub(2);
    if el + er <= tol {
        return left + right;
    }
    // At depth 0 the piece is 2^-40 of the interval: a jump the cuts do not know ends there
    // with an error far below the tolerance's meaning, as it always has (not reported).
    if depth == 0 || !(m > a && m < b) {
        return left + right;
    }
    if budget.rules_left < 2 {
        budget.reached = true;
        return left + right;
    }
    // Spend the budget where the error is: a converged half keeps its estimate.
    let half_tol = 0.5 * tol;
    let l = if el <= half_tol { left } else { refine(f, a, m, half_tol, depth - 1, budget) };
    let r = if er <= half_tol { right } else { refine(f, m, b, half_tol, depth - 1, budget) };
    l + r
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar(g: impl Fn(f64) -> f64) -> impl Fn(f64) -> PerLevel {
        move |x| PerLevel([g(x), 0.0, 0.0, 0.0, 0.0])
    }

    #[test]
    fn polynomials_are_exact() {
        // K15 integrates degree-22 polynomials exactly: ∫_0^2 x^10 dx = 2^11 / 11.
        let (v, _) = gauss_kronrod_15(&scalar(|x| x.powi(10)), 0.0, 2.0);
        assert!((v.total() - 2048.0 / 11.0).abs() < 1e-10);
    }

    #[test]
    fn exponential_to_relative_tolerance() {
        // ∫_0^30 e^{-x} dx = 1 − e^{-30}.
        let v = integrate(&scalar(|x| (-x).exp()), 0.0, 30.0, 1e-10, 0.0).value;
        assert!((v.total() - (1.0 - (-30f64).exp())).abs() < 1e-10);
    }

    #[test]
    fn peaked_integrand() {
        // A Lorentzian of width 1e-3: ∫_{-1}^{1} w / (x² + w²) dx = 2 atan(1 / w).
        let w = 1e-3;
        let v = integrate(&scalar(|x| w / (x * x + w * w)), -1.0, 1.0, 1e-9, 0.0);
        assert!(!v.budget_reached);
        let v = v.value;
        assert!((v.total() - 2.0 * (1.0 / w).atan()).abs() < 1e-8);
    }

    #[test]
    fn empty_interval_is_zero() {
        assert_eq!(integrate(&scalar(|_| 1.0), 2.0, 1.0, 1e-9, 0.0).value, PerLevel::ZERO);
    }

    #[test]
    fn an_integral_that_cannot_converge_ends_and_says_so() {
        // A tolerance far below rounding: without a budget the bisection runs to depth 40 on
        // every branch (2^40 rules). It must end quickly and report the budget reached.
        let start = std::time::Instant::now();
        let v = integrate(&scalar(|x| (1e3 * x).sin().abs() + 1.0), 0.0, 1.0, 1e-300, 0.0);
        assert!(v.budget_reached);
        assert!(v.value.total().is_finite() && v.value.total() > 1.0);
        assert!(start.elapsed().as_secs() < 5, "{:?}", start.elapsed());
        // A converging one does not.
        assert!(!integrate(&scalar(|x| x * x), 0.0, 1.0, 1e-9, 0.0).budget_reached);
    }
}
