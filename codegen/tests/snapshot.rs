//! The emitted Rust is committed, so that a change of the emitter (or of a shipped terrain)
//! shows as a reviewable diff: `generated/samples.rs` for the back end's sample surfaces
//! (compiled and run by `tests/emitted.rs`) and `generated/shipped.rs` for every
//! `surfaces/*.surf` (what `build.rs` compiles into the program; run by the root
//! `tests/surfaces_derivatives.rs`). Regenerate both with
//! `UPDATE_SNAPSHOTS=1 cargo test -p tumbleweed-codegen --test snapshot`.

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
    let files = tumbleweed_codegen::surf_files(&dir).expect("the workspace's surfaces/ folder");
    let mut surfaces = Vec::new();
    for path in files {
        let name = path
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        let src = std::fs::read_to_string(&path).expect("a readable .surf file");
        let compiled = tumbleweed_codegen::compile(&src, &name)
            .unwrap_or_else(|d| panic!("{name} does not compile: {d:?}"));
        surfaces.extend(compiled.surfaces);
    }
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
