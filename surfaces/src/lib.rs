//! The shipped terrains: every `surfaces/*.surf`, compiled by `surfaces/build.rs` into
//! generated Rust (one `pub struct Name<T>` with `impl Surface<T>` each, see
//! `tumbleweed-codegen`), plus [`BUILTIN_SURFACES`] and the `with_builtin_surface!` dispatch
//! macro for the command line.
//!
//! A crate of its own so that users of the compiled terrains alone (the C interface,
//! `tumbleweed-capi`) depend on them and the runtime, not on the whole program; the program
//! re-exports it as `tumbleweed::surfaces`. It owns the lint allowances of the generated code,
//! so that it compiles without warnings and other crates keep every lint.
#![allow(
    clippy::excessive_precision,
    reason = "generated literals print every digit of the f64 the compiler computed"
)]
#![allow(
    clippy::approx_constant,
    reason = "constants folded by the compiler (e.g. pi / 18) may resemble std's"
)]
#![allow(
    clippy::unreadable_literal,
    reason = "generated literals are not meant to be read"
)]
#![allow(
    clippy::match_single_binding,
    reason = "a surface without params has parameter accessors whose match has only the out-of-range arm"
)]

/// The repository (this crate's parent folder), against which [`BuiltinSurface::file`] is
/// named; a `.surf` file's grids are found relative to it.
pub const REPOSITORY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

include!(concat!(env!("OUT_DIR"), "/surfaces.rs"));

#[cfg(test)]
mod tests {
    use super::*;
    use tumbleweed_runtime::nalgebra::Vector3;
    use tumbleweed_runtime::{Surface, SurfaceParams};

    /// The registry lists each compiled surface once, sorted, with the file's defaults, and
    /// the dispatch macro builds each of them.
    #[test]
    fn registry_matches_the_generated_types() {
        let keys: Vec<&str> = BUILTIN_SURFACES.iter().map(|s| s.key).collect();
        let mut sorted = keys.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(keys, sorted);
        for required in ["bowl", "crater", "incline", "plane", "wavefield"] {
            assert!(keys.contains(&required), "{required} is not built in");
        }
        for entry in BUILTIN_SURFACES {
            assert_eq!(entry.file, format!("surfaces/{}.surf", entry.key));
            assert_eq!(entry.type_name.to_lowercase(), entry.key);
            let (name, params) = with_builtin_surface!(entry.key, |s| {
                let params: Vec<(String, f64)> = (0..s.param_count())
                    .map(|i| (s.param_name(i).to_owned(), s.param_value(i)))
                    .collect();
                (s.surface_name().to_owned(), params)
            })
            .expect("every registered key dispatches");
            assert_eq!(name, entry.type_name);
            let expected: Vec<(String, f64)> = entry
                .params
                .iter()
                .map(|&(n, v)| (n.to_owned(), v))
                .collect();
            assert_eq!(params, expected);
        }
        assert!(with_builtin_surface!("no-such-surface", |s| s.surface_name().len()).is_none());
    }

    /// The crater of SPEC section 7, through the generated code.
    #[test]
    fn crater_value_and_gradient() {
        let p = Vector3::new(-40.0, 40.0, 0.5);
        let s = Crater::<f64>::default();
        let h = (1.5f64 * (1.0 - (40.0f64 / 30.0).powi(2) * 2.0)).exp();
        let eval = s.eval(&p);
        assert!((eval.f - (0.5 + h)).abs() < 1e-14);
        assert!((s.value(&p) - eval.f).abs() < 1e-14);
        // ∂f/∂x = exp(…) · 1.5 · (−2x/900).
        assert!((eval.grad.x - h * 1.5 * (-2.0 * -40.0 / 900.0)).abs() < 1e-14);
        assert_eq!(eval.grad.z, 1.0);
    }
}
