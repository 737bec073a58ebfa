//! A `syn` parse stream with what the parser needs around it: where the stream ends (for
//! "found `}`" messages), token peeking, and skipping for error recovery.

use proc_macro2::{Delimiter, Group, Span, TokenTree};
use syn::parse::{ParseStream, Parser as _};

use crate::diagnostic::Sink;

/// An error was reported to the [`Sink`]; the caller recovers.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fail;

/// The result of a parse step.
pub(crate) type PResult<T> = Result<T, Fail>;

/// The tokens of one delimited group (or of the whole input).
pub(crate) struct Stream<'a> {
    pub(crate) input: ParseStream<'a>,
    /// The span of the closing delimiter (or of the last token of the input).
    pub(crate) end: Span,
    /// How the end is described: "`}`", "`)`", "end of input".
    pub(crate) end_desc: &'static str,
}

impl Stream<'_> {
    /// The next token, not consumed.
    pub(crate) fn peek(&self) -> Option<TokenTree> {
        self.input.cursor().token_tree().map(|(tt, _)| tt)
    }

    /// The token after the next, not consumed.
    pub(crate) fn peek2(&self) -> Option<TokenTree> {
        let (_, rest) = self.input.cursor().token_tree()?;
        rest.token_tree().map(|(tt, _)| tt)
    }

    /// Consumes and returns the next token.
    pub(crate) fn next(&self) -> Option<TokenTree> {
        if self.input.is_empty() {
            None
        } else {
            self.input.parse::<TokenTree>().ok()
        }
    }

    /// Whether the stream is exhausted.
    pub(crate) fn is_empty(&self) -> bool {
        self.input.is_empty()
    }

    /// Whether the next token is the punctuation `ch`.
    pub(crate) fn peek_punct(&self, ch: char) -> bool {
        matches!(self.peek(), Some(TokenTree::Punct(p)) if p.as_char() == ch)
    }

    /// Whether the next token is the identifier `name`.
    pub(crate) fn peek_ident(&self, name: &str) -> bool {
        matches!(self.peek(), Some(TokenTree::Ident(i)) if i == name)
    }

    /// The span and description of the next token, or of the end: "`;`", "`radius`", "`}`".
    pub(crate) fn found(&self) -> (Span, String) {
        match self.peek() {
            Some(tt) => (tt.span(), describe(&tt)),
            None => (self.end, self.end_desc.to_owned()),
        }
    }

    /// Whether the next tokens start a statement of a surface body (`param`, `let`, `f =`).
    pub(crate) fn at_statement_start(&self) -> bool {
        self.peek_ident("param")
            || self.peek_ident("let")
            || (self.peek_ident("grid") && matches!(self.peek2(), Some(TokenTree::Ident(_))))
            || (self.peek_ident("f")
                && matches!(self.peek2(), Some(TokenTree::Punct(p)) if p.as_char() == '='))
    }

    /// Recovery inside a surface body: skips to just after the next `;`, or to just before
    /// the next statement, or to the end.
    pub(crate) fn skip_statement(&self) {
        while !self.is_empty() && !self.at_statement_start() {
            if let Some(TokenTree::Punct(p)) = self.next() {
                if p.as_char() == ';' {
                    return;
                }
            }
        }
    }

    /// Recovery at the top level: skips to just after the next `;`, or to just before the
    /// next `surface`, `fn` or doc comment.
    pub(crate) fn skip_item(&self) {
        while !self.is_empty()
            && !self.peek_ident("surface")
            && !self.peek_ident("fn")
            && !self.peek_punct('#')
        {
            if let Some(TokenTree::Punct(p)) = self.next() {
                if p.as_char() == ';' {
                    return;
                }
            }
        }
    }

    /// Consumes everything left.
    pub(crate) fn drain(&self) {
        while self.next().is_some() {}
    }
}

/// Parses the contents of `group` with `f`, which sees a [`Stream`] ending at the group's
/// closing delimiter. `f` must consume every token (recovery drains what is left).
pub(crate) fn nested<T>(
    sink: &mut Sink,
    group: &Group,
    f: impl FnOnce(&mut Sink, &Stream<'_>) -> PResult<T>,
) -> PResult<T> {
    let end_desc = match group.delimiter() {
        Delimiter::Parenthesis => "`)`",
        Delimiter::Brace => "`}`",
        Delimiter::Bracket => "`]`",
        Delimiter::None => "end of group",
    };
    run(sink, group.stream(), group.span_close(), end_desc, f)
}

/// Runs `f` over `tokens` (see [`nested`]).
pub(crate) fn run<T>(
    sink: &mut Sink,
    tokens: proc_macro2::TokenStream,
    end: Span,
    end_desc: &'static str,
    f: impl FnOnce(&mut Sink, &Stream<'_>) -> PResult<T>,
) -> PResult<T> {
    let mut result = Err(Fail);
    let parser = |input: ParseStream<'_>| -> syn::Result<()> {
        let stream = Stream {
            input,
            end,
            end_desc,
        };
        result = f(sink, &stream);
        stream.drain();
        Ok(())
    };
    // The closure drains its input and never returns an error, so `parse2` cannot fail; if it
    // did, the result stays `Err(Fail)` and the caller recovers as for any other error.
    let _ = parser.parse2(tokens);
    result
}

/// A token as messages name it.
pub(crate) fn describe(tt: &TokenTree) -> String {
    match tt {
        TokenTree::Group(g) => match g.delimiter() {
            Delimiter::Parenthesis => "`(`".into(),
            Delimiter::Brace => "`{`".into(),
            Delimiter::Bracket => "`[`".into(),
            Delimiter::None => "a group".into(),
        },
        TokenTree::Ident(i) => format!("`{i}`"),
        TokenTree::Punct(p) => format!("`{}`", p.as_char()),
        TokenTree::Literal(l) => {
            let text = l.to_string();
            if text.starts_with('"') || text.starts_with('r') || text.starts_with('b') {
                "a string literal".into()
            } else if text.starts_with('\'') {
                "a character literal".into()
            } else {
                format!("`{text}`")
            }
        }
    }
}
