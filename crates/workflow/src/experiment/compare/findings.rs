//! The paper's stated results (Section III, Figs. 6(b), 7 and 8) read off a curves run, and
//! whether the transport and each analytic model agree with them (docs/model.md §9 "The
//! comparison with the paper").
//!
//! Each finding is computed the same way from any curves run: a transport run's values carry
//! the ∓2σ interval of its standard errors, a model run's are exact. The transport is judged
//! against the paper (the paper's value inside the transport's interval); each model against
//! the transport (inside the transport's interval, or within [`MODEL_TOLERANCE`] of it), as
//! `uwllf validate` judges the model.

use serde::Serialize;
use uwllf_lab::curve::{CurvePoint, analyse};
use uwllf_report::num;

use super::run::CurvesRun;
use crate::check::SIGMAS;
use crate::experiment::analyze::nearest;
use crate::experiment::curves::PointRow;

/// The divergence the paper designed and states its DD at (Section III): 7.6°.
pub(super) const PAPER_DIVERGENCE_DEG: f64 = 7.6;
/// The paper's DD at 100 % and at 1 % intensity, 7.6° (Section III, Fig. 6(b)) [AL].
const PAPER_DD_FULL_AL: f64 = 7.9;
const PAPER_DD_LOWEST_AL: f64 = 6.8;
/// The paper's lowest intensity fraction (Table 3).
pub(super) const PAPER_LOWEST_FRACTION: f64 = 0.01;
/// "the DD gap between the maximum and minimum is more than 1 AL" over divergence (Section III).
const PAPER_SPREAD_AL: f64 = 1.0;
/// "negative contrast within approximately 0.8 AL" (Section III, Fig. 7).
pub(super) const PAPER_NEGATIVE_AL: f64 = 0.8;
/// The paper's distance step (Table 3: 0.1 m), the resolution of its "about 0.8 AL" [m].
const PAPER_STEP_M: f64 = 0.1;
/// The near area of Fig. 7's statement, where the contrast is strong (Section III: "strong
/// contrast exists between 1.5 AL and 5 AL"; the near area is < 5.25 AL) [AL].
pub(super) const NEAR_AREA_AL: (f64, f64) = (1.5, 5.25);
/// Fig. 7(a)'s divergence, 11.4°.
pub(super) const FIG7_DIVERGENCE_DEG: f64 = 11.4;
/// A model value within this fraction of the transport's agrees with it (as `validate`).
pub const MODEL_TOLERANCE: f64 = 0.10;

/// Whether two readings agree.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Within the interval (or the tolerance).
    Agrees,
    /// A bound ("at least R") that does not exclude the other value.
    Consistent,
    /// Outside it.
    Disagrees,
    /// One side has nothing to judge (not in the plan, no model run).
    Undetermined,
}

impl Verdict {
    /// As the findings table says it.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::Consistent => "consistent (a bound)",
            Verdict::Disagrees => "disagrees",
            Verdict::Undetermined => "undetermined",
        }
    }
}

/// One run's value of a finding.
#[derive(Debug, Clone, Serialize)]
pub struct Reading {
    /// Whether the run can say anything (the configuration is in its plan, ...).
    pub available: bool,
    /// The value in the finding's unit (`None`: there is none, e.g. nothing detectable).
    pub value: Option<f64>,
    /// The ∓2σ interval of a transport value (a model's is the value itself): its low end...
    pub low: Option<f64>,
    /// ... and its high end.
    pub high: Option<f64>,
    /// Only a lower bound: still detectable at the plan's last distance.
    pub at_least: bool,
    /// A yes/no finding's answer (or a value's trend: DD falling with divergence).
    pub holds: Option<bool>,
    /// As the table shows it.
    pub text: String,
}

impl Reading {
    fn missing(why: impl Into<String>) -> Self {
        Reading {
            available: false,
            value: None,
            low: None,
            high: None,
            at_least: false,
            holds: None,
            text: why.into(),
        }
    }

    fn value(value: f64, (low, high): (f64, f64), at_least: bool, text: String) -> Self {
        Reading {
            available: true,
            value: Some(value),
            low: Some(low),
            high: Some(high),
            at_least,
            holds: None,
            text,
        }
    }
}

