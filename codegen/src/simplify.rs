//! Simplification on construction: every [`Graph`] builder method goes through one function of
//! this module, which rewrites the new node into a simpler equal one where a rule applies and
//! inserts it (hash-consed) otherwise.
//!
//! # What "never changes a value" means here
//!
//! Every rule is an identity of real arithmetic that holds wherever **every intermediate value of
//! the unsimplified expression is finite** — the only place a terrain's f, ∇f and H mean anything.
//! Results may differ from the unsimplified expression by rounding (`2·(3·x) → 6·x` rounds once
//! instead of twice), never by more.
//!
//! Under that assumption `x·0 → 0` is exact (IEEE would give NaN for an infinite `x`, which the
//! assumption excludes) and is applied everywhere: it is what keeps derivatives small, since
//! most partial derivatives are structurally zero. Rules that need more than finiteness are
//! applied only where the extra condition is *proved* from the graph's structure:
//! `x / x → 1`, `0 / x → 0` and `x^m / x^n → x^(m−n)` need `x ≠ 0` (`nonzero`: a nonzero
//! constant, `exp`, `cosh`, products, quotients and integer powers of nonzero values, and
//! `c + t` with `c > 0`, `t ≥ 0`). `x^0 → 1` follows IEEE `pow(x, 0) = 1` for every `x`.
//! `ln(exp(u)) → u` holds because `exp(u)` is finite.
//!
//! # The rules
//!
//! - constant folding of every operation and function, when the result is finite (a division
//!   by zero or `ln 0` stays in the graph, where the front end reports it);
//! - neutral and absorbing elements: `x + 0`, `x − 0`, `0 − x → −x`, `x·1`, `x·(−1) → −x`, `x·0`,
//!   `x / 1`, `x / (−1)`, `x / c → (1/c)·x`, and `x / r → x·(1/r)` for a divisor `r` that
//!   depends on no coordinate (a parameter expression: one division shared by all uses);
//! - `x − x → 0`, like terms `a·t + b·t → (a+b)·t` (`x + x → 2·x`), `x / x → 1` (proved safe);
//! - signs: `−(−x) → x`, `−(a − b) → b − a`, `−(c·t) → (−c)·t`, `a + (−b) → a − b`,
//!   `a − (−b) → a + b`, `(−a)·b → −(a·b)`, `(−a)/b → −(a/b)`, odd and even functions of `−u`,
//!   `(−x)^n`;
//! - powers: `x^1 → x`, `x^0 → 1`, `(x^a)^b → x^(ab)` (integers), `x·x → x²`,
//!   `x^a·x^b → x^(a+b)`, `x^b` with an integer constant `b` → `powi`, `x^0.5 → √x`;
//! - collected constants: `c₁ + (c₂ + t) → (c₁+c₂) + t`, `c₁·(c₂·t) → (c₁c₂)·t`,
//!   `(c₁·s)·(c₂·t) → (c₁c₂)·(s·t)`, `c₁ / (c₂·t) → (c₁/c₂) / t`;
//! - canonical order of the operands of `+` and `·` (constants first, then by structural hash),
//!   so that `a + b` and `b + a` are one node.
//!
//! Each rule returns a node that is strictly simpler by some measure (fewer nodes, or a sign or
//! constant moved outwards), so rewriting terminates.

use crate::graph::{Func, Graph, Id, Node, Var};

/// `a + b`.
pub(crate) fn add(g: &mut Graph, a: Id, b: Id) -> Id {
    if let (Some(x), Some(y)) = (g.as_const(a), g.as_const(b)) {
        if let Some(id) = fold(g, x + y) {
            return id;
        }
    }
    let (a, b) = ordered(g, a, b);
    if g.is_const(a, 0.0) {
        return b;
    }
    if let Node::Neg(y) = g.node(b) {
        return sub(g, a, y);
    }
    if let Node::Neg(y) = g.node(a) {
        return sub(g, b, y);
    }
    if let (Some((ca, ta)), Some((cb, tb))) = (term(g, a), term(g, b)) {
        if ta == tb {
            let c = g.constant(ca + cb);
            return mul(g, c, ta);
        }
    }
    if let Some(c1) = g.as_const(a) {
        match g.node(b) {
            Node::Add(p, t) if g.as_const(p).is_some() => {
                if let Some(c) = fold(g, c1 + g.as_const(p).unwrap_or_default()) {
                    return add(g, c, t);
                }
            }
            Node::Sub(p, t) if g.as_const(p).is_some() => {
                if let Some(c) = fold(g, c1 + g.as_const(p).unwrap_or_default()) {
                    return sub(g, c, t);
                }
            }
            _ => {}
        }
    }
    g.insert(Node::Add(a, b))
}

