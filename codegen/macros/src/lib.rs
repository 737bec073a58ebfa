//! `surface! { … }`: inline terrains, compiled by `tumbleweed-codegen`.
