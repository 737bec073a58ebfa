//! The emitted Rust is committed, so that a change of the emitter (or of a shipped terrain)
//! shows as a reviewable diff: `generated/samples.rs` for the back end's sample surfaces
//! (compiled and run by `tests/emitted.rs`) and `generated/shipped.rs` for every
//! `surfaces/*.surf` (what `surfaces/build.rs` compiles into `tumbleweed-surfaces`; run by
//! `tests/shipped_derivatives.rs`). Regenerate both with
//! `UPDATE_SNAPSHOTS=1 cargo test -p tumbleweed-codegen --test snapshot`.

mod common;
#[path = "common/samples.rs"]
mod samples;

use tumbleweed_codegen::emit::{emit_to_string, EmitOptions};

use tumbleweed_codegen::ir::SurfaceIr;

#[test]
fn samples_snapshot_is_up_to_date() {
    check_snapshot("tests/generated/samples.rs", &samples::samples());
}

#[test]
fn shipped_snapshot_is_up_to_date() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../surfaces");
    let surfaces: Vec<SurfaceIr> = common::shipped_surfaces(&dir)
        .into_iter()
        .map(|(_, ir)| ir)
        .collect();
    check_snapshot("tests/generated/shipped.rs", &surfaces);
}

fn check_snapshot(snapshot: &str, surfaces: &[SurfaceIr]) {
    let emitted = emit_to_string(surfaces, &EmitOptions::default());
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(snapshot);
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        std::fs::write(&path, &emitted).expect("write the snapshot");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == emitted,
        "{snapshot} is out of date: run `UPDATE_SNAPSHOTS=1 cargo test -p tumbleweed-codegen --test snapshot` and review the diff"
    );
}
