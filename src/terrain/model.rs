//! From a file to a terrain model: read the grid (GeoTIFF or ESRI ASCII), crop it to a
//! window, smooth it (Gaussian, σ in metres), check it (at least 4 × 4, no nodata inside),
//! and fit the spline — `f = z − relief · h(x, y)`.

use super::TerrainError;
use std::path::Path;
use std::sync::{Arc, Mutex};
use tumbleweed_runtime::terrain::{fit_in_place, BicubicSpline, HeightField};
use tumbleweed_terrain::{ascii, geotiff, Crs, Dem};

/// How a grid becomes a terrain model (`[surface.terrain]` in a scenario).
#[derive(Debug, Clone, Default, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainOptions {
    /// `[i0, j0, nx, ny]`: only columns `i0 … i0 + nx − 1` and rows `j0 … j0 + ny − 1`
    /// (rows from the south); the window's south-west node becomes the origin.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub window: Option<[usize; 4]>,
    /// Gaussian smoothing of the heights before the spline, σ in metres.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smooth: Option<f64>,
    /// Node spacing `[dx, dy]` (m), for a file without georeferencing (overrides the file's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spacing: Option<[f64; 2]>,
    /// Added to every height (m) after smoothing: a vertical origin shift.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub z_offset: Option<f64>,
}

/// The spline's coefficients, shared between copies of the surface (a run and its plots).
pub use tumbleweed_runtime::terrain::SharedCoefficients as Coefficients;

/// The surface a terrain model is.
pub type TerrainSurface = HeightField<f64, Coefficients>;

/// What a terrain model is made of, for reports.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ModelInfo {
    pub source: String,
    /// Nodes east and north.
    pub size: [usize; 2],
    /// Node spacing (m).
    pub spacing: [f64; 2],
    /// Extent of the model, `[x_max, y_max]` (m; the minima are 0).
    pub extent: [f64; 2],
    /// Map coordinates of the model's origin (the south-west node).
    pub origin_map: [f64; 2],
    pub crs: Crs,
    /// Lowest and highest node height after smoothing and offset, before `relief` (m).
    pub range: [f64; 2],
    /// Map units per node east and north (metres, or degrees for a geographic CRS).
    pub map_per_node: [f64; 2],
    pub options: TerrainOptions,
}

impl ModelInfo {
    /// The model coordinates (m from the south-west node) of a map point.
    pub fn map_to_model(&self, map: [f64; 2]) -> [f64; 2] {
        [
            (map[0] - self.origin_map[0]) / self.map_per_node[0] * self.spacing[0],
            (map[1] - self.origin_map[1]) / self.map_per_node[1] * self.spacing[1],
        ]
    }

    /// The map coordinates of a model point (the inverse of [`ModelInfo::map_to_model`]).
    pub fn model_to_map(&self, xy: [f64; 2]) -> [f64; 2] {
        [
            self.origin_map[0] + xy[0] / self.spacing[0] * self.map_per_node[0],
            self.origin_map[1] + xy[1] / self.spacing[1] * self.map_per_node[1],
        ]
    }
}

/// A terrain model ready to run on.
#[derive(Debug, Clone)]
pub struct TerrainModel {
    pub surface: TerrainSurface,
    pub info: ModelInfo,
}

/// The largest terrain model file read (bytes): a 6000 × 15000 float64 grid is 720 MB.
const DEM_LIMIT: u64 = 8 << 30;

/// The built-in terrain models: name and GeoTIFF bytes.
pub const BUILTIN_MODELS: &[(&str, &[u8])] =
    &[("jacksboro", include_bytes!("../../data/jacksboro.tif"))];

/// Whether `source` names a terrain model (a `.tif`, `.tiff` or `.asc` file, a file of a
/// format GDAL reads — PDS3 `.IMG`, ISIS3 `.cub`, PDS4 `.xml`, … — or a built-in model) rather
/// than an expression.
pub fn is_model(source: &str) -> bool {
    let lower = source.to_ascii_lowercase();
    [".tif", ".tiff", ".asc"].iter().any(|e| lower.ends_with(e))
        || tumbleweed_terrain::gdal::is_gdal_format(&lower)
        || BUILTIN_MODELS.iter().any(|(n, _)| *n == lower)
}

/// What [`is_model`] takes, for messages.
pub const MODEL_KINDS: &str = "a .tif, .tiff or .asc file, a file GDAL reads (PDS3 .IMG, \
     ISIS3 .cub, PDS4 .xml, …)";

