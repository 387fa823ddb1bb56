//! Heat maps: a grid of values coloured with viridis (or by category), with iso-lines,
//! markers and overlaid polylines.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::canvas::{Canvas, Frame, LegendEntry, Raster, Swatch, TEXT, Target, plot_err, text_style};
use crate::contour::iso_lines;
use crate::palette::{NO_DATA, Rgb, palette_color, viridis};
use crate::scale::{Scale, to_display};
use crate::{Error, Marker};

/// An iso-line of the heat map's values, drawn over the map with a white halo.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Contour {
    /// The value the line follows, in the units of the heat map's values.
    pub level: f64,
    /// Text drawn on the line and in the legend; may be empty.
    pub label: String,
    /// Palette index.
    pub color: usize,
}

impl Contour {
    /// An iso-line at `level`.
    pub fn new(level: f64, label: impl Into<String>, color: usize) -> Self {
        Contour { level, label: label.into(), color }
    }
}

/// A polyline drawn over a heat map (e.g. beam edges, level boundaries), in axis units.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Polyline {
    /// Vertices (x, y); points that cannot be shown break the line.
    pub points: Vec<(f64, f64)>,
    /// Legend text; may be empty.
    pub label: String,
    /// Palette index.
    pub color: usize,
}

/// A text drawn on a heat map at a point of its axes, on a translucent white box (e.g. the
/// name of a region).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Annotation {
    /// Where the text is centred, in axis units.
    pub x: f64,
    /// Where the text is centred, in axis units.
    pub y: f64,
    /// The text.
    pub text: String,
}

/// Why cells hold no value: each such cell may name a reason, drawn in the reason's colour
/// with the reason in the legend instead of "no data" (e.g. which threshold a design fails).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Gaps {
    /// One legend text and colour a reason.
    pub reasons: Vec<(String, Rgb)>,
    /// Per cell, row-major as the map's values: the index of its reason in `reasons`, or
    /// `None`. A reason counts only where the cell holds no value.
    pub of_cell: Vec<Option<usize>>,
}

/// A grid of values drawn as coloured cells.
///
/// Cell `(ix, iy)` is centred on (`xs[ix]`, `ys[iy]`) and reaches half way to its
/// neighbours (in display coordinates, so log-spaced centres give cells of equal width on a
/// log axis); the outer cells are as wide as their inner neighbour half-gap on both sides.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Heatmap {
    /// Title above the plot.
    pub title: String,
    /// X axis label, with its unit.
    pub x_label: String,
    /// Y axis label, with its unit.
    pub y_label: String,
    /// Colour-bar label: what the values are, with their unit.
    pub color_label: String,
    /// Column centres, finite and strictly increasing (positive on a log axis).
    pub xs: Vec<f64>,
    /// Row centres, finite and strictly increasing (positive on a log axis).
    pub ys: Vec<f64>,
    /// Row-major values, `values[iy * xs.len() + ix]`; NaN (or infinite) means no data.
    pub values: Vec<f64>,
    /// Logarithmic y axis.
    pub y_log: bool,
    /// Logarithmic x axis.
    pub x_log: bool,
    /// Colour by `log10` of the value; non-positive values then count as no data.
    pub log_color: bool,
    /// Values mapped to the ends of the colour map (beyond them the end colours are used);
    /// `None` spans the finite values.
    pub color_range: Option<(f64, f64)>,
    /// Iso-lines.
    pub contours: Vec<Contour>,
    /// Highlighted points.
    pub markers: Vec<Marker>,
    /// Lines drawn over the map.
    pub overlays: Vec<Polyline>,
    /// `Some(names)`: the values are category indices `0..names.len()`, drawn in palette
    /// colours with a legend of the names instead of a colour bar.
    pub categorical: Option<Vec<String>>,
    /// The colours of the categories, one a name; empty: the palette's.
    pub category_colors: Vec<Rgb>,
    /// The reasons of cells without a value (`None`: they are "no data").
    pub gaps: Option<Gaps>,
    /// Texts drawn on the map.
    pub annotations: Vec<Annotation>,
    /// One unit of x as long as one unit of y on screen (a map of a plane); the plotting
    /// area shrinks in one direction to keep it. Linear axes only.
    pub equal_scale: bool,
}

