//! The per-step simulation log.
//!
//! A [`LogBuffer`] holds one column of `f64` per header name (column-major),
//! reserved up front for the known number of steps, so that filling it during
//! a run with [`LogBuffer::push_row`] never allocates. At the end of the run it
//! is written to CSV with [`LogBuffer::save_csv`]; plots and metrics read the
//! same buffer through [`LogBuffer::column`].
//!
//! Numbers are written in Rust's shortest round-trip form (`{}` for ordinary
//! magnitudes, `{:e}` for very large or very small ones), so reading a log back
//! with [`read_csv`] gives bit-identical values — including `inf` and `-0`;
//! `NaN` reads back as `NaN` (its sign and payload are not kept).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use crate::error::Error;

/// The task-space columns of the lab log, before the joint columns (the
/// first 23 of [`LAB_LOG_HEADER`]).
pub const LAB_TASK_COLUMNS: &[&str] = LAB_LOG_HEADER.split_at(23).0;

/// Prefixes of the per-joint columns, in header order: joint positions,
/// joint velocities, joint torques (`q1..qn, qd1..qdn, tau1..taun`).
pub const LAB_JOINT_PREFIXES: &[&str] = &["q", "qd", "tau"];

/// The exact header of the lab log for the 6-joint UR5
/// (equal to [`lab_log_header`]`(6)`).
pub const LAB_LOG_HEADER: &[&str] = &[
    "t",
    "x",
    "y",
    "z",
    "x_des",
    "y_des",
    "z_des",
    "vx",
    "vy",
    "vz",
    "vx_des",
    "vy_des",
    "vz_des",
    "roll",
    "pitch",
    "yaw",
    "roll_des",
    "pitch_des",
    "yaw_des",
    "roll_unwrapped",
    "eo_x",
    "eo_y",
    "eo_z",
    "q1",
    "q2",
    "q3",
    "q4",
    "q5",
    "q6",
    "qd1",
    "qd2",
    "qd3",
    "qd4",
    "qd5",
    "qd6",
    "tau1",
    "tau2",
    "tau3",
    "tau4",
    "tau5",
    "tau6",
];

/// The columns the runner's log has after the lab's, at the end of each
/// row: how near the task is to a singularity at the step's start
/// ([`crate::control::singularity`]): σ_min and √det(J Jᵀ) of the task
/// Jacobian, σ_min/σ_max of the Euler-rate map at the measured orientation.
pub const SINGULARITY_COLUMNS: &[&str] = &["sigma_min", "manipulability", "euler_rcond"];

/// The lab log header for an arm with `n_joints` joints:
/// [`LAB_TASK_COLUMNS`] followed by `q1..qn`, `qd1..qdn`, `tau1..taun`.
pub fn lab_log_header(n_joints: usize) -> Vec<String> {
    let mut header: Vec<String> = LAB_TASK_COLUMNS.iter().map(|s| s.to_string()).collect();
    for prefix in LAB_JOINT_PREFIXES {
        header.extend((1..=n_joints).map(|i| format!("{prefix}{i}")));
    }
    header
}

/// The force/torque sensor's columns, after the lab's on an engine with
/// contact (MuJoCo): the contact wrench at the controlled frame's origin,
/// force (N) then moment (N·m), world axes.
pub const CONTACT_COLUMNS: [&str; 6] = ["fx_contact", "fy_contact", "fz_contact", "tx_contact", "ty_contact", "tz_contact"];

/// The runner's log header (`log.csv`) for an arm with `n_joints` joints:
/// [`lab_log_header`], then [`SINGULARITY_COLUMNS`], then
/// [`CONTACT_COLUMNS`] when the engine has a force/torque sensor
/// (`contact`).
pub fn log_header(n_joints: usize, contact: bool) -> Vec<String> {
    let mut header = lab_log_header(n_joints);
    header.extend(SINGULARITY_COLUMNS.iter().map(|s| s.to_string()));
    if contact {
        header.extend(CONTACT_COLUMNS.iter().map(|s| s.to_string()));
    }
    header
}

/// Column-major in-memory log: one `Vec<f64>` per header name, all of the
/// same length (the number of rows).
#[derive(Debug, Clone, PartialEq)]
pub struct LogBuffer {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
    rows: usize,
}

