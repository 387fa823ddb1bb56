//! The drawing surface shared by every plot kind: fonts, axes, legend, markers, clipping and
//! the two output formats (SVG text, PNG pixels).

use std::ops::Range;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::palette::{Rgb, palette_color};
use crate::scale::{Scale, Ticks};
use crate::{Error, Marker};

/// The font family every text element uses; [`ensure_font`] registers the embedded font
/// under this name.
pub(crate) const FAMILY: &str = "sans-serif";

/// Registers the embedded font once, so text renders without any system font.
pub(crate) fn ensure_font() -> Result<(), Error> {
    static REGISTERED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT).is_ok()
    });
    if ok { Ok(()) } else { Err(Error::Plot("the embedded font could not be loaded".into())) }
}

/// Smallest and largest supported image side, in pixels.
pub(crate) const MIN_SIDE_PX: u32 = 160;
/// See [`MIN_SIDE_PX`].
pub(crate) const MAX_SIDE_PX: u32 = 8192;

/// Checks an image size against [`MIN_SIDE_PX`]..=[`MAX_SIDE_PX`].
pub(crate) fn check_size(width: u32, height: u32) -> Result<(), Error> {
    let ok = |v: u32| (MIN_SIDE_PX..=MAX_SIDE_PX).contains(&v);
    if ok(width) && ok(height) {
        Ok(())
    } else {
        Err(Error::Size { width, height, min: MIN_SIDE_PX, max: MAX_SIDE_PX })
    }
}

/// Converts a drawing-library error.
pub(crate) fn plot_err<E: std::fmt::Display>(e: E) -> Error {
    Error::Plot(e.to_string())
}

/// Which file format a drawing ends up in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Target {
    Svg,
    Png,
}

/// A block of pixels (RGB, row-major, `width × height`) shown at (`x`, `y`) in image pixels.
pub(crate) struct Raster {
    pub x: i32,
    pub y: i32,
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
    /// Size it is shown at in an SVG, when that differs from its pixel size: one pixel per
    /// cell, scaled up without smoothing. PNG output only takes rasters at their own size.
    pub svg_scaled_to: Option<(u32, u32)>,
}

/// Text sizes and line widths, scaled with the image so large renders stay in proportion.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sizes {
    /// Scale factor relative to an 800 × 500 px image.
    pub s: f64,
    pub title: f64,
    pub label: f64,
    pub tick: f64,
    pub legend: f64,
}

impl Sizes {
    fn new(width: u32, height: u32) -> Self {
        let s = (width as f64 / 800.0).min(height as f64 / 500.0).clamp(0.6, 4.0);
        Sizes { s, title: 24.0 * s, label: 19.0 * s, tick: 16.0 * s, legend: 16.0 * s }
    }

    /// `v` pixels at the reference size, scaled and rounded.
    pub fn px(&self, v: f64) -> i32 {
        (v * self.s).round() as i32
    }
}

/// One axis in display coordinates with ticks chosen by [`Scale::ticks`] rather than by the
/// drawing library.
#[derive(Debug, Clone)]
pub(crate) struct TickedAxis {
    lo: f64,
    hi: f64,
    major: Vec<f64>,
    minor: Vec<f64>,
}

impl TickedAxis {
    fn new(scale: &Scale, ticks: &Ticks) -> Self {
        TickedAxis { lo: scale.lo, hi: scale.hi, major: ticks.major.clone(), minor: ticks.minor.clone() }
    }
}

impl Ranged for TickedAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        // As plotters' own f64 axis does, so that pixels line up with its conventions.
        let t = (v - self.lo) / (self.hi - self.lo);
        let len = (limit.1 - limit.0) as f64;
        if !t.is_finite() {
            return if t > 0.0 { limit.1 } else { limit.0 };
        }
        if len >= 0.0 {
            limit.0 + (len * t + 1e-3).floor() as i32
        } else {
            limit.0 + (len * t - 1e-3).ceil() as i32
        }
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() { self.minor.clone() } else { self.major.clone() }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

/// The coordinate system of a chart: display coordinates on both axes with our own ticks.
pub(crate) type Coords = Cartesian2d<TickedAxis, TickedAxis>;

/// Where things go while a plot is drawn.
pub(crate) struct Canvas<DB: DrawingBackend> {
    pub root: DrawingArea<DB, Shift>,
    pub sizes: Sizes,
    pub target: Target,
    /// Rasters waiting to be embedded (SVG only; PNG rasters are drawn straight away).
    pub rasters: Vec<Raster>,
}

/// The text marking where raster `i` goes in the SVG, replaced by an `<image>` afterwards.
pub(crate) fn raster_placeholder(i: usize) -> String {
    format!("\u{E000}raster-{i}\u{E000}")
}

