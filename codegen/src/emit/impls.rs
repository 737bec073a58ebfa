//! The trait impls of a generated surface: `impl Surface<T>` (`eval`, `prepare` /
//! `eval_prepared`, `value`, `domain`) and `impl SurfaceParams`, from the kernels that
//! [`super::kernel`] builds.

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

use super::{kernel, point_ident};
use crate::ir::SurfaceIr;

/// The kernels of `prepare` (the parameter-only values of `eval`) and of `eval_prepared`
/// (`eval` reading them).
pub(super) struct Prepared {
    pub(super) prepare: kernel::Kernel,
    pub(super) eval: kernel::Kernel,
}

/// `impl Surface<T>`: `eval`, `prepare` and `eval_prepared` (if `eval` has parameter-only
/// values) and `value` from their kernels, `domain` if given, and `HEIGHT_FIELD` when
/// `f = z − h(x, y)`.
pub(super) fn surface_impl(
    rt: &TokenStream,
    generics: &TokenStream,
    ty: &TokenStream,
    (ek, pk, vk): (&kernel::Kernel, Option<&Prepared>, &kernel::Kernel),
    domain: Option<TokenStream>,
    height_field: bool,
) -> TokenStream {
    let height_field = height_field.then(|| {
        quote! {
            /// `∂f/∂z = 1` and `H`'s third row and column are zero (symbolically).
            const HEIGHT_FIELD: bool = true;
        }
    });
    let ep = point_ident(ek.uses_point);
    let eval = eval_body(rt, ek);
    let prepared = pk.map(|pk| {
        let (p_stmts, p_out) = (&pk.prepare.stmts, &pk.prepare.outputs);
        let ep = point_ident(pk.eval.uses_point);
        let eval = eval_body(rt, &pk.eval);
        quote! {
            /// `eval`'s values that depend on the parameters alone.
            #[inline]
            fn prepare(&self) -> #rt::Prepared<T> {
                #(#p_stmts)*
                #rt::Prepared::new(&[#(#p_out),*])
            }

            /// `eval` with its parameter-only values from `prepare`.
            #[inline]
            fn eval_prepared(
                &self,
                prepared: &#rt::Prepared<T>,
                #ep: &#rt::nalgebra::Vector3<T>,
            ) -> #rt::SurfaceEval<T> {
                #eval
            }
        }
    });
    let (v_stmts, vf) = (&vk.stmts, &vk.outputs[0]);
    let vp = point_ident(vk.uses_point);
    quote! {
        impl #generics #rt::Surface<T> for #ty {
            #height_field

            #[inline]
            fn eval(&self, #ep: &#rt::nalgebra::Vector3<T>) -> #rt::SurfaceEval<T> {
                #eval
            }

            #prepared

            #[inline]
            fn value(&self, #vp: &#rt::nalgebra::Vector3<T>) -> T {
                #(#v_stmts)*
                #vf
            }

            #domain
        }
    }
}

/// The body of `eval` (or `eval_prepared`) from its kernel: the statements, then the
/// `SurfaceEval` of its 13 outputs (f, ∇f, H row by row).
fn eval_body(rt: &TokenStream, k: &kernel::Kernel) -> TokenStream {
    let [ef, egx, egy, egz, m00, m01, m02, m10, m11, m12, m20, m21, m22] = &k.outputs[..] else {
        unreachable!("eval has 13 outputs by construction")
    };
    let stmts = &k.stmts;
    quote! {
        #(#stmts)*
        #rt::SurfaceEval {
            f: #ef,
            grad: #rt::nalgebra::Vector3::new(#egx, #egy, #egz),
            hessian: #rt::nalgebra::Matrix3::new(
                #m00, #m01, #m02, #m10, #m11, #m12, #m20, #m21, #m22
            ),
        }
    }
}

/// `impl SurfaceParams`: the parameters by index.
pub(super) fn params_impl(
    ir: &SurfaceIr,
    rt: &TokenStream,
    generics: &TokenStream,
    ty: &TokenStream,
    fields: &[Ident],
) -> TokenStream {
    let surface_name = &ir.name;
    let count = fields.len();
    let indices: Vec<usize> = (0..count).collect();
    let param_names: Vec<&str> = ir.params.iter().map(|p| p.name.as_str()).collect();
    let out_of_range =
        format!("{surface_name} has {count} parameter(s); index {{}} is out of range");
    // The accessors: a `match` over the indices, or (no parameters) the out-of-range panic
    // alone, which a one-armed `match` would only obscure.
    let accessor = |arms: Vec<TokenStream>| {
        if arms.is_empty() {
            quote!(panic!(#out_of_range, index))
        } else {
            quote!(match index { #(#arms)* _ => panic!(#out_of_range, index), })
        }
    };
    let name_body = accessor(
        indices
            .iter()
            .zip(param_names)
            .map(|(i, n)| quote!(#i => #n,))
            .collect(),
    );
    let value_body = accessor(
        indices
            .iter()
            .zip(fields)
            .map(|(i, f)| {
                quote!(#i => #rt::nalgebra::try_convert::<T, f64>(self.#f).unwrap_or(f64::NAN),)
            })
            .collect(),
    );
    let set_body = accessor(
        indices
            .iter()
            .zip(fields)
            .map(|(i, f)| quote!(#i => self.#f = #rt::nalgebra::convert(value),))
            .collect(),
    );
    let value_arg = if fields.is_empty() {
        format_ident!("_value")
    } else {
        format_ident!("value")
    };
    quote! {
        impl #generics #rt::SurfaceParams for #ty {
            fn surface_name(&self) -> &str {
                #surface_name
            }
            fn param_count(&self) -> usize {
                #count
            }
            fn param_name(&self, index: usize) -> &str {
                #name_body
            }
            fn param_value(&self, index: usize) -> f64 {
                #value_body
            }
            fn set_param_value(&mut self, index: usize, #value_arg: f64) {
                #set_body
            }
        }
    }
}
