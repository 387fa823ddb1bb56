//! The analysis's figures (docs/model.md §9): the paper's Figures 6(b) (detection distance
//! against divergence per intensity), 7 (contrast against distance per intensity at one
//! divergence) and 8 (per divergence at one intensity), measured with their standard errors
//! and, given a scenario, the model's curves dashed beside them.

use uwllf_report::{LinePlot, Plot, Series, SeriesKind, Style, num};
use uwllf_scenario::Loaded;

use super::analyze::{AnalyzeOptions, ConfigSummary, configurations, nearest};
use super::measure::Measured;
use super::model_for;
use crate::error::{Error, Result};
use crate::figures::{Figure, render_figure};

fn line_plot(title: &str, x: &str, y: &str) -> LinePlot {
    LinePlot { title: title.into(), x_label: x.into(), y_label: y.into(), ..Default::default() }
}

fn series(
    label: String,
    xs: Vec<f64>,
    ys: Vec<f64>,
    errs: Option<Vec<f64>>,
    color: usize,
    kind: SeriesKind,
) -> Series {
    Series { label, xs, ys, errs, style: Style { color, kind } }
}

/// The paper's Figures 6(b), 7 and 8 from the measurements, with the model's curves.
pub fn figures(
    measured: &[Measured],
    summaries: &[ConfigSummary],
    c_th: f64,
    c_ref: f64,
    loaded: Option<&Loaded>,
    m: &AnalyzeOptions,
) -> Result<Vec<Figure>> {
    let mut intensities: Vec<f64> = summaries.iter().map(|s| s.intensity_fraction).collect();
    intensities.sort_by(f64::total_cmp);
    intensities.dedup();
    let mut divergences: Vec<f64> = summaries.iter().map(|s| s.divergence_deg).collect();
    divergences.sort_by(f64::total_cmp);
    divergences.dedup();

    let mut fig6 =
        line_plot("Detection distance against divergence", "divergence [deg]", "detection distance [AL]");
    for (k, &f) in intensities.iter().enumerate() {
        let row: Vec<&ConfigSummary> = summaries.iter().filter(|s| s.intensity_fraction == f).collect();
        let xs: Vec<f64> = row.iter().map(|s| s.divergence_deg).collect();
        let label = format!("{} %", num(100.0 * f));
        fig6.series.push(series(
            format!("{label} measured"),
            xs.clone(),
            row.iter().map(|s| s.detection_distance_al.unwrap_or(f64::NAN)).collect(),
            None,
            k,
            SeriesKind::LineAndPoints,
        ));
        if loaded.is_some() {
            fig6.series.push(series(
                format!("{label} model"),
                xs,
                row.iter().map(|s| s.model_detection_distance_al.unwrap_or(f64::NAN)).collect(),
                None,
                k,
                SeriesKind::Dashed,
            ));
        }
    }

    let curve = |group: Vec<&Measured>, label: String, color: usize, plot: &mut LinePlot| -> Result<()> {
        if group.is_empty() {
            return Ok(());
        }
        let xs: Vec<f64> = group.iter().map(|g| g.distance_m * c_ref).collect();
        plot.series.push(series(
            format!("{label} measured"),
            xs,
            group.iter().map(|g| g.contrast).collect(),
            Some(group.iter().map(|g| g.contrast_stderr).collect()),
            color,
            SeriesKind::ErrorBars,
        ));
        if let Some(l) = loaded {
            let model = model_for(l, group[0].intensity_fraction, group[0].divergence_deg)?;
            let d0 = group[0].distance_m;
            let d1 = group[group.len() - 1].distance_m;
            let ranges: Vec<f64> = (0..=200).map(|i| d0 + (d1 - d0) * f64::from(i) / 200.0).collect();
            let c = model.curve(&ranges).map_err(Error::Refused)?;
            plot.series.push(series(
                format!("{label} model"),
                ranges.iter().map(|r| r * c_ref).collect(),
                c.iter().map(|e| e.contrast.unwrap_or(f64::NAN)).collect(),
                None,
                color,
                SeriesKind::Dashed,
            ));
        }
        Ok(())
    };
    let groups = configurations(measured);
    let p7 = nearest(divergences.iter().copied(), m.fig7_divergence_deg).unwrap_or(0.0);
    let mut fig7 = line_plot(
        &format!("Contrast against distance, divergence {}°", num(p7)),
        "distance [AL]",
        "apparent contrast C",
    );
    for (k, &f) in intensities.iter().enumerate() {
        let g = groups.get(&(f.to_bits(), p7.to_bits())).cloned().unwrap_or_default();
        curve(g, format!("{} %", num(100.0 * f)), k, &mut fig7)?;
    }
    let f8 = nearest(intensities.iter().copied(), m.fig8_intensity).unwrap_or(0.0);
    let mut fig8 = line_plot(
        &format!("Contrast against distance, intensity {} %", num(100.0 * f8)),
        "distance [AL]",
        "apparent contrast C",
    );
    for (k, &p) in divergences.iter().enumerate() {
        let g = groups.get(&(f8.to_bits(), p.to_bits())).cloned().unwrap_or_default();
        curve(g, format!("{}°", num(p)), k, &mut fig8)?;
    }
    for p in [&mut fig7, &mut fig8] {
        p.hlines.push(uwllf_report::RefLine { value: c_th, label: format!("C_th = {}", num(c_th)) });
        p.hlines.push(uwllf_report::RefLine { value: 0.0, label: String::new() });
        let hi =
            measured.iter().map(|m| m.contrast).filter(|c| c.is_finite()).fold(1.0f64, f64::max).min(20.0);
        p.y_range = Some((-1.2, hi * 1.1));
    }
    fig6.hlines.push(uwllf_report::RefLine { value: 7.9, label: "paper: 7.9 AL at 100 %, 7.6°".into() });
    Ok(vec![
        render_figure(
            "fig6b-dd-vs-divergence",
            "Detection distance against divergence per intensity, measured (solid) and the model's (dashed) (cf. paper Fig. 6(b)). Divergence in degrees (1° = 0.01745 rad).",
            Plot::Line(fig6),
        )?,
        render_figure(
            "fig7-contrast-vs-distance",
            "Contrast against distance per intensity at one divergence, with standard errors; the model dashed (cf. paper Fig. 7).",
            Plot::Line(fig7),
        )?,
        render_figure(
            "fig8-contrast-vs-distance",
            "Contrast against distance per divergence at one intensity; the model dashed (cf. paper Fig. 8). Divergence in degrees (1° = 0.01745 rad).",
            Plot::Line(fig8),
        )?,
    ])
}