/// Reads the grid of `source` (a file or a built-in model's name): a GeoTIFF strip by strip
/// from the file (never the whole file in memory), an ESRI ASCII grid and its `.prj`, or any
/// other format through GDAL (the `gdal` feature).
pub fn read_dem(source: &str, spacing: Option<[f64; 2]>) -> Result<Dem, TerrainError> {
    let bad = |message: String| TerrainError::Model {
        path: source.to_owned(),
        message,
    };
    let lower = source.to_ascii_lowercase();
    let path = Path::new(source);
    let open = || {
        crate::input::open_bounded(path, DEM_LIMIT).map_err(|e| TerrainError::Read {
            path: path.display().to_string(),
            source: e,
        })
    };
    let mut dem = if let Some((_, bytes)) = BUILTIN_MODELS.iter().find(|(n, _)| *n == lower) {
        geotiff::parse(bytes, spacing).map_err(bad)?
    } else if lower.ends_with(".asc") {
        let bytes =
            crate::input::read_bounded(path, DEM_LIMIT).map_err(|e| TerrainError::Read {
                path: path.display().to_string(),
                source: e,
            })?;
        let text =
            std::str::from_utf8(&bytes).map_err(|e| bad(format!("not an ESRI ASCII grid: {e}")))?;
        let mut dem = ascii::parse(text).map_err(bad)?;
        let prj = path.with_extension("prj");
        if prj.exists() {
            let bytes =
                crate::input::read_bounded(&prj, 1 << 20).map_err(|e| TerrainError::Read {
                    path: prj.display().to_string(),
                    source: e,
                })?;
            let wkt = String::from_utf8_lossy(&bytes);
            ascii::apply_prj(&mut dem, &wkt).map_err(|e| bad(format!("{}: {e}", prj.display())))?;
        }
        if let Some(s) = spacing {
            dem.spacing = s;
        }
        dem
    } else if tumbleweed_terrain::gdal::is_gdal_format(&lower) {
        // The same checks as for any input file (exists, regular, bounded) before GDAL opens it.
        drop(open()?);
        tumbleweed_terrain::gdal::read(path, spacing).map_err(bad)?
    } else {
        let (file, _) = open()?;
        geotiff::read(std::io::BufReader::with_capacity(1 << 20, file), spacing).map_err(bad)?
    };
    dem.source = source.to_owned();
    Ok(dem)
}

/// Reads `source` and makes the terrain model `options` describe.
///
/// The last model made is kept (its coefficients are shared, so this costs no copy): loading
/// the same unchanged file with the same options again — a scenario's start in map
/// coordinates, then its run; the runs of a study — returns it without reading the file.
pub fn load(source: &str, options: &TerrainOptions) -> Result<TerrainModel, TerrainError> {
    static LAST: Mutex<Option<(CacheKey, TerrainModel)>> = Mutex::new(None);
    let key = CacheKey::of(source, options);
    if let Some(key) = &key {
        if let Some((k, model)) = LAST.lock().ok().as_deref().and_then(Option::as_ref) {
            if k == key {
                return Ok(model.clone());
            }
        }
    }
    let dem = read_dem(source, options.spacing)?;
    let model = build(dem, options)?;
    if let (Some(key), Ok(mut last)) = (key, LAST.lock()) {
        *last = Some((key, model.clone()));
    }
    Ok(model)
}

/// What identifies a loaded model: the source, the options, and the file's length and
/// modification time (`None` for a built-in model).
#[derive(Debug, Clone, PartialEq)]
struct CacheKey {
    source: String,
    options: TerrainOptions,
    file: Option<(u64, std::time::SystemTime)>,
}

impl CacheKey {
    /// `None` when the file's metadata cannot be read (then nothing is cached).
    fn of(source: &str, options: &TerrainOptions) -> Option<CacheKey> {
        let builtin = BUILTIN_MODELS
            .iter()
            .any(|(n, _)| n.eq_ignore_ascii_case(source));
        let file = if builtin {
            None
        } else {
            let meta = std::fs::metadata(source).ok()?;
            Some((meta.len(), meta.modified().ok()?))
        };
        Some(CacheKey {
            source: source.to_owned(),
            options: options.clone(),
            file,
        })
    }
}

