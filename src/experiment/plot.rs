//! PNG figures of logged signals.
//!
//! A [`Figure`] is a title over a grid of [`Panel`]s (stacked vertically by
//! default, or in `columns` columns) that share the time axis. Each panel has
//! its own y axis (label with unit, range from the data with a margin) and a
//! set of [`Trace`]s: desired references are drawn first, dashed and lighter,
//! actual values last, solid on top. When every panel has the same traces
//! (e.g. "actual"/"desired") one legend row is drawn under the title;
//! otherwise each panel with several traces gets a legend to the right of
//! its plot — never over the data.
//!
//! Text needs a TrueType font, registered once per process from
//! `$TSC_PLOT_FONT` or a list of common system locations (DejaVu Sans from the
//! Debian package `fonts-dejavu-core` first). Without one the figures are still
//! written, without any text, and [`PlotOutcome::text`] is false.
//!
//! Non-finite samples are skipped (the line is broken there); an all-NaN panel
//! draws empty axes; a constant signal is centred in a small range around its
//! value. Traces with many more samples than the plot has pixel columns are
//! reduced, per pixel column, to their first, minimum, maximum and last
//! samples, which draws the same picture much faster.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::Error;

/// Environment variable naming a TrueType font file to use for text.
pub const FONT_ENV: &str = "TSC_PLOT_FONT";

/// Font files tried, in order, after [`FONT_ENV`].
pub const FONT_CANDIDATES: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/liberation2/LiberationSans-Regular.ttf",
    "/usr/share/fonts/liberation-sans/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/noto/NotoSans-Regular.ttf",
    "/usr/share/fonts/noto/NotoSans-Regular.ttf",
    "/usr/share/fonts/truetype/freefont/FreeSans.ttf",
    "/usr/share/fonts/gnu-free/FreeSans.ttf",
    "/usr/local/share/fonts/DejaVuSans.ttf",
    "/Library/Fonts/Arial.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

/// Largest accepted figure side in pixels.
pub const MAX_SIDE: u32 = 16_384;
/// Smallest accepted figure side in pixels.
pub const MIN_SIDE: u32 = 64;

static FONT: OnceLock<Option<PathBuf>> = OnceLock::new();

/// Registers a font for plot text (once per process) and returns the file it
/// came from, or `None` when no usable font was found.
pub fn font_path() -> Option<&'static Path> {
    FONT.get_or_init(|| {
        let from_env = std::env::var_os(FONT_ENV).map(PathBuf::from);
        from_env.into_iter().chain(FONT_CANDIDATES.iter().map(PathBuf::from)).find(|p| register(p))
    })
    .as_deref()
}

fn register(path: &Path) -> bool {
    let Ok(bytes) = std::fs::read(path) else {
        return false;
    };
    if bytes.len() < 12 {
        return false;
    }
    // plotters keeps `&'static` font data; this runs at most once per
    // candidate file per process.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
}

/// What a render could do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlotOutcome {
    /// False when no font was found: the figure has no text at all.
    pub text: bool,
}

impl PlotOutcome {
    /// A warning for the user when the figure has no text.
    pub fn warning(&self) -> Option<String> {
        (!self.text)
            .then(|| format!("no TrueType font found (set {FONT_ENV} or install fonts-dejavu-core): plots are written without text"))
    }
}

/// How a trace is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TraceStyle {
    /// Measured / simulated value: solid, dark, drawn last (on top).
    Actual,
    /// Reference: dashed, lighter, drawn first (underneath).
    Desired,
    /// Any other signal: solid, colour `n` of a fixed palette.
    Other(usize),
}

/// One signal of a panel; `values[i]` is the value at `Figure::time[i]`.
#[derive(Debug, Clone)]
pub struct Trace<'a> {
    /// The legend's text.
    pub label: String,
    /// One value per time sample.
    pub values: &'a [f64],
    /// How it is drawn.
    pub style: TraceStyle,
}

impl<'a> Trace<'a> {
    /// A trace of `values` labelled `label`.
    pub fn new(label: impl Into<String>, values: &'a [f64], style: TraceStyle) -> Self {
        Self { label: label.into(), values, style }
    }
}