/// `a - b`.
pub(crate) fn sub(g: &mut Graph, a: Id, b: Id) -> Id {
    if let (Some(x), Some(y)) = (g.as_const(a), g.as_const(b)) {
        if let Some(id) = fold(g, x - y) {
            return id;
        }
    }
    if g.is_const(b, 0.0) {
        return a;
    }
    if a == b {
        return g.constant(0.0);
    }
    if g.is_const(a, 0.0) {
        return neg(g, b);
    }
    if let Some(c) = g.as_const(b) {
        let minus_c = g.constant(-c);
        return add(g, a, minus_c);
    }
    if let Node::Neg(y) = g.node(b) {
        return add(g, a, y);
    }
    if let Node::Neg(y) = g.node(a) {
        let s = add(g, y, b);
        return neg(g, s);
    }
    if let (Some((ca, ta)), Some((cb, tb))) = (term(g, a), term(g, b)) {
        if ta == tb {
            let c = g.constant(ca - cb);
            return mul(g, c, ta);
        }
    }
    if let Some(c1) = g.as_const(a) {
        match g.node(b) {
            Node::Add(p, t) if g.as_const(p).is_some() => {
                if let Some(c) = fold(g, c1 - g.as_const(p).unwrap_or_default()) {
                    return sub(g, c, t);
                }
            }
            Node::Sub(p, t) if g.as_const(p).is_some() => {
                if let Some(c) = fold(g, c1 - g.as_const(p).unwrap_or_default()) {
                    return add(g, c, t);
                }
            }
            _ => {}
        }
    }
    g.insert(Node::Sub(a, b))
}

/// `-a`.
pub(crate) fn neg(g: &mut Graph, a: Id) -> Id {
    match g.node(a) {
        Node::Const(c) => g.constant(-c.0),
        Node::Neg(y) => y,
        Node::Sub(p, q) => sub(g, q, p),
        Node::Mul(p, t) if g.as_const(p).is_some() => {
            let c = g.constant(-g.as_const(p).unwrap_or_default());
            mul(g, c, t)
        }
        Node::Div(p, t) if g.as_const(p).is_some() => {
            let c = g.constant(-g.as_const(p).unwrap_or_default());
            div(g, c, t)
        }
        _ => g.insert(Node::Neg(a)),
    }
}

/// `a * b`.
pub(crate) fn mul(g: &mut Graph, a: Id, b: Id) -> Id {
    if let (Some(x), Some(y)) = (g.as_const(a), g.as_const(b)) {
        if let Some(id) = fold(g, x * y) {
            return id;
        }
    }
    let (a, b) = ordered(g, a, b);
    if let Some(c) = g.as_const(a) {
        if c == 0.0 {
            return a;
        }
        if c == 1.0 {
            return b;
        }
        if c == -1.0 {
            return neg(g, b);
        }
    }
    if let Node::Neg(y) = g.node(b) {
        let p = mul(g, a, y);
        return neg(g, p);
    }
    if let Node::Neg(y) = g.node(a) {
        let p = mul(g, y, b);
        return neg(g, p);
    }
    // Constants move outwards and are collected.
    let (ca, sa) = split_const_factor(g, a);
    let (cb, sb) = split_const_factor(g, b);
    match (ca, cb, sa, sb) {
        (Some(c1), _, None, _) => {
            // `a` is the constant c1.
            if let (Some(c2), Some(t)) = (cb, sb) {
                if let Some(c) = fold(g, c1 * c2) {
                    return mul(g, c, t);
                }
            }
            if let Node::Div(p, t) = g.node(b) {
                if let Some(c2) = g.as_const(p) {
                    if let Some(c) = fold(g, c1 * c2) {
                        return div(g, c, t);
                    }
                }
            }
        }
        (Some(c1), Some(c2), Some(s), Some(t)) => {
            if let Some(c) = fold(g, c1 * c2) {
                let p = mul(g, s, t);
                return mul(g, c, p);
            }
        }
        (Some(c1), None, Some(s), _) => {
            let c = g.constant(c1);
            let p = mul(g, s, b);
            return mul(g, c, p);
        }
        (None, Some(c2), _, Some(t)) => {
            let c = g.constant(c2);
            let p = mul(g, a, t);
            return mul(g, c, p);
        }
        _ => {}
    }
    // Powers of one base merge.
    if g.as_const(a).is_none() {
        let (base_a, na) = power(g, a);
        let (base_b, nb) = power(g, b);
        if base_a == base_b {
            if let Some(n) = na.checked_add(nb) {
                if n != 0 || nonzero(g, base_a, 0) {
                    return powi(g, base_a, n);
                }
            }
        }
    }
    g.insert(Node::Mul(a, b))
}

