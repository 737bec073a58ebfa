//! Reading a scenario: the file, then the command line's overrides, with every error naming
//! the key and where it came from (file and line, or the command-line option).

use super::file::ScenarioFile;
use std::fmt;

/// Where a scenario value came from, for error messages.
#[derive(Debug, Clone, PartialEq)]
pub enum Origin {
    /// A line of a scenario file.
    File { file: String, line: Option<usize> },
    /// A command-line option (`--set rover.m_payload=8`, `--duration 5`).
    Option(String),
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::File {
                file,
                line: Some(line),
            } => write!(f, "{file}:{line}"),
            Origin::File { file, line: None } => write!(f, "{file}"),
            Origin::Option(option) => write!(f, "option `{option}`"),
        }
    }
}

/// A bad scenario: what is wrong, with which key, and where it was written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{origin}: {}{message}", key.as_deref().map(|k| format!("`{k}`: ")).unwrap_or_default())]
pub struct ScenarioError {
    pub origin: Origin,
    /// The dotted key (`rover.m_payload`), when the error is about one.
    pub key: Option<String>,
    pub message: String,
}

/// One command-line override of a scenario key.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The dotted key, `rover.m_payload`.
    pub key: String,
    /// The value as TOML text (`8`, `[1, 2, 3]`, `"rk4"`; a bare word is taken as a string).
    pub value: String,
    /// The option as the user wrote it, for messages.
    pub option: String,
}

impl Override {
    /// Parses `KEY=VALUE` as given to `--set`.
    pub fn parse_set(text: &str) -> Result<Override, ScenarioError> {
        let option = format!("--set {text}");
        match text.split_once('=') {
            Some((key, value)) if !key.trim().is_empty() => Ok(Override {
                key: key.trim().to_owned(),
                value: value.trim().to_owned(),
                option,
            }),
            _ => Err(ScenarioError {
                origin: Origin::Option(option),
                key: None,
                message: "expected KEY=VALUE, e.g. `--set rover.m_payload=8`".into(),
            }),
        }
    }
}

/// The merged scenario and where each key came from.
#[derive(Debug, Clone)]
pub struct Sources {
    file: String,
    text: String,
    overrides: Vec<Override>,
}

impl Sources {
    /// Where `key` (dotted) was last set: the last override of it, else its line in the file.
    pub fn origin(&self, key: &str) -> Origin {
        if let Some(o) = self
            .overrides
            .iter()
            .rev()
            .find(|o| o.key == key || key.starts_with(&format!("{}.", o.key)))
        {
            return Origin::Option(o.option.clone());
        }
        Origin::File {
            file: self.file.clone(),
            line: line_of_key(&self.text, key),
        }
    }

    /// An error about `key`.
    pub fn error(&self, key: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError {
            origin: self.origin(key),
            key: Some(key.to_owned()),
            message: message.into(),
        }
    }

    /// The file name the scenario was read from.
    pub fn file(&self) -> &str {
        &self.file
    }
}

/// Parses a scenario file's text and applies the overrides in order.
pub fn parse(
    file: &str,
    text: &str,
    overrides: &[Override],
) -> Result<(ScenarioFile, Sources), ScenarioError> {
    let mut scenario: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError {
        origin: Origin::File {
            file: file.to_owned(),
            line: e.span().map(|s| line_of_offset(text, s.start)),
        },
        key: None,
        message: e.message().to_owned(),
    })?;
    for o in overrides {
        scenario.merge(parse_override(o)?);
    }
    let sources = Sources {
        file: file.to_owned(),
        text: text.to_owned(),
        overrides: overrides.to_vec(),
    };
    check_finite(&scenario, &sources)?;
    Ok((scenario, sources))
}

/// Turns `a.b.c = value` into a scenario holding just that key.
fn parse_override(o: &Override) -> Result<ScenarioFile, ScenarioError> {
    let error = |message: String| ScenarioError {
        origin: Origin::Option(o.option.clone()),
        key: Some(o.key.clone()),
        message,
    };
    let value: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {}", o.value)) {
        Ok(mut t) => t.remove("v").expect("the table was parsed from `v = …`"),
        // A bare word such as `rk4` or `my.surf:Hill` is a string.
        Err(_) => toml::Value::String(o.value.clone()),
    };
    let mut parts: Vec<&str> = o.key.split('.').collect();
    let last = parts.pop().expect("split yields at least one part");
    let mut table = toml::Table::new();
    table.insert(last.to_owned(), value);
    for part in parts.into_iter().rev() {
        let mut outer = toml::Table::new();
        outer.insert(part.to_owned(), toml::Value::Table(table));
        table = outer;
    }
    let text = toml::to_string(&table).map_err(|e| error(e.to_string()))?;
    toml::from_str(&text).map_err(|e| error(e.message().to_owned()))
}

/// Rejects NaN and infinite numbers anywhere (TOML can write `nan` and `inf`).
fn check_finite(scenario: &ScenarioFile, sources: &Sources) -> Result<(), ScenarioError> {
    fn walk(value: &serde_json::Value, path: &mut Vec<String>, bad: &mut Option<String>) {
        match value {
            serde_json::Value::Null if bad.is_none() && !path.is_empty() => {
                // serde_json writes non-finite floats as null; absent keys are skipped below.
                *bad = Some(path.join("."));
            }
            serde_json::Value::Object(map) => {
                for (k, v) in map {
                    path.push(k.clone());
                    walk(v, path, bad);
                    path.pop();
                }
            }
            serde_json::Value::Array(items) => {
                for v in items {
                    walk(v, path, bad);
                }
            }
            _ => {}
        }
    }
    let value = serde_json::to_value(scenario).expect("a scenario always serialises to JSON");
    let mut bad = None;
    walk(&value, &mut Vec::new(), &mut bad);
    match bad {
        Some(key) => Err(sources.error(&key, "must be a finite number")),
        None => Ok(()),
    }
}

/// The 1-based line of byte `offset` in `text`.
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The line where the dotted `key` is written in `text`, if it is.
fn line_of_key(text: &str, key: &str) -> Option<usize> {
    let document = toml::de::DeTable::parse(text).ok()?;
    let mut table = document.get_ref();
    let mut parts = key.split('.').peekable();
    while let Some(part) = parts.next() {
        let (k, v) = table.iter().find(|(k, _)| k.get_ref() == part)?;
        if parts.peek().is_none() {
            return Some(line_of_offset(text, k.span().start));
        }
        match v.get_ref() {
            toml::de::DeValue::Table(inner) => table = inner,
            _ => return Some(line_of_offset(text, v.span().start)),
        }
    }
    None
}
