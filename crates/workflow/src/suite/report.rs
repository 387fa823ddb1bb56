//! The suite's error maps (one a reading and quantity) and its HTML report.

use uwllf_report::{Figure, Heatmap, NoteKind, Plot, Report, num, render_figure};

use super::{ConfigurationRun, Failure, Summary, Tally};
use crate::check::{AGREEMENT, QUANTITIES, READINGS, point};
use crate::error::Result;

/// The error maps: one a reading and quantity, rows the scenarios (bottom to top in the
/// suite's order), columns the ranges in AL, colour `|model − MC| / |MC|` on a log scale.
pub(crate) fn maps(done: &[ConfigurationRun]) -> Result<Vec<Figure>> {
    let mut xs: Vec<f64> = done.iter().flat_map(|d| d.rows.iter().map(|r| r.range_al)).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs().max(1.0));
    let ys: Vec<f64> = (1..=done.len()).map(|i| i as f64).collect();
    let legend: Vec<String> =
        done.iter().enumerate().map(|(i, d)| format!("{} = {}", i + 1, d.configuration.name)).collect();
    let mut out = Vec::new();
    for (k, reading) in READINGS.iter().enumerate() {
        for q in &QUANTITIES {
            let mut values = vec![f64::NAN; xs.len() * ys.len()];
            for (iy, d) in done.iter().enumerate() {
                for row in &d.rows {
                    let Some(ix) =
                        xs.iter().position(|&x| (x - row.range_al).abs() <= 1e-9 * x.abs().max(1.0))
                    else {
                        continue;
                    };
                    if let Some(e) = point(row, q, k).relative_error() {
                        // A perfect match still shows: the colour bar starts at 0.1 %.
                        values[iy * xs.len() + ix] = e.abs().max(1e-3);
                    }
                }
            }
            let map = Heatmap {
                title: format!("{}: {} against Monte Carlo", reading.name, q.name),
                x_label: "range [AL of c_ref]".into(),
                y_label: "scenario (see the caption)".into(),
                color_label: "|model − MC| / |MC|".into(),
                xs: xs.clone(),
                ys: ys.clone(),
                values,
                x_log: false,
                y_log: false,
                log_color: true,
                color_range: Some((1e-2, 10.0)),
                contours: Vec::new(),
                markers: Vec::new(),
                overlays: Vec::new(),
                categorical: None,
                ..Default::default()
            };
            let name = format!("{}-{}", reading.name, q.key);
            let caption = format!(
                "{}, {}: relative error against Monte Carlo (log colour, 1 % to ×10; {:.0} % is the agreement \
                 line); no colour: no value. Rows: {}",
                reading.name,
                q.name,
                100.0 * AGREEMENT,
                legend.join(", ")
            );
            out.push(render_figure(&name, &caption, Plot::Heat(map))?);
        }
    }
    Ok(out)
}

/// A relative error in words: a percentage, or the ratio `×q` where the model is more than
/// twice Monte Carlo.
fn pct(x: Option<f64>) -> String {
    match x {
        None => "–".into(),
        Some(e) if e > 1.0 => format!("×{}", num(1.0 + e)),
        Some(e) => format!("{:+.0} %", 100.0 * e),
    }
}

