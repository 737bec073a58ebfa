//! The hand-written header `capi/include/tumbleweed.h` declares exactly what `capi/src/lib.rs`
//! exports: every `extern "C"` function with its C return and parameter types and names, every
//! `#[repr(C)]` struct with its fields in order and their C types, and the status codes with
//! their values. Both sides are read as text and brought to one normal form, so an added,
//! removed, renamed or retyped item on either side fails here (gcc then checks the header
//! itself when `.ci/check-capi` and the `c_program` test compile against it).

use std::collections::BTreeMap;
use std::path::Path;

fn read(rel: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)).unwrap()
}

/// The C spelling of a Rust FFI type.
fn c_type(rust: &str) -> String {
    let rust = rust.trim();
    if let Some(rest) = rust.strip_prefix("*const ") {
        return format!("const {}*", c_type(rest));
    }
    if let Some(rest) = rust.strip_prefix("*mut ") {
        return format!("{}*", c_type(rest));
    }
    match rust {
        "f64" => "double",
        "f32" => "float",
        "u32" => "uint32_t",
        "usize" => "size_t",
        "c_char" => "char",
        other => other,
    }
    .to_owned()
}

/// Removes `/* … */` and `//` comments and preprocessor lines, and collapses whitespace.
fn c_code(header: &str) -> String {
    let mut out = String::new();
    let mut rest = header;
    while let Some(i) = rest.find("/*") {
        out.push_str(&rest[..i]);
        let end = rest[i..].find("*/").expect("comments are closed") + i + 2;
        rest = &rest[end..];
    }
    out.push_str(rest);
    out.lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .map(|l| l.split("//").next().unwrap())
        .collect::<Vec<_>>()
        .join(" ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        // `T *x` and `T* x` are one thing.
        .replace(" *", "*")
        .replace("*", "* ")
        .replace("* *", "**")
        .replace("  ", " ")
}

/// `name -> "ret(type name, …)"` of the header's function declarations.
fn header_functions(code: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for decl in code.split(';') {
        let decl = decl.trim();
        let Some(open) = decl.find("tw_") else {
            continue;
        };
        if !decl.contains('(') || decl.contains('{') || decl.contains("typedef") {
            continue;
        }
        let ret = decl[..open].trim().to_owned();
        let paren = decl.find('(').unwrap();
        let name = decl[open..paren].trim().to_owned();
        let params: Vec<String> = decl[paren + 1..decl.rfind(')').unwrap()]
            .split(',')
            .map(|p| p.split_whitespace().collect::<Vec<_>>().join(" "))
            .collect();
        out.insert(name, format!("{ret}({})", params.join(", ")));
    }
    out
}

/// The same from the Rust source's `pub unsafe extern "C" fn`s.
fn rust_functions(src: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for part in src.split("pub unsafe extern \"C\" fn ").skip(1) {
        let paren = part.find('(').unwrap();
        let name = part[..paren].trim().to_owned();
        let close = part.find(')').unwrap();
        let params: Vec<String> = part[paren + 1..close]
            .split(',')
            .map(str::trim)
            .filter(|p| !p.is_empty())
            .map(|p| {
                let (n, t) = p.split_once(':').unwrap();
                let t = c_type(t);
                let sep = if t.ends_with('*') { "" } else { " " };
                format!("{t}{sep}{}", n.trim())
                    .replace('*', "* ")
                    .replace("* *", "**")
            })
            .collect();
        let after = &part[close + 1..part.find('{').unwrap()];
        let ret = after
            .trim()
            .strip_prefix("->")
            .map_or("void".to_owned(), |r| c_type(r.trim()));
        let params = params
            .iter()
            .map(|p| p.split_whitespace().collect::<Vec<_>>().join(" "))
            .collect::<Vec<_>>();
        out.insert(name, format!("{ret}({})", params.join(", ")));
    }
    out
}

/// `struct -> ["double x", "double wind[3]", …]` from the header's typedef'd structs.
fn header_structs(code: &str) -> BTreeMap<String, Vec<String>> {
    let mut out = BTreeMap::new();
    for part in code.split("typedef struct ").skip(1) {
        let Some(open) = part.find('{') else {
            continue; // an opaque type
        };
        let name = part[..open].trim().to_owned();
        let close = part.find('}').unwrap();
        let fields = part[open + 1..close]
            .split(';')
            .map(str::trim)
            .filter(|f| !f.is_empty())
            .map(str::to_owned)
            .collect();
        out.insert(name, fields);
    }
    out
}

/// The same from the Rust source's `#[repr(C)]` structs.
fn rust_structs(src: &str) -> BTreeMap<String, Vec<String>> {
    let mut out = BTreeMap::new();
    for part in src.split("#[repr(C)]").skip(1) {
        let Some(at) = part.find("pub struct ") else {
            continue;
        };
        if part[..at].contains("pub enum ") {
            continue;
        }
        let rest = &part[at + "pub struct ".len()..];
        let open = rest.find('{').unwrap();
        let name = rest[..open].trim().to_owned();
        let body = &rest[open + 1..rest.find('}').unwrap()];
        let fields = body
            .lines()
            .map(str::trim)
            .filter_map(|l| l.strip_prefix("pub "))
            .map(|l| {
                let (n, t) = l.trim_end_matches(',').split_once(':').unwrap();
                let t = t.trim();
                match t.strip_prefix('[').and_then(|a| a.strip_suffix(']')) {
                    Some(array) => {
                        let (elem, len) = array.split_once(';').unwrap();
                        format!("{} {}[{}]", c_type(elem), n.trim(), len.trim())
                    }
                    None => format!("{} {}", c_type(t), n.trim()),
                }
            })
            .collect();
        out.insert(name, fields);
    }
    out
}

/// `NAME = value` of the status enum, both sides.
fn header_statuses(code: &str) -> Vec<String> {
    let body = &code[code.find("typedef enum TwStatus {").unwrap()..];
    body[body.find('{').unwrap() + 1..body.find('}').unwrap()]
        .split(',')
        .map(|v| v.split_whitespace().collect::<Vec<_>>().join(" "))
        .collect()
}

fn rust_statuses(src: &str) -> Vec<String> {
    let body = &src[src.find("pub enum TwStatus {").unwrap()..];
    body[body.find('{').unwrap() + 1..body.find('}').unwrap()]
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with("//"))
        .map(|l| {
            let (variant, value) = l.trim_end_matches(',').split_once('=').unwrap();
            let mut snake = String::from("TW_STATUS");
            for c in variant.trim().chars() {
                if c.is_uppercase() {
                    snake.push('_');
                }
                snake.push(c.to_ascii_uppercase());
            }
            format!("{snake} = {}", value.trim())
        })
        .collect()
}