/// A validated heat map in display coordinates.
struct Grid {
    /// Column and row centres in display coordinates.
    cx: Vec<f64>,
    cy: Vec<f64>,
    /// Cell edges in display coordinates (`len + 1` each).
    ex: Vec<f64>,
    ey: Vec<f64>,
    /// Value in colour space (log10 with `log_color`), NaN where there is no data.
    field: Vec<f64>,
    /// Colour of each cell.
    colors: Vec<Rgb>,
    /// The colour scale; `None` for categorical maps or maps with no data at all.
    color_scale: Option<Scale>,
    missing: bool,
}

fn centres(what: &'static str, values: &[f64], log: bool) -> Result<Vec<f64>, Error> {
    let mut out = Vec::with_capacity(values.len());
    for (index, &value) in values.iter().enumerate() {
        if !value.is_finite() || out.last().is_some_and(|_| value <= values[index - 1]) {
            return Err(Error::NotIncreasing { what, index, value });
        }
        out.push(to_display(value, log).ok_or(Error::NonPositive { what, index, value })?);
    }
    Ok(out)
}

/// Cell edges half way between display-space centres.
fn edges(c: &[f64], log: bool) -> Vec<f64> {
    if c.len() == 1 {
        let half = if log || c[0] == 0.0 { 0.5 } else { 0.5 * c[0].abs() };
        return vec![c[0] - half, c[0] + half];
    }
    let n = c.len();
    let mut e = Vec::with_capacity(n + 1);
    e.push(c[0] - (c[1] - c[0]) / 2.0);
    e.extend(c.windows(2).map(|w| (w[0] + w[1]) / 2.0));
    e.push(c[n - 1] + (c[n - 1] - c[n - 2]) / 2.0);
    e
}

impl Heatmap {
    fn grid(&self) -> Result<Grid, Error> {
        if self.xs.is_empty() {
            return Err(Error::Empty("the heat map has no columns (xs is empty)"));
        }
        if self.ys.is_empty() {
            return Err(Error::Empty("the heat map has no rows (ys is empty)"));
        }
        let cells = self.xs.len() * self.ys.len();
        if self.values.len() != cells {
            return Err(Error::LengthMismatch {
                what: "heat map values (xs.len() × ys.len())".into(),
                expected: cells,
                got: self.values.len(),
            });
        }
        let cx = centres("xs", &self.xs, self.x_log)?;
        let cy = centres("ys", &self.ys, self.y_log)?;
        let (ex, ey) = (edges(&cx, self.x_log), edges(&cy, self.y_log));
        let field: Vec<f64> =
            self.values.iter().map(|&v| to_display(v, self.log_color).unwrap_or(f64::NAN)).collect();
        let gap = self.gap_colors(cells)?;
        let missing = field.iter().zip(&gap).any(|(v, g)| v.is_nan() && g.is_none());

        if let Some(names) = &self.categorical {
            if names.is_empty() {
                return Err(Error::Empty("the categorical heat map has no category names"));
            }
            if !self.category_colors.is_empty() && self.category_colors.len() != names.len() {
                return Err(Error::LengthMismatch {
                    what: "heat map category colours (one a category name)".into(),
                    expected: names.len(),
                    got: self.category_colors.len(),
                });
            }
            let mut colors = Vec::with_capacity(cells);
            for (index, &value) in self.values.iter().enumerate() {
                if !value.is_finite() {
                    colors.push(gap[index].unwrap_or(NO_DATA));
                } else if value.fract() == 0.0 && value >= 0.0 && (value as usize) < names.len() {
                    colors.push(self.category_color(value as usize));
                } else {
                    return Err(Error::Category { index, value, count: names.len() });
                }
            }
            let missing = self.values.iter().zip(&gap).any(|(v, g)| !v.is_finite() && g.is_none());
            let field = self.values.iter().map(|&v| if v.is_finite() { v } else { f64::NAN }).collect();
            return Ok(Grid { cx, cy, ex, ey, field, colors, color_scale: None, missing });
        }

        let color_scale = match self.color_range {
            Some(r) => Some(Scale::from_range("colour", r, self.log_color)?),
            None => Scale::from_display_values(field.iter().copied(), self.log_color, 0.0),
        };
        let colors = field
            .iter()
            .zip(&gap)
            .map(|(&d, g)| match color_scale {
                Some(s) if d.is_finite() => viridis((d - s.lo) / (s.hi - s.lo)),
                _ => g.unwrap_or(NO_DATA),
            })
            .collect();
        Ok(Grid { cx, cy, ex, ey, field, colors, color_scale, missing })
    }

