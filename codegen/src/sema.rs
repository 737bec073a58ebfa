//! Semantic checks: names resolved (with "did you mean"), arities, duplicate definitions,
//! exactly one `f`, `let` and `fn` cycles, non-C² functions, literal division by zero,
//! constant parameter defaults. The result, a [`Program`], is resolved (every name is an
//! index) and ordered (every `let` after the `let`s it uses), so lowering cannot fail.
//!
//! Scoping (see the crate documentation): a surface body is a set of definitions, in any
//! order; its `let`s and `f` see `x y z`, `pi e`, its `param`s and its `let`s. A `fn` sees
//! only its arguments and `pi e`, and may call any `fn` of the file, except itself (they are
//! inlined, so recursion is an error).

mod names;
mod resolve;

use std::collections::HashMap;

use proc_macro2::Span;

pub(crate) use names::suggest;

use crate::ast::{self, BinOp, Item, Stmt};
use crate::diagnostic::{NoteExt, Sink};
use crate::graph::{Func, Var};
use crate::ir::{GridDef, ParamDef};
use resolve::{Resolver, Scope};

/// A resolved expression.
#[derive(Clone, Debug)]
pub(crate) enum RExpr {
    Num {
        value: f64,
        integer: Option<i32>,
    },
    /// `pi` or `e`.
    Const(Constant),
    Var(Var),
    Param(u32),
    /// A `let` of the surface, by its position in [`RSurface::lets`].
    Let(usize),
    /// Argument `.0` of the enclosing `fn`.
    Arg(usize),
    Neg(Box<RExpr>),
    Bin(BinOp, Box<RExpr>, Box<RExpr>),
    Builtin(Func, Box<RExpr>),
    /// A call of [`Program::fns`]`[.0]`.
    User(usize, Vec<RExpr>),
    /// Grid `.0` of the surface ([`RSurface::grids`]) at `(.1, .2)`; `.3` is the call's span.
    Grid(usize, Box<RExpr>, Box<RExpr>, Span),
    /// A syntax or name error was reported here.
    Error,
}

/// The named constants.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Constant {
    Pi,
    E,
}

impl Constant {
    pub(crate) fn value(self) -> f64 {
        match self {
            Constant::Pi => std::f64::consts::PI,
            Constant::E => std::f64::consts::E,
        }
    }
}

/// A resolved `fn`.
#[derive(Clone, Debug)]
pub(crate) struct RFn {
    pub(crate) body: RExpr,
}

/// A resolved surface.
#[derive(Clone, Debug)]
pub(crate) struct RSurface {
    pub(crate) name: String,
    pub(crate) doc: String,
    pub(crate) source: String,
    pub(crate) params: Vec<ParamDef>,
    /// The `grid`s, in order of declaration.
    pub(crate) grids: Vec<GridDef>,
    /// The `let`s, each after those it uses.
    pub(crate) lets: Vec<RExpr>,
    pub(crate) f: RExpr,
    /// The span of `f` in `f = …;`.
    pub(crate) f_span: Span,
}

/// A checked file.
#[derive(Clone, Debug, Default)]
pub(crate) struct Program {
    pub(crate) fns: Vec<RFn>,
    pub(crate) surfaces: Vec<RSurface>,
}

/// How long a chain of `fn`s calling `fn`s may be (inlining recurses once per link).
const MAX_FN_CHAIN: usize = 32;

