//! GeoTIFF elevation grids through the `tiff` crate: one sample per pixel of int8/16/32,
//! uint8/16/32, float32 or float64, in strips or tiles, uncompressed, Deflate, LZW or
//! PackBits; nodata from `GDAL_NODATA`; placement from `ModelPixelScale` + `ModelTiepoint`
//! or from `ModelTransformation` (north up, no rotation), pixel-is-area or pixel-is-point.
//!
//! TIFF rows run from the north; the grid's rows run from the south (row `j` is TIFF row
//! `height − 1 − j`).

use crate::dem::{Dem, Placement};
use std::io::{Cursor, Read, Seek};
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
/// The ellipsoid's semi-major and semi-minor axes and inverse flattening (GeoDoubleParams).
const GEOG_SEMI_MAJOR: u16 = 2057;
const GEOG_SEMI_MINOR: u16 = 2058;
const GEOG_INV_FLATTENING: u16 = 2059;
/// Semi-major axes (m) within this of WGS 84's are the Earth (see [`Placement::ellipsoid`]).
const EARTH_TOLERANCE: f64 = 10_000.0;
/// `ProjLinearUnits` codes: metre, foot, US survey foot.
const LINEAR_METRE: u16 = 9001;

/// Largest grid read (samples): 2³¹, 17 GB as f64 heights — beyond any machine this runs on
/// well before, but a corrupt header claiming 10¹² pixels gets a message, not an abort.
const MAX_SAMPLES: u64 = 1 << 31;

/// Reads a GeoTIFF held in memory (see [`read`]).
pub fn parse(bytes: &[u8], spacing: Option<[f64; 2]>) -> Result<Dem, String> {
    read(Cursor::new(bytes), spacing)
}

/// Reads a GeoTIFF from `reader`, strip by strip (or tile by tile) straight into the heights:
/// besides the grid of `f64` heights only one decoded strip or tile is alive at a time, so a
/// 6000 × 15000 float32 file needs its 720 MB of heights and little more. `spacing` (m) is
/// used when the file has no georeferencing (and overrides it otherwise).
pub fn read<R: Read + Seek>(reader: R, spacing: Option<[f64; 2]>) -> Result<Dem, String> {
    let mut limits = Limits::default();
    // One strip or tile is decoded at a time; a chunk larger than this is refused.
    limits.decoding_buffer_size = 1 << 30;
    limits.intermediate_buffer_size = 1 << 30;
    limits.ifd_value_size = 64 << 20;
    let mut dec = Decoder::new(reader)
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
    let (nx, ny) = (w as usize, h as usize);
    let heights = decode_chunks(&mut dec, nx, ny, nodata)?;
    Dem::placed(nx, ny, heights, georef, spacing)
}

/// Decodes every strip or tile in turn into the heights (rows from the south), nodata and
/// non-finite samples as NaN. The grid is allocated zeroed (pages the system hands out on
/// first write, so a corrupt header claiming a huge image fails at its first missing chunk
/// without touching the memory), and every pixel is written by the one chunk holding it.
fn decode_chunks<R: Read + Seek>(
    dec: &mut Decoder<R>,
    nx: usize,
    ny: usize,
    nodata: Option<f64>,
) -> Result<Vec<f64>, String> {
    let (cw, ch) = dec.chunk_dimensions();
    let (cw, ch) = (cw as usize, ch as usize);
    if cw == 0 || ch == 0 {
        return Err(format!("the strips or tiles are {cw} × {ch} pixels"));
    }
    let across = nx.div_ceil(cw);
    let chunks = across * ny.div_ceil(ch);
    let mut heights = vec![0.0f64; nx * ny];
    for k in 0..chunks {
        let (c0, r0) = ((k % across) * cw, (k / across) * ch);
        let (width, rows) = (cw.min(nx - c0), ch.min(ny - r0));
        let chunk = dec
            .read_chunk(k as u32)
            .map_err(|e| format!("cannot decode strip or tile {k} of {chunks}: {e}"))?;
        let at = Chunk {
            index: k,
            c0,
            r0,
            width,
            rows,
        };
        let h = &mut heights;
        match &chunk {
            DecodingResult::U8(v) => place(h, nx, ny, at, v, nodata),
            DecodingResult::U16(v) => place(h, nx, ny, at, v, nodata),
            DecodingResult::U32(v) => place(h, nx, ny, at, v, nodata),
            DecodingResult::I8(v) => place(h, nx, ny, at, v, nodata),
            DecodingResult::I16(v) => place(h, nx, ny, at, v, nodata),
            DecodingResult::I32(v) => place(h, nx, ny, at, v, nodata),
            DecodingResult::F32(v) => place(h, nx, ny, at, v, nodata),
            DecodingResult::F64(v) => place(h, nx, ny, at, v, nodata),
            _ => Err(
                "unsupported sample format (supported: int8/16/32, uint8/16/32, \
                      float32, float64)"
                    .into(),
            ),
        }?;
    }
    Ok(heights)
}