/// A model run's reading and how it stands against the transport.
#[derive(Debug, Clone, Serialize)]
pub struct ModelReading {
    /// The model run's scattering model.
    pub scattering: String,
    /// Its value of the finding.
    pub reading: Reading,
    /// How it stands against the transport's.
    pub vs_transport: Verdict,
}

/// One row of the findings table.
#[derive(Debug, Clone, Serialize)]
pub struct Finding {
    /// A stable key.
    pub id: &'static str,
    /// What is compared, naming the configuration taken.
    pub finding: String,
    /// The unit of the values.
    pub unit: &'static str,
    /// The paper's statement...
    pub paper: String,
    /// ... and where it is.
    pub paper_source: &'static str,
    /// The transport run's value.
    pub transport: Reading,
    /// How the transport stands against the paper.
    pub transport_vs_paper: Verdict,
    /// How the transport was judged against the paper.
    pub rule: String,
    /// Each model run's value, in the order of the runs.
    pub models: Vec<ModelReading>,
}

/// The configurations the findings take from a plan: the fraction and divergence nearest the
/// paper's.
#[derive(Debug, Clone, Copy)]
pub(super) struct Picks {
    pub full: f64,
    pub lowest: f64,
    pub divergence_deg: f64,
    pub fig7_divergence_deg: f64,
}

impl Picks {
    pub fn of(run: &CurvesRun) -> Self {
        let fractions = || run.fractions.iter().copied();
        let divergences = || run.divergences_deg.iter().copied();
        Picks {
            full: fractions().fold(f64::NAN, f64::max),
            lowest: nearest(fractions(), PAPER_LOWEST_FRACTION).unwrap_or(f64::NAN),
            divergence_deg: nearest(divergences(), PAPER_DIVERGENCE_DEG).unwrap_or(f64::NAN),
            fig7_divergence_deg: nearest(divergences(), FIG7_DIVERGENCE_DEG).unwrap_or(f64::NAN),
        }
    }
}

/// "100 % and 7.6°", saying where the plan's nearest differs from what the paper states.
fn configuration_name(fraction: f64, paper_fraction: f64, divergence_deg: f64) -> String {
    let mut s = format!("{} % and {}°", num(100.0 * fraction), num(divergence_deg));
    let mut differs = Vec::new();
    if fraction != paper_fraction {
        differs.push(format!("{} %", num(100.0 * paper_fraction)));
    }
    if divergence_deg != PAPER_DIVERGENCE_DEG {
        differs.push(format!("{}°", num(PAPER_DIVERGENCE_DEG)));
    }
    if !differs.is_empty() {
        s.push_str(&format!(" (the plan's nearest to the paper's {})", differs.join(", ")));
    }
    s
}

