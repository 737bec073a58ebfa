//! GDAL-written files read as the original: `gdal_translate` (Debian's `gdal-bin`, installed
//! by `.ci/services-gdal.sh`) rewrites the shipped DEM as GDAL writes GeoTIFF — Deflate, LZW,
//! PackBits, tiled, int32/float32/float64 samples — and as an ESRI ASCII grid, and each reads
//! back to the same grid: size, every height bit for bit, spacing, origin and CRS. (GDAL's
//! other formats — PDS3, PDS4, ISIS3 — reach the program the same way: `gdal_translate -of
//! GTiff in.IMG out.tif`.) Without `gdal_translate` the test says it skipped, unless
//! `TUMBLEWEED_REQUIRE_SERVICES=1`, where that is a failure.

use std::path::Path;
use std::process::Command;

use tumbleweed::terrain::model::read_dem;
use tumbleweed_testkit::skip;

fn have_gdal() -> bool {
    Command::new("gdal_translate")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

fn translate(args: &[&str], from: &Path, to: &Path) {
    let out = Command::new("gdal_translate")
        .args(["-q"])
        .args(args)
        .arg(from)
        .arg(to)
        .output()
        .expect("gdal_translate runs");
    assert!(
        out.status.success(),
        "gdal_translate {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn gdal_written_files_read_as_the_original() {
    if !have_gdal() {
        skip(
            "gdal_written_files_read_as_the_original",
            "gdal_translate not found (install Debian's gdal-bin, or run .ci/services-gdal.sh start)");
        return;
    }
    let original = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/jacksboro.tif");
    let want = read_dem(original.to_str().unwrap(), None).expect("the shipped DEM reads");
    let dir = std::env::temp_dir().join(format!("tumbleweed-gdal-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let variants: &[(&str, &[&str])] = &[
        ("deflate", &["-of", "GTiff", "-co", "COMPRESS=DEFLATE"]),
        (
            "lzw",
            &["-of", "GTiff", "-co", "COMPRESS=LZW", "-co", "PREDICTOR=2"],
        ),
        ("packbits", &["-of", "GTiff", "-co", "COMPRESS=PACKBITS"]),
        (
            "tiled",
            &[
                "-of",
                "GTiff",
                "-co",
                "TILED=YES",
                "-co",
                "BLOCKXSIZE=64",
                "-co",
                "BLOCKYSIZE=64",
            ],
        ),
        ("int32", &["-of", "GTiff", "-ot", "Int32"]),
        (
            "float32",
            &["-of", "GTiff", "-ot", "Float32", "-co", "COMPRESS=DEFLATE"],
        ),
        ("float64", &["-of", "GTiff", "-ot", "Float64"]),
    ];
    for (name, args) in variants {
        let file = dir.join(format!("{name}.tif"));
        translate(args, &original, &file);
        let got = read_dem(file.to_str().unwrap(), None)
            .unwrap_or_else(|e| panic!("{name}: GDAL's file does not read: {e}"));
        assert_eq!((got.nx, got.ny), (want.nx, want.ny), "{name}");
        assert!(got.heights == want.heights, "{name}: heights differ");
        for k in 0..2 {
            assert!(
                (got.spacing[k] - want.spacing[k]).abs() <= 1e-9 * want.spacing[k],
                "{name}"
            );
            assert!(
                (got.origin[k] - want.origin[k]).abs() <= 1e-9,
                "{name}: {:?} vs {:?}",
                got.origin,
                want.origin
            );
        }
        assert_eq!(got.crs, want.crs, "{name}");
    }
    // ESRI ASCII: the heights and the size (the format has no CRS).
    let asc = dir.join("grid.asc");
    translate(&["-of", "AAIGrid"], &original, &asc);
    let got = read_dem(asc.to_str().unwrap(), None).expect("GDAL's ASCII grid reads");
    assert_eq!((got.nx, got.ny), (want.nx, want.ny));
    assert!(got.heights == want.heights, "ASCII heights differ");
    let _ = std::fs::remove_dir_all(dir);
}
