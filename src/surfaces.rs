//! The built-in terrains: the `tumbleweed-surfaces` crate (every `surfaces/*.surf` compiled into
//! a `Surface` type, [`BUILTIN_SURFACES`], `with_builtin_surface!`), re-exported, and
//! `with_builtin_grid_surface!`, which loads a surface's grids with the program's terrain
//! loader ([`crate::terrain::grid_spline`]).

pub use tumbleweed_surfaces::*;

/// Runs `body` with `s` bound to the `f64` instance of the built-in surface with grids `key`,
/// its grids loaded by `crate::terrain::grid_spline` as `options` (a `&TerrainOptions`) says
/// (files relative to the repository's `surfaces/`, or built-in models): `None` for an
/// unknown key, `Some(Err(…))` if a grid cannot be loaded, else `Some(Ok(body))`.
macro_rules! with_builtin_grid_surface {
    ($key:expr, $options:expr, |$s:pat_param| $body:expr) => {
        ::tumbleweed_surfaces::with_builtin_grid_surface_loaded_by!(
            $key,
            $crate::terrain::model::Coefficients,
            |surf: &::std::path::Path, name: &str, file: &str| {
                $crate::terrain::grid_spline(surf, name, file, $options)
            },
            |$s| $body
        )
    };
}
#[allow(
    unused_imports,
    reason = "used by the command line, not by every build of the crate"
)]
pub(crate) use with_builtin_grid_surface;
