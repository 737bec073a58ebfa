//! Elevation grids from files, before they become splines: GeoTIFF ([`geotiff`], pure Rust
//! through the `tiff` crate, strip by strip), ESRI ASCII grids ([`ascii`]), and with the
//! `gdal` feature everything GDAL reads ([`gdal`]: PDS3, PDS4, ISIS3, …). Each gives a
//! [`Dem`]: heights with rows from the south, the node spacing in metres, the map
//! coordinates of the south-west node, and the coordinate reference system.
//!
//! A crate of its own so that the `gdal` feature compiles this crate and GDAL's bindings
//! alone (`cargo test --release -p tumbleweed-terrain --features gdal`), not the program.

pub mod ascii;
pub mod dem;
pub mod gdal;
pub mod geotiff;
pub mod pages;

pub use dem::{Crs, Dem, Placement};
