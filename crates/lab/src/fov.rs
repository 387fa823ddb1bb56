//! The field of view from an image of a black-white striped board at a known distance (paper
//! Section III, Figure 9; docs/model.md §7): the band edges along one image row or column, then
//! triangulation.
//!
//! A strip of `n` bands of `band_m` spans `w` of the image's `W` pixels at distance `d`, so the
//! scene across the whole image is `W · n · band_m / w` wide and
//! `fov_h = 2 atan(width / (2 d))`. The other two angles follow from the rectilinear aspect
//! ratio: `tan(fov_v / 2) = tan(fov_h / 2) · H / W` and
//! `tan(fov_d / 2) = tan(fov_h / 2) · √(W² + H²) / W`.
//!
//! Pixel convention: pixel `i` covers `[i, i + 1)` and its value belongs to its centre
//! `i + 0.5`, so a step from pixel `i − 1` to pixel `i` is found at `i`, the boundary between
//! them, and a pinhole image of a board facing the camera whose edges fall on pixel boundaries
//! gives the exact angle (edges inside pixels are found to a fraction of a pixel).

use std::collections::VecDeque;

use serde::Serialize;
use uwllf_imageio::Decoded;

/// Fewest samples a profile may have.
pub const MIN_PROFILE_PX: usize = 8;

/// Fewest band edges a measurement uses: three edges, two bands, so that their spacing can be
/// checked (one blob — a beam spot on a plain board — has two edges and is no strip).
pub const MIN_EDGES: usize = 3;

/// Largest relative departure of one edge interval from the median interval.
pub const MAX_INTERVAL_DEVIATION: f64 = 0.3;

/// Largest steady change of the band intervals across the strip, relative to their mean, before
/// a warning that the board may not face the camera (one-pixel rounding of the edges makes a
/// few per cent; a board turned by 10° at 2.4 m, 35 %).
pub const MAX_INTERVAL_TREND: f64 = 0.1;

/// Rows (or columns) averaged either side of the profiled one, against noise.
pub const PROFILE_HALF_BAND_PX: u32 = 2;

/// Local contrast below which a stretch of the profile is taken to hold no band edge:
/// Michelson `(max − min) / (max + min)` over the threshold window.
const MIN_LOCAL_MICHELSON: f64 = 0.05;

/// Values below this fraction of the profile's maximum (or three times its noise) are raised to
/// it before the logarithm.
const LOG_FLOOR_FRACTION: f64 = 1e-4;

/// Least Michelson contrast between the plateaus either side of an edge (the renderer's bands
/// at 1.5–2.4 m show 0.4 to 0.8; the threshold passing over a smooth swell of the light, 0.01).
const MIN_STEP_MICHELSON: f64 = 0.05;

/// Hysteresis of the crossings, as a fraction of the local half amplitude of `ln p`.
const HYSTERESIS_FRACTION: f64 = 0.25;

/// Half window of the local threshold as a fraction of the band width in pixels: between 1/2
/// (so the window always reaches a band of the other colour) and 1 (so it never reaches the
/// next band of the same colour, which may be much brighter inside a beam spot).
const WINDOW_FRACTION: f64 = 0.75;

/// Refinements of the band width and the local threshold window.
const MAX_PASSES: usize = 6;

/// Why a field of view could not be measured.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FovError {
    /// The distance to the board is not a positive finite length.
    #[error("distance to the board must be positive and finite, got {distance_m} m")]
    Distance {
        /// The value \[m\].
        distance_m: f64,
    },
    /// The band width is not a positive finite length.
    #[error("band width must be positive and finite, got {band_m} m")]
    Band {
        /// The value \[m\].
        band_m: f64,
    },
    /// The black level is not a non-negative finite value.
    #[error("black level must be non-negative and finite, got {black_level} DN")]
    BlackLevel {
        /// The value \[DN\].
        black_level: f64,
    },
    /// The image has no pixels across one side.
    #[error("image of {width_px} × {height_px} px has no pixels")]
    EmptyImage {
        /// Width \[px\].
        width_px: u32,
        /// Height \[px\].
        height_px: u32,
    },
    /// The profile does not run across the whole image.
    #[error("profile of {len_px} px does not match the image's {expected_px} px {side}")]
    ProfileLength {
        /// Samples in the profile \[px\].
        len_px: usize,
        /// The image's width or height \[px\].
        expected_px: u32,
        /// `"width"` or `"height"`.
        side: &'static str,
    },
    /// The profile is too short to hold bands.
    #[error("profile of {len_px} px is too short to find band edges; need at least {min_px} px")]
    ProfileTooShort {
        /// Samples in the profile \[px\].
        len_px: usize,
        /// The least accepted \[px\].
        min_px: usize,
    },
    /// A sample is NaN or infinite.
    #[error("profile sample {index_px} is {value}, not a finite value; cannot find band edges")]
    NonFinite {
        /// Its index \[px\].
        index_px: usize,
        /// The value.
        value: f64,
    },
    /// The profile has one value all along.
    #[error("found no band edges: the profile is flat (every sample {value} DN, no contrast)")]
    Flat {
        /// The value \[DN, black level subtracted\].
        value: f64,
    },
    /// Too few band edges.
    #[error(
        "found {found} band edges; need at least {needed} (two whole bands) to measure the field \
         of view — is this an image of the striped board, with its bands across the profile?"
    )]
    TooFewEdges {
        /// Edges found.
        found: usize,
        /// Edges needed.
        needed: usize,
    },
    /// One interval between band edges is far from the others: not evenly spaced bands.
    #[error(
        "band edges are unevenly spaced: interval {index} (from {from_px:.1} px to {to_px:.1} px) \
         is {width_px:.1} px wide, more than {max_percent:.0} % off the median {median_px:.1} px \
         — not an image of evenly spaced bands (a missed edge, or no striped board)"
    )]
    UnevenBands {
        /// Interval number, from 1 at the first edge.
        index: usize,
        /// Its first edge \[px\].
        from_px: f64,
        /// Its last edge \[px\].
        to_px: f64,
        /// Its width \[px\].
        width_px: f64,
        /// The median interval \[px\].
        median_px: f64,
        /// The tolerance \[%\].
        max_percent: f64,
    },
    /// The chosen row or column lies outside the image.
    #[error("{what} {index} is outside the image of {width_px} × {height_px} px")]
    OutOfImage {
        /// `"row"` or `"column"`.
        what: &'static str,
        /// The index asked for.
        index: u32,
        /// Width \[px\].
        width_px: u32,
        /// Height \[px\].
        height_px: u32,
    },
}

