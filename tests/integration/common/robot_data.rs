//! Where example-robot-data is (`pip install example-robot-data`, done by
//! `scripts/install_robot_data.sh`, which `scripts/test.sh` calls): the
//! `EXAMPLE_ROBOT_DATA` environment variable, or the folder the script
//! prints. Tests that need it skip, saying so, when it is missing; under
//! `CI=true` (scripts/test.sh in CI) a missing example-robot-data fails
//! them instead, so that CI cannot pass without the Panda's checks.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::OnceLock;

/// The example-robot-data folder, or `None` (with a message on stderr).
pub fn robot_data() -> Option<PathBuf> {
    static DIR: OnceLock<Option<PathBuf>> = OnceLock::new();
    DIR.get_or_init(|| {
        if let Ok(d) = std::env::var("EXAMPLE_ROBOT_DATA") {
            return Some(PathBuf::from(d));
        }
        let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scripts/install_robot_data.sh");
        let out = std::process::Command::new(script).arg("--print").output().ok()?;
        let d = String::from_utf8_lossy(&out.stdout).trim().to_string();
        (out.status.success() && !d.is_empty()).then(|| PathBuf::from(d))
    })
    .clone()
}

/// Says that `what` is skipped because example-robot-data is missing (a
/// `SKIPPED` line on stderr), or, under `CI=true`, fails the calling test
/// with that message.
#[track_caller]
pub fn missing(what: &str) {
    let why = format!("{what}: example-robot-data is not installed (run scripts/install_robot_data.sh, or set EXAMPLE_ROBOT_DATA)");
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("{why}; with CI=true that is a failure, not a skip");
    }
    eprintln!("SKIPPED {why}");
}

/// The Panda URDF of example-robot-data, or `None` after [`missing`] said
/// why the calling test is skipped (under `CI=true`, a failure).
#[track_caller]
pub fn panda_urdf(test: &str) -> Option<PathBuf> {
    let p = robot_data().map(|d| d.join("robots/panda_description/urdf/panda.urdf")).filter(|p| p.is_file());
    if p.is_none() {
        missing(test);
    }
    p
}

/// Points `EXAMPLE_ROBOT_DATA` at the folder, for the Panda presets'
/// `urdf: ${EXAMPLE_ROBOT_DATA}/...` (every caller sets the same value).
pub fn export_robot_data() -> Option<PathBuf> {
    let d = robot_data()?;
    std::env::set_var("EXAMPLE_ROBOT_DATA", &d);
    Some(d)
}
