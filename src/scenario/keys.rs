//! Scenario keys as users write them — `rover.m_payload`, `initial.omega_s[1]`, and the two
//! derived wind keys — and how an override of one goes into the parsed TOML table.
//!
//! The derived keys are the wind as users think of it: `environment.wind_speed` (m/s) and
//! `environment.wind_direction_deg`, the direction the wind blows towards in degrees from +x
//! towards +y. In one layer (the file, or the overrides) they and `environment.wind` exclude
//! each other; an override of one layer replaces the wind of the layer below, keeping what it
//! does not say (varying the direction keeps the file's speed).

/// `environment.wind_speed`.
pub const WIND_SPEED: &str = "environment.wind_speed";
/// `environment.wind_direction_deg`.
pub const WIND_DIRECTION: &str = "environment.wind_direction_deg";
/// `environment.wind`.
pub const WIND: &str = "environment.wind";

/// A dotted key with an optional index into a vector value: `initial.omega_s[1]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KeyPath {
    /// The dotted parts, `["initial", "omega_s"]`.
    pub parts: Vec<String>,
    /// The component, `1`.
    pub index: Option<usize>,
}

impl KeyPath {
    /// Parses `a.b.c` or `a.b.c[i]`.
    pub fn parse(key: &str) -> Result<KeyPath, String> {
        let (path, index) = match key.strip_suffix(']') {
            Some(head) => {
                let (path, index) = head
                    .split_once('[')
                    .ok_or_else(|| "expected `KEY[INDEX]`".to_owned())?;
                let index = index.trim().parse::<usize>().map_err(|_| {
                    format!(
                        "the index `{index}` is not a whole number ≥ 0 (components count from 0)"
                    )
                })?;
                (path, Some(index))
            }
            None => (key, None),
        };
        let parts: Vec<String> = path.split('.').map(|p| p.trim().to_owned()).collect();
        if parts
            .iter()
            .any(|p| p.is_empty() || p.contains(['[', ']', '=', ' ']))
        {
            return Err(
                "expected a dotted key such as `rover.m_payload` or `initial.omega_s[1]`".into(),
            );
        }
        Ok(KeyPath { parts, index })
    }

    /// The dotted key without the index.
    pub fn base(&self) -> String {
        self.parts.join(".")
    }

    /// Whether this key sets (part of) the wind: `environment.wind` or one of its components.
    fn is_wind(&self) -> bool {
        self.base() == WIND
    }

    fn is_derived_wind(&self) -> bool {
        let base = self.base();
        self.index.is_none() && (base == WIND_SPEED || base == WIND_DIRECTION)
    }
}

/// A number as a TOML value: integral values become integers (which every float key also
/// accepts), so integer keys such as `integrator.max_steps` take `1000` from a float factor.
pub fn number(v: f64) -> toml::Value {
    const EXACT: f64 = 9_007_199_254_740_992.0; // 2^53: every integer below is exact
    if v.fract() == 0.0 && v.abs() < EXACT && !(v == 0.0 && v.is_sign_negative()) {
        toml::Value::Integer(v as i64)
    } else {
        toml::Value::Float(v)
    }
}

/// The value at `key` in `table`, if it is set.
pub fn get<'a>(table: &'a toml::Table, key: &KeyPath) -> Option<&'a toml::Value> {
    let (last, parents) = key.parts.split_last()?;
    let mut t = table;
    for p in parents {
        t = t.get(p)?.as_table()?;
    }
    let v = t.get(last)?;
    match key.index {
        None => Some(v),
        Some(i) => v.as_array()?.get(i),
    }
}