/// One band edge.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Edge {
    /// Where the profile crosses `threshold` [px, pixel `i` centred on `i + 0.5`], by linear
    /// interpolation between the two samples either side.
    pub position_px: f64,
    /// Dark to bright along the profile (`false`: bright to dark).
    pub rising: bool,
    /// The edge's threshold: the midpoint of the plateaus either side \[profile units\].
    pub threshold: f64,
}

/// The band edges of a profile and the threshold that found them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EdgeScan {
    /// The edges in order along the profile (alternately rising and falling, but where a
    /// crossing proved no step).
    pub edges: Vec<Edge>,
    /// Otsu's threshold of `ln p` over the whole profile, the first pass, as a value of `p`
    /// \[profile units\].
    pub otsu_threshold: f64,
    /// Half width of the local threshold window \[px\]; 0 when the first pass found too few
    /// edges to size it and no window found more.
    pub window_half_px: usize,
    /// The median interval of the edges: one band \[px\]; NaN for fewer than two.
    pub band_px: f64,
    /// Noise of the profile estimated from the differences of neighbouring samples,
    /// `1.4826 · median|p[i+1] − p[i]| / √2` \[profile units\].
    pub noise: f64,
}

/// Finds the black-white band edges of a profile.
///
/// The light on the board is far from even: a beam spot makes the black bands inside it
/// brighter than the white bands outside, and its rim can cut through a band with a step
/// larger than the band's own. So no one threshold fits the whole profile, and the bands are
/// told apart where the illumination cancels — in `ln p`, where a band edge is a step of
/// `ln(ρ_white / ρ_black)` whatever the light (values below `max(3σ, 10⁻⁴ · max p)` are raised
/// to it first, σ the noise). Three steps:
///
/// 1. Otsu's method on the whole of `ln p` (the split of the sorted samples that maximises the
///    between-class variance, thresholded midway between the two samples either side of it)
///    gives first crossings and, from their median spacing, the band width `s` in pixels.
///    Where it finds fewer than three, local windows of a quarter, an eighth, … of the profile
///    are tried instead.
/// 2. The local threshold of sample `i` is the midrange `(max + min) / 2` of `ln p` over the
///    window `[i − h, i + h]`, `h = 0.75 s`: wide enough always to reach a band of the other
///    colour, narrow enough never to reach the next band of the same colour. Its crossings
///    re-estimate `s`; this repeats until `h` settles. A crossing needs `ln p` to pass the
///    threshold by a hysteresis of a quarter of the local half amplitude (at least three times
///    its noise), and none is sought where the window's contrast is below a Michelson 0.05, so
///    noise on a flat stretch gives no edges; nor within `h` of either end of the profile,
///    where the window would be cut short and a smooth ramp of the light would pass for a
///    step (an edge nearer the end than three quarters of a band is given up).
/// 3. Each crossing is placed in the profile itself: the plateaus either side are the medians
///    `p_l`, `p_r` of the quarter band of samples beyond the two that straddle it (one of which
///    may be mixed); the edge is kept only if they differ in its direction by a Michelson
///    contrast of at least 0.05 and by more than four times the noise (the threshold passing
///    over a smooth swell of the light, next to a beam spot, is no step), and lies where `p`
///    crosses their midpoint `(p_l + p_r) / 2`, by linear interpolation between the two samples
///    either side.
///
/// A profile shorter than two samples, with a non-finite sample, or flat gives no edges.
pub fn band_edges(profile: &[f64]) -> EdgeScan {
    let n = profile.len();
    let empty = |otsu: f64, noise: f64| EdgeScan {
        edges: Vec::new(),
        otsu_threshold: otsu,
        window_half_px: 0,
        band_px: f64::NAN,
        noise,
    };
    if n < 2 || profile.iter().any(|v| !v.is_finite()) {
        return empty(f64::NAN, f64::NAN);
    }
    let noise = noise_sigma(profile);
    let (lo, hi) = min_max(profile);
    if hi <= lo {
        return empty(lo, noise);
    }
    let floor = (3.0 * noise).max(LOG_FLOOR_FRACTION * hi.abs()).max(f64::MIN_POSITIVE);
    let log: Vec<f64> = profile.iter().map(|v| v.max(floor).ln()).collect();
    let log_noise = noise_sigma(&log);
    let otsu = otsu_threshold(&log);
    let (log_lo, log_hi) = min_max(&log);
    if log_hi <= log_lo {
        return empty(otsu.exp(), noise);
    }

    let global_hyst = (3.0 * log_noise).max(0.05 * (log_hi - log_lo));
    let mut found = crossings(&log, &vec![otsu; n], &vec![global_hyst; n]);
    let mut half = 0;
    if found.len() < MIN_EDGES {
        // No usable first pass: try ever narrower local windows.
        let mut h = n / 4;
        while h >= 2 {
            let c = local_crossings(&log, h, log_noise);
            if c.len() >= MIN_EDGES {
                found = c;
                half = h;
                break;
            }
            h /= 2;
        }
    }
    for _ in 0..MAX_PASSES {
        if found.len() < 2 {
            break;
        }
        let h = ((WINDOW_FRACTION * median_spacing(&found)).round() as usize).max(1);
        if h == half {
            break;
        }
        half = h;
        found = local_crossings(&log, h, log_noise);
    }
    let edges: Vec<Edge> = if found.len() >= 2 {
        let plateau_px = ((0.25 * median_spacing(&found)) as usize).max(1);
        found.iter().filter_map(|c| place_edge(profile, c, plateau_px, noise)).collect()
    } else {
        Vec::new()
    };
    let band_px = if edges.len() >= 2 { median_interval(&edges) } else { f64::NAN };
    EdgeScan { edges, otsu_threshold: otsu.exp(), window_half_px: half, band_px, noise }
}