#[test]
fn header_declares_exactly_the_exported_interface() {
    let src = read("src/lib.rs");
    let code = c_code(&read("include/tumbleweed.h"));
    let (h, r) = (header_functions(&code), rust_functions(&src));
    assert!(r.len() >= 14, "functions found in lib.rs: {r:?}");
    assert_eq!(h, r, "functions: header (left) vs lib.rs (right)");
    let (h, r) = (header_structs(&code), rust_structs(&src));
    assert_eq!(r.len(), 3, "repr(C) structs found in lib.rs: {r:?}");
    assert_eq!(h, r, "structs: header (left) vs lib.rs (right)");
    assert_eq!(header_statuses(&code), rust_statuses(&src), "status codes");
    // The opaque types are declared.
    for t in [
        "typedef struct TwModel TwModel",
        "typedef struct TwModelF32 TwModelF32",
    ] {
        assert!(code.contains(t), "{t}");
    }
}

/// The comparison itself notices a difference (it is not comparing two empty maps).
#[test]
fn the_comparison_sees_a_retyped_parameter() {
    let src = read("src/lib.rs").replace("torque: f64", "torque: f32");
    let code = c_code(&read("include/tumbleweed.h"));
    assert_ne!(header_functions(&code), rust_functions(&src));
    let code = code.replace("double g;", "float g;");
    assert_ne!(header_structs(&code), rust_structs(&read("src/lib.rs")));
}
