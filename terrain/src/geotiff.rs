//! GeoTIFF elevation grids through the `tiff` crate: one sample per pixel of int8/16/32,
//! uint8/16/32, float32 or float64, in strips or tiles, uncompressed, Deflate, LZW or
//! PackBits; nodata from `GDAL_NODATA`; placement from `ModelPixelScale` + `ModelTiepoint`
//! or from `ModelTransformation` (north up, no rotation), pixel-is-area or pixel-is-point.
//!
//! TIFF rows run from the north; the grid's rows run from the south (row `j` is TIFF row
//! `height − 1 − j`).

use super::dem::{metres_per_degree, Crs, Dem};
use std::io::Cursor;
use tiff::decoder::{Decoder, DecodingResult, Limits};
use tiff::tags::Tag;

/// The GeoKeys this reader uses (GeoTIFF 1.1, section 7.1).
const GT_MODEL_TYPE: u16 = 1024;
const GT_RASTER_TYPE: u16 = 1025;
const GEOGRAPHIC_TYPE: u16 = 2048;
const PROJECTED_CS_TYPE: u16 = 3072;
const PROJ_LINEAR_UNITS: u16 = 3076;
const GT_CITATION: u16 = 1026;
const PCS_CITATION: u16 = 3073;
/// `ProjLinearUnits` codes: metre, foot, US survey foot.
const LINEAR_METRE: u16 = 9001;

/// Largest grid read (samples): 2³¹, 17 GB as f64 heights — beyond any machine this runs on
/// well before, but a corrupt header claiming 10¹² pixels gets a message, not an abort.
const MAX_SAMPLES: u64 = 1 << 31;

/// Reads a GeoTIFF from `bytes`; `name` names it in messages; `spacing` (m) is used when the
/// file has no georeferencing (and overrides it otherwise).
pub fn parse(bytes: &[u8], spacing: Option<[f64; 2]>) -> Result<Dem, String> {
    let mut limits = Limits::default();
    limits.decoding_buffer_size = usize::MAX;
    limits.intermediate_buffer_size = 1 << 30;
    limits.ifd_value_size = 64 << 20;
    let mut dec = Decoder::new(Cursor::new(bytes))
        .map_err(|e| format!("not a readable TIFF: {e}"))?
        .with_limits(limits);
    let (w, h) = dec
        .dimensions()
        .map_err(|e| format!("cannot read the image size: {e}"))?;
    if u64::from(w) * u64::from(h) > MAX_SAMPLES {
        return Err(format!(
            "the image is {w} × {h}: larger than this reader takes (2^31 samples)"
        ));
    }
    match dec.colortype() {
        Ok(tiff::ColorType::Gray(_)) => {}
        Ok(other) => {
            return Err(format!(
                "the image is {other:?}: an elevation model has one sample per pixel"
            ))
        }
        Err(e) => return Err(format!("unsupported image layout: {e}")),
    }
    let georef = georeferencing(&mut dec)?;
    let nodata = match dec.find_tag(Tag::GdalNodata) {
        Ok(Some(v)) => {
            let text = v
                .into_string()
                .map_err(|e| format!("GDAL_NODATA is not text: {e}"))?;
            let text = text.trim_matches(char::from(0)).trim();
            Some(
                text.parse::<f64>()
                    .map_err(|_| format!("GDAL_NODATA `{text}` is not a number"))?,
            )
        }
        Ok(None) => None,
        Err(e) => return Err(format!("cannot read GDAL_NODATA: {e}")),
    };
    let image = dec
        .read_image()
        .map_err(|e| format!("cannot decode the image data: {e}"))?;
    let (nx, ny) = (w as usize, h as usize);
    let heights = match image {
        DecodingResult::U8(v) => rows_from_south(&v, nx, ny, nodata)?,
        DecodingResult::U16(v) => rows_from_south(&v, nx, ny, nodata)?,
        DecodingResult::U32(v) => rows_from_south(&v, nx, ny, nodata)?,
        DecodingResult::I8(v) => rows_from_south(&v, nx, ny, nodata)?,
        DecodingResult::I16(v) => rows_from_south(&v, nx, ny, nodata)?,
        DecodingResult::I32(v) => rows_from_south(&v, nx, ny, nodata)?,
        DecodingResult::F32(v) => rows_from_south(&v, nx, ny, nodata)?,
        DecodingResult::F64(v) => rows_from_south(&v, nx, ny, nodata)?,
        _ => {
            return Err(
                "unsupported sample format (supported: int8/16/32, uint8/16/32, \
                        float32, float64)"
                    .into(),
            )
        }
    };
    let (spacing_m, origin, crs) = match (georef, spacing) {
        (Some(g), given) => {
            let (spacing_m, crs) = g.metric(nx, ny)?;
            (given.unwrap_or(spacing_m), g.origin(ny), crs)
        }
        (None, Some(s)) => (s, [0.0, 0.0], Crs::None),
        (None, None) => {
            return Err("no georeferencing (no ModelPixelScale + ModelTiepoint or \
                        ModelTransformation): give the node spacing in metres, \
                        `[surface.terrain] spacing = [DX, DY]` in a scenario or \
                        `--spacing DX,DY` on the command line"
                .into())
        }
    };
    Ok(Dem {
        source: String::new(),
        nx,
        ny,
        heights,
        spacing: spacing_m,
        origin,
        crs,
    })
}