pub(crate) fn text_style(size: f64, color: Rgb) -> TextStyle<'static> {
    let mut style = TextStyle::from((FAMILY, size).into_font());
    style.color = RGBColor(color.0, color.1, color.2).to_backend_color();
    style
}

pub(crate) const TEXT: Rgb = (0x22, 0x22, 0x22);
pub(crate) const AXIS: Rgb = (0x44, 0x44, 0x44);

pub(crate) fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// An axis-aligned rectangle in display coordinates.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bounds {
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

impl Bounds {
    pub fn of(x: &Scale, y: &Scale) -> Self {
        Bounds { x0: x.lo, x1: x.hi, y0: y.lo, y1: y.hi }
    }

    pub fn contains(&self, p: (f64, f64)) -> bool {
        p.0 >= self.x0 && p.0 <= self.x1 && p.1 >= self.y0 && p.1 <= self.y1
    }

    /// The part of segment a–b inside the rectangle (Liang–Barsky), or `None`.
    fn clip_segment(&self, a: (f64, f64), b: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in [(-dx, a.0 - self.x0), (dx, self.x1 - a.0), (-dy, a.1 - self.y0), (dy, self.y1 - a.1)] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
                if t0 > t1 {
                    return None;
                }
            }
        }
        Some(((a.0 + t0 * dx, a.1 + t0 * dy), (a.0 + t1 * dx, a.1 + t1 * dy)))
    }

    /// The pieces of a polyline inside the rectangle. Points that are `None` (not finite, or
    /// not positive on a log axis) break the line.
    pub fn clip_polyline(
        &self,
        points: impl IntoIterator<Item = Option<(f64, f64)>>,
    ) -> Vec<Vec<(f64, f64)>> {
        let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut current: Vec<(f64, f64)> = Vec::new();
        let mut prev: Option<(f64, f64)> = None;
        let flush = |current: &mut Vec<(f64, f64)>, pieces: &mut Vec<Vec<(f64, f64)>>| {
            if current.len() >= 2 {
                pieces.push(std::mem::take(current));
            } else {
                current.clear();
            }
        };
        for p in points {
            match (prev, p) {
                (Some(a), Some(b)) => match self.clip_segment(a, b) {
                    Some((ca, cb)) => {
                        if current.last() != Some(&ca) {
                            flush(&mut current, &mut pieces);
                            current.push(ca);
                        }
                        current.push(cb);
                        if cb != b {
                            flush(&mut current, &mut pieces);
                        }
                    }
                    None => flush(&mut current, &mut pieces),
                },
                (_, None) => flush(&mut current, &mut pieces),
                (None, Some(_)) => {}
            }
            prev = p;
        }
        flush(&mut current, &mut pieces);
        pieces
    }
}

/// A chart's plotting area: its scales and where it lies in image pixels, mapping display
/// coordinates to (sub-)pixels the way plotters does (the low end of an axis on the first
/// pixel, the high end on the last).
#[derive(Debug, Clone)]
pub(crate) struct Frame {
    pub x: Scale,
    pub y: Scale,
    /// Pixel columns `px.start..px.end` and rows `py.start..py.end` of the plotting area.
    pub px: Range<i32>,
    pub py: Range<i32>,
}

impl Frame {
    pub fn of<DB: DrawingBackend>(chart: &ChartContext<'_, DB, Coords>, x: Scale, y: Scale) -> Self {
        let (px, py) = chart.plotting_area().get_pixel_range();
        Frame { x, y, px, py }
    }

    pub fn bounds(&self) -> Bounds {
        Bounds::of(&self.x, &self.y)
    }

    /// Sub-pixel position of display point `d`.
    pub fn to_px(&self, d: (f64, f64)) -> (f64, f64) {
        let tx = (d.0 - self.x.lo) / (self.x.hi - self.x.lo);
        let ty = (d.1 - self.y.lo) / (self.y.hi - self.y.lo);
        let w = (self.px.end - 1 - self.px.start) as f64;
        let h = (self.py.end - 1 - self.py.start) as f64;
        (self.px.start as f64 + tx * w, (self.py.end - 1) as f64 - ty * h)
    }

    /// Pixel position of display point `d`.
    pub fn pixel(&self, d: (f64, f64)) -> (i32, i32) {
        let (x, y) = self.to_px(d);
        (x.round() as i32, y.round() as i32)
    }

