//! Line charts of recorded and simulated signals: SVG laid out by plotters and written by
//! [`crate::svg`], and the same
//! chart as a PNG rendered from that SVG by resvg, for reports, slides and documents
//! that take no SVG. The PNG's text is set in DejaVu Sans, built into the crate
//! (`report/fonts/`, Bitstream Vera licence), so it looks the same on a machine with
//! no fonts installed.

use crate::svg::SvgWriter;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use resvg::{tiny_skia, usvg};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// DejaVu Sans 2.37 (Debian's fonts-dejavu-core), the PNGs' font.
const FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
/// Pixels per SVG unit of the PNGs: 900 × 500 charts become 1350 × 750 pixels (about
/// 0.45 MB each), the width the HTML reports show them at.
const PNG_SCALE: f32 = 1.5;

/// Which files a command writes of each chart (`--plots`, the same on every subcommand
/// that draws): the SVG, the SVG and a PNG rendered from it, or none. The PNG costs some
/// 25 ms a chart where the SVG costs well under 1, so it is drawn only when asked for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Plots {
    /// No charts.
    None,
    /// Each chart as SVG.
    #[default]
    Svg,
    /// Each chart as SVG and, beside it, as a 1350 × 750 PNG (`--plots png`).
    SvgAndPng,
}

/// `--plots`'s help, the same on every subcommand.
pub const PLOTS_HELP: &str = "The charts to write: svg (each as SVG), png (each as SVG and as a \
     1350 × 750 PNG beside it, for documents that take no SVG; some 25 ms a chart) or none";

impl std::str::FromStr for Plots {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        match text {
            "none" => Ok(Plots::None),
            "svg" => Ok(Plots::Svg),
            "png" => Ok(Plots::SvgAndPng),
            _ => Err(format!("'{text}' is not svg, png or none")),
        }
    }
}

impl std::fmt::Display for Plots {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Plots::None => "none",
            Plots::Svg => "svg",
            Plots::SvgAndPng => "png",
        })
    }
}

impl Plots {
    /// Whether any chart is drawn.
    pub fn any(self) -> bool {
        self != Plots::None
    }

    /// The files the chart `svg` (a path ending `.svg`) is written as: none, the SVG, or
    /// the SVG and the PNG beside it.
    pub fn files(self, svg: &Path) -> Vec<PathBuf> {
        match self {
            Plots::None => Vec::new(),
            Plots::Svg => vec![svg.to_path_buf()],
            Plots::SvgAndPng => vec![svg.to_path_buf(), svg.with_extension("png")],
        }
    }

    /// The line a command prints under the files it wrote: which charts were written and
    /// how to get the others.
    pub fn note(self) -> &'static str {
        match self {
            Plots::None => "plots: none (--plots none); --plots svg or --plots png draws them",
            Plots::Svg => {
                "plots: SVG only; --plots png writes a PNG beside each (slower), --plots none \
                 leaves them out"
            }
            Plots::SvgAndPng => {
                "plots: SVG and PNG (--plots png); --plots svg leaves the PNGs out (faster)"
            }
        }
    }
}

/// One line of a chart.
pub struct Series<'a> {
    pub name: &'a str,
    pub x: &'a [f64],
    /// The values; NaN where there is none (the line is broken there).
    pub y: &'a [f64],
    /// Draw dashed (e.g. a reference) rather than solid.
    pub dashed: bool,
}

/// A horizontal band shaded behind the lines (e.g. the 6–10 % strain risk band).
pub struct Band<'a> {
    pub name: &'a str,
    pub low: f64,
    pub high: f64,
}

const COLOURS: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
];

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    // comparisons rather than `f64::min`'s NaN handling: the values are finite here
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (if v < lo { v } else { lo }, if v > hi { v } else { hi })
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        lo.abs().max(1.0) * 0.05
    };
    (lo - pad, hi + pad)
}

/// The fonts the PNGs are rendered with: the built-in DejaVu Sans for every family.
fn fonts() -> Arc<usvg::fontdb::Database> {
    static FONTS: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            let mut db = usvg::fontdb::Database::new();
            db.load_font_data(FONT.to_vec());
            db.set_sans_serif_family("DejaVu Sans");
            db.set_serif_family("DejaVu Sans");
            db.set_monospace_family("DejaVu Sans");
            Arc::new(db)
        })
        .clone()
}

/// Renders the SVG text `svg` as the PNG file `png`, white behind, in 8-bit RGB (the
/// chart is opaque: an alpha channel would only add a quarter to the file).
fn write_png(svg: &str, png: &Path) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("cannot render {}: {e}", png.display());
    CANVAS.with_borrow_mut(|canvas| {
        let pixmap = rasterise(&for_resvg(svg), canvas).map_err(|e| err(&e))?;
        let rgb: Vec<u8> = pixmap
            .pixels()
            .iter()
            .flat_map(|p| [p.red(), p.green(), p.blue()])
            .collect();
        let file = crate::output::create_new(png).map_err(|e| err(&e))?;
        let mut encoder = png::Encoder::new(
            std::io::BufWriter::new(file),
            pixmap.width(),
            pixmap.height(),
        );
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        // fdeflate's: an eighth of the default level's instructions on these charts, the
        // files no larger than the RGBA ones at the default level were
        encoder.set_compression(png::Compression::Fast);
        let mut writer = encoder.write_header().map_err(|e| err(&e))?;
        writer.write_image_data(&rgb).map_err(|e| err(&e))?;
        writer.finish().map_err(|e| err(&e))
    })
}