pub(crate) fn report(
    done: &[ConfigurationRun],
    failures: &[Failure],
    summary: &Summary,
    maps: &[Figure],
    effort: &str,
    wall: f64,
) -> String {
    let mut r = Report::new("uwllf validate --suite");
    let readings: Vec<String> = READINGS.iter().map(|x| format!("{} ({})", x.name, x.description)).collect();
    r.paragraph(&format!(
        "Every reading of the analytic model — {} — against Monte Carlo photon transport over {} scenarios \
         and their ranges, {effort} (one run a range with the board, one for the background), \
         {wall:.1} s in all. Relative error: (model − MC) / |MC|. A reading holds at a point where it is \
         within {:.0} % and the Monte Carlo value is known well enough to tell; it fails where it is off by \
         more even allowing 2 standard errors or the largest path's share (as in uwllf validate).",
        readings.join("; "),
        done.len(),
        100.0 * AGREEMENT
    ));
    if !failures.is_empty() {
        r.heading("Scenarios that failed");
        for f in failures {
            r.note(&format!("{} ({}): {}", f.scenario, f.file, f.error), NoteKind::Warning);
        }
    }
    let worst_cells = |t: &Tally, with_place: bool| -> Vec<String> {
        t.worst
            .iter()
            .map(|w| {
                if with_place && w.relative_error.is_some() {
                    format!("{} ({}, {} AL)", pct(w.relative_error), w.scenario, num(w.range_al))
                } else {
                    pct(w.relative_error)
                }
            })
            .collect()
    };
    let q_names: Vec<String> = QUANTITIES.iter().map(|q| format!("worst {}", q.name)).collect();
    r.heading("Summary per reading");
    let mut header: Vec<&str> =
        vec!["reading", "points", "within 10 %", "share", "holds", "fails", "undecided"];
    header.extend(q_names.iter().map(String::as_str));
    let body: Vec<Vec<String>> = summary
        .per_reading
        .iter()
        .map(|s| {
            let t = &s.tally;
            let mut row = vec![
                s.reading.to_string(),
                t.points.to_string(),
                t.within.to_string(),
                s.share_within.map_or("–".into(), |x| format!("{:.0} %", 100.0 * x)),
                t.holds.to_string(),
                t.fails.to_string(),
                t.undecided.to_string(),
            ];
            row.extend(worst_cells(t, true));
            row
        })
        .collect();
    r.table(&header, &body);

    r.heading("Per reading and scenario");
    let mut header: Vec<&str> = vec!["reading", "scenario", "within 10 %", "holds", "fails"];
    header.extend(q_names.iter().map(String::as_str));
    let body: Vec<Vec<String>> = summary
        .per_scenario
        .iter()
        .map(|s| {
            let t = &s.tally;
            let mut row = vec![
                s.reading.to_string(),
                s.scenario.clone(),
                s.share_within.map_or("–".into(), |x| format!("{:.0} % of {}", 100.0 * x, t.points)),
                t.holds.to_string(),
                t.fails.to_string(),
            ];
            row.extend(worst_cells(t, false));
            row
        })
        .collect();
    r.table(&header, &body);

    r.heading("Detection distance");
    r.paragraph(
        "Monte Carlo's detection distance is interpolated between the sampled ranges, with the interval \
         from |C| moved by ∓2 standard errors; where the target is still detectable at the last range, it \
         is at least that range. The readings' come from the model's own scan (docs/model.md §7).",
    );
    let dd = |v: Option<f64>| v.map_or("none".to_string(), |x| format!("{} m", num(x)));
    let mut header: Vec<String> =
        ["scenario", "pool", "ranges [AL]", "Monte Carlo DD", "Monte Carlo DD [AL]"]
            .map(String::from)
            .to_vec();
    header.extend(READINGS.iter().map(|x| format!("{} DD", x.name)));
    let body: Vec<Vec<String>> = done
        .iter()
        .map(|d| {
            let det = &d.detection;
            let rows = &d.rows;
            let mut row = vec![
                d.configuration.name.clone(),
                if d.configuration.pool { "yes".into() } else { "no".into() },
                format!(
                    "{} … {} ({})",
                    num(rows[0].range_al),
                    num(rows[rows.len() - 1].range_al),
                    rows.len()
                ),
                det.monte_carlo_text(),
                if det.beyond_last_range {
                    format!("≥ {}", num(d.last_range_al))
                } else {
                    d.monte_carlo_dd_al.map_or("none".into(), num)
                },
            ];
            row.extend(det.models_m.iter().map(|x| dd(*x)));
            row
        })
        .collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    r.table(&header, &body);

    r.heading("Error maps");
    for m in maps {
        r.figure(&m.svg, &m.caption);
    }
    r.heading("Scenarios");
    let body: Vec<Vec<String>> = done
        .iter()
        .enumerate()
        .map(|(i, d)| {
            vec![
                (i + 1).to_string(),
                d.configuration.name.clone(),
                d.scenario_name.clone(),
                d.configuration.file.display().to_string(),
                format!("{:.1} s", d.wall_s),
            ]
        })
        .collect();
    r.table(&["row", "name", "scenario", "file", "wall"], &body);
    r.to_html()
}