/// One subplot: a y-axis label (with unit) and its traces.
#[derive(Debug, Clone)]
pub struct Panel<'a> {
    /// The y axis' label, with its unit.
    pub ylabel: String,
    /// The signals drawn.
    pub traces: Vec<Trace<'a>>,
}

/// A titled grid of panels sharing the time axis.
#[derive(Debug, Clone)]
pub struct Figure<'a> {
    /// The title above the grid.
    pub title: String,
    /// Label of the shared x axis, e.g. `"time [s]"`.
    pub xlabel: String,
    /// The x values (time) shared by all traces.
    pub time: &'a [f64],
    /// Panels in row-major order.
    pub panels: Vec<Panel<'a>>,
    /// Number of grid columns (≥ 1); 1 stacks the panels vertically.
    pub columns: usize,
}

impl Figure<'_> {
    /// Number of grid rows.
    pub fn rows(&self) -> usize {
        self.panels.len().div_ceil(self.columns.max(1))
    }

    /// A size in pixels that gives every panel a comfortable height.
    pub fn suggested_size(&self) -> (u32, u32) {
        let cols = self.columns.max(1) as u32;
        let rows = self.rows().max(1) as u32;
        let width = if cols == 1 { 1200 } else { (720 * cols).min(2400) };
        let height = 90 + 270 * rows;
        (width, height.min(MAX_SIDE))
    }
}

/// Colour of [`TraceStyle::Actual`].
pub const ACTUAL_COLOR: RGBColor = RGBColor(31, 90, 180);
/// Colour of [`TraceStyle::Desired`].
pub const DESIRED_COLOR: RGBColor = RGBColor(240, 110, 90);
/// Colours of [`TraceStyle::Other`], cycled.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(255, 127, 14),
];

fn color_of(style: TraceStyle) -> RGBColor {
    match style {
        TraceStyle::Actual => ACTUAL_COLOR,
        TraceStyle::Desired => DESIRED_COLOR,
        TraceStyle::Other(i) => PALETTE[i % PALETTE.len()],
    }
}

/// Drawing order: desired underneath, actual on top.
fn layer(style: TraceStyle) -> u8 {
    match style {
        TraceStyle::Desired => 0,
        TraceStyle::Other(_) => 1,
        TraceStyle::Actual => 2,
    }
}

/// A figure of a 3-vector quantity: one panel per component, the actual
/// value solid and (optionally) the desired one dashed underneath. Panel
/// labels are `"{axis} [{unit}]"`, legend entries "actual" and "desired".
pub fn xyz_figure<'a>(
    title: &str,
    unit: &str,
    time: &'a [f64],
    actual: [&'a [f64]; 3],
    desired: Option<[&'a [f64]; 3]>,
    axis_names: [&str; 3],
) -> Figure<'a> {
    let panels = (0..3)
        .map(|k| {
            let mut traces = Vec::with_capacity(2);
            if let Some(d) = desired {
                traces.push(Trace::new("desired", d[k], TraceStyle::Desired));
            }
            traces.push(Trace::new("actual", actual[k], TraceStyle::Actual));
            Panel { ylabel: with_unit(axis_names[k], unit), traces }
        })
        .collect();
    Figure { title: title.to_string(), xlabel: "time [s]".to_string(), time, panels, columns: 1 }
}

/// A figure of a per-joint quantity (positions, torques...): one panel per
/// joint, labelled `"{symbol}{i} [{unit}]"` (joints counted from 1), in a grid
/// of `columns` columns, with optional desired values dashed underneath.
pub fn joint_figure<'a>(
    title: &str,
    symbol: &str,
    unit: &str,
    time: &'a [f64],
    actual: &[&'a [f64]],
    desired: Option<&[&'a [f64]]>,
    columns: usize,
) -> Figure<'a> {
    let panels = actual
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let mut traces = Vec::with_capacity(2);
            if let Some(d) = desired.and_then(|d| d.get(i)) {
                traces.push(Trace::new("desired", d, TraceStyle::Desired));
            }
            traces.push(Trace::new("actual", a, TraceStyle::Actual));
            Panel { ylabel: with_unit(&format!("{symbol}{}", i + 1), unit), traces }
        })
        .collect();
    Figure { title: title.to_string(), xlabel: "time [s]".to_string(), time, panels, columns: columns.max(1) }
}

