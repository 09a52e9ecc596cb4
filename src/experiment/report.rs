//! A run's outputs in `DIR/<exercise>/`: `log.csv`, the PNG plots a person
//! looks at (for the orientation exercises `singularity.png` too: σ_min and
//! the manipulability of the task Jacobian, the Euler-rate map's
//! conditioning), `metrics.json`; and for several runs an `index.md`
//! linking them.

use std::path::{Path, PathBuf};

use super::log::LogBuffer;
use super::metrics::{compute_default, Metrics};
use super::plot::{joint_figure, save_png, xyz_figure, Figure, Panel, Trace, TraceStyle};
use super::runner::RunOutcome;
use crate::error::{Error, Result};

/// What was written for one exercise.
#[derive(Debug, Clone)]
pub struct Report {
    /// Exercise name.
    pub exercise: String,
    /// Its one-line title.
    pub title: String,
    /// Output folder.
    pub dir: PathBuf,
    /// The PNG files, relative to `dir`.
    pub plots: Vec<String>,
    /// The metrics.
    pub metrics: Metrics,
    /// A warning from plotting (no font), if any.
    pub warning: Option<String>,
}

fn col<'a>(log: &'a LogBuffer, name: &str) -> Result<&'a [f64]> {
    log.require(name)
}

fn diff(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

/// The metrics of a run (`metrics.json`): those of its log, diverged if
/// the runner stopped it early, with the run against the arm's limits and
/// the simulated arm's imperfections.
pub fn run_metrics(log: &LogBuffer, outcome: &RunOutcome) -> Result<Metrics> {
    let mut metrics = compute_default(log)?;
    if let Some(why) = &outcome.diverged {
        metrics.diverged = true;
        metrics.divergence_reason = Some(format!("run stopped at {why}"));
    }
    metrics.limits = Some(outcome.limits.clone());
    metrics.imperfections = outcome.imperfections.clone();
    Ok(metrics)
}

/// Writes log, plots and metrics for one run into `dir`. `outcome` is how
/// the runner ended it: why it stopped early, if it did (it then counts as
/// diverged), and the run against the arm's limits.
pub fn write_report(log: &LogBuffer, exercise: &str, title: &str, orientation: bool, outcome: &RunOutcome, dir: &Path) -> Result<Report> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io { path: dir.to_path_buf(), source })?;
    log.save_csv(&dir.join("log.csv"))?;
    let metrics = run_metrics(log, outcome)?;
    metrics.save_json(&dir.join("metrics.json"))?;
    let t = col(log, "t")?;
    let n = log.header().iter().filter(|h| h.starts_with("tau")).count();
    let mut plots = Vec::new();
    let mut warning = None;
    let mut save = |fig: Figure, file: &str, plots: &mut Vec<String>| -> Result<()> {
        let size = fig.suggested_size();
        let out = save_png(&fig, &dir.join(file), size)?;
        if warning.is_none() {
            warning = out.warning();
        }
        plots.push(file.to_string());
        Ok(())
    };
    let xyz =
        |p: &str| -> Result<[&[f64]; 3]> { Ok([col(log, &format!("{p}x"))?, col(log, &format!("{p}y"))?, col(log, &format!("{p}z"))?]) };
    let pos = [col(log, "x")?, col(log, "y")?, col(log, "z")?];
    let pos_des = [col(log, "x_des")?, col(log, "y_des")?, col(log, "z_des")?];
    save(xyz_figure(&format!("{exercise}: ee position"), "m", t, pos, Some(pos_des), ["x", "y", "z"]), "position.png", &mut plots)?;
    let vel = xyz("v")?;
    let vel_des = [col(log, "vx_des")?, col(log, "vy_des")?, col(log, "vz_des")?];
    save(xyz_figure(&format!("{exercise}: ee velocity"), "m/s", t, vel, Some(vel_des), ["vx", "vy", "vz"]), "velocity.png", &mut plots)?;
    let err: Vec<Vec<f64>> = (0..3).map(|k| diff(pos_des[k], pos[k])).collect();
    save(
        xyz_figure(&format!("{exercise}: tracking error p_des - p"), "m", t, [&err[0], &err[1], &err[2]], None, ["ex", "ey", "ez"]),
        "tracking_error.png",
        &mut plots,
    )?;
    let taus: Vec<&[f64]> = (1..=n).map(|i| col(log, &format!("tau{i}"))).collect::<Result<_>>()?;
    save(joint_figure(&format!("{exercise}: joint torques"), "tau", "N·m", t, &taus, None, 2), "torques.png", &mut plots)?;
    let qs: Vec<&[f64]> = (1..=n).map(|i| col(log, &format!("q{i}"))).collect::<Result<_>>()?;
    save(joint_figure(&format!("{exercise}: joint positions"), "q", "rad", t, &qs, None, 2), "joints.png", &mut plots)?;
    if orientation {
        let rpy = [col(log, "roll")?, col(log, "pitch")?, col(log, "yaw")?];
        let rpy_des = [col(log, "roll_des")?, col(log, "pitch_des")?, col(log, "yaw_des")?];
        let mut fig = xyz_figure(&format!("{exercise}: euler angles (ZYX)"), "rad", t, rpy, Some(rpy_des), ["roll", "pitch", "yaw"]);
        fig.panels.insert(
            1,
            Panel {
                ylabel: "roll unwrapped [rad]".into(),
                traces: vec![
                    Trace::new("desired", rpy_des[0], TraceStyle::Desired),
                    Trace::new("actual", col(log, "roll_unwrapped")?, TraceStyle::Actual),
                ],
            },
        );
        save(fig, "euler.png", &mut plots)?;
        let eo = [col(log, "eo_x")?, col(log, "eo_y")?, col(log, "eo_z")?];
        save(
            xyz_figure(&format!("{exercise}: orientation error (world)"), "rad", t, eo, None, ["eo_x", "eo_y", "eo_z"]),
            "orientation_error.png",
            &mut plots,
        )?;
        if let Some(fig) = singularity_figure(&format!("{exercise}: singularity"), log, t) {
            save(fig, "singularity.png", &mut plots)?;
        }
    }
    if log.column("fx_contact").is_some() {
        let f = [col(log, "fx_contact")?, col(log, "fy_contact")?, col(log, "fz_contact")?];
        let m = [col(log, "tx_contact")?, col(log, "ty_contact")?, col(log, "tz_contact")?];
        let title = format!("{exercise}: contact force at the controlled frame (world)");
        save(xyz_figure(&title, "N", t, f, None, ["fx", "fy", "fz"]), "contact_force.png", &mut plots)?;
        let title = format!("{exercise}: contact moment about the controlled frame's origin (world)");
        save(xyz_figure(&title, "N·m", t, m, None, ["tx", "ty", "tz"]), "contact_torque.png", &mut plots)?;
    }
    Ok(Report { exercise: exercise.to_string(), title: title.to_string(), dir: dir.to_path_buf(), plots, metrics, warning })
}