/// A crossing of the threshold in `ln p`: between the centres of samples `k` and `k + 1`.
#[derive(Debug, Clone, Copy)]
struct Crossing {
    k: usize,
    rising: bool,
    position_px: f64,
}

/// The edge of a crossing in the profile itself, if it is a step: the plateaus either side are
/// the medians of the `plateau_px` samples beyond the two that straddle the crossing; they must
/// differ in its direction by a Michelson contrast of [`MIN_STEP_MICHELSON`] and by more than
/// four times the noise, and the edge lies where `p` crosses their midpoint (the crossing
/// nearest to `k`).
fn place_edge(p: &[f64], c: &Crossing, plateau_px: usize, noise: f64) -> Option<Edge> {
    let (k, n) = (c.k, p.len());
    if k < 1 || k + 2 >= n {
        return None;
    }
    let mut left: Vec<f64> = p[k.saturating_sub(plateau_px)..k].to_vec();
    let mut right: Vec<f64> = p[k + 2..(k + 2 + plateau_px).min(n)].to_vec();
    let (l, r) = (median(&mut left), median(&mut right));
    let step = if c.rising { r - l } else { l - r };
    if !(step > 4.0 * noise && step / (l.abs() + r.abs()) >= MIN_STEP_MICHELSON) {
        return None;
    }
    let mid = 0.5 * (l + r);
    let crosses = |j: usize| {
        let (a, b) = (p[j] - mid, p[j + 1] - mid);
        if c.rising { a <= 0.0 && b > 0.0 } else { a >= 0.0 && b < 0.0 }
    };
    let j = (0..=plateau_px)
        .flat_map(|d| [k.checked_add(d), k.checked_sub(d)])
        .flatten()
        .find(|&j| j + 1 < n && crosses(j))?;
    let frac = (mid - p[j]) / (p[j + 1] - p[j]);
    Some(Edge { position_px: j as f64 + 0.5 + frac, rising: c.rising, threshold: mid })
}

/// A field of view measured from a striped board.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FovMeasurement {
    /// Horizontal field of view \[deg\].
    pub horizontal_deg: f64,
    /// Vertical field of view \[deg\].
    pub vertical_deg: f64,
    /// Diagonal field of view \[deg\].
    pub diagonal_deg: f64,
    /// Whole bands between the first and the last edge.
    pub bands_used: usize,
    /// The band edges used, first to last [px along the profile, pixel `i` centred on
    /// `i + 0.5`].
    pub edges_px: Vec<f64>,
    /// The median of the used edges' thresholds, the midpoints of the plateaus either side
    /// \[profile units: DN, black level subtracted\].
    pub threshold: f64,
    /// Half width of the window of the local threshold that found the edges \[px\].
    pub threshold_window_half_px: usize,
    /// Otsu's threshold, the first pass ([`EdgeScan::otsu_threshold`]) \[profile units\].
    pub otsu_threshold: f64,
    /// Pixels between the first and the last edge, `w` \[px\].
    pub span_px: f64,
    /// The median interval of all the edges found: one band \[px\].
    pub band_px: f64,
    /// Length of the strip between the first and the last edge, `bands_used · band_m` \[m\].
    pub strip_length_m: f64,
    /// Width of the scene across the whole image at the board's distance \[m\].
    pub scene_width_m: f64,
    /// Height of the scene across the whole image at the board's distance \[m\].
    pub scene_height_m: f64,
    /// Whether the profile ran along a row (across the image's width).
    pub along_width: bool,
    /// Edges found but left out, outside the longest run of evenly spaced ones \[px\].
    pub edges_left_out_px: Vec<f64>,
    /// What the reader should know: edges left out, intervals that change steadily (a board
    /// not square to the camera).
    pub warnings: Vec<String>,
}