fn with_unit(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} [{unit}]")
    }
}

fn validate(fig: &Figure, (w, h): (u32, u32)) -> Result<(), Error> {
    if !(MIN_SIDE..=MAX_SIDE).contains(&w) || !(MIN_SIDE..=MAX_SIDE).contains(&h) {
        return Err(Error::InvalidInput(format!("figure size {w}x{h} outside {MIN_SIDE}..={MAX_SIDE} pixels per side")));
    }
    if fig.columns == 0 {
        return Err(Error::InvalidInput(format!("figure `{}` has 0 columns", fig.title)));
    }
    if fig.panels.is_empty() {
        return Err(Error::InvalidInput(format!("figure `{}` has no panels", fig.title)));
    }
    for p in &fig.panels {
        for t in &p.traces {
            if t.values.len() != fig.time.len() {
                return Err(Error::InvalidInput(format!(
                    "figure `{}`, panel `{}`, trace `{}`: {} values for {} time samples",
                    fig.title,
                    p.ylabel,
                    t.label,
                    t.values.len(),
                    fig.time.len()
                )));
            }
        }
    }
    // Every panel must have room for its labels and a plot.
    let m = layout_metrics(fig, (w, h), true);
    let rows = fig.rows() as i64;
    let cols = fig.columns as i64;
    let cell_h = (h as i64 - (m.header + m.legend_row) as i64) / rows;
    let cell_w = w as i64 / cols;
    let need_h = (m.x_label_area_bottom + m.margin * 2) as i64 + MIN_PLOT as i64;
    let need_w = (m.y_label_area + m.margin * 3) as i64 + MIN_PLOT as i64;
    if cell_h < need_h || cell_w < need_w {
        return Err(Error::InvalidInput(format!(
            "figure size {w}x{h} too small for {rows}x{cols} panels: each panel gets {cell_w}x{cell_h} px, needs at least {need_w}x{need_h}"
        )));
    }
    Ok(())
}

/// Smallest plot (inside the axes) of a panel, in pixels per side.
const MIN_PLOT: u32 = 16;

/// Renders `fig` to a PNG file of `size` = (width, height) pixels.
pub fn save_png(fig: &Figure, path: &Path, size: (u32, u32)) -> Result<PlotOutcome, Error> {
    validate(fig, size)?;
    let text = font_path().is_some();
    let io = |e: String| Error::Io { path: path.to_path_buf(), source: std::io::Error::other(e) };
    let root = BitMapBackend::new(path, size).into_drawing_area();
    draw_figure(fig, &root, text).map_err(|e| io(e.to_string()))?;
    root.present().map_err(|e| io(e.to_string()))?;
    Ok(PlotOutcome { text })
}

/// Renders `fig` into an RGB8 buffer (row-major, 3 bytes per pixel) of
/// `size` = (width, height) pixels.
pub fn render_rgb(fig: &Figure, size: (u32, u32)) -> Result<(Vec<u8>, PlotOutcome), Error> {
    let text = font_path().is_some();
    let buf = render_rgb_with(fig, size, text)?;
    Ok((buf, PlotOutcome { text }))
}

fn render_rgb_with(fig: &Figure, size: (u32, u32), text: bool) -> Result<Vec<u8>, Error> {
    validate(fig, size)?;
    let mut buf = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let backend = BitMapBackend::<plotters::backend::RGBPixel>::with_buffer_and_format(&mut buf, size)
            .map_err(|e| Error::InvalidInput(format!("bitmap buffer: {e}")))?;
        let root = backend.into_drawing_area();
        draw_figure(fig, &root, text).map_err(|e| Error::InvalidInput(format!("drawing failed: {e}")))?;
        root.present().map_err(|e| Error::InvalidInput(format!("drawing failed: {e}")))?;
    }
    Ok(buf)
}

/// Pixel sizes of the layout, scaled with the figure width.
struct Layout {
    title_font: f64,
    label_font: f64,
    tick_font: f64,
    header: u32,
    legend_row: u32,
    y_label_area: u32,
    x_label_area: u32,
    x_label_area_bottom: u32,
    /// Space around each panel's chart.
    margin: u32,
    line: u32,
}

