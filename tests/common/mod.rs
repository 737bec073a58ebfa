//! Helpers shared by the terrain-model tests (`terrain_cli.rs`, `terrain_grid.rs`): the
//! program's runner, exit checks, a GeoTIFF writer and a fresh temporary folder.

use std::io::Cursor;
use std::path::Path;
use std::process::{Command, Output};
use tiff::encoder::{colortype, TiffEncoder};
use tiff::tags::Tag;

pub fn tumbleweed(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tumbleweed"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the binary runs")
}

pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[track_caller]
pub fn assert_exit(out: &Output, code: i32) {
    assert_eq!(
        out.status.code(),
        Some(code),
        "--- stdout\n{}\n--- stderr\n{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    assert!(
        !text(&out.stderr).contains("panicked"),
        "{}",
        text(&out.stderr)
    );
}

/// A float32 GeoTIFF of `height(x, y)` on an `nx × ny` grid at spacing `d` (projected metres).
pub fn write_tif(path: &Path, nx: u32, ny: u32, d: f64, height: impl Fn(f64, f64) -> f64) {
    let data: Vec<f32> = (0..ny)
        .flat_map(|r| (0..nx).map(move |c| (c, r)))
        .map(|(c, r)| height(c as f64 * d, (ny - 1 - r) as f64 * d) as f32)
        .collect();
    let mut buf = Cursor::new(Vec::new());
    {
        let mut enc = TiffEncoder::new(&mut buf).unwrap();
        let mut image = enc.new_image::<colortype::Gray32Float>(nx, ny).unwrap();
        let dir = image.encoder();
        dir.write_tag(Tag::ModelPixelScaleTag, &[d, d, 0.0][..])
            .unwrap();
        dir.write_tag(
            Tag::ModelTiepointTag,
            &[0.0, 0.0, 0.0, 1000.0, 5000.0, 0.0][..],
        )
        .unwrap();
        image.write_data(&data).unwrap();
    }
    std::fs::write(path, buf.into_inner()).unwrap();
}

/// A fresh, empty folder under the system's temp dir, named after the test binary.
pub fn temp(name: &str) -> std::path::PathBuf {
    let crate_name = env!("CARGO_CRATE_NAME");
    let dir = std::env::temp_dir().join(format!(
        "tumbleweed-{crate_name}-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
