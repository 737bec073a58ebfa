//! The macro's pipeline: compile the tokens with `tumbleweed-codegen`, then emit the code,
//! or the errors (serde_derive style: all of them, combined) and the stand-ins.

use proc_macro2::{Span, TokenStream};
use tumbleweed_codegen::emit::{emit_compiled, EmitOptions};
use tumbleweed_codegen::{compile_tokens, outline_tokens, Severity};

use crate::stub;

/// The expansion of `surface! { input }`.
pub(crate) fn expand(input: TokenStream) -> TokenStream {
    match compile_tokens(input.clone(), &file_name()) {
        Ok(compiled) => emit_compiled(&compiled.surfaces, &EmitOptions::default()),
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