/// The findings of `transport`, with each model run beside it.
pub(super) fn findings(transport: &CurvesRun, models: &[CurvesRun]) -> Vec<Finding> {
    let p = Picks::of(transport);
    let mut out = vec![
        dd_finding("dd_full_intensity", transport, models, p.full, p.divergence_deg, 1.0, PAPER_DD_FULL_AL),
        dd_finding(
            "dd_lowest_intensity",
            transport,
            models,
            p.lowest,
            p.divergence_deg,
            PAPER_LOWEST_FRACTION,
            PAPER_DD_LOWEST_AL,
        ),
    ];
    out.push(finding_with(
        "dd_spread_over_divergence",
        format!("spread of DD over divergence at {} % (max − min)", num(100.0 * p.full)),
        "AL",
        format!("more than {} AL, DD falling with divergence", num(PAPER_SPREAD_AL)),
        "Section III, Fig. 6(b) (3.8°–29.9°)",
        transport,
        models,
        &|run| spread(run, p.full),
        &|t| spread_verdict(t),
        "agrees: the interval lies above 1 AL and the DD at the largest divergence is below the smallest's; \
         consistent: it reaches above 1 AL",
    ));
    out.push(finding_with(
        "negative_contrast_zone",
        format!("negative-contrast zone at {}", configuration_name(p.full, 1.0, p.divergence_deg)),
        "AL",
        format!("C < 0 within about {} AL", num(PAPER_NEGATIVE_AL)),
        "Section III, Figs. 5(f), 7",
        transport,
        models,
        &|run| negative_zone(run, p.full, p.divergence_deg),
        &|t| negative_verdict(t, transport.al(PAPER_STEP_M)),
        &format!(
            "agrees: {} AL lies within the interval widened by the paper's 0.1 m step ({} AL)",
            num(PAPER_NEGATIVE_AL),
            num(transport.al(PAPER_STEP_M))
        ),
    ));
    out.push(finding_with(
        "full_dof",
        format!("full DOF at {}", configuration_name(p.full, 1.0, p.divergence_deg)),
        "",
        "full DOF: no distance within the DD below the threshold (the negative zone still detectable)".into(),
        "Section III, Figs. 7, 9",
        transport,
        models,
        &|run| full_dof(run, p.full, p.divergence_deg),
        &|t| match t.holds {
            Some(true) => Verdict::Agrees,
            Some(false) => Verdict::Disagrees,
            None => Verdict::Undetermined,
        },
        "agrees: every plan distance up to the DD has |C| ≥ C_th and E ≥ E_th, as the paper judged its 0.1 m \
         samples",
    ));
    out.push(finding_with(
        "near_contrast_vs_intensity",
        format!(
            "near-area contrast (mean C over {}–{} AL) from {} % to {} % at {}°",
            num(NEAR_AREA_AL.0),
            num(NEAR_AREA_AL.1),
            num(100.0 * p.lowest),
            num(100.0 * p.full),
            num(p.fig7_divergence_deg)
        ),
        "%",
        "falls with increasing intensity".into(),
        "Section III, Fig. 7",
        transport,
        models,
        &|run| near_trend(run, p.lowest, p.full, p.fig7_divergence_deg),
        &|t| match (t.value, t.low, t.high) {
            (Some(_), Some(_), Some(hi)) if hi < 0.0 => Verdict::Agrees,
            (Some(_), Some(lo), Some(hi)) if lo <= 0.0 && hi >= 0.0 && (lo < 0.0 || hi > 0.0) => {
                Verdict::Undetermined
            }
            (Some(_), Some(_), Some(_)) => Verdict::Disagrees,
            _ => Verdict::Undetermined,
        },
        "agrees: the change's interval lies below 0",
    ));
    out
}

/// A finding computed by `read` on every run; the transport judged by `judge`.
#[allow(clippy::too_many_arguments)]
fn finding_with(
    id: &'static str,
    finding: String,
    unit: &'static str,
    paper: String,
    paper_source: &'static str,
    transport: &CurvesRun,
    models: &[CurvesRun],
    read: &dyn Fn(&CurvesRun) -> Reading,
    judge: &dyn Fn(&Reading) -> Verdict,
    rule: &str,
) -> Finding {
    let t = read(transport);
    let transport_vs_paper = if t.available { judge(&t) } else { Verdict::Undetermined };
    let models = models
        .iter()
        .map(|m| {
            let reading = read(m);
            ModelReading {
                scattering: m.scattering.clone(),
                vs_transport: model_vs_transport(&t, &reading),
                reading,
            }
        })
        .collect();
    Finding {
        id,
        finding,
        unit,
        paper,
        paper_source,
        transport: t,
        transport_vs_paper,
        rule: rule.to_string(),
        models,
    }
}

/// A model's reading against the transport's: inside its interval or within
/// [`MODEL_TOLERANCE`]; against an "at least" bound, consistent when not below it; a trend
/// (`holds`) must match.
fn model_vs_transport(t: &Reading, m: &Reading) -> Verdict {
    if !t.available || !m.available {
        return Verdict::Undetermined;
    }
    if let (Some(a), Some(b)) = (t.holds, m.holds)
        && a != b
    {
        return Verdict::Disagrees;
    }
    match (t.value, m.value) {
        (None, None) => Verdict::Agrees,
        (None, Some(_)) | (Some(_), None) => Verdict::Disagrees,
        (Some(tv), Some(mv)) => {
            // Below 1e-9 of the scale is rounding, not a difference (C does not depend on I).
            let slack = 1e-9 * tv.abs().max(mv.abs()).max(1.0);
            let inside = t.low.zip(t.high).is_some_and(|(lo, hi)| mv >= lo - slack && mv <= hi + slack);
            let near = (mv - tv).abs() <= MODEL_TOLERANCE * tv.abs() + slack;
            match (t.at_least, m.at_least) {
                (true, _) if mv >= t.low.unwrap_or(tv) - slack => Verdict::Consistent,
                (true, _) => Verdict::Disagrees,
                (false, true) if t.high.unwrap_or(tv) >= mv - slack => Verdict::Consistent,
                (false, true) => Verdict::Disagrees,
                (false, false) if inside || near => Verdict::Agrees,
                (false, false) => Verdict::Disagrees,
            }
        }
    }
}

