//! ESRI ASCII grids (`.asc`): a header (`ncols`, `nrows`, `xllcorner`/`xllcenter`,
//! `yllcorner`/`yllcenter`, `cellsize` or `dx` + `dy`, optional `NODATA_value`), then `nrows`
//! rows of heights from the north. Coordinates are taken as projected metres.

use super::dem::{Crs, Dem};

/// Reads an ASCII grid from `text`.
pub fn parse(text: &str) -> Result<Dem, String> {
    let mut words = text.split_ascii_whitespace().peekable();
    let mut header = std::collections::BTreeMap::<String, f64>::new();
    while let Some(&w) = words.peek() {
        if w.parse::<f64>().is_ok() {
            break;
        }
        let key = w.to_ascii_lowercase();
        words.next();
        let value = words
            .next()
            .ok_or_else(|| format!("header key `{key}` has no value"))?;
        let value: f64 = value
            .parse()
            .map_err(|_| format!("header `{key}`: `{value}` is not a number"))?;
        header.insert(key, value);
    }
    let get = |k: &str| {
        header
            .get(k)
            .copied()
            .ok_or_else(|| format!("the header has no `{k}`"))
    };
    let count = |k: &str| -> Result<usize, String> {
        let v = get(k)?;
        if v >= 1.0 && v.fract() == 0.0 && v < 1e9 {
            Ok(v as usize)
        } else {
            Err(format!("`{k}` must be a positive whole number, not {v}"))
        }
    };
    let (nx, ny) = (count("ncols")?, count("nrows")?);
    let spacing = match (header.get("cellsize"), header.get("dx"), header.get("dy")) {
        (Some(&c), _, _) => [c, c],
        (None, Some(&dx), Some(&dy)) => [dx, dy],
        _ => return Err("the header has no `cellsize` (nor `dx` and `dy`)".into()),
    };
    if !(spacing[0] > 0.0 && spacing[1] > 0.0 && spacing.iter().all(|s| s.is_finite())) {
        return Err(format!("the cell size {spacing:?} must be positive"));
    }
    let corner = |c: &str, centre: &str, s: f64| match (header.get(c), header.get(centre)) {
        (Some(&v), _) => Ok(v + 0.5 * s),
        (None, Some(&v)) => Ok(v),
        _ => Err(format!("the header has no `{c}` nor `{centre}`")),
    };
    let origin = [
        corner("xllcorner", "xllcenter", spacing[0])?,
        corner("yllcorner", "yllcenter", spacing[1])?,
    ];
    let nodata = header.get("nodata_value").copied();
    let mut values = Vec::with_capacity(nx.saturating_mul(ny).min(1 << 28));
    for w in words {
        let v: f64 = w
            .parse()
            .map_err(|_| format!("`{w}` (sample {}) is not a number", values.len() + 1))?;
        values.push(if Some(v) == nodata || !v.is_finite() {
            f64::NAN
        } else {
            v
        });
    }
    if values.len() != nx * ny {
        return Err(format!(
            "{} samples for {nx} columns × {ny} rows",
            values.len()
        ));
    }
    let mut heights = Vec::with_capacity(nx * ny);
    for row in values.chunks_exact(nx).rev() {
        heights.extend_from_slice(row);
    }
    Ok(Dem {
        source: String::new(),
        nx,
        ny,
        heights,
        spacing,
        origin,
        crs: Crs::Projected {
            epsg: None,
            citation: None,
        },
    })
}
