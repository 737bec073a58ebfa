//! Loading a terrain model: reading a float32 GeoTIFF and building the spline (one banded
//! solve per row and per column), for 4000 × 4000 (issue 8: < 2 s on one core), with the
//! spline's bytes per node; `TUMBLEWEED_BENCH_HUGE=1` adds 6000 × 15000 (a HiRISE-sized
//! model: 360 MB of float32 on disk) timed once, with the process's peak memory. The file is
//! decoded strip by strip straight into the heights, which become the coefficients in place,
//! so the peak is the grid of f64 (8 bytes per node) and one strip.
//!
//! Run: `cargo bench --bench terrain_load -- --warm-up-time 1 --measurement-time 3`, or
//! `sh scripts/terrain-bench.sh` (with `TERRAIN_BENCH_HUGE=1` for 6000 × 15000).

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::PathBuf;
use std::time::Instant;
use tiff::encoder::{colortype, TiffEncoder};
use tiff::tags::Tag;

/// Writes an `nx × ny` float32 GeoTIFF (strips of 64 rows, uncompressed) of smooth heights.
fn write(nx: u32, ny: u32) -> PathBuf {
    let path = std::env::temp_dir().join(format!(
        "tumbleweed-bench-{nx}x{ny}-{}.tif",
        std::process::id()
    ));
    let file = std::io::BufWriter::new(std::fs::File::create(&path).expect("temp file"));
    let mut enc = TiffEncoder::new(file).expect("encoder");
    let mut image = enc
        .new_image::<colortype::Gray32Float>(nx, ny)
        .expect("image");
    image.rows_per_strip(64).expect("strips");
    image
        .encoder()
        .write_tag(Tag::ModelPixelScaleTag, &[1.0f64, 1.0, 0.0][..])
        .expect("tag");
    image
        .encoder()
        .write_tag(
            Tag::ModelTiepointTag,
            &[0.0f64, 0.0, 0.0, 0.0, ny as f64, 0.0][..],
        )
        .expect("tag");
    let mut row = 0u32;
    while image.next_strip_sample_count() > 0 {
        let rows = (image.next_strip_sample_count() / nx as u64) as u32;
        let strip: Vec<f32> = (row..row + rows)
            .flat_map(|r| {
                (0..nx).map(move |c| ((c as f32 / 50.0).sin() * (r as f32 / 70.0).cos()) * 10.0)
            })
            .collect();
        image.write_strip(&strip).expect("strip");
        row += rows;
    }
    image.finish().expect("finish");
    path
}

/// The process's peak resident memory in MB (10⁶ bytes, as the spline's size is given).
fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0 / 1e6)
}

/// Reads the file and builds the spline — not `terrain::load`, which keeps the last model
/// made and would return it again without reading.
fn read_and_build(source: &str) -> tumbleweed::terrain::TerrainModel {
    let dem = tumbleweed::terrain::model::read_dem(source, None).expect("reads");
    tumbleweed::terrain::model::build(dem, &Default::default()).expect("builds")
}

fn load(c: &mut Criterion) {
    let path = write(4000, 4000);
    let source = path.display().to_string();
    let before = peak_rss_mb();
    let t = Instant::now();
    let m = read_and_build(&source);
    let once = t.elapsed().as_secs_f64();
    let bytes = std::mem::size_of_val(m.surface.spline().coefficients());
    println!(
        "terrain_load: 4000×4000 float32 GeoTIFF → spline in {once:.3} s (first load), {:.1} bytes per node, {:.0} MB of coefficients, peak RSS {:.0} MB (before: {:.0} MB)",
        bytes as f64 / (4000.0 * 4000.0),
        bytes as f64 / 1e6,
        peak_rss_mb().unwrap_or(f64::NAN),
        before.unwrap_or(f64::NAN)
    );
    drop(m);
    let mut group = c.benchmark_group("terrain_load");
    group.sample_size(10);
    group.bench_function("4000x4000 float32", |b| b.iter(|| read_and_build(&source)));
    group.finish();
    let _ = std::fs::remove_file(&path);

    if std::env::var("TUMBLEWEED_BENCH_HUGE").as_deref() == Ok("1") {
        let path = write(6000, 15000);
        let before = peak_rss_mb();
        let t = Instant::now();
        let m = read_and_build(&path.display().to_string());
        let secs = t.elapsed().as_secs_f64();
        let bytes = m.surface.spline().coefficients().len() * 8;
        println!(
            "terrain_load: 6000×15000 float32 GeoTIFF → spline in {secs:.2} s, spline {:.0} MB ({:.1} bytes per node), peak RSS {:.0} MB (before: {:.0} MB)",
            bytes as f64 / 1e6,
            bytes as f64 / 9e7,
            peak_rss_mb().unwrap_or(f64::NAN),
            before.unwrap_or(f64::NAN)
        );
        drop(m);
        let _ = std::fs::remove_file(&path);
    }
}

criterion_group!(benches, load);
criterion_main!(benches);