/// `a … b` of a value with its interval, or the value alone where the interval is nothing.
fn with_interval(v: f64, lo: f64, hi: f64, unit: &str) -> String {
    let u = if unit.is_empty() { String::new() } else { format!(" {unit}") };
    if lo == v && hi == v {
        format!("{}{u}", num(v))
    } else {
        format!("{}{u} ({} … {})", num(v), num(lo), num(hi))
    }
}

/// The DD row of (`fraction`, `divergence_deg`) against the paper's `paper_al` at its
/// `paper_fraction`.
fn dd_finding(
    id: &'static str,
    transport: &CurvesRun,
    models: &[CurvesRun],
    fraction: f64,
    divergence_deg: f64,
    paper_fraction: f64,
    paper_al: f64,
) -> Finding {
    finding_with(
        id,
        format!("DD at {}", configuration_name(fraction, paper_fraction, divergence_deg)),
        "AL",
        format!("{} AL", num(paper_al)),
        "Section III, Fig. 6(b)",
        transport,
        models,
        &|run| dd(run, fraction, divergence_deg),
        &|t| match (t.value, t.low, t.high, t.at_least) {
            (Some(_), Some(lo), _, true) => {
                if paper_al >= lo {
                    Verdict::Consistent
                } else {
                    Verdict::Disagrees
                }
            }
            (Some(_), Some(lo), Some(hi), false) if paper_al >= lo && paper_al <= hi => Verdict::Agrees,
            _ => Verdict::Disagrees,
        },
        &format!("agrees: {} AL lies within the transport's ∓2σ interval", num(paper_al)),
    )
}

/// The DD of a configuration [AL], with its interval; "at least" the last distance where the
/// target is still detectable there.
pub(super) fn dd(run: &CurvesRun, fraction: f64, divergence_deg: f64) -> Reading {
    let Some(c) = run.configuration(fraction, divergence_deg) else {
        return Reading::missing("not in the plan");
    };
    let Some(m) = c.detection_distance_m else {
        return Reading { available: true, ..Reading::missing("nothing detectable") };
    };
    let v = run.al(m);
    let lo = c.detection_distance_low_m.map_or(v, |x| run.al(x));
    let hi = c.detection_distance_high_m.map_or(v, |x| run.al(x));
    if c.beyond_last_distance {
        return Reading::value(
            v,
            (lo.min(v), hi.max(v)),
            true,
            format!("at least {} AL (C ≥ C_th at the plan's last distance)", num(v)),
        );
    }
    Reading::value(v, (lo, hi), false, with_interval(v, lo, hi, "AL"))
}

