//! A scenario run many times with a few numeric keys changed (a study's factors): the file and
//! the fixed overrides are merged and checked once, with the first run's values, and each run
//! patches its values into a copy of that typed scenario — no table copied, re-checked or
//! converted per run.
//!
//! A run's values go through serde into a [`ScenarioFile`] holding just the varied keys, which
//! [`ScenarioFile::merge`] lays over the checked scenario: the same typed values as
//! [`Template::apply`] with all overrides gives (a test below checks it key by key), and every
//! key of every section, [`super::control`]'s included, without a list of its own. A varied
//! vector component is set in a copy of its vector (taken once from the checked scenario);
//! the wind is prepared once for the varied keys (derived keys over a file's `wind` vector, or
//! the reverse), as [`keys::prepare_wind_override`] does per override.

use super::file::ScenarioFile;
use super::keys::{self, KeyPath};
use super::load::{check_alone, plain, Override, ScenarioError, Sources, Template};
use serde::Deserialize;

/// A scenario whose last `paths.len()` overrides vary from run to run (module documentation).
#[derive(Debug, Clone)]
pub struct Varied {
    template: Template,
    /// The scenario with every override of the first run, checked.
    file: ScenarioFile,
    /// The varied keys, in the order of the overrides.
    paths: Vec<KeyPath>,
    /// What a run's values are set into: the whole vectors of varied components.
    fragment: toml::Table,
}

impl Template {
    /// Prepares runs of this scenario with `overrides`, whose last `varied` entries change
    /// from run to run (here: the first run's values). Errors name the key as
    /// [`apply`](Self::apply) does: a varied key that does not exist or is not a number is
    /// refused here, before any run.
    pub fn vary(&self, overrides: &[Override], varied: usize) -> Result<Varied, ScenarioError> {
        assert!(
            varied <= overrides.len(),
            "the varied overrides are among the overrides"
        );
        let (table, paths) = self.merged(overrides)?;
        let sources = self.sources(overrides);
        let file = self.typed(&table, &paths, &sources)?;
        let paths = paths[overrides.len() - varied..].to_vec();
        let mut fragment = toml::Table::new();
        for path in paths.iter().filter(|p| p.index.is_some()) {
            let vector = KeyPath {
                parts: path.parts.clone(),
                index: None,
            };
            let value = keys::get(&table, &vector)
                .cloned()
                .expect("a component was set in the merged table, so its vector is there");
            keys::set(&mut fragment, &vector, value).expect("the fragment holds only tables");
        }
        Ok(Varied {
            template: self.clone(),
            file,
            paths,
            fragment,
        })
    }
}

impl Varied {
    /// The scenario of one run: `overrides` as given to [`Template::vary`], with this run's
    /// values in the varied entries (the fixed ones are those given there).
    pub fn apply(&self, overrides: &[Override]) -> Result<(ScenarioFile, Sources), ScenarioError> {
        let varied = &overrides[overrides.len() - self.paths.len()..];
        let sources = self.template.sources(overrides);
        let mut fragment = self.fragment.clone();
        for (o, path) in varied.iter().zip(&self.paths) {
            let number = o
                .value
                .as_float()
                .or(o.value.as_integer().map(|i| i as f64));
            if !number.is_some_and(f64::is_finite) {
                return Err(o.error("must be a finite number".into()));
            }
            keys::set(&mut fragment, path, o.value.clone()).map_err(|m| o.error(m))?;
        }
        let patch = ScenarioFile::deserialize(toml::Value::Table(fragment)).map_err(|e| {
            // The key whose value its type refuses (an integer key given 2.5): each alone.
            varied
                .iter()
                .zip(&self.paths)
                .find_map(|(o, path)| {
                    let alone = match path.index {
                        None => check_alone(path, &o.value).err(),
                        Some(_) => None,
                    };
                    alone.map(|m| o.error(m))
                })
                .unwrap_or_else(|| varied[0].error(plain(e.message())))
        })?;
        let mut file = self.file.clone();
        file.merge(patch);
        Ok((file, sources))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Origin;

    fn over(key: &str, value: f64) -> Override {
        Override::number(key, value, Origin::Option(format!("--set {key}")))
    }

    /// Each run's typed scenario equals the one the full table path gives, for plain keys,
    /// integer keys, components, surface parameters and the derived wind keys (over a file's
    /// wind vector, and the vector over derived keys).
    #[test]
    fn a_patched_run_equals_the_table_path() {
        let crater = crate::scenario::BUILTIN_SCENARIOS[0].text;
        let with_wind = "surface = \"crater\"\n[environment]\nwind = [3.0, 4.0, 0.0]\n\
                         [initial]\nomega_s = [0.0, 7.0, 0.0]\n";
        let with_derived = "surface = \"crater\"\n[environment]\nwind_speed = 5.0\n";
        let cases: [(&str, &[&str]); 4] = [
            (
                crater,
                &[
                    "rover.m_payload",
                    "initial.omega_s[1]",
                    "initial.omega_s[0]",
                    "integrator.max_steps",
                    "surface.params.depth",
                    "environment.air_density",
                ],
            ),
            (
                with_wind,
                &["environment.wind_direction_deg", "initial.omega_s[2]"],
            ),
            (with_wind, &["environment.wind_speed", "duration"]),
            (with_derived, &["environment.wind[1]", "rover.b_p"]),
        ];
        for (text, varied) in cases {
            let template = Template::parse("s.toml", text).unwrap();
            let fixed = [over("rover.m_annulus", 2.0)];
            let run = |k: f64| -> Vec<Override> {
                let mut o = fixed.to_vec();
                o.extend(
                    varied
                        .iter()
                        .enumerate()
                        .map(|(i, key)| over(key, 1000.0 + k * (i + 1) as f64)),
                );
                o
            };
            let prepared = template.vary(&run(0.0), varied.len()).unwrap();
            for k in [0.0, 1.0, 2.5] {
                let (patched, _) = prepared.apply(&run(k)).unwrap();
                let (direct, _) = template.apply(&run(k)).unwrap();
                assert_eq!(patched, direct, "{varied:?} at {k}");
            }
        }
    }

    #[test]
    fn bad_keys_are_refused_before_any_run_and_bad_values_per_run() {
        let template =
            Template::parse("s.toml", crate::scenario::BUILTIN_SCENARIOS[0].text).unwrap();
        for (key, what) in [
            ("rover.m_paylod", "m_paylod"),
            ("integrator.method", "string"),
            ("initial.omega_s", "expected"),
            ("initial.omega_s[3]", "components"),
            ("initial.contact_map[0]", "not set"),
        ] {
            let err = template.vary(&[over(key, 1.0)], 1).unwrap_err();
            assert_eq!(err.key.as_deref(), Some(key), "{err}");
            assert!(err.to_string().contains(what), "{key}: {err}");
        }
        let prepared = template
            .vary(&[over("integrator.max_steps", 1000.0)], 1)
            .unwrap();
        let err = prepared
            .apply(&[over("integrator.max_steps", 2.5)])
            .unwrap_err();
        assert_eq!(err.key.as_deref(), Some("integrator.max_steps"), "{err}");
        let err = prepared
            .apply(&[over("integrator.max_steps", f64::NAN)])
            .unwrap_err();
        assert!(err.to_string().contains("finite"), "{err}");
    }
}