/// Sets `key` in `table` to `value`, creating tables on the way. A component (`omega_s[1]`)
/// needs the vector it belongs to to be set already.
pub fn set(table: &mut toml::Table, key: &KeyPath, value: toml::Value) -> Result<(), String> {
    let (last, parents) = key
        .parts
        .split_last()
        .expect("a parsed key has at least one part");
    let mut t = table;
    for (depth, p) in parents.iter().enumerate() {
        let entry = t
            .entry(p.clone())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry.as_table_mut().ok_or_else(|| {
            format!(
                "`{}` is a value, not a table",
                key.parts[..=depth].join(".")
            )
        })?;
    }
    match key.index {
        None => {
            t.insert(last.clone(), value);
            Ok(())
        }
        Some(i) => {
            let base = key.base();
            let vector = t.get_mut(last).ok_or_else(|| {
                format!(
                    "`{base}` is not set in the scenario: set the whole vector (`{base} = [...]`) \
                     before giving one component"
                )
            })?;
            let items = vector
                .as_array_mut()
                .ok_or_else(|| format!("`{base}` is not a vector"))?;
            let n = items.len();
            let slot = items.get_mut(i).ok_or_else(|| {
                format!(
                    "`{base}` has {n} components (0 to {}), not {i}",
                    n.max(1) - 1
                )
            })?;
            *slot = value;
            Ok(())
        }
    }
}

/// Removes `key` (no index) from `table`.
fn remove(table: &mut toml::Table, dotted: &str) -> Option<toml::Value> {
    let key = KeyPath::parse(dotted).expect("the derived keys are valid keys");
    let (last, parents) = key.parts.split_last()?;
    let mut t = table;
    for p in parents {
        t = t.get_mut(p)?.as_table_mut()?;
    }
    t.remove(last)
}

fn float(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// The derived keys written together with `environment.wind` in one layer: the pair to name
/// in the error, if any. `given` lists the keys the layer sets.
pub fn wind_conflict<'a>(given: impl IntoIterator<Item = &'a KeyPath>) -> Option<(String, String)> {
    let mut wind = None;
    let mut derived = None;
    for k in given {
        if k.is_wind() && wind.is_none() {
            wind = Some(if k.index.is_some() {
                format!("{}[{}]", k.base(), k.index.unwrap_or(0))
            } else {
                k.base()
            });
        }
        if k.is_derived_wind() && derived.is_none() {
            derived = Some(k.base());
        }
    }
    Some((derived?, wind?))
}

/// The keys a parsed scenario table sets (leaves only matter for the wind check).
pub fn keys_set_in(table: &toml::Table) -> Vec<KeyPath> {
    let env = table.get("environment").and_then(|e| e.as_table());
    [WIND, WIND_SPEED, WIND_DIRECTION]
        .into_iter()
        .filter(|k| {
            let last = k.rsplit('.').next().unwrap_or(k);
            env.is_some_and(|e| e.contains_key(last))
        })
        .map(|k| KeyPath::parse(k).expect("the wind keys are valid keys"))
        .collect()
}

/// Applies one override of a lower layer's wind: an override of the derived keys turns a
/// `wind` vector already in the table into speed and direction (so the key not overridden
/// keeps its value), and an override of `wind` (or a component) turns derived keys already in
/// the table back into the vector.
pub fn prepare_wind_override(table: &mut toml::Table, key: &KeyPath) -> Result<(), String> {
    if key.is_derived_wind() {
        if let Some(wind) = remove(table, WIND) {
            let v: Vec<f64> = wind
                .as_array()
                .map(|a| a.iter().filter_map(float).collect())
                .unwrap_or_default();
            let [x, y, z] = v[..] else {
                return Err(format!("`{WIND}` must be a vector of 3 numbers"));
            };
            if z != 0.0 {
                return Err(format!(
                    "`{}` sets a horizontal wind, but the scenario's `{WIND}` has a vertical \
                     component ({z}); set `{WIND}` instead",
                    key.base()
                ));
            }
            let (speed, direction) = horizontal_wind(x, y);
            set_derived(table, speed, direction);
        }
    } else if key.is_wind() {
        let speed = remove(table, WIND_SPEED).as_ref().and_then(float);
        let direction = remove(table, WIND_DIRECTION).as_ref().and_then(float);
        if speed.is_some() || direction.is_some() {
            let w = wind_vector(speed, direction);
            let vector = toml::Value::Array(w.iter().map(|&c| toml::Value::Float(c)).collect());
            set(table, &KeyPath::parse(WIND).expect("valid key"), vector)?;
        }
    }
    Ok(())
}

