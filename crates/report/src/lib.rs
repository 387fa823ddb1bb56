//! Plots and self-contained HTML reports for uwllf.
//!
//! This crate holds no physics: it takes plain numbers and labels and draws them.
//!
//! - [`Plot`] ([`LinePlot`] or [`Heatmap`]) renders to SVG ([`Plot::to_svg`]) or PNG
//!   ([`Plot::to_png`]). Text uses a font embedded in the binary (Ubuntu Light, from
//!   `epaint_default_fonts`), registered as `sans-serif`, so rendering works on a machine
//!   with no fonts installed.
//! - [`Report`] assembles headings, paragraphs, tables, notes and inline SVG figures into
//!   one HTML file that loads nothing from anywhere else; [`check_self_contained`] verifies
//!   that, and [`write_atomic`] writes files so an interrupted run leaves no partial output.
//!
//! Colours: series, markers and categories use the Okabe–Ito palette ([`PALETTE`]), which
//! stays distinguishable under the common colour-vision deficiencies; continuous heat maps
//! use viridis, which is perceptually uniform and readable in grey scale.

#![deny(missing_docs)]

mod bitmap;
mod canvas;
mod check;
mod contour;
mod encode;
mod error;
mod figure;
mod file;
mod heat;
mod line;
mod number;
mod palette;
mod plot;
mod report;
mod scale;

pub use check::check_self_contained;
pub use error::Error;
pub use figure::{Figure, PLOT_SIZE, empty_line, render_figure, render_figure_sized};
pub use file::write_atomic;
pub use heat::{Annotation, Contour, Gaps, Heatmap, Polyline};
pub use line::{Band, LinePlot, Marker, RefLine, Series, SeriesKind, Style};
pub use number::{num, opt_num};
pub use palette::{NO_DATA, PALETTE, Rgb, palette_color, viridis};
pub use plot::Plot;
pub use report::{NoteKind, Report};
