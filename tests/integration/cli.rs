//! The `task_space_control` binary: every invocation the README shows, the
//! runner's outputs, help, version and completions, errors that name the
//! bad argument, and progress that leaves no `\r` in a log.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_task_space_control"))
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsc_cli_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn ok(args: &[&str], out: Option<&Path>) -> Output {
    let mut cmd = bin();
    cmd.args(args);
    if let Some(dir) = out {
        cmd.arg("--out").arg(dir);
    }
    let output = cmd.output().unwrap();
    assert!(output.status.success(), "{args:?}: {}", String::from_utf8_lossy(&output.stderr));
    output
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn metrics(dir: &Path, exercise: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(exercise).join("metrics.json")).unwrap()).unwrap()
}

fn steady_state_error(dir: &Path, exercise: &str) -> f64 {
    metrics(dir, exercise)["position_error"]["norm"]["steady_state"].as_f64().unwrap()
}

const PRESETS: [&str; 15] =
    ["1.3", "1.4", "1.5", "1.6", "1.7", "2.1", "2.2", "2.3", "3.1", "3.2", "3.2-random", "3.3", "3.4", "3.5", "3.6"];

// ---- the README's invocations, one test each ----

#[test]
fn readme_list_prints_every_exercise_with_its_title() {
    let text = stdout(&ok(&["list"], None));
    let names: Vec<&str> = text.lines().map(|l| l.split_whitespace().next().unwrap()).collect();
    assert_eq!(names, PRESETS);
    assert!(text.lines().any(|l| l.starts_with("1.4 ") && l.contains("Cartesian space PD control")), "{text}");
}

