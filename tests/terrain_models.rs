//! Terrain models from files: every GeoTIFF variant the reader takes (int16/uint16/int32/
//! float32/float64 samples; strips and tiles; none/Deflate/LZW/PackBits; GDAL_NODATA;
//! ModelPixelScale + ModelTiepoint and ModelTransformation; pixel-is-area and -point;
//! geographic degrees) written here with the `tiff` crate's encoder; ESRI ASCII grids; and
//! bad files — each a clear message, never a panic (proptest over mutated files).

use proptest::prelude::*;
use std::io::Cursor;
use tiff::encoder::colortype::{self, ColorType};
use tiff::encoder::compression::DeflateLevel;
use tiff::encoder::{Compression, TiffEncoder, TiffValue};
use tiff::tags::Tag;
use tumbleweed::terrain::dem::{metres_per_degree, Crs};
use tumbleweed::terrain::{ascii, geotiff, model, TerrainOptions};

const W: u32 = 9;
const H: u32 = 7;

/// Height of TIFF pixel (column c, row r from the north): an integer so every sample type
/// holds it exactly, different at every pixel.
fn pixel(c: u32, r: u32) -> f64 {
    (100 + c + 10 * r) as f64
}

#[derive(Clone, Copy, Debug)]
enum Placement {
    None,
    /// Pixel scale (2, 3), tiepoint pixel (0, 0) → (500 000, 4 100 000), pixel-is-area.
    Tiepoint,
    /// The same through ModelTransformation.
    Transformation,
    /// Tiepoint, pixel-is-point.
    PixelIsPoint,
    /// Geographic: 1/1200° posts, tiepoint (−84.4, 36.7).
    Geographic,
}

fn place<W2: std::io::Write + std::io::Seek, K: tiff::encoder::TiffKind>(
    dir: &mut tiff::encoder::DirectoryEncoder<'_, W2, K>,
    placement: Placement,
) {
    let keys = |model: u16, raster: u16| -> Vec<u16> {
        vec![1, 1, 0, 2, 1024, 0, 1, model, 1025, 0, 1, raster]
    };
    match placement {
        Placement::None => {}
        Placement::Tiepoint | Placement::PixelIsPoint => {
            dir.write_tag(Tag::ModelPixelScaleTag, &[2.0f64, 3.0, 0.0][..])
                .unwrap();
            dir.write_tag(
                Tag::ModelTiepointTag,
                &[0.0f64, 0.0, 0.0, 500_000.0, 4_100_000.0, 0.0][..],
            )
            .unwrap();
            let raster = if matches!(placement, Placement::PixelIsPoint) {
                2
            } else {
                1
            };
            dir.write_tag(Tag::GeoKeyDirectoryTag, &keys(1, raster)[..])
                .unwrap();
        }
        Placement::Transformation => {
            let m = [
                2.0f64,
                0.0,
                0.0,
                500_000.0,
                0.0,
                -3.0,
                0.0,
                4_100_000.0,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                1.0,
            ];
            dir.write_tag(Tag::ModelTransformationTag, &m[..]).unwrap();
        }
        Placement::Geographic => {
            let d = 1.0 / 1200.0;
            dir.write_tag(Tag::ModelPixelScaleTag, &[d, d, 0.0][..])
                .unwrap();
            dir.write_tag(
                Tag::ModelTiepointTag,
                &[0.0f64, 0.0, 0.0, -84.4, 36.7, 0.0][..],
            )
            .unwrap();
            dir.write_tag(Tag::GeoKeyDirectoryTag, &keys(2, 1)[..])
                .unwrap();
        }
    }
}

/// A GeoTIFF in strips of 2 rows, written by the `tiff` crate's encoder.
fn strips<C: ColorType>(
    convert: impl Fn(f64) -> C::Inner,
    compression: Compression,
    placement: Placement,
    nodata: Option<&str>,
) -> Vec<u8>
where
    [C::Inner]: TiffValue,
{
    let data: Vec<C::Inner> = (0..H)
        .flat_map(|r| (0..W).map(move |c| (c, r)))
        .map(|(c, r)| convert(pixel(c, r)))
        .collect();
    let mut buf = Cursor::new(Vec::new());
    {
        let mut enc = TiffEncoder::new(&mut buf)
            .unwrap()
            .with_compression(compression);
        let mut image = enc.new_image::<C>(W, H).unwrap();
        image.rows_per_strip(2).unwrap();
        place(image.encoder(), placement);
        if let Some(nd) = nodata {
            image.encoder().write_tag(Tag::GdalNodata, nd).unwrap();
        }
        image.write_data(&data).unwrap();
    }
    buf.into_inner()
}