/// The model coordinates (m from the south-west node) of the start `map` given in the map
/// coordinates of the terrain model `source` (made as `options` says, so a window moves the
/// origin): for `[initial] contact_map`. An error (the message) if `source` is not a terrain
/// model or `map` is off it.
pub fn map_start(
    source: &str,
    options: &TerrainOptions,
    map: [f64; 2],
) -> Result<[f64; 2], String> {
    if !is_model(source) {
        return Err(format!(
            "map coordinates need a terrain model as the surface (a .tif, .tiff or .asc file, \
             a built-in model, or a .surf file with one grid), not `{source}`; give the start \
             as contact_xy"
        ));
    }
    let model = load(source, options).map_err(|e| e.to_string())?;
    model_point(&model.info, source, map)
}

/// The model coordinates of the map point `map` of the terrain model `info` (named `source`
/// in the message), or an error if it is off the model.
pub fn model_point(info: &ModelInfo, source: &str, map: [f64; 2]) -> Result<[f64; 2], String> {
    let xy = info.map_to_model(map);
    let [xm, ym] = info.extent;
    if !(0.0..=xm).contains(&xy[0]) || !(0.0..=ym).contains(&xy[1]) {
        let corner = |x: f64, y: f64| {
            let m = info.model_to_map([x, y]);
            format!("({}, {})", m[0], m[1])
        };
        return Err(format!(
            "({}, {}) is off the terrain model {source}: its nodes span {} to {} in its map \
             coordinates ({}), i.e. ({}, {}) m from its south-west node",
            map[0],
            map[1],
            corner(0.0, 0.0),
            corner(xm, ym),
            info.crs.units(),
            xy[0],
            xy[1]
        ));
    }
    Ok(xy)
}

/// Makes the terrain model of a grid.
pub fn build(dem: Dem, options: &TerrainOptions) -> Result<TerrainModel, TerrainError> {
    let source = dem.source.clone();
    let bad = |message: String| TerrainError::Model {
        path: source.clone(),
        message,
    };
    if let Some(s) = options.spacing {
        if !(s[0] > 0.0 && s[1] > 0.0 && s[0].is_finite() && s[1].is_finite()) {
            return Err(bad(format!(
                "the spacing {s:?} must be two positive numbers (m)"
            )));
        }
    }
    let mut dem = match options.window {
        Some(w) => dem.crop(w).map_err(bad)?,
        None => dem,
    };
    if dem.nx < 4 || dem.ny < 4 {
        return Err(bad(format!(
            "the grid is {} × {}: a bicubic spline needs at least 4 × 4 nodes",
            dem.nx, dem.ny
        )));
    }
    if let Some((i, j)) = dem.first_nodata() {
        return Err(bad(format!(
            "no data at node ({i}, {j}) (column from the west, row from the south){}: choose a \
             window without gaps (`[surface.terrain] window = [I0, J0, NX, NY]`)",
            if options.window.is_some() {
                " inside the window"
            } else {
                ""
            }
        )));
    }
    if let Some(sigma) = options.smooth {
        if !(sigma >= 0.0 && sigma.is_finite()) {
            return Err(bad(format!("smooth = {sigma}: σ must be ≥ 0 (m)")));
        }
        super::smooth::gaussian(&mut dem.heights, dem.nx, dem.ny, dem.spacing, sigma);
    }
    if let Some(z) = options.z_offset {
        if !z.is_finite() {
            return Err(bad("z_offset must be finite".into()));
        }
        dem.heights.iter_mut().for_each(|h| *h += z);
    }
    let range = dem.range().unwrap_or((0.0, 0.0));
    let (ex, ey) = dem.map_per_node();
    // The heights become the coefficients in place: 8 bytes per node, no second copy.
    let mut c = std::mem::take(&mut dem.heights);
    // Before the fit writes them: a large grid's windows reach across many pages.
    // Advice only: whether the kernel took it changes the speed, not the numbers.
    let _ = tumbleweed_terrain::pages::advise_huge_pages(&mut c);
    fit_in_place(&mut c, dem.nx, dem.ny);
    let spline = BicubicSpline::new(
        dem.nx,
        dem.ny,
        dem.spacing[0],
        dem.spacing[1],
        Coefficients(Arc::new(c)),
    )
    .map_err(|e| bad(e.to_string()))?;
    let (xm, ym) = spline.extent();
    let info = ModelInfo {
        source: dem.source.clone(),
        size: [dem.nx, dem.ny],
        spacing: dem.spacing,
        extent: [xm, ym],
        origin_map: dem.origin,
        crs: dem.crs.clone(),
        range: [range.0, range.1],
        map_per_node: [ex, ey],
        options: options.clone(),
    };
    Ok(TerrainModel {
        surface: HeightField::new(spline, 1.0),
        info,
    })
}
