//! `folder::generate`, what `surfaces/build.rs` compiles the shipped terrains with: what it
//! generates from a `surfaces/` folder, and that any error of any file fails the build with
//! every rendered diagnostic.

use tumbleweed_codegen::folder::generate;

use std::path::{Path, PathBuf};

/// A fresh `surfaces/` folder under the target directory with `files` in it.
fn folder(test: &str, files: &[(&str, &str)]) -> PathBuf {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("build-script-{test}"));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(root.join("surfaces")).expect("create the test folder");
    for (name, text) in files {
        std::fs::write(root.join("surfaces").join(name), text).expect("write a .surf file");
    }
    root
}

#[test]
fn generates_types_registry_and_dispatch() {
    let root = folder(
        "good",
        &[
            ("hill.surf", "/// A hill.\nsurface Hill {\n    param height = 2;\n    f = z - height * exp(-x^2 - y^2);\n}\n"),
            ("flat.surf", "/// Flat.\nsurface Flat { f = z; }\n"),
            ("notes.txt", "not a surface"),
        ],
    );
    let mut inputs = Vec::new();
    let generated =
        generate(&root, &mut |p| inputs.push(p.to_owned())).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(inputs, ["surfaces/flat.surf", "surfaces/hill.surf"]);
    let code = &generated.code;
    assert!(code.contains("pub struct Hill<T>"), "{code}");
    assert!(code.contains("pub struct Flat<T>"), "{code}");
    assert!(code.contains("pub const BUILTIN_SURFACES: &[BuiltinSurface]"));
    assert!(code.contains("key: \"hill\""));
    assert!(code.contains("params: &[(\"height\", 2.0)]"));
    assert!(
        code.contains("\"hill\" => {\n                let $s = $crate::Hill::<f64>::default();")
    );
    assert!(generated.warnings.is_empty());
    // The generated code parses as Rust.
    syn::parse_file(code).unwrap_or_else(|e| panic!("{e}\n{code}"));
}

#[test]
fn every_error_of_every_file_is_reported() {
    let root = folder(
        "bad",
        &[
            (
                "crater.surf",
                "surface Crater {\n    param radius = 30;\n    f = z + exp(-(x / radus)^2);\n}\n",
            ),
            ("hill.surf", "surface Hill {\n    f = z - abs(x)\n}\n"),
            ("good.surf", "surface Good { f = z; }\n"),
        ],
    );
    let err = generate(&root, &mut |_| {}).expect_err("the build fails");
    for expected in [
        "error: unknown name `radus`",
        " --> surfaces/crater.surf:3:23",
        "3 |     f = z + exp(-(x / radus)^2);",
        "= help: did you mean `radius`?",
        "error: `abs` is not twice continuously differentiable",
        " --> surfaces/hill.surf:2:13",
        "error: expected `;`, found `}`",
        "error: could not compile `surfaces/crater.surf` due to 1 previous error",
        "error: could not compile `surfaces/hill.surf` due to 2 previous errors",
    ] {
        assert!(err.contains(expected), "missing {expected:?} in:\n{err}");
    }
}

#[test]
fn one_surface_per_file_named_like_it() {
    let root = folder(
        "names",
        &[
            ("hills.surf", "surface Hill { f = z; }\n"),
            (
                "two.surf",
                "surface Two { f = z; }\nsurface Three { f = z; }\n",
            ),
        ],
    );
    let err = generate(&root, &mut |_| {}).expect_err("the build fails");
    assert!(err.contains("surfaces/hills.surf defines surface `Hill`, so the file must be named surfaces/hill.surf"), "{err}");
    assert!(
        err.contains("surfaces/two.surf defines 2 surfaces"),
        "{err}"
    );
}

#[test]
fn warnings_do_not_fail_the_build() {
    let root = folder(
        "warn",
        &[("pillar.surf", "surface Pillar { f = x^2 + y^2 - 1; }\n")],
    );
    let generated = generate(&root, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    assert!(generated
        .warnings
        .contains("warning: `f` of surface `Pillar` does not depend on z"));
    assert!(generated
        .warnings
        .contains(" --> surfaces/pillar.surf:1:18"));
}

#[test]
fn the_shipped_surfaces_build() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let generated = generate(&root, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    assert!(generated.warnings.is_empty(), "{}", generated.warnings);
    assert!(generated.code.contains("key: \"wavefield\""));
}

/// A surface with a grid is generated (a `Name<T, C>` with `load`) and listed apart, in
/// `BUILTIN_GRID_SURFACES`, with a dispatch that loads its grids with the caller's loader.
#[test]
fn grid_surfaces_are_listed_apart_and_load_their_grids() {
    let root = folder(
        "grid",
        &[
            ("flat.surf", "surface Flat { f = z; }\n"),
            (
                "site.surf",
                "/// Ground.\nsurface Site {\n    grid dem = \"jacksboro\";\n    param relief = 0.1;\n    f = z - relief * dem(x, y);\n}\n",
            ),
        ],
    );
    let generated = generate(&root, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let code = &generated.code;
    assert!(code.contains("pub struct Site<T, C>"), "{code}");
    let plain = &code[code.find("pub const BUILTIN_SURFACES").unwrap()..];
    let plain = &plain[..plain.find("];").unwrap()];
    assert!(
        plain.contains("key: \"flat\"") && !plain.contains("\"site\""),
        "{plain}"
    );
    assert!(code.contains("pub const BUILTIN_GRID_SURFACES: &[BuiltinSurface]"));
    assert!(code.contains("key: \"site\""));
    assert!(
        code.contains("$crate::Site::<f64, $coefficients>::load("),
        "{code}"
    );
    assert!(code.contains("($load)("), "{code}");
    assert!(
        code.contains("Path::new($crate::REPOSITORY).join(\"surfaces/site.surf\")"),
        "{code}"
    );
    assert!(!code.contains("Site::<f64>::default()"), "{code}");
    syn::parse_file(code).unwrap_or_else(|e| panic!("{e}\n{code}"));
}