/// A float32 GeoTIFF in 16 × 16 tiles (uncompressed), written tag by tag through the
/// encoder's directory API (its image encoder writes strips only).
fn tiled(placement: Placement) -> Vec<u8> {
    let (tw, th) = (16u32, 16u32);
    let mut buf = Cursor::new(Vec::new());
    {
        let mut enc = TiffEncoder::new(&mut buf).unwrap();
        let mut dir = enc.image_directory().unwrap();
        let mut offsets = Vec::new();
        let mut counts = Vec::new();
        for ty in 0..H.div_ceil(th) {
            for tx in 0..W.div_ceil(tw) {
                let mut tile = vec![0f32; (tw * th) as usize];
                for r in 0..th {
                    for c in 0..tw {
                        let (gc, gr) = (tx * tw + c, ty * th + r);
                        if gc < W && gr < H {
                            tile[(r * tw + c) as usize] = pixel(gc, gr) as f32;
                        }
                    }
                }
                offsets.push(dir.write_data(&tile[..]).unwrap() as u32);
                counts.push(tw * th * 4);
            }
        }
        dir.write_tag(Tag::ImageWidth, W).unwrap();
        dir.write_tag(Tag::ImageLength, H).unwrap();
        dir.write_tag(Tag::BitsPerSample, 32u16).unwrap();
        dir.write_tag(Tag::Compression, 1u16).unwrap();
        dir.write_tag(Tag::PhotometricInterpretation, 1u16).unwrap();
        dir.write_tag(Tag::SamplesPerPixel, 1u16).unwrap();
        dir.write_tag(Tag::SampleFormat, 3u16).unwrap();
        dir.write_tag(Tag::TileWidth, tw).unwrap();
        dir.write_tag(Tag::TileLength, th).unwrap();
        dir.write_tag(Tag::TileOffsets, &offsets[..]).unwrap();
        dir.write_tag(Tag::TileByteCounts, &counts[..]).unwrap();
        place(&mut dir, placement);
        dir.finish().unwrap();
    }
    buf.into_inner()
}

/// The grid read back: heights with rows from the south, and the placement.
fn assert_grid(bytes: &[u8], placement: Placement, what: &str) {
    let spacing = matches!(placement, Placement::None).then_some([1.5, 2.5]);
    let dem = geotiff::parse(bytes, spacing).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!((dem.nx, dem.ny), (W as usize, H as usize), "{what}");
    for j in 0..H {
        for i in 0..W {
            let h = dem.heights[(j * W + i) as usize];
            assert_eq!(h, pixel(i, H - 1 - j), "{what}: node ({i}, {j})");
        }
    }
    match placement {
        Placement::Tiepoint | Placement::Transformation => {
            assert_eq!(dem.spacing, [2.0, 3.0], "{what}");
            // South-west pixel's centre: corner + half a pixel, (H − 1) + ½ rows down.
            assert_eq!(
                dem.origin,
                [500_001.0, 4_100_000.0 - 1.5 - 3.0 * 6.0],
                "{what}"
            );
            assert!(matches!(dem.crs, Crs::Projected { .. }), "{what}");
        }
        Placement::PixelIsPoint => {
            assert_eq!(dem.origin, [500_000.0, 4_100_000.0 - 3.0 * 6.0], "{what}");
        }
        Placement::Geographic => {
            let d = 1.0 / 1200.0;
            let centre_lat = 36.7 - 0.5 * d - 3.0 * d;
            let [me, mn] = metres_per_degree(centre_lat);
            assert!((dem.spacing[0] - d * me).abs() < 1e-9, "{what}");
            assert!((dem.spacing[1] - d * mn).abs() < 1e-9, "{what}");
            let Crs::Geographic { centre, .. } = dem.crs else {
                panic!("{what}: geographic expected")
            };
            assert!((centre[1] - centre_lat).abs() < 1e-12);
            assert!((dem.origin[0] - (-84.4 + 0.5 * d)).abs() < 1e-12);
        }
        Placement::None => assert_eq!(dem.crs, Crs::None),
    }
}

