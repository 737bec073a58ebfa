//! A GeoTIFF writer for the terrain-model tests.

use std::io::Cursor;
use std::path::Path;
use tiff::encoder::{colortype, TiffEncoder};
use tiff::tags::Tag;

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