    /// A display-space polyline in whole pixels, with points that move the line by less than
    /// a third of a pixel dropped: dense lines (contours of a fine grid, long series) draw
    /// cleanly and stay small in SVG.
    pub fn polyline(&self, line: &[(f64, f64)]) -> Vec<(i32, i32)> {
        let px: Vec<(f64, f64)> = line.iter().map(|&d| self.to_px(d)).collect();
        let mut out: Vec<(i32, i32)> = Vec::with_capacity(px.len().min(4096));
        for p in simplify(&px, 0.33) {
            let q = (p.0.round() as i32, p.1.round() as i32);
            if out.last() != Some(&q) {
                out.push(q);
            }
        }
        out
    }
}

/// Douglas–Peucker simplification: keeps the points that lie farther than `tol` from the
/// simplified line.
fn simplify(p: &[(f64, f64)], tol: f64) -> Vec<(f64, f64)> {
    let n = p.len();
    if n <= 2 {
        return p.to_vec();
    }
    let dist = |q: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        let t = if len2 > 0.0 { (((q.0 - a.0) * dx + (q.1 - a.1) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
        ((q.0 - a.0 - t * dx).powi(2) + (q.1 - a.1 - t * dy).powi(2)).sqrt()
    };
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut stack = vec![(0, n - 1)];
    while let Some((a, b)) = stack.pop() {
        let far = (a + 1..b).map(|i| (i, dist(p[i], p[a], p[b]))).max_by(|u, v| u.1.total_cmp(&v.1));
        if let Some((i, d)) = far
            && d > tol
        {
            keep[i] = true;
            stack.push((a, i));
            stack.push((i, b));
        }
    }
    p.iter().zip(keep).filter_map(|(q, k)| k.then_some(*q)).collect()
}

/// How a legend entry's symbol looks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Swatch {
    Line(Rgb),
    Dashed(Rgb),
    Points(Rgb),
    LineAndPoints(Rgb),
    ErrorBar(Rgb),
    Band(Rgb),
    Marker(Rgb),
    /// A line with a white halo (contours, overlays).
    HaloLine(Rgb),
    Fill(Rgb),
}

/// One row of a legend.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LegendEntry {
    pub swatch: Swatch,
    pub label: String,
}

/// What [`Canvas::chart`] puts around its plotting area, and the plotting area's size.
struct ChartLayout {
    margin: i32,
    margin_right: i32,
    x_area: i32,
    y_area: i32,
    label_size: f64,
    /// Width and height of the plotting area [px].
    plot: (f64, f64),
    x_ticks: Ticks,
    y_ticks: Ticks,
}

/// Alpha of shaded bands.
pub(crate) const BAND_ALPHA: f64 = 0.16;

impl<DB: DrawingBackend> Canvas<DB> {
    pub fn new(root: DrawingArea<DB, Shift>, target: Target) -> Result<Self, Error> {
        let (w, h) = root.dim_in_pixel();
        root.fill(&WHITE).map_err(plot_err)?;
        Ok(Canvas { root, sizes: Sizes::new(w, h), target, rasters: Vec::new() })
    }

    /// Width and height of `text` in pixels at font size `size`.
    pub fn text_size(&self, text: &str, size: f64) -> (i32, i32) {
        self.root
            .estimate_text_size(text, &text_style(size, TEXT))
            .map(|(w, h)| (w as i32, h as i32))
            .unwrap_or((0, 0))
    }

    /// Draws the title and returns the area below it.
    pub fn title(&self, title: &str) -> Result<DrawingArea<DB, Shift>, Error> {
        if title.trim().is_empty() {
            return Ok(self.root.margin(self.sizes.px(8.0), 0, 0, 0));
        }
        let (w, _) = self.root.dim_in_pixel();
        let room = w as i32 - self.sizes.px(24.0);
        let size = self.fitting_size(title, self.sizes.title, room);
        let title = self.shorten(title, size, room);
        self.root
            .titled(&title, text_style(size, TEXT).pos(Pos::new(HPos::Center, VPos::Top)))
            .map_err(plot_err)
    }

    /// `size`, reduced (down to 65 %) so that `text` fits in `width` pixels with the SVG
    /// font slack of [`Canvas::legend_width`].
    pub fn fitting_size(&self, text: &str, size: f64, width: i32) -> f64 {
        let need = self.text_size(text, size).0 as f64 * 1.15;
        if need <= width as f64 || need == 0.0 { size } else { (size * width as f64 / need).max(size * 0.65) }
    }

    /// Width of a legend column holding `entries` (0 when there are none). Text gets 15 %
    /// slack because an SVG viewer may substitute a wider sans-serif font.
    pub fn legend_width(&self, entries: &[LegendEntry]) -> i32 {
        let widest = entries.iter().map(|e| self.text_size(&e.label, self.sizes.legend).0).max();
        widest.map_or(0, |w| (w as f64 * 1.15).ceil() as i32 + self.sizes.px(28.0 + 10.0 + 22.0))
    }