#[test]
fn every_sample_format_and_compression() {
    let compressions = [
        ("none", Compression::Uncompressed),
        ("deflate", Compression::Deflate(DeflateLevel::Balanced)),
        ("lzw", Compression::Lzw),
        ("packbits", Compression::Packbits),
    ];
    for (name, comp) in compressions {
        let p = Placement::Tiepoint;
        assert_grid(
            &strips::<colortype::GrayI16>(|v| v as i16, comp, p, None),
            p,
            &format!("int16 {name}"),
        );
        assert_grid(
            &strips::<colortype::Gray16>(|v| v as u16, comp, p, None),
            p,
            &format!("uint16 {name}"),
        );
        assert_grid(
            &strips::<colortype::GrayI32>(|v| v as i32, comp, p, None),
            p,
            &format!("int32 {name}"),
        );
        assert_grid(
            &strips::<colortype::Gray32Float>(|v| v as f32, comp, p, None),
            p,
            &format!("float32 {name}"),
        );
        assert_grid(
            &strips::<colortype::Gray64Float>(|v| v, comp, p, None),
            p,
            &format!("float64 {name}"),
        );
    }
}

#[test]
fn tiles_and_every_placement() {
    for p in [
        Placement::Tiepoint,
        Placement::Transformation,
        Placement::PixelIsPoint,
        Placement::Geographic,
    ] {
        assert_grid(&tiled(p), p, &format!("tiled {p:?}"));
        assert_grid(
            &strips::<colortype::Gray32Float>(|v| v as f32, Compression::Uncompressed, p, None),
            p,
            &format!("strips {p:?}"),
        );
    }
}

#[test]
fn no_georeferencing_needs_the_spacing() {
    let bytes = strips::<colortype::GrayI16>(
        |v| v as i16,
        Compression::Uncompressed,
        Placement::None,
        None,
    );
    let err = geotiff::parse(&bytes, None).unwrap_err();
    assert!(
        err.contains("no georeferencing") && err.contains("spacing"),
        "{err}"
    );
    let dem = geotiff::parse(&bytes, Some([1.5, 2.5])).unwrap();
    assert_eq!(dem.spacing, [1.5, 2.5]);
    assert_grid(&bytes, Placement::None, "no placement");
}

/// Nodata (GDAL_NODATA = the value of TIFF pixel (4, 3)) becomes NaN; a model over it is
/// refused, naming the node; a window around it is fine.
#[test]
fn nodata_inside_and_outside_the_window() {
    let nd = pixel(4, 3);
    let bytes = strips::<colortype::GrayI16>(
        |v| v as i16,
        Compression::Uncompressed,
        Placement::Tiepoint,
        Some(&format!("{nd}")),
    );
    let mut dem = geotiff::parse(&bytes, None).unwrap();
    dem.source = "holes.tif".into();
    // Pixel (4, 3) from the north is node (4, H − 1 − 3) from the south.
    assert_eq!(dem.first_nodata(), Some((4, 3)));
    let err = model::build(dem.clone(), &TerrainOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("holes.tif: no data at node (4, 3)"),
        "{err}"
    );
    let window = TerrainOptions {
        window: Some([0, 0, 4, 7]),
        ..TerrainOptions::default()
    };
    let m = model::build(dem.clone(), &window).unwrap();
    assert_eq!(m.info.size, [4, 7]);
    let inside = TerrainOptions {
        window: Some([2, 1, 5, 5]),
        ..TerrainOptions::default()
    };
    let err = model::build(dem, &inside).unwrap_err().to_string();
    assert!(err.contains("inside the window"), "{err}");
}

#[test]
fn a_grid_smaller_than_4_by_4_is_refused() {
    let mut dem = geotiff::parse(&tiled(Placement::Tiepoint), None).unwrap();
    dem.source = "small.tif".into();
    let opts = TerrainOptions {
        window: Some([0, 0, 3, 7]),
        ..TerrainOptions::default()
    };
    let err = model::build(dem, &opts).unwrap_err().to_string();
    assert!(
        err.contains("3 × 7") && err.contains("at least 4 × 4"),
        "{err}"
    );
}

