//! Rendering every plot kind to SVG and PNG, including awkward data.

mod common;

use std::io::Cursor;

use uwllf_report::{
    Contour, Error, Heatmap, LinePlot, Marker, NO_DATA, Plot, Polyline, RefLine, Series, SeriesKind, Style,
    palette_color,
};

const PNG_SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";

/// Width and height from the IHDR chunk, which must come first (PNG spec §5.6).
fn png_size(png: &[u8]) -> (u32, u32) {
    assert_eq!(&png[..8], PNG_SIGNATURE);
    assert_eq!(&png[12..16], b"IHDR");
    let w = u32::from_be_bytes(png[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(png[20..24].try_into().unwrap());
    (w, h)
}

/// Decoded RGB pixels.
fn decode(png: &[u8]) -> (u32, u32, Vec<u8>) {
    let mut reader = png::Decoder::new(Cursor::new(png)).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

fn pixel(img: &(u32, u32, Vec<u8>), x: u32, y: u32) -> (u8, u8, u8) {
    let i = ((y * img.0 + x) * 3) as usize;
    (img.2[i], img.2[i + 1], img.2[i + 2])
}

fn has_color(img: &(u32, u32, Vec<u8>), c: (u8, u8, u8)) -> bool {
    img.2.chunks_exact(3).any(|p| (p[0], p[1], p[2]) == c)
}

/// SVG text content as plotters writes it: on its own line inside `<text>`.
fn has_text(svg: &str, text: &str) -> bool {
    svg.contains(&format!(">\n{text}\n</text>"))
}

fn no_bad_numbers(svg: &str) {
    for bad in ["NaN", "inf"] {
        assert!(!svg.contains(bad), "SVG contains {bad}");
    }
}

fn hex(c: (u8, u8, u8)) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

#[test]
fn line_plot_renders_to_svg_and_png() {
    let plot = Plot::from(common::line_plot());
    let svg = plot.to_svg(800, 500).unwrap();
    assert!(svg.starts_with("<svg"));
    for text in
        ["Apparent contrast vs. distance", "distance r (m)", "apparent contrast C", "model, narrow beam"]
    {
        assert!(has_text(&svg, text), "missing {text}");
    }
    assert!(svg.contains("font-family=\"sans-serif\""));
    no_bad_numbers(&svg);
    for (w, h) in [(800, 500), (1234, 567), (320, 200)] {
        assert_eq!(png_size(&plot.to_png(w, h).unwrap()), (w, h));
    }
}

#[test]
fn png_text_is_drawn_with_the_embedded_font() {
    // No system font is consulted: the title band must hold dark anti-aliased glyph pixels.
    let img = decode(&Plot::from(common::line_plot()).to_png(800, 500).unwrap());
    let dark = (0..40).flat_map(|y| (250..550).map(move |x| (x, y))).filter(|&(x, y)| {
        let (r, g, b) = pixel(&img, x, y);
        (r as u32 + g as u32 + b as u32) < 300
    });
    assert!(dark.count() > 200, "title glyphs missing");
}

#[test]
fn heat_map_renders_to_svg_and_png() {
    let plot = Plot::from(common::heat_map(60, 40));
    let svg = plot.to_svg(800, 500).unwrap();
    for text in [
        "Detection distance over the design space",
        "source intensity I (kcd)",
        "separation s (m)",
        "received illuminance E (lx)",
    ] {
        assert!(has_text(&svg, text), "missing {text}");
    }
    assert_eq!(svg.matches("<image ").count(), 1);
    assert!(svg.contains("href=\"data:image/png;base64,"));
    assert!(!svg.contains('\u{E000}'), "raster placeholder left behind");
    no_bad_numbers(&svg);
    assert_eq!(png_size(&plot.to_png(900, 600).unwrap()), (900, 600));
}

fn radial_map(contours: Vec<Contour>) -> Heatmap {
    let xs: Vec<f64> = (0..50).map(|i| -1.0 + 2.0 * i as f64 / 49.0).collect();
    let ys = xs.clone();
    let values = ys.iter().flat_map(|&y| xs.iter().map(move |&x| (x * x + y * y).sqrt())).collect();
    Heatmap { title: "r".into(), xs, ys, values, contours, ..Default::default() }
}

#[test]
fn contours_become_paths_in_their_colour() {
    let color = hex(palette_color(1));
    let stroke = format!("stroke=\"{color}\"");
    let without = Plot::from(radial_map(vec![])).to_svg(600, 600).unwrap();
    assert_eq!(without.matches(&stroke).count(), 0);
    let with = Plot::from(radial_map(vec![Contour::new(0.5, "r = 0.5", 1)])).to_svg(600, 600).unwrap();
    let paths: Vec<&str> =
        with.lines().filter(|l| l.starts_with("<polyline") && l.contains(&stroke)).collect();
    // The iso-line, and the two-point swatch in the legend.
    assert_eq!(paths.len(), 2);
    let paths: Vec<&str> = paths.into_iter().filter(|l| l.matches(',').count() > 2).collect();
    assert_eq!(paths.len(), 1, "one closed iso-line");
    // A closed circle: many vertices, first equal to last.
    let points: Vec<&str> = paths[0].split("points=\"").nth(1).unwrap().split_whitespace().collect();
    assert!(points.len() > 20);
    assert_eq!(points.first(), points.iter().rev().find(|p| p.contains(',')));
    assert!(has_text(&with, "r = 0.5"), "contour label");
    // The PNG shows the contour colour too.
    let img = decode(&Plot::from(radial_map(vec![Contour::new(0.5, "", 1)])).to_png(600, 600).unwrap());
    assert!(has_color(&img, palette_color(1)));
}

#[test]
fn log_axes_get_decade_ticks() {
    let xs: Vec<f64> = (0..=60).map(|i| 10f64.powf(i as f64 / 10.0)).collect();
    let ys: Vec<f64> = xs.iter().map(|x| 1.0 / x).collect();
    let plot = Plot::from(LinePlot {
        title: "log".into(),
        x_log: true,
        y_log: true,
        series: vec![Series::new("1/x", xs, ys, Style::default())],
        ..Default::default()
    });
    let svg = plot.to_svg(800, 500).unwrap();
    for tick in ["1e0", "1e2", "1e4", "1e6", "1e-2", "1e-6"] {
        assert!(has_text(&svg, tick), "missing tick {tick}");
    }
    assert_eq!(png_size(&plot.to_png(800, 500).unwrap()), (800, 500));
}

#[test]
fn log_colour_scale_labels_decades() {
    let svg = Plot::from(common::heat_map(40, 30)).to_svg(800, 500).unwrap();
    for tick in ["1e2", "1e3", "1e4", "1e5"] {
        assert!(has_text(&svg, tick), "missing colour-bar tick {tick}");
    }
}

#[test]
fn nan_cells_are_grey_and_never_text() {
    let map = Heatmap {
        title: "holes".into(),
        xs: vec![1.0, 2.0],
        ys: vec![1.0, 2.0],
        values: vec![0.0, f64::NAN, 1.0, f64::INFINITY],
        ..Default::default()
    };
    let plot = Plot::from(map);
    let svg = plot.to_svg(400, 300).unwrap();
    no_bad_numbers(&svg);
    assert!(has_text(&svg, "no data"), "legend entry for missing cells");
    let img = decode(&plot.to_png(400, 300).unwrap());
    assert!(has_color(&img, NO_DATA));
}

#[test]
fn all_missing_heat_map_still_renders() {
    let map = Heatmap {
        xs: vec![1.0, 2.0],
        ys: vec![1.0],
        values: vec![f64::NAN, -1.0],
        log_color: true,
        ..Default::default()
    };
    let svg = Plot::from(map.clone()).to_svg(400, 300).unwrap();
    no_bad_numbers(&svg);
    assert!(has_text(&svg, "no data"));
    assert_eq!(png_size(&Plot::from(map).to_png(400, 300).unwrap()), (400, 300));
}

#[test]
fn categorical_map_has_a_legend_of_names() {
    let plot = Plot::from(common::categorical_map());
    let svg = plot.to_svg(800, 500).unwrap();
    for name in ["detect", "classify", "identify", "no data"] {
        assert!(has_text(&svg, name), "missing {name}");
    }
    no_bad_numbers(&svg);
    let img = decode(&plot.to_png(800, 500).unwrap());
    for i in 0..3 {
        assert!(has_color(&img, palette_color(i)), "category {i} colour");
    }
    // No colour bar: viridis' top colour appears nowhere.
    assert!(!has_color(&img, (253, 231, 37)));
}

#[test]
fn categorical_values_must_be_indices() {
    let mut map = common::categorical_map();
    map.values[3] = 7.0;
    assert!(matches!(Plot::from(map).to_svg(800, 500), Err(Error::Category { index: 3, .. })));
}

#[test]
fn empty_inputs_are_clear_errors() {
    assert!(matches!(Plot::from(LinePlot::default()).to_svg(800, 500), Err(Error::Empty(_))));
    assert!(matches!(Plot::from(Heatmap::default()).to_png(800, 500), Err(Error::Empty(_))));
    let only_nan = LinePlot {
        series: vec![Series::new("x", vec![f64::NAN], vec![1.0], Style::default())],
        ..Default::default()
    };
    let e = Plot::from(only_nan).to_png(800, 500).unwrap_err();
    assert!(matches!(e, Error::Empty(_)), "{e}");
    let mut cat = common::categorical_map();
    cat.categorical = Some(vec![]);
    assert!(matches!(Plot::from(cat).to_svg(800, 500), Err(Error::Empty(_))));
}

#[test]
fn bad_sizes_and_ranges_are_errors() {
    let plot = Plot::from(common::line_plot());
    assert!(matches!(plot.to_png(10, 10), Err(Error::Size { .. })));
    assert!(matches!(plot.to_svg(800, 0), Err(Error::Size { .. })));
    let mut p = common::line_plot();
    p.x_range = Some((5.0, 1.0));
    assert!(matches!(Plot::from(p).to_svg(800, 500), Err(Error::InvalidRange { what: "x", .. })));
    let mut p = common::line_plot();
    p.y_range = Some((0.0, 1.0)); // y is a log axis
    assert!(matches!(Plot::from(p).to_svg(800, 500), Err(Error::InvalidRange { what: "y", log: true, .. })));
}

#[test]
fn hostile_numbers_never_panic_or_print() {
    let weird = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300, 0.0, 1e-300, 5.0];
    let xs: Vec<f64> = (0..weird.len()).map(|i| i as f64).collect();
    let mut plots = Vec::new();
    for kind in [
        SeriesKind::Line,
        SeriesKind::Dashed,
        SeriesKind::Points,
        SeriesKind::LineAndPoints,
        SeriesKind::ErrorBars,
    ] {
        for (x_log, y_log) in [(false, false), (true, true)] {
            plots.push(LinePlot {
                title: "weird".into(),
                x_log,
                y_log,
                series: vec![
                    Series {
                        errs: Some(weird.clone()),
                        ..Series::new("w", xs.clone(), weird.clone(), Style::new(3, kind))
                    },
                    Series::new("const", vec![1.0, 2.0], vec![3.0, 3.0], Style::new(1, kind)),
                    Series::new("one point", vec![2.0], vec![2.0], Style::new(2, kind)),
                ],
                markers: vec![Marker::new(f64::NAN, 1.0, "lost", 0), Marker::new(1e9, 1e9, "far away", 1)],
                hlines: vec![RefLine::new(f64::NAN, "nan line"), RefLine::new(-5.0, "below")],
                vlines: vec![RefLine::new(f64::INFINITY, "inf line")],
                bands: vec![uwllf_report::Band {
                    from: f64::NEG_INFINITY,
                    to: 2.0,
                    label: "to 2".into(),
                    color: 2,
                }],
                ..Default::default()
            });
        }
    }
    for p in plots {
        let plot = Plot::from(p);
        let svg = plot.to_svg(640, 400).unwrap();
        assert!(!svg.contains("NaN") && !svg.contains(">\ninf"), "{svg}");
        assert_eq!(png_size(&plot.to_png(640, 400).unwrap()), (640, 400));
    }
    // A single-value series gets a range around the value.
    let single = Plot::from(LinePlot {
        series: vec![Series::new("", vec![0.0], vec![0.0], Style::new(0, SeriesKind::Points))],
        ..Default::default()
    });
    no_bad_numbers(&single.to_svg(400, 300).unwrap());
}

#[test]
fn heat_map_overlays_and_markers_outside_are_clipped() {
    let mut map = radial_map(vec![Contour::new(f64::NAN, "nan", 2), Contour::new(99.0, "never", 3)]);
    map.overlays.push(Polyline {
        points: vec![(-5.0, -5.0), (5.0, 5.0), (f64::NAN, 0.0), (0.0, 0.0)],
        label: "diag".into(),
        color: 0,
    });
    map.markers.push(Marker::new(10.0, 10.0, "outside", 1));
    map.markers.push(Marker::new(0.0, 0.0, "centre", 1));
    let svg = Plot::from(map.clone()).to_svg(500, 400).unwrap();
    // Labels inside the plot appear beside the star and in the legend; outside, only in the legend.
    assert_eq!(svg.matches(">\ncentre\n</text>").count(), 2);
    assert_eq!(svg.matches(">\noutside\n</text>").count(), 1);
    no_bad_numbers(&svg);
    Plot::from(map).to_png(500, 400).unwrap();
}

#[test]
fn non_uniform_cells_are_drawn_between_midpoints() {
    // Two columns at x = 0 and 3: the boundary is at 1.5, i.e. half-way across a 0..3 axis
    // that spans -1.5..4.5 → at 50 % of the plot width.
    let map = Heatmap { xs: vec![0.0, 3.0], ys: vec![0.0], values: vec![0.0, 1.0], ..Default::default() };
    let img = decode(&Plot::from(map).to_png(400, 300).unwrap());
    let row = 150;
    let lo = uwllf_report::viridis(0.0);
    let hi = uwllf_report::viridis(1.0);
    let xs_lo: Vec<u32> = (0..400).filter(|&x| pixel(&img, x, row) == lo).collect();
    let xs_hi: Vec<u32> = (0..400).filter(|&x| pixel(&img, x, row) == hi).collect();
    let boundary = (xs_lo.iter().max().unwrap() + xs_hi.iter().min().unwrap()) as f64 / 2.0;
    let left = *xs_lo.iter().min().unwrap() as f64;
    let right = *xs_hi.iter().max().unwrap() as f64;
    let frac = (boundary - left) / (right - left);
    assert!((frac - 0.5).abs() < 0.01, "boundary at {frac}");
}

#[test]
fn coarse_even_grids_embed_one_block_per_cell() {
    let even = Plot::from(radial_map(vec![])).to_svg(600, 600).unwrap();
    assert!(even.contains("style=\"image-rendering:pixelated\""));
    let uneven =
        Heatmap { xs: vec![0.0, 1.0, 3.0], ys: vec![0.0, 1.0], values: vec![0.0; 6], ..Default::default() };
    let svg = Plot::from(uneven).to_svg(600, 400).unwrap();
    assert_eq!(svg.matches("<image ").count(), 1);
    assert!(!svg.contains("pixelated"), "uneven cells are resampled at the plot's pixel size");
}

#[test]
fn large_heat_map_svg_stays_compact() {
    let plot = Plot::from(common::heat_map(512, 512));
    let svg = plot.to_svg(800, 500).unwrap();
    assert!(svg.len() < 2_000_000, "{} bytes", svg.len());
    assert_eq!(png_size(&plot.to_png(800, 500).unwrap()), (800, 500));
}

/// A 20 000-character series name and title (issue 15: `field` took 40 s fitting one): the
/// legend and title are cut with "…" in time linear in the length, not quadratic.
#[test]
fn a_very_long_label_is_shortened_quickly() {
    let long = "lamp ".repeat(4_000);
    let plot = Plot::from(LinePlot {
        title: long.clone(),
        series: vec![Series::new(long.clone(), vec![1.0, 2.0], vec![1.0, 2.0], Style::default())],
        ..Default::default()
    });
    let start = std::time::Instant::now();
    let svg = plot.to_svg(800, 500).unwrap();
    assert!(start.elapsed().as_secs_f64() < 3.0, "{:?}", start.elapsed());
    assert!(svg.contains('…') && !svg.contains(&long));
}
