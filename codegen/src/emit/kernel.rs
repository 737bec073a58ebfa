//! One straight-line function body: the needed nodes of some outputs, in node order, as `let`s
//! for the nodes used more than once (and for every library call), with single-use nodes
//! inlined into their one user. Parentheses come from the graph: an operand is wrapped exactly
//! when its own precedence is lower than its position needs.

use std::collections::HashMap;

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::graph::{Func, Graph, Id, Node};
use crate::opcount::OpCount;
use crate::plan::Plan;

/// A lowered function body.
pub(crate) struct Kernel {
    /// Hoisted constants, then the node statements, in order.
    pub stmts: Vec<TokenStream>,
    /// One expression per requested output.
    pub outputs: Vec<TokenStream>,
    /// The operations of `stmts` and `outputs`.
    pub count: OpCount,
    /// Whether the body reads the point `p`.
    pub uses_point: bool,
}

/// Rust precedence levels that matter for the expressions emitted here, loosest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
    Unary,
    Atom,
}

struct Ex {
    ts: TokenStream,
    prec: Prec,
}

impl Ex {
    fn atom(ts: TokenStream) -> Ex {
        Ex {
            ts,
            prec: Prec::Atom,
        }
    }

    /// The tokens, parenthesised if the expression binds looser than `min`.
    fn at(self, min: Prec) -> TokenStream {
        let ts = self.ts;
        if self.prec < min {
            quote!((#ts))
        } else {
            ts
        }
    }
}

/// The deepest nesting of inlined operations in one emitted expression.
const MAX_INLINE_DEPTH: u32 = 24;

/// The nodes of `outputs`' kernel that depend on the parameters alone (no coordinate, no
/// grid), are not a constant or a parameter themselves, and are read by a node that is not
/// parameter-only (or are an output): what [`Surface::prepare`](tumbleweed_runtime::Surface)
/// computes once and `eval_prepared` reads, at most `PREPARED_LEN` of them, divisions and
/// calls first (the costliest), then in node order.
pub(crate) fn parameter_only(g: &Graph, outputs: &[Id]) -> Vec<Id> {
    let plan = Plan::new(g, outputs);
    let mut only = vec![false; g.len()];
    for &id in &plan.order {
        only[id.index()] = match g.node(id) {
            Node::Const(_) | Node::Param(_) => true,
            Node::Var(_) | Node::Grid(..) => false,
            node => node.children().all(|c| only[c.index()]),
        };
    }
    let mut read_outside = vec![false; g.len()];
    for &id in &plan.order {
        if !only[id.index()] {
            for c in g.node(id).children() {
                read_outside[c.index()] = true;
            }
        }
    }
    for o in outputs {
        read_outside[o.index()] = true;
    }
    let mut hoisted: Vec<Id> = plan
        .order
        .iter()
        .copied()
        .filter(|&id| {
            only[id.index()]
                && read_outside[id.index()]
                && !matches!(g.node(id), Node::Const(_) | Node::Param(_))
        })
        .collect();
    let costly = |id: Id| {
        !matches!(
            g.node(id),
            Node::Div(..) | Node::Call(..) | Node::Powf(..) | Node::Powi(_, -1 | -2)
        )
    };
    hoisted.sort_by_key(|&id| (costly(id), id.0));
    hoisted.truncate(tumbleweed_runtime::PREPARED_LEN);
    hoisted.sort_by_key(|id| id.0);
    hoisted
}

/// Lowers `outputs` of `g`. `rt` is the path of the runtime crate; `params[i]` the field of
/// parameter `i`, `grids[k]` the field holding grid `k`'s spline.
pub(crate) fn lower(
    g: &Graph,
    outputs: &[Id],
    rt: &TokenStream,
    params: &[Ident],
    grids: &[Ident],
) -> Kernel {
    lower_prepared(g, outputs, rt, params, grids, &[])
}

/// [`lower`] with the nodes `hoisted` read as `prepared.0[i]` (`i` their position in
/// `hoisted`) instead of computed ([`parameter_only`]).
pub(crate) fn lower_prepared(
    g: &Graph,
    outputs: &[Id],
    rt: &TokenStream,
    params: &[Ident],
    grids: &[Ident],
    hoisted: &[Id],
) -> Kernel {
    let plan = Plan::with_leaves(g, outputs, hoisted);
    let hoisted: HashMap<Id, usize> = hoisted.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    // Per grid call: whether anything but `h` is needed (then one `eval` computes all six
    // outputs; otherwise the cheaper `value`).
    let mut derivatives_needed: HashMap<(u16, Id, Id), bool> = HashMap::new();
    for &id in &plan.order {
        if let Node::Grid(r, u, v) = g.node(id) {
            *derivatives_needed.entry((r.grid, u, v)).or_default() |= r.part() != Some(0);
        }
    }
    let mut forced = vec![false; g.len()];
    for &id in &plan.order {
        match g.node(id) {
            Node::Powi(a, 2 | 3 | -2) => forced[a.index()] = true,
            Node::Call(Func::Tanh, a) => forced[a.index()] = true,
            _ => {}
        }
    }
    // Inlined expressions nest at most `MAX_INLINE_DEPTH` deep: a long chain of single-use
    // nodes (a sum of a thousand terms) gets a `let` every so often, which bounds both the
    // emitter's recursion and the nesting rustc and prettyplease see.
    let mut depth = vec![0u32; g.len()];
    for &id in &plan.order {
        let node = g.node(id);
        if matches!(node, Node::Const(_) | Node::Var(_) | Node::Param(_))
            || hoisted.contains_key(&id)
        {
            continue;
        }
        let bound = |c: Id| {
            matches!(g.node(c), Node::Call(..) | Node::Grid(..))
                || plan.uses[c.index()] > 1
                || forced[c.index()]
                || hoisted.contains_key(&c)
        };
        let d = 1 + node
            .children()
            .filter(|&c| !bound(c))
            .map(|c| depth[c.index()])
            .max()
            .unwrap_or(0);
        if d > MAX_INLINE_DEPTH {
            forced[id.index()] = true;
            depth[id.index()] = 0;
        } else {
            depth[id.index()] = d;
        }
    }
    let mut l = Lowerer {
        g,
        rt,
        params,
        grids,
        derivatives_needed,
        grid_calls: HashMap::new(),
        grid_parts: HashMap::new(),
        plan,
        forced,
        hoisted,
        names: HashMap::new(),
        consts: Vec::new(),
        const_names: HashMap::new(),
        stmts: Vec::new(),
        last_simple: None,
        count: OpCount::default(),
    };
    let mut uses_point = false;
    for i in 0..l.plan.order.len() {
        let id = l.plan.order[i];
        match g.node(id) {
            _ if l.hoisted.contains_key(&id) => {}
            Node::Var(v) => {
                uses_point = true;
                let (name, k) = (format_ident!("{}", v.name()), v as usize);
                let field = format_ident!("{}", ["x", "y", "z"][k]);
                l.simple(name, quote!(p.#field));
            }
            Node::Const(_) | Node::Param(_) => {}
            Node::Grid(..) => l.grid(id),
            _ if l.bound(id) && !l.names.contains_key(&id) => l.statement(id),
            _ => {}
        }
    }
    let mut outputs: Vec<TokenStream> = outputs.iter().map(|&o| l.expr(o).ts).collect();
    // `let v = e; v` is `e` (clippy's `let_and_return`).
    if let ([out], Some((name, expr))) = (outputs.as_mut_slice(), &l.last_simple) {
        if *name == out.to_string() {
            *out = expr.clone();
            l.stmts.pop();
        }
    }
    let mut stmts = std::mem::take(&mut l.consts);
    stmts.append(&mut l.stmts);
    Kernel {
        stmts,
        outputs,
        count: l.count,
        uses_point,
    }
}

struct Lowerer<'a> {
    g: &'a Graph,
    rt: &'a TokenStream,
    params: &'a [Ident],
    grids: &'a [Ident],
    /// See [`lower`].
    derivatives_needed: HashMap<(u16, Id, Id), bool>,
    /// The name of each grid call's result (`g7`: a `HeightEval`, or `h` alone).
    grid_calls: HashMap<(u16, Id, Id), Ident>,
    /// Each grid node as an expression (`g7.hx`).
    grid_parts: HashMap<Id, TokenStream>,
    plan: Plan,
    /// Nodes that must be a name because their user reads them twice.
    forced: Vec<bool>,
    /// Nodes read from `prepared` ([`lower_prepared`]): their position there.
    hoisted: HashMap<Id, usize>,
    names: HashMap<Id, Ident>,
    consts: Vec<TokenStream>,
    const_names: HashMap<u64, Ident>,
    stmts: Vec<TokenStream>,
    /// The last statement, if it is `let name = expr;`.
    last_simple: Option<(Ident, TokenStream)>,
    count: OpCount,
}

impl Lowerer<'_> {
    /// Pushes `let name = expr;`.
    fn simple(&mut self, name: Ident, expr: TokenStream) {
        self.stmts.push(quote!(let #name = #expr;));
        self.last_simple = Some((name, expr));
    }

    fn push(&mut self, stmt: TokenStream) {
        self.stmts.push(stmt);
        self.last_simple = None;
    }

    /// The node `id` of a grid call, and the call's statement the first time:
    /// `let g7 = self.dem.eval(u, v);` (or `.value(u, v)` when only `h` is needed).
    fn grid(&mut self, id: Id) {
        let Node::Grid(r, u, v) = self.g.node(id) else {
            return;
        };
        let key = (r.grid, u, v);
        let name = match self.grid_calls.get(&key) {
            Some(name) => name.clone(),
            None => {
                let name = format_ident!("g{}", id.0);
                let (a, b) = (self.expr(u).ts, self.expr(v).ts);
                let all = self.derivatives_needed.get(&key).copied().unwrap_or(true);
                let call = match self.grids.get(usize::from(r.grid)) {
                    Some(field) if all => {
                        self.count.call("grid_eval");
                        quote!(self.#field.eval(#a, #b))
                    }
                    Some(field) => {
                        self.count.call("grid_value");
                        quote!(self.#field.value(#a, #b))
                    }
                    // A grid the surface does not declare has no value.
                    None => {
                        let k = self.lit(f64::NAN);
                        quote!(#k)
                    }
                };
                self.push(quote!(let #name = #call;));
                self.grid_calls.insert(key, name.clone());
                name
            }
        };
        let known = self.grids.get(usize::from(r.grid)).is_some();
        let part = match (r.field(), known) {
            (Some(_), true) if !self.derivatives_needed.get(&key).copied().unwrap_or(true) => {
                quote!(#name)
            }
            (Some(field), true) => {
                let field = format_ident!("{field}");
                quote!(#name.#field)
            }
            (Some(_), false) => quote!(#name),
            // Above the second order (see `GridRef::MAX_ORDER`).
            (None, _) => {
                let k = self.lit(f64::NAN);
                quote!(#k)
            }
        };
        self.grid_parts.insert(id, part);
    }

    fn bound(&self, id: Id) -> bool {
        matches!(self.g.node(id), Node::Call(..) | Node::Grid(..))
            || self.plan.uses[id.index()] > 1
            || self.forced[id.index()]
    }

    fn name(&mut self, id: Id) -> Ident {
        let name = format_ident!("v{}", id.0);
        self.names.insert(id, name.clone());
        name
    }

    /// The name of the hoisted constant `value` (`let kN: T = convert(value);`).
    fn lit(&mut self, value: f64) -> Ident {
        let value = if value == 0.0 { 0.0 } else { value };
        if let Some(name) = self.const_names.get(&value.to_bits()) {
            return name.clone();
        }
        let name = format_ident!("k{}", self.const_names.len());
        let rt = self.rt;
        let v = if value.is_nan() {
            quote!(f64::NAN)
        } else if value.is_infinite() {
            if value > 0.0 {
                quote!(f64::INFINITY)
            } else {
                quote!(f64::NEG_INFINITY)
            }
        } else {
            let lit = Literal::f64_suffixed(value.abs());
            if value < 0.0 {
                quote!(-#lit)
            } else {
                quote!(#lit)
            }
        };
        self.consts
            .push(quote!(let #name: T = #rt::nalgebra::convert(#v);));
        self.const_names.insert(value.to_bits(), name.clone());
        name
    }

    /// `id` as an operand: its name, or its expression inlined.
    fn expr(&mut self, id: Id) -> Ex {
        if let Some(&i) = self.hoisted.get(&id) {
            let i = Literal::usize_unsuffixed(i);
            return Ex::atom(quote!(prepared.0[#i]));
        }
        match self.g.node(id) {
            Node::Var(v) => {
                let n = format_ident!("{}", v.name());
                Ex::atom(quote!(#n))
            }
            Node::Param(i) => match self.params.get(i as usize) {
                Some(field) => Ex::atom(quote!(self.#field)),
                // A parameter the surface does not declare has no value.
                None => {
                    let k = self.lit(f64::NAN);
                    Ex::atom(quote!(#k))
                }
            },
            Node::Const(c) => {
                let k = self.lit(c.0);
                Ex::atom(quote!(#k))
            }
            Node::Grid(..) => match self.grid_parts.get(&id) {
                Some(ts) => Ex::atom(ts.clone()),
                None => {
                    let k = self.lit(f64::NAN);
                    Ex::atom(quote!(#k))
                }
            },
            _ => match self.names.get(&id) {
                Some(n) => Ex::atom(quote!(#n)),
                None => self.inline(id),
            },
        }
    }

    /// The expression computing `id` from its operands.
    fn inline(&mut self, id: Id) -> Ex {
        let rt = self.rt;
        match self.g.node(id) {
            Node::Add(a, b) | Node::Sub(a, b) => {
                self.count.adds += 1;
                let a = self.expr(a).at(Prec::Sum);
                let b = self.expr(b).at(Prec::Product);
                let ts = if matches!(self.g.node(id), Node::Add(..)) {
                    quote!(#a + #b)
                } else {
                    quote!(#a - #b)
                };
                Ex {
                    ts,
                    prec: Prec::Sum,
                }
            }
            Node::Mul(a, b) | Node::Div(a, b) => {
                let a = self.expr(a).at(Prec::Product);
                let b = self.expr(b).at(Prec::Unary);
                let ts = if matches!(self.g.node(id), Node::Mul(..)) {
                    self.count.muls += 1;
                    quote!(#a * #b)
                } else {
                    self.count.divs += 1;
                    quote!(#a / #b)
                };
                Ex {
                    ts,
                    prec: Prec::Product,
                }
            }
            Node::Neg(a) => {
                self.count.negs += 1;
                let a = self.expr(a).at(Prec::Unary);
                Ex {
                    ts: quote!(-#a),
                    prec: Prec::Unary,
                }
            }
            Node::Powi(a, n) => {
                let product = |ts: TokenStream| Ex {
                    ts,
                    prec: Prec::Product,
                };
                match n {
                    2 | 3 | -2 => {
                        let a = self.expr(a).at(Prec::Atom);
                        match n {
                            2 => {
                                self.count.muls += 1;
                                product(quote!(#a * #a))
                            }
                            3 => {
                                self.count.muls += 2;
                                product(quote!(#a * #a * #a))
                            }
                            _ => {
                                let one = self.lit(1.0);
                                self.count.muls += 1;
                                self.count.divs += 1;
                                product(quote!(#one / (#a * #a)))
                            }
                        }
                    }
                    -1 => {
                        let one = self.lit(1.0);
                        let a = self.expr(a).at(Prec::Unary);
                        self.count.divs += 1;
                        product(quote!(#one / #a))
                    }
                    _ => {
                        let a = self.expr(a).ts;
                        self.count.call("powi");
                        Ex::atom(quote!(#rt::nalgebra::ComplexField::powi(#a, #n)))
                    }
                }
            }
            Node::Powf(a, b) => {
                let a = self.expr(a).ts;
                let b = self.expr(b).ts;
                self.count.call("powf");
                Ex::atom(quote!(#rt::nalgebra::ComplexField::powf(#a, #b)))
            }
            Node::Call(..) | Node::Grid(..) | Node::Const(_) | Node::Var(_) | Node::Param(_) => {
                // Calls are always statements and leaves always atoms (see `lower`).
                self.expr(id)
            }
        }
    }

    /// The `let` statement(s) of the bound node `id`.
    fn statement(&mut self, id: Id) {
        let rt = self.rt;
        let cf = quote!(#rt::nalgebra::ComplexField);
        let Node::Call(func, u) = self.g.node(id) else {
            let ts = self.inline(id).ts;
            let name = self.name(id);
            self.simple(name, ts);
            return;
        };
        let arg = self.expr(u).ts;
        let partner = self.plan.partner.get(&id).copied();
        match (func, partner) {
            (Func::Sin | Func::Cos, Some(other)) => {
                let (s, c) = if func == Func::Sin {
                    (id, other)
                } else {
                    (other, id)
                };
                let (s, c) = (self.name(s), self.name(c));
                self.count.call("sin_cos");
                self.push(quote!(let (#s, #c) = #cf::sin_cos(#arg);));
            }
            (Func::Sinh | Func::Cosh, _) => {
                // Always through the one formula (alone too), so that `value` and `eval`, and
                // the interpreter, compute identical bits.
                let (s, c) = match (func, partner) {
                    (Func::Sinh, Some(o)) => (Some(self.name(id)), Some(self.name(o))),
                    (_, Some(o)) => (Some(self.name(o)), Some(self.name(id))),
                    (Func::Sinh, None) => (Some(self.name(id)), None),
                    (_, None) => (None, Some(self.name(id))),
                };
                let (a, m, e, r) = (
                    format_ident!("a{}", id.0),
                    format_ident!("m{}", id.0),
                    format_ident!("e{}", id.0),
                    format_ident!("r{}", id.0),
                );
                let (one, half) = (self.lit(1.0), self.lit(0.5));
                self.count.call("exp_m1");
                self.count.signs += 1;
                self.count.adds += 1;
                self.count.divs += 1;
                let mut ts = quote! {
                    let #a = #arg;
                    let #m = #cf::exp_m1(#cf::abs(#a));
                    let #e = #m + #one;
                    let #r = #one / #e;
                };
                if let Some(s) = s {
                    self.count.adds += 1;
                    self.count.muls += 2;
                    self.count.signs += 1;
                    ts.extend(quote! {
                        let #s = #rt::nalgebra::RealField::copysign(#half * (#m * (#one + #r)), #a);
                    });
                }
                if let Some(c) = c {
                    self.count.adds += 1;
                    self.count.muls += 1;
                    ts.extend(quote!(let #c = #half * (#e + #r);));
                }
                self.push(ts);
            }
            (Func::Tanh, _) => {
                // See `plan::formulas::tanh`.
                let (a, t) = (format_ident!("a{}", id.0), format_ident!("t{}", id.0));
                let (m, e) = (format_ident!("m{}", id.0), format_ident!("e{}", id.0));
                let switch = self.lit(crate::plan::formulas::TANH_SWITCH);
                let (minus_two, one, two) = (self.lit(-2.0), self.lit(1.0), self.lit(2.0));
                let name = self.name(id);
                // The common (exp) branch.
                self.count.call("exp");
                self.count.muls += 1;
                self.count.signs += 2;
                self.count.divs += 1;
                self.count.adds += 2;
                self.push(quote! {
                    let #a = #cf::abs(#arg);
                    let #t = if #a < #switch {
                        let #m = #cf::exp_m1(#minus_two * #a);
                        -#m / (#m + #two)
                    } else {
                        let #e = #cf::exp(#minus_two * #a);
                        (#one - #e) / (#one + #e)
                    };
                    let #name = #rt::nalgebra::RealField::copysign(#t, #arg);
                });
            }
            _ => {
                let (method, count_as) = match func {
                    Func::Exp => (quote!(exp), "exp"),
                    Func::Ln => (quote!(ln), "ln"),
                    Func::Sqrt => (quote!(sqrt), "sqrt"),
                    Func::Sin => (quote!(sin), "sin"),
                    Func::Cos => (quote!(cos), "cos"),
                    Func::Tan => (quote!(tan), "tan"),
                    // Handled above; kept for exhaustiveness.
                    Func::Sinh => (quote!(sinh), "sinh"),
                    Func::Cosh => (quote!(cosh), "cosh"),
                    Func::Atan => (quote!(atan), "atan"),
                    Func::Asin => (quote!(asin), "asin"),
                    Func::Acos => (quote!(acos), "acos"),
                    Func::Tanh => (quote!(tanh), "tanh"),
                };
                self.count.call(count_as);
                let name = self.name(id);
                self.simple(name, quote!(#cf::#method(#arg)));
            }
        }
    }
}