/// Checks `file`, reporting every problem to `sink`.
pub(crate) fn check(file: &ast::File, sink: &mut Sink) -> Program {
    let fn_defs: Vec<&ast::FnDef> = file
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Fn(f) => Some(f),
            Item::Surface(_) => None,
        })
        .collect();
    let mut fn_index: HashMap<String, usize> = HashMap::new();
    for (i, def) in fn_defs.iter().enumerate() {
        let name = &def.name.text;
        if Func::from_name(name).is_some() {
            sink.error(def.name.span, format!("`{name}` is a built-in function"))
                .add_help("give your `fn` another name");
        } else if let Some(&first) = fn_index.get(name) {
            let first_at = names::location(sink, fn_defs[first].name.span);
            sink.error(def.name.span, format!("`fn {name}` is defined twice"))
                .add_note(format!("first defined at {first_at}"));
        } else {
            fn_index.insert(name.clone(), i);
        }
    }
    let fn_sigs: Vec<(String, usize, Span)> = fn_defs
        .iter()
        .map(|d| (d.name.text.clone(), d.params.len(), d.name.span))
        .collect();

    let mut fns = Vec::new();
    let mut calls: Vec<Vec<(usize, Span)>> = Vec::new();
    for def in &fn_defs {
        let mut args: HashMap<String, usize> = HashMap::new();
        for (k, p) in def.params.iter().enumerate() {
            if names::is_constant(&p.text) {
                sink.error(
                    p.span,
                    format!("`{}` is a constant and cannot name an argument", p.text),
                );
            } else if args.insert(p.text.clone(), k).is_some() {
                sink.error(p.span, format!("argument `{}` is defined twice", p.text));
            }
        }
        let mut r = Resolver::new(sink, &fn_index, &fn_sigs, Scope::Fn { args: &args });
        let body = r.expr(&def.body);
        calls.push(std::mem::take(&mut r.calls));
        fns.push(RFn { body });
    }
    check_fn_cycles(sink, &fn_defs, &calls);

    let mut program = Program {
        fns,
        surfaces: Vec::new(),
    };
    let mut surface_names: HashMap<String, Span> = HashMap::new();
    for item in &file.items {
        if let Item::Surface(def) = item {
            if let Some(&first) = surface_names.get(&def.name.text) {
                let first_at = names::location(sink, first);
                sink.error(
                    def.name.span,
                    format!("surface `{}` is defined twice", def.name.text),
                )
                .add_note(format!("first defined at {first_at}"));
            } else {
                surface_names.insert(def.name.text.clone(), def.name.span);
            }
            if let Some(s) = surface(sink, def, &fn_index, &fn_sigs) {
                program.surfaces.push(s);
            }
        }
    }
    program
}

/// Reports recursion among `fn`s, and call chains too long to inline.
fn check_fn_cycles(sink: &mut Sink, defs: &[&ast::FnDef], calls: &[Vec<(usize, Span)>]) {
    let deps: Vec<Vec<usize>> = calls
        .iter()
        .map(|c| c.iter().map(|&(k, _)| k).collect())
        .collect();
    let (order, cycles) = names::topo_order(&deps);
    for cycle in cycles {
        let first = cycle[0];
        let path: Vec<String> = cycle
            .iter()
            .chain(std::iter::once(&first))
            .map(|&k| format!("`{}`", defs[k].name.text))
            .collect();
        let message = if cycle.len() == 1 {
            format!("`fn {}` calls itself", defs[first].name.text)
        } else {
            format!("`fn`s call each other in a cycle: {}", path.join(" → "))
        };
        sink.error(defs[first].name.span, message)
            .add_note("`fn`s are inlined where they are called, so they cannot be recursive");
    }
    // Longest call chain below each fn, in callee-first order.
    let mut chain = vec![1usize; defs.len()];
    for &k in &order {
        chain[k] = 1 + deps[k].iter().map(|&c| chain[c]).max().unwrap_or(0);
        if chain[k] == MAX_FN_CHAIN + 1 {
            sink.error(
                defs[k].name.span,
                format!(
                    "`fn {}` starts a chain of more than {MAX_FN_CHAIN} nested `fn` calls",
                    defs[k].name.text
                ),
            );
        }
    }
}