/// Where a decoded strip or tile goes: its index, first column and first row (TIFF rows, from
/// the north), and its size without padding.
#[derive(Clone, Copy, Debug)]
struct Chunk {
    index: usize,
    c0: usize,
    r0: usize,
    width: usize,
    rows: usize,
}

/// Writes the samples of one chunk (rows of `at.width`) into the heights (rows from the
/// south), nodata and non-finite samples as NaN.
fn place<V: Copy + Into<f64>>(
    heights: &mut [f64],
    nx: usize,
    ny: usize,
    at: Chunk,
    samples: &[V],
    nodata: Option<f64>,
) -> Result<(), String> {
    let Chunk {
        index,
        c0,
        r0,
        width,
        rows,
    } = at;
    if samples.len() < width * rows {
        return Err(format!(
            "strip or tile {index} has {} samples for {width} × {rows} pixels",
            samples.len()
        ));
    }
    for (r, row) in samples.chunks_exact(width).take(rows).enumerate() {
        // TIFF row r0 + r from the north is grid row ny − 1 − r0 − r from the south.
        let out = (ny - 1 - r0 - r) * nx + c0;
        for (h, &v) in heights[out..out + width].iter_mut().zip(row) {
            let v: f64 = v.into();
            *h = if Some(v) == nodata || !v.is_finite() {
                f64::NAN
            } else {
                v
            };
        }
    }
    Ok(())
}

fn f64_tag(
    dec: &mut Decoder<impl Read + Seek>,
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
fn geokeys(dec: &mut Decoder<impl Read + Seek>) -> Result<GeoKeys, String> {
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

fn georeferencing(dec: &mut Decoder<impl Read + Seek>) -> Result<Option<Placement>, String> {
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
    let ellipsoid = if geographic {
        ellipsoid(dec, &keys)?
    } else {
        None
    };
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
    Ok(Some(Placement {
        nw_centre: [corner[0] + half * sx, corner[1] - half * sy],
        scale: [sx, sy],
        geographic,
        epsg,
        citation,
        ellipsoid,
    }))
}

/// The body's ellipsoid from the GeoKeys that give its axes (a Mars or Moon grid in degrees),
/// `None` for the Earth's or when the file gives none (then WGS 84's).
fn ellipsoid(
    dec: &mut Decoder<impl Read + Seek>,
    keys: &[(u16, u16, u16, u16)],
) -> Result<Option<[f64; 2]>, String> {
    let doubles = f64_tag(dec, Tag::GeoDoubleParamsTag, "GeoDoubleParams")?.unwrap_or_default();
    let double = |id: u16| {
        keys.iter()
            .find(|k| k.0 == id && k.1 == Tag::GeoDoubleParamsTag.to_u16())
            .and_then(|k| doubles.get(k.3 as usize).copied())
    };
    let Some(a) = double(GEOG_SEMI_MAJOR) else {
        return Ok(None);
    };
    let b = match (double(GEOG_SEMI_MINOR), double(GEOG_INV_FLATTENING)) {
        (Some(b), _) => b,
        (None, Some(inv_f)) if inv_f != 0.0 => a * (1.0 - 1.0 / inv_f),
        // An inverse flattening of 0 (or none) is a sphere.
        _ => a,
    };
    if !(a.is_finite() && b.is_finite() && a > 0.0 && b > 0.0 && b <= a) {
        return Err(format!(
            "the geographic CRS's ellipsoid (semi-major axis {a} m, semi-minor {b} m) is not \
             an ellipsoid"
        ));
    }
    Ok(((a - 6_378_137.0).abs() > EARTH_TOLERANCE).then_some([a, b]))
}