fn layout_metrics(fig: &Figure, (w, h): (u32, u32), text: bool) -> Layout {
    let cols = fig.columns.max(1) as f64;
    let rows = fig.rows().max(1) as f64;
    // Scale with the width, but not beyond what the height can hold.
    let s_w = w as f64 / (1200.0 * cols.powf(0.35));
    let s_h = h as f64 / (60.0 + 200.0 * rows);
    let s = s_w.min(s_h).clamp(0.6, 2.5);
    let px = |v: f64| (v * s).round().max(1.0) as u32;
    let shared = shared_legend(fig).is_some();
    Layout {
        title_font: 24.0 * s,
        label_font: 16.0 * s,
        tick_font: 14.0 * s,
        header: if text { px(42.0) } else { px(12.0) },
        legend_row: if text && shared { px(28.0) } else { 0 },
        y_label_area: if text { px(84.0) } else { px(12.0) },
        x_label_area: if text { px(28.0) } else { px(12.0) },
        x_label_area_bottom: if text { px(50.0) } else { px(12.0) },
        margin: px(11.0),
        line: px(2.0).clamp(1, 6),
    }
}

/// The legend entries shared by every panel, if all panels have the same
/// (label, style) list.
fn shared_legend<'f>(fig: &'f Figure) -> Option<&'f [Trace<'f>]> {
    let first = &fig.panels.first()?.traces;
    if first.is_empty() {
        return None;
    }
    let same = fig
        .panels
        .iter()
        .all(|p| p.traces.len() == first.len() && p.traces.iter().zip(first).all(|(a, b)| a.label == b.label && a.style == b.style));
    // A single entry needs no legend: the y label names the signal.
    (same && first.len() > 1).then_some(first.as_slice())
}

fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    (lo <= hi).then_some((lo, hi))
}

/// Axis range around the finite data: a margin of 6 % of the span, a small
/// range around a constant, (-1, 1) when there is no finite value.
fn padded_range(range: Option<(f64, f64)>) -> (f64, f64) {
    const LIMIT: f64 = f64::MAX / 8.0;
    let Some((lo, hi)) = range else {
        return (-1.0, 1.0);
    };
    let (lo, hi) = (lo.max(-LIMIT), hi.min(LIMIT));
    let span = hi - lo;
    let mag = lo.abs().max(hi.abs());
    if span <= mag * 1e-9 || span == 0.0 {
        let pad = if mag > 0.0 { mag * 0.1 } else { 1.0 };
        return (lo - pad, hi + pad);
    }
    let pad = span * 0.06;
    (lo - pad, hi + pad)
}

fn time_range(time: &[f64]) -> (f64, f64) {
    match finite_range(time.iter().copied()) {
        None => (0.0, 1.0),
        Some((a, b)) if b - a <= a.abs().max(b.abs()) * 1e-12 => (a - 0.5, b + 0.5),
        Some(r) => r,
    }
}

/// Tick label formatter suited to an axis spanning `lo..hi`: fixed decimals
/// from the span, exponent notation for very large or small magnitudes,
/// trailing zeros removed.
fn tick_label(v: f64, lo: f64, hi: f64) -> String {
    let span = (hi - lo).abs();
    let mag = lo.abs().max(hi.abs());
    let step = span / 20.0;
    if v == 0.0 || (v.abs() < step * 1e-6) {
        return "0".to_string();
    }
    if !(1e-3..1e5).contains(&mag) {
        let digits = if step > 0.0 { ((mag / step).log10().ceil() as i32).clamp(0, 8) as usize } else { 2 };
        let s = format!("{:.*e}", digits, v);
        return trim_exp(&s);
    }
    let decimals = if step > 0.0 { (-step.log10()).ceil().clamp(0.0, 12.0) as usize } else { 3 };
    trim_zeros(format!("{v:.decimals$}"))
}

fn trim_zeros(mut s: String) -> String {
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".to_string();
    }
    s
}

fn trim_exp(s: &str) -> String {
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{}", trim_zeros(m.to_string()), e),
        None => s.to_string(),
    }
}

/// How a trace is stroked, in pixels.
struct Stroke {
    color: RGBColor,
    width: u32,
    /// (dash, gap) lengths for a dashed line.
    dash: Option<(f64, f64)>,
}

