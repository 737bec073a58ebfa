//! Name resolution of one expression in one scope, with the checks that need the resolved
//! tree: arity, non-C² functions, literal division by zero, constants outside a function's
//! domain.

use std::collections::HashMap;

use proc_macro2::Span;

use super::names::{self, alias, non_c2, suggest};
use super::resolved::const_value;
use super::{Constant, RExpr};
use crate::ast::{BinOp, Expr, Name};
use crate::diagnostic::{NoteExt, Sink};
use crate::graph::{Func, Var};

/// What names an expression can see.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Scope<'a> {
    /// A `param`'s default: numbers, `pi`, `e` and built-in functions only.
    Const,
    /// A `fn` body: its arguments, `pi`, `e`.
    Fn { args: &'a HashMap<String, usize> },
    /// A surface's `let`s and `f`: coordinates, constants, params and lets.
    Surface {
        params: &'a HashMap<String, u32>,
        lets: &'a HashMap<String, usize>,
        grids: &'a HashMap<String, usize>,
    },
}

/// Resolves expressions, recording what they use.
pub(crate) struct Resolver<'a, 's> {
    sink: &'s mut Sink,
    fn_index: &'a HashMap<String, usize>,
    /// Name, arity and span of each `fn` of the file.
    fn_sigs: &'a [(String, usize, Span)],
    scope: Scope<'a>,
    /// `fn`s called (index, call span).
    pub(crate) calls: Vec<(usize, Span)>,
    /// `let`s used (by declaration index).
    pub(crate) lets_used: Vec<usize>,
    /// `param`s used.
    pub(crate) params_used: Vec<usize>,
    /// `grid`s used.
    pub(crate) grids_used: Vec<usize>,
}

impl<'a, 's> Resolver<'a, 's> {
    pub(crate) fn new(
        sink: &'s mut Sink,
        fn_index: &'a HashMap<String, usize>,
        fn_sigs: &'a [(String, usize, Span)],
        scope: Scope<'a>,
    ) -> Self {
        Resolver {
            sink,
            fn_index,
            fn_sigs,
            scope,
            calls: Vec::new(),
            lets_used: Vec::new(),
            params_used: Vec::new(),
            grids_used: Vec::new(),
        }
    }

    /// Resolves `e`; errors become [`RExpr::Error`] after being reported.
    pub(crate) fn expr(&mut self, e: &Expr) -> RExpr {
        match e {
            Expr::Num { value, integer, .. } => RExpr::Num {
                value: *value,
                integer: *integer,
            },
            Expr::Name(name) => self.name(name),
            Expr::Neg { operand, .. } => RExpr::Neg(Box::new(self.expr(operand))),
            Expr::Paren { inner, .. } => self.expr(inner),
            Expr::Error(_) => RExpr::Error,
            Expr::Binary {
                op,
                op_span,
                lhs,
                rhs,
            } => {
                let a = self.expr(lhs);
                let b = self.expr(rhs);
                self.check_division(*op, *op_span, &a, &b);
                RExpr::Bin(*op, Box::new(a), Box::new(b))
            }
            Expr::Call { name, args, .. } => {
                let args: Vec<RExpr> = args.iter().map(|a| self.expr(a)).collect();
                self.call(name, args)
            }
        }
    }

    /// Literal division by zero: `u / 0` and `0^-n`.
    fn check_division(&mut self, op: BinOp, span: Span, a: &RExpr, b: &RExpr) {
        match op {
            BinOp::Div if const_value(b) == Some(0.0) => {
                self.sink
                    .error(span, "division by zero")
                    .add_note("the divisor is a constant equal to 0");
            }
            BinOp::Pow
                if const_value(a) == Some(0.0) && const_value(b).is_some_and(|v| v < 0.0) =>
            {
                self.sink
                    .error(span, "division by zero")
                    .add_note("0 raised to a negative power is 1 / 0");
            }
            _ => {}
        }
    }

    fn name(&mut self, name: &Name) -> RExpr {
        let text = name.text.as_str();
        match self.scope {
            Scope::Fn { args } => {
                if let Some(&k) = args.get(text) {
                    return RExpr::Arg(k);
                }
            }
            Scope::Surface {
                params,
                lets,
                grids,
            } => {
                if let Some(&k) = grids.get(text) {
                    self.grids_used.push(k);
                    self.sink
                        .error(name.span, format!("`{text}` is a grid, not a value"))
                        .add_help(format!(
                            "call it at a point of the grid, like `{text}(x, y)`"
                        ));
                    return RExpr::Error;
                }
                if let Some(var) = coordinate(text) {
                    return RExpr::Var(var);
                }
                if let Some(&i) = params.get(text) {
                    self.params_used.push(i as usize);
                    return RExpr::Param(i);
                }
                if let Some(&k) = lets.get(text) {
                    self.lets_used.push(k);
                    return RExpr::Let(k);
                }
            }
            Scope::Const => {}
        }
        match text {
            "pi" => return RExpr::Const(Constant::Pi),
            "e" => return RExpr::Const(Constant::E),
            _ => {}
        }
        let span = name.span;
        if let Scope::Const = self.scope {
            self.sink
                .error(
                    span,
                    format!("a param's default must be a constant, found `{text}`"),
                )
                .add_help("write a number like `30` or `-2.5e-3` (`pi` and `e` are allowed)");
            return RExpr::Error;
        }
        if text == "f" {
            self.sink
                .error(span, "`f` cannot be used in an expression")
                .add_note("`f` is the surface's equation; name shared parts with `let`");
            return RExpr::Error;
        }
        if Func::from_name(text).is_some() || self.fn_index.contains_key(text) {
            self.sink
                .error(span, format!("`{text}` is a function, not a value"))
                .add_help(format!("call it, like `{text}(x)`"));
            return RExpr::Error;
        }
        let candidates = self.value_names();
        let d = self.sink.error(span, format!("unknown name `{text}`"));
        if text == "\u{3c0}" {
            d.add_help("write `pi`");
        } else if text.contains(['\u{b7}', '\u{22c5}']) {
            // A middle dot is a Unicode identifier character: `x·y` lexes as one name.
            d.add_help("write `*` to multiply");
        } else if !text.is_ascii() {
            d.add_help("names are made of ASCII letters, digits and `_`");
        } else if let Some(best) = suggest(text, &candidates) {
            d.add_help(format!("did you mean `{best}`?"));
        }
        if let Scope::Fn { .. } = self.scope {
            d.add_note(format!(
                "a `fn` sees only its arguments and `pi`, `e`; pass `{text}` as an argument"
            ));
        }
        RExpr::Error
    }