/// The field of view from a profile across a striped board (docs/model.md §7).
///
/// `profile`: values along a whole row (`along_width`, `image_width_px` samples) or column
/// (`image_height_px` samples), black level subtracted; `distance_m`: camera to board \[m\];
/// `band_m`: width of one black or white band \[m\].
///
/// The edges ([`band_edges`]) must be evenly spaced: each interval within 30 % of the median
/// interval, so that each is one band. Where some are not (a step of the light inside a band,
/// such as the rim of a beam spot crossing the profile, passes for an edge), the longest run of
/// evenly spaced edges is used, provided it holds at least half the intervals, and the others
/// are reported in `edges_left_out_px` and `warnings`. The first and the last edge of the run
/// bound `n` whole bands (the partial bands at the image's sides lie outside them): the strip
/// between them is `n · band_m` long and spans `w` pixels, so the scene is `W · n · band_m / w`
/// across and `fov_h = 2 atan(W · n · band_m / (2 w d))`. Along a column that is the vertical
/// angle, and
/// `tan(h/2) = tan(v/2) · W / H`. Then `tan(v/2) = tan(h/2) · H / W` and
/// `tan(d/2) = tan(h/2) · √(W² + H²) / W`, the rectilinear image's aspect ratio.
///
/// Errors: a non-positive or non-finite distance or band width, a profile whose length is not
/// the image's side or is under [`MIN_PROFILE_PX`], a non-finite or flat profile, fewer than
/// [`MIN_EDGES`] edges, or evenly spaced runs shorter than that or than half the intervals
/// ([`FovError::UnevenBands`], naming the first interval off: no striped board, or missed
/// edges).
///
/// ```
/// use uwllf_lab::fov::fov_from_profile;
/// // 100 px, bands of 10 px: edges at 10, 20, …, 90 px span 8 bands in 80 px, so a 0.1 m band
/// // at 1 m makes the scene 100 · 0.8 / 80 = 1 m wide: fov_h = 2 atan(0.5) = 53.13°.
/// let p: Vec<f64> = (0..100).map(|i| if (i / 10) % 2 == 0 { 1.0 } else { 0.1 }).collect();
/// let m = fov_from_profile(&p, 100, 75, true, 1.0, 0.1).unwrap();
/// assert!((m.horizontal_deg - 2.0 * 0.5f64.atan().to_degrees()).abs() < 1e-12);
/// assert_eq!(m.bands_used, 8);
/// ```
pub fn fov_from_profile(
    profile: &[f64],
    image_width_px: u32,
    image_height_px: u32,
    along_width: bool,
    distance_m: f64,
    band_m: f64,
) -> Result<FovMeasurement, FovError> {
    if !(distance_m.is_finite() && distance_m > 0.0) {
        return Err(FovError::Distance { distance_m });
    }
    if !(band_m.is_finite() && band_m > 0.0) {
        return Err(FovError::Band { band_m });
    }
    if image_width_px == 0 || image_height_px == 0 {
        return Err(FovError::EmptyImage { width_px: image_width_px, height_px: image_height_px });
    }
    let (across_px, side) = if along_width { (image_width_px, "width") } else { (image_height_px, "height") };
    if profile.len() != across_px as usize {
        return Err(FovError::ProfileLength { len_px: profile.len(), expected_px: across_px, side });
    }
    if profile.len() < MIN_PROFILE_PX {
        return Err(FovError::ProfileTooShort { len_px: profile.len(), min_px: MIN_PROFILE_PX });
    }
    if let Some((index_px, &value)) = profile.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(FovError::NonFinite { index_px, value });
    }
    let (lo, hi) = min_max(profile);
    if hi <= lo {
        return Err(FovError::Flat { value: lo });
    }

    let scan = band_edges(profile);
    let edges = &scan.edges;
    if edges.len() < MIN_EDGES {
        return Err(FovError::TooFewEdges { found: edges.len(), needed: MIN_EDGES });
    }
    let median_px = median_interval(edges);
    let off = |w: &[Edge]| {
        let width_px = w[1].position_px - w[0].position_px;
        (width_px - median_px).abs() > MAX_INTERVAL_DEVIATION * median_px
    };
    // The longest run of edges whose every interval is one band.
    let (mut start, mut best) = (0, (0, 0));
    for (i, pair) in edges.windows(2).enumerate() {
        if off(pair) {
            start = i + 1;
        } else if i + 1 - start > best.1 - best.0 {
            best = (start, i + 1);
        }
    }
    let intervals = edges.len() - 1;
    let (a, b) = best;
    if b - a + 1 < MIN_EDGES || 2 * (b - a) < intervals {
        let (i, pair) = edges.windows(2).enumerate().find(|(_, w)| off(w)).expect("an interval is off");
        return Err(FovError::UnevenBands {
            index: i + 1,
            from_px: pair[0].position_px,
            to_px: pair[1].position_px,
            width_px: pair[1].position_px - pair[0].position_px,
            median_px,
            max_percent: 100.0 * MAX_INTERVAL_DEVIATION,
        });
    }
    let left_out: Vec<f64> = edges[..a].iter().chain(&edges[b + 1..]).map(|e| e.position_px).collect();
    let mut warnings = Vec::new();
    if !left_out.is_empty() {
        let list = left_out.iter().map(|x| format!("{x:.1}")).collect::<Vec<_>>().join(", ");
        warnings.push(format!(
            "{} of {} band edges left out (at {list} px): their intervals are more than {:.0} % off \
             the median {median_px:.1} px (a step of the light inside a band, such as the rim of a \
             beam spot, or a missed edge); the {} evenly spaced bands from {:.1} px to {:.1} px are used",
            left_out.len(),
            edges.len(),
            100.0 * MAX_INTERVAL_DEVIATION,
            b - a,
            edges[a].position_px,
            edges[b].position_px,
        ));
    }
    let edges = &edges[a..=b];
    if let Some(change) = interval_trend(edges).filter(|c| c.abs() > MAX_INTERVAL_TREND) {
        warnings.push(format!(
            "the band intervals {} steadily by {:.0} % from the first edge used to the last: the \
             board is probably not square to the camera's axis (turned or tilted), and the field \
             of view assumes it is",
            if change > 0.0 { "grow" } else { "shrink" },
            100.0 * change.abs(),
        ));
    }

    let first = edges[0].position_px;
    let last = edges[edges.len() - 1].position_px;
    let span_px = last - first;
    let bands_used = edges.len() - 1;
    let strip_length_m = bands_used as f64 * band_m;
    let (w, h) = (f64::from(image_width_px), f64::from(image_height_px));
    // tan of half the angle along the profile, then of half the horizontal angle.
    let tan_along = f64::from(across_px) * strip_length_m / span_px / (2.0 * distance_m);
    let tan_h = if along_width { tan_along } else { tan_along * w / h };
    let tan_v = tan_h * h / w;
    let tan_d = tan_h * w.hypot(h) / w;
    let deg = |t: f64| 2.0 * t.atan().to_degrees();

    let mut thresholds: Vec<f64> = edges.iter().map(|e| e.threshold).collect();
    Ok(FovMeasurement {
        horizontal_deg: deg(tan_h),
        vertical_deg: deg(tan_v),
        diagonal_deg: deg(tan_d),
        bands_used,
        edges_px: edges.iter().map(|e| e.position_px).collect(),
        threshold: median(&mut thresholds),
        threshold_window_half_px: scan.window_half_px,
        otsu_threshold: scan.otsu_threshold,
        span_px,
        band_px: median_px,
        strip_length_m,
        scene_width_m: 2.0 * distance_m * tan_h,
        scene_height_m: 2.0 * distance_m * tan_v,
        along_width,
        edges_left_out_px: left_out,
        warnings,
    })
}

/// The steady change of the intervals between `edges` along the profile, from a least-squares
/// line through them against their midpoints, over the span, relative to their mean; `None`
/// for fewer than four intervals. A board facing a rectilinear camera gives 0.
fn interval_trend(edges: &[Edge]) -> Option<f64> {
    if edges.len() < 5 {
        return None;
    }
    let pts: Vec<(f64, f64)> = edges
        .windows(2)
        .map(|w| (0.5 * (w[0].position_px + w[1].position_px), w[1].position_px - w[0].position_px))
        .collect();
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let span = pts[pts.len() - 1].0 - pts[0].0;
    Some(sxy / sxx * span / my)
}

