//! The `gdal` feature: files read through GDAL in process.
//!
//! - GeoTIFF through GDAL gives exactly what the pure-Rust reader gives (the shipped DEM, and
//!   GDAL's own rewrites of it: Deflate, LZW with a predictor, tiled, int32, float64, a
//!   nodata value): the same size, every height bit for bit, spacing, origin and CRS.
//! - Formats only GDAL reads: an ISIS3 cube and a PDS4 product that GDAL writes from the
//!   shipped DEM read back to its heights and placement (as the equirectangular projection
//!   those drivers store a geographic grid in); a PDS3 `.IMG` with a detached label
//!   as HiRISE DTMs come (equirectangular on Mars, metres) reads to its heights, spacing and a
//!   projected CRS.
//! - Bad input: a missing file, a file GDAL does not know, a three-band image — each an error
//!   that says what is wrong.
//!
//! Run with `cargo test --release -p tumbleweed-terrain --features gdal` (Debian's
//! `libgdal-dev`; `.ci/check-terrain` does it). Built without the feature, the one test here
//! says it skipped — and with `TUMBLEWEED_REQUIRE_SERVICES=1` it checks that GDAL's library is
//! installed, so that `.ci/check-terrain` can run the real ones.

#[cfg(not(feature = "gdal"))]
#[test]
fn gdal_reader() {
    if tumbleweed_testkit::services_required() {
        let found = std::process::Command::new("pkg-config")
            .args(["--exists", "gdal"])
            .status()
            .is_ok_and(|s| s.success());
        assert!(
            found,
            "gdal_reader: GDAL's library is not installed (pkg-config finds no gdal): \
             .ci/check-terrain cannot test the `gdal` feature (TUMBLEWEED_REQUIRE_SERVICES=1)"
        );
    }
    tumbleweed_testkit::say_skipped(
        "gdal_reader",
        "built without the `gdal` feature; the GDAL tests run with \
         `cargo test --release -p tumbleweed-terrain --features gdal` (.ci/check-terrain)",
    );
}

#[cfg(feature = "gdal")]
mod with_gdal {
    use gdal::raster::RasterCreationOptions;
    use gdal::{Dataset, DriverManager};
    use std::path::{Path, PathBuf};
    use tumbleweed_terrain::{geotiff, Crs, Dem};