/// The model interpolates the heights at the nodes, the origin is the window's south-west
/// node, and the map origin moves with the window.
#[test]
fn model_interpolates_and_the_window_moves_the_origin() {
    let dem = geotiff::parse(&tiled(Placement::Tiepoint), None).unwrap();
    let m = model::build(
        dem.clone(),
        &TerrainOptions {
            window: Some([1, 2, 6, 5]),
            z_offset: Some(-100.0),
            ..TerrainOptions::default()
        },
    )
    .unwrap();
    assert_eq!(
        m.info.origin_map,
        [dem.origin[0] + 2.0, dem.origin[1] + 6.0]
    );
    for j in 0..5 {
        for i in 0..6 {
            let h = m.surface.spline().value(i as f64 * 2.0, j as f64 * 3.0);
            let expected = dem.heights[(j + 2) * W as usize + i + 1] - 100.0;
            assert!(
                (h - expected).abs() < 1e-10,
                "({i}, {j}): {h} vs {expected}"
            );
        }
    }
    assert_eq!(m.info.map_to_model(m.info.origin_map), [0.0, 0.0]);
}

#[test]
fn esri_ascii_grid() {
    let text =
        "ncols 5\nnrows 4\nxllcorner 1000\nyllcorner 2000\ncellsize 10\nNODATA_value -9999\n\
                1 2 3 4 5\n6 7 8 9 10\n11 12 13 14 15\n16 17 18 19 -9999\n";
    let dem = ascii::parse(text).unwrap();
    assert_eq!((dem.nx, dem.ny), (5, 4));
    // The last line is the southern row.
    assert_eq!(&dem.heights[0..4], &[16.0, 17.0, 18.0, 19.0]);
    assert!(dem.heights[4].is_nan());
    assert_eq!(&dem.heights[15..20], &[1.0, 2.0, 3.0, 4.0, 5.0]);
    assert_eq!(dem.origin, [1005.0, 2005.0]);
    assert_eq!(dem.spacing, [10.0, 10.0]);
    let err =
        ascii::parse("ncols 5\nnrows 4\ncellsize 1\nxllcorner 0\nyllcorner 0\n1 2 3").unwrap_err();
    assert!(err.contains("3 samples for 5 columns × 4 rows"), "{err}");
}

