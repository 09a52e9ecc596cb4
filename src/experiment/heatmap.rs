//! A table of values as a heat map (PNG): a row label per row, a column
//! label per column, each cell coloured by its value on a logarithmic scale
//! (viridis, low dark to high light) and written in it; cells marked
//! diverged are drawn dark red with the word. A colour bar under the table
//! gives the scale.
//!
//! Text uses the font [`super::plot`] registers; without one the cells are
//! drawn without text and the outcome says so.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::plot::{font_path, PlotOutcome};
use crate::error::Error;

/// One cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HeatmapCell {
    /// A value (> 0 to be coloured; others are drawn grey).
    Value(f64),
    /// The run diverged.
    Diverged,
    /// No run.
    Missing,
}

/// The table.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// The title above it.
    pub title: String,
    /// The column labels.
    pub columns: Vec<String>,
    /// The row labels.
    pub rows: Vec<String>,
    /// `cells[row][column]`.
    pub cells: Vec<Vec<HeatmapCell>>,
}

const CELL_W: u32 = 92;
const CELL_H: u32 = 38;
const LABEL_W: u32 = 150;
const TITLE_H: u32 = 44;
const HEADER_H: u32 = 30;
const BAR_H: u32 = 74;
const MARGIN: u32 = 12;
const DIVERGED: RGBColor = RGBColor(120, 20, 20);

/// Viridis at s ∈ [0, 1] (a few stops of the colormap, linearly joined).
fn viridis(s: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 45, 123),
        (59, 82, 139),
        (44, 114, 142),
        (33, 145, 140),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let x = s.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

impl Heatmap {
    /// Its size in pixels.
    pub fn size(&self) -> (u32, u32) {
        let w = LABEL_W + CELL_W * self.columns.len().max(1) as u32 + 2 * MARGIN;
        let h = TITLE_H + HEADER_H + CELL_H * self.rows.len().max(1) as u32 + BAR_H + MARGIN;
        (w, h)
    }

    /// log10 of the smallest and largest positive finite values.
    fn range(&self) -> Option<(f64, f64)> {
        let logs = self.cells.iter().flatten().filter_map(|c| match c {
            HeatmapCell::Value(v) if v.is_finite() && *v > 0.0 => Some(v.log10()),
            _ => None,
        });
        let (lo, hi) = logs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), l| (lo.min(l), hi.max(l)));
        (lo <= hi).then_some((lo, if hi - lo < 1e-9 { lo + 1.0 } else { hi }))
    }
}

/// Renders `map` to a PNG file.
pub fn save_heatmap(map: &Heatmap, path: &Path) -> Result<PlotOutcome, Error> {
    if map.cells.len() != map.rows.len() || map.cells.iter().any(|r| r.len() != map.columns.len()) {
        return Err(Error::InvalidInput(format!(
            "heat map: {} rows × {} columns of labels, cells do not match",
            map.rows.len(),
            map.columns.len()
        )));
    }
    let text = font_path().is_some();
    let io = |e: String| Error::Io { path: path.to_path_buf(), source: std::io::Error::other(e) };
    let root = BitMapBackend::new(path, map.size()).into_drawing_area();
    draw(map, &root, text).map_err(|e| io(e.to_string()))?;
    root.present().map_err(|e| io(e.to_string()))?;
    Ok(PlotOutcome { text })
}

/// Renders `map` into an RGB8 buffer (row-major, 3 bytes per pixel) of
/// [`Heatmap::size`].
pub fn render_heatmap_rgb(map: &Heatmap) -> Result<Vec<u8>, Error> {
    let size = map.size();
    let mut buf = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let backend = BitMapBackend::<plotters::backend::RGBPixel>::with_buffer_and_format(&mut buf, size)
            .map_err(|e| Error::InvalidInput(format!("bitmap buffer: {e}")))?;
        let root = backend.into_drawing_area();
        draw(map, &root, false).map_err(|e| Error::InvalidInput(format!("drawing failed: {e}")))?;
        root.present().map_err(|e| Error::InvalidInput(format!("drawing failed: {e}")))?;
    }
    Ok(buf)
}