    /// `entries` with labels shortened (ending in "…") so the legend is at most `max_width`
    /// pixels wide.
    pub fn fit_legend(&self, mut entries: Vec<LegendEntry>, max_width: i32) -> Vec<LegendEntry> {
        let fixed = self.sizes.px(28.0 + 10.0 + 22.0);
        let max_text = (max_width - fixed).max(self.sizes.px(40.0));
        for e in &mut entries {
            e.label = self.shorten(&e.label, self.sizes.legend, max_text);
        }
        entries
    }

    /// `text`, cut and ended with "…" if it is wider than `width` pixels at `size` (allowing
    /// the SVG font slack): the longest such prefix, found by bisection on its length, so a
    /// label of n characters costs O(n log n), not the O(n²) of dropping one at a time.
    fn shorten(&self, text: &str, size: f64, width: i32) -> String {
        let fits = |t: &str| self.text_size(t, size).0 as f64 * 1.15 <= width as f64;
        if fits(text) {
            return text.to_string();
        }
        let chars: Vec<char> = text.chars().collect();
        let short = |n: usize| chars[..n].iter().collect::<String>().trim_end().to_string() + "…";
        // Invariant: the prefix of `lo` characters fits (or lo = 0), that of `hi` does not.
        let (mut lo, mut hi) = (0, chars.len());
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if fits(&short(mid)) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        if lo == 0 { "…".to_string() } else { short(lo) }
    }

    /// Height of the legend [`Canvas::legend`] draws for `entries` (0 when there are none).
    pub fn legend_height(&self, entries: &[LegendEntry]) -> i32 {
        if entries.is_empty() {
            return 0;
        }
        (self.sizes.legend * 1.45).round() as i32 * entries.len() as i32 + 2 * self.sizes.px(7.0)
    }

    /// Draws `entries` as a boxed legend whose top-left corner is at (`x`, `y`) image pixels.
    pub fn legend(&self, entries: &[LegendEntry], x: i32, y: i32) -> Result<(), Error> {
        if entries.is_empty() {
            return Ok(());
        }
        let sz = self.sizes;
        let row = (sz.legend * 1.45).round() as i32;
        let pad = sz.px(7.0);
        let width = self.legend_width(entries) - sz.px(14.0);
        let height = self.legend_height(entries);
        let frame = [(x, y), (x + width, y + height)];
        self.root.draw(&Rectangle::new(frame, WHITE.mix(0.9).filled())).map_err(plot_err)?;
        self.root.draw(&Rectangle::new(frame, rgb((0xBB, 0xBB, 0xBB)).stroke_width(1))).map_err(plot_err)?;
        let sw = sz.px(28.0);
        for (i, e) in entries.iter().enumerate() {
            let cy = y + pad + row * i as i32 + row / 2;
            let x0 = x + pad;
            self.swatch(e.swatch, (x0, cy), sw)?;
            let style = text_style(sz.legend, TEXT).pos(Pos::new(HPos::Left, VPos::Center));
            self.root
                .draw(&Text::new(e.label.clone(), (x0 + sw + sz.px(8.0), cy), style))
                .map_err(plot_err)?;
        }
        Ok(())
    }

