//! Stand-ins emitted when a surface does not compile (thiserror's trick): a struct of the same
//! name and fields, with `Default`, `Surface` and `SurfaceParams` impls, so that the code using
//! the surface still type-checks and the user sees the one real error, not a cascade.
//!
//! A stand-in can never run: its crate fails to compile because of the `compile_error!` next
//! to it. Its methods still return values rather than panic (NaN for every number, the
//! parameter names it knows), so that nothing here depends on that.

use proc_macro2::TokenStream;
use quote::{format_ident, quote};
use tumbleweed_codegen::Outline;

/// The stand-in for the surface `outline` describes.
pub(crate) fn stub(outline: &Outline) -> TokenStream {
    // The name is a Rust identifier (it was one in the input); keywords cannot become types.
    if outline.name.starts_with("r#") || syn::parse_str::<syn::Ident>(&outline.name).is_err() {
        return TokenStream::new();
    }
    let name = proc_macro2::Ident::new(&outline.name, outline.span);
    let mut params: Vec<&String> = Vec::new();
    for p in &outline.params {
        // A param defined twice is one of the errors reported; the stand-in has it once.
        if !p.starts_with("r#") && syn::parse_str::<syn::Ident>(p).is_ok() && !params.contains(&p) {
            params.push(p);
        }
    }
    let fields: Vec<proc_macro2::Ident> = params.iter().map(|p| format_ident!("{}", p)).collect();
    let rt = quote!(::tumbleweed_runtime);
    let (def, default) = if fields.is_empty() {
        (
            quote!(pub struct #name<T> { _scalar: ::core::marker::PhantomData<T> }),
            quote!(Self {
                _scalar: ::core::marker::PhantomData
            }),
        )
    } else {
        (
            quote!(pub struct #name<T> { #( pub #fields: T, )* }),
            quote!(Self { #( #fields: #rt::nalgebra::convert(f64::NAN), )* }),
        )
    };
    let surface_name = &outline.name;
    let count = params.len();
    let indices: Vec<usize> = (0..count).collect();
    let names = params.iter().map(|p| p.as_str());
    quote! {
        #[doc = "Stand-in for a surface that failed to compile (see the error next to it)."]
        #[derive(Clone, Copy, Debug, PartialEq)]
        #def

        impl<T: #rt::nalgebra::RealField + Copy> ::core::default::Default for #name<T> {
            fn default() -> Self {
                #default
            }
        }

        impl<T: #rt::nalgebra::RealField + Copy> #rt::Surface<T> for #name<T> {
            fn eval(&self, _p: &#rt::nalgebra::Vector3<T>) -> #rt::SurfaceEval<T> {
                let nan: T = #rt::nalgebra::convert(f64::NAN);
                #rt::SurfaceEval {
                    f: nan,
                    grad: #rt::nalgebra::Vector3::repeat(nan),
                    hessian: #rt::nalgebra::Matrix3::repeat(nan),
                }
            }
            fn value(&self, _p: &#rt::nalgebra::Vector3<T>) -> T {
                #rt::nalgebra::convert(f64::NAN)
            }
        }

        impl<T: #rt::nalgebra::RealField + Copy> #rt::SurfaceParams for #name<T> {
            fn surface_name(&self) -> &str {
                #surface_name
            }
            fn param_count(&self) -> usize {
                #count
            }
            fn param_name(&self, index: usize) -> &str {
                match index {
                    #( #indices => #names, )*
                    _ => "",
                }
            }
            fn param_value(&self, _index: usize) -> f64 {
                f64::NAN
            }
            fn set_param_value(&mut self, _index: usize, _value: f64) {}
        }
    }
}