/// Checks one surface; `None` if it is too broken to lower (errors are reported).
fn surface(
    sink: &mut Sink,
    def: &ast::SurfaceDef,
    fn_index: &HashMap<String, usize>,
    fn_sigs: &[(String, usize, Span)],
) -> Option<RSurface> {
    if names::is_rust_keyword(&def.name.text) {
        sink.error(
            def.name.span,
            format!(
                "`{}` is a Rust keyword and cannot name a surface",
                def.name.text
            ),
        );
    } else if def.name.text.is_ascii()
        && !def.name.text.starts_with(|c: char| c.is_ascii_uppercase())
    {
        sink.warning(
            def.name.span,
            format!(
                "surface `{}` should start with an upper-case letter",
                def.name.text
            ),
        )
        .add_note("the surface becomes a Rust type of that name");
    }

    // Definitions: names, duplicates, reserved names.
    let mut defined: HashMap<String, Span> = HashMap::new();
    let mut params: Vec<(&ast::Name, &ast::Expr)> = Vec::new();
    let mut lets: Vec<(&ast::Name, &ast::Expr)> = Vec::new();
    let mut grids: Vec<(&ast::Name, &String)> = Vec::new();
    let mut f: Option<(Span, &ast::Expr)> = None;
    for stmt in &def.stmts {
        match stmt {
            Stmt::Grid { name, path, .. } => {
                if let Some(why) = names::reserved(&name.text) {
                    sink.error(
                        name.span,
                        format!("`{}` {why} and cannot be redefined", name.text),
                    );
                    continue;
                }
                if Func::from_name(&name.text).is_some() || fn_index.contains_key(&name.text) {
                    sink.error(
                        name.span,
                        format!("`{}` is a function and cannot name a grid", name.text),
                    )
                    .add_help(
                        "a grid is called like a function, `name(x, y)`: give it another name",
                    );
                    continue;
                }
                if names::is_rust_keyword(&name.text) {
                    sink.error(
                        name.span,
                        format!("`{}` is a Rust keyword and cannot name a grid", name.text),
                    )
                    .add_note("each `grid` becomes a field of the generated struct");
                }
                if let Some(&first) = defined.get(&name.text) {
                    let first_at = names::location(sink, first);
                    sink.error(name.span, format!("`{}` is defined twice", name.text))
                        .add_note(format!("first defined at {first_at}"));
                    continue;
                }
                defined.insert(name.text.clone(), name.span);
                grids.push((name, path));
            }
            Stmt::Param { name, value } | Stmt::Let { name, value } => {
                let is_param = matches!(stmt, Stmt::Param { .. });
                if let Some(why) = names::reserved(&name.text) {
                    sink.error(
                        name.span,
                        format!("`{}` {why} and cannot be redefined", name.text),
                    );
                    continue;
                }
                if is_param && names::is_rust_keyword(&name.text) {
                    sink.error(
                        name.span,
                        format!(
                            "`{}` is a Rust keyword and cannot name a parameter",
                            name.text
                        ),
                    )
                    .add_note("each `param` becomes a field of the generated struct");
                    // Still defined, so that its uses are not reported as unknown names.
                }
                if let Some(&first) = defined.get(&name.text) {
                    let first_at = names::location(sink, first);
                    sink.error(name.span, format!("`{}` is defined twice", name.text))
                        .add_note(format!("first defined at {first_at}"));
                    continue;
                }
                defined.insert(name.text.clone(), name.span);
                if is_param {
                    params.push((name, value));
                } else {
                    lets.push((name, value));
                }
            }
            Stmt::F { f: span, value } => match f {
                Some((first, _)) => {
                    let first_at = names::location(sink, first);
                    sink.error(*span, "`f` is defined twice")
                        .add_note(format!("first defined at {first_at}"))
                        .add_help("a surface has exactly one `f = …;`; combine them, or use `let` for parts");
                }
                None => f = Some((*span, value)),
            },
        }
    }
    let Some((f_span, f_expr)) = f else {
        sink.error(
            def.name.span,
            format!("surface `{}` has no `f = …;`", def.name.text),
        )
        .add_help("add the surface's equation, e.g. `f = z - h;` for a height field z = h(x, y)");
        return None;
    };

    // Parameter defaults: constants.
    let mut param_defs = Vec::new();
    for (name, value) in &params {
        let resolved = Resolver::new(sink, fn_index, fn_sigs, Scope::Const).expr(value);
        let default = match resolved::const_value(&resolved) {
            Some(v) if v.is_finite() => v,
            Some(_) => {
                sink.error(
                    value.span(),
                    format!("the default of `{}` is not a finite number", name.text),
                );
                0.0
            }
            None => {
                if !matches!(resolved, RExpr::Error) && !resolved::has_error(&resolved) {
                    sink.error(
                        value.span(),
                        format!("the default of `{}` must be a constant", name.text),
                    )
                    .add_help("write a number like `30` or `-2.5e-3` (`pi` and `e` are allowed)");
                }
                0.0
            }
        };
        param_defs.push(ParamDef {
            name: name.text.clone(),
            default,
        });
    }

    // Lets and f.
    let param_index: HashMap<String, u32> = params
        .iter()
        .enumerate()
        .map(|(i, (n, _))| (n.text.clone(), i as u32))
        .collect();
    let let_index: HashMap<String, usize> = lets
        .iter()
        .enumerate()
        .map(|(i, (n, _))| (n.text.clone(), i))
        .collect();
    let grid_index: HashMap<String, usize> = grids
        .iter()
        .enumerate()
        .map(|(i, (n, _))| (n.text.clone(), i))
        .collect();
    let scope = Scope::Surface {
        params: &param_index,
        lets: &let_index,
        grids: &grid_index,
    };
    let mut let_exprs = Vec::new();
    let mut let_deps = Vec::new();
    let mut param_used = vec![false; params.len()];
    let mut grid_used = vec![false; grids.len()];
    for (_, value) in &lets {
        let mut r = Resolver::new(sink, fn_index, fn_sigs, scope);
        let_exprs.push(r.expr(value));
        let_deps.push(std::mem::take(&mut r.lets_used));
        for p in r.params_used {
            param_used[p] = true;
        }
        for k in r.grids_used {
            grid_used[k] = true;
        }
    }
    let mut r = Resolver::new(sink, fn_index, fn_sigs, scope);
    let f_resolved = r.expr(f_expr);
    let f_deps = std::mem::take(&mut r.lets_used);
    for p in std::mem::take(&mut r.params_used) {
        param_used[p] = true;
    }
    for k in std::mem::take(&mut r.grids_used) {
        grid_used[k] = true;
    }

    let (order, cycles) = names::topo_order(&let_deps);
    for cycle in &cycles {
        let first = cycle[0];
        let message = if cycle.len() == 1 {
            format!("`{}` is defined in terms of itself", lets[first].0.text)
        } else {
            let path: Vec<String> = cycle
                .iter()
                .chain(std::iter::once(&first))
                .map(|&k| format!("`{}`", lets[k].0.text))
                .collect();
            format!(
                "`let`s defined in terms of each other: {}",
                path.join(" → ")
            )
        };
        sink.error(lets[first].0.span, message)
            .add_note("a `let` names a value; it cannot depend on itself");
    }

    // Unused definitions (reachability from f through the lets).
    let mut reached = vec![false; lets.len()];
    let mut stack = f_deps;
    while let Some(k) = stack.pop() {
        if !std::mem::replace(&mut reached[k], true) {
            stack.extend(let_deps[k].iter().copied());
        }
    }
    let in_cycle: Vec<usize> = cycles.iter().flatten().copied().collect();
    for (k, (name, _)) in lets.iter().enumerate() {
        if !reached[k] && !in_cycle.contains(&k) {
            sink.warning(
                name.span,
                format!("`let {}` is never used by `f`", name.text),
            );
        }
    }
    for (i, (name, _)) in params.iter().enumerate() {
        if !param_used[i] {
            sink.warning(name.span, format!("`param {}` is never used", name.text));
        }
    }
    for (k, (name, _)) in grids.iter().enumerate() {
        if !grid_used[k] {
            sink.warning(name.span, format!("`grid {}` is never used", name.text));
        }
    }
    if !cycles.is_empty() {
        return None;
    }

    // Renumber the lets in dependency order.
    let mut position = vec![0usize; lets.len()];
    for (pos, &k) in order.iter().enumerate() {
        position[k] = pos;
    }
    let ordered: Vec<RExpr> = order
        .iter()
        .map(|&k| resolved::renumber_lets(&let_exprs[k], &position))
        .collect();
    Some(RSurface {
        name: def.name.text.clone(),
        doc: def.doc.clone(),
        source: def.source.clone(),
        params: param_defs,
        grids: grids
            .iter()
            .map(|(name, path)| GridDef {
                name: name.text.clone(),
                path: (*path).clone(),
            })
            .collect(),
        lets: ordered,
        f: resolved::renumber_lets(&f_resolved, &position),
        f_span,
    })
}