/// The spread (max − min) of the DD over the plan's divergences at `fraction` [AL], its
/// interval from the two ends' (σ of each from its ∓2σ interval, added in quadrature), and
/// whether the DD falls from the smallest divergence to the largest.
fn spread(run: &CurvesRun, fraction: f64) -> Reading {
    let mut divergences = run.divergences_deg.clone();
    divergences.sort_by(f64::total_cmp);
    if divergences.len() < 2 {
        return Reading::missing("needs two divergences in the plan");
    }
    let dds: Vec<Reading> = divergences.iter().map(|&p| dd(run, fraction, p)).collect();
    if dds.iter().any(|r| r.value.is_none()) {
        return Reading { available: true, ..Reading::missing("a divergence has nothing detectable") };
    }
    let value = |r: &Reading| r.value.unwrap_or(f64::NAN);
    let (imax, imin) = (0..dds.len()).fold((0, 0), |(a, b), i| {
        (
            if value(&dds[i]) > value(&dds[a]) { i } else { a },
            if value(&dds[i]) < value(&dds[b]) { i } else { b },
        )
    });
    let sigma = |r: &Reading| (r.high.unwrap_or(0.0) - r.low.unwrap_or(0.0)) / (2.0 * SIGMAS);
    let s = value(&dds[imax]) - value(&dds[imin]);
    let se = sigma(&dds[imax]).hypot(sigma(&dds[imin]));
    let falling = value(&dds[dds.len() - 1]) < value(&dds[0]);
    let range = format!("over {}°–{}°", num(divergences[0]), num(divergences[divergences.len() - 1]));
    let trend = if falling { "falling with divergence" } else { "not falling with divergence" };
    let at_least = dds[imax].at_least;
    if dds[imin].at_least {
        return Reading {
            available: true,
            holds: Some(falling),
            ..Reading::missing(format!(
                "every DD is only a bound (at least the plan's last distance) {range}"
            ))
        };
    }
    let (lo, hi) = ((s - SIGMAS * se).max(0.0), s + SIGMAS * se);
    let text = if at_least {
        format!("at least {} AL {range}, {trend}", num(s))
    } else {
        format!("{} {range}, {trend}", with_interval(s, lo, hi, "AL"))
    };
    Reading { holds: Some(falling), ..Reading::value(s, (lo, hi), at_least, text) }
}

fn spread_verdict(t: &Reading) -> Verdict {
    let falling = t.holds == Some(true);
    match (t.value, t.low, t.high) {
        (Some(_), _, _) if !falling => Verdict::Disagrees,
        (Some(_), Some(lo), _) if lo > PAPER_SPREAD_AL => Verdict::Agrees,
        (Some(_), _, Some(hi)) if hi > PAPER_SPREAD_AL || t.at_least => Verdict::Consistent,
        _ => Verdict::Disagrees,
    }
}

/// `C` of `points` moved by `k` standard errors, as curve points judged on contrast alone.
fn shifted(points: &[&PointRow], k: f64) -> Vec<CurvePoint> {
    points
        .iter()
        .filter_map(|p| {
            p.contrast
                .map(|c| CurvePoint::contrast_only(p.distance_m, c + k * p.contrast_stderr.unwrap_or(0.0)))
        })
        .collect()
}

/// Where `C < 0` next to the camera ends [AL], with the interval that `C ± 2σ` gives; the
/// range over every configuration of the run in the text.
fn negative_zone(run: &CurvesRun, fraction: f64, divergence_deg: f64) -> Reading {
    let points = run.curve(fraction, divergence_deg);
    if points.is_empty() {
        return Reading::missing("not in the plan");
    }
    let ends = |k: f64| analyse(&shifted(&points, k), run.c_th).negative_contrast_until_m;
    let Some(v) = ends(0.0) else {
        return Reading {
            available: true,
            ..Reading::missing(format!("C ≥ 0 at the nearest distance, {} m", num(points[0].distance_m)))
        };
    };
    // C + 2σ turns non-negative first; where it is not negative even at the nearest distance
    // the zone may end anywhere before it.
    let lo = ends(SIGMAS).map_or(0.0, |m| run.al(m));
    let hi = ends(-SIGMAS).map_or(v, |m| run.al(m));
    let v = run.al(v);
    let all: Vec<f64> = run.configurations.iter().filter_map(|c| c.negative_contrast_until_al).collect();
    let mut text = with_interval(v, lo, hi, "AL");
    if all.len() > 1 {
        let (a, b) = all.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        text.push_str(&format!("; {}–{} AL over {} configurations", num(a), num(b), all.len()));
    }
    Reading::value(v, (lo, hi), false, text)
}

fn negative_verdict(t: &Reading, step_al: f64) -> Verdict {
    match (t.low, t.high) {
        (Some(lo), Some(hi)) if PAPER_NEGATIVE_AL >= lo - step_al && PAPER_NEGATIVE_AL <= hi + step_al => {
            Verdict::Agrees
        }
        _ => Verdict::Disagrees,
    }
}