    /// The colour of category `i`.
    fn category_color(&self, i: usize) -> Rgb {
        self.category_colors.get(i).copied().unwrap_or_else(|| palette_color(i))
    }

    /// Per cell, the colour of its gap's reason where it holds no value and names one.
    fn gap_colors(&self, cells: usize) -> Result<Vec<Option<Rgb>>, Error> {
        let Some(g) = &self.gaps else { return Ok(vec![None; cells]) };
        if g.of_cell.len() != cells {
            return Err(Error::LengthMismatch {
                what: "heat map gap reasons (one a cell)".into(),
                expected: cells,
                got: g.of_cell.len(),
            });
        }
        g.of_cell
            .iter()
            .enumerate()
            .map(|(index, r)| match *r {
                None => Ok(None),
                Some(reason) if reason < g.reasons.len() => Ok(Some(g.reasons[reason].1)),
                Some(reason) => Err(Error::GapReason { index, reason, count: g.reasons.len() }),
            })
            .collect()
    }

    /// The gap reasons some cell without a value names, in their order.
    fn gap_reasons_shown(&self, grid: &Grid) -> Vec<(String, Rgb)> {
        let Some(g) = &self.gaps else { return Vec::new() };
        let mut used = vec![false; g.reasons.len()];
        for (r, v) in g.of_cell.iter().zip(&grid.field) {
            if let Some(r) = *r
                && v.is_nan()
            {
                used[r] = true;
            }
        }
        g.reasons.iter().zip(used).filter(|(_, u)| *u).map(|(r, _)| r.clone()).collect()
    }

    fn legend_entries(&self, grid: &Grid) -> Vec<LegendEntry> {
        let mut entries = Vec::new();
        if let Some(names) = &self.categorical {
            for (i, n) in names.iter().enumerate() {
                entries.push(LegendEntry { swatch: Swatch::Fill(self.category_color(i)), label: n.clone() });
            }
        }
        for (label, color) in self.gap_reasons_shown(grid) {
            entries.push(LegendEntry { swatch: Swatch::Fill(color), label });
        }
        if grid.missing {
            entries.push(LegendEntry { swatch: Swatch::Fill(NO_DATA), label: "no data".into() });
        }
        for c in self.contours.iter().filter(|c| !c.label.is_empty()) {
            entries.push(LegendEntry {
                swatch: Swatch::HaloLine(palette_color(c.color)),
                label: c.label.clone(),
            });
        }
        for o in self.overlays.iter().filter(|o| !o.label.is_empty()) {
            entries.push(LegendEntry {
                swatch: Swatch::HaloLine(palette_color(o.color)),
                label: o.label.clone(),
            });
        }
        for m in self.markers.iter().filter(|m| !m.label.is_empty()) {
            entries
                .push(LegendEntry { swatch: Swatch::Marker(palette_color(m.color)), label: m.label.clone() });
        }
        entries
    }
}

/// The cell index of each pixel along an axis `n` pixels long spanning display range
/// [lo, hi] (`reversed`: pixel 0 at `hi`, as for a y axis).
fn pixel_cells(edges: &[f64], lo: f64, hi: f64, n: usize, reversed: bool) -> Vec<Option<usize>> {
    (0..n)
        .map(|i| {
            // Pixel i shows the point plotters maps onto it: the ends of the range sit on the
            // first and last pixel.
            let t = if n > 1 { i as f64 / (n - 1) as f64 } else { 0.5 };
            let d = if reversed { hi - t * (hi - lo) } else { lo + t * (hi - lo) };
            let last = edges.len() - 1;
            let inside = d >= edges[0] && d <= edges[last];
            inside.then(|| edges.partition_point(|&e| e <= d).clamp(1, last) - 1)
        })
        .collect()
}

/// Whether `edges` are evenly spaced (to 1e-6 of a step).
fn uniform(edges: &[f64]) -> bool {
    let step = (edges[edges.len() - 1] - edges[0]) / (edges.len() - 1) as f64;
    edges.windows(2).all(|w| ((w[1] - w[0]) - step).abs() <= 1e-6 * step.abs())
}

