//! Errors and warnings of the terrain compiler, with their position, rendered like rustc's:
//!
//! ```text
//! error: unknown name `radus`
//!  --> surfaces/crater.surf:4:28
//!   |
//! 4 |     f = z + exp(depth * (x / radus)^2);
//!   |                              ^^^^^
//!   = help: did you mean `radius`?
//! ```
//!
//! Every stage pushes its diagnostics into one list (the crate-private `Sink`) and goes on, so all the
//! mistakes of a file are reported together, not only the first.

use std::fmt;

use proc_macro2::Span;

/// How bad a [`Diagnostic`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Severity {
    /// The surface is compiled, but probably not what the author meant.
    Warning,
    /// Nothing is compiled.
    Error,
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Severity::Warning => "warning",
            Severity::Error => "error",
        })
    }
}

/// One error or warning at one place of the source.
#[derive(Clone, Debug)]
pub struct Diagnostic {
    pub severity: Severity,
    /// What is wrong, and what was expected; one line, no trailing period.
    pub message: String,
    /// Where: the user's tokens (in the macro, the compiler points at them).
    pub span: Span,
    /// The file name given to [`crate::compile`].
    pub file: String,
    /// 1-based line of the span's start.
    pub line: usize,
    /// 1-based column (in characters) of the span's start.
    pub column: usize,
    /// Extra lines, each starting with `help:` or `note:`.
    pub notes: Vec<String>,
    /// The text of line `line`, for the snippet (empty when the source is not known, as in the
    /// macro, where rustc prints the snippet itself).
    pub source_line: String,
    /// Number of characters the caret covers (at least 1).
    pub width: usize,
}

impl Diagnostic {
    /// A diagnostic at `span`, its line and column taken from the span (proc-macro2's
    /// `span-locations`).
    pub fn new(severity: Severity, span: Span, file: &str, message: impl Into<String>) -> Self {
        let start = span.start();
        let end = span.end();
        let width = if end.line == start.line && end.column > start.column {
            end.column - start.column
        } else {
            1
        };
        Diagnostic {
            severity,
            message: message.into(),
            span,
            file: file.to_owned(),
            line: start.line,
            column: start.column + 1,
            notes: Vec::new(),
            source_line: String::new(),
            width,
        }
    }

    /// An error at `span`.
    pub fn error(span: Span, file: &str, message: impl Into<String>) -> Self {
        Self::new(Severity::Error, span, file, message)
    }

    /// A warning at `span`.
    pub fn warning(span: Span, file: &str, message: impl Into<String>) -> Self {
        Self::new(Severity::Warning, span, file, message)
    }

    /// Adds a `help: …` line.
    pub fn help(mut self, text: impl fmt::Display) -> Self {
        self.notes.push(format!("help: {text}"));
        self
    }

    /// Adds a `note: …` line.
    pub fn note(mut self, text: impl fmt::Display) -> Self {
        self.notes.push(format!("note: {text}"));
        self
    }

    /// Fills [`Diagnostic::source_line`] from the whole source text.
    pub fn with_source(mut self, source: &str) -> Self {
        if self.line >= 1 {
            if let Some(text) = source.lines().nth(self.line - 1) {
                self.source_line = text.trim_end().to_owned();
            }
        }
        self
    }

    /// The message and its notes as one text, for `compile_error!` (rustc adds the position
    /// and the snippet itself).
    pub fn message_with_notes(&self) -> String {
        let mut text = self.message.clone();
        for note in &self.notes {
            text.push('\n');
            text.push_str(note);
        }
        text
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{}: {}", self.severity, self.message)?;
        let gutter = self.line.to_string().len();
        let pad = " ".repeat(gutter);
        writeln!(f, "{pad}--> {}:{}:{}", self.file, self.line, self.column)?;
        if !self.source_line.is_empty() {
            writeln!(f, "{pad} |")?;
            writeln!(f, "{} | {}", self.line, visible(&self.source_line))?;
            // Tabs are kept so that the caret lines up with the text above it.
            let lead: String = self
                .source_line
                .chars()
                .take(self.column.saturating_sub(1))
                .map(|c| if c == '\t' { '\t' } else { ' ' })
                .collect();
            writeln!(f, "{pad} | {lead}{}", "^".repeat(self.width.max(1)))?;
        }
        for note in &self.notes {
            writeln!(f, "{pad} = {note}")?;
        }
        Ok(())
    }
}

/// `text` with its control characters (NUL, escape sequences, …) shown as the Unicode
/// control pictures (`␀`, `␛`), one character for one, so that a snippet never sends raw
/// control bytes to a terminal and the caret still lines up. Tabs are kept.
pub fn visible(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            '\t' => c,
            '\u{0}'..='\u{1f}' => char::from_u32(0x2400 + c as u32).unwrap_or('\u{fffd}'),
            '\u{7f}' => '\u{2421}',
            c if c.is_control() => '\u{fffd}',
            c => c,
        })
        .collect()
}

/// How a character is named in a message: itself, or its code point when it is invisible
/// (`U+0000`), so that no raw control character is ever printed.
pub fn shown_char(c: char) -> String {
    if c.is_control() || (c.is_whitespace() && c != ' ') || c == '\u{feff}' {
        format!("U+{:04X}", c as u32)
    } else {
        format!("`{c}`")
    }
}

/// Where a file stops being UTF-8 text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvalidUtf8 {
    /// 1-based line of the first byte that is not UTF-8.
    pub line: usize,
    /// 1-based column, in characters, of that byte.
    pub column: usize,
    /// The byte.
    pub byte: u8,
}

