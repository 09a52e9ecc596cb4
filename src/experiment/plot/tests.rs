//! Tests of `plot`.

use super::*;
use std::f64::consts::PI;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tsc_plot_test_{}_{}", name, std::process::id()));
    std::fs::create_dir_all(&dir).expect("create temp dir");
    dir
}

struct Signals {
    t: Vec<f64>,
    a: [Vec<f64>; 3],
    d: [Vec<f64>; 3],
}

fn signals(n: usize) -> Signals {
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 4.0 / n as f64).collect();
    let f = |k: usize, lag: f64| -> Vec<f64> {
        t.iter()
            .map(|&ti| {
                let w = 2.0 * PI * 0.5 * (ti - lag);
                0.4 + 0.1 * k as f64 + 0.1 * if k == 1 { w.cos() } else { w.sin() }
            })
            .collect()
    };
    let a = [f(0, 0.05), f(1, 0.05), f(2, 0.05)];
    let d = [f(0, 0.0), f(1, 0.0), f(2, 0.0)];
    Signals { t, a, d }
}

fn png_dims(bytes: &[u8]) -> (u32, u32) {
    assert!(bytes.len() > 33, "PNG too short");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR", "first chunk is IHDR");
    let w = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
    let h = u32::from_be_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
    (w, h)
}

/// Count of pixels within `tol` of `color` in rows `y0..y1`.
fn count_color(buf: &[u8], (w, _h): (u32, u32), rows: std::ops::Range<u32>, c: RGBColor, tol: i32) -> usize {
    let mut n = 0;
    for y in rows {
        for x in 0..w {
            let i = (y * w + x) as usize * 3;
            let d = (buf[i] as i32 - c.0 as i32).abs() + (buf[i + 1] as i32 - c.1 as i32).abs() + (buf[i + 2] as i32 - c.2 as i32).abs();
            if d <= tol {
                n += 1;
            }
        }
    }
    n
}

/// The pixel row bands of the panels of a 1-column figure.
fn bands(fig: &Figure, size: (u32, u32), text: bool) -> Vec<std::ops::Range<u32>> {
    let m = layout_metrics(fig, size, text);
    let top = m.header + m.legend_row;
    let rows = fig.rows() as u32;
    let h = (size.1 - top) / rows;
    (0..rows).map(|r| top + r * h..top + (r + 1) * h).collect()
}