#[test]
fn readme_run_some_exercises_into_a_folder() {
    // task_space_control run 1.4 2.1 --out DIR
    let dir = tmpdir("some");
    let out = ok(&["run", "1.4", "2.1"], Some(&dir));
    let table = stdout(&out);
    assert!(table.contains("| 1.4 |") && table.contains("| 2.1 |"), "{table}");
    for ex in ["1.4", "2.1"] {
        assert_eq!(metrics(&dir, ex)["steps"], 5000, "{ex}");
    }
    assert!(dir.join("index.md").is_file());
    // The lab's point: the PD of 1.4 sags by centimetres, inverse dynamics (2.1) tracks to a millimetre.
    let (e14, e21) = (
        metrics(&dir, "1.4")["position_error"]["norm"]["rms"].as_f64().unwrap(),
        metrics(&dir, "2.1")["position_error"]["norm"]["rms"].as_f64().unwrap(),
    );
    assert!(e14 > 0.02 && e21 < 0.002, "rms 1.4 = {e14}, 2.1 = {e21}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn readme_run_all_writes_every_exercise_and_the_index() {
    // task_space_control run all --out DIR
    let dir = tmpdir("all");
    let out = ok(&["run", "all"], Some(&dir));
    let index = std::fs::read_to_string(dir.join("index.md")).unwrap();
    for ex in PRESETS {
        assert!(dir.join(ex).join("log.csv").is_file(), "{ex}/log.csv");
        assert!(index.contains(&format!("{ex}/position.png")), "index links {ex}");
        assert!(stdout(&out).contains(&format!("| {ex} |")), "table row {ex}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn readme_run_with_the_default_out_folder_and_halved_kx_doubles_the_deflection() {
    // task_space_control run 2.3 --set kx=500 (and `cargo run -- run ...`:
    // no --out, so ./out)
    let cwd = tmpdir("default_out");
    std::fs::create_dir_all(&cwd).unwrap();
    for (sub, extra) in [("stiff", None), ("soft", Some("kx=500"))] {
        let mut cmd = bin();
        cmd.current_dir(&cwd).args(["run", "2.3"]);
        if let Some(set) = extra {
            cmd.args(["--set", set]);
        }
        let out = cmd.output().unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
        std::fs::rename(cwd.join("out"), cwd.join(sub)).unwrap();
    }
    let ratio = steady_state_error(&cwd.join("soft"), "2.3") / steady_state_error(&cwd.join("stiff"), "2.3");
    assert!((1.8..2.2).contains(&ratio), "deflection ratio {ratio}");
    let _ = std::fs::remove_dir_all(&cwd);
}

#[test]
fn readme_run_3_6_with_the_svd_pseudo_inverse() {
    // task_space_control run 3.6 --set pseudo_inverse=svd --set rho=1e-6
    let dir = tmpdir("svd");
    ok(&["run", "3.6", "--set", "pseudo_inverse=svd", "--set", "rho=1e-6"], Some(&dir));
    let m = metrics(&dir, "3.6");
    assert!(m["steps"].as_u64().unwrap() > 0);
    assert!(dir.join("3.6/orientation_error.png").is_file());
    // The setting takes effect: with the damped inverse and the same rho,
    // the run is another one (its log, and its orientation error).
    let damped = tmpdir("svd_damped");
    ok(&["run", "3.6", "--set", "pseudo_inverse=damped", "--set", "rho=1e-6"], Some(&damped));
    let log = |d: &Path| std::fs::read_to_string(d.join("3.6/log.csv")).unwrap();
    let (svd_log, damped_log) = (log(&dir), log(&damped));
    assert_eq!(svd_log.lines().next(), damped_log.lines().next(), "the same columns");
    assert_ne!(svd_log, damped_log, "pseudo_inverse=svd gives the damped inverse's log");
    let rms = |m: &serde_json::Value| m["orientation_error"]["norm"]["rms"].as_f64().unwrap();
    let (svd_rms, damped_rms) = (rms(&m), rms(&metrics(&damped, "3.6")));
    assert!(svd_rms.is_finite() && damped_rms.is_finite(), "{svd_rms} {damped_rms}");
    assert_ne!(svd_rms, damped_rms, "pseudo_inverse=svd: the same orientation error RMS as damped");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&damped);
}

#[test]
fn readme_run_a_yaml_file_of_ones_own() {
    // task_space_control run my_exercise.yaml
    let dir = tmpdir("yaml");
    std::fs::create_dir_all(&dir).unwrap();
    let yaml = dir.join("my_exercise.yaml");
    let preset = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/config/exercises/1.6.yaml")).unwrap();
    std::fs::write(&yaml, preset.replace("exercise: \"1.6\"", "exercise: \"mine\"").replace("duration: 5.0", "duration: 0.25")).unwrap();
    let out = ok(&["run", yaml.to_str().unwrap()], Some(&dir.join("out")));
    assert!(stdout(&out).contains("| mine |"), "{}", stdout(&out));
    assert_eq!(metrics(&dir.join("out"), "mine")["steps"], 250);
    // A YAML file that is not there: refused before anything runs, naming it.
    let missing = dir.join("missing.yaml");
    let out = bin().args(["run", missing.to_str().unwrap()]).output().unwrap();
    assert!(!out.status.success());
    assert!(stderr(&out).contains("missing.yaml"), "{}", stderr(&out));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn readme_run_with_urdf_file_equals_the_built_in_model() {
    // run EX --urdf FILE (urdf/ur5.urdf is the built-in UR5)
    let dir = tmpdir("urdf");
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/ur5.urdf");
    ok(&["run", "2.1", "--quiet", "--set", "duration=0.2"], Some(&dir.join("built_in")));
    ok(&["run", "2.1", "--quiet", "--strict", "--set", "duration=0.2", "--urdf", urdf], Some(&dir.join("file")));
    let a = std::fs::read_to_string(dir.join("built_in/2.1/log.csv")).unwrap();
    let b = std::fs::read_to_string(dir.join("file/2.1/log.csv")).unwrap();
    assert_eq!(a, b);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn readme_run_strict_makes_the_gain_check_an_error() {
    // Dq = 40 is more damping than the 1 ms step holds on wrist 3 (its
    // inertia 1.59e-2: d·dt < 2·inertia): a warning naming it, the run goes
    // on; with --strict nothing runs.
    let dir = tmpdir("strict");
    let out = ok(&["run", "2.1", "--set", "dq=40", "--set", "duration=0.1"], Some(&dir.join("warn")));
    let err = stderr(&out);
    assert!(err.lines().next().unwrap().starts_with("warning: exercise 2.1: gain `dq` = 40 on joint `wrist_3_joint`"), "{err}");
    assert!(dir.join("warn/2.1/log.csv").is_file());
    let out = bin()
        .args(["run", "2.1", "--strict", "--set", "dq=40", "--set", "duration=0.1", "--out"])
        .arg(dir.join("strict"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("--strict: exercise 2.1: gain `dq` = 40 on joint `wrist_3_joint`"), "{}", stderr(&out));
    assert!(!dir.join("strict").exists(), "nothing ran");
    // The lab's own gains pass the check: --strict runs them.
    ok(&["run", "2.1", "--strict", "--quiet", "--set", "duration=0.1"], Some(&dir.join("lab")));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn readme_dynamics_at_the_lab_q0_prints_eq23_rank_5_and_all_fields() {
    // task_space_control dynamics --q 0,-1,1,0.5,0,0.5 [--v V] [--a A] [--tau T] [--frame ee_link] [--urdf FILE]
    let out = ok(&["dynamics", "--q", "0,-1,1,0.5,0,0.5", "--a", "1,0,0,0,0,0", "--tau", "0,0,0,0,0,0"], None);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["position", "rotation", "jacobian", "jdot_qdot", "mass_matrix", "nle", "gravity", "singular_values", "rank", "rnea", "aba"]
    {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["rank"], 5);
    let j = &v["jacobian"];
    assert!((j[1][0].as_f64().unwrap() - 0.5765).abs() < 1e-4);
    assert!((j[5][4].as_f64().unwrap() + 0.87758).abs() < 1e-4);
    let p = v["position"].as_array().unwrap();
    assert!((p[2].as_f64().unwrap() - 0.363721).abs() < 1e-6);
    assert_eq!(v["aba"].as_array().unwrap().len(), 6);
    // Without --a/--tau those fields are absent.
    let v: serde_json::Value = serde_json::from_slice(&ok(&["dynamics", "--q=0,0,0,0,0,0"], None).stdout).unwrap();
    assert!(v.get("rnea").is_none() && v.get("aba").is_none());
    // All the options, the URDF given as a file: the same numbers as the built-in model.
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/ur5.urdf");
    let all = [
        "dynamics",
        "--q",
        "0,-1,1,0.5,0,0.5",
        "--v",
        "0.1,0,0,0,0,0.2",
        "--a",
        "1,0,0,0,0,0",
        "--tau",
        "0,1,0,0,0,0",
        "--frame",
        "wrist_3_link",
    ];
    let built_in = stdout(&ok(&all, None));
    let mut with_file = all.to_vec();
    with_file.extend(["--urdf", urdf]);
    assert_eq!(stdout(&ok(&with_file, None)), built_in);
    let v: serde_json::Value = serde_json::from_str(&built_in).unwrap();
    assert_eq!(v["frame"], "wrist_3_link");
    assert_eq!(v["v"][5], 0.2);
}

#[test]
fn readme_dynamics_takes_a_negative_first_entry_both_ways() {
    // --q=-1,0,... (the old usage text) and --q -1,0,...
    let a = stdout(&ok(&["dynamics", "--q=-1,0,0,0,0,0", "--v=-0.5,0,0,0,0,0"], None));
    let b = stdout(&ok(&["dynamics", "--q", "-1,0,0,0,0,0", "--v", "-0.5,0,0,0,0,0"], None));
    assert_eq!(a, b);
    let v: serde_json::Value = serde_json::from_str(&a).unwrap();
    assert_eq!(v["q"][0], -1.0);
    assert_eq!(v["v"][0], -0.5);
}

// ---- the runner's outputs ----

#[test]
fn run_writes_log_plots_metrics_and_index() {
    let dir = tmpdir("run");
    let out = ok(&["run", "1.6", "3.1", "--quiet", "--set", "duration=0.3"], Some(&dir));
    let table = stdout(&out);
    assert!(table.contains("| 1.6 |") && table.contains("| 3.1 |"), "{table}");
    assert!(stderr(&out).is_empty(), "--quiet: {}", stderr(&out));
    let log = std::fs::read_to_string(dir.join("1.6/log.csv")).unwrap();
    let header = log.lines().next().unwrap();
    assert_eq!(
        header,
        "t,x,y,z,x_des,y_des,z_des,vx,vy,vz,vx_des,vy_des,vz_des,roll,pitch,yaw,roll_des,pitch_des,yaw_des,roll_unwrapped,eo_x,eo_y,eo_z,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,tau1,tau2,tau3,tau4,tau5,tau6,sigma_min,manipulability,euler_rcond"
    );
    assert_eq!(log.lines().count(), 1 + 300, "one row per step");
    for f in ["position.png", "velocity.png", "tracking_error.png", "torques.png", "joints.png", "metrics.json"] {
        assert!(dir.join("1.6").join(f).is_file(), "1.6/{f}");
    }
    for f in ["euler.png", "orientation_error.png", "singularity.png"] {
        assert!(dir.join("3.1").join(f).is_file(), "3.1/{f}");
        assert!(!dir.join("1.6").join(f).exists(), "position-only 1.6 has no {f}");
    }
    let m = metrics(&dir, "3.1");
    assert_eq!(m["diverged"], false);
    assert_eq!(m["steps"], 300);
    // The lab's q0 has the wrist singular: the 6D task's σ_min is 0 at t = 0.
    assert_eq!((m["singularity"]["sigma_min"]["min"].as_f64(), m["singularity"]["sigma_min"]["step"].as_u64()), (Some(0.0), Some(0)));
    assert!(m["singularity"]["manipulability"]["min"].as_f64().is_some_and(|w| w < 1e-9));
    let index = std::fs::read_to_string(dir.join("index.md")).unwrap();
    assert!(index.contains("1.6/position.png") && index.contains("3.1/euler.png"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn set_overrides_reach_the_run() {
    let dir = tmpdir("set");
    ok(&["run", "2.3", "--quiet", "--set", "duration=0.1", "--set=q0=0,-1,1,0.5,0.4,0.5"], Some(&dir));
    let log = std::fs::read_to_string(dir.join("2.3/log.csv")).unwrap();
    let first: Vec<f64> = log.lines().nth(1).unwrap().split(',').map(|s| s.parse().unwrap()).collect();
    assert_eq!(first[23 + 4], 0.4, "q5 from --set q0");
    assert_eq!(log.lines().count(), 1 + 100);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_stopped_for_divergence_is_reported_as_diverged() {
    // README: task_space_control run 3.1 --set do=300 (Do >> 30: the PD goes unstable).
    let dir = tmpdir("diverged");
    let out = ok(&["run", "3.1", "--quiet", "--set", "do=300"], Some(&dir));
    let table = stdout(&out);
    assert!(table.lines().any(|l| l.starts_with("| 3.1 |") && l.trim_end().ends_with("| yes |")), "{table}");
    let m = metrics(&dir, "3.1");
    assert_eq!(m["diverged"], true);
    assert!(m["divergence_reason"].as_str().unwrap().contains("stopped"), "{m}");
    assert!(m["steps"].as_u64().unwrap() < 5000);
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- progress ----

#[test]
fn progress_into_a_pipe_is_one_plain_line_per_exercise() {
    let dir = tmpdir("progress_pipe");
    let out = ok(&["run", "1.6", "3.1", "--set", "duration=1"], Some(&dir));
    let err = stderr(&out);
    assert!(!err.contains('\r') && !err.contains('\x1b'), "{err:?}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 3, "{err}");
    assert!(lines[0].starts_with("[1/2] 1.6: 1000 steps in ") && lines[0].ends_with("1.6"), "{}", lines[0]);
    assert!(lines[1].starts_with("[2/2] 3.1: 1000 steps in "), "{}", lines[1]);
    assert!(lines[2].starts_with("index: "), "{}", lines[2]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn progress_on_a_terminal_is_drawn_as_a_bar() {
    // script(1) (util-linux, in every Debian) runs the command on a pseudo-terminal.
    let dir = tmpdir("progress_tty");
    let cmd = format!("'{}' run 1.6 --set duration=2 --out '{}'", env!("CARGO_BIN_EXE_task_space_control"), dir.display());
    let out = Command::new("script").args(["-q", "-e", "-c", &cmd, "/dev/null"]).output().expect("script(1) from util-linux");
    assert!(out.status.success(), "{}", stdout(&out));
    let tty = stdout(&out);
    assert!(tty.contains("[1/1] 1.6 [") && tty.contains("100%"), "no bar: {tty:?}");
    assert!(tty.contains("[1/1] 1.6: 2000 steps in "), "the finished line stays: {tty:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- help, version, completions ----

#[test]
fn help_of_every_command_shows_its_usage_and_options() {
    for (args, needles) in [
        (vec!["--help"], vec!["Usage: task_space_control <COMMAND>", "list", "run", "dynamics", "completions", "--version"]),
        (
            vec!["run", "--help"],
            vec![
                "Usage: task_space_control run [OPTIONS] <EXERCISE>...",
                "--out <DIR>",
                "--set <NAME=VALUE>",
                "--urdf <FILE>",
                "--strict",
                "--quiet",
                "[default: out]",
                "pseudo_inverse",
            ],
        ),
        (vec!["help", "run"], vec!["Usage: task_space_control run [OPTIONS] <EXERCISE>..."]),
        (
            vec!["dynamics", "-h"],
            vec![
                "Usage: task_space_control dynamics [OPTIONS] --q <Q>",
                "--v <V>",
                "--a <A>",
                "--tau <T>",
                "--frame <NAME>",
                "--urdf <FILE>",
            ],
        ),
        (vec!["list", "--help"], vec!["Usage: task_space_control list"]),
        (vec!["completions", "--help"], vec!["Usage: task_space_control completions <SHELL>", "bash", "zsh", "fish"]),
    ] {
        let out = bin().args(&args).output().unwrap();
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
        let text = stdout(&out);
        for n in needles {
            assert!(text.contains(n), "{args:?} lacks `{n}`: {text}");
        }
    }
    // No command: the help, on stderr, and a failure.
    let out = bin().output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("Usage: task_space_control <COMMAND>"), "{}", stderr(&out));
}

#[test]
fn version_prints_the_crate_version() {
    for flag in ["--version", "-V"] {
        let out = ok(&[flag], None);
        assert_eq!(stdout(&out).trim(), format!("task_space_control {}", env!("CARGO_PKG_VERSION")));
    }
}

#[test]
fn bash_completions_load_and_complete_commands_and_options() {
    let script = stdout(&ok(&["completions", "bash"], None));
    // Source it in bash and ask it what it would complete.
    let probe = r#"
        source /dev/stdin
        complete -p task_space_control
        complete_words() { COMP_WORDS=("$@"); COMP_CWORD=$(( $# - 1 )); COMPREPLY=(); _task_space_control task_space_control "${COMP_WORDS[-1]}" "${COMP_WORDS[-2]}"; echo "${COMPREPLY[*]}"; }
        complete_words task_space_control ''
        complete_words task_space_control run --s
        complete_words task_space_control dynamics --fr
        complete_words task_space_control completions ''
    "#;
    let mut child = Command::new("bash")
        .args(["-c", probe])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    child.stdin.take().unwrap().write_all(script.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let lines: Vec<String> = stdout(&out).lines().map(str::to_string).collect();
    assert!(lines[0].contains("-F _task_space_control task_space_control"), "{}", lines[0]);
    let words = |i: usize| lines[i].split_whitespace().map(str::to_string).collect::<Vec<_>>();
    for c in ["list", "run", "dynamics", "completions", "help"] {
        assert!(words(1).contains(&c.to_string()), "commands: {}", lines[1]);
    }
    assert_eq!(words(2), ["--set", "--strict"]);
    assert_eq!(words(3), ["--frame"]);
    assert!(words(4).contains(&"bash".to_string()) && words(4).contains(&"zsh".to_string()), "{}", lines[4]);
}

#[test]
fn completions_generate_for_every_shell_clap_knows() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let script = stdout(&ok(&["completions", shell], None));
        assert!(script.contains("task_space_control") && script.contains("dynamics") && script.contains("strict"), "{shell}");
    }
}

// ---- errors ----

#[test]
fn a_bad_argument_is_refused_naming_it() {
    // (arguments, what the error must say); clap's errors exit with 2.
    for (args, needles) in [
        (vec!["dynamics", "--q", "0,x,0,0,0,0"], vec!["'0,x,0,0,0,0'", "--q <Q>", "entry 2 `x` is not a finite number"]),
        (vec!["dynamics", "--q", "0,0,0,0,0,0", "--v", "1,inf"], vec!["--v <V>", "entry 2 `inf`"]),
        (vec!["dynamics"], vec!["required", "--q <Q>"]),
        (vec!["dynamics", "--q", "0,0,0,0,0,0", "--qq", "1"], vec!["unexpected argument '--qq'"]),
        (vec!["run"], vec!["required", "<EXERCISE>"]),
        (vec!["run", "9.9"], vec!["'9.9'", "<EXERCISE>", "unknown exercise `9.9`"]),
        (vec!["run", "2.1", "--set", "kz=3"], vec!["'kz=3'", "--set <NAME=VALUE>", "unknown setting `kz`"]),
        (vec!["run", "2.1", "--set", "kx=1,2"], vec!["'kx=1,2'", "--set <NAME=VALUE>", "`kx` takes 1 or 3 numbers"]),
        (vec!["run", "2.1", "--set", "controller=magic"], vec!["--set <NAME=VALUE>", "unknown controller `magic`"]),
        (vec!["run", "2.1", "--set", "kx"], vec!["--set <NAME=VALUE>", "`kx` is not NAME=VALUE"]),
        (vec!["run", "2.1", "--sett", "kx=1"], vec!["unexpected argument '--sett'", "--set"]),
        (
            vec!["run", "2.1", "--set", "delay_steps=1.5"],
            vec!["--set <NAME=VALUE>", "`delay_steps` takes a whole number of steps ≥ 0, got `1.5`"],
        ),
        (vec!["run", "2.1", "--set", "payload=nan"], vec!["--set <NAME=VALUE>", "payload: entry 1 `nan` is not a finite number"]),
        (vec!["robustness", "9.9"], vec!["'9.9'", "[EXERCISE]", "unknown exercise `9.9`"]),
        (vec!["completions", "tcsh"], vec!["'tcsh'", "<SHELL>", "bash"]),
        (vec!["fly"], vec!["unrecognized subcommand 'fly'"]),
    ] {
        let out = bin().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?} should be refused: {}", stderr(&out));
        let err = stderr(&out);
        assert!(err.starts_with("error: "), "{args:?}: {err}");
        for n in needles {
            assert!(err.contains(n), "{args:?} lacks `{n}`: {err}");
        }
    }
}

#[test]
fn a_value_wrong_for_the_model_or_the_exercise_is_one_line_naming_it() {
    // Values that parse but that the model or the exercise refuses: one
    // line, exit status 1, nothing run.
    let dir = tmpdir("bad_values");
    for (args, needle) in [
        (vec!["dynamics", "--q", "0,1"], "--q has length 2, expected 6"),
        (vec!["dynamics", "--q", "0,0,0,0,0,0", "--frame", "hand"], "unknown frame `hand`"),
        (vec!["dynamics", "--q", "0,0,0,0,0,0", "--v", "1"], "--v has length 1"),
        (vec!["dynamics", "--q", "0,0,0,0,0,0", "--urdf", "/no/such.urdf"], "/no/such.urdf"),
        (vec!["run", "2.1", "--set", "q0=1,2,3"], "exercise 2.1: `q0` has 3 entries, expected 6"),
        (vec!["run", "2.1", "--set", "kx=-5"], "gain `kx`"),
        (vec!["run", "2.1", "--urdf", "/no/such.urdf"], "/no/such.urdf"),
        (vec!["run", "2.1", "--set", "payload=-1"], "`payload` = -1 must be finite and ≥ 0 (kg)"),
        (vec!["run", "2.1", "--set", "joint_friction=-2"], "`joint_friction` = -2 must be finite and ≥ 0 (N·m)"),
        (vec!["run", "2.1", "--set", "joint_damping=-0.5"], "`joint_damping` = -0.5 must be finite and ≥ 0"),
        (vec!["run", "2.1", "--set", "armature=1,2"], "`armature` has 2 values, expected 1 or 6"),
    ] {
        let mut cmd = bin();
        cmd.args(&args);
        if args[0] == "run" {
            cmd.arg("--out").arg(&dir);
        }
        let out = cmd.output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?} should fail: {}", stderr(&out));
        let err = stderr(&out);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.starts_with("error: ") && err.contains(needle), "{args:?}: {err}");
    }
    assert!(!dir.exists(), "nothing ran");
}

// ---- robustness ----

#[test]
fn robustness_row_none_is_runs_metrics_and_the_report_is_the_same_every_time() {
    // task_space_control robustness 1.6 2.1 --out DIR
    let (a, b, runs) = (tmpdir("robustness_a"), tmpdir("robustness_b"), tmpdir("robustness_run"));
    let out = ok(&["robustness", "1.6", "2.1"], Some(&a));
    ok(&["robustness", "1.6", "2.1", "--quiet"], Some(&b));
    ok(&["run", "1.6", "2.1", "--quiet"], Some(&runs));
    let table = stdout(&out);
    assert!(table.starts_with("Made by `task_space_control robustness 1.6 2.1`."), "{table}");
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| imperfection")).collect();
    let names: Vec<&str> = rows.iter().map(|l| l.split(" | ").next().unwrap().trim_start_matches("| ")).collect();
    assert_eq!(
        names,
        ["none", "payload 0.5 kg", "payload 1 kg", "payload 2 kg", "friction 2 N·m", "delay 1 ms", "delay 2 ms", "delay 5 ms", "noise"]
    );
    assert!(rows[7].contains("**diverged**"), "2.1 does not hold 5 ms of delay: {}", rows[7]);
    for f in ["robustness.md", "robustness.png", "robustness.json"] {
        let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
        assert!(x == y, "{f} differs between two runs");
    }
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(a.join("robustness.json")).unwrap()).unwrap();
    let cells = report["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 18);
    for ex in ["1.6", "2.1"] {
        let none = cells.iter().find(|c| c["condition"] == "none" && c["exercise"] == ex).unwrap();
        assert_eq!(none["metrics"], metrics(&runs, ex), "{ex}: the row `none` is run's metrics.json");
        let heavy = cells.iter().find(|c| c["condition"] == "payload 2 kg" && c["exercise"] == ex).unwrap();
        assert_eq!(heavy["metrics"]["imperfections"]["payload"], 2.0);
        assert_ne!(heavy["metrics"]["position_error"], none["metrics"]["position_error"]);
    }
    for d in [a, b, runs] {
        let _ = std::fs::remove_dir_all(d);
    }
}

// ---- the engine ----

#[cfg(not(feature = "mujoco"))]
#[test]
fn a_build_without_mujoco_refuses_engine_mujoco_naming_the_feature_and_the_script() {
    // From --set and from a preset's `sim:`, before anything runs.
    let dir = tmpdir("no_mujoco");
    let out = bin().args(["run", "1.6", "2.2", "--quiet", "--set", "engine=mujoco", "--out"]).arg(&dir).output().unwrap();
    let err = stderr(&out);
    assert!(!out.status.success(), "{err}");
    assert!(err.contains("cargo feature `mujoco`") && err.contains("scripts/install_mujoco.sh"), "{err}");
    assert!(!dir.exists(), "nothing ran");
    std::fs::create_dir_all(&dir).unwrap();
    let yaml = dir.join("on_mujoco.yaml");
    std::fs::write(
        &yaml,
        "exercise: on_mujoco\ntitle: t\ncontroller: { kind: cartesian_pd }\nposition: { type: sine }\nsim: { engine: mujoco }\n",
    )
    .unwrap();
    let out = bin().args(["run", yaml.to_str().unwrap(), "--quiet", "--out"]).arg(dir.join("out")).output().unwrap();
    let err = stderr(&out);
    assert!(!out.status.success() && err.contains("cargo feature `mujoco`"), "{err}");
    // A name that is no engine is refused, naming the setting.
    let out = bin().args(["run", "1.6", "--quiet", "--set", "engine=bullet"]).output().unwrap();
    assert!(stderr(&out).contains("`engine` takes lab or mujoco, got `bullet`"), "{}", stderr(&out));
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(not(feature = "mujoco"))]
#[test]
fn a_build_without_mujoco_refuses_the_contact_exercises_naming_the_feature_and_the_script() {
    for exercise in ["2.4", "2.5", "3.7"] {
        let dir = tmpdir(&format!("no_mujoco_{exercise}"));
        let out = bin().args(["run", exercise, "--quiet", "--out"]).arg(&dir).output().unwrap();
        let err = stderr(&out);
        assert!(!out.status.success(), "{exercise}: {err}");
        assert!(err.contains("cargo feature `mujoco`") && err.contains("scripts/install_mujoco.sh"), "{exercise}: {err}");
        assert!(!dir.exists(), "{exercise}: nothing ran");
    }
}

#[test]
fn run_all_is_the_labs_exercises_without_the_contact_ones() {
    // The contact exercises run by name; `all` stays the lab's presets.
    use clap::Parser;
    use task_space_control::cli::{Cli, Command};
    let Command::Run(args) = Cli::try_parse_from(["task_space_control", "run", "all"]).unwrap().command else { panic!("not run") };
    assert_eq!(args.exercise_names(), PRESETS);
    assert!(!args.exercise_names().iter().any(|e| ["2.4", "2.5", "3.7"].contains(&e.as_str())));
}

#[cfg(feature = "mujoco")]
#[test]
fn run_2_4_writes_the_contact_columns_metrics_and_figure_and_bad_scenes_are_refused() {
    let dir = tmpdir("contact");
    ok(&["run", "2.4", "--quiet", "--set", "duration=1.5"], Some(&dir));
    let log = std::fs::read_to_string(dir.join("2.4/log.csv")).unwrap();
    let header = log.lines().next().unwrap();
    assert!(
        header.ends_with(",tau6,sigma_min,manipulability,euler_rcond,fx_contact,fy_contact,fz_contact,tx_contact,ty_contact,tz_contact"),
        "{header}"
    );
    let m = metrics(&dir, "2.4");
    let fz = m["contact"]["steady_state_force"][2].as_f64().unwrap();
    assert!(fz > 20.0, "the tool presses on the table: {m}");
    assert!(dir.join("2.4/contact_force.png").exists());
    // A run on MuJoCo without a scene has the columns too, all zero.
    ok(&["run", "2.2", "--quiet", "--set", "engine=mujoco", "--set", "duration=0.2"], Some(&dir.join("free")));
    let m = metrics(&dir.join("free"), "2.2");
    assert_eq!((m["contact"]["steps_in_contact"].as_u64(), m["contact"]["max_force"].as_f64()), (Some(0), Some(0.0)), "{m}");
    // The lab engine refuses a scene by name; a bad box is refused by name;
    // before anything runs.
    let out = bin().args(["run", "2.4", "--quiet", "--set", "engine=lab", "--out"]).arg(dir.join("lab")).output().unwrap();
    let err = stderr(&out);
    assert!(!out.status.success() && err.contains("boxes table") && err.contains("`lab` engine has no contact"), "{err}");
    assert!(!dir.join("lab").exists());
    let preset = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/config/exercises/contact/2.4.yaml")).unwrap();
    for (bad, needle) in [
        ("size: [0.4, -0.4, 0.04]", "`size` = [0.4, -0.4, 0.04] must be finite and > 0"),
        ("size: [0.4, .nan, 0.04]", "`size` = [0.4, NaN, 0.04] must be finite"),
        ("size: [0.4, .inf, 0.04]", "`size` = [0.4, inf, 0.04] must be finite"),
    ] {
        let yaml = dir.join("bad_scene.yaml");
        std::fs::write(&yaml, preset.replace("size: [0.4, 0.4, 0.04]", bad)).unwrap();
        let out = bin().args(["run", yaml.to_str().unwrap(), "--quiet", "--out"]).arg(dir.join("bad")).output().unwrap();
        let err = stderr(&out);
        assert!(!out.status.success() && err.contains("box `table`") && err.contains(needle), "{bad}: {err}");
        assert!(!dir.join("bad").exists(), "{bad}: nothing ran");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(feature = "mujoco")]
#[test]
fn run_on_mujoco_writes_the_lab_runs_figures() {
    // `run 2.3 --set engine=mujoco`: the same run as on the lab engine, so
    // the same metrics to the digits printed.
    let dir = tmpdir("mujoco");
    ok(&["run", "2.3", "--quiet", "--set", "engine=mujoco", "--set", "duration=2"], Some(&dir.join("mujoco")));
    ok(&["run", "2.3", "--quiet", "--set", "duration=2"], Some(&dir.join("lab")));
    let (mj, lab) = (steady_state_error(&dir.join("mujoco"), "2.3"), steady_state_error(&dir.join("lab"), "2.3"));
    assert!((mj - lab).abs() < 1e-9 && lab > 1e-3, "steady-state error {mj} on MuJoCo, {lab} on the lab engine");
    // A URDF MuJoCo cannot load is refused by name before anything runs:
    // the UR5 with a wrist inertia no body can have (izz > ixx + iyy;
    // positive definite, so the lab's model takes it).
    let ur5 = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/ur5.urdf")).unwrap();
    let at = ur5.find("<link name=\"wrist_3_link\"").unwrap();
    let bad = format!("{}{}", &ur5[..at], ur5[at..].replacen(r#"izz="0.033822""#, r#"izz="0.33822""#, 1));
    let urdf = dir.join("impossible_inertia.urdf");
    std::fs::write(&urdf, bad).unwrap();
    ok(&["run", "1.6", "--quiet", "--set", "duration=0.1", "--urdf", urdf.to_str().unwrap()], Some(&dir.join("lab_takes_it")));
    let out = bin()
        .args(["run", "1.6", "2.2", "--quiet", "--set", "engine=mujoco", "--urdf", urdf.to_str().unwrap()])
        .arg("--out")
        .arg(dir.join("impossible"))
        .output()
        .unwrap();
    let err = stderr(&out);
    assert!(!out.status.success() && err.contains("the mujoco engine cannot use the URDF `ur5`"), "{err}");
    assert!(!dir.join("impossible").exists(), "nothing ran");
    let _ = std::fs::remove_dir_all(&dir);
}
