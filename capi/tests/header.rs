//! The committed header `capi/include/tumbleweed.h` is what cbindgen generates from
//! `capi/src/lib.rs` with `capi/cbindgen.toml`: this test generates it in memory and fails,
//! naming the first line that differs, when the committed file is stale. With
//! `TUMBLEWEED_BLESS=1` it writes the generated header instead (then review and commit it).
//! gcc checks the header itself when the `c_program` test compiles against it.

use std::path::Path;

fn generated() -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config =
        cbindgen::Config::from_file(root.join("cbindgen.toml")).expect("capi/cbindgen.toml parses");
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(root.join("src/lib.rs"))
        .generate()
        .expect("cbindgen generates the header from capi/src/lib.rs");
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).expect("the generated header is UTF-8")
}

/// The first line where `a` and `b` differ (1-based), with both sides.
fn first_difference(a: &str, b: &str) -> Option<(usize, String, String)> {
    let (mut la, mut lb) = (a.lines(), b.lines());
    for n in 1.. {
        match (la.next(), lb.next()) {
            (None, None) => return None,
            (x, y) if x == y => continue,
            (x, y) => {
                let show = |l: Option<&str>| l.map_or("<end of file>".to_owned(), str::to_owned);
                return Some((n, show(x), show(y)));
            }
        }
    }
    unreachable!("the loop returns at the end of both files")
}

#[test]
fn committed_header_is_what_cbindgen_generates() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("include/tumbleweed.h");
    let fresh = generated();
    if std::env::var("TUMBLEWEED_BLESS").as_deref() == Ok("1") {
        std::fs::write(&path, &fresh).expect("capi/include/tumbleweed.h is writable");
        eprintln!("wrote {}", path.display());
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if let Some((line, old, new)) = first_difference(&committed, &fresh) {
        panic!(
            "capi/include/tumbleweed.h is stale: line {line} is\n  {old}\nbut cbindgen now \
             generates\n  {new}\nRegenerate it with `TUMBLEWEED_BLESS=1 cargo test --release -p \
             tumbleweed-capi --test header` and commit it."
        );
    }
    // Lines equal but the files not (line endings, a final newline): still stale.
    assert_eq!(
        committed, fresh,
        "capi/include/tumbleweed.h differs in whitespace only"
    );
}

/// The comparison the test relies on finds a changed, an added and a removed line.
#[test]
fn a_difference_is_found_and_named() {
    let a = "one\ntwo\nthree\n";
    assert_eq!(first_difference(a, a), None);
    assert_eq!(
        first_difference(a, "one\n2\nthree\n"),
        Some((2, "two".into(), "2".into()))
    );
    assert_eq!(
        first_difference(a, "one\ntwo\nthree\nfour\n"),
        Some((4, "<end of file>".into(), "four".into()))
    );
    assert_eq!(
        first_difference("one\ntwo\n", "one\n"),
        Some((2, "two".into(), "<end of file>".into()))
    );
}

/// The header declares every `extern "C"` function of the library (a function cbindgen
/// skipped — e.g. one whose type it cannot express — would be missing from C silently).
#[test]
fn every_exported_function_is_declared() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let lib = std::fs::read_to_string(root.join("src/lib.rs")).unwrap();
    let header = generated();
    let exported: Vec<&str> = lib
        .split("pub unsafe extern \"C\" fn ")
        .skip(1)
        .map(|rest| rest.split('(').next().unwrap().trim())
        .collect();
    assert!(exported.len() >= 14, "found only {exported:?}");
    for name in exported {
        assert!(
            header.contains(&format!(" {name}(")),
            "`{name}` is exported but not in the generated header"
        );
    }
}