fn stroke_of(style: TraceStyle, line: u32) -> Stroke {
    let color = color_of(style);
    match style {
        // The desired trace is wider, so that it still shows as a dashed
        // fringe where the actual trace covers it exactly.
        TraceStyle::Desired => Stroke { color, width: line + 2, dash: Some((6.0 * line as f64, 3.5 * line as f64)) },
        _ => Stroke { color, width: line, dash: None },
    }
}

/// Draws the legend entry sample (a short line) at `(x, y)` (its left centre)
/// in `area`, `len` pixels long.
fn legend_sample<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    len: i32,
    style: TraceStyle,
    line: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut stroke = stroke_of(style, line);
    if let Some((d, g)) = stroke.dash.as_mut() {
        // Three dashes in the sample.
        *d = len as f64 / 4.0;
        *g = len as f64 / 8.0;
    }
    stroke_path(area, &[(x, y), (x + len, y)], &stroke, &mut Vec::new())
}

/// Reduces a stream of pixels to a polyline with at most four points per
/// pixel column (entry, minimum, maximum, exit), in drawing order.
#[derive(Default)]
struct ColumnReducer {
    /// Column x, entry y, min y, max y, last y.
    current: Option<(i32, i32, i32, i32, i32)>,
}

impl ColumnReducer {
    fn push(&mut self, (x, y): (i32, i32), out: &mut Vec<(i32, i32)>) {
        match &mut self.current {
            Some((cx, _, lo, hi, last)) if *cx == x => {
                *lo = (*lo).min(y);
                *hi = (*hi).max(y);
                *last = y;
            }
            _ => {
                self.finish(out);
                self.current = Some((x, y, y, y, y));
            }
        }
    }

    /// Emits the pending column.
    fn finish(&mut self, out: &mut Vec<(i32, i32)>) {
        if let Some((x, entry, lo, hi, last)) = self.current.take() {
            // Visit the extreme nearer to the entry first.
            let (a, b) = if (entry - lo).abs() <= (entry - hi).abs() { (lo, hi) } else { (hi, lo) };
            for y in [entry, a, b, last] {
                if out.last() != Some(&(x, y)) {
                    out.push((x, y));
                }
            }
        }
    }
}

/// Splits a polyline into dashes of `dash` pixels separated by `gap` pixels,
/// measured along the line; appends each dash (≥ 2 points) to `out`.
fn dash_path(path: &[(i32, i32)], dash: f64, gap: f64, out: &mut Vec<Vec<(i32, i32)>>) {
    let (dash, gap) = (dash.max(1.0), gap.max(1.0));
    let Some(&first) = path.first() else {
        return;
    };
    let mut on = true;
    let mut left = dash;
    let mut current = vec![first];
    let round = |x: f64, y: f64| (x.round() as i32, y.round() as i32);
    for w in path.windows(2) {
        let (a, b) = ((w[0].0 as f64, w[0].1 as f64), (w[1].0 as f64, w[1].1 as f64));
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let mut s = 0.0;
        while len - s > left {
            s += left;
            let p = round(a.0 + (b.0 - a.0) * s / len, a.1 + (b.1 - a.1) * s / len);
            if on {
                current.push(p);
                if current.len() >= 2 {
                    out.push(std::mem::take(&mut current));
                }
                current.clear();
                left = gap;
            } else {
                current.push(p);
                left = dash;
            }
            on = !on;
        }
        left -= len - s;
        if on {
            current.push(w[1]);
        }
    }
    if on && current.len() >= 2 {
        out.push(current);
    }
}

