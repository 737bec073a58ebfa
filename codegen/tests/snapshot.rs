//! The emitted Rust of the sample surfaces is committed as `generated/samples.rs`, so that a
//! change of the emitter shows as a reviewable diff (and `tests/emitted.rs` compiles and runs
//! it). Regenerate with `UPDATE_SNAPSHOTS=1 cargo test -p tumbleweed-codegen --test snapshot`.

#[path = "common/samples.rs"]
mod samples;

use tumbleweed_codegen::emit::{emit_to_string, EmitOptions};

const SNAPSHOT: &str = "tests/generated/samples.rs";

#[test]
fn snapshot_is_up_to_date() {
    let emitted = emit_to_string(&samples::samples(), &EmitOptions::default());
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(SNAPSHOT);
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        std::fs::write(&path, &emitted).expect("write the snapshot");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == emitted,
        "{SNAPSHOT} is out of date: run `UPDATE_SNAPSHOTS=1 cargo test -p tumbleweed-codegen --test snapshot` and review the diff"
    );
}
