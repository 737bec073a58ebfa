//! `surface! { … }`: terrains written inline in Rust, in the language of `.surf` files (see
//! `tumbleweed-codegen`), compiled at build time into the same generated code as `surfaces/build.rs`
//! makes from `surfaces/`:
//!
//! ```
//! use tumbleweed_runtime::{nalgebra::Vector3, Surface};
//!
//! tumbleweed_macros::surface! {
//!     /// A Gaussian hill.
//!     surface Hill {
//!         param height = 2;
//!         f = z - height * exp(-(x^2 + y^2) / 50);
//!     }
//! }
//!
//! let hill = Hill::<f64>::default();
//! let top = hill.eval(&Vector3::new(0.0, 0.0, 2.0));
//! assert_eq!(top.f, 0.0); // the summit is at z = height
//! assert_eq!(top.grad, Vector3::new(0.0, 0.0, 1.0));
//! assert!((top.hessian[(0, 0)] - 2.0 * 2.0 / 50.0).abs() < 1e-15); // −h″ = 2h/50 there
//! ```
//!
//! The input is parsed as Rust tokens, so errors point at the exact token that is wrong. On
//! error the macro emits one `compile_error!` per mistake at its span, plus a stand-in for
//! each surface it could name (module `stub`), so that one mistake gives one error and not a
//! cascade of "cannot find type" errors in the code that uses the surface. Warnings (such as
//! an `f` that does not depend on `z`) cannot be emitted by a proc-macro on stable Rust as
//! such; each becomes the use of a deprecated item at the warning's span, whose note is the
//! message (`warning: use of deprecated unit struct `…`: `f` of surface … does not depend on
//! z`).
//!
//! The generated code names `::tumbleweed_runtime`, which the calling crate must depend on.

mod expand;
mod stub;

/// Compiles the surfaces (and helper `fn`s) written inside; see the crate documentation.
#[proc_macro]
pub fn surface(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    expand::expand(input.into()).into()
}