/// Which line of the image to profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Profile {
    /// Row `y` (0 at the top): for bands that run up and down.
    Row(u32),
    /// Column `x` (0 at the left): for bands that run across.
    Column(u32),
    /// The middle row, `height / 2`.
    MiddleRow,
}

impl Profile {
    /// The row or column index in an image of `width × height`, and whether it is a row.
    pub fn resolve(self, width_px: u32, height_px: u32) -> Result<(u32, bool), FovError> {
        let (index, is_row, limit, what) = match self {
            Profile::Row(y) => (y, true, height_px, "row"),
            Profile::Column(x) => (x, false, width_px, "column"),
            Profile::MiddleRow => (height_px / 2, true, height_px, "row"),
        };
        if index >= limit {
            return Err(FovError::OutOfImage { what, index, width_px, height_px });
        }
        Ok((index, is_row))
    }
}

/// The field of view from an image of the striped board (docs/model.md §7).
///
/// The profile is the Rec. 709 luminance ([`Decoded::luminance`]) less `black_level` \[DN\],
/// averaged over [`PROFILE_HALF_BAND_PX`] rows (or columns) either side of the chosen one
/// (fewer at the image's border) against noise; then [`fov_from_profile`] with the image's size,
/// `distance_m` \[m\] and `band_m` \[m\].
///
/// Errors: those of [`fov_from_profile`], a row or column outside the image, and a negative or
/// non-finite black level.
pub fn measure_fov(
    image: &Decoded,
    profile: Profile,
    distance_m: f64,
    band_m: f64,
    black_level: f64,
) -> Result<FovMeasurement, FovError> {
    if !(black_level.is_finite() && black_level >= 0.0) {
        return Err(FovError::BlackLevel { black_level });
    }
    let (width_px, height_px) = (image.width, image.height);
    if width_px == 0 || height_px == 0 {
        return Err(FovError::EmptyImage { width_px, height_px });
    }
    let (index, is_row) = profile.resolve(width_px, height_px)?;
    let lum = image.luminance();
    let limit = if is_row { height_px } else { width_px };
    let from = index.saturating_sub(PROFILE_HALF_BAND_PX);
    let to = index.saturating_add(PROFILE_HALF_BAND_PX).min(limit - 1);
    let lines = f64::from(to - from + 1);
    let len = if is_row { width_px } else { height_px };
    let values: Vec<f64> = (0..len)
        .map(|i| {
            let sum: f64 = (from..=to).map(|j| if is_row { lum.get(i, j) } else { lum.get(j, i) }).sum();
            sum / lines - black_level
        })
        .collect();
    fov_from_profile(&values, width_px, height_px, is_row, distance_m, band_m)
}

/// Crossings of the local midrange threshold of `l` (the profile's log) with half window `h`.
/// No state is taken within `h` of either end, where the window would be cut short.
fn local_crossings(l: &[f64], h: usize, noise: f64) -> Vec<Crossing> {
    let n = l.len();
    let (lo, hi) = sliding_extrema(l, h);
    // The least log amplitude of a window: its Michelson contrast is (r − 1) / (r + 1).
    let min_amplitude = ((1.0 + MIN_LOCAL_MICHELSON) / (1.0 - MIN_LOCAL_MICHELSON)).ln();
    let mut t = Vec::with_capacity(n);
    let mut hyst = Vec::with_capacity(n);
    for (i, (&a, &b)) in lo.iter().zip(&hi).enumerate() {
        t.push(0.5 * (a + b));
        let whole = i >= h && i + h < n;
        hyst.push(if whole && b - a >= min_amplitude {
            (HYSTERESIS_FRACTION * 0.5 * (b - a)).max(3.0 * noise)
        } else {
            f64::INFINITY
        });
    }
    crossings(l, &t, &hyst)
}

/// Where `p` crosses `t`, with hysteresis: the state turns high where `p − t > hyst` and low
/// where `p − t < −hyst`; each turn is placed at the last zero of `p − t` before it.
fn crossings(p: &[f64], t: &[f64], hyst: &[f64]) -> Vec<Crossing> {
    let q = |i: usize| p[i] - t[i];
    let mut state: Option<bool> = None;
    let mut found = Vec::new();
    for (j, &hy) in hyst.iter().enumerate().take(p.len()) {
        let qj = q(j);
        let now = if qj > hy {
            true
        } else if qj < -hy {
            false
        } else {
            continue;
        };
        if state == Some(!now) {
            // The previous state was confirmed at some m < j with q(m) of the other sign, so a
            // zero lies in [m, j].
            let mut k = j - 1;
            while k > 0 && (if now { q(k) > 0.0 } else { q(k) < 0.0 }) {
                k -= 1;
            }
            let (qa, qb) = (q(k), q(k + 1));
            let frac = if qa == qb { 0.5 } else { qa / (qa - qb) };
            found.push(Crossing { k, rising: now, position_px: k as f64 + 0.5 + frac });
        }
        state = Some(now);
    }
    found
}

/// Minimum and maximum over the window `[i − h, i + h]` (clipped to the profile) of each `i`.
fn sliding_extrema(p: &[f64], h: usize) -> (Vec<f64>, Vec<f64>) {
    let n = p.len();
    let (mut lo, mut hi) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut qmin, mut qmax) = (VecDeque::<usize>::new(), VecDeque::<usize>::new());
    let mut next = 0;
    for i in 0..n {
        let end = i.saturating_add(h).min(n - 1);
        while next <= end {
            while qmin.back().is_some_and(|&j| p[j] >= p[next]) {
                qmin.pop_back();
            }
            qmin.push_back(next);
            while qmax.back().is_some_and(|&j| p[j] <= p[next]) {
                qmax.pop_back();
            }
            qmax.push_back(next);
            next += 1;
        }
        let start = i.saturating_sub(h);
        while qmin.front().is_some_and(|&j| j < start) {
            qmin.pop_front();
        }
        while qmax.front().is_some_and(|&j| j < start) {
            qmax.pop_front();
        }
        lo.push(p[qmin[0]]);
        hi.push(p[qmax[0]]);
    }
    (lo, hi)
}