/// Strokes a pixel polyline on `area` with a square brush of `stroke.width`
/// pixels (drawn as offset 1-px polylines), dashed if asked. A single point
/// is drawn as a dot.
fn stroke_path<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    path: &[(i32, i32)],
    stroke: &Stroke,
    scratch: &mut Vec<Vec<(i32, i32)>>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    match path.len() {
        0 => return Ok(()),
        1 => {
            let r = stroke.width.max(2);
            return area.draw(&Circle::new(path[0], r, stroke.color.filled()));
        }
        _ => {}
    }
    scratch.clear();
    match stroke.dash {
        Some((d, g)) => dash_path(path, d, g, scratch),
        None => scratch.push(path.to_vec()),
    }
    let w = stroke.width.max(1) as i32;
    let lo = -(w - 1) / 2;
    let hi = lo + w - 1;
    let style = stroke.color.stroke_width(1);
    let corner = w >= 4;
    for piece in scratch.iter() {
        for dx in lo..=hi {
            for dy in lo..=hi {
                // Round off the corners of wide brushes.
                if corner && (dx == lo || dx == hi) && (dy == lo || dy == hi) {
                    continue;
                }
                let shifted: Vec<(i32, i32)> = piece.iter().map(|&(x, y)| (x + dx, y + dy)).collect();
                area.draw(&PathElement::new(shifted, style))?;
            }
        }
    }
    Ok(())
}

fn draw_figure<DB: DrawingBackend>(
    fig: &Figure,
    root: &DrawingArea<DB, Shift>,
    text: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let size = root.dim_in_pixel();
    let m = layout_metrics(fig, size, text);
    root.fill(&WHITE)?;

    let (header, body) = root.split_vertically(m.header + m.legend_row);
    let shared = shared_legend(fig);
    if text {
        let title_style = ("sans-serif", m.title_font).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Center));
        header.draw_text(&fig.title, &title_style, ((size.0 / 2) as i32, (m.header / 2) as i32))?;
        if let Some(entries) = shared {
            draw_legend_row(&header, entries, &m, size.0)?;
        }
    }

    let cols = fig.columns.max(1);
    let rows = fig.rows().max(1);
    let cells = body.split_evenly((rows, cols));
    let (t0, t1) = time_range(fig.time);
    for (i, (panel, cell)) in fig.panels.iter().zip(cells.iter()).enumerate() {
        let row = i / cols;
        // The bottom panel of each column carries the time-axis label.
        let bottom = row + 1 == rows || i + cols >= fig.panels.len();
        draw_panel(fig, panel, cell, (t0, t1), bottom, shared.is_none(), &m, text)?;
    }
    Ok(())
}