/// Draws `map` on `canvas`.
pub(crate) fn draw<DB: DrawingBackend>(map: &Heatmap, canvas: &mut Canvas<DB>) -> Result<(), Error> {
    let grid = map.grid()?;
    let nx = grid.cx.len();
    let x = Scale { lo: grid.ex[0], hi: grid.ex[nx], log: map.x_log };
    let y = Scale { lo: grid.ey[0], hi: grid.ey[grid.cy.len()], log: map.y_log };
    let sz = canvas.sizes;

    let body = canvas.title(&map.title)?;
    let (bw, bh) = body.dim_in_pixel();
    let bar_ticks = grid.color_scale.map(|s| s.ticks(bh as f64 * 0.75, sz.tick * 2.6));
    let bar_w = bar_ticks.as_ref().map_or(0, |t| canvas.color_bar_width(t, &map.color_label));
    let equal = map.equal_scale && !map.x_log && !map.y_log;
    // A wide map at equal scale leaves room below it, not beside it: its legend goes there.
    let below = equal && (x.hi - x.lo) >= (y.hi - y.lo);
    let legend_room = if below { bw as i32 - bar_w } else { bw as i32 / 2 - bar_w };
    let entries = canvas.fit_legend(map.legend_entries(&grid), legend_room);
    let legend_w = if below { 0 } else { canvas.legend_width(&entries) };
    let side_w = (bar_w + legend_w).min(bw as i32 / 2);
    let main = if side_w > 0 { body.split_horizontally(bw as i32 - side_w).0 } else { body };
    let legend_h = if below && !entries.is_empty() { canvas.legend_height(&entries) + sz.px(8.0) } else { 0 };
    let main = if legend_h > 0 {
        let (_, mh) = main.dim_in_pixel();
        main.split_vertically((mh as i32 - legend_h).max(mh as i32 / 2)).0
    } else {
        main
    };
    let main = if equal {
        let (mw, mh) = main.dim_in_pixel();
        let (w, h) = canvas.equal_scale_area((mw as i32, mh as i32), &x, &y, (&map.x_label, &map.y_label));
        if w < mw as i32 {
            main.split_horizontally(w).0
        } else if h < mh as i32 {
            main.split_vertically(h).0
        } else {
            main
        }
    } else {
        main
    };
    let chart = canvas.chart(&main, &x, &y, (&map.x_label, &map.y_label), false)?;
    let frame = Frame::of(&chart, x, y);
    let (px, py) = (frame.px.clone(), frame.py.clone());
    let (w, h) = ((px.end - px.start).max(1) as usize, (py.end - py.start).max(1) as usize);

    let ny = grid.cy.len();
    let native = canvas.target == Target::Svg && nx <= w && ny <= h && uniform(&grid.ex) && uniform(&grid.ey);
    let raster = if native {
        // Equal cells in display space: k × k pixels per cell, top row first, scaled up with
        // a hint not to smooth. k up to 4 keeps cell edges sharp even in viewers that ignore
        // the hint, while staying smaller than a raster at the plot's own size.
        let k = (w / nx).min(h / ny).clamp(1, 4);
        let mut rgb = Vec::with_capacity(nx * ny * k * k * 3);
        for iy in (0..ny).rev() {
            let row: Vec<u8> = grid.colors[iy * nx..(iy + 1) * nx]
                .iter()
                .flat_map(|c| std::iter::repeat_n([c.0, c.1, c.2], k).flatten())
                .collect();
            for _ in 0..k {
                rgb.extend_from_slice(&row);
            }
        }
        let (rw, rh) = ((nx * k) as u32, (ny * k) as u32);
        Raster {
            x: px.start,
            y: py.start,
            width: rw,
            height: rh,
            rgb,
            svg_scaled_to: Some((w as u32, h as u32)),
        }
    } else {
        let cols = pixel_cells(&grid.ex, x.lo, x.hi, w, false);
        let rows = pixel_cells(&grid.ey, y.lo, y.hi, h, true);
        let mut rgb = vec![255u8; w * h * 3];
        for (j, row) in rows.iter().enumerate() {
            let Some(iy) = row else { continue };
            for (i, col) in cols.iter().enumerate() {
                let Some(ix) = col else { continue };
                let c = grid.colors[iy * nx + ix];
                rgb[(j * w + i) * 3..][..3].copy_from_slice(&[c.0, c.1, c.2]);
            }
        }
        Raster { x: px.start, y: py.start, width: w as u32, height: h as u32, rgb, svg_scaled_to: None }
    };
    canvas.raster(raster)?;

    if grid.color_scale.is_none() && map.categorical.is_none() && grid.missing {
        let style = text_style(sz.label, TEXT).pos(Pos::new(HPos::Center, VPos::Center));
        let centre = ((px.start + px.end) / 2, (py.start + py.end) / 2);
        canvas.root.draw(&Text::new("no data", centre, style)).map_err(plot_err)?;
    }

    for c in &map.contours {
        let Some(level) = to_display(c.level, map.log_color && map.categorical.is_none()) else { continue };
        let lines = iso_lines(&grid.cx, &grid.cy, &grid.field, level);
        canvas.halo_lines(&frame, &lines, palette_color(c.color))?;
        if let Some(longest) = lines.iter().max_by_key(|l| l.len())
            && !c.label.is_empty()
        {
            let at = frame.pixel(longest[longest.len() / 2]);
            canvas.halo_text(&c.label, at, HPos::Center)?;
        }
    }
    for o in &map.overlays {
        let pts = o.points.iter().map(|&(a, b)| Some((x.display(a)?, y.display(b)?)));
        let lines = frame.bounds().clip_polyline(pts);
        canvas.halo_lines(&frame, &lines, palette_color(o.color))?;
    }
    for a in &map.annotations {
        let (Some(dx), Some(dy)) = (x.display(a.x), y.display(a.y)) else { continue };
        if frame.bounds().contains((dx, dy)) {
            canvas.halo_text(&a.text, frame.pixel((dx, dy)), HPos::Center)?;
        }
    }
    for m in &map.markers {
        canvas.marker(&frame, m)?;
    }
    canvas.frame(&chart)?;

    let (mx, _) = main.get_pixel_range();
    if let (Some(s), Some(t)) = (grid.color_scale, &bar_ticks) {
        // Ticks for the drawn bar height, which is known only now.
        let t = if (h as f64 - bh as f64 * 0.75).abs() > 40.0 {
            s.ticks(h as f64, sz.tick * 2.6)
        } else {
            t.clone()
        };
        canvas.color_bar(mx.end + sz.px(4.0), (py.start, py.end - 1), &s, &t, &map.color_label)?;
    }
    if below {
        let (_, my) = main.get_pixel_range();
        canvas.legend(&entries, px.start, my.end)?;
    } else {
        canvas.legend(&entries, mx.end + bar_w, py.start)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(xs: Vec<f64>, ys: Vec<f64>, values: Vec<f64>) -> Heatmap {
        Heatmap { xs, ys, values, ..Default::default() }
    }

    #[test]
    fn edges_lie_half_way() {
        assert_eq!(edges(&[0.0, 1.0, 3.0], false), [-0.5, 0.5, 2.0, 4.0]);
        assert_eq!(edges(&[2.0], true), [1.5, 2.5]);
    }

    #[test]
    fn inputs_are_validated() {
        assert!(matches!(map(vec![], vec![1.0], vec![]).grid(), Err(Error::Empty(_))));
        assert!(matches!(map(vec![1.0], vec![1.0], vec![]).grid(), Err(Error::LengthMismatch { .. })));
        assert!(matches!(
            map(vec![1.0, 1.0], vec![1.0], vec![0.0, 0.0]).grid(),
            Err(Error::NotIncreasing { index: 1, .. })
        ));
        let mut m = map(vec![0.0, 1.0], vec![1.0], vec![0.0, 0.0]);
        m.x_log = true;
        assert!(matches!(m.grid(), Err(Error::NonPositive { index: 0, .. })));
        let mut m = map(vec![0.0, 1.0], vec![1.0], vec![0.0, 2.5]);
        m.categorical = Some(vec!["a".into(), "b".into()]);
        assert!(matches!(m.grid(), Err(Error::Category { index: 1, .. })));
    }

    #[test]
    fn nan_and_non_positive_cells_are_no_data() {
        let mut m = map(vec![1.0, 2.0, 3.0], vec![1.0], vec![1.0, f64::NAN, -1.0]);
        m.log_color = true;
        let g = m.grid().unwrap();
        assert!(g.missing);
        assert_eq!(g.colors[1], NO_DATA);
        assert_eq!(g.colors[2], NO_DATA);
        assert_ne!(g.colors[0], NO_DATA);
    }

    #[test]
    fn all_missing_has_no_colour_scale() {
        let g = map(vec![1.0], vec![1.0], vec![f64::NAN]).grid().unwrap();
        assert!(g.color_scale.is_none());
    }

    #[test]
    fn uniform_edges_are_recognised() {
        assert!(uniform(&edges(&[1.0, 2.0, 3.0], false)));
        assert!(uniform(&edges(&[-1.0, 0.0, 1.0, 2.0], true)));
        assert!(!uniform(&edges(&[0.0, 1.0, 3.0], false)));
    }

    #[test]
    fn pixels_map_to_cells_in_order() {
        let cells = pixel_cells(&[0.0, 1.0, 2.0], 0.0, 2.0, 5, false);
        assert_eq!(cells, [Some(0), Some(0), Some(1), Some(1), Some(1)]);
        let cells = pixel_cells(&[0.0, 1.0, 2.0], 0.0, 2.0, 5, true);
        assert_eq!(cells, [Some(1), Some(1), Some(1), Some(0), Some(0)]);
    }

    #[test]
    fn gaps_take_their_reason_colour_and_legend() {
        let mut m = map(vec![1.0, 2.0, 3.0, 4.0], vec![1.0], vec![1.0, f64::NAN, f64::NAN, 2.0]);
        let (a, b) = ((1, 2, 3), (4, 5, 6));
        m.gaps = Some(Gaps {
            reasons: vec![("energy".into(), a), ("contrast".into(), b), ("both".into(), (7, 8, 9))],
            of_cell: vec![Some(1), Some(0), Some(1), None],
        });
        let g = m.grid().unwrap();
        assert_eq!((g.colors[1], g.colors[2]), (a, b));
        // A reason on a cell with a value does not count, and every gap has one: no "no data".
        assert!(!g.missing);
        let labels: Vec<String> = m.legend_entries(&g).into_iter().map(|e| e.label).collect();
        assert_eq!(labels, ["energy", "contrast"]);
        m.gaps.as_mut().unwrap().of_cell[1] = Some(3);
        assert!(matches!(m.grid(), Err(Error::GapReason { index: 1, reason: 3, count: 3 })));
        m.gaps.as_mut().unwrap().of_cell.pop();
        assert!(matches!(m.grid(), Err(Error::LengthMismatch { .. })));
    }

    #[test]
    fn categories_take_their_given_colours() {
        let mut m = map(vec![1.0, 2.0], vec![1.0], vec![0.0, 1.0]);
        m.categorical = Some(vec!["a".into(), "b".into()]);
        m.category_colors = vec![(1, 1, 1), (2, 2, 2)];
        assert_eq!(m.grid().unwrap().colors, [(1, 1, 1), (2, 2, 2)]);
        m.category_colors.pop();
        assert!(matches!(m.grid(), Err(Error::LengthMismatch { .. })));
    }

    /// The size of the first embedded raster of an SVG: the plotting area.
    fn raster_size(svg: &str) -> (f64, f64) {
        let at = svg.find("<image").expect("a raster");
        let attr = |name: &str| -> f64 {
            let key = format!(" {name}=\"");
            let from = at + svg[at..].find(&key).expect("attribute") + key.len();
            svg[from..from + svg[from..].find('"').unwrap()].parse().unwrap()
        };
        (attr("width"), attr("height"))
    }

    #[test]
    fn equal_scale_gives_one_unit_the_same_length_on_both_axes() {
        // 10 m along x by 4 m along y, cells 1 m × 1 m, in a wide and in a tall plot.
        let xs: Vec<f64> = (0..10).map(|i| i as f64 + 0.5).collect();
        let ys: Vec<f64> = (0..4).map(|i| i as f64 + 0.5).collect();
        let values = (0..40).map(f64::from).collect();
        let mut m = map(xs, ys, values);
        m.x_label = "x [m]".into();
        m.y_label = "y [m]".into();
        m.equal_scale = true;
        for (w, h) in [(900, 600), (500, 900)] {
            let (pw, ph) = raster_size(&crate::Plot::Heat(m.clone()).to_svg(w, h).unwrap());
            assert!((pw / ph - 2.5).abs() < 2.5 * 3.0 / ph, "{w}×{h}: plotting area {pw} × {ph}");
        }
        m.equal_scale = false;
        let (pw, ph) = raster_size(&crate::Plot::Heat(m).to_svg(500, 900).unwrap());
        assert!(pw / ph < 1.0, "without equal scale a tall plot stays tall: {pw} × {ph}");
    }
}