/// The samples (TIFF rows from the north) as heights with rows from the south, nodata and
/// non-finite values as NaN, in one pass (no intermediate copy: a 6000 × 15000 float32 grid
/// needs its 360 MB and the 720 MB of heights, nothing more).
fn rows_from_south<V: Copy + Into<f64>>(
    samples: &[V],
    nx: usize,
    ny: usize,
    nodata: Option<f64>,
) -> Result<Vec<f64>, String> {
    if samples.len() != nx * ny {
        return Err(format!(
            "the image data has {} samples for {nx} × {ny} pixels",
            samples.len()
        ));
    }
    let mut heights = Vec::with_capacity(nx * ny);
    for row in samples.chunks_exact(nx.max(1)).rev() {
        heights.extend(row.iter().map(|&v| {
            let v: f64 = v.into();
            if Some(v) == nodata || !v.is_finite() {
                f64::NAN
            } else {
                v
            }
        }));
    }
    Ok(heights)
}

/// Placement of the raster: map coordinates of the *corner or centre* of pixel (0, 0) (the
/// north-west one) and the map units per pixel east and south.
struct Georef {
    /// Map coordinates of pixel (0, 0)'s centre.
    nw_centre: [f64; 2],
    /// Map units per pixel, east and north (both > 0).
    scale: [f64; 2],
    geographic: bool,
    epsg: Option<u16>,
    citation: Option<String>,
}

impl Georef {
    /// Map coordinates of the south-west pixel's centre.
    fn origin(&self, ny: usize) -> [f64; 2] {
        [
            self.nw_centre[0],
            self.nw_centre[1] - (ny as f64 - 1.0) * self.scale[1],
        ]
    }

    /// Node spacing in metres and the CRS.
    fn metric(&self, nx: usize, ny: usize) -> Result<([f64; 2], Crs), String> {
        if self.geographic {
            let centre = [
                self.nw_centre[0] + 0.5 * (nx as f64 - 1.0) * self.scale[0],
                self.nw_centre[1] - 0.5 * (ny as f64 - 1.0) * self.scale[1],
            ];
            if centre[1].is_nan() || centre[1].abs() >= 89.0 {
                return Err(format!(
                    "a geographic grid centred at latitude {}°: the local metric conversion \
                     needs |latitude| < 89°",
                    centre[1]
                ));
            }
            let [me, mn] = metres_per_degree(centre[1]);
            Ok((
                [self.scale[0] * me, self.scale[1] * mn],
                Crs::Geographic {
                    epsg: self.epsg,
                    centre,
                    degrees_per_node: self.scale,
                },
            ))
        } else {
            Ok((
                self.scale,
                Crs::Projected {
                    epsg: self.epsg,
                    citation: self.citation.clone(),
                },
            ))
        }
    }
}

fn f64_tag(
    dec: &mut Decoder<Cursor<&[u8]>>,
    tag: Tag,
    name: &str,
) -> Result<Option<Vec<f64>>, String> {
    match dec.find_tag(tag) {
        Ok(Some(v)) => v
            .into_f64_vec()
            .map(Some)
            .map_err(|e| format!("{name} is not a list of numbers: {e}")),
        Ok(None) => Ok(None),
        Err(e) => Err(format!("cannot read {name}: {e}")),
    }
}

/// GeoKey directory entries `(key, location, count, value)` and the ASCII parameters.
type GeoKeys = (Vec<(u16, u16, u16, u16)>, String);