fn validate_header<S: AsRef<str>>(header: &[S]) -> Result<Vec<String>, Error> {
    if header.is_empty() {
        return Err(Error::InvalidInput("log header has no columns".into()));
    }
    let mut names: Vec<String> = Vec::with_capacity(header.len());
    for (i, name) in header.iter().enumerate() {
        let name = name.as_ref();
        if name.is_empty() {
            return Err(Error::InvalidInput(format!("log header column {} has an empty name", i + 1)));
        }
        if name.chars().any(|c| c == ',' || c == '"' || c.is_control() || c.is_whitespace()) {
            return Err(Error::InvalidInput(format!(
                "log header column `{name}` contains a comma, quote, whitespace or control character"
            )));
        }
        if names.iter().any(|n| n == name) {
            return Err(Error::InvalidInput(format!("log header column `{name}` appears more than once")));
        }
        names.push(name.to_string());
    }
    Ok(names)
}

/// Appends `v` in shortest round-trip form. Ordinary magnitudes use plain
/// decimal notation; very large or very small ones use exponent notation
/// (plain `{}` would print e.g. 1e300 with 300 zeros).
fn push_f64(out: &mut String, v: f64) {
    let a = v.abs();
    // Writing into a String cannot fail.
    let _ = if a != 0.0 && a.is_finite() && !(1e-5..1e16).contains(&a) { write!(out, "{v:e}") } else { write!(out, "{v}") };
}

impl LogBuffer {
    /// An empty log with the given header. Names must be non-empty, unique,
    /// and free of commas, quotes and whitespace.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Result<Self, Error> {
        Self::with_capacity(header, 0)
    }

    /// An empty log with room for `rows` rows in every column, so that the
    /// first `rows` calls to [`push_row`](Self::push_row) do not allocate.
    /// Room the system cannot give is an error, not an abort.
    pub fn with_capacity<S: AsRef<str>>(header: &[S], rows: usize) -> Result<Self, Error> {
        let names = validate_header(header)?;
        let mut columns = Vec::with_capacity(names.len());
        for _ in &names {
            let mut c = Vec::new();
            c.try_reserve_exact(rows)
                .map_err(|e| Error::InvalidInput(format!("a log of {rows} rows × {} columns cannot be reserved: {e}", names.len())))?;
            columns.push(c);
        }
        Ok(Self { names, columns, rows: 0 })
    }

    /// Reserves room for `additional` more rows in every column.
    pub fn reserve(&mut self, additional: usize) {
        for c in &mut self.columns {
            c.reserve(additional);
        }
    }

    /// Appends one row; `row` must have exactly one value per column, in
    /// header order. Does not allocate while within the reserved capacity.
    pub fn push_row(&mut self, row: &[f64]) -> Result<(), Error> {
        if row.len() != self.columns.len() {
            return Err(Error::SizeMismatch { what: "log row", got: row.len(), expected: self.columns.len() });
        }
        for (c, &v) in self.columns.iter_mut().zip(row) {
            c.push(v);
        }
        self.rows += 1;
        Ok(())
    }

    /// Removes all rows, keeping the header and the allocated capacity.
    pub fn clear(&mut self) {
        for c in &mut self.columns {
            c.clear();
        }
        self.rows = 0;
    }

    /// Number of rows (steps) logged.
    pub fn len(&self) -> usize {
        self.rows
    }

    /// True when no row has been logged.
    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// Number of columns.
    pub fn n_columns(&self) -> usize {
        self.names.len()
    }

    /// The column names, in order.
    pub fn header(&self) -> &[String] {
        &self.names
    }

    /// Index of the column called `name`.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The values of the column called `name`, one per row.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.column_index(name).map(|i| self.columns[i].as_slice())
    }

    /// The values of the column at `index`, one per row.
    pub fn column_at(&self, index: usize) -> Option<&[f64]> {
        self.columns.get(index).map(Vec::as_slice)
    }

    /// Like [`column`](Self::column), but a missing column is an
    /// [`Error::InvalidInput`] naming it.
    pub fn require(&self, name: &str) -> Result<&[f64], Error> {
        self.column(name).ok_or_else(|| Error::InvalidInput(format!("log has no column `{name}`")))
    }

    /// The value at (`row`, `column index`).
    pub fn get(&self, row: usize, column: usize) -> Option<f64> {
        self.columns.get(column).and_then(|c| c.get(row)).copied()
    }

    /// Copies row `row` into `out` (which must have one slot per column).
    pub fn row_into(&self, row: usize, out: &mut [f64]) -> Result<(), Error> {
        if out.len() != self.columns.len() {
            return Err(Error::SizeMismatch { what: "log row buffer", got: out.len(), expected: self.columns.len() });
        }
        if row >= self.rows {
            return Err(Error::InvalidInput(format!("log row {row} out of range (log has {} rows)", self.rows)));
        }
        for (o, c) in out.iter_mut().zip(&self.columns) {
            *o = c[row];
        }
        Ok(())
    }

    /// Writes the log as CSV (header line, then one line per row) to `w`.
    /// The writer should be buffered.
    pub fn write_csv<W: std::io::Write>(&self, mut w: W) -> std::io::Result<()> {
        let mut line = String::with_capacity(32 * self.names.len().max(1));
        line.push_str(&self.names.join(","));
        line.push('\n');
        w.write_all(line.as_bytes())?;
        for r in 0..self.rows {
            line.clear();
            for (i, c) in self.columns.iter().enumerate() {
                if i > 0 {
                    line.push(',');
                }
                push_f64(&mut line, c[r]);
            }
            line.push('\n');
            w.write_all(line.as_bytes())?;
        }
        w.flush()
    }

    /// Writes the log as a CSV file at `path` (created or truncated).
    pub fn save_csv(&self, path: &Path) -> Result<(), Error> {
        let io_err = |source| Error::Io { path: path.to_path_buf(), source };
        let file = std::fs::File::create(path).map_err(io_err)?;
        let mut w = std::io::BufWriter::with_capacity(1 << 16, file);
        self.write_csv(&mut w).map_err(io_err)?;
        w.flush().map_err(io_err)
    }

    /// Parses CSV text as written by [`write_csv`](Self::write_csv). `source`
    /// names the text in error messages (e.g. the file name). Blank lines are
    /// ignored; a line with the wrong number of fields or a field that is not
    /// a number is an [`Error::InvalidInput`] naming the line.
    pub fn from_csv_str(text: &str, source: &str) -> Result<Self, Error> {
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end_matches('\r'))).filter(|(_, l)| !l.trim().is_empty());
        let Some((header_line, header)) = lines.next() else {
            return Err(Error::InvalidInput(format!("{source}: empty CSV, no header")));
        };
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let mut log = Self::new(&names).map_err(|e| Error::InvalidInput(format!("{source}: line {header_line}: bad header: {e}")))?;
        let n = log.n_columns();
        let mut row = vec![0.0; n];
        for (line_no, line) in lines {
            let mut count = 0usize;
            for (i, field) in line.split(',').enumerate() {
                count += 1;
                if i >= n {
                    continue;
                }
                let field = field.trim();
                row[i] = field.parse::<f64>().map_err(|_| {
                    Error::InvalidInput(format!("{source}: line {line_no}: column `{}`: `{field}` is not a number", names[i]))
                })?;
            }
            if count != n {
                return Err(Error::InvalidInput(format!("{source}: line {line_no}: {count} fields, expected {n}")));
            }
            log.push_row(&row)?;
        }
        Ok(log)
    }
}