    fn shipped() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/jacksboro.tif")
    }

    /// A fresh folder for one test's files.
    fn folder(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "tumbleweed-terrain-gdal-{name}-{}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("a temporary folder");
        dir
    }

    fn pure_rust(path: &Path) -> Dem {
        let file = std::fs::File::open(path).expect("the file opens");
        geotiff::read(std::io::BufReader::new(file), None)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    }

    fn through_gdal(path: &Path) -> Dem {
        tumbleweed_terrain::gdal::read(path, None)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    }

    /// Heights bit for bit (NaN where either has no data), size, and placement.
    fn assert_same_grid(got: &Dem, want: &Dem, what: &str, origin_tolerance: f64) {
        assert_eq!((got.nx, got.ny), (want.nx, want.ny), "{what}: size");
        let differ = got
            .heights
            .iter()
            .zip(&want.heights)
            .position(|(a, b)| a.to_bits() != b.to_bits() && !(a.is_nan() && b.is_nan()));
        assert_eq!(differ, None, "{what}: the first height that differs");
        for k in 0..2 {
            assert!(
                (got.spacing[k] - want.spacing[k]).abs() <= 1e-12 * want.spacing[k],
                "{what}: spacing {:?} vs {:?}",
                got.spacing,
                want.spacing
            );
            assert!(
                (got.origin[k] - want.origin[k]).abs() <= origin_tolerance,
                "{what}: origin {:?} vs {:?}",
                got.origin,
                want.origin
            );
        }
    }

    /// GeoTIFF: GDAL and the pure-Rust reader give the same grid — the shipped file and
    /// GDAL's rewrites of it in the layouts and sample types GDAL writes.
    #[test]
    fn geotiff_through_gdal_equals_the_pure_rust_reader() {
        let original = shipped();
        let want = pure_rust(&original);
        let got = through_gdal(&original);
        assert_same_grid(&got, &want, "jacksboro.tif", 0.0);
        assert_eq!(got.crs, want.crs, "jacksboro.tif: CRS");
        assert!(matches!(got.crs, Crs::Geographic { .. }), "{:?}", got.crs);

        let dir = folder("geotiff");
        let source = Dataset::open(&original).expect("GDAL opens the shipped DEM");
        let gtiff = DriverManager::get_driver_by_name("GTiff").expect("GDAL has GTiff");
        let variants: &[(&str, &[&str])] = &[
            ("deflate", &["COMPRESS=DEFLATE"]),
            ("lzw", &["COMPRESS=LZW", "PREDICTOR=2"]),
            ("packbits", &["COMPRESS=PACKBITS"]),
            ("tiled", &["TILED=YES", "BLOCKXSIZE=64", "BLOCKYSIZE=32"]),
        ];
        for (name, options) in variants {
            let file = dir.join(format!("{name}.tif"));
            let options = RasterCreationOptions::from_iter(options.iter().copied());
            source
                .create_copy(&gtiff, &file, &options)
                .unwrap_or_else(|e| panic!("{name}: GDAL writes it: {e}"));
            let (g, r) = (through_gdal(&file), pure_rust(&file));
            assert_same_grid(&g, &r, name, 0.0);
            assert_eq!(g.crs, r.crs, "{name}: CRS");
            assert_same_grid(&g, &want, name, 0.0);
        }
        // Other sample types, and a nodata value (one of the DEM's heights, so that some
        // nodes have none).
        let hole = want.heights[want.nx * 10 + 20];
        for name in ["float64", "int32", "float32"] {
            let file = dir.join(format!("{name}.tif"));
            match name {
                "float64" => convert::<f64>(&source, &file, None),
                "int32" => convert::<i32>(&source, &file, Some(hole)),
                _ => convert::<f32>(&source, &file, Some(hole)),
            }
            let (g, r) = (through_gdal(&file), pure_rust(&file));
            assert_same_grid(&g, &r, name, 0.0);
            assert_eq!(g.crs, r.crs, "{name}: CRS");
            if name != "float64" {
                let holes = want.heights.iter().filter(|&&h| h == hole).count();
                assert!(holes > 0);
                assert_eq!(
                    g.heights.iter().filter(|h| h.is_nan()).count(),
                    holes,
                    "{name}"
                );
            } else {
                assert_same_grid(&g, &want, name, 0.0);
            }
        }
        let _ = std::fs::remove_dir_all(dir);
    }

    /// Writes `source` as a GeoTIFF of samples `T` (GDAL converts) with an optional nodata
    /// value.
    fn convert<T: gdal::raster::GdalType + Copy>(
        source: &Dataset,
        file: &Path,
        nodata: Option<f64>,
    ) {
        let band = source.rasterband(1).expect("band 1");
        let (w, h) = source.raster_size();
        let mut data = band
            .read_as::<T>((0, 0), (w, h), (w, h), None)
            .expect("GDAL reads the band");
        let gtiff = DriverManager::get_driver_by_name("GTiff").expect("GDAL has GTiff");
        let mut out = gtiff
            .create_with_band_type::<T, _>(file, w, h, 1)
            .expect("GDAL creates the file");
        out.set_geo_transform(&source.geo_transform().expect("a geotransform"))
            .expect("sets the geotransform");
        out.set_spatial_ref(&source.spatial_ref().expect("a CRS"))
            .expect("sets the CRS");
        let mut band_out = out.rasterband(1).expect("band 1");
        band_out.set_no_data_value(nodata).expect("sets nodata");
        band_out
            .write((0, 0), (w, h), &mut data)
            .expect("GDAL writes the band");
    }

    /// ISIS3 and PDS4, as GDAL writes them from the shipped DEM, read back to its heights and
    /// placement (these formats cannot be read without GDAL).
    #[test]
    fn isis3_and_pds4_read_through_gdal() {
        let original = shipped();
        let want = pure_rust(&original);
        let source = Dataset::open(&original).expect("GDAL opens the shipped DEM");
        let dir = folder("planetary");
        for (driver, file) in [("ISIS3", "dem.cub"), ("PDS4", "dem.xml")] {
            let file = dir.join(file);
            let d = DriverManager::get_driver_by_name(driver).expect("GDAL has the driver");
            source
                .create_copy(&d, &file, &RasterCreationOptions::new())
                .unwrap_or_else(|e| panic!("GDAL writes {driver}: {e}"));
            let got = through_gdal(&file);
            assert_eq!((got.nx, got.ny), (want.nx, want.ny), "{driver}: size");
            assert!(got.heights == want.heights, "{driver}: heights");
            // Both drivers store a geographic grid as an equirectangular projection with its
            // standard parallel at the equator, in metres of the ellipsoid's equator: those
            // metres are the file's, used as they are.
            assert!(
                matches!(got.crs, Crs::Projected { .. }),
                "{driver}: {:?}",
                got.crs
            );
            let metres_per_degree = std::f64::consts::PI / 180.0 * 6_378_137.0;
            let Crs::Geographic {
                degrees_per_node, ..
            } = want.crs
            else {
                panic!("the shipped DEM is geographic")
            };
            for (k, degrees) in degrees_per_node.iter().enumerate() {
                let spacing = degrees * metres_per_degree;
                assert!(
                    (got.spacing[k] - spacing).abs() < 1e-9 * spacing,
                    "{driver}"
                );
                let origin = want.origin[k] * metres_per_degree;
                assert!(
                    (got.origin[k] - origin).abs() < 1e-6,
                    "{driver}: {:?}",
                    got.origin
                );
            }
        }
        let _ = std::fs::remove_dir_all(dir);
    }

    /// A PDS3 DTM as HiRISE ships them: a detached label, 32-bit little-endian reals, an
    /// equirectangular projection on Mars in metres. GDAL gives its heights, its 1 m spacing
    /// and a projected CRS; missing data comes out as NaN.
    #[test]
    fn pds3_dtm_with_a_detached_label() {
        let dir = folder("pds3");
        let (w, h) = (7usize, 5usize);
        let missing = f32::from_bits(0xFF7F_FFFB);
        let height = |c: usize, r: usize| -2500.0 + c as f32 * 0.5 - r as f32 * 0.25;
        let mut raw = Vec::new();
        for r in 0..h {
            for c in 0..w {
                let v = if (c, r) == (3, 2) {
                    missing
                } else {
                    height(c, r)
                };
                raw.extend_from_slice(&v.to_le_bytes());
            }
        }
        std::fs::write(dir.join("DTM.IMG"), raw).unwrap();
        let label = format!(
            "PDS_VERSION_ID = PDS3\r\n\
             RECORD_TYPE = FIXED_LENGTH\r\n\
             RECORD_BYTES = {rb}\r\n\
             FILE_RECORDS = {h}\r\n\
             ^IMAGE = \"DTM.IMG\"\r\n\
             OBJECT = IMAGE\r\n\
             LINES = {h}\r\n\
             LINE_SAMPLES = {w}\r\n\
             BANDS = 1\r\n\
             SAMPLE_TYPE = PC_REAL\r\n\
             SAMPLE_BITS = 32\r\n\
             MISSING_CONSTANT = 16#FF7FFFFB#\r\n\
             END_OBJECT = IMAGE\r\n\
             OBJECT = IMAGE_MAP_PROJECTION\r\n\
             MAP_PROJECTION_TYPE = \"EQUIRECTANGULAR\"\r\n\
             A_AXIS_RADIUS = 3396.19 <KM>\r\n\
             B_AXIS_RADIUS = 3396.19 <KM>\r\n\
             C_AXIS_RADIUS = 3396.19 <KM>\r\n\
             COORDINATE_SYSTEM_NAME = PLANETOCENTRIC\r\n\
             POSITIVE_LONGITUDE_DIRECTION = EAST\r\n\
             CENTER_LATITUDE = 0.0 <DEG>\r\n\
             CENTER_LONGITUDE = 180.0 <DEG>\r\n\
             LINE_PROJECTION_OFFSET = 100.5 <PIXEL>\r\n\
             SAMPLE_PROJECTION_OFFSET = -50.5 <PIXEL>\r\n\
             MAP_SCALE = 1.0 <METERS/PIXEL>\r\n\
             END_OBJECT = IMAGE_MAP_PROJECTION\r\n\
             END\r\n",
            rb = 4 * w,
        );
        let lbl = dir.join("DTM.LBL");
        std::fs::write(&lbl, label).unwrap();
        let dem = through_gdal(&lbl);
        assert_eq!((dem.nx, dem.ny), (w, h));
        for j in 0..h {
            for i in 0..w {
                // Grid row j from the south is file line h − 1 − j.
                let (c, r) = (i, h - 1 - j);
                let got = dem.heights[j * w + i];
                if (c, r) == (3, 2) {
                    assert!(got.is_nan(), "the missing constant is no data, not {got}");
                } else {
                    assert_eq!(got, f64::from(height(c, r)), "node ({i}, {j})");
                }
            }
        }
        assert_eq!(dem.spacing, [1.0, 1.0]);
        assert!(matches!(dem.crs, Crs::Projected { .. }), "{:?}", dem.crs);
        assert!(dem.origin.iter().all(|o| o.is_finite()), "{:?}", dem.origin);
        let _ = std::fs::remove_dir_all(dir);
    }

    /// A missing file, a file that is no raster, and an RGB image: errors saying so.
    #[test]
    fn bad_files_are_errors() {
        let dir = folder("bad");
        let err = tumbleweed_terrain::gdal::read(&dir.join("none.img"), None).unwrap_err();
        assert!(err.contains("GDAL cannot open it"), "{err}");
        let text = dir.join("notes.img");
        std::fs::write(&text, "not an image at all").unwrap();
        let err = tumbleweed_terrain::gdal::read(&text, None).unwrap_err();
        assert!(err.contains("GDAL cannot open it"), "{err}");
        let rgb = dir.join("rgb.tif");
        let gtiff = DriverManager::get_driver_by_name("GTiff").unwrap();
        drop(gtiff.create_with_band_type::<u8, _>(&rgb, 8, 8, 3).unwrap());
        let err = tumbleweed_terrain::gdal::read(&rgb, None).unwrap_err();
        assert!(err.contains("3 raster bands"), "{err}");
        let _ = std::fs::remove_dir_all(dir);
    }
}