pub(crate) mod resolved {
    //! Helpers over resolved expressions.
    use super::{Constant, RExpr};
    use crate::ast::BinOp;

    /// The value of an expression made of numbers, `pi`, `e` and built-in functions only.
    pub(crate) fn const_value(e: &RExpr) -> Option<f64> {
        Some(match e {
            RExpr::Num { value, .. } => *value,
            RExpr::Const(c) => c.value(),
            RExpr::Neg(a) => -const_value(a)?,
            RExpr::Bin(op, a, b) => {
                let (a, b) = (const_value(a)?, const_value(b)?);
                match op {
                    BinOp::Add => a + b,
                    BinOp::Sub => a - b,
                    BinOp::Mul => a * b,
                    BinOp::Div => a / b,
                    BinOp::Pow => a.powf(b),
                }
            }
            RExpr::Builtin(f, a) => crate::sema::names::eval_func(*f, const_value(a)?),
            RExpr::Var(_)
            | RExpr::Param(_)
            | RExpr::Let(_)
            | RExpr::Arg(_)
            | RExpr::User(..)
            | RExpr::Grid(..)
            | RExpr::Error => return None,
        })
    }

    /// Whether an error marker is inside `e`.
    pub(crate) fn has_error(e: &RExpr) -> bool {
        match e {
            RExpr::Error => true,
            RExpr::Neg(a) | RExpr::Builtin(_, a) => has_error(a),
            RExpr::Bin(_, a, b) => has_error(a) || has_error(b),
            RExpr::User(_, args) => args.iter().any(has_error),
            RExpr::Grid(_, a, b, _) => has_error(a) || has_error(b),
            _ => false,
        }
    }

    /// `e` with `Let(k)` replaced by `Let(position[k])`.
    pub(crate) fn renumber_lets(e: &RExpr, position: &[usize]) -> RExpr {
        let r = |a: &RExpr| Box::new(renumber_lets(a, position));
        match e {
            RExpr::Let(k) => RExpr::Let(position[*k]),
            RExpr::Neg(a) => RExpr::Neg(r(a)),
            RExpr::Builtin(f, a) => RExpr::Builtin(*f, r(a)),
            RExpr::Bin(op, a, b) => RExpr::Bin(*op, r(a), r(b)),
            RExpr::User(k, args) => RExpr::User(
                *k,
                args.iter().map(|a| renumber_lets(a, position)).collect(),
            ),
            RExpr::Grid(k, a, b, span) => RExpr::Grid(*k, r(a), r(b), *span),
            other => other.clone(),
        }
    }

    /// Whether `e` is `e` (the constant), for `e^u → exp(u)`.
    pub(crate) fn is_e(e: &RExpr) -> bool {
        matches!(e, RExpr::Const(Constant::E))
    }
}