thread_local! {
    /// The pixels the charts are rendered into, kept for the next chart of the same size.
    static CANVAS: std::cell::RefCell<Option<tiny_skia::Pixmap>> =
        const { std::cell::RefCell::new(None) };
}

/// The SVG text `svg` rendered at [`PNG_SCALE`] into `canvas` (allocated when it is not
/// of the chart's size), white behind.
fn rasterise<'c>(
    svg: &str,
    canvas: &'c mut Option<tiny_skia::Pixmap>,
) -> Result<&'c tiny_skia::Pixmap, String> {
    let options = usvg::Options {
        fontdb: fonts(),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| e.to_string())?;
    let size = tree
        .size()
        .to_int_size()
        .scale_by(PNG_SCALE)
        .ok_or("the chart has no size")?;
    let (w, h) = (size.width(), size.height());
    if canvas
        .as_ref()
        .is_none_or(|c| (c.width(), c.height()) != (w, h))
    {
        *canvas = None;
    }
    let pixmap = match canvas {
        Some(pixmap) => pixmap,
        None => {
            canvas.insert(tiny_skia::Pixmap::new(w, h).ok_or_else(|| format!("{w} × {h} pixels"))?)
        }
    };
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(PNG_SCALE, PNG_SCALE),
        &mut pixmap.as_mut(),
    );
    Ok(pixmap)
}

/// `svg` prepared for resvg: the opacities given to the paints ([`paint_opacity`]), and
/// the grid's and ticks' lines (plotters' only `<line>`s, all of them horizontal or
/// vertical) drawn with crisp edges: whole pixels, not anti-aliased, in a third of the
/// instructions of the supersampled strokes.
fn for_resvg(svg: &str) -> String {
    paint_opacity(svg).replace("<line ", "<line shape-rendering=\"crispEdges\" ")
}

/// `svg` with each element's `opacity` given to its paint (`fill-opacity`,
/// `stroke-opacity`): the same picture, for plotters paints every element with a fill or a
/// stroke, never both, while resvg composites an element's `opacity` through a layer of
/// its own (a third of the time of a chart's 170 translucent grid lines). Plotters escapes
/// `"` in text, so the attribute is never matched inside a label.
fn paint_opacity(svg: &str) -> String {
    const ATTRIBUTE: &str = " opacity=\"";
    let mut out = String::with_capacity(svg.len() + svg.len() / 4);
    let mut rest = svg;
    while let Some(at) = rest.find(ATTRIBUTE) {
        let value = &rest[at + ATTRIBUTE.len()..];
        let Some(len) = value.find('"') else { break };
        out.push_str(&rest[..at]);
        let value = &value[..len];
        let _ = write!(out, " fill-opacity=\"{value}\" stroke-opacity=\"{value}\"");
        rest = &rest[at + ATTRIBUTE.len() + len + 1..];
    }
    out.push_str(rest);
    out
}

/// The corner of the plot whose box (a third of the width, a quarter of the height) holds
/// the fewest of the points the lines are `drawn` through, so that the legend covers as
/// little of them as it can. The drawn points, not the series' own: a line reduced to its
/// pixel columns passes where its samples do, and counting a cosim's 20,001 samples four
/// times over was a third of drawing its chart (callgrind, stop 34).
fn legend_corner(
    drawn: &[(f64, f64)],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> SeriesLabelPosition {
    let (w, h) = ((x1 - x0) / 3.0, (y1 - y0) / 4.0);
    let corners = [
        (SeriesLabelPosition::UpperRight, x1 - w, x1, y1 - h, y1),
        (SeriesLabelPosition::UpperLeft, x0, x0 + w, y1 - h, y1),
        (SeriesLabelPosition::LowerRight, x1 - w, x1, y0, y0 + h),
        (SeriesLabelPosition::LowerLeft, x0, x0 + w, y0, y0 + h),
    ];
    let inside = |&(_, xa, xb, ya, yb): &(SeriesLabelPosition, f64, f64, f64, f64)| {
        drawn
            .iter()
            .filter(|(x, y)| (xa..=xb).contains(x) && (ya..=yb).contains(y))
            .count()
    };
    corners
        .iter()
        .min_by_key(|c| inside(c))
        .map_or(SeriesLabelPosition::UpperRight, |c| c.0.clone())
}

/// The index ranges of the runs of finite points of `series`, in order (none when it has
/// no finite point): a missing value (NaN) is a gap in the line, not a line across it.
fn finite_runs<'s>(series: &'s Series) -> impl Iterator<Item = std::ops::Range<usize>> + 's {
    let n = series.x.len().min(series.y.len());
    let finite = move |i: usize| series.x[i].is_finite() && series.y[i].is_finite();
    let mut at = 0;
    std::iter::from_fn(move || {
        let start = (at..n).find(|&i| finite(i))?;
        let end = (start..n).find(|&i| !finite(i)).unwrap_or(n);
        at = end;
        Some(start..end)
    })
}

