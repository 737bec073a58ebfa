//! The study file (TOML), as written, and where each of its keys is (for errors naming
//! file:line).

use super::design::Kind;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A study file.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// A built-in scenario, or a scenario file (relative to the study file).
    pub scenario: String,
    /// Simulated time (s), like `--duration`.
    pub duration: Option<f64>,
    /// `grid` (the default), `lhs`, `sobol` or `random`.
    pub design: Option<Kind>,
    /// Design points of a sampled design.
    pub runs: Option<u64>,
    pub seed: Option<u64>,
    /// Repeats of each design point (see [`super::design`]).
    pub replicates: Option<u64>,
    /// Fixed overrides of scenario keys.
    pub set: Option<toml::Table>,
    /// The factors, by scenario key.
    pub factors: Option<BTreeMap<String, FactorSpec>>,
    /// The result columns to write (default: all but `wall_time_s`).
    pub metrics: Option<Vec<String>>,
    pub keep_trajectories: Option<KeepSpec>,
}

/// One factor as written: exactly one of the ways to choose values.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FactorSpec {
    pub uniform: Option<[f64; 2]>,
    pub log_uniform: Option<[f64; 2]>,
    /// `[mean, sd]`.
    pub normal: Option<[f64; 2]>,
    /// Truncation of a normal factor.
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub values: Option<Vec<f64>>,
    /// `[start, stop, count]`.
    pub linspace: Option<(f64, f64, u64)>,
}

/// `keep_trajectories`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
pub enum KeepSpec {
    /// The first N runs.
    First(u64),
    /// The runs whose row satisfies the predicate.
    Where(String),
}

/// The 1-based line of byte `offset`.
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The line of `key` at the top level (`section = None`) or in table `section`, and the
/// keys of that table in document order.
pub fn key_line(text: &str, section: Option<&str>, key: &str) -> Option<usize> {
    let document = toml::de::DeTable::parse(text).ok()?;
    let mut table = document.get_ref();
    if let Some(section) = section {
        let (_, v) = table.iter().find(|(k, _)| k.get_ref() == section)?;
        match v.get_ref() {
            toml::de::DeValue::Table(inner) => table = inner,
            _ => return Some(line_of_offset(text, v.span().start)),
        }
    }
    let (k, _) = table.iter().find(|(k, _)| k.get_ref() == key)?;
    Some(line_of_offset(text, k.span().start))
}

/// The keys of table `section` in the order they are written.
pub fn keys_in_order(text: &str, section: &str) -> Vec<String> {
    let Ok(document) = toml::de::DeTable::parse(text) else {
        return Vec::new();
    };
    let Some((_, v)) = document
        .get_ref()
        .iter()
        .find(|(k, _)| k.get_ref() == section)
    else {
        return Vec::new();
    };
    let toml::de::DeValue::Table(table) = v.get_ref() else {
        return Vec::new();
    };
    let mut keys: Vec<(usize, String)> = table
        .iter()
        .map(|(k, _)| (k.span().start, k.get_ref().to_string()))
        .collect();
    keys.sort();
    keys.into_iter().map(|(_, k)| k).collect()
}