/// Whether every plan distance up to the DD is detectable (`|C| ≥ C_th`, `E ≥ E_th`), the
/// paper's reading of its samples; how many configurations of the run have it in the text.
fn full_dof(run: &CurvesRun, fraction: f64, divergence_deg: f64) -> Reading {
    let Some(c) = run.configuration(fraction, divergence_deg) else {
        return Reading::missing("not in the plan");
    };
    let failing = |fraction: f64, divergence_deg: f64| -> Option<Vec<(f64, f64)>> {
        let c = run.configuration(fraction, divergence_deg)?;
        let dd = c.detection_distance_m?;
        Some(
            run.curve(fraction, divergence_deg)
                .into_iter()
                .filter(|p| p.distance_m <= dd)
                .filter(|p| !p.contrast.is_some_and(|c| c.abs() >= run.c_th) || p.e_rsum_lx < run.e_th_lx)
                .map(|p| (p.distance_m, p.contrast.unwrap_or(f64::NAN)))
                .collect(),
        )
    };
    let full_count = run
        .configurations
        .iter()
        .filter(|c| failing(c.intensity_fraction, c.divergence_deg).is_some_and(|f| f.is_empty()))
        .count();
    let of_all = format!("; full in {full_count} of {} configurations", run.configurations.len());
    let Some(fails) = failing(fraction, divergence_deg) else {
        return Reading {
            available: true,
            holds: Some(false),
            ..Reading::missing(format!("nothing detectable{of_all}"))
        };
    };
    let within = run
        .curve(fraction, divergence_deg)
        .iter()
        .filter(|p| c.detection_distance_m.is_some_and(|d| p.distance_m <= d))
        .count();
    let text = if fails.is_empty() {
        format!("full: all {within} distances up to the DD detectable{of_all}")
    } else {
        let list: Vec<String> =
            fails.iter().map(|(d, c)| format!("C = {} at {} AL", num(*c), num(run.al(*d)))).collect();
        format!(
            "not full: {} of {within} distances up to the DD below threshold ({}){of_all}",
            fails.len(),
            list.join(", ")
        )
    };
    Reading { available: true, holds: Some(fails.is_empty()), ..Reading::missing(text) }
}

/// The change of the mean `C` over the near area ([`NEAR_AREA_AL`]) from the `low` fraction
/// to the `high` one at `divergence_deg`, in % of the low fraction's, with its ∓2σ interval.
/// Where the two fractions share one transport solution (every `C` the same bits) the change
/// is exactly 0.
fn near_trend(run: &CurvesRun, low: f64, high: f64, divergence_deg: f64) -> Reading {
    if low == high {
        return Reading::missing("needs two intensity fractions in the plan");
    }
    let near = |fraction: f64| -> Vec<(f64, f64)> {
        run.curve(fraction, divergence_deg)
            .into_iter()
            .filter(|p| (NEAR_AREA_AL.0..=NEAR_AREA_AL.1).contains(&run.al(p.distance_m)))
            .filter_map(|p| p.contrast.map(|c| (c, p.contrast_stderr.unwrap_or(0.0))))
            .collect()
    };
    let (a, b) = (near(low), near(high));
    if a.is_empty() || a.len() != b.len() {
        return Reading::missing(format!(
            "no plan distance in {}–{} AL at both fractions",
            num(NEAR_AREA_AL.0),
            num(NEAR_AREA_AL.1)
        ));
    }
    let n = a.len() as f64;
    let mean = |v: &[(f64, f64)]| v.iter().map(|x| x.0).sum::<f64>() / n;
    let se = |v: &[(f64, f64)]| v.iter().map(|x| x.1 * x.1).sum::<f64>().sqrt() / n;
    let (ma, mb) = (mean(&a), mean(&b));
    if ma == 0.0 {
        return Reading::missing("the mean near-area contrast is 0 at the lower fraction");
    }
    let shared = a.iter().zip(&b).all(|(x, y)| x.0.to_bits() == y.0.to_bits());
    let change = 100.0 * (mb - ma) / ma.abs();
    // The ratio's error to first order; none where one solution serves both fractions.
    let sigma =
        if shared { 0.0 } else { 100.0 * (se(&b).powi(2) + (mb / ma * se(&a)).powi(2)).sqrt() / ma.abs() };
    let (lo, hi) = (change - SIGMAS * sigma, change + SIGMAS * sigma);
    let mut text = format!(
        "{} % (C̄ {} → {} over {} distances)",
        if shared { num(change) } else { with_interval(change, lo, hi, "").trim().to_string() },
        num(ma),
        num(mb),
        a.len()
    );
    if shared {
        text.push_str(": exactly, one transport solution scaled (light is linear in intensity)");
    }
    Reading { holds: None, ..Reading::value(change, (lo, hi), false, text) }
}

