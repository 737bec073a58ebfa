//! Elevation models through GDAL, the field's format library (the `gdal` cargo feature,
//! against Debian's `libgdal-dev`): everything GDAL reads — PDS3 (`.IMG`, `.LBL`), PDS4
//! (`.xml`), ISIS3 cubes (`.cub`), VRT, SRTM `.hgt`, … and GeoTIFF, which gives the very grid
//! the pure-Rust reader ([`crate::geotiff`]) gives: the same heights bit for bit, placement,
//! spacing and CRS (`tests/gdal.rs` checks it).
//!
//! The raster's first and only band is read in blocks of rows straight into the heights (rows
//! from the south), nodata and non-finite samples as NaN. Placement comes from GDAL's
//! geotransform (north up, no rotation) and its spatial reference: projected in metres as is,
//! geographic converted about the grid's centre like a GeoTIFF, on the body's own ellipsoid
//! when the file is not of the Earth (a Mars or Moon grid in degrees).
//!
//! Without the feature, [`read`] says how to get it (or to convert the file with
//! `gdal_translate -of GTiff`), and the program reads GeoTIFF and ESRI ASCII grids itself.

use crate::dem::Dem;
use std::path::Path;

/// Whether this build reads through GDAL.
pub const AVAILABLE: bool = cfg!(feature = "gdal");

/// File extensions (lower case) of formats GDAL reads and the pure-Rust readers do not: what
/// makes a surface's source a terrain model for GDAL.
pub const EXTENSIONS: &[&str] = &[
    "img", "lbl", "cub", "xml", "vrt", "hgt", "dem", "dt0", "dt1", "dt2", "bil", "flt", "grd",
    "nc", "jp2", "ter",
];

