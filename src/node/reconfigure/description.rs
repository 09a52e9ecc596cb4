//! A dynamic_reconfigure parameter as its ParamDescription describes it
//! ([`ParamSpec`]: type, range, default, description, enum choices, and
//! the `edit_method` text the Python client evaluates), and a value
//! ([`ParamValue`]).

/// The name of the one group every parameter is in (dynamic_reconfigure's
/// root group: id 0, parent 0).
pub const ROOT_GROUP: &str = "Default";

/// A parameter's type, as dynamic_reconfigure names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamType {
    /// `bool`
    Bool,
    /// `int` (32 bits)
    Int,
    /// `double`
    Double,
    /// `str`
    Str,
}

impl ParamType {
    /// The type's name in a ParamDescription (the Python client casts by it).
    pub fn as_str(self) -> &'static str {
        match self {
            ParamType::Bool => "bool",
            ParamType::Int => "int",
            ParamType::Double => "double",
            ParamType::Str => "str",
        }
    }
}

/// A value of a parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// A bool.
    Bool(bool),
    /// An int.
    Int(i32),
    /// A double.
    Double(f64),
    /// A string.
    Str(String),
}

impl ParamValue {
    /// The value's type.
    pub fn kind(&self) -> ParamType {
        match self {
            ParamValue::Bool(_) => ParamType::Bool,
            ParamValue::Int(_) => ParamType::Int,
            ParamValue::Double(_) => ParamType::Double,
            ParamValue::Str(_) => ParamType::Str,
        }
    }

    pub(super) fn as_f64(&self) -> Option<f64> {
        match self {
            ParamValue::Double(x) => Some(*x),
            ParamValue::Int(i) => Some(f64::from(*i)),
            _ => None,
        }
    }
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamValue::Bool(b) => write!(f, "{b}"),
            ParamValue::Int(i) => write!(f, "{i}"),
            ParamValue::Double(x) => write!(f, "{x}"),
            ParamValue::Str(s) => write!(f, "{s}"),
        }
    }
}

/// One choice of an enum parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct EnumChoice {
    /// The name (also the value: every enum here is a string).
    pub name: String,
    /// What it means.
    pub description: String,
}

/// A dynamic_reconfigure parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    /// Its name.
    pub name: String,
    /// Its type.
    pub kind: ParamType,
    /// What it is, with its unit.
    pub description: String,
    /// Smallest value (strings: empty).
    pub min: ParamValue,
    /// Largest value (strings: empty).
    pub max: ParamValue,
    /// The default: the preset's value.
    pub default: ParamValue,
    /// The choices of an enum (empty for other parameters). The value may
    /// still be any text the setting takes (a list of torque limits, a
    /// preset YAML file).
    pub choices: Vec<EnumChoice>,
}

/// A Python string literal of `s`.
fn py_str(s: &str) -> String {
    let mut out = String::from("'");
    for c in s.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '\'' => out.push_str("\\'"),
            '\n' => out.push_str("\\n"),
            c => out.push(c),
        }
    }
    out.push('\'');
    out
}

impl ParamSpec {
    pub(super) fn double(name: String, description: String, min: f64, max: f64, default: f64) -> Self {
        // The range always holds the default (a preset's own large gain).
        let max = if default > max { default } else { max };
        Self {
            name,
            kind: ParamType::Double,
            description,
            min: ParamValue::Double(min),
            max: ParamValue::Double(max),
            default: ParamValue::Double(default),
            choices: Vec::new(),
        }
    }

    pub(super) fn text(name: &str, description: &str, default: String, choices: Vec<EnumChoice>) -> Self {
        Self {
            name: name.to_string(),
            kind: ParamType::Str,
            description: description.to_string(),
            min: ParamValue::Str(String::new()),
            max: ParamValue::Str(String::new()),
            default: ParamValue::Str(default),
            choices,
        }
    }

    /// The ParamDescription's `edit_method`: empty for a plain parameter;
    /// for an enum the Python dict literal dynamic_reconfigure's generator
    /// writes (`{'enum': [{'name': …, 'type': 'str', 'value': …, …}],
    /// 'enum_description': …}`), which the Python client `eval`s to map a
    /// name to its value.
    pub fn edit_method(&self) -> String {
        if self.choices.is_empty() {
            return String::new();
        }
        let consts: Vec<String> = self
            .choices
            .iter()
            .map(|c| {
                format!(
                    "{{'name': {n}, 'type': 'str', 'value': {n}, 'srcline': 0, 'srcfile': '', 'cconsttype': 'const char * const', 'description': {d}, 'ctype': 'std::string'}}",
                    n = py_str(&c.name),
                    d = py_str(&c.description)
                )
            })
            .collect();
        format!("{{'enum': [{}], 'enum_description': {}}}", consts.join(", "), py_str(&self.description))
    }

    /// Whether `value` may be set: its type is this parameter's, a number
    /// is finite and within [min, max]. The error names the parameter.
    pub fn check(&self, value: &ParamValue) -> std::result::Result<(), String> {
        if value.kind() != self.kind {
            return Err(format!(
                "`{}` = `{value}` refused: it is a {}, `{}` takes a {}",
                self.name,
                value.kind().as_str(),
                self.name,
                self.kind.as_str()
            ));
        }
        if let (Some(x), Some(lo), Some(hi)) = (value.as_f64(), self.min.as_f64(), self.max.as_f64()) {
            if !x.is_finite() || x < lo || x > hi {
                return Err(format!("`{}` = {x} refused: out of range [{lo}, {hi}]", self.name));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_python_string_literal_escapes_quotes_backslashes_and_newlines() {
        assert_eq!(py_str("it's a\\b"), "'it\\'s a\\\\b'");
        assert_eq!(py_str("a\nb"), "'a\\nb'");
    }
}