/// `a / b`.
pub(crate) fn div(g: &mut Graph, a: Id, b: Id) -> Id {
    if let (Some(x), Some(y)) = (g.as_const(a), g.as_const(b)) {
        if y != 0.0 {
            if let Some(id) = fold(g, x / y) {
                return id;
            }
        }
    }
    if let Some(c) = g.as_const(b) {
        if c == 1.0 {
            return a;
        }
        if c == -1.0 {
            return neg(g, a);
        }
        let r = 1.0 / c;
        if c != 0.0 && r.is_finite() && r != 0.0 {
            let r = g.constant(r);
            return mul(g, r, a);
        }
    }
    // A coordinate-free divisor (a parameter expression) becomes one reciprocal, shared by every
    // quotient and every derivative, and multiplications: `x / r → x · (1/r)`. Constant
    // numerators keep their division (`c / r` is already one operation).
    if g.as_const(a).is_none()
        && g.as_const(b).is_none()
        && !Var::ALL.into_iter().any(|v| g.depends_on(b, v))
    {
        let one = g.constant(1.0);
        let r = div(g, one, b);
        return mul(g, a, r);
    }
    if a == b && nonzero(g, b, 0) {
        return g.constant(1.0);
    }
    if g.is_const(a, 0.0) && nonzero(g, b, 0) {
        return a;
    }
    if let Node::Neg(p) = g.node(a) {
        let q = div(g, p, b);
        return neg(g, q);
    }
    if let Node::Neg(q) = g.node(b) {
        let r = div(g, a, q);
        return neg(g, r);
    }
    if let Some(c1) = g.as_const(a) {
        if let Node::Mul(p, t) = g.node(b) {
            if let Some(c2) = g.as_const(p) {
                if let Some(c) = fold(g, c1 / c2) {
                    return div(g, c, t);
                }
            }
        }
    } else if let Node::Mul(p, t) = g.node(a) {
        if g.as_const(p).is_some() {
            let q = div(g, t, b);
            return mul(g, p, q);
        }
    }
    if g.as_const(a).is_none() {
        let (base_a, na) = power(g, a);
        let (base_b, nb) = power(g, b);
        if base_a == base_b && nonzero(g, base_a, 0) {
            if let Some(n) = na.checked_sub(nb) {
                return powi(g, base_a, n);
            }
        }
    }
    g.insert(Node::Div(a, b))
}

/// `a^n`.
pub(crate) fn powi(g: &mut Graph, a: Id, n: i32) -> Id {
    if n == 0 {
        return g.constant(1.0);
    }
    if n == 1 {
        return a;
    }
    if let Some(c) = g.as_const(a) {
        if let Some(id) = fold(g, c.powi(n)) {
            return id;
        }
    }
    match g.node(a) {
        Node::Powi(b, m) => {
            if let Some(mn) = m.checked_mul(n) {
                return powi(g, b, mn);
            }
        }
        Node::Neg(b) => {
            let p = powi(g, b, n);
            return if n % 2 == 0 { p } else { neg(g, p) };
        }
        _ => {}
    }
    g.insert(Node::Powi(a, n))
}

/// `a^b`.
pub(crate) fn powf(g: &mut Graph, a: Id, b: Id) -> Id {
    if let Some(e) = g.as_const(b) {
        if e.fract() == 0.0 && e.abs() <= f64::from(i32::MAX) {
            // Exact: `e` is an integer that fits.
            return powi(g, a, e as i32);
        }
        if let Some(c) = g.as_const(a) {
            if let Some(id) = fold(g, c.powf(e)) {
                return id;
            }
        }
        if e == 0.5 {
            return call(g, Func::Sqrt, a);
        }
    }
    g.insert(Node::Powf(a, b))
}

