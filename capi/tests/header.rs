//! The committed C header `capi/include/tumbleweed.h` is what cbindgen generates from the
//! crate now. `TUMBLEWEED_BLESS=1 cargo test -p tumbleweed-capi --test header` rewrites it.

use std::path::Path;

#[test]
fn committed_header_is_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header")
        .write(&mut generated);
    let generated = String::from_utf8(generated).expect("the header is UTF-8");
    let path = dir.join("include/tumbleweed.h");
    if std::env::var_os("TUMBLEWEED_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write the header");
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "capi/include/tumbleweed.h is stale: run `TUMBLEWEED_BLESS=1 cargo test --release -p tumbleweed-capi --test header` and commit it"
    );
}