#[test]
fn writes_a_png_with_the_right_size() {
    let s = signals(2000);
    let fig =
        xyz_figure("End-effector position", "m", &s.t, [&s.a[0], &s.a[1], &s.a[2]], Some([&s.d[0], &s.d[1], &s.d[2]]), ["x", "y", "z"]);
    let dir = temp_dir("png");
    let path = dir.join("position.png");
    let outcome = save_png(&fig, &path, (1000, 760)).expect("save");
    let bytes = std::fs::read(&path).expect("read png");
    assert_eq!(png_dims(&bytes), (1000, 760));
    assert!(bytes.len() > 10_000, "PNG suspiciously small: {} bytes", bytes.len());
    if !outcome.text {
        assert!(outcome.warning().is_some());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_panel_shows_actual_and_desired() {
    let s = signals(3000);
    let fig = xyz_figure("Position", "m", &s.t, [&s.a[0], &s.a[1], &s.a[2]], Some([&s.d[0], &s.d[1], &s.d[2]]), ["x", "y", "z"]);
    let size = (900, 700);
    for text in [true, false] {
        if text && font_path().is_none() {
            continue;
        }
        let buf = render_rgb_with(&fig, size, text).expect("render");
        for band in bands(&fig, size, text) {
            let blue = count_color(&buf, size, band.clone(), ACTUAL_COLOR, 30);
            let red = count_color(&buf, size, band.clone(), DESIRED_COLOR, 30);
            assert!(blue > 500, "text={text} band {band:?}: {blue} actual pixels");
            assert!(red > 100, "text={text} band {band:?}: {red} desired pixels");
        }
    }
}

#[test]
fn constant_nan_and_infinite_data_render() {
    let n = 500;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
    let constant = vec![0.25; n];
    let zeros = vec![0.0; n];
    let all_nan = vec![f64::NAN; n];
    let holes: Vec<f64> = (0..n)
        .map(|i| match i % 50 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            _ => (i as f64 * 0.05).sin(),
        })
        .collect();
    let fig = Figure {
        title: "edge cases".into(),
        xlabel: "time [s]".into(),
        time: &t,
        panels: vec![
            Panel { ylabel: "constant".into(), traces: vec![Trace::new("c", &constant, TraceStyle::Actual)] },
            Panel { ylabel: "zero".into(), traces: vec![Trace::new("z", &zeros, TraceStyle::Actual)] },
            Panel {
                ylabel: "holes".into(),
                traces: vec![Trace::new("h", &holes, TraceStyle::Actual), Trace::new("nan", &all_nan, TraceStyle::Other(3))],
            },
            Panel { ylabel: "all NaN".into(), traces: vec![Trace::new("n", &all_nan, TraceStyle::Actual)] },
        ],
        columns: 1,
    };
    let size = (800, 900);
    let buf = render_rgb_with(&fig, size, font_path().is_some()).expect("render");
    let b = bands(&fig, size, font_path().is_some());
    for band in &b[..3] {
        assert!(count_color(&buf, size, band.clone(), ACTUAL_COLOR, 30) > 300, "{band:?}");
    }
    assert_eq!(count_color(&buf, size, b[3].clone(), ACTUAL_COLOR, 30), 0);

    // Empty time axis.
    let empty: [f64; 0] = [];
    let fig = xyz_figure("empty", "m", &empty, [&empty, &empty, &empty], None, ["x", "y", "z"]);
    render_rgb_with(&fig, (400, 400), false).expect("empty figure renders");
}

#[test]
fn tiny_sizes_and_extreme_values_do_not_panic() {
    let t: Vec<f64> = (0..200).map(|i| if i == 7 { f64::NAN } else { i as f64 }).collect();
    let huge: Vec<f64> = (0..200).map(|i| if i % 2 == 0 { 1e300 } else { -1e300 }).collect();
    let tiny: Vec<f64> = (0..200).map(|i| i as f64 * 1e-300).collect();
    let max: Vec<f64> = (0..200).map(|i| if i % 2 == 0 { f64::MAX } else { f64::MIN }).collect();
    let refs: Vec<&[f64]> = vec![&huge, &tiny, &max, &huge, &tiny, &max];
    let fig = joint_figure("extremes", "v", "", &t, &refs, Some(&refs[..]), 2);
    let sizes = [(64, 64), (64, 3000), (3000, 64), (200, 150), (300, 400), (1200, 900)];
    for size in sizes {
        for text in [true, false] {
            if text && font_path().is_none() {
                continue;
            }
            // Too small is an error, never a panic.
            match render_rgb_with(&fig, size, text) {
                Ok(_) => {}
                Err(Error::InvalidInput(_)) if size != (1200, 900) => {}
                Err(e) => panic!("{size:?}: {e}"),
            }
        }
    }
    // One panel fits in a small figure.
    let one = Figure { panels: fig.panels[..1].to_vec(), columns: 1, ..fig.clone() };
    render_rgb_with(&one, (240, 160), true).expect("small single panel");
}

#[test]
fn invalid_figures_are_errors() {
    let t = [0.0, 1.0, 2.0];
    let short = [1.0, 2.0];
    let fig = xyz_figure("bad", "m", &t, [&short, &short, &short], None, ["x", "y", "z"]);
    assert!(matches!(render_rgb(&fig, (400, 400)), Err(Error::InvalidInput(_))));
    let ok = [1.0, 2.0, 3.0];
    let mut fig = xyz_figure("ok", "m", &t, [&ok, &ok, &ok], None, ["x", "y", "z"]);
    assert!(render_rgb(&fig, (10, 400)).is_err());
    assert!(render_rgb(&fig, (400, 100_000)).is_err());
    fig.columns = 0;
    assert!(render_rgb(&fig, (400, 400)).is_err());
    fig.columns = 1;
    fig.panels.clear();
    assert!(render_rgb(&fig, (400, 400)).is_err());
    let fig = xyz_figure("ok", "m", &t, [&ok, &ok, &ok], None, ["x", "y", "z"]);
    let err = save_png(&fig, Path::new("/nonexistent/dir/x.png"), (400, 400)).expect_err("unwritable path");
    assert!(matches!(err, Error::Io { .. }));
}

#[test]
fn joint_grid_renders_every_joint() {
    let n = 1000;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
    let q: Vec<Vec<f64>> = (0..6).map(|j| t.iter().map(|&x| (x * (j + 1) as f64 * 3.0).sin() * 10.0).collect()).collect();
    let refs: Vec<&[f64]> = q.iter().map(|v| v.as_slice()).collect();
    let fig = joint_figure("Joint torques", "τ", "N·m", &t, &refs, None, 2);
    assert_eq!(fig.rows(), 3);
    let size = fig.suggested_size();
    let buf = render_rgb_with(&fig, size, font_path().is_some()).expect("render");
    let m = layout_metrics(&fig, size, font_path().is_some());
    let top = m.header + m.legend_row;
    let h = (size.1 - top) / 3;
    let half = size.0 / 2;
    for r in 0..3 {
        for c in 0..2 {
            let mut count = 0;
            for y in top + r * h..top + (r + 1) * h {
                for x in c * half..(c + 1) * half {
                    let i = (y * size.0 + x) as usize * 3;
                    if (buf[i], buf[i + 1], buf[i + 2]) == (ACTUAL_COLOR.0, ACTUAL_COLOR.1, ACTUAL_COLOR.2) {
                        count += 1;
                    }
                }
            }
            assert!(count > 300, "joint panel ({r},{c}): {count}");
        }
    }
}

#[test]
fn column_reduction_keeps_extremes_and_order() {
    let mut out = Vec::new();
    let mut r = ColumnReducer::default();
    // 10 000 samples over 100 columns.
    for i in 0..10_000 {
        r.push((i / 100, (i * 7919) % 1000), &mut out);
    }
    r.finish(&mut out);
    assert!(out.len() <= 400 && out.len() >= 100, "{}", out.len());
    assert!(out.windows(2).all(|w| w[0].0 <= w[1].0));
    assert_eq!(out.iter().map(|p| p.1).max(), Some(999));
    assert_eq!(out.iter().map(|p| p.1).min(), Some(0));
    assert_eq!(out.first(), Some(&(0, 0)));
    assert_eq!(out.last(), Some(&(99, (9_999 * 7919) % 1000)));
}

#[test]
fn dashes_cover_about_the_dash_fraction() {
    let mut out = Vec::new();
    dash_path(&[(0, 0), (100, 0), (100, 50)], 6.0, 4.0, &mut out);
    let len: f64 = out.iter().flat_map(|d| d.windows(2)).map(|w| ((w[1].0 - w[0].0) as f64).hypot((w[1].1 - w[0].1) as f64)).sum();
    assert!((len - 90.0).abs() < 8.0, "{len}");
    assert!(out.len() >= 14 && out.len() <= 16, "{}", out.len());
}

#[test]
fn ranges_and_tick_labels() {
    assert_eq!(padded_range(None), (-1.0, 1.0));
    let (a, b) = padded_range(Some((0.5, 0.5)));
    assert!(a < 0.5 && b > 0.5 && (b - a) < 0.2);
    let (a, b) = padded_range(Some((0.0, 0.0)));
    assert_eq!((a, b), (-1.0, 1.0));
    let (a, b) = padded_range(Some((f64::MIN / 2.0, f64::MAX / 2.0)));
    assert!(a.is_finite() && b.is_finite() && (b - a).is_finite());
    assert_eq!(tick_label(0.25, 0.0, 1.0), "0.25");
    assert_eq!(tick_label(2.0, 0.0, 10.0), "2");
    assert_eq!(tick_label(-0.0, -1.0, 1.0), "0");
    assert_eq!(tick_label(2e-4, 0.0, 5e-4), "2e-4");
    assert_eq!(tick_label(2.5e5, 0.0, 5e5), "2.5e5");
}
