//! The parameter tables of the user docs are the code's own tables,
//! rendered: each block between `<!-- generated: NAME -->` and
//! `<!-- end generated -->` in README.md, ARCHITECTURE.md or docs/*.md must
//! equal what [`render`] makes of the table NAME, every table is in the docs
//! exactly once, and no block names a table that does not exist.
//!
//! `TSC_BLESS=1 cargo test --test integration docs_tables` rewrites the blocks from the
//! code instead of comparing them.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use task_space_control::experiment::settings::SETTINGS;
use task_space_control::experiment::{ExperimentConfig, PRESETS};
use task_space_control::node::diagnostics::THRESHOLDS;
use task_space_control::node::options;
use task_space_control::node::reconfigure::{ArmImperfections, ControllerParams, ExternalForce, ParamSpec, ParamType, ParamValue};
use task_space_control::sim::SimConfig;

const BEGIN: &str = "<!-- generated: ";
const END: &str = "<!-- end generated -->";

/// The joint name the per-joint parameters are shown with.
const ANY_JOINT: &str = "<joint>";
/// sim_node's `~max_wrench` when not given (N).
const DEFAULT_MAX_WRENCH: f64 = options::MAX_WRENCH;

/// Every generated table, by name, in the order the docs show them.
const TABLES: &[&str] = &["exercises", "settings", "controller_params", "sim_params", "diagnostics_thresholds", "node_options"];

fn render(name: &str) -> String {
    match name {
        "exercises" => exercises(),
        "settings" => settings(),
        "controller_params" => {
            let preset = ExperimentConfig::preset("1.4").expect("preset 1.4");
            params(ControllerParams::new(&[ANY_JOINT.to_string()], &preset).specs())
        }
        "sim_params" => {
            let mut specs = ExternalForce::specs(&ExternalForce::from_force([0.0; 3]), DEFAULT_MAX_WRENCH);
            specs.extend_from_slice(ArmImperfections::new(&SimConfig::default(), 6).specs());
            params(&specs)
        }
        "diagnostics_thresholds" => thresholds(),
        "node_options" => node_options(),
        _ => unreachable!("no table `{name}`"),
    }
}

/// A table cell: `|` escaped, so a formula cannot split the row, and `<`
/// outside code spans, so that Markdown does not take it for a tag.
fn cell(text: &str) -> String {
    let mut out = String::new();
    let mut in_code = false;
    for c in text.chars() {
        match c {
            '`' => {
                in_code = !in_code;
                out.push(c);
            }
            '|' => out.push_str("\\|"),
            '<' if !in_code => out.push_str("&lt;"),
            c => out.push(c),
        }
    }
    out
}

fn code(text: &str) -> String {
    format!("`{text}`")
}

/// The presets: name, law, title.
fn exercises() -> String {
    let mut out = String::from("| exercise | `controller` | what |\n|---|---|---|\n");
    for (name, _) in PRESETS {
        let c = ExperimentConfig::preset(name).unwrap_or_else(|e| panic!("preset {name}: {e}"));
        writeln!(out, "| {} | {} | {} |", code(name), code(c.controller.kind.name()), cell(&c.title)).unwrap();
    }
    out
}

/// The runner's `--set` names.
fn settings() -> String {
    let mut out = String::from("| setting | takes | example | what |\n|---|---|---|---|\n");
    for s in SETTINGS {
        writeln!(out, "| {} | {} | {} | {} |", code(s.name), cell(s.takes), code(&format!("{}={}", s.name, s.example)), cell(s.what))
            .unwrap();
    }
    out
}