/// The points of the line through `points` that draw it at the plot's resolution, pushed
/// to `kept`: of each run of consecutive points in one pixel column (`column` of x), the
/// first, the lowest, the highest and the last, in their order (the first of equally low
/// ones, the last of equally high ones). The line through them covers the same stretch of
/// the column and enters and leaves it the same way, so a spike one sample wide stays
/// (taking every n-th point would lose it); a cosim's 20,001 samples become at most four
/// per column. One pass, each point's column computed once.
fn per_column(
    points: impl Iterator<Item = (f64, f64)>,
    column: impl Fn(f64) -> i32,
    kept: &mut Vec<(f64, f64)>,
) {
    let mut run: Option<(i32, ColumnRun)> = None;
    for (i, p) in points.enumerate() {
        let c = column(p.0);
        match &mut run {
            Some((at, r)) if *at == c => r.add(i, p),
            _ => {
                if let Some((_, r)) = run.replace((c, ColumnRun::new(i, p))) {
                    r.push_to(kept);
                }
            }
        }
    }
    if let Some((_, r)) = run {
        r.push_to(kept);
    }
}

/// The pixel column plotters draws an x at (`RangedCoordf64::map` over the x axis'
/// pixels, which `translate` computes with the y), without `map`'s `floor`, a libm call
/// per point on x86-64's baseline (no SSE4.1): for an x right of the axis' start the
/// value floored is positive, and there truncating is flooring. The same arithmetic,
/// so the same column (`the_pixel_column_is_plotters_own` holds them equal); anything
/// else goes to `map` itself.
struct PixelColumn {
    spec: RangedCoordf64,
    pixels: (i32, i32),
    start: f64,
    span: f64,
    width: f64,
}

impl PixelColumn {
    fn of<DB: DrawingBackend>(chart: &Plot<DB>) -> Self {
        let spec = chart.as_coord_spec();
        let pixels = spec.get_x_axis_pixel_range();
        let x = spec.x_spec().clone();
        let (start, end) = (x.range().start, x.range().end);
        PixelColumn {
            spec: x,
            pixels: (pixels.start, pixels.end),
            start,
            span: end - start,
            width: f64::from(pixels.end - pixels.start),
        }
    }

    fn at(&self, x: f64) -> i32 {
        let floored = self.width * ((x - self.start) / self.span) + 1e-3;
        if self.span != 0.0 && self.width > 0.0 && (0.0..1e9).contains(&floored) {
            self.pixels.0 + floored as i32
        } else {
            self.spec.map(&x, self.pixels)
        }
    }
}

/// The points [`per_column`] keeps of one column's run so far, each with its place in the
/// line: the first, the lowest, the highest and the last.
struct ColumnRun {
    picks: [(usize, (f64, f64)); 4],
}

impl ColumnRun {
    fn new(i: usize, p: (f64, f64)) -> Self {
        ColumnRun { picks: [(i, p); 4] }
    }

    fn add(&mut self, i: usize, p: (f64, f64)) {
        let [_, low, high, last] = &mut self.picks;
        if p.1.total_cmp(&low.1 .1).is_lt() {
            *low = (i, p);
        }
        if p.1.total_cmp(&high.1 .1).is_ge() {
            *high = (i, p);
        }
        *last = (i, p);
    }

    /// The picks in the line's order, each once.
    fn push_to(mut self, kept: &mut Vec<(f64, f64)>) {
        self.picks.sort_unstable_by_key(|pick| pick.0);
        let mut last = None;
        for (i, p) in self.picks {
            if last != Some(i) {
                kept.push(p);
                last = Some(i);
            }
        }
    }
}

/// A stretch of the x axis shaded behind the lines, e.g. a stance from foot strike to
/// foot off on a plot over time.
pub struct Span<'a> {
    /// Its legend entry; spans of the same name share one.
    pub name: &'a str,
    pub start: f64,
    pub end: f64,
    /// Its colour, of the [`palette`] (so that a foot's stances match its curve); grey
    /// when `None`.
    pub colour: Option<usize>,
}

/// A line chart: lines over optional horizontal bands and vertical spans.
pub struct Chart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: &'a [Series<'a>],
    pub bands: &'a [Band<'a>],
    pub spans: &'a [Span<'a>],
    /// Each series' colour, of the [`palette`]; the palette in turn when empty.
    pub colours: &'a [usize],
}

/// The charts' colours by index: blue, red, green, purple, orange. The gait-lab convention
/// draws the left side in [`LEFT`] and the right in [`RIGHT`].
pub fn palette(i: usize) -> (u8, u8, u8) {
    let c = COLOURS[i % COLOURS.len()];
    (c.0, c.1, c.2)
}

/// The left side's colour (red), as Vicon's and pyCGM2's plots draw it.
pub const LEFT: usize = 1;
/// The right side's colour (green).
pub const RIGHT: usize = 2;

/// A line's colour: the i-th of the palette, in turn.
fn colour(i: usize) -> RGBColor {
    COLOURS[i % COLOURS.len()]
}