fn draw<DB: DrawingBackend>(map: &Heatmap, root: &DrawingArea<DB, Shift>, text: bool) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (w, _) = root.dim_in_pixel();
    let center = Pos::new(HPos::Center, VPos::Center);
    let font = |size: f64, color: &RGBColor| ("sans-serif", size).into_font().color(color);
    if text {
        root.draw_text(&map.title, &font(22.0, &BLACK).pos(center), ((w / 2) as i32, (TITLE_H / 2) as i32))?;
    }
    let range = map.range();
    let x0 = (MARGIN + LABEL_W) as i32;
    let y0 = (TITLE_H + HEADER_H) as i32;
    let (cw, ch) = (CELL_W as i32, CELL_H as i32);
    if text {
        for (j, c) in map.columns.iter().enumerate() {
            root.draw_text(c, &font(16.0, &BLACK).pos(center), (x0 + j as i32 * cw + cw / 2, y0 - (HEADER_H / 2) as i32))?;
        }
        for (i, r) in map.rows.iter().enumerate() {
            let right = Pos::new(HPos::Right, VPos::Center);
            root.draw_text(r, &font(16.0, &BLACK).pos(right), (x0 - 8, y0 + i as i32 * ch + ch / 2))?;
        }
    }
    for (i, row) in map.cells.iter().enumerate() {
        for (j, cell) in row.iter().enumerate() {
            let (x, y) = (x0 + j as i32 * cw, y0 + i as i32 * ch);
            let (fill, label, ink) = match (*cell, range) {
                (HeatmapCell::Value(v), Some((lo, hi))) if v.is_finite() && v > 0.0 => {
                    let s = (v.log10() - lo) / (hi - lo);
                    (viridis(s), significant(v), if s < 0.55 { WHITE } else { BLACK })
                }
                (HeatmapCell::Value(v), _) => (RGBColor(200, 200, 200), significant(v), BLACK),
                (HeatmapCell::Diverged, _) => (DIVERGED, "diverged".to_string(), WHITE),
                (HeatmapCell::Missing, _) => (WHITE, "–".to_string(), BLACK),
            };
            root.draw(&Rectangle::new([(x, y), (x + cw - 1, y + ch - 1)], fill.filled()))?;
            root.draw(&Rectangle::new([(x, y), (x + cw, y + ch)], WHITE.stroke_width(2)))?;
            if text {
                root.draw_text(&label, &font(15.0, &ink).pos(center), (x + cw / 2, y + ch / 2))?;
            }
        }
    }
    // The colour bar: 10^lo .. 10^hi, ticks at the powers of ten and ends.
    if let Some((lo, hi)) = range {
        let bar_y = y0 + map.rows.len() as i32 * ch + 16;
        let bar_w = (map.columns.len() as i32 * cw).max(200);
        let steps = bar_w.max(1);
        for k in 0..steps {
            let s = k as f64 / (steps - 1).max(1) as f64;
            root.draw(&Rectangle::new([(x0 + k, bar_y), (x0 + k + 1, bar_y + 16)], viridis(s).filled()))?;
        }
        if text {
            root.draw_text("mm", &font(15.0, &BLACK).pos(Pos::new(HPos::Right, VPos::Center)), (x0 - 8, bar_y + 8))?;
            let mut ticks: Vec<f64> = vec![lo, hi];
            let mut p = lo.ceil();
            while p < hi {
                if (p - lo) * bar_w as f64 / (hi - lo) > 40.0 && (hi - p) * bar_w as f64 / (hi - lo) > 40.0 {
                    ticks.push(p);
                }
                p += 1.0;
            }
            for t in ticks {
                let x = x0 + ((t - lo) / (hi - lo) * (bar_w - 1) as f64).round() as i32;
                root.draw(&PathElement::new(vec![(x, bar_y + 16), (x, bar_y + 22)], BLACK.stroke_width(1)))?;
                let top = Pos::new(HPos::Center, VPos::Top);
                let label = if t.fract() == 0.0 { format!("{}", 10f64.powi(t as i32)) } else { significant(10f64.powf(t)) };
                root.draw_text(&label, &font(14.0, &BLACK).pos(top), (x, bar_y + 25))?;
            }
        }
    }
    Ok(())
}

/// Three significant digits, no exponent for the values a table shows.
pub fn significant(x: f64) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let digits = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_show_three_significant_digits() {
        assert_eq!(significant(12.345), "12.3");
        assert_eq!(significant(0.012345), "0.0123");
        assert_eq!(significant(1234.4), "1234");
        assert_eq!(significant(0.0), "0");
        assert_eq!(significant(f64::NAN), "–");
    }

    #[test]
    fn the_colour_scale_runs_from_dark_to_light_and_diverged_is_marked() {
        let (dark, light) = (viridis(0.0), viridis(1.0));
        let lum = |c: RGBColor| 0.3 * c.0 as f64 + 0.59 * c.1 as f64 + 0.11 * c.2 as f64;
        assert!(lum(dark) < 60.0 && lum(light) > 200.0);
        assert!((1..=100).all(|k| lum(viridis(k as f64 / 100.0)) >= lum(viridis((k - 1) as f64 / 100.0)) - 1.0), "monotone");
        let map = Heatmap {
            title: "t".into(),
            columns: vec!["a".into(), "b".into()],
            rows: vec!["x".into()],
            cells: vec![vec![HeatmapCell::Value(0.1), HeatmapCell::Diverged]],
        };
        assert_eq!(map.range(), Some((-1.0, 0.0)));
        // Without text: the cells' centres have their colours.
        let buf = render_heatmap_rgb(&map).unwrap();
        let (w, _) = map.size();
        let px = |x: u32, y: u32| {
            let k = 3 * (y as usize * w as usize + x as usize);
            RGBColor(buf[k], buf[k + 1], buf[k + 2])
        };
        let (cx, cy) = (MARGIN + LABEL_W + CELL_W / 2, TITLE_H + HEADER_H + CELL_H / 2);
        assert_eq!(px(cx, cy), viridis(0.0), "the smallest value is the darkest");
        assert_eq!(px(cx + CELL_W, cy), DIVERGED);
        let dir = std::env::temp_dir().join(format!("tsc_heatmap_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = dir.join("h.png");
        save_heatmap(&map, &png).unwrap();
        assert!(std::fs::metadata(&png).unwrap().len() > 100);
        let bad = Heatmap { cells: vec![vec![HeatmapCell::Missing]], ..map };
        assert!(save_heatmap(&bad, &png).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
