//! ESRI ASCII grids (`.asc`): a header (`ncols`, `nrows`, `xllcorner`/`xllcenter`,
//! `yllcorner`/`yllcenter`, `cellsize` or `dx` + `dy`, optional `NODATA_value`), then `nrows`
//! rows of heights from the north. Coordinates are projected metres, unless the grid's
//! `.prj` file (ESRI's WKT, read by [`apply_prj`]) says otherwise.

use crate::dem::{metres_per_degree, Crs, Dem};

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

/// Applies the coordinate system of an ASCII grid's `.prj` file (its well-known text, as ESRI
/// writes it) to the grid read from the `.asc`: `GEOGCS[…]` makes the header's coordinates
/// and cell size degrees (converted to local metres about the grid's centre, as for a
/// geographic GeoTIFF); `PROJCS[…]` must have metres as its linear unit (`UNIT["Meter",1]`).
/// Anything else is an error.
pub fn apply_prj(dem: &mut Dem, wkt: &str) -> Result<(), String> {
    let text = wkt.trim_start_matches('\u{feff}').trim();
    let upper = text.to_ascii_uppercase();
    let epsg = last_epsg(&upper);
    if upper.starts_with("GEOGCS[") || upper.starts_with("GEOGCRS[") {
        let degrees = dem.spacing;
        let centre = [
            dem.origin[0] + 0.5 * (dem.nx as f64 - 1.0) * degrees[0],
            dem.origin[1] + 0.5 * (dem.ny as f64 - 1.0) * degrees[1],
        ];
        if centre[1].is_nan() || centre[1].abs() >= 89.0 {
            return Err(format!(
                "the .prj makes this a geographic grid centred at latitude {}°: the local \
                 metric conversion needs |latitude| < 89°",
                centre[1]
            ));
        }
        let [me, mn] = metres_per_degree(centre[1]);
        dem.spacing = [degrees[0] * me, degrees[1] * mn];
        dem.crs = Crs::Geographic {
            epsg,
            centre,
            degrees_per_node: degrees,
        };
        Ok(())
    } else if upper.starts_with("PROJCS[") || upper.starts_with("PROJCRS[") {
        // The projected system's own (linear) unit is its last UNIT (the geographic base's
        // angular unit comes before it).
        let unit = upper
            .rfind("UNIT[")
            .map(|at| &text[at + 5..])
            .and_then(|rest| {
                let mut parts = rest.splitn(3, [',', ']']);
                let name = parts.next()?.trim().trim_matches('"').to_owned();
                let factor: f64 = parts.next()?.trim().parse().ok()?;
                Some((name, factor))
            });
        match unit {
            Some((_, factor)) if (factor - 1.0).abs() < 1e-12 => {
                let name = text
                    .get(text.find('"').map_or(0, |i| i + 1)..)
                    .and_then(|rest| rest.split('"').next())
                    .map(str::to_owned);
                dem.crs = Crs::Projected {
                    epsg,
                    citation: name,
                };
                Ok(())
            }
            Some((name, factor)) => Err(format!(
                "the .prj's linear unit is `{name}` ({factor} m), not metres; reproject the \
                 grid to metres"
            )),
            None => Err("the .prj's projected coordinate system names no linear UNIT".into()),
        }
    } else {
        Err(
            "the .prj is not a coordinate system in well-known text (GEOGCS[…] or \
             PROJCS[…])"
                .into(),
        )
    }
}

/// The last `AUTHORITY["EPSG","n"]` (or `ID["EPSG",n]`) of a WKT text: the outermost
/// system's code in WKT 1 (an inner one comes first).
fn last_epsg(upper: &str) -> Option<u16> {
    let at = upper
        .rfind("AUTHORITY[\"EPSG\"")
        .map(|i| i + 17)
        .or_else(|| upper.rfind("ID[\"EPSG\"").map(|i| i + 10))?;
    let digits: String = upper[at..]
        .chars()
        .skip_while(|c| !c.is_ascii_digit())
        .take_while(char::is_ascii_digit)
        .collect();
    digits.parse().ok()
}