    fn swatch(&self, swatch: Swatch, (x, cy): (i32, i32), sw: i32) -> Result<(), Error> {
        let lw = self.sizes.px(2.0).max(1) as u32;
        let r = self.sizes.px(3.5).max(2);
        let line = |c: Rgb, w: u32| PathElement::new(vec![(x, cy), (x + sw, cy)], rgb(c).stroke_width(w));
        let root = &self.root;
        let e = plot_err;
        match swatch {
            Swatch::Line(c) => root.draw(&line(c, lw)).map_err(e)?,
            Swatch::Dashed(c) => {
                let dash = self.sizes.px(6.0);
                let mut x0 = x;
                while x0 < x + sw {
                    let x1 = (x0 + dash).min(x + sw);
                    root.draw(&PathElement::new(vec![(x0, cy), (x1, cy)], rgb(c).stroke_width(lw)))
                        .map_err(e)?;
                    x0 += dash + self.sizes.px(4.0);
                }
            }
            Swatch::Points(c) => root.draw(&Circle::new((x + sw / 2, cy), r, rgb(c).filled())).map_err(e)?,
            Swatch::LineAndPoints(c) => {
                root.draw(&line(c, lw)).map_err(e)?;
                root.draw(&Circle::new((x + sw / 2, cy), r, rgb(c).filled())).map_err(e)?;
            }
            Swatch::ErrorBar(c) => {
                let h = self.sizes.px(8.0);
                let mid = x + sw / 2;
                let st = rgb(c).stroke_width(lw.div_ceil(2).max(1));
                root.draw(&PathElement::new(vec![(mid, cy - h), (mid, cy + h)], st)).map_err(e)?;
                for yy in [cy - h, cy + h] {
                    root.draw(&PathElement::new(vec![(mid - r, yy), (mid + r, yy)], st)).map_err(e)?;
                }
                root.draw(&Circle::new((mid, cy), r, rgb(c).filled())).map_err(e)?;
            }
            Swatch::Band(c) => {
                let h = self.sizes.px(7.0);
                root.draw(&Rectangle::new(
                    [(x, cy - h), (x + sw, cy + h)],
                    rgb(c).mix(BAND_ALPHA * 1.6).filled(),
                ))
                .map_err(e)?;
            }
            Swatch::Fill(c) => {
                let h = self.sizes.px(7.0);
                let rect = [(x + sw / 2 - h - 2, cy - h), (x + sw / 2 + h + 2, cy + h)];
                root.draw(&Rectangle::new(rect, rgb(c).filled())).map_err(e)?;
                root.draw(&Rectangle::new(rect, rgb((0x88, 0x88, 0x88)).stroke_width(1))).map_err(e)?;
            }
            Swatch::Marker(c) => self.star((x + sw / 2, cy), c)?,
            Swatch::HaloLine(c) => {
                root.draw(&line((0x99, 0x99, 0x99), lw + 3)).map_err(e)?;
                root.draw(&line((0xFF, 0xFF, 0xFF), lw + 2)).map_err(e)?;
                root.draw(&line(c, lw)).map_err(e)?;
            }
        }
        Ok(())
    }

    /// The space [`Canvas::chart`] leaves around the plotting area of an `area_px` area:
    /// the axis label areas, the margins and the ticks it will draw.
    fn chart_layout(&self, area_px: (i32, i32), x: &Scale, y: &Scale, labels: (&str, &str)) -> ChartLayout {
        let sz = self.sizes;
        let (w, h) = area_px;
        let margin = sz.px(12.0);
        let tick_h = self.text_size("0", sz.tick).1;
        // One size for both axis labels, small enough for the longer of them.
        let label_size = self
            .fitting_size(labels.0, sz.label, (w as f64 * 0.8) as i32)
            .min(self.fitting_size(labels.1, sz.label, (h as f64 * 0.8) as i32));
        let label_h = self.text_size("Ag", label_size).1;
        let x_area = tick_h + sz.px(12.0) + if labels.0.is_empty() { 0 } else { label_h + sz.px(10.0) };
        let plot_h = (h - 2 * margin - x_area).max(20) as f64;
        let y_ticks = y.ticks(plot_h, sz.tick * 2.6);
        let y_tick_w = y_ticks.labels.iter().map(|l| self.text_size(l, sz.tick).0).max().unwrap_or(0);
        let y_area = y_tick_w + sz.px(14.0) + if labels.1.is_empty() { 0 } else { label_h + sz.px(10.0) };
        let margin_right = margin + sz.px(8.0);
        // The ticks are planned on the width less a left margin on each side, a few pixels
        // more than the plotting area (kept so plots without equal scale draw as before).
        let plot_w = (w - 2 * margin - y_area).max(20) as f64;
        let mut x_ticks = x.ticks(plot_w, sz.px(90.0) as f64);
        let widest = x_ticks.labels.iter().map(|l| self.text_size(l, sz.tick).0).max().unwrap_or(0);
        if widest + sz.px(18.0) > sz.px(90.0) {
            x_ticks = x.ticks(plot_w, (widest + sz.px(18.0)) as f64);
        }
        let plot = ((w - margin - margin_right - y_area).max(20) as f64, plot_h);
        ChartLayout { margin, margin_right, x_area, y_area, label_size, plot, x_ticks, y_ticks }
    }

    /// The largest `(width, height)` within `area_px` whose chart shows one display unit of
    /// x and of y in the same number of pixels (an equal-scale map), the plotting area then
    /// being as large as the area allows.
    pub fn equal_scale_area(
        &self,
        area_px: (i32, i32),
        x: &Scale,
        y: &Scale,
        labels: (&str, &str),
    ) -> (i32, i32) {
        let aspect = (x.hi - x.lo) / (y.hi - y.lo);
        if !(aspect.is_finite() && aspect > 0.0) {
            return area_px;
        }
        let mut size = area_px;
        // The label areas depend a little on the size (ticks, label fitting): twice is enough
        // to settle them to a pixel.
        for _ in 0..2 {
            let l = self.chart_layout(size, x, y, labels);
            let (pw, ph) = l.plot;
            let (fw, fh) = (area_px.0 as f64 - (size.0 as f64 - pw), area_px.1 as f64 - (size.1 as f64 - ph));
            size = if fw / fh > aspect {
                ((area_px.0 as f64 - (fw - fh * aspect)).round() as i32, area_px.1)
            } else {
                (area_px.0, (area_px.1 as f64 - (fh - fw / aspect)).round() as i32)
            };
        }
        size
    }