/// An ASCII grid's `.prj` (ESRI's WKT): geographic degrees are converted to local metres as
/// for a GeoTIFF, a projected system in metres is kept (with its EPSG code and name), one in
/// feet or a file that is no WKT is an error naming the `.prj`; without one the grid is in
/// projected metres.
#[test]
fn esri_ascii_grid_with_a_prj() {
    let dir = std::env::temp_dir().join(format!("tumbleweed-prj-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let asc = dir.join("g.asc");
    let mut text =
        String::from("ncols 6\nnrows 5\nxllcenter -84.2\nyllcenter 36.1\ncellsize 0.001\n");
    for r in 0..5 {
        let row: Vec<String> = (0..6).map(|c| format!("{}", 100 + 7 * r + c)).collect();
        text.push_str(&row.join(" "));
        text.push('\n');
    }
    std::fs::write(&asc, &text).unwrap();
    let source = asc.display().to_string();
    let read = || model::read_dem(&source, None);
    let dem = read().unwrap();
    assert!(matches!(dem.crs, Crs::Projected { epsg: None, .. }));
    assert_eq!(dem.spacing, [0.001, 0.001]);
    let prj = dir.join("g.prj");
    std::fs::write(
        &prj,
        r#"GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433],AUTHORITY["EPSG","4326"]]"#,
    )
    .unwrap();
    let dem = read().unwrap();
    let centre = [-84.2 + 2.5 * 0.001, 36.1 + 2.0 * 0.001];
    let [me, mn] = metres_per_degree(centre[1]);
    match &dem.crs {
        Crs::Geographic {
            epsg,
            centre: c,
            degrees_per_node,
        } => {
            assert_eq!(*epsg, Some(4326));
            assert!((c[0] - centre[0]).abs() < 1e-12 && (c[1] - centre[1]).abs() < 1e-12);
            assert_eq!(*degrees_per_node, [0.001, 0.001]);
        }
        other => panic!("{other:?}"),
    }
    assert!(
        (dem.spacing[0] - 0.001 * me).abs() < 1e-9 && (dem.spacing[1] - 0.001 * mn).abs() < 1e-9
    );
    std::fs::write(
        &prj,
        r#"PROJCS["WGS_1984_UTM_Zone_16N",GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["False_Easting",500000.0],PARAMETER["Central_Meridian",-87.0],PARAMETER["Scale_Factor",0.9996],PARAMETER["Latitude_Of_Origin",0.0],UNIT["Meter",1.0],AUTHORITY["EPSG","32616"]]"#,
    )
    .unwrap();
    let dem = read().unwrap();
    match &dem.crs {
        Crs::Projected { epsg, citation } => {
            assert_eq!(*epsg, Some(32616));
            assert_eq!(citation.as_deref(), Some("WGS_1984_UTM_Zone_16N"));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(dem.spacing, [0.001, 0.001]);
    std::fs::write(
        &prj,
        r#"PROJCS["NAD_1983_StatePlane_Tennessee_FIPS_4100_Feet",GEOGCS["GCS_North_American_1983",UNIT["Degree",0.0174532925199433]],PROJECTION["Lambert_Conformal_Conic"],UNIT["Foot_US",0.3048006096012192]]"#,
    )
    .unwrap();
    let err = read().unwrap_err().to_string();
    assert!(
        err.contains("g.prj") && err.contains("Foot_US") && err.contains("not metres"),
        "{err}"
    );
    std::fs::write(&prj, "Projection GEOGRAPHIC\nDatum WGS84\nUnits DD\n").unwrap();
    let err = read().unwrap_err().to_string();
    assert!(
        err.contains("g.prj") && err.contains("well-known text"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_files_get_clear_messages() {
    let good = strips::<colortype::GrayI16>(
        |v| v as i16,
        Compression::Deflate(DeflateLevel::Balanced),
        Placement::Tiepoint,
        None,
    );
    // Truncated.
    for len in [0, 4, 8, 40, good.len() / 2, good.len() - 3] {
        let err = geotiff::parse(&good[..len], None).unwrap_err();
        assert!(!err.is_empty(), "truncated to {len}");
    }
    // Not a TIFF.
    let err = geotiff::parse(b"GIF89a not a tiff at all", None).unwrap_err();
    assert!(err.starts_with("not a readable TIFF"), "{err}");
    // Unsupported compression: JPEG (7) written into the Compression tag.
    let jpeg = set_short_tag(&good, 259, 7);
    let err = geotiff::parse(&jpeg, None).unwrap_err();
    assert!(
        err.to_lowercase().contains("compression") || err.contains("unsupported"),
        "{err}"
    );
    // Unsupported sample format: RGB.
    let rgb = {
        let mut buf = Cursor::new(Vec::new());
        TiffEncoder::new(&mut buf)
            .unwrap()
            .write_image::<colortype::RGB8>(4, 4, &[0u8; 48])
            .unwrap();
        buf.into_inner()
    };
    let err = geotiff::parse(&rgb, None).unwrap_err();
    assert!(err.contains("one sample per pixel"), "{err}");
    // Half floats: sample format float, 16 bits.
    let half = set_short_tag(&set_short_tag(&good, 339, 3), 258, 16);
    let err = geotiff::parse(&half, None).unwrap_err();
    assert!(!err.is_empty());
}

/// `bytes` with the SHORT tag `tag`'s value replaced (little-endian, first IFD).
fn set_short_tag(bytes: &[u8], tag: u16, value: u16) -> Vec<u8> {
    let mut out = bytes.to_vec();
    assert_eq!(&out[0..2], b"II");
    let ifd = u32::from_le_bytes(out[4..8].try_into().unwrap()) as usize;
    let n = u16::from_le_bytes(out[ifd..ifd + 2].try_into().unwrap()) as usize;
    for k in 0..n {
        let e = ifd + 2 + 12 * k;
        if u16::from_le_bytes(out[e..e + 2].try_into().unwrap()) == tag {
            out[e + 8..e + 10].copy_from_slice(&value.to_le_bytes());
            return out;
        }
    }
    panic!("no tag {tag}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    /// Any mutation of a valid file — bytes flipped, the file cut — is read or refused with a
    /// message, never a panic; what is read is a grid of the size it claims.
    #[test]
    fn mutated_files_never_panic(
        flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..12),
        cut in any::<prop::sample::Index>(),
        tiles in any::<bool>(),
    ) {
        let mut bytes = if tiles {
            tiled(Placement::Tiepoint)
        } else {
            strips::<colortype::GrayI16>(|v| v as i16, Compression::Lzw, Placement::Geographic, Some("-32768"))
        };
        for (at, v) in flips {
            let k = at.index(bytes.len());
            bytes[k] = v;
        }
        let len = cut.index(bytes.len() + 1).max(bytes.len() * 3 / 4);
        bytes.truncate(len);
        if let Ok(dem) = geotiff::parse(&bytes, None) {
            prop_assert_eq!(dem.heights.len(), dem.nx * dem.ny);
            let _ = model::build(dem, &TerrainOptions::default());
        }
    }
}

/// A geographic GeoTIFF of another body (Mars, the ellipsoid a sphere of 3396.19 km given by
/// GeogSemiMajorAxis and GeogInvFlattening = 0, as GDAL writes it): its metres per degree are
/// Mars's, not the Earth's.
#[test]
fn a_geographic_mars_grid_takes_the_body_s_radius() {
    let (w, h, d) = (8u32, 6u32, 1.0 / 256.0);
    let mut bytes = Vec::new();
    {
        let mut enc = TiffEncoder::new(Cursor::new(&mut bytes)).unwrap();
        let mut image = enc.new_image::<colortype::Gray32Float>(w, h).unwrap();
        let dir = image.encoder();
        dir.write_tag(Tag::ModelPixelScaleTag, &[d, d, 0.0][..])
            .unwrap();
        dir.write_tag(
            Tag::ModelTiepointTag,
            &[0.0f64, 0.0, 0.0, 137.4, -4.6, 0.0][..],
        )
        .unwrap();
        let keys: Vec<u16> = vec![
            1, 1, 0, 4, 1024, 0, 1, 2, 1025, 0, 1, 1, 2057, 34736, 1, 0, 2059, 34736, 1, 1,
        ];
        dir.write_tag(Tag::GeoKeyDirectoryTag, &keys[..]).unwrap();
        dir.write_tag(Tag::GeoDoubleParamsTag, &[3_396_190.0f64, 0.0][..])
            .unwrap();
        let data: Vec<f32> = (0..w * h).map(|k| k as f32).collect();
        image.write_data(&data).unwrap();
    }
    let dem = geotiff::parse(&bytes, None).unwrap();
    let Crs::Geographic { centre, .. } = dem.crs else {
        panic!("geographic, not {:?}", dem.crs)
    };
    let per_degree = std::f64::consts::PI / 180.0 * 3_396_190.0;
    let east = d * per_degree * centre[1].to_radians().cos();
    assert!(
        (dem.spacing[0] - east).abs() < 1e-9 * east,
        "{:?}",
        dem.spacing
    );
    assert!(
        (dem.spacing[1] - d * per_degree).abs() < 1e-9,
        "{:?}",
        dem.spacing
    );
}

/// A file of a format only GDAL reads (a PDS3 `.IMG`): without the `gdal` feature the error
/// says how to read it, with it GDAL's refusal of this non-image; either names the file.
#[test]
fn a_gdal_format_names_the_file_and_how_to_read_it() {
    let dir = tempfile::tempdir().unwrap();
    let img = dir.path().join("DTEEC_000000_0000.IMG");
    std::fs::write(&img, "PDS_VERSION_ID = nothing useful").unwrap();
    let err = model::read_dem(img.to_str().unwrap(), None)
        .unwrap_err()
        .to_string();
    assert!(err.contains("DTEEC_000000_0000.IMG"), "{err}");
    assert!(err.contains("GDAL"), "{err}");
}