/// `func(a)`.
pub(crate) fn call(g: &mut Graph, func: Func, a: Id) -> Id {
    if let Some(c) = g.as_const(a) {
        if let Some(id) = fold(g, apply(func, c)) {
            return id;
        }
    }
    if let Node::Neg(u) = g.node(a) {
        match func {
            // Odd functions.
            Func::Sin | Func::Tan | Func::Tanh | Func::Sinh | Func::Atan | Func::Asin => {
                let v = call(g, func, u);
                return neg(g, v);
            }
            // Even functions.
            Func::Cos | Func::Cosh => return call(g, func, u),
            _ => {}
        }
    }
    if func == Func::Ln {
        if let Node::Call(Func::Exp, u) = g.node(a) {
            return u;
        }
    }
    g.insert(Node::Call(func, a))
}

/// `func(x)` in `f64`, as the constant folder and the reference evaluators compute it.
pub fn apply(func: Func, x: f64) -> f64 {
    match func {
        Func::Exp => x.exp(),
        Func::Ln => x.ln(),
        Func::Sqrt => x.sqrt(),
        Func::Sin => x.sin(),
        Func::Cos => x.cos(),
        Func::Tan => x.tan(),
        Func::Tanh => x.tanh(),
        Func::Sinh => x.sinh(),
        Func::Cosh => x.cosh(),
        Func::Atan => x.atan(),
        Func::Asin => x.asin(),
        Func::Acos => x.acos(),
    }
}

/// Whether `id` is provably nonzero wherever it is finite (see the module documentation).
/// `depth` bounds the recursion.
pub(crate) fn nonzero(g: &Graph, id: Id, depth: u32) -> bool {
    if depth > 8 {
        return false;
    }
    let nz = |x: Id| nonzero(g, x, depth + 1);
    match g.node(id) {
        Node::Const(c) => c.0 != 0.0,
        Node::Call(Func::Exp | Func::Cosh, _) => true,
        Node::Mul(a, b) => nz(a) && nz(b),
        Node::Div(a, _) => nz(a),
        Node::Neg(a) | Node::Powi(a, _) => nz(a),
        Node::Add(a, b) => {
            (g.as_const(a).is_some_and(|c| c > 0.0) && nonnegative(g, b, depth + 1))
                || (g.as_const(b).is_some_and(|c| c > 0.0) && nonnegative(g, a, depth + 1))
        }
        _ => false,
    }
}

/// Whether `id` is provably `≥ 0`.
fn nonnegative(g: &Graph, id: Id, depth: u32) -> bool {
    if depth > 8 {
        return false;
    }
    match g.node(id) {
        Node::Const(c) => c.0 >= 0.0,
        Node::Powi(_, n) => n % 2 == 0,
        Node::Call(Func::Exp | Func::Cosh | Func::Sqrt, _) => true,
        Node::Add(a, b) | Node::Mul(a, b) => {
            nonnegative(g, a, depth + 1) && nonnegative(g, b, depth + 1)
        }
        _ => false,
    }
}

/// The constant `value` if it is finite (folding never introduces an infinity or a NaN).
fn fold(g: &mut Graph, value: f64) -> Option<Id> {
    value.is_finite().then(|| g.constant(value))
}

/// `(a, b)` in canonical order: constants first, then by structural hash, then by id.
fn ordered(g: &Graph, a: Id, b: Id) -> (Id, Id) {
    let key = |x: Id| (g.as_const(x).is_none(), g.structural_hash(x), x);
    if key(b) < key(a) {
        (b, a)
    } else {
        (a, b)
    }
}

/// `id` as `c · t` with a constant `c` and a non-constant term `t` (`t` itself is `1 · t`);
/// `None` for constants.
fn term(g: &Graph, id: Id) -> Option<(f64, Id)> {
    match g.node(id) {
        Node::Const(_) => None,
        Node::Mul(p, t) if g.as_const(p).is_some() => Some((g.as_const(p)?, t)),
        _ => Some((1.0, id)),
    }
}

/// `id` as `c · rest`: `(Some(c), None)` for a constant, `(Some(c), Some(t))` for `c · t`,
/// `(None, _)` otherwise.
fn split_const_factor(g: &Graph, id: Id) -> (Option<f64>, Option<Id>) {
    match g.node(id) {
        Node::Const(c) => (Some(c.0), None),
        Node::Mul(p, t) if g.as_const(p).is_some() => (g.as_const(p), Some(t)),
        _ => (None, Some(id)),
    }
}

/// `id` as `base^n` (`x` itself is `x^1`).
fn power(g: &Graph, id: Id) -> (Id, i32) {
    match g.node(id) {
        Node::Powi(b, n) => (b, n),
        _ => (id, 1),
    }
}