    /// Builds a chart in `area` with the given scales, draws its axes, tick labels and (if
    /// `grid`) grid lines, and returns it.
    pub fn chart<'a>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
        x: &Scale,
        y: &Scale,
        labels: (&str, &str),
        grid: bool,
    ) -> Result<ChartContext<'a, DB, Coords>, Error> {
        let sz = self.sizes;
        let (w, h) = area.dim_in_pixel();
        let ChartLayout { margin, margin_right, x_area, y_area, label_size, x_ticks, y_ticks, .. } =
            self.chart_layout((w as i32, h as i32), x, y, labels);

        let mut chart = ChartBuilder::on(area)
            .margin(margin)
            .margin_right(margin_right)
            .x_label_area_size(x_area)
            .y_label_area_size(y_area)
            .build_cartesian_2d(TickedAxis::new(x, &x_ticks), TickedAxis::new(y, &y_ticks))
            .map_err(plot_err)?;
        let fx = |v: &f64| x_ticks.label_at(*v);
        let fy = |v: &f64| y_ticks.label_at(*v);
        let mut mesh = chart.configure_mesh();
        mesh.x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style(text_style(sz.tick, TEXT))
            .axis_desc_style(text_style(label_size, TEXT))
            .axis_style(rgb(AXIS).stroke_width(sz.px(1.0).max(1) as u32))
            .bold_line_style(BLACK.mix(0.13).stroke_width(1))
            .light_line_style(BLACK.mix(0.05).stroke_width(1))
            .set_all_tick_mark_size(sz.px(5.0).max(2))
            .x_labels(x_ticks.major.len().max(1))
            .y_labels(y_ticks.major.len().max(1));
        if !labels.0.is_empty() {
            mesh.x_desc(labels.0);
        }
        if !labels.1.is_empty() {
            mesh.y_desc(labels.1);
        }
        if !grid {
            mesh.disable_mesh();
        }
        mesh.draw().map_err(plot_err)?;
        Ok(chart)
    }

    /// Draws a frame around a chart's plotting area.
    pub fn frame(&self, chart: &ChartContext<'_, DB, Coords>) -> Result<(), Error> {
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let rect = [(xr.start, yr.start), (xr.end - 1, yr.end - 1)];
        self.root
            .draw(&Rectangle::new(rect, rgb(AXIS).stroke_width(self.sizes.px(1.0).max(1) as u32)))
            .map_err(plot_err)
    }

    /// Places a raster at image pixel (`x`, `y`): straight into the bitmap for PNG, as a
    /// placeholder to be replaced by an embedded image for SVG.
    pub fn raster(&mut self, raster: Raster) -> Result<(), Error> {
        match self.target {
            Target::Png => {
                let size = (raster.width, raster.height);
                let elem = BitMapElement::with_owned_buffer((raster.x, raster.y), size, raster.rgb)
                    .ok_or_else(|| Error::Plot("raster buffer has the wrong size".into()))?;
                self.root.draw(&elem).map_err(plot_err)
            }
            Target::Svg => {
                let text = raster_placeholder(self.rasters.len());
                self.root
                    .draw(&Text::new(text, (raster.x, raster.y), text_style(10.0, TEXT)))
                    .map_err(plot_err)?;
                self.rasters.push(raster);
                Ok(())
            }
        }
    }

    /// Draws a marker: a star with its label beside it (left of it near the right edge).
    pub fn marker(&self, frame: &Frame, m: &Marker) -> Result<(), Error> {
        let (Some(dx), Some(dy)) = (frame.x.display(m.x), frame.y.display(m.y)) else { return Ok(()) };
        if !frame.bounds().contains((dx, dy)) {
            return Ok(());
        }
        let c = palette_color(m.color);
        let at = frame.pixel((dx, dy));
        self.star(at, c)?;
        if !m.label.is_empty() {
            let (tw, _) = self.text_size(&m.label, self.sizes.legend);
            let gap = self.sizes.px(11.0);
            let right = at.0 + gap + tw < frame.px.end - 2;
            let pos = if right { (at.0 + gap, at.1) } else { (at.0 - gap, at.1) };
            self.halo_text(&m.label, pos, if right { HPos::Left } else { HPos::Right })?;
        }
        Ok(())
    }

    /// A five-pointed star centred at image pixel `at`, filled with `color`, outlined in dark
    /// grey inside a white rim, so that it stands out on any background (dark or light cells,
    /// a fill of its own colour).
    fn star(&self, at: (i32, i32), color: Rgb) -> Result<(), Error> {
        let outer = 8.5 * self.sizes.s;
        let inner = outer * 0.45;
        let pts: Vec<(i32, i32)> = (0..10)
            .map(|i| {
                let r = if i % 2 == 0 { outer } else { inner };
                let a = -std::f64::consts::FRAC_PI_2 + i as f64 * std::f64::consts::PI / 5.0;
                (at.0 + (r * a.cos()).round() as i32, at.1 + (r * a.sin()).round() as i32)
            })
            .collect();
        let mut outline = pts.clone();
        outline.push(pts[0]);
        let rim = WHITE.stroke_width(self.sizes.px(4.5).max(3) as u32);
        self.root.draw(&PathElement::new(outline.clone(), rim)).map_err(plot_err)?;
        self.root.draw(&Polygon::new(pts, rgb(color).filled())).map_err(plot_err)?;
        let edge = rgb((0x22, 0x22, 0x22)).stroke_width(self.sizes.px(1.2).max(1) as u32);
        self.root.draw(&PathElement::new(outline, edge)).map_err(plot_err)
    }

    /// The box [x0, y0, x1, y1] that [`Canvas::halo_text`] fills for `text` at `pos`.
    pub fn label_rect(&self, text: &str, pos: (i32, i32), h: HPos) -> [i32; 4] {
        let (tw, th) = self.text_size(text, self.sizes.legend);
        let x0 = match h {
            HPos::Left => pos.0,
            HPos::Center => pos.0 - tw / 2,
            HPos::Right => pos.0 - tw,
        };
        let p = self.sizes.px(3.0);
        [x0 - p, pos.1 - th / 2 - p, x0 + tw + p, pos.1 + th / 2 + p]
    }

    /// Text on a translucent white box so it reads over any background.
    pub fn halo_text(&self, text: &str, pos: (i32, i32), h: HPos) -> Result<(), Error> {
        let size = self.sizes.legend;
        let [x0, y0, x1, y1] = self.label_rect(text, pos, h);
        let rect = [(x0, y0), (x1, y1)];
        self.root.draw(&Rectangle::new(rect, WHITE.mix(0.78).filled())).map_err(plot_err)?;
        let style = text_style(size, TEXT).pos(Pos::new(h, VPos::Center));
        self.root.draw(&Text::new(text.to_string(), pos, style)).map_err(plot_err)
    }

    /// Draws display-space polylines with a white halo under a coloured line.
    pub fn halo_lines(&self, frame: &Frame, lines: &[Vec<(f64, f64)>], color: Rgb) -> Result<(), Error> {
        let lw = self.sizes.px(2.0).max(1) as u32;
        let lines: Vec<Vec<(i32, i32)>> = lines.iter().map(|l| frame.polyline(l)).collect();
        for style in [WHITE.mix(0.85).stroke_width(lw + 3), rgb(color).stroke_width(lw)] {
            for line in &lines {
                self.root.draw(&PathElement::new(line.clone(), style)).map_err(plot_err)?;
            }
        }
        Ok(())
    }

    /// Draws a display-space polyline, solid or dashed.
    pub fn line(
        &self,
        frame: &Frame,
        line: &[(f64, f64)],
        style: ShapeStyle,
        dashed: bool,
    ) -> Result<(), Error> {
        let px = frame.polyline(line);
        if dashed {
            let (d, g) = (self.sizes.px(8.0).max(2), self.sizes.px(5.0).max(2));
            self.root.draw(&DashedPathElement::new(px, d, g, style)).map_err(plot_err)
        } else {
            self.root.draw(&PathElement::new(px, style)).map_err(plot_err)
        }
    }

    /// The colour bar: a vertical viridis gradient from `top` to `bottom` (image pixels) at
    /// `x`, labelled with `ticks` of `scale` and titled `label` (rotated, on its right).
    pub fn color_bar(
        &self,
        x: i32,
        (top, bottom): (i32, i32),
        scale: &Scale,
        ticks: &Ticks,
        label: &str,
    ) -> Result<(), Error> {
        let sz = self.sizes;
        let bw = sz.px(18.0);
        let h = (bottom - top).max(1);
        let steps = h.min(256);
        for i in 0..steps {
            // Row i from the top covers t in [1 - (i+1)/steps, 1 - i/steps].
            let y0 = top + (h as f64 * i as f64 / steps as f64).round() as i32;
            let y1 = top + (h as f64 * (i + 1) as f64 / steps as f64).round() as i32;
            let t = 1.0 - (i as f64 + 0.5) / steps as f64;
            let c = crate::palette::viridis(t);
            self.root
                .draw(&Rectangle::new([(x, y0), (x + bw, y1.max(y0 + 1))], rgb(c).filled()))
                .map_err(plot_err)?;
        }
        self.root
            .draw(&Rectangle::new([(x, top), (x + bw, bottom)], rgb(AXIS).stroke_width(1)))
            .map_err(plot_err)?;
        let tick = sz.px(5.0).max(2);
        let mut widest = 0;
        for (d, l) in ticks.major.iter().zip(&ticks.labels) {
            let t = (d - scale.lo) / (scale.hi - scale.lo);
            let yy = bottom - (t * h as f64).round() as i32;
            self.root
                .draw(&PathElement::new(vec![(x + bw, yy), (x + bw + tick, yy)], rgb(AXIS).stroke_width(1)))
                .map_err(plot_err)?;
            let style = text_style(sz.tick, TEXT).pos(Pos::new(HPos::Left, VPos::Center));
            self.root
                .draw(&Text::new(l.clone(), (x + bw + tick + sz.px(4.0), yy), style))
                .map_err(plot_err)?;
            widest = widest.max(self.text_size(l, sz.tick).0);
        }
        if !label.is_empty() {
            let lx = x + bw + tick + sz.px(14.0) + widest + self.text_size("Ag", sz.label).1 / 2;
            let style = text_style(sz.label, TEXT)
                .pos(Pos::new(HPos::Center, VPos::Center))
                .transform(FontTransform::Rotate270);
            self.root
                .draw(&Text::new(label.to_string(), (lx, (top + bottom) / 2), style))
                .map_err(plot_err)?;
        }
        Ok(())
    }

    /// Width the colour bar needs with these tick labels and title.
    pub fn color_bar_width(&self, ticks: &Ticks, label: &str) -> i32 {
        let sz = self.sizes;
        let widest = ticks.labels.iter().map(|l| self.text_size(l, sz.tick).0).max().unwrap_or(0);
        let title = if label.is_empty() { 0 } else { self.text_size("Ag", sz.label).1 + sz.px(8.0) };
        sz.px(18.0 + 5.0 + 4.0 + 14.0) + widest + title + sz.px(6.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Bounds {
        Bounds { x0: 0.0, x1: 1.0, y0: 0.0, y1: 1.0 }
    }

    #[test]
    fn clipping_keeps_inside_and_cuts_at_the_edge() {
        let pieces = unit().clip_polyline([Some((0.5, 0.5)), Some((1.5, 0.5))]);
        assert_eq!(pieces, vec![vec![(0.5, 0.5), (1.0, 0.5)]]);
        let pieces = unit().clip_polyline([Some((-1.0, 0.5)), Some((2.0, 0.5))]);
        assert_eq!(pieces, vec![vec![(0.0, 0.5), (1.0, 0.5)]]);
    }

    #[test]
    fn clipping_splits_at_gaps_and_excursions() {
        let pts = [Some((0.1, 0.1)), Some((0.2, 0.2)), None, Some((0.3, 0.3)), Some((0.4, 0.4))];
        assert_eq!(unit().clip_polyline(pts).len(), 2);
        let pts = [Some((0.1, 0.5)), Some((0.5, 2.0)), Some((0.9, 0.5))];
        let pieces = unit().clip_polyline(pts);
        assert_eq!(pieces.len(), 2);
        assert!(pieces.iter().flatten().all(|&p| unit().contains(p)));
    }

    #[test]
    fn clipping_drops_lines_entirely_outside() {
        assert!(unit().clip_polyline([Some((2.0, 2.0)), Some((3.0, 3.0))]).is_empty());
        assert!(unit().clip_polyline([Some((0.5, 0.5))]).is_empty());
    }

    #[test]
    fn simplification_keeps_corners_and_drops_collinear_points() {
        let line: Vec<(f64, f64)> = (0..=10).map(|i| (i as f64, 0.0)).chain([(10.0, 5.0)]).collect();
        assert_eq!(simplify(&line, 0.3), [(0.0, 0.0), (10.0, 0.0), (10.0, 5.0)]);
        let closed = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 0.0)];
        assert_eq!(simplify(&closed, 0.3), closed);
    }

    #[test]
    fn sizes_are_checked() {
        assert!(check_size(800, 500).is_ok());
        assert!(matches!(check_size(10, 500), Err(Error::Size { .. })));
        assert!(matches!(check_size(800, 100_000), Err(Error::Size { .. })));
    }
}
