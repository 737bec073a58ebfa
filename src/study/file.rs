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
