//! Settings as text: the parsers every layer's `NAME=VALUE` settings share
//! (the runner's `--set`, preset YAML values, the nodes' parameters). Each
//! error names the setting and the entry that is wrong.

use crate::error::{Error, Result};

/// Parses a comma-separated vector such as `0,-1,1,0.5,0,0.5`; the error
/// names `what` and the entry that is not a finite number.
pub fn parse_vector(what: &str, text: &str) -> Result<Vec<f64>> {
    vector_entries(text).map_err(|e| Error::InvalidInput(format!("{what}: {e}")))
}

/// The entries of a comma-separated vector, or which entry is not a finite
/// number (a parser for clap's `value_parser`).
pub fn vector_entries(text: &str) -> std::result::Result<Vec<f64>, String> {
    text.split(',')
        .map(|s| s.trim())
        .enumerate()
        .map(|(k, s)| {
            s.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| format!("entry {} `{s}` is not a finite number", k + 1))
        })
        .collect()
}

/// `true`/`false` (also `True`/`False`, `1`/`0`), naming the setting on
/// error.
pub fn parse_bool(name: &str, value: &str) -> Result<bool> {
    match value.trim() {
        "true" | "True" | "1" => Ok(true),
        "false" | "False" | "0" => Ok(false),
        v => Err(Error::Config(format!("`{name}` takes true or false, got `{v}`"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_vector_names_the_entry_that_is_not_a_number() {
        assert_eq!(parse_vector("--q", " 1, -2.5 ,3e-1").unwrap(), vec![1.0, -2.5, 0.3]);
        let e = parse_vector("--q", "1,nan").unwrap_err().to_string();
        assert!(e.contains("--q: entry 2 `nan` is not a finite number"), "{e}");
    }

    #[test]
    fn parse_bool_takes_true_false_one_zero_and_names_the_setting_otherwise() {
        for (text, b) in [("true", true), (" True", true), ("1", true), ("false", false), ("False ", false), ("0", false)] {
            assert_eq!(parse_bool("x", text).unwrap(), b, "{text}");
        }
        let e = parse_bool("force_on", "yes").unwrap_err().to_string();
        assert!(e.contains("`force_on` takes true or false, got `yes`"), "{e}");
    }
}