fn set_derived(table: &mut toml::Table, speed: f64, direction: f64) {
    for (k, v) in [(WIND_SPEED, speed), (WIND_DIRECTION, direction)] {
        set(
            table,
            &KeyPath::parse(k).expect("valid key"),
            toml::Value::Float(v),
        )
        .expect("environment is a table here");
    }
}

/// Speed and direction (degrees from +x towards +y) of a horizontal wind `(x, y)`.
pub fn horizontal_wind(x: f64, y: f64) -> (f64, f64) {
    (x.hypot(y), y.atan2(x).to_degrees())
}

/// The wind vector of a speed and a direction; what is not given comes from the default wind
/// (SPEC.md section 6: 8.3 m/s along +x).
pub fn wind_vector(speed: Option<f64>, direction_deg: Option<f64>) -> [f64; 3] {
    let default = tumbleweed_runtime::Environment::<f64>::paper(1.0).wind;
    let (s0, d0) = horizontal_wind(default.x, default.y);
    let s = speed.unwrap_or(s0);
    let d = direction_deg.unwrap_or(d0).to_radians();
    [s * d.cos(), s * d.sin(), 0.0]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_parse_with_and_without_index() {
        let k = KeyPath::parse("initial.omega_s[1]").unwrap();
        assert_eq!(k.parts, ["initial", "omega_s"]);
        assert_eq!(k.index, Some(1));
        assert_eq!(KeyPath::parse("rover.b_p").unwrap().index, None);
        for bad in ["a[x]", "a[-1]", "a..b", "a[1", "a]"] {
            assert!(KeyPath::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn components_need_their_vector_and_stay_in_range() {
        let mut t: toml::Table = toml::from_str("[initial]\nomega_s = [0.0, 7.0, 0.0]\n").unwrap();
        set(
            &mut t,
            &KeyPath::parse("initial.omega_s[1]").unwrap(),
            number(3.5),
        )
        .unwrap();
        assert_eq!(t["initial"]["omega_s"][1].as_float(), Some(3.5));
        let err = set(
            &mut t,
            &KeyPath::parse("initial.omega_s[3]").unwrap(),
            number(1.0),
        );
        assert!(err.unwrap_err().contains("3 components"));
        let err = set(
            &mut t,
            &KeyPath::parse("initial.contact_xy[0]").unwrap(),
            number(1.0),
        );
        assert!(err.unwrap_err().contains("not set"));
    }

    #[test]
    fn integral_numbers_are_integers() {
        assert_eq!(number(100.0), toml::Value::Integer(100));
        assert_eq!(number(0.5), toml::Value::Float(0.5));
        assert_eq!(number(-0.0), toml::Value::Float(-0.0));
        assert_eq!(number(1e300), toml::Value::Float(1e300));
    }

    #[test]
    fn derived_wind_keeps_what_it_does_not_say() {
        let mut t: toml::Table = toml::from_str("[environment]\nwind = [0.0, 5.0, 0.0]\n").unwrap();
        prepare_wind_override(&mut t, &KeyPath::parse(WIND_DIRECTION).unwrap()).unwrap();
        assert!(t["environment"].get("wind").is_none());
        assert_eq!(t["environment"]["wind_speed"].as_float(), Some(5.0));
        assert_eq!(
            t["environment"]["wind_direction_deg"].as_float(),
            Some(90.0)
        );
        let w = wind_vector(Some(2.0), Some(180.0));
        assert!((w[0] + 2.0).abs() < 1e-15 && w[1].abs() < 1e-15);
        assert_eq!(wind_vector(None, None), [8.3, 0.0, 0.0]);
    }

    #[test]
    fn conflicts_name_both_keys() {
        let keys = [
            KeyPath::parse("environment.wind[0]").unwrap(),
            KeyPath::parse(WIND_SPEED).unwrap(),
        ];
        let (a, b) = wind_conflict(&keys).unwrap();
        assert_eq!(
            (a.as_str(), b.as_str()),
            (WIND_SPEED, "environment.wind[0]")
        );
        assert!(wind_conflict(&keys[1..]).is_none());
    }
}