impl<'a> Chart<'a> {
    /// A chart of `series` with no band or span.
    pub fn new(
        title: &'a str,
        x_label: &'a str,
        y_label: &'a str,
        series: &'a [Series<'a>],
    ) -> Self {
        Chart {
            title,
            x_label,
            y_label,
            series,
            bands: &[],
            spans: &[],
            colours: &[],
        }
    }

    /// With `bands` shaded across the plot.
    pub fn bands(self, bands: &'a [Band<'a>]) -> Self {
        Chart { bands, ..self }
    }

    /// With `spans` of the x axis shaded.
    pub fn spans(self, spans: &'a [Span<'a>]) -> Self {
        Chart { spans, ..self }
    }

    /// With the series in these colours of the [`palette`].
    pub fn colours(self, colours: &'a [usize]) -> Self {
        Chart { colours, ..self }
    }

    /// Writes the chart as `plots` asks: as SVG to `path` (ending `.svg`) and, with
    /// [`Plots::SvgAndPng`], as a PNG beside it; returns every file written, in that order
    /// ([`Plots::files`]).
    pub fn draw(&self, path: &Path, plots: Plots) -> Result<Vec<PathBuf>, String> {
        if !plots.any() {
            return Ok(Vec::new());
        }
        let svg = self.svg(path, true)?;
        crate::output::write_new(path, svg.as_bytes()).map_err(|e| cannot_draw(path, &e))?;
        if plots == Plots::SvgAndPng {
            write_png(&svg, &path.with_extension("png"))?;
        }
        Ok(plots.files(path))
    }

    /// The chart's SVG text (`path` names it in errors); each line reduced to what its
    /// pixel columns draw ([`per_column`]) when `reduce`.
    fn svg(&self, path: &Path, reduce: bool) -> Result<String, String> {
        let mut svg = String::new();
        let root = SvgWriter::new(&mut svg, (900, 500)).into_drawing_area();
        self.draw_on(&root, path, reduce)?;
        drop(root);
        Ok(svg)
    }

    /// Draws the chart on `root`, a 900 × 500 area, and presents it.
    fn draw_on<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        path: &Path,
        reduce: bool,
    ) -> Result<(), String> {
        let err = |e: &dyn std::fmt::Display| cannot_draw(path, e);
        // each time axis once: a cosim's nine curves share one
        let mut axes: Vec<&[f64]> = Vec::new();
        for s in self.series {
            if !axes.iter().any(|a| std::ptr::eq(*a, s.x)) {
                axes.push(s.x);
            }
        }
        let (x0, x1) = range(axes.iter().flat_map(|x| x.iter().copied()));
        let (y0, y1) = range(
            self.series
                .iter()
                .flat_map(|s| s.y.iter().copied())
                .chain(self.bands.iter().flat_map(|b| [b.low, b.high])),
        );
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(root)
            .caption(self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(self.x_label)
            .y_desc(self.y_label)
            .draw()
            .map_err(|e| err(&e))?;
        self.draw_spans(&mut chart, (x0, x1), (y0, y1), path)?;
        self.draw_bands(&mut chart, (x0, x1), path)?;
        let drawn = self.draw_lines(&mut chart, path, reduce)?;
        chart
            .configure_series_labels()
            .position(legend_corner(&drawn, (x0, x1), (y0, y1)))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))
    }

    /// The spans, shaded over the plot's x range `x` and full height `y`, one legend
    /// entry per name.
    fn draw_spans<DB: DrawingBackend>(
        &self,
        chart: &mut Plot<DB>,
        (x0, x1): (f64, f64),
        (y0, y1): (f64, f64),
        path: &Path,
    ) -> Result<(), String> {
        let mut named: Vec<&str> = Vec::new();
        for span in self.spans {
            // translucent, so that the grid and overlapping spans (double support) show
            let fill = span
                .colour
                .map_or(RGBColor(128, 128, 128), colour)
                .mix(0.18);
            // clipped to the plot, so that a span past the data does not widen it
            let (a, b) = (span.start.max(x0), span.end.min(x1));
            if a.is_nan() || b.is_nan() || a >= b {
                continue;
            }
            let drawn = chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(a, y0), (b, y1)],
                    fill.filled(),
                )))
                .map_err(|e| cannot_draw(path, &e))?;
            if !named.contains(&span.name) {
                named.push(span.name);
                drawn.label(span.name).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 15, y + 5)], fill.filled())
                });
            }
        }
        Ok(())
    }

    /// The bands, shaded across the plot's x range `x`.
    fn draw_bands<DB: DrawingBackend>(
        &self,
        chart: &mut Plot<DB>,
        (x0, x1): (f64, f64),
        path: &Path,
    ) -> Result<(), String> {
        for band in self.bands {
            // amber, apart from every line's and span's colour
            let fill = RGBColor(255, 195, 115).mix(0.5);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, band.low), (x1, band.high)],
                    fill.filled(),
                )))
                .map_err(|e| cannot_draw(path, &e))?
                .label(band.name)
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], fill.filled()));
        }
        Ok(())
    }

    /// The series, solid or dashed, broken where a value is missing; each piece reduced
    /// to what its pixel columns draw when `reduce`. Returns the points drawn through.
    fn draw_lines<DB: DrawingBackend>(
        &self,
        chart: &mut Plot<DB>,
        path: &Path,
        reduce: bool,
    ) -> Result<Vec<(f64, f64)>, String> {
        let column = PixelColumn::of(chart);
        let column = |x: f64| column.at(x);
        let mut drawn = Vec::new();
        let mut points = Vec::new();
        for (i, s) in self.series.iter().enumerate() {
            let colour = colour(self.colours.get(i).copied().unwrap_or(i));
            let style = colour.stroke_width(2);
            for (k, run) in finite_runs(s).enumerate() {
                points.clear();
                let run = s.x[run.clone()]
                    .iter()
                    .copied()
                    .zip(s.y[run].iter().copied());
                match reduce {
                    true => per_column(run, column, &mut points),
                    false => points.extend(run),
                }
                drawn.extend_from_slice(&points);
                let points = points.iter().copied();
                let line = if s.dashed {
                    chart.draw_series(DashedLineSeries::new(points, 6, 4, style))
                } else {
                    chart.draw_series(LineSeries::new(points, style))
                }
                .map_err(|e| cannot_draw(path, &e))?;
                // one legend entry per series, however many pieces it is drawn in
                if k == 0 {
                    line.label(s.name).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 15, y)], colour.stroke_width(2))
                    });
                }
            }
        }
        Ok(drawn)
    }
}