fn draw_legend_row<DB: DrawingBackend>(
    header: &DrawingArea<DB, Shift>,
    entries: &[Trace],
    m: &Layout,
    width: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let font = ("sans-serif", m.label_font).into_font().color(&BLACK);
    let sample = (m.label_font * 2.2) as i32;
    let gap = (m.label_font * 0.5) as i32;
    let spacing = (m.label_font * 1.6) as i32;
    let widths: Vec<i32> = entries.iter().map(|e| header.estimate_text_size(&e.label, &font).map_or(0, |(w, _)| w as i32)).collect();
    let total: i32 = widths.iter().map(|w| sample + gap + w).sum::<i32>() + spacing * (entries.len() as i32 - 1);
    let mut x = (width as i32 - total) / 2;
    let y = (m.header + m.legend_row / 2) as i32;
    let style = font.pos(Pos::new(HPos::Left, VPos::Center));
    for (e, w) in entries.iter().zip(widths) {
        legend_sample(header, (x, y), sample, e.style, m.line)?;
        header.draw_text(&e.label, &style, (x + sample + gap, y))?;
        x += sample + gap + w + spacing;
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn draw_panel<DB: DrawingBackend>(
    fig: &Figure,
    panel: &Panel,
    cell: &DrawingArea<DB, Shift>,
    (t0, t1): (f64, f64),
    bottom: bool,
    own_legend: bool,
    m: &Layout,
    text: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    // A legend strip right of the plot when the panels differ.
    let legend_entries: Vec<&Trace> = panel.traces.iter().filter(|t| !t.label.is_empty()).collect();
    let legend_font = ("sans-serif", m.tick_font).into_font().color(&BLACK);
    let sample = (m.tick_font * 2.2) as i32;
    let gap = (m.tick_font * 0.7) as i32;
    let (plot_area, legend_area) = if text && own_legend && legend_entries.len() > 1 {
        let text_w =
            legend_entries.iter().map(|t| cell.estimate_text_size(&t.label, &legend_font).map_or(0, |(w, _)| w as i32)).max().unwrap_or(0);
        let strip = (sample + gap + text_w + 2 * gap).max(0) as u32;
        let (w, _) = cell.dim_in_pixel();
        if strip < w / 2 {
            let (a, b) = cell.split_horizontally(w - strip);
            (a, Some(b))
        } else {
            (cell.clone(), None)
        }
    } else {
        (cell.clone(), None)
    };

    let (y0, y1) = padded_range(finite_range(panel.traces.iter().flat_map(|t| t.values.iter().copied())));
    let margin = m.margin;
    let mut chart = ChartBuilder::on(&plot_area)
        .margin_top(margin)
        .margin_bottom(margin / 2)
        .margin_left(margin / 2)
        .margin_right(margin * 2)
        .x_label_area_size(if bottom { m.x_label_area_bottom } else { m.x_label_area })
        .y_label_area_size(m.y_label_area)
        .build_cartesian_2d(t0..t1, y0..y1)?;

    if text {
        let xfmt = |v: &f64| tick_label(*v, t0, t1);
        let yfmt = |v: &f64| tick_label(*v, y0, y1);
        let mut mesh = chart.configure_mesh();
        mesh.x_labels(10)
            .y_labels(6)
            .x_label_formatter(&xfmt)
            .y_label_formatter(&yfmt)
            .label_style(("sans-serif", m.tick_font).into_font().color(&BLACK))
            .axis_desc_style(("sans-serif", m.label_font).into_font().color(&BLACK))
            .bold_line_style(RGBColor(215, 215, 215))
            .light_line_style(RGBColor(244, 244, 244))
            .max_light_lines(1)
            .axis_style(RGBColor(90, 90, 90))
            .y_desc(panel.ylabel.as_str());
        if bottom {
            mesh.x_desc(fig.xlabel.as_str());
        }
        mesh.draw()?;
    } else {
        let area = chart.plotting_area();
        let (w, h) = area.dim_in_pixel();
        let frame = [(0, 0), (w as i32 - 1, h as i32 - 1)];
        let base = area.strip_coord_spec();
        base.draw(&Rectangle::new(frame, RGBColor(90, 90, 90).stroke_width(1)))?;
    }

    // Traces are drawn in pixel space on the plotting area: consecutive
    // samples in one pixel column are reduced to their entry, extreme and exit
    // pixels, and lines are stroked with a square brush of 1-px lines, which
    // stays as wide on steep slopes as on flat ones and is fast.
    let plot = chart.plotting_area();
    let (bx, by) = plot.get_base_pixel();
    let pixels = plot.strip_coord_spec();
    let (pw, ph) = pixels.dim_in_pixel();
    let (pw, ph) = (pw as i32, ph as i32);
    let mut order: Vec<&Trace> = panel.traces.iter().collect();
    order.sort_by_key(|t| layer(t.style));
    let mut path: Vec<(i32, i32)> = Vec::new();
    let mut column = ColumnReducer::default();
    let mut scratch = Vec::new();
    for trace in order {
        let stroke = stroke_of(trace.style, m.line);
        let mut in_segment = false;
        for (&t, &v) in fig.time.iter().zip(trace.values) {
            if t.is_finite() && v.is_finite() {
                // Only values beyond ±f64::MAX/8 lie outside the range.
                let (x, y) = plot.map_coordinate(&(t, v.clamp(y0, y1)));
                let (x, y) = (x.saturating_sub(bx), y.saturating_sub(by));
                column.push((x.clamp(-4, pw + 4), y.clamp(-4, ph + 4)), &mut path);
                in_segment = true;
            } else if in_segment {
                column.finish(&mut path);
                stroke_path(&pixels, &path, &stroke, &mut scratch)?;
                path.clear();
                in_segment = false;
            }
        }
        column.finish(&mut path);
        stroke_path(&pixels, &path, &stroke, &mut scratch)?;
        path.clear();
    }

    if let Some(area) = legend_area {
        let style = legend_font.pos(Pos::new(HPos::Left, VPos::Center));
        let line_h = (m.tick_font * 1.5) as i32;
        let mut y = (margin as f64 + m.tick_font) as i32;
        for t in legend_entries {
            legend_sample(&area, (gap, y), sample, t.style, m.line)?;
            area.draw_text(&t.label, &style, (gap + sample + gap, y))?;
            y += line_h;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
