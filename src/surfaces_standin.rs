//! Stand-in until build.rs generates the compiled surfaces: delete this file and declare
//! `pub mod surfaces;` (src/surfaces.rs) in src/lib.rs instead of the `#[path]` line.

#[derive(Debug)]
pub struct BuiltinSurface {
    pub key: &'static str,
}
pub const BUILTIN_SURFACES: &[BuiltinSurface] = &[];
macro_rules! with_builtin_surface {
    ($k:expr, |$s:ident| $body:expr) => {{
        let _ = $k;
        let r: Option<Result<(), crate::commands::Error>> = None;
        r
    }};
}
pub(crate) use with_builtin_surface;