/// A chart's plotting area: SVG, both axes linear in f64.
type Plot<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The error of drawing the chart at `path`.
fn cannot_draw(path: &Path, e: &dyn std::fmt::Display) -> String {
    format!("cannot draw {}: {e}", path.display())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A horizontal blue line across the chart: the PNG is the SVG's size times
    /// [`PNG_SCALE`], holds the line in its colour along a whole row of the plot, and
    /// dark pixels of the title's text at the top (the built-in font rendered).
    #[test]
    fn the_png_is_the_chart_with_its_line_and_its_text() {
        let dir = tempfile::tempdir().expect("temp dir");
        let svg = dir.path().join("line.svg");
        let x = [0.0, 1.0];
        let y = [0.5, 0.5];
        let series = [Series {
            name: "flat",
            x: &x,
            y: &y,
            dashed: false,
        }];
        let files = Chart::new("A flat line", "t", "y", &series)
            .draw(&svg, Plots::SvgAndPng)
            .expect("drawn");
        let png = dir.path().join("line.png");
        assert_eq!(files, [svg, png.clone()]);
        let pixmap = tiny_skia::Pixmap::load_png(&png).expect("a PNG");
        assert_eq!((pixmap.width(), pixmap.height()), (1350, 750));
        let rgb = |p: &tiny_skia::PremultipliedColorU8| (p.red(), p.green(), p.blue());
        let near = |(r, g, b): (u8, u8, u8), c: RGBColor| {
            (i32::from(r) - i32::from(c.0)).abs() < 12
                && (i32::from(g) - i32::from(c.1)).abs() < 12
                && (i32::from(b) - i32::from(c.2)).abs() < 12
        };
        let width = pixmap.width() as usize;
        let blue_rows: Vec<usize> = pixmap
            .pixels()
            .chunks(width)
            .enumerate()
            .filter(|(_, row)| row.iter().filter(|p| near(rgb(p), COLOURS[0])).count() > width / 2)
            .map(|(i, _)| i)
            .collect();
        assert!(!blue_rows.is_empty(), "no row is mostly the line's blue");
        // the title: dark pixels in the top 40 pixels
        let dark = pixmap.pixels()[..40 * width]
            .iter()
            .filter(|p| p.red() < 80 && p.green() < 80 && p.blue() < 80)
            .count();
        assert!(dark > 200, "{dark} dark pixels where the title is");
    }

    /// A NaN breaks the line: two polylines in the SVG, none across the gap, one legend
    /// entry.
    #[test]
    fn a_missing_value_is_a_gap_in_the_line() {
        let dir = tempfile::tempdir().expect("temp dir");
        let svg = dir.path().join("gap.svg");
        let x = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [1.0, 2.0, f64::NAN, f64::NAN, 2.0, 1.0];
        let series = [Series {
            name: "broken",
            x: &x,
            y: &y,
            dashed: false,
        }];
        Chart::new("Gap", "t", "y", &series)
            .draw(&svg, Plots::Svg)
            .expect("drawn");
        let text = std::fs::read_to_string(&svg).expect("svg");
        let (r, g, b) = palette(0);
        let stroke = format!("stroke=\"#{r:02X}{g:02X}{b:02X}\"");
        let lines: Vec<&str> = text
            .lines()
            .filter(|l| l.contains("<polyline") && l.contains(&stroke))
            .collect();
        // the two pieces, and the legend's sample line
        assert_eq!(lines.len(), 3, "{lines:?}");
        let entries = text.lines().filter(|l| l.trim() == "broken").count();
        assert_eq!(entries, 1);
        assert_eq!(finite_runs(&series[0]).count(), 2);
    }

    /// A span shades its stretch of the x axis, in its colour translucent over the white,
    /// across the plot's height, and nothing beside it; one named twice is one legend entry.
    #[test]
    fn a_span_shades_its_stretch_only() {
        let dir = tempfile::tempdir().expect("temp dir");
        let svg = dir.path().join("span.svg");
        let x = [0.0, 10.0];
        let y = [0.0, 0.0];
        let series = [Series {
            name: "flat",
            x: &x,
            y: &y,
            dashed: false,
        }];
        let spans = [
            Span {
                name: "stance",
                start: 4.0,
                end: 6.0,
                colour: Some(RIGHT),
            },
            Span {
                name: "stance",
                start: 8.0,
                end: 20.0,
                colour: Some(RIGHT),
            },
        ];
        let png = Chart::new("Spans", "t", "y", &series)
            .spans(&spans)
            .draw(&svg, Plots::SvgAndPng)
            .expect("drawn")[1]
            .clone();
        let text = std::fs::read_to_string(&svg).expect("svg");
        let entries = text.lines().filter(|l| l.trim() == "stance").count();
        assert_eq!(entries, 1, "one legend entry");
        let pixmap = tiny_skia::Pixmap::load_png(&png).expect("a PNG");
        let width = pixmap.width() as usize;
        let (r, g, b) = palette(RIGHT);
        let shade = |c: u8| (255.0 + 0.18 * (f64::from(c) - 255.0)).round() as i32;
        let shade = (shade(r), shade(g), shade(b));
        let shaded = |p: &tiny_skia::PremultipliedColorU8| {
            (i32::from(p.red()) - shade.0).abs() <= 3
                && (i32::from(p.green()) - shade.1).abs() <= 3
                && (i32::from(p.blue()) - shade.2).abs() <= 3
        };
        // a row a third of the way down, clear of the line in the middle: where is it shaded?
        let row = &pixmap.pixels()[(pixmap.height() as usize / 3) * width..][..width];
        let mut runs: Vec<(usize, usize)> = Vec::new();
        for i in (0..width).filter(|&i| shaded(&row[i])) {
            match runs.last_mut() {
                // (the grid's lines cross the shade every few pixels)
                Some(run) if i <= run.1 + 8 => run.1 = i,
                _ => runs.push((i, i)),
            }
        }
        assert_eq!(runs.len(), 2, "{runs:?}");
        // the x axis spans the data, 0–10 padded by 5 % each side; the second span is
        // clipped to the plot. The first is 2/11 of the plot wide, the second 2.5/11.
        let plot = (runs[1].1 - runs[0].0) as f64 / (6.5 / 11.0);
        let first = (runs[0].1 - runs[0].0) as f64 / plot;
        let second = (runs[1].1 - runs[1].0) as f64 / plot;
        assert!((first - 2.0 / 11.0).abs() < 0.01, "{first}");
        assert!((second - 2.5 / 11.0).abs() < 0.01, "{second}");
    }
    /// The blue line's polyline points in the SVG text `svg`.
    fn blue_points(svg: &str) -> Vec<(i32, i32)> {
        let (r, g, b) = palette(0);
        let stroke = format!("stroke=\"#{r:02X}{g:02X}{b:02X}\"");
        let line = svg
            .lines()
            .find(|l| l.contains("<polyline") && l.contains(&stroke))
            .expect("the blue line");
        let points = line.split("points=\"").nth(1).expect("points");
        let points = &points[..points.find('"').expect("closed")];
        points
            .split_whitespace()
            .map(|p| {
                let (x, y) = p.split_once(',').expect("x,y");
                (x.parse().expect("x"), y.parse().expect("y"))
            })
            .collect()
    }

    /// 20,000 samples of a sine with a spike up and a dip down one sample wide: the line
    /// reduced to its pixel columns is at most 4 points a column, spans the same extent of
    /// the SVG (the spike and the dip kept, which every 25th sample, the same count, loses)
    /// and draws the same PNG pixels as all 20,000.
    #[test]
    fn a_line_reduced_to_its_pixel_columns_draws_the_same_picture() {
        let n = 20_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 1e-4).collect();
        let mut y: Vec<f64> = x.iter().map(|t| (40.0 * t).sin()).collect();
        y[7_777] = 3.0;
        y[12_345] = -2.0;
        let every_25th = y
            .iter()
            .step_by(25)
            .fold(f64::NEG_INFINITY, |m, &v| m.max(v));
        assert!(every_25th < 1.0, "{every_25th}: the spike would be lost");
        let series = [Series {
            name: "spiky",
            x: &x,
            y: &y,
            dashed: false,
        }];
        let chart = Chart::new("Spikes", "t", "y", &series);
        let path = Path::new("spikes.svg");
        let full = chart.svg(path, false).expect("full");
        let reduced = chart.svg(path, true).expect("reduced");
        let (all, kept) = (blue_points(&full), blue_points(&reduced));
        assert_eq!(all.len(), n);
        let columns = 1 + all.last().expect("a point").0 - all[0].0;
        assert!(
            kept.len() <= 4 * columns as usize,
            "{} of {columns}",
            kept.len()
        );
        let extent = |p: &[(i32, i32)]| {
            p.iter()
                .fold((i32::MAX, i32::MIN, i32::MAX, i32::MIN), |e, &(x, y)| {
                    (e.0.min(x), e.1.max(x), e.2.min(y), e.3.max(y))
                })
        };
        assert_eq!(extent(&kept), extent(&all));
        let (mut a, mut b) = (None, None);
        let full = rasterise(&for_resvg(&full), &mut a).expect("full PNG");
        let reduced = rasterise(&for_resvg(&reduced), &mut b).expect("reduced PNG");
        let differ = full
            .pixels()
            .iter()
            .zip(reduced.pixels())
            .filter(|(p, q)| {
                let d = |u: u8, v: u8| (i32::from(u) - i32::from(v)).abs();
                d(p.red(), q.red())
                    .max(d(p.green(), q.green()))
                    .max(d(p.blue(), q.blue()))
                    > 8
            })
            .count();
        assert_eq!(differ, 0, "pixels that differ by more than 8 levels");
    }

    /// The column [`PixelColumn`] gives an x is the one plotters draws it at, for the
    /// x of a cosim's time axis, at the axis' ends and past them, and on a reversed
    /// and an empty range.
    #[test]
    fn the_pixel_column_is_plotters_own() {
        for (x0, x1) in [
            (-0.1, 2.1),
            (0.0, 1e-9),
            (2.1, -0.1),
            (3.0, 3.0),
            (-5e3, 7e4),
        ] {
            let mut svg = String::new();
            let root = SvgWriter::new(&mut svg, (900, 500)).into_drawing_area();
            let chart = ChartBuilder::on(&root)
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, 0.0..1.0)
                .expect("a chart");
            let column = PixelColumn::of(&chart);
            let span = x1 - x0;
            let xs = (0..=20_000)
                .map(|i| x0 + span * (f64::from(i) / 1e4 - 0.5))
                .chain([x0, x1, f64::MAX, f64::MIN, f64::INFINITY]);
            for x in xs {
                let plotters = chart.backend_coord(&(x, 0.0)).0;
                assert_eq!(column.at(x), plotters, "x = {x} on {x0}..{x1}");
            }
        }
    }

    /// The SVG writer writes plotters' own `SVGBackend`'s text byte for byte, on a chart of
    /// every element: a solid line with a gap, a dashed one, a band, spans (one past the
    /// data), a legend, and labels with the characters XML escapes.
    #[test]
    fn the_svg_is_plotters_svg_byte_for_byte() {
        let x: Vec<f64> = (0..3000).map(|i| f64::from(i) * 1e-3).collect();
        let solid: Vec<f64> = x
            .iter()
            .map(|t| match (1.0..1.2).contains(t) {
                true => f64::NAN,
                false => (t * 10.0).sin(),
            })
            .collect();
        let dashed: Vec<f64> = x.iter().map(|t| 0.5 * (t * 7.0).cos() - 0.1).collect();
        let series = [
            Series {
                name: "solid <a> & \"b\"",
                x: &x,
                y: &solid,
                dashed: false,
            },
            Series {
                name: "dashed 'ref' (N·m)",
                x: &x,
                y: &dashed,
                dashed: true,
            },
        ];
        let bands = [Band {
            name: "6–10 %",
            low: 0.2,
            high: 0.4,
        }];
        let spans = [
            Span {
                name: "stance",
                start: 0.5,
                end: 1.5,
                colour: Some(LEFT),
            },
            Span {
                name: "unknown",
                start: 2.5,
                end: 9.0,
                colour: None,
            },
        ];
        let chart = Chart::new("Title & <all>", "time (s)", "y 'units'", &series)
            .bands(&bands)
            .spans(&spans)
            .colours(&[RIGHT, LEFT]);
        let path = Path::new("same.svg");
        for reduce in [true, false] {
            let ours = chart.svg(path, reduce).expect("ours");
            let mut theirs = String::new();
            let root =
                plotters_svg::SVGBackend::with_string(&mut theirs, (900, 500)).into_drawing_area();
            chart.draw_on(&root, path, reduce).expect("plotters'");
            drop(root);
            assert!(ours.len() > 20_000 && ours.contains("&lt;a&gt; &amp; &quot;b&quot;"));
            assert!(ours == theirs, "the texts differ (reduce {reduce})");
        }
    }

    /// 20,000 noisy samples with gaps, reduced to columns of 7 samples on average: in every
    /// column of every run the kept points' lowest and highest y are the raw curve's, and
    /// its first and last points are kept; the kept points are raw points in their order,
    /// at most four a column.
    #[test]
    fn the_reduced_line_has_the_raw_lines_lowest_and_highest_per_column() {
        let mut state = 12_345_u64;
        let mut noise = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let x: Vec<f64> = (0..20_000).map(|i| f64::from(i) * 1e-4).collect();
        let mut y: Vec<f64> = x.iter().map(|t| (9.0 * t).sin() + noise()).collect();
        y[3_000..3_050].fill(f64::NAN);
        y[17_001] = f64::NAN;
        let series = Series {
            name: "noisy",
            x: &x,
            y: &y,
            dashed: false,
        };
        let column = |x: f64| (x * 1_400.0).floor() as i32;
        let per = |points: &[(f64, f64)]| {
            let mut columns: std::collections::BTreeMap<i32, Vec<(f64, f64)>> = Default::default();
            for &p in points {
                columns.entry(column(p.0)).or_default().push(p);
            }
            columns
        };
        let mut runs = 0;
        for run in finite_runs(&series) {
            runs += 1;
            let raw: Vec<(f64, f64)> = x[run.clone()]
                .iter()
                .copied()
                .zip(y[run].iter().copied())
                .collect();
            let mut kept = Vec::new();
            per_column(raw.iter().copied(), column, &mut kept);
            let mut at = raw.iter();
            assert!(
                kept.iter().all(|k| at.any(|r| r == k)),
                "kept points are raw, in order"
            );
            let (raw, kept) = (per(&raw), per(&kept));
            assert_eq!(
                raw.keys().collect::<Vec<_>>(),
                kept.keys().collect::<Vec<_>>()
            );
            for (c, r) in &raw {
                let k = &kept[c];
                let low = |p: &[(f64, f64)]| p.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
                let high =
                    |p: &[(f64, f64)]| p.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
                assert_eq!((low(k), high(k)), (low(r), high(r)), "column {c}");
                assert_eq!((k[0], k[k.len() - 1]), (r[0], r[r.len() - 1]), "column {c}");
                assert!(k.len() <= r.len().min(4), "column {c}");
            }
        }
        assert_eq!(runs, 3);
    }

    /// A chart with translucent grid lines, spans and a band: its opacities given to the
    /// paints render the same pixels (to 4 levels of 255) as resvg's layer per element.
    #[test]
    fn the_opacity_of_the_paint_is_the_opacity_of_the_element() {
        let x = [0.0, 10.0];
        let y = [0.0, 10.0];
        let series = [Series {
            name: "rising",
            x: &x,
            y: &y,
            dashed: true,
        }];
        let spans = [Span {
            name: "stance",
            start: 2.0,
            end: 5.0,
            colour: Some(LEFT),
        }];
        let bands = [Band {
            name: "band",
            low: 3.0,
            high: 4.0,
        }];
        let chart = Chart::new("Opacity", "t", "y", &series)
            .spans(&spans)
            .bands(&bands);
        let svg = chart.svg(Path::new("o.svg"), true).expect("svg");
        assert!(svg.contains(" opacity=\"0.1\"") && !svg.contains("fill-opacity"));
        let rewritten = paint_opacity(&svg);
        assert!(
            !rewritten.contains(" opacity="),
            "every opacity given to the paint"
        );
        let (mut a, mut b) = (None, None);
        let layered = rasterise(&svg, &mut a).expect("layers");
        let painted = rasterise(&rewritten, &mut b).expect("paints");
        let worst = layered
            .pixels()
            .iter()
            .zip(painted.pixels())
            .flat_map(|(p, q)| {
                [
                    (p.red(), q.red()),
                    (p.green(), q.green()),
                    (p.blue(), q.blue()),
                ]
            })
            .map(|(u, v)| (i32::from(u) - i32::from(v)).abs())
            .max();
        // a layer rounds to 8 bits before it is composited: up to 4 levels of 255
        assert!(worst.is_some_and(|w| w <= 4), "{worst:?}");
    }

    /// `--plots`: svg writes the SVG alone, png the SVG and the PNG beside it, none
    /// nothing; each returns exactly the files in the folder afterwards, and the option's
    /// words parse to these and back (anything else refused naming it).
    #[test]
    fn a_chart_writes_the_files_plots_asks_for_and_returns_them() {
        let x = [0.0, 1.0];
        let y = [0.0, 1.0];
        let series = [Series {
            name: "rising",
            x: &x,
            y: &y,
            dashed: false,
        }];
        let chart = Chart::new("Files", "t", "y", &series);
        for (word, plots, names) in [
            ("none", Plots::None, vec![]),
            ("svg", Plots::Svg, vec!["c.svg"]),
            ("png", Plots::SvgAndPng, vec!["c.png", "c.svg"]),
        ] {
            assert_eq!(word.parse::<Plots>(), Ok(plots));
            assert_eq!(plots.to_string(), word);
            let dir = tempfile::tempdir().expect("temp dir");
            let svg = dir.path().join("c.svg");
            let mut files = chart.draw(&svg, plots).expect("drawn");
            assert_eq!(files, plots.files(&svg));
            files.sort();
            let mut found: Vec<PathBuf> = std::fs::read_dir(dir.path())
                .expect("dir")
                .map(|e| e.expect("entry").path())
                .collect();
            found.sort();
            assert_eq!(found, files, "{word}");
            let named: Vec<PathBuf> = names.iter().map(|n| dir.path().join(n)).collect();
            assert_eq!(found, named, "{word}");
        }
        assert_eq!(
            "PNG".parse::<Plots>(),
            Err("'PNG' is not svg, png or none".to_owned())
        );
    }

    /// The PNG is 8-bit RGB (no alpha channel), and its grid lines are whole pixels: a row
    /// across the middle of an empty plot holds the grid's greys (lines of opacity 0.1, 0.2,
    /// and both where a bold line is drawn over a light one) and white, no anti-aliased
    /// grey between them.
    #[test]
    fn the_png_is_rgb_and_its_grid_lines_are_whole_pixels() {
        let dir = tempfile::tempdir().expect("temp dir");
        let x = [0.0, 1.0];
        let y = [0.0, 0.0];
        let series = [Series {
            name: "flat",
            x: &x,
            y: &y,
            dashed: false,
        }];
        let png = Chart::new("Grid", "t", "y", &series)
            .draw(&dir.path().join("grid.svg"), Plots::SvgAndPng)
            .expect("drawn")[1]
            .clone();
        let bytes = std::fs::read(&png).expect("png");
        // IHDR: bit depth 8, colour type 2 (truecolour without alpha)
        assert_eq!((bytes[24], bytes[25]), (8, 2));
        let pixmap = tiny_skia::Pixmap::load_png(&png).expect("a PNG");
        let width = pixmap.width() as usize;
        let row = &pixmap.pixels()[(pixmap.height() as usize / 3) * width..][..width];
        // the plot's middle third, clear of the axis labels and the legend
        let greys: std::collections::BTreeSet<u8> = row[width / 3..2 * width / 3]
            .iter()
            .map(|p| p.red())
            .collect();
        let grey = |covered: f64| (255.0 * covered) as u8;
        let (light, bold, both) = (grey(0.9), grey(0.8), grey(0.9 * 0.8));
        let allowed = |g: u8| [light, bold, both, 255].iter().any(|&a| g.abs_diff(a) <= 1);
        assert!(greys.iter().all(|&g| allowed(g)), "{greys:?}");
        assert!(greys.iter().any(|&g| g.abs_diff(light) <= 1), "{greys:?}");
    }
}