/// Otsu's threshold, exact: over every split of the sorted samples, the one that maximises the
/// between-class variance `w₀ w₁ (μ₀ − μ₁)²`, thresholded midway between the samples either
/// side of it. A flat profile gives its value.
fn otsu_threshold(p: &[f64]) -> f64 {
    let mut v = p.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    let total: f64 = v.iter().sum();
    let mut best = (f64::NEG_INFINITY, v[0]);
    let mut sum0 = 0.0;
    for k in 1..v.len() {
        sum0 += v[k - 1];
        if v[k] == v[k - 1] {
            continue;
        }
        let (n0, n1) = (k as f64, n - k as f64);
        let (m0, m1) = (sum0 / n0, (total - sum0) / n1);
        let between = n0 * n1 * (m0 - m1) * (m0 - m1);
        if between > best.0 {
            best = (between, 0.5 * (v[k - 1] + v[k]));
        }
    }
    best.1
}

/// `1.4826 · median|p[i+1] − p[i]| / √2`: the noise of one sample, robust to the few steps.
fn noise_sigma(p: &[f64]) -> f64 {
    let mut d: Vec<f64> = p.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    if d.is_empty() {
        return 0.0;
    }
    1.4826 * median(&mut d) / std::f64::consts::SQRT_2
}

fn median_spacing(found: &[Crossing]) -> f64 {
    let mut d: Vec<f64> = found.windows(2).map(|w| w[1].position_px - w[0].position_px).collect();
    median(&mut d)
}

fn median_interval(edges: &[Edge]) -> f64 {
    let mut d: Vec<f64> = edges.windows(2).map(|w| w[1].position_px - w[0].position_px).collect();
    median(&mut d)
}

/// The median (mean of the middle two for an even count); NaN when empty.
fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 { v[m] } else { 0.5 * (v[m - 1] + v[m]) }
}

