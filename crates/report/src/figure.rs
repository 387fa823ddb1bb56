//! A plot rendered for a report: its SVG and PNG at one size, with a caption, and the empty
//! axes drawn in its place when there is nothing to plot (so a report never loses a figure).

use crate::{Error, LinePlot, Plot, RefLine};

/// Size of every plot [px].
pub const PLOT_SIZE: (u32, u32) = (900, 600);

/// A rendered figure.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File stem under `plots/`.
    pub name: String,
    /// Caption.
    pub caption: String,
    /// SVG text.
    pub svg: String,
    /// PNG bytes.
    pub png: Vec<u8>,
}

/// Renders `plot` as SVG and PNG at [`PLOT_SIZE`].
///
/// A plot with nothing to draw (no finite values: nothing detectable, nothing feasible) is not
/// an error: it is drawn as empty axes under its title, labelled "nothing to plot" with the
/// reason, and the caption says so.
pub fn render_figure(name: &str, caption: &str, plot: Plot) -> Result<Figure, Error> {
    render_figure_sized(name, caption, plot, PLOT_SIZE)
}

/// [`render_figure`] at `(width, height)` px; errors are [`Error::Drawing`], naming `name`.
pub fn render_figure_sized(
    name: &str,
    caption: &str,
    plot: Plot,
    (w, h): (u32, u32),
) -> Result<Figure, Error> {
    let drawing = |e: Error| Error::Drawing { name: name.to_string(), message: e.to_string() };
    let drawn = plot.to_svg(w, h).and_then(|svg| Ok((svg, plot.to_png(w, h)?)));
    let (svg, png, caption) = match drawn {
        Ok((svg, png)) => (svg, png, caption.to_string()),
        Err(Error::Empty(why)) => {
            let (title, x, y) = match &plot {
                Plot::Line(p) => (p.title.clone(), p.x_label.clone(), p.y_label.clone()),
                Plot::Heat(p) => (p.title.clone(), p.x_label.clone(), p.y_label.clone()),
            };
            let mut empty = empty_line(&format!("{title} (nothing to plot)"), &x, &y);
            empty.x_range = Some((0.0, 1.0));
            empty.y_range = Some((0.0, 1.0));
            empty.hlines.push(RefLine { value: 0.5, label: format!("nothing to plot: {why}") });
            let empty = Plot::Line(empty);
            (
                empty.to_svg(w, h).map_err(drawing)?,
                empty.to_png(w, h).map_err(drawing)?,
                format!("{caption} Nothing to plot: {why}."),
            )
        }
        Err(e) => return Err(drawing(e)),
    };
    Ok(Figure { name: name.into(), caption, svg, png })
}

/// A line plot with a title and axis labels and nothing else yet: linear axes fitted to the
/// data, no series, markers, bands or reference lines.
pub fn empty_line(title: &str, x: &str, y: &str) -> LinePlot {
    LinePlot {
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        x_log: false,
        y_log: false,
        series: Vec::new(),
        markers: Vec::new(),
        bands: Vec::new(),
        hlines: Vec::new(),
        vlines: Vec::new(),
        x_range: None,
        y_range: None,
    }
}
