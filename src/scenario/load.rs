//! Reading a scenario: the file, then the command line's overrides, with every error naming
//! the key and where it came from (file and line, or the command-line option).

use super::file::ScenarioFile;
use super::keys::{self, KeyPath};
use crate::toml_lines::{key_at_line, line_of_offset, line_of_path};
use serde::Deserialize;
use std::fmt;
use std::sync::Arc;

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

/// One override of a scenario key: from `--set`, a named option, or a study's factor.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The key, `rover.m_payload`, `initial.omega_s[1]` or a derived key such as
    /// `environment.wind_speed` (see [`super::keys`]).
    pub key: String,
    /// The value, already parsed.
    pub value: toml::Value,
    /// Where it was given, for messages.
    pub origin: Origin,
}

impl Override {
    /// Parses `KEY=VALUE` as given to `--set`: the value is TOML (`8`, `[1, 2, 3]`, `"rk4"`;
    /// a bare word is taken as a string).
    pub fn parse_set(text: &str) -> Result<Override, ScenarioError> {
        let option = format!("--set {text}");
        if text.chars().any(char::is_control) {
            return Err(ScenarioError {
                origin: Origin::Option(option.escape_debug().to_string()),
                key: text
                    .split_once('=')
                    .map(|(k, _)| k.trim().escape_debug().to_string()),
                message: "a `--set` is one KEY=VALUE on one line: it holds a newline or another \
                          control character"
                    .into(),
            });
        }
        match text.split_once('=') {
            Some((key, value)) if !key.trim().is_empty() => Ok(Override {
                key: key.trim().to_owned(),
                value: parse_value(value.trim()),
                origin: Origin::Option(option),
            }),
            _ => Err(ScenarioError {
                origin: Origin::Option(option),
                key: None,
                message: "expected KEY=VALUE, e.g. `--set rover.m_payload=8`".into(),
            }),
        }
    }

    /// An error about this override's key, where it was given.
    pub fn error(&self, message: String) -> ScenarioError {
        ScenarioError {
            origin: self.origin.clone(),
            key: Some(self.key.clone()),
            message,
        }
    }

    /// A number for `key` (integral values become TOML integers, see [`super::keys::number`]).
    pub fn number(key: &str, value: f64, origin: Origin) -> Override {
        Override {
            key: key.to_owned(),
            value: keys::number(value),
            origin,
        }
    }
}

/// A value as written on the command line: TOML, else a bare string. (It is one line with no
/// control character, see [`Override::parse_set`], so it can hold no other key.)
fn parse_value(text: &str) -> toml::Value {
    match toml::from_str::<toml::Table>(&format!("v = {text}")) {
        Ok(mut t) if t.len() == 1 => t.remove("v").expect("the table was parsed from `v = …`"),
        // `a = 1 b = 2` and the like: not one value; left to fail as the string it is.
        Ok(_) => toml::Value::String(text.to_owned()),
        // A bare word such as `rk4` or `my.surf:Hill` is a string.
        Err(_) => toml::Value::String(text.to_owned()),
    }
}

/// The merged scenario and where each key came from.
#[derive(Debug, Clone)]
pub struct Sources {
    file: Arc<str>,
    text: Arc<str>,
    overrides: Vec<Override>,
}