impl InvalidUtf8 {
    /// The error a file with these bytes gets.
    pub fn diagnostic(&self, file: &str) -> Diagnostic {
        let mut d = Diagnostic::error(
            Span::call_site(),
            file,
            format!("the file is not UTF-8 text: byte 0x{:02X} here", self.byte),
        )
        .help("save the file as UTF-8 (terrain files are text)");
        (d.line, d.column) = (self.line, self.column);
        d
    }
}

impl fmt::Display for InvalidUtf8 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "not UTF-8 text: byte 0x{:02X} at line {}, column {}",
            self.byte, self.line, self.column
        )
    }
}

impl std::error::Error for InvalidUtf8 {}

/// `bytes` as text, or the line and column of the first byte that is not UTF-8.
pub fn utf8_text(bytes: &[u8]) -> Result<&str, InvalidUtf8> {
    std::str::from_utf8(bytes).map_err(|e| {
        let good = std::str::from_utf8(&bytes[..e.valid_up_to()])
            .expect("the bytes up to valid_up_to are UTF-8");
        let line_start = good.rfind('\n').map_or(0, |i| i + 1);
        InvalidUtf8 {
            line: good.matches('\n').count() + 1,
            column: good[line_start..].chars().count() + 1,
            byte: bytes[e.valid_up_to()],
        }
    })
}

/// All the diagnostics of one compilation (at least one of them an error when returned as
/// `Err`), in source order.
#[derive(Clone, Debug, Default)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl Diagnostics {
    /// Renders every diagnostic, taking the snippet lines from `source` where a diagnostic
    /// does not carry its own, then a summary line (`error: could not compile …`).
    pub fn render(&self, source: &str) -> String {
        let mut out = String::new();
        for d in &self.0 {
            let d = if d.source_line.is_empty() {
                d.clone().with_source(source)
            } else {
                d.clone()
            };
            out.push_str(&d.to_string());
            out.push('\n');
        }
        out.push_str(&self.summary());
        out
    }

    /// Number of errors (not counting warnings).
    pub fn error_count(&self) -> usize {
        self.0
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count()
    }

    /// `error: could not compile `file` due to 2 previous errors`, or for warnings alone
    /// `warning: `file` generated 1 warning`; nothing for an empty list.
    fn summary(&self) -> String {
        let file = self.0.first().map(|d| d.file.as_str()).unwrap_or("<input>");
        let errors = self.error_count();
        let warnings = self.0.len() - errors;
        let s = |n: usize| if n == 1 { "" } else { "s" };
        if errors > 0 {
            format!(
                "error: could not compile `{file}` due to {errors} previous error{}\n",
                s(errors)
            )
        } else if warnings > 0 {
            format!(
                "warning: `{file}` generated {warnings} warning{}\n",
                s(warnings)
            )
        } else {
            String::new()
        }
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for d in &self.0 {
            writeln!(f, "{d}")?;
        }
        f.write_str(&self.summary())
    }
}

impl std::error::Error for Diagnostics {}

/// Where the stages of the compiler put their diagnostics (serde_derive's `Ctxt`): pushing
/// never stops a stage, which recovers and goes on.
#[derive(Debug)]
pub(crate) struct Sink {
    file: String,
    source: Option<String>,
    diagnostics: Vec<Diagnostic>,
}

impl Sink {
    /// A sink for `file`; `source` (when known) fills the snippet lines.
    pub(crate) fn new(file: &str, source: Option<&str>) -> Self {
        Sink {
            file: file.to_owned(),
            source: source.map(str::to_owned),
            diagnostics: Vec::new(),
        }
    }

    /// The file name diagnostics are reported against.
    pub(crate) fn file(&self) -> &str {
        &self.file
    }

    /// An error at `span`; returns it so that the caller can add notes.
    pub(crate) fn error(&mut self, span: Span, message: impl Into<String>) -> &mut Diagnostic {
        let d = Diagnostic::error(span, &self.file, message);
        self.push(d)
    }

    /// A warning at `span`.
    pub(crate) fn warning(&mut self, span: Span, message: impl Into<String>) -> &mut Diagnostic {
        let d = Diagnostic::warning(span, &self.file, message);
        self.push(d)
    }

    /// Adds a diagnostic.
    pub(crate) fn push(&mut self, d: Diagnostic) -> &mut Diagnostic {
        let d = match &self.source {
            Some(source) => d.with_source(source),
            None => d,
        };
        self.diagnostics.push(d);
        let last = self.diagnostics.len() - 1;
        &mut self.diagnostics[last]
    }

    /// Whether an error (not a warning) was reported.
    pub(crate) fn has_errors(&self) -> bool {
        self.diagnostics
            .iter()
            .any(|d| d.severity == Severity::Error)
    }

    /// Ends the compilation: `Err` with everything if there is an error, else the warnings.
    pub(crate) fn finish(mut self) -> Result<Vec<Diagnostic>, Diagnostics> {
        // Stable sort: source order, and within one position the order of the stages.
        self.diagnostics.sort_by_key(|d| (d.line, d.column));
        if self.has_errors() {
            Err(Diagnostics(self.diagnostics))
        } else {
            Ok(self.diagnostics)
        }
    }
}

/// Helpers to add notes to a `&mut Diagnostic` returned by [`Sink`].
pub(crate) trait NoteExt {
    fn add_help(&mut self, text: impl fmt::Display) -> &mut Self;
    fn add_note(&mut self, text: impl fmt::Display) -> &mut Self;
}

impl NoteExt for Diagnostic {
    fn add_help(&mut self, text: impl fmt::Display) -> &mut Self {
        self.notes.push(format!("help: {text}"));
        self
    }
    fn add_note(&mut self, text: impl fmt::Display) -> &mut Self {
        self.notes.push(format!("note: {text}"));
        self
    }
}