/// The GeoKeys as (key, value) pairs (short values only) and the ASCII parameters.
fn geokeys(dec: &mut Decoder<Cursor<&[u8]>>) -> Result<GeoKeys, String> {
    let dir = match dec.find_tag(Tag::GeoKeyDirectoryTag) {
        Ok(Some(v)) => v
            .into_u16_vec()
            .map_err(|e| format!("GeoKeyDirectory is not a list of shorts: {e}"))?,
        Ok(None) => return Ok((Vec::new(), String::new())),
        Err(e) => return Err(format!("cannot read the GeoKeyDirectory: {e}")),
    };
    let ascii = match dec.find_tag(Tag::GeoAsciiParamsTag) {
        Ok(Some(v)) => v.into_string().unwrap_or_default(),
        _ => String::new(),
    };
    let count = dir.get(3).copied().unwrap_or(0) as usize;
    let keys = dir
        .get(4..)
        .unwrap_or(&[])
        .chunks_exact(4)
        .take(count)
        .map(|k| (k[0], k[1], k[2], k[3]))
        .collect();
    Ok((keys, ascii))
}

fn georeferencing(dec: &mut Decoder<Cursor<&[u8]>>) -> Result<Option<Georef>, String> {
    let (keys, ascii) = geokeys(dec)?;
    let short = |id: u16| keys.iter().find(|k| k.0 == id && k.1 == 0).map(|k| k.3);
    let text = |id: u16| {
        keys.iter()
            .find(|k| k.0 == id && k.1 == Tag::GeoAsciiParamsTag.to_u16())
            .and_then(|k| ascii.get(k.3 as usize..(k.3 as usize + k.2 as usize)))
            .map(|s| s.trim_end_matches('|').to_owned())
    };
    let geographic = short(GT_MODEL_TYPE) == Some(2);
    if !geographic {
        if let Some(units) = short(PROJ_LINEAR_UNITS) {
            if units != LINEAR_METRE {
                return Err(format!(
                    "the projected CRS's linear unit is EPSG:{units}, not metres (EPSG:9001); \
                     reproject the file to metres"
                ));
            }
        }
    }
    // Pixel-is-point: the tiepoint is a pixel's centre; pixel-is-area (the default): its
    // north-west corner.
    let half = if short(GT_RASTER_TYPE) == Some(2) {
        0.0
    } else {
        0.5
    };
    let epsg = if geographic {
        short(GEOGRAPHIC_TYPE)
    } else {
        short(PROJECTED_CS_TYPE)
    }
    .filter(|&c| c != 0 && c != 32767);
    let citation = text(PCS_CITATION).or_else(|| text(GT_CITATION));
    let scale = f64_tag(dec, Tag::ModelPixelScaleTag, "ModelPixelScale")?;
    let tie = f64_tag(dec, Tag::ModelTiepointTag, "ModelTiepoint")?;
    let transform = f64_tag(dec, Tag::ModelTransformationTag, "ModelTransformation")?;
    let (corner, sx, sy) = match (scale, tie, transform) {
        (Some(s), Some(t), _) if s.len() >= 2 && t.len() >= 6 => {
            // Pixel (I, J) is at map (X, Y); pixel (0, 0)'s corner then follows.
            ([t[3] - t[0] * s[0], t[4] + t[1] * s[1]], s[0], s[1])
        }
        (_, _, Some(m)) if m.len() >= 16 => {
            if m[1] != 0.0 || m[4] != 0.0 {
                return Err(
                    "ModelTransformation rotates or shears the grid; only north-up \
                            grids are supported"
                        .into(),
                );
            }
            ([m[3], m[7]], m[0], -m[5])
        }
        (Some(_), Some(_), _) => return Err("ModelPixelScale or ModelTiepoint is too short".into()),
        _ => return Ok(None),
    };
    if !(sx > 0.0 && sy > 0.0 && sx.is_finite() && sy.is_finite()) {
        return Err(format!(
            "the pixel scale ({sx}, {sy}) is not positive: only north-up grids with positive \
             spacing are supported"
        ));
    }
    if !(corner[0].is_finite() && corner[1].is_finite()) {
        return Err("the tiepoint's map coordinates are not finite".into());
    }
    Ok(Some(Georef {
        nw_centre: [corner[0] + half * sx, corner[1] - half * sy],
        scale: [sx, sy],
        geographic,
        epsg,
        citation,
    }))
}