fn min_max(p: &[f64]) -> (f64, f64) {
    p.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bands of `band_px`, the one from `offset_px` white (`hi`), black (`lo`) before it.
    fn square(n: usize, band_px: usize, offset_px: usize, lo: f64, hi: f64) -> Vec<f64> {
        let band = |i: usize| (i as i64 - offset_px as i64).div_euclid(band_px as i64);
        (0..n).map(|i| if band(i) % 2 == 0 { hi } else { lo }).collect()
    }

    /// White (`hi`) up to the first edge, then alternately black and white at each edge \[px\].
    fn from_edges(n: usize, edges: &[usize], lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|i| if edges.iter().filter(|&&e| e <= i).count() % 2 == 0 { hi } else { lo }).collect()
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn hundred_pixels_of_ten_pixel_bands() {
        // Edges at 10, 20, …, 90 px: 8 bands in 80 px. Band 0.1 m at 1 m: the scene is
        // 100 · 0.8 / 80 = 1.0 m wide, fov_h = 2 atan(0.5) = 53.1301°.
        let p = square(100, 10, 0, 0.1, 1.0);
        let m = fov_from_profile(&p, 100, 75, true, 1.0, 0.1).unwrap();
        let expect: Vec<f64> = (1..10).map(|k| 10.0 * k as f64).collect();
        assert_eq!(m.edges_px, expect);
        assert_eq!(m.bands_used, 8);
        assert!(close(m.span_px, 80.0, 1e-12) && close(m.strip_length_m, 0.8, 1e-12));
        assert!(close(m.scene_width_m, 1.0, 1e-12) && close(m.scene_height_m, 0.75, 1e-12));
        assert!(close(m.horizontal_deg, 53.13010235415598, 1e-10));
        // tan(v/2) = 0.5 · 75/100 = 0.375; tan(d/2) = 0.5 · 125/100 = 0.625.
        assert!(close(m.vertical_deg, 2.0 * 0.375f64.atan().to_degrees(), 1e-10));
        assert!(close(m.diagonal_deg, 2.0 * 0.625f64.atan().to_degrees(), 1e-10));
        assert!(close(m.threshold, 0.55, 1e-12));
        assert!(close(m.band_px, 10.0, 1e-12));
    }

    #[test]
    fn partial_bands_at_the_sides_are_left_out() {
        // Bands of 12 px from 10 px: 10 px of a black band, edges at 10, 22, …, 106 (9 edges),
        // then 10 px of a white band. The window's half width is 9 px (0.75 · 12).
        let p = square(116, 12, 10, 0.2, 0.9);
        let s = band_edges(&p);
        assert_eq!(s.window_half_px, 9);
        let pos: Vec<f64> = s.edges.iter().map(|e| e.position_px).collect();
        let expect: Vec<f64> = (0..9).map(|k| 10.0 + 12.0 * k as f64).collect();
        assert_eq!(pos, expect);
        assert!(s.edges[0].rising && !s.edges[1].rising);
        // 8 bands of 0.05 m in 96 px at 2 m: width 116 · 0.4 / 96 = 0.48333 m.
        let m = fov_from_profile(&p, 116, 87, true, 2.0, 0.05).unwrap();
        assert_eq!(m.bands_used, 8);
        assert!(close(m.scene_width_m, 116.0 * 0.4 / 96.0, 1e-12));
        assert!(close(m.horizontal_deg, 2.0 * (116.0 * 0.4 / 96.0 / 4.0f64).atan().to_degrees(), 1e-10));
    }

    #[test]
    fn edges_nearer_the_end_than_the_window_are_given_up() {
        // Bands of 12 px from 5 px: the edges at 5 and 101 px lie within 9 px of an end.
        let p = square(108, 12, 5, 0.2, 0.9);
        let pos: Vec<f64> = band_edges(&p).edges.iter().map(|e| e.position_px).collect();
        let expect: Vec<f64> = (1..8).map(|k| 5.0 + 12.0 * k as f64).collect();
        assert_eq!(pos, expect);
    }

    #[test]
    fn a_ramp_at_the_end_is_no_edge() {
        // Bands of 10 px up to 150 px, the last black, then a step up and a smooth fall from
        // 0.9 to 0.3: a window cut short at the end would see the last samples well below its
        // midrange, and put a falling edge at the ramp's last zero of `p − t` (158.5 px).
        let mut p = square(150, 10, 10, 0.1, 1.0);
        p.extend((0..50).map(|i| 0.9 * 3f64.powf(-f64::from(i) / 49.0)));
        let s = band_edges(&p);
        assert_eq!(s.edges.len(), 15, "{:?}", s.edges);
        // The plateau right of the step is the falling ramp, so its midpoint is a little low.
        assert!(close(s.edges[14].position_px, 150.0, 0.05), "{:?}", s.edges);
    }

    #[test]
    fn sub_pixel_edges_interpolate() {
        // Pixel 9, between white ones and black ones, 3/4 white: the profile falls from 0.75 at
        // 9.5 to 0 at 10.5, crossing the midway threshold 0.5 at 9.5 + 0.25 / 0.75 (the true
        // edge, 9.75, is not found exactly: the interpolation is linear between centres).
        let mut p = square(60, 10, 0, 0.0, 1.0);
        p[9] = 0.75;
        let s = band_edges(&p);
        assert!(close(s.edges[0].position_px, 9.5 + 0.25 / 0.75, 1e-9), "{:?}", s.edges[0]);
        assert!(!s.edges[0].rising);
    }

    #[test]
    fn a_column_gives_the_vertical_angle() {
        // 80 rows of 8 px bands: edges 8, 16, …, 72 (9 edges, 8 bands, 64 px); 0.1 m bands at
        // 1.6 m: height 80 · 0.8 / 64 = 1.0 m, tan(v/2) = 0.3125, tan(h/2) = 0.3125 · 4/3.
        let p = square(80, 8, 0, 10.0, 50.0);
        let m = fov_from_profile(&p, 120, 80, false, 1.6, 0.1).unwrap();
        assert!(close(m.vertical_deg, 2.0 * 0.3125f64.atan().to_degrees(), 1e-10));
        assert!(close(m.horizontal_deg, 2.0 * (0.3125f64 * 1.5).atan().to_degrees(), 1e-10));
        assert!(close(m.scene_height_m, 1.0, 1e-12) && close(m.scene_width_m, 1.5, 1e-12));
        assert!(!m.along_width);
    }

    #[test]
    fn a_beam_spot_does_not_hide_the_dim_bands() {
        // Bands of 20 px, white 0.6 and black 0.04 under an illumination rising from 1 to 2,
        // with a hard-edged spot of 20 from 110 to 150 px (starting and ending inside black
        // bands): Otsu's threshold alone falls between the spot's white (12) and all the rest,
        // so it finds only the two edges inside the spot; and no one threshold could do, as the
        // black in the spot (0.8) outshines the white at the left (0.6).
        let n = 300;
        let p: Vec<f64> = (0..n)
            .map(|i| {
                let r = if (i / 20) % 2 == 0 { 0.6 } else { 0.04 };
                let e = if (110..150).contains(&i) { 20.0 } else { 1.0 + i as f64 / 300.0 };
                r * e
            })
            .collect();
        let s = band_edges(&p);
        let pos: Vec<f64> = s.edges.iter().map(|e| e.position_px).collect();
        assert_eq!(pos.len(), 14, "{s:?}");
        for (k, x) in pos.iter().enumerate() {
            // The threshold's slope along the illumination gradient moves a crossing by a few
            // hundredths of a pixel.
            assert!(close(*x, 20.0 * (k + 1) as f64, 0.05), "edge {k}: {x}");
        }
        assert_eq!(s.window_half_px, 15);
    }

    #[test]
    fn noise_on_a_flat_stretch_gives_no_edges() {
        // Bands over the first half, then a flat grey with ±1 % pseudo-random noise.
        let mut state = 12345u64;
        let mut rnd = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let p: Vec<f64> = (0..200)
            .map(|i| if i < 100 { if (i / 10) % 2 == 0 { 1.0 } else { 0.1 } } else { 0.5 + 0.01 * rnd() })
            .collect();
        let s = band_edges(&p);
        // Edges at 10, …, 90 and the black band's end at 100, none in the noise.
        assert_eq!(s.edges.len(), 10, "{:?}", s.edges);
        assert!(close(s.edges[9].position_px, 100.0, 0.05), "{:?}", s.edges);
    }

    #[test]
    fn errors_name_the_value() {
        let p = square(100, 10, 0, 0.1, 1.0);
        let e = fov_from_profile(&p, 100, 75, true, 0.0, 0.1).unwrap_err();
        assert_eq!(e, FovError::Distance { distance_m: 0.0 });
        assert!(e.to_string().contains("0 m"));
        let e = fov_from_profile(&p, 100, 75, true, 1.0, f64::NAN).unwrap_err();
        assert!(matches!(e, FovError::Band { .. }) && e.to_string().contains("NaN m"));
        let e = fov_from_profile(&p, 99, 75, true, 1.0, 0.1).unwrap_err();
        assert!(matches!(e, FovError::ProfileLength { len_px: 100, expected_px: 99, .. }));
        let e = fov_from_profile(&[1.0; 5], 5, 5, true, 1.0, 0.1).unwrap_err();
        assert!(matches!(e, FovError::ProfileTooShort { .. }));
        let e = fov_from_profile(&[0.3; 50], 50, 40, true, 1.0, 0.1).unwrap_err();
        assert!(matches!(e, FovError::Flat { .. }) && e.to_string().contains("band edges"));
        let mut q = p.clone();
        q[7] = f64::INFINITY;
        assert!(matches!(
            fov_from_profile(&q, 100, 75, true, 1.0, 0.1),
            Err(FovError::NonFinite { index_px: 7, .. })
        ));
    }

    #[test]
    fn one_blob_is_no_strip() {
        // A bright spot on a plain board: two edges.
        let p: Vec<f64> = (0..100).map(|i| if (40..60).contains(&i) { 5.0 } else { 1.0 }).collect();
        let e = fov_from_profile(&p, 100, 75, true, 1.0, 0.1).unwrap_err();
        assert_eq!(e, FovError::TooFewEdges { found: 2, needed: 3 });
        assert!(e.to_string().starts_with("found 2 band edges; need at least 3"));
    }

    #[test]
    fn uneven_edges_are_refused() {
        // Bands of 10 px with every other interval 25 px wide: no run of even bands.
        let p = from_edges(100, &[10, 20, 45, 55, 80, 90], 0.1, 1.0);
        let e = fov_from_profile(&p, 100, 75, true, 1.0, 0.1).unwrap_err();
        match &e {
            FovError::UnevenBands { index, width_px, median_px, .. } => {
                assert_eq!(*index, 2);
                // Intervals 10, 25, 10, 25, 10: median 10.
                assert!(close(*width_px, 25.0, 1e-9) && close(*median_px, 10.0, 1e-9));
            }
            other => panic!("{other:?}"),
        }
        assert!(e.to_string().contains("band edges are unevenly spaced"), "{e}");
    }

    #[test]
    fn the_longest_even_run_is_used_and_the_rest_reported() {
        // Bands of 12 px from 10 px, white 1.0 and black 0.05, but the white band 70..82 is
        // dimmed to 0.2 from 76 px (the rim of a beam spot): a step of 5× inside the band, more
        // than its edge's 4×, so it passes for the edge, and the true one at 82 px is missed.
        let mut p = from_edges(130, &[10, 22, 34, 46, 58, 70, 82, 94, 106, 118], 0.05, 1.0);
        for v in &mut p[76..82] {
            *v = 0.2;
        }
        let s = band_edges(&p);
        let found: Vec<f64> = s.edges.iter().map(|e| e.position_px).collect();
        assert_eq!(found, [10.0, 22.0, 34.0, 46.0, 58.0, 70.0, 76.0, 94.0, 106.0, 118.0]);
        // Intervals 12 × 5, 6, 18, 12, 12: the run 10..70 px holds 5 of the 9.
        let m = fov_from_profile(&p, 130, 97, true, 1.0, 0.1).unwrap();
        assert_eq!(m.edges_px, [10.0, 22.0, 34.0, 46.0, 58.0, 70.0]);
        assert_eq!(m.bands_used, 5);
        assert_eq!(m.edges_left_out_px, [76.0, 94.0, 106.0, 118.0]);
        assert!(m.warnings.len() == 1 && m.warnings[0].contains("4 of 10 band edges left out"), "{m:?}");
        // Width 130 · 0.5 / 60 m at 1 m.
        assert!(close(m.scene_width_m, 130.0 * 0.5 / 60.0, 1e-12));
    }

    #[test]
    fn steadily_growing_intervals_are_flagged() {
        // Intervals 10, 11, …, 15 px (within 30 % of the median 12.5 px): a board turned away.
        // The fitted line rises by about 5 px over the span, 40 % of the mean 12.5 px.
        let p = from_edges(120, &[10, 20, 31, 43, 56, 70, 85], 0.1, 1.0);
        let m = fov_from_profile(&p, 120, 90, true, 1.0, 0.1).unwrap();
        assert_eq!(m.bands_used, 6);
        assert!(m.warnings.len() == 1 && m.warnings[0].contains("grow steadily by 40 %"), "{:?}", m.warnings);
        // Even bands raise no warning.
        let even = fov_from_profile(&square(100, 10, 0, 0.1, 1.0), 100, 75, true, 1.0, 0.1).unwrap();
        assert!(even.warnings.is_empty() && even.edges_left_out_px.is_empty());
    }

    #[test]
    fn otsu_splits_two_clusters_midway() {
        assert_eq!(otsu_threshold(&[1.0, 1.0, 1.0, 3.0, 3.0]), 2.0);
        assert_eq!(otsu_threshold(&[2.0, 2.0]), 2.0);
    }

    #[test]
    fn sliding_extrema_match_brute_force() {
        let p = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0, 5.0, 3.0];
        for h in 0..12 {
            let (lo, hi) = sliding_extrema(&p, h);
            for i in 0..p.len() {
                let w = &p[i.saturating_sub(h)..=(i + h).min(p.len() - 1)];
                assert_eq!(lo[i], w.iter().copied().fold(f64::INFINITY, f64::min));
                assert_eq!(hi[i], w.iter().copied().fold(f64::NEG_INFINITY, f64::max));
            }
        }
    }

    #[test]
    fn measure_fov_averages_rows_and_subtracts_the_black_level() {
        // 40 × 10 grey image: bands of 4 px (values 100/20 DN above a black level of 10).
        let (w, h) = (40u32, 10u32);
        let samples: Vec<f64> =
            (0..h).flat_map(|_| (0..w).map(|x| if (x / 4) % 2 == 0 { 110.0 } else { 30.0 })).collect();
        let img = Decoded::new(w, h, 1, 8, samples).unwrap();
        let m = measure_fov(&img, Profile::MiddleRow, 1.0, 0.1, 10.0).unwrap();
        // Edges 4 … 36: 8 bands in 32 px, width 40 · 0.8 / 32 = 1 m.
        assert_eq!(m.bands_used, 8);
        assert!(close(m.scene_width_m, 1.0, 1e-12));
        assert!(close(m.threshold, 60.0, 1e-12));
        assert!(matches!(
            measure_fov(&img, Profile::Row(10), 1.0, 0.1, 0.0),
            Err(FovError::OutOfImage { what: "row", index: 10, .. })
        ));
        // A column runs along the bands: flat.
        assert!(matches!(measure_fov(&img, Profile::Column(3), 1.0, 0.1, 0.0), Err(FovError::Flat { .. })));
        assert!(matches!(
            measure_fov(&img, Profile::Row(0), 1.0, 0.1, -1.0),
            Err(FovError::BlackLevel { .. })
        ));
    }
}