/// Whether `path`'s extension is one of [`EXTENSIONS`].
pub fn is_gdal_format(path: &str) -> bool {
    Path::new(path)
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// Reads the elevation grid in `path` through GDAL; `spacing` (m) is used when the file has
/// no georeferencing (and overrides it otherwise). The error is the message, without the path.
#[cfg(feature = "gdal")]
pub fn read(path: &Path, spacing: Option<[f64; 2]>) -> Result<Dem, String> {
    with_gdal::read(path, spacing)
}

/// Without the `gdal` feature: the error saying how to read such a file.
#[cfg(not(feature = "gdal"))]
pub fn read(_path: &Path, _spacing: Option<[f64; 2]>) -> Result<Dem, String> {
    Err(NOT_BUILT.into())
}

/// What a build without GDAL says of a file only GDAL reads.
pub const NOT_BUILT: &str = "this format is read through GDAL, and this build has no GDAL: \
     build with `--features gdal` (needs Debian's libgdal-dev), or convert the file with \
     `gdal_translate -of GTiff FILE out.tif`";

#[cfg(feature = "gdal")]
mod with_gdal {
    use crate::dem::{Dem, Placement};
    use gdal::raster::GdalDataType;
    use gdal::Dataset;
    use std::path::Path;

    /// Largest grid read (samples), as for GeoTIFF.
    const MAX_SAMPLES: usize = 1 << 31;

    /// Rows read per call: about 2 M samples (16 MB of f64) at a time.
    const BLOCK_SAMPLES: usize = 1 << 21;

    /// Degrees in a radian's unit as GDAL gives angular units (radians per unit).
    const DEGREE: f64 = std::f64::consts::PI / 180.0;

    /// Semi-major axes (m) within this of WGS 84's are the Earth.
    const EARTH_TOLERANCE: f64 = 10_000.0;

    pub fn read(path: &Path, spacing: Option<[f64; 2]>) -> Result<Dem, String> {
        let ds = Dataset::open(path).map_err(|e| format!("GDAL cannot open it: {e}"))?;
        let bands = ds.raster_count();
        if bands != 1 {
            return Err(format!(
                "GDAL reads {bands} raster bands: an elevation model has exactly one"
            ));
        }
        let (nx, ny) = ds.raster_size();
        if nx.checked_mul(ny).is_none_or(|n| n > MAX_SAMPLES) {
            return Err(format!(
                "the raster is {nx} × {ny}: larger than this reader takes (2^31 samples)"
            ));
        }
        let band = ds
            .rasterband(1)
            .map_err(|e| format!("GDAL cannot read band 1: {e}"))?;
        if band.band_type() == GdalDataType::Unknown {
            return Err("the band's sample type is not a real number (complex or unknown)".into());
        }
        let nodata = band.no_data_value();
        let mut heights = vec![0.0f64; nx * ny];
        let rows_per_block = (BLOCK_SAMPLES / nx.max(1)).clamp(1, ny.max(1));
        let mut block = vec![0.0f64; nx * rows_per_block];
        let mut r0 = 0;
        while r0 < ny {
            let rows = rows_per_block.min(ny - r0);
            let buf = &mut block[..nx * rows];
            band.read_into_slice::<f64>((0, r0 as isize), (nx, rows), (nx, rows), buf, None)
                .map_err(|e| format!("GDAL cannot read rows {r0}…{}: {e}", r0 + rows - 1))?;
            for (r, row) in buf.chunks_exact(nx).enumerate() {
                // Raster row r0 + r from the north is grid row ny − 1 − r0 − r from the south.
                let out = (ny - 1 - r0 - r) * nx;
                for (h, &v) in heights[out..out + nx].iter_mut().zip(row) {
                    *h = if Some(v) == nodata || !v.is_finite() {
                        f64::NAN
                    } else {
                        v
                    };
                }
            }
            r0 += rows;
        }
        drop(block);
        Dem::placed(nx, ny, heights, placement(&ds)?, spacing)
    }

    /// The raster's placement from GDAL's geotransform and spatial reference, `None` when it
    /// has no geotransform.
    fn placement(ds: &Dataset) -> Result<Option<Placement>, String> {
        let Ok(gt) = ds.geo_transform() else {
            return Ok(None);
        };
        if gt[2] != 0.0 || gt[4] != 0.0 {
            return Err(
                "the geotransform rotates or shears the grid; only north-up grids are supported"
                    .into(),
            );
        }
        let (sx, sy) = (gt[1], -gt[5]);
        if !(sx > 0.0 && sy > 0.0 && sx.is_finite() && sy.is_finite()) {
            return Err(format!(
                "the pixel size ({}, {}) is not east and south: only north-up grids with \
                 positive spacing are supported",
                gt[1], gt[5]
            ));
        }
        if !(gt[0].is_finite() && gt[3].is_finite()) {
            return Err("the geotransform's origin is not finite".into());
        }
        let (mut geographic, mut epsg, mut citation, mut ellipsoid) = (false, None, None, None);
        if let Ok(srs) = ds.spatial_ref() {
            geographic = srs.is_geographic();
            epsg = match srs.auth_name().as_deref() {
                Some("EPSG") => srs.auth_code().ok().and_then(|c| u16::try_from(c).ok()),
                _ => None,
            };
            citation = srs.name();
            if geographic {
                let unit = srs.angular_units();
                if (unit - DEGREE).abs() > 1e-12 * DEGREE {
                    return Err(format!(
                        "the geographic CRS's angular unit is {} ({unit} rad), not degrees",
                        srs.angular_units_name().unwrap_or_default()
                    ));
                }
                let a = srs
                    .semi_major()
                    .map_err(|e| format!("the CRS's ellipsoid: {e}"))?;
                let b = srs
                    .semi_minor()
                    .map_err(|e| format!("the CRS's ellipsoid: {e}"))?;
                if (a - 6_378_137.0).abs() > EARTH_TOLERANCE {
                    ellipsoid = Some([a, b]);
                }
            } else if srs.is_projected() {
                let unit = srs.linear_units();
                if (unit - 1.0).abs() > 1e-12 {
                    return Err(format!(
                        "the projected CRS's linear unit is {} ({unit} m), not metres; \
                         reproject the file to metres",
                        srs.linear_units_name().unwrap_or_default()
                    ));
                }
            } else {
                return Err(
                    "the CRS is neither projected nor geographic (a local or vertical one)".into(),
                );
            }
        }
        Ok(Some(Placement {
            nw_centre: [gt[0] + 0.5 * sx, gt[3] - 0.5 * sy],
            scale: [sx, sy],
            geographic,
            epsg,
            citation,
            ellipsoid,
        }))
    }
}
