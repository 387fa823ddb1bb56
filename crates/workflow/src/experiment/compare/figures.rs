//! The comparison's figures, from the transport curves run (error bars ±2σ) with the model
//! runs' curves beside it and the paper's stated values marked: `C` against distance per
//! intensity at the paper's divergence (cf. paper Fig. 7, whose curves are these), the
//! near-area contrast against intensity (Fig. 7's statement), and the DD against divergence
//! per intensity (cf. paper Fig. 6(b)).

use uwllf_report::{LinePlot, Marker, Plot, RefLine, Series, SeriesKind, Style, num};

use super::findings::{self, NEAR_AREA_AL, PAPER_NEGATIVE_AL, Picks};
use super::run::CurvesRun;
use crate::check::SIGMAS;
use crate::error::Result;
use crate::figures::{Figure, render_figure};

/// The paper's DD points (Section III): (divergence [deg], DD [AL], label).
const PAPER_DD: [(f64, f64, &str); 2] =
    [(7.6, 7.9, "paper: 7.9 AL at 100 %, 7.6°"), (7.6, 6.8, "paper: 6.8 AL at 1 %, 7.6°")];
/// Palette index of the paper's marks.
const PAPER_COLOR: usize = 6;

/// How a model run's curves are drawn: solid for the first, dashed for the next.
fn model_kind(k: usize) -> SeriesKind {
    if k == 0 { SeriesKind::Line } else { SeriesKind::Dashed }
}

fn plot(title: String, x: &str, y: &str) -> LinePlot {
    LinePlot { title, x_label: x.into(), y_label: y.into(), ..Default::default() }
}

/// The fractions whose curves differ at `divergence_deg`, each with the fractions it stands
/// for: where every fraction's `C` is the same (one solution scaled, or the model's `C` that
/// does not depend on the intensity) one curve is drawn for all.
fn distinct_curves(run: &CurvesRun, divergence_deg: f64) -> Vec<(f64, String)> {
    let contrast = |f: f64| -> Vec<u64> {
        run.curve(f, divergence_deg).iter().map(|p| p.contrast.unwrap_or(f64::NAN).to_bits()).collect()
    };
    let first = run.fractions.first().copied().unwrap_or(1.0);
    let scale = 1e-12;
    let same = run.fractions.iter().all(|&f| {
        contrast(f).iter().zip(contrast(first)).all(|(a, b)| {
            let (a, b) = (f64::from_bits(*a), f64::from_bits(b));
            a == b || (a - b).abs() <= scale * a.abs().max(b.abs())
        })
    });
    if same {
        vec![(first, "every intensity".into())]
    } else {
        run.fractions.iter().map(|&f| (f, format!("{} %", num(100.0 * f)))).collect()
    }
}