/// σ_min and the manipulability of the task Jacobian and the Euler-rate
/// map's conditioning over the run, one panel each (None: the log has not
/// the columns).
fn singularity_figure<'a>(title: &str, log: &'a LogBuffer, t: &'a [f64]) -> Option<Figure<'a>> {
    let panel = |ylabel: &str, column: &str, style: TraceStyle| -> Option<Panel<'a>> {
        Some(Panel { ylabel: ylabel.into(), traces: vec![Trace::new(column, log.column(column)?, style)] })
    };
    let panels = vec![
        panel("σ_min of J", "sigma_min", TraceStyle::Actual)?,
        panel("manipulability", "manipulability", TraceStyle::Other(0))?,
        panel("Euler-rate map σ_min/σ_max", "euler_rcond", TraceStyle::Other(1))?,
    ];
    Some(Figure { title: title.to_string(), xlabel: "time [s]".to_string(), time: t, panels, columns: 1 })
}

/// One summary line per report (a Markdown table).
pub fn summary_table(reports: &[Report]) -> String {
    let mut s = String::from("| exercise | rms err x [mm] | rms err y [mm] | rms err z [mm] | steady-state |e| [mm] | rms eo [rad] | max |tau| [N·m] | diverged |\n|---|---|---|---|---|---|---|---|\n");
    for r in reports {
        let m = &r.metrics;
        let pe = &m.position_error;
        let ss = (pe.x.steady_state.powi(2) + pe.y.steady_state.powi(2) + pe.z.steady_state.powi(2)).sqrt();
        s.push_str(&format!(
            "| {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.4} | {:.1} | {} |\n",
            r.exercise,
            pe.x.rms * 1e3,
            pe.y.rms * 1e3,
            pe.z.rms * 1e3,
            ss * 1e3,
            m.orientation_error.norm.rms,
            m.max_abs_torque_overall,
            if m.diverged { "yes" } else { "no" }
        ));
    }
    s
}

/// Writes `index.md` linking every exercise's plots and metrics.
pub fn write_index(reports: &[Report], out: &Path) -> Result<PathBuf> {
    let mut s = String::from("# Lab 3: task space motion control, every exercise\n\nMade by `task_space_control run`.\n\n");
    s.push_str(&summary_table(reports));
    for r in reports {
        let rel = r.dir.strip_prefix(out).unwrap_or(&r.dir).display().to_string();
        s.push_str(&format!("\n## {}: {}\n\n[log.csv]({rel}/log.csv) · [metrics.json]({rel}/metrics.json)\n\n", r.exercise, r.title));
        for p in &r.plots {
            s.push_str(&format!("![{p}]({rel}/{p})\n"));
        }
    }
    let path = out.join("index.md");
    std::fs::write(&path, s).map_err(|source| Error::Io { path: path.clone(), source })?;
    Ok(path)
}