impl Sources {
    /// Where `key` (dotted) was last set: the last override of it, else its line in the file.
    pub fn origin(&self, key: &str) -> Origin {
        if let Some(o) = self.overrides.iter().rev().find(|o| {
            o.key == key
                || key.starts_with(&format!("{}.", o.key))
                || o.key.starts_with(&format!("{key}["))
                || (key == keys::WIND
                    && (o.key == keys::WIND_SPEED || o.key == keys::WIND_DIRECTION))
        }) {
            return o.origin.clone();
        }
        Origin::File {
            file: self.file.to_string(),
            line: line_of_path(&self.text, key.split('.')),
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

/// A scenario file read and checked once, to which overrides are applied many times (a study
/// applies each run's factor values to the same template).
#[derive(Debug, Clone)]
pub struct Template {
    file: Arc<str>,
    text: Arc<str>,
    table: toml::Table,
}

impl Template {
    /// Parses and checks a scenario file's text.
    pub fn parse(file: &str, text: &str) -> Result<Template, ScenarioError> {
        let file_error =
            |line: Option<usize>, key: Option<String>, message: String| ScenarioError {
                origin: Origin::File {
                    file: file.to_owned(),
                    line,
                },
                key,
                message,
            };
        // The typed parse first: its errors carry the span of the offending key or value.
        // Where they do not name the key (a vector of the wrong length), the key that fails
        // on its own is found and named, with its line.
        toml::from_str::<ScenarioFile>(text).map_err(|e| {
            let culprit = toml::from_str::<toml::Table>(text)
                .ok()
                .and_then(|table| failing_key(&table, ""));
            match culprit {
                Some((key, message)) => {
                    file_error(line_of_path(text, key.split('.')), Some(key), message)
                }
                None => {
                    let line = e.span().map(|s| line_of_offset(text, s.start));
                    let key = line.and_then(|l| key_at_line(text, l));
                    file_error(line, key, plain(e.message()))
                }
            }
        })?;
        let mut table: toml::Table = toml::from_str(text).map_err(|e| {
            file_error(
                e.span().map(|s| line_of_offset(text, s.start)),
                None,
                plain(e.message()),
            )
        })?;
        if let Some((derived, wind)) = keys::wind_conflict(&keys::keys_set_in(&table)) {
            return Err(file_error(
                line_of_path(text, derived.split('.')),
                Some(derived.clone()),
                format!("give either `{derived}` (with the other derived wind key) or `{wind}`, not both"),
            ));
        }
        // `surface = "crater"` is short for `[surface] source = "crater"`; the table form
        // lets `surface.params.NAME` overrides in.
        if let Some(toml::Value::String(source)) = table.get("surface").cloned() {
            let mut surface = toml::Table::new();
            surface.insert("source".into(), toml::Value::String(source));
            table.insert("surface".into(), toml::Value::Table(surface));
        }
        Ok(Template {
            file: file.into(),
            text: text.into(),
            table,
        })
    }

    /// The file name.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The scenario's content, without where it was read from.
    pub fn table(&self) -> &toml::Table {
        &self.table
    }

    /// The scenario with `overrides` applied in order.
    pub fn apply(&self, overrides: &[Override]) -> Result<(ScenarioFile, Sources), ScenarioError> {
        let (table, paths) = self.merged(overrides)?;
        let sources = self.sources(overrides);
        let scenario = self.typed(&table, &paths, &sources)?;
        Ok((scenario, sources))
    }

    /// Where the keys of the scenario with `overrides` came from.
    pub(super) fn sources(&self, overrides: &[Override]) -> Sources {
        Sources {
            file: self.file.clone(),
            text: self.text.clone(),
            overrides: overrides.to_vec(),
        }
    }

    /// The table with `overrides` applied in order, and their parsed keys: each whole-key
    /// override checked on its own, the derived wind keys against `environment.wind`.
    pub(super) fn merged(
        &self,
        overrides: &[Override],
    ) -> Result<(toml::Table, Vec<KeyPath>), ScenarioError> {
        let mut table = self.table.clone();
        let mut paths = Vec::with_capacity(overrides.len());
        for o in overrides {
            let path = KeyPath::parse(&o.key).map_err(|m| o.error(m))?;
            if path.index.is_none() {
                check_alone(&path, &o.value).map_err(|m| o.error(m))?;
            } else if o.value.as_float().is_none() && o.value.as_integer().is_none() {
                return Err(o.error("a vector component must be a number".into()));
            }
            paths.push(path);
        }
        if let Some((derived, wind)) = keys::wind_conflict(&paths) {
            let o = overrides
                .iter()
                .find(|o| o.key == derived)
                .expect("the conflict names a key given here");
            return Err(o.error(format!("give either `{derived}` or `{wind}`, not both")));
        }
        for (o, path) in overrides.iter().zip(&paths) {
            keys::prepare_wind_override(&mut table, path).map_err(|m| o.error(m))?;
            keys::set(&mut table, path, o.value.clone()).map_err(|m| o.error(m))?;
        }
        Ok((table, paths))
    }

    /// The typed scenario of a merged table (`paths`: the overrides' keys), every number
    /// finite and every vector of its length.
    pub(super) fn typed(
        &self,
        table: &toml::Table,
        paths: &[KeyPath],
        sources: &Sources,
    ) -> Result<ScenarioFile, ScenarioError> {
        let scenario =
            ScenarioFile::deserialize(toml::Value::Table(table.clone())).map_err(|e| {
                // Only a component can get here (whole keys were checked alone): name the last.
                let key = paths
                    .iter()
                    .rev()
                    .find(|p| p.index.is_some())
                    .map(|p| p.base());
                // Else a key of the file itself: the one that fails on its own (a vector of the
                // wrong length, which the text parser lets through).
                match (&key, failing_key(table, "")) {
                    (Some(k), _) => sources.error(k, plain(e.message())),
                    (None, Some((k, message))) => sources.error(&k, message),
                    (None, None) => ScenarioError {
                        origin: Origin::File {
                            file: self.file.to_string(),
                            line: None,
                        },
                        key: None,
                        message: plain(e.message()),
                    },
                }
            })?;
        check_finite(&scenario, sources)?;
        check_lengths(table, &scenario, sources)?;
        Ok(scenario)
    }
}

/// Rejects vectors of the wrong length (serde fills a `[f64; 3]` from the first three items
/// of a longer array and drops the rest): every array of the merged table must have the
/// length it has in the typed scenario, read back.
fn check_lengths(
    table: &toml::Table,
    scenario: &ScenarioFile,
    sources: &Sources,
) -> Result<(), ScenarioError> {
    fn walk(
        given: &toml::Value,
        typed: Option<&toml::Value>,
        key: &str,
        sources: &Sources,
    ) -> Result<(), ScenarioError> {
        match (given, typed) {
            (toml::Value::Table(given), Some(toml::Value::Table(typed))) => {
                for (k, v) in given {
                    let key = if key.is_empty() {
                        k.clone()
                    } else {
                        format!("{key}.{k}")
                    };
                    walk(v, typed.get(k), &key, sources)?;
                }
                Ok(())
            }
            (toml::Value::Array(given), Some(toml::Value::Array(typed))) => {
                if given.len() != typed.len() {
                    let what = if typed.iter().all(toml::Value::is_array) {
                        "rows"
                    } else {
                        "numbers"
                    };
                    return Err(sources.error(
                        key,
                        format!("expected {} {what}, got {}", typed.len(), given.len()),
                    ));
                }
                for (g, t) in given.iter().zip(typed) {
                    walk(g, Some(t), key, sources)?;
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }
    let typed =
        toml::Value::try_from(scenario).expect("a scenario always serialises to TOML values");
    walk(
        &toml::Value::Table(table.clone()),
        Some(&typed),
        "",
        sources,
    )
}

/// Parses a scenario file's text and applies the overrides in order.
#[cfg(test)]
pub fn parse(
    file: &str,
    text: &str,
    overrides: &[Override],
) -> Result<(ScenarioFile, Sources), ScenarioError> {
    Template::parse(file, text)?.apply(overrides)
}

/// Checks a whole-key override on its own: a scenario holding just `key = value` must be
/// valid (the key exists, the value has its type; a vector, its length).
pub(super) fn check_alone(key: &KeyPath, value: &toml::Value) -> Result<(), String> {
    let alone = |value: &toml::Value| {
        let mut table = toml::Table::new();
        keys::set(&mut table, key, value.clone())?;
        ScenarioFile::deserialize(toml::Value::Table(table))
            .map(|_| ())
            .map_err(|e| plain(e.message()))
    };
    let message = match alone(value) {
        Ok(()) => return Ok(()),
        Err(message) => message,
    };
    // A vector of the wrong length: find the length that would do.
    if let toml::Value::Array(items) = value {
        for n in (1..=4).chain(std::iter::once(9)) {
            if n != items.len()
                && alone(&toml::Value::Array(vec![toml::Value::Float(0.0); n])).is_ok()
            {
                return Err(format!("expected {n} numbers, got {}", items.len()));
            }
        }
        if let Some(toml::Value::Array(_)) = items.first() {
            let row = toml::Value::Array(vec![toml::Value::Float(0.0); 3]);
            let rows = toml::Value::Array(vec![row; 3]);
            if alone(&rows).is_ok() {
                return Err(format!(
                    "expected 3 rows of 3 numbers (or a diagonal of 3), got {} rows of {}",
                    items.len(),
                    items
                        .first()
                        .and_then(toml::Value::as_array)
                        .map_or(0, |r| r.len())
                ));
            }
        }
    }
    Err(message)
}

/// The first dotted key of `table` whose value is not valid on its own, with why.
fn failing_key(table: &toml::Table, prefix: &str) -> Option<(String, String)> {
    for (k, v) in table {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        let found = match v {
            toml::Value::Table(inner) if key != "surface.params" => failing_key(inner, &key),
            _ => KeyPath::parse(&key)
                .ok()
                .and_then(|path| check_alone(&path, v).err())
                .map(|message| (key, message)),
        };
        if found.is_some() {
            return found;
        }
    }
    None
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

/// The leading identifier of `text` and the rest.
fn token(text: &str) -> (&str, &str) {
    let end = text
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(text.len());
    text.split_at(end)
}

/// serde's wording in terms a scenario's author writes: a number, a whole number, a table,
/// not `f64`, `u64` or a Rust struct's name; a value too large for a number says so rather
/// than being called a string; an empty value says it is missing.
pub fn plain(message: &str) -> String {
    if let Some((text, expected)) = message
        .strip_prefix("invalid type: string \"")
        .and_then(|rest| rest.split_once("\", expected "))
    {
        let numeric = matches!(expected, "f64" | "u64" | "usize" | "i64");
        if numeric && text.trim().is_empty() {
            return "no value given: expected a number".into();
        }
        if numeric && text.parse::<f64>().is_ok_and(f64::is_infinite) {
            return format!("`{text}` is too large for a number (the largest is about 1.8e308)");
        }
    }
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(at) = rest.find("expected ") {
        let (head, tail) = rest.split_at(at + "expected ".len());
        out.push_str(head);
        let (word, after) = token(tail);
        rest = match word {
            "f64" | "f32" => {
                out.push_str("a number");
                after
            }
            "u64" | "usize" | "u32" | "i64" => {
                out.push_str("a whole number");
                after
            }
            "struct" => {
                out.push_str("a table");
                token(after.trim_start()).1
            }
            _ => {
                out.push_str(word);
                after
            }
        };
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod plain_tests {
    use super::plain;

    #[test]
    fn serde_types_become_what_a_toml_author_writes() {
        assert_eq!(
            plain("invalid type: boolean `true`, expected f64"),
            "invalid type: boolean `true`, expected a number"
        );
        assert_eq!(
            plain("invalid type: integer `1`, expected struct RoverSection"),
            "invalid type: integer `1`, expected a table"
        );
        assert_eq!(
            plain("invalid type: string \"1e400\", expected f64"),
            "`1e400` is too large for a number (the largest is about 1.8e308)"
        );
        assert_eq!(
            plain("invalid type: string \"\", expected f64"),
            "no value given: expected a number"
        );
        assert_eq!(
            plain("invalid type: string \"5\", expected f64"),
            "invalid type: string \"5\", expected a number"
        );
        assert_eq!(
            plain("unknown field `r`, expected one of `radius`"),
            "unknown field `r`, expected one of `radius`"
        );
    }
}