/// Reads a CSV log written by [`LogBuffer::save_csv`].
pub fn read_csv(path: &Path) -> Result<LogBuffer, Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
    LogBuffer::from_csv_str(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("tsc_log_test_{}_{}", name, std::process::id()));
        std::fs::create_dir_all(&dir).expect("create temp dir");
        dir
    }

    #[test]
    fn header_for_six_joints_is_the_lab_header() {
        let expected = "t,x,y,z,x_des,y_des,z_des,vx,vy,vz,vx_des,vy_des,vz_des,roll,pitch,yaw,roll_des,pitch_des,yaw_des,roll_unwrapped,eo_x,eo_y,eo_z,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,tau1,tau2,tau3,tau4,tau5,tau6";
        assert_eq!(lab_log_header(6).join(","), expected);
        assert_eq!(LAB_LOG_HEADER.join(","), expected);
        assert_eq!(lab_log_header(2).len(), LAB_TASK_COLUMNS.len() + 6);
        // The runner's: the lab's columns first, unchanged, then the new ones.
        assert_eq!(log_header(6, false).join(","), format!("{expected},sigma_min,manipulability,euler_rcond"));
        assert_eq!(
            log_header(6, true).join(","),
            format!("{expected},sigma_min,manipulability,euler_rcond,fx_contact,fy_contact,fz_contact,tx_contact,ty_contact,tz_contact")
        );
    }

    #[test]
    fn round_trip_is_bit_exact() {
        let header = ["t", "a", "b", "c"];
        let mut log = LogBuffer::with_capacity(&header, 1000).expect("header");
        let specials = [
            0.1,
            -0.0,
            1e300,
            -1e-300,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1.0 / 3.0,
            123_456_789.123_456_79,
            1e16,
            f64::from_bits(1e16_f64.to_bits() - 1),
            1e-5,
            9.99999e-6,
        ];
        for (i, &s) in specials.iter().enumerate() {
            let t = i as f64 * 1e-3;
            log.push_row(&[t, s, (t * 7.3).sin(), -s]).expect("row");
        }
        // Pseudo-random mantissas.
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        for i in 0..500 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = f64::from_bits((x >> 12) | 0x3FF0_0000_0000_0000) - 1.5;
            log.push_row(&[i as f64 * 1e-3, v, v * 1e-9, v * 1e9]).expect("row");
        }
        let dir = temp_dir("roundtrip");
        let path = dir.join("log.csv");
        log.save_csv(&path).expect("save");
        let back = read_csv(&path).expect("read");
        assert_eq!(back.header(), log.header());
        assert_eq!(back.len(), log.len());
        for c in 0..log.n_columns() {
            let a = log.column_at(c).expect("col");
            let b = back.column_at(c).expect("col");
            for (r, (x, y)) in a.iter().zip(b).enumerate() {
                if x.is_nan() {
                    // NaN round-trips as NaN (sign and payload are not kept).
                    assert!(y.is_nan(), "column {c} row {r}: {x} vs {y}");
                } else {
                    assert_eq!(x.to_bits(), y.to_bits(), "column {c} row {r}: {x} vs {y}");
                }
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn wrong_row_length_is_an_error() {
        let mut log = LogBuffer::new(&["t", "x"]).expect("header");
        assert!(matches!(log.push_row(&[1.0]), Err(Error::SizeMismatch { got: 1, expected: 2, .. })));
        assert!(log.push_row(&[1.0, 2.0, 3.0]).is_err());
        assert!(log.is_empty());
        log.push_row(&[1.0, 2.0]).expect("row");
        assert_eq!(log.len(), 1);
        assert_eq!(log.column("x"), Some(&[2.0][..]));
        assert_eq!(log.column("nope"), None);
        assert!(log.require("nope").is_err());
    }

    #[test]
    fn bad_headers_are_rejected() {
        assert!(LogBuffer::new::<&str>(&[]).is_err());
        assert!(LogBuffer::new(&["t", "t"]).is_err());
        assert!(LogBuffer::new(&["t", ""]).is_err());
        assert!(LogBuffer::new(&["t", "a,b"]).is_err());
        assert!(LogBuffer::new(&["t", "a b"]).is_err());
    }

    #[test]
    fn push_row_does_not_reallocate_within_capacity() {
        let header = lab_log_header(6);
        let mut log = LogBuffer::with_capacity(&header, 100).expect("header");
        let ptr = log.column_at(0).expect("col").as_ptr();
        let row = vec![1.5; header.len()];
        for _ in 0..100 {
            log.push_row(&row).expect("row");
        }
        assert_eq!(log.column_at(0).expect("col").as_ptr(), ptr);
    }

    #[test]
    fn a_log_too_large_to_reserve_is_an_error() {
        let e = LogBuffer::with_capacity(&lab_log_header(6), usize::MAX / 4).unwrap_err().to_string();
        assert!(e.contains("cannot be reserved"), "{e}");
    }

    #[test]
    fn malformed_csv_names_the_line() {
        let text = "t,x\n0,1\n0.1,2\n0.2,oops\n";
        let err = LogBuffer::from_csv_str(text, "f.csv").expect_err("must fail");
        let msg = err.to_string();
        assert!(msg.contains("line 4"), "{msg}");
        assert!(msg.contains("`x`"), "{msg}");

        let text = "t,x\n0,1\n0.1,2,3\n";
        let msg = LogBuffer::from_csv_str(text, "f.csv").expect_err("must fail").to_string();
        assert!(msg.contains("line 3"), "{msg}");

        let text = "t,x\n0\n";
        let msg = LogBuffer::from_csv_str(text, "f.csv").expect_err("must fail").to_string();
        assert!(msg.contains("line 2"), "{msg}");

        assert!(LogBuffer::from_csv_str("", "f.csv").is_err());
        assert!(LogBuffer::from_csv_str("t,t\n", "f.csv").is_err());
        // CRLF and trailing blank lines are accepted.
        let log = LogBuffer::from_csv_str("t,x\r\n0,1\r\n\r\n", "f.csv").expect("ok");
        assert_eq!(log.len(), 1);
    }

    #[test]
    fn missing_file_is_an_io_error() {
        let err = read_csv(Path::new("/nonexistent/dir/log.csv")).expect_err("must fail");
        assert!(matches!(err, Error::Io { .. }));
    }
}