/// The comparison's figures.
pub(super) fn figures(transport: &CurvesRun, models: &[CurvesRun]) -> Result<Vec<Figure>> {
    let p = Picks::of(transport);
    let c_th = transport.c_th;
    let errors = |run: &CurvesRun, f: f64, d: f64| -> Vec<f64> {
        run.curve(f, d).iter().map(|p| SIGMAS * p.contrast_stderr.unwrap_or(0.0)).collect()
    };
    let xs_al = |run: &CurvesRun, f: f64, d: f64| -> Vec<f64> {
        run.curve(f, d).iter().map(|p| run.al(p.distance_m)).collect()
    };
    let cs = |run: &CurvesRun, f: f64, d: f64| -> Vec<f64> {
        run.curve(f, d).iter().map(|p| p.contrast.unwrap_or(f64::NAN)).collect()
    };

    // C against distance at the paper's divergence.
    let mut c_plot = plot(
        format!("Contrast against distance at {}°, transport ±2σ and the models", num(p.divergence_deg)),
        "distance [AL] (1 AL = 0.7 m)",
        "apparent contrast C",
    );
    for (k, (f, label)) in distinct_curves(transport, p.divergence_deg).into_iter().enumerate() {
        let d = p.divergence_deg;
        c_plot.series.push(
            Series::new(
                format!("transport, {label}"),
                xs_al(transport, f, d),
                cs(transport, f, d),
                Style::new(k, SeriesKind::ErrorBars),
            )
            .with_errors(errors(transport, f, d)),
        );
    }
    for (j, m) in models.iter().enumerate() {
        for (k, (f, label)) in distinct_curves(m, p.divergence_deg).into_iter().enumerate() {
            let d = p.divergence_deg;
            c_plot.series.push(Series::new(
                format!("{}, {label}", m.scattering),
                xs_al(m, f, d),
                cs(m, f, d),
                Style::new(k + 3 + j, model_kind(j)),
            ));
        }
    }
    c_plot.hlines.push(RefLine::new(c_th, format!("C_th = {}", num(c_th))));
    c_plot.hlines.push(RefLine::new(0.0, ""));
    c_plot.vlines.push(RefLine::new(
        PAPER_NEGATIVE_AL,
        format!("paper: C < 0 within ≈ {} AL", num(PAPER_NEGATIVE_AL)),
    ));
    for (_, dd, label) in PAPER_DD {
        c_plot.markers.push(Marker::new(dd, c_th, label, PAPER_COLOR));
    }
    let last_al = transport.al(*transport.distances_m.last().unwrap_or(&0.0));
    let mut zoom = c_plot.clone();
    zoom.title = format!("The same near the threshold (C ≤ 1, distances over {} AL)", num(NEAR_AREA_AL.1));
    zoom.x_range = Some((NEAR_AREA_AL.1, last_al + 0.3));
    zoom.y_range = Some((-0.3, 1.0));
    let c_max = transport
        .points
        .iter()
        .filter_map(|p| p.contrast.map(|c| c + SIGMAS * p.contrast_stderr.unwrap_or(0.0)))
        .fold(1.0f64, f64::max);
    c_plot.y_range = Some((-1.2, c_max.min(20.0) * 1.05));

    // Near-area contrast against intensity.
    let d7 = p.fig7_divergence_deg;
    let mut near = plot(
        format!("Near-area contrast against intensity at {}° (paper: falls with intensity)", num(d7)),
        "intensity [% of full]",
        "apparent contrast C",
    );
    near.x_log = true;
    let near_distances: Vec<f64> = transport
        .distances_m
        .iter()
        .copied()
        .filter(|&d| (NEAR_AREA_AL.0..=NEAR_AREA_AL.1).contains(&transport.al(d)))
        .collect();
    let mut fractions = transport.fractions.clone();
    fractions.sort_by(f64::total_cmp);
    let at = |run: &CurvesRun, d: f64| -> Vec<(f64, f64)> {
        fractions
            .iter()
            .map(|&f| {
                run.curve(f, d7).into_iter().find(|p| p.distance_m == d).map_or((f64::NAN, 0.0), |p| {
                    (p.contrast.unwrap_or(f64::NAN), p.contrast_stderr.unwrap_or(0.0))
                })
            })
            .collect()
    };
    let pct: Vec<f64> = fractions.iter().map(|f| 100.0 * f).collect();
    for (k, &d) in near_distances.iter().enumerate() {
        let label = format!("{} AL", num(transport.al(d)));
        let v = at(transport, d);
        near.series.push(
            Series::new(
                format!("transport, {label}"),
                pct.clone(),
                v.iter().map(|x| x.0).collect(),
                Style::new(k, SeriesKind::ErrorBars),
            )
            .with_errors(v.iter().map(|x| SIGMAS * x.1).collect()),
        );
        for (j, m) in models.iter().enumerate() {
            near.series.push(Series::new(
                format!("{}, {label}", m.scattering),
                pct.clone(),
                at(m, d).iter().map(|x| x.0).collect(),
                Style::new(k, model_kind(j)),
            ));
        }
    }
    near.hlines.push(RefLine::new(c_th, format!("C_th = {}", num(c_th))));

    // DD against divergence per intensity.
    let mut dd = plot(
        "Detection distance against divergence per intensity".into(),
        "divergence [deg]",
        "detection distance [AL]",
    );
    let mut divergences = transport.divergences_deg.clone();
    divergences.sort_by(f64::total_cmp);
    // The DD [AL] and how far its interval reaches below and above, as the findings read it.
    let dd_of = |run: &CurvesRun, f: f64| -> Vec<(f64, f64, f64)> {
        divergences
            .iter()
            .map(|&d| {
                let r = findings::dd(run, f, d);
                r.value.map_or((f64::NAN, 0.0, 0.0), |v| (v, v - r.low.unwrap_or(v), r.high.unwrap_or(v) - v))
            })
            .collect()
    };
    for (k, &f) in fractions.iter().enumerate() {
        let label = format!("{} %", num(100.0 * f));
        let v = dd_of(transport, f);
        dd.series.push(
            Series::new(
                format!("transport, {label}"),
                divergences.clone(),
                v.iter().map(|x| x.0).collect(),
                Style::new(k, SeriesKind::ErrorBars),
            )
            .with_errors(v.iter().map(|x| x.1.max(x.2)).collect()),
        );
        for (j, m) in models.iter().enumerate() {
            dd.series.push(Series::new(
                format!("{}, {label}", m.scattering),
                divergences.clone(),
                dd_of(m, f).iter().map(|x| x.0).collect(),
                Style::new(k, model_kind(j)),
            ));
        }
    }
    for (div, al, label) in PAPER_DD {
        dd.markers.push(Marker::new(div, al, label, PAPER_COLOR));
    }
    dd.hlines.push(RefLine::new(last_al, "the plan's last distance: a DD here is a bound (at least)"));

    let models_line = if models.is_empty() {
        "No model run was given.".to_string()
    } else {
        let names: Vec<String> = models
            .iter()
            .enumerate()
            .map(|(j, m)| format!("{} {}", m.scattering, if j == 0 { "solid" } else { "dashed" }))
            .collect();
        format!("Models: {}.", names.join(", "))
    };
    Ok(vec![
        render_figure(
            "compare-contrast-vs-distance",
            &format!(
                "Contrast against distance at {}°: transport with ±2σ bars, the models' curves on the same plan, the \
                 paper's DD at C_th and its negative-contrast zone marked (cf. paper Fig. 7, curves per intensity). \
                 Where every intensity gives the same C (light is linear in intensity) one curve stands for all. {models_line}",
                num(p.divergence_deg)
            ),
            Plot::Line(c_plot),
        )?,
        render_figure(
            "compare-contrast-threshold",
            &format!("The contrast figure above, zoomed on the far end where C crosses C_th. {models_line}"),
            Plot::Line(zoom),
        )?,
        render_figure(
            "compare-near-contrast-vs-intensity",
            &format!(
                "Contrast against intensity at the plan's distances in the near area ({}–{} AL) at {}°, transport ±2σ \
                 and the models (colour per distance). The paper: \"with increasing light intensity, the apparent \
                 contrast in the near area is decreasing\" (cf. paper Fig. 7). {models_line}",
                num(NEAR_AREA_AL.0),
                num(NEAR_AREA_AL.1),
                num(d7)
            ),
            Plot::Line(near),
        )?,
        render_figure(
            "compare-dd-vs-divergence",
            &format!(
                "Detection distance against divergence per intensity (cf. paper Fig. 6(b)): transport with the wider \
                 side of its ∓2σ interval as bars, the models' on the same plan, the paper's stated DDs as stars. The \
                 paper: a spread of more than 1 AL over 3.8°–29.9°, falling with divergence. {models_line}"
            ),
            Plot::Line(dd),
        )?,
    ])
}