/// The findings as a Markdown table (README, findings.md).
pub(super) fn markdown(findings: &[Finding], models: &[String]) -> String {
    let (header, rows) = table(findings, models);
    let esc = |s: &str| s.replace('|', "\\|");
    let mut md = format!("| {} |\n|{}\n", header.join(" | "), "---|".repeat(header.len()));
    for r in rows {
        md.push_str(&format!("| {} |\n", r.iter().map(|c| esc(c)).collect::<Vec<_>>().join(" | ")));
    }
    md
}

/// The findings table: a header and a row a finding, with two columns for each of `models`
/// (the scattering models, as [`super::Compared::models`]).
pub fn table(findings: &[Finding], models: &[String]) -> (Vec<String>, Vec<Vec<String>>) {
    let mut header =
        vec!["finding".to_string(), "paper".into(), "transport (∓2σ)".into(), "transport vs paper".into()];
    for m in models {
        header.push(format!("model {m}"));
        header.push(format!("{m} vs transport"));
    }
    let rows = findings
        .iter()
        .map(|f| {
            let mut row = vec![
                f.finding.clone(),
                f.paper.clone(),
                f.transport.text.clone(),
                f.transport_vs_paper.word().into(),
            ];
            for name in models {
                match f.models.iter().find(|m| &m.scattering == name) {
                    Some(m) => {
                        row.push(m.reading.text.clone());
                        row.push(m.vs_transport.word().into());
                    }
                    None => row.extend(["—".to_string(), Verdict::Undetermined.word().into()]),
                }
            }
            row
        })
        .collect();
    (header, rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(v: f64, lo: f64, hi: f64, at_least: bool) -> Reading {
        Reading::value(v, (lo, hi), at_least, String::new())
    }

    #[test]
    fn a_model_is_judged_against_the_transports_interval_or_tolerance() {
        let t = r(7.0, 6.5, 7.4, false);
        assert_eq!(model_vs_transport(&t, &r(7.35, 7.35, 7.35, false)), Verdict::Agrees);
        // Outside the interval but within 10 %.
        assert_eq!(model_vs_transport(&t, &r(7.6, 7.6, 7.6, false)), Verdict::Agrees);
        assert_eq!(model_vs_transport(&t, &r(7.8, 7.8, 7.8, false)), Verdict::Disagrees);
        // Against a bound: not below it.
        let bound = r(8.57, 8.4, 8.57, true);
        assert_eq!(model_vs_transport(&bound, &r(9.0, 9.0, 9.0, false)), Verdict::Consistent);
        assert_eq!(model_vs_transport(&bound, &r(6.0, 6.0, 6.0, false)), Verdict::Disagrees);
        // A change of exactly 0 against a rounding of 0.
        assert_eq!(
            model_vs_transport(&r(0.0, 0.0, 0.0, false), &r(1e-13, 1e-13, 1e-13, false)),
            Verdict::Agrees
        );
        assert_eq!(model_vs_transport(&Reading::missing("x"), &t), Verdict::Undetermined);
    }

    #[test]
    fn the_spread_needs_a_fall_and_more_than_one_al() {
        let falling = |v: f64, lo: f64, hi: f64| Reading { holds: Some(true), ..r(v, lo, hi, false) };
        assert_eq!(spread_verdict(&falling(1.5, 1.2, 1.8)), Verdict::Agrees);
        assert_eq!(spread_verdict(&falling(0.9, 0.6, 1.2)), Verdict::Consistent);
        assert_eq!(spread_verdict(&falling(0.5, 0.3, 0.7)), Verdict::Disagrees);
        assert_eq!(
            spread_verdict(&Reading { holds: Some(false), ..r(1.5, 1.2, 1.8, false) }),
            Verdict::Disagrees
        );
    }
}