    /// The value names visible here, for "did you mean".
    fn value_names(&self) -> Vec<String> {
        let mut names: Vec<String> = vec!["pi".into(), "e".into()];
        match self.scope {
            Scope::Fn { args } => names.extend(args.keys().cloned()),
            Scope::Surface { params, lets, .. } => {
                names.extend(["x", "y", "z"].map(String::from));
                names.extend(params.keys().cloned());
                names.extend(lets.keys().cloned());
            }
            Scope::Const => {}
        }
        names.sort();
        names
    }

    fn call(&mut self, name: &Name, args: Vec<RExpr>) -> RExpr {
        let text = name.text.as_str();
        let span = name.span;
        if let Scope::Surface { grids, .. } = self.scope {
            if let Some(&k) = grids.get(text) {
                self.grids_used.push(k);
                let [u, v]: [RExpr; 2] = match args.try_into() {
                    Ok(uv) => uv,
                    Err(args) => {
                        self.sink
                            .error(
                                span,
                                format!(
                                    "grid `{text}` takes 2 arguments (east, north) but {} given",
                                    were(args.len())
                                ),
                            )
                            .add_help(format!("write `{text}(x, y)`"));
                        return RExpr::Error;
                    }
                };
                return RExpr::Grid(k, Box::new(u), Box::new(v), span);
            }
        }
        if let Some(&k) = self.fn_index.get(text) {
            let (_, arity, def_span) = self.fn_sigs[k];
            if args.len() != arity {
                let location = names::location(self.sink, def_span);
                self.sink
                    .error(
                        span,
                        format!(
                            "`{text}` takes {} but {} given",
                            plural(arity, "argument"),
                            were(args.len())
                        ),
                    )
                    .add_note(format!("`fn {text}` is defined at {location}"));
                return RExpr::Error;
            }
            self.calls.push((k, span));
            return RExpr::User(k, args);
        }
        if let Some(func) = Func::from_name(text) {
            if args.len() != 1 {
                self.sink.error(
                    span,
                    format!("`{text}` takes 1 argument but {} given", were(args.len())),
                );
                return RExpr::Error;
            }
            let arg = args.into_iter().next().unwrap_or(RExpr::Error);
            if let Some(v) = const_value(&arg) {
                let result = names::eval_func(func, v);
                if v.is_finite() && !result.is_finite() {
                    self.sink.error(
                        span,
                        format!("`{text}({v})` is {result}: the constant argument is outside the domain of `{text}`"),
                    );
                    return RExpr::Error;
                }
            }
            return RExpr::Builtin(func, Box::new(arg));
        }
        if let Some((why, help)) = non_c2(text) {
            self.sink
                .error(span, format!("`{text}` is not twice continuously differentiable: {why}"))
                .add_note("rolling contact needs a C² surface: the normal ∇f/‖∇f‖ and the Hessian of f must be continuous")
                .add_help(help);
            return RExpr::Error;
        }
        if self.value_names().iter().any(|n| n == text) {
            // Resolve it as a value all the same, so that it counts as used.
            let _ = self.name(name);
            self.sink
                .error(span, format!("`{text}` is not a function"))
                .add_help(format!(
                    "a product is written with `*`, like `{text} * (…)`"
                ));
            return RExpr::Error;
        }
        let d = self.sink.error(span, format!("unknown function `{text}`"));
        if let Some(advice) = alias(text) {
            d.add_help(advice);
        } else {
            let mut candidates: Vec<&str> = Func::ALL.iter().map(|f| f.name()).collect();
            candidates.extend(self.fn_index.keys().map(String::as_str));
            candidates.sort_unstable();
            if let Some(best) = suggest(text, candidates) {
                d.add_help(format!("did you mean `{best}`?"));
            } else {
                d.add_note("the functions are exp, ln, sqrt, sin, cos, tan, tanh, sinh, cosh, atan, asin, acos and the file's `fn`s");
            }
        }
        RExpr::Error
    }
}

/// The coordinate called `name`.
fn coordinate(name: &str) -> Option<Var> {
    match name {
        "x" => Some(Var::X),
        "y" => Some(Var::Y),
        "z" => Some(Var::Z),
        _ => None,
    }
}

/// `1 argument`, `3 arguments`.
fn plural(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}

/// `1 was`, `2 were`.
fn were(n: usize) -> String {
    if n == 1 {
        "1 was".into()
    } else {
        format!("{n} were")
    }
}
