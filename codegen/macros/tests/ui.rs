//! trybuild UI tests of `surface!`: one case per file under `ui/`, each failing case with the
//! compiler output it must produce (`.stderr`; regenerate with `TRYBUILD=overwrite` and review
//! the diff), and passing cases that compile, run and use the generated surfaces.

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.pass("tests/ui/pass_*.rs");
    t.compile_fail("tests/ui/fail_*.rs");
}
