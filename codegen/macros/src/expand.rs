//! The macro's pipeline: compile the tokens with `tumbleweed-codegen`, then emit the code,
//! or the errors (serde_derive style: all of them, combined) and the stand-ins.

use proc_macro2::{Span, TokenStream};
use quote::{quote, quote_spanned};
use tumbleweed_codegen::emit::{emit_compiled, EmitOptions};
use tumbleweed_codegen::{compile_tokens, outline_tokens, Severity};

use crate::stub;

/// The expansion of `surface! { input }`.
pub(crate) fn expand(input: TokenStream) -> TokenStream {
    match compile_tokens(input.clone(), &file_name()) {
        Ok(compiled) => {
            let mut out = emit_compiled(&compiled.surfaces, &EmitOptions::default());
            for w in &compiled.warnings {
                out.extend(warning(w.span, &w.message_with_notes()));
            }
            out
        }
        Err(diagnostics) => {
            let mut out = TokenStream::new();
            for d in diagnostics
                .0
                .iter()
                .filter(|d| d.severity == Severity::Error)
            {
                out.extend(syn::Error::new(d.span, d.message_with_notes()).to_compile_error());
            }
            for outline in outline_tokens(input) {
                out.extend(stub::stub(&outline));
            }
            out
        }
    }
}

/// The file the macro is called in, for the positions that notes mention ("first defined at
/// src/lib.rs:3:5").
fn file_name() -> String {
    let file = Span::call_site().file();
    if file.is_empty() {
        "surface!".to_owned()
    } else {
        file
    }
}

/// A warning at `span` on stable Rust, where proc-macros cannot emit one: the use of a
/// deprecated item whose note is the message (rustc prints "use of deprecated unit struct
/// `…`: <message>" at `span`; `#![deny(deprecated)]` turns it into an error).
fn warning(span: Span, message: &str) -> TokenStream {
    let use_site = quote_spanned!(span=> let _ = surface_warning;);
    quote! {
        const _: () = {
            #[deprecated(note = #message)]
            #[allow(non_camel_case_types)]
            struct surface_warning;
            #use_site
        };
    }
}