/// A number as the docs write it: 1e5 rather than 100000.
fn number(x: f64) -> String {
    if x != 0.0 && x.abs() >= 1e4 && x.abs().log10().fract() == 0.0 {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// The diagnostics' parameters: name, node, default with its unit, what.
fn thresholds() -> String {
    let mut out = String::from("| param | node | default | what |\n|---|---|---|---|\n");
    for t in THRESHOLDS {
        let default = if t.unit.is_empty() { number(t.default) } else { format!("{} {}", number(t.default), t.unit) };
        writeln!(out, "| {} | {} | {} | {} |", code(&format!("~{}", t.name)), t.nodes, default, cell(t.what)).unwrap();
    }
    out
}

/// The nodes' own options: name, node, default, what.
fn node_options() -> String {
    let mut out = String::from("| param | node | default | what |\n|---|---|---|---|\n");
    for o in options::OPTIONS {
        writeln!(out, "| {} | {} | {} | {} |", code(&format!("~{}", o.name)), o.nodes.label(), cell(&o.default.show()), cell(o.what))
            .unwrap();
    }
    out
}

/// dynamic_reconfigure parameters: name, type, range or choices, what.
fn params(specs: &[ParamSpec]) -> String {
    let mut out = String::from("| parameter | type | range or choices | what |\n|---|---|---|---|\n");
    for s in specs {
        let range = match (s.kind, &s.min, &s.max) {
            (ParamType::Double, ParamValue::Double(lo), ParamValue::Double(hi)) => format!("{} – {}", number(*lo), number(*hi)),
            (ParamType::Int, ParamValue::Int(lo), ParamValue::Int(hi)) => format!("{lo} – {hi}"),
            (ParamType::Str, _, _) => s.choices.iter().map(|c| code(&c.name)).collect::<Vec<_>>().join(", "),
            _ => String::new(),
        };
        // The per-joint rows stand for one row per joint of the model.
        let what = if s.name.contains(ANY_JOINT) {
            s.description.replace(&format!("joint {ANY_JOINT}"), "per joint").replace(" entry 1", " entry of that joint")
        } else {
            s.description.clone()
        };
        writeln!(out, "| {} | {} | {} | {} |", code(&s.name), s.kind.as_str(), cell(&range), cell(&what)).unwrap();
    }
    out
}

/// The files that may hold generated blocks.
fn doc_files(root: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = ["README.md", "ARCHITECTURE.md"].iter().map(|f| root.join(f)).filter(|p| p.exists()).collect();
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .expect("docs/")
        .map(|e| e.expect("docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

/// A generated block: the table's name and the byte range of its body (the
/// lines between the two markers).
#[derive(Debug)]
struct Block {
    name: String,
    body: std::ops::Range<usize>,
}

fn blocks(text: &str, file: &str) -> Result<Vec<Block>, String> {
    // A marker is a line of its own (prose may quote one inline).
    let mut out = Vec::new();
    let mut open: Option<(String, usize)> = None;
    let mut at = 0;
    for line in text.split_inclusive('\n') {
        let next = at + line.len();
        let bare = line.trim_end();
        if let Some(rest) = bare.strip_prefix(BEGIN) {
            let name = rest.strip_suffix("-->").map(str::trim).ok_or_else(|| format!("{file}: `{bare}` is not `{BEGIN}NAME -->`"))?;
            if let Some((outer, _)) = &open {
                return Err(format!("{file}: `{outer}` is not closed before `{name}` begins"));
            }
            open = Some((name.to_string(), next));
        } else if bare == END {
            let (name, start) = open.take().ok_or_else(|| format!("{file}: `{END}` with no block open (byte {at})"))?;
            out.push(Block { name, body: start..at });
        }
        at = next;
    }
    match open {
        Some((name, _)) => Err(format!("{file}: `{name}` has no `{END}`")),
        None => Ok(out),
    }
}

#[test]
fn the_docs_tables_are_the_codes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let bless = std::env::var("TSC_BLESS").is_ok_and(|v| v == "1");
    let mut problems = Vec::new();
    let mut seen: Vec<(String, String)> = Vec::new();
    for path in doc_files(root) {
        let file = path.strip_prefix(root).unwrap_or(&path).display().to_string();
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{file}: {e}"));
        let found = match blocks(&text, &file) {
            Ok(b) => b,
            Err(e) => {
                problems.push(e);
                continue;
            }
        };
        let mut blessed = String::new();
        let mut copied = 0;
        for b in &found {
            seen.push((b.name.clone(), file.clone()));
            if !TABLES.contains(&b.name.as_str()) {
                problems.push(format!("{file}: no table `{}` (known: {})", b.name, TABLES.join(", ")));
                continue;
            }
            let want = render(&b.name);
            if bless {
                blessed.push_str(&text[copied..b.body.start]);
                blessed.push_str(&want);
                copied = b.body.end;
            } else if text[b.body.clone()] != want {
                problems.push(format!(
                    "{file}: the table `{}` differs from the code's; `TSC_BLESS=1 cargo test --test integration docs_tables` rewrites it. The code's:\n{want}",
                    b.name
                ));
            }
        }
        if bless && !found.is_empty() {
            blessed.push_str(&text[copied..]);
            if blessed != text {
                std::fs::write(&path, blessed).unwrap_or_else(|e| panic!("{file}: {e}"));
            }
        }
    }
    for name in TABLES {
        let places: Vec<&str> = seen.iter().filter(|(n, _)| n == name).map(|(_, f)| f.as_str()).collect();
        if places.len() != 1 {
            problems.push(format!("the table `{name}` is in the docs {} times ({places:?}); it belongs in one place", places.len()));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n\n"));
}

#[test]
fn a_block_is_found_with_its_body_and_a_broken_one_is_named() {
    let text = "a\n<!-- generated: settings -->\n| x |\n<!-- end generated -->\nb\n";
    let found = blocks(text, "t.md").unwrap();
    assert_eq!(found.len(), 1);
    assert_eq!((found[0].name.as_str(), &text[found[0].body.clone()]), ("settings", "| x |\n"));
    let open = blocks("<!-- generated: settings -->\n| x |\n", "t.md").unwrap_err();
    assert!(open.contains("`settings` has no"), "{open}");
    let nested = blocks("<!-- generated: a -->\n<!-- generated: b -->\n<!-- end generated -->\n", "t.md").unwrap_err();
    assert!(nested.contains("`a` is not closed"), "{nested}");
    let quoted = blocks("the markers `<!-- generated: NAME -->` and `<!-- end generated -->` are lines\n", "t.md").unwrap();
    assert!(quoted.is_empty());
}

#[test]
fn every_table_renders_a_header_and_a_row_per_entry() {
    assert_eq!(render("exercises").lines().count(), 2 + PRESETS.len());
    assert_eq!(render("settings").lines().count(), 2 + SETTINGS.len());
    // 2 enums, 4 gains × 3 axes, 4 joint gains for the one joint, rho, 3 switches, the rate limit.
    assert_eq!(render("controller_params").lines().count(), 2 + 2 + 12 + 4 + 1 + 3 + 1);
    // The force (on, magnitude, 3 directions), then the 9 imperfections.
    assert_eq!(render("sim_params").lines().count(), 2 + 5 + 9);
    assert_eq!(render("node_options").lines().count(), 2 + options::OPTIONS.len());
    assert!(render("controller_params").contains("| `kq_<joint>` | double | 0 – 1e4 |"), "{}", render("controller_params"));
    assert!(!render("controller_params").contains("joint <joint>"), "{}", render("controller_params"));
    assert_eq!(cell("a|b <c> `<d>`"), "a\\|b &lt;c> `<d>`");
    assert_eq!(number(1e5), "1e5");
    assert_eq!(number(500.0), "500");
    assert_eq!(number(-1.0), "-1");
}
