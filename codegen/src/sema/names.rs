//! Name tables and small algorithms of the semantic checks: reserved names, the functions the
//! language rejects (and why), "did you mean", dependency order with cycle detection.

use proc_macro2::Span;

use crate::diagnostic::Sink;
use crate::graph::Func;

/// Why `name` cannot be defined by a `param` or `let`, if it cannot.
pub(crate) fn reserved(name: &str) -> Option<&'static str> {
    match name {
        "x" | "y" | "z" => Some("is a coordinate"),
        "pi" | "e" => Some("is a constant"),
        "f" => Some("is the surface's equation"),
        _ => None,
    }
}

/// `pi` or `e`.
pub(crate) fn is_constant(name: &str) -> bool {
    matches!(name, "pi" | "e")
}

/// Whether `name` is a Rust keyword (strict, reserved or weak-in-practice), which cannot be
/// the name of a generated type or field.
pub(crate) fn is_rust_keyword(name: &str) -> bool {
    matches!(
        name,
        "as" | "break"
            | "const"
            | "continue"
            | "crate"
            | "else"
            | "enum"
            | "extern"
            | "false"
            | "fn"
            | "for"
            | "if"
            | "impl"
            | "in"
            | "let"
            | "loop"
            | "match"
            | "mod"
            | "move"
            | "mut"
            | "pub"
            | "ref"
            | "return"
            | "self"
            | "Self"
            | "static"
            | "struct"
            | "super"
            | "trait"
            | "true"
            | "type"
            | "unsafe"
            | "use"
            | "where"
            | "while"
            | "async"
            | "await"
            | "dyn"
            | "abstract"
            | "become"
            | "box"
            | "do"
            | "final"
            | "macro"
            | "override"
            | "priv"
            | "typeof"
            | "unsized"
            | "virtual"
            | "yield"
            | "try"
            | "gen"
            | "_"
    )
}

/// A function the language rejects because it is not twice continuously differentiable:
/// what goes wrong, and a smooth replacement.
pub(crate) fn non_c2(name: &str) -> Option<(&'static str, &'static str)> {
    Some(match name {
        "abs" => (
            "its derivative jumps at 0",
            "for a smooth |u| write `sqrt(u^2 + w^2)` with a small width w",
        ),
        "min" | "max" | "clamp" => (
            "its derivative jumps where its arguments are equal",
            "for a smooth maximum write `0.5 * (a + b + sqrt((a - b)^2 + w^2))` with a small width w",
        ),
        "floor" | "ceil" | "trunc" | "fract" => (
            "it jumps at every integer",
            "build terraces from smooth steps `0.5 * (1 + tanh((u - c) / w))`",
        ),
        "round" => (
            "it jumps at every half-integer",
            "build terraces from smooth steps `0.5 * (1 + tanh((u - c) / w))`",
        ),
        "sign" | "signum" | "sgn" | "step" | "heaviside" => (
            "it jumps at 0",
            "a smooth step is `0.5 * (1 + tanh(u / w))`, of width w",
        ),
        "relu" | "ramp" => (
            "its derivative jumps at 0",
            "a smooth ramp is `w * ln(1 + exp(u / w))`, of width w",
        ),
        "mod" | "fmod" | "rem" => (
            "it jumps at every multiple of the divisor",
            "for periodic terrain use `sin` and `cos`",
        ),
        "atan2" => (
            "it jumps across the negative x axis",
            "write `atan(v / u)` where u > 0",
        ),
        _ => return None,
    })
}

/// Advice for a few functions the language does not have under that name.
pub(crate) fn alias(name: &str) -> Option<&'static str> {
    Some(match name {
        "log" => "the natural logarithm is `ln`",
        "log10" => "write `ln(u) / ln(10)`",
        "log2" => "write `ln(u) / ln(2)`",
        "pow" | "powf" | "powi" => "powers are written `a^b`",
        "sqr" => "write `u^2`",
        "exp2" => "write `2^u`",
        "hypot" => "write `sqrt(a^2 + b^2)`",
        "arctan" => "the inverse tangent is `atan`",
        "arcsin" => "the inverse sine is `asin`",
        "arccos" => "the inverse cosine is `acos`",
        _ => return None,
    })
}

/// `func(v)` in f64 (for constant arguments).
pub(crate) fn eval_func(func: Func, v: f64) -> f64 {
    match func {
        Func::Exp => v.exp(),
        Func::Ln => v.ln(),
        Func::Sqrt => v.sqrt(),
        Func::Sin => v.sin(),
        Func::Cos => v.cos(),
        Func::Tan => v.tan(),
        Func::Tanh => v.tanh(),
        Func::Sinh => v.sinh(),
        Func::Cosh => v.cosh(),
        Func::Atan => v.atan(),
        Func::Asin => v.asin(),
        Func::Acos => v.acos(),
    }
}

/// `file:line:column` of `span`.
pub(crate) fn location(sink: &Sink, span: Span) -> String {
    let start = span.start();
    format!("{}:{}:{}", sink.file(), start.line, start.column + 1)
}

/// The candidate closest to `name` by edit distance, if it is close enough to be a typo
/// (distance at most a third of the length, at least 1; a case-only difference always is).
pub(crate) fn suggest<I, S>(name: &str, candidates: I) -> Option<String>
where
    I: IntoIterator<Item = S>,
    S: AsRef<str>,
{
    let len = name.chars().count();
    // A one-letter name is as close to every other one-letter name as to any typo.
    let limit = if len < 2 { 0 } else { (len / 3).max(1) };
    let mut best: Option<(usize, String)> = None;
    for c in candidates {
        let c = c.as_ref();
        if c == name {
            continue;
        }
        let d = if c.eq_ignore_ascii_case(name) {
            0
        } else {
            levenshtein(name, c)
        };
        if d <= limit && best.as_ref().is_none_or(|(bd, _)| d < *bd) {
            best = Some((d, c.to_owned()));
        }
    }
    best.map(|(_, c)| c)
}

/// The edit distance between `a` and `b` (in characters).
fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (prev + usize::from(ca != cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            prev = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

/// Orders the nodes `0..deps.len()` so that each comes after the nodes it depends on
/// (`deps[k]`), and lists the cycles found (each as the path of nodes that closes it).
/// Iterative depth-first search, so a long chain does not grow the stack.
pub(crate) fn topo_order(deps: &[Vec<usize>]) -> (Vec<usize>, Vec<Vec<usize>>) {
    let deps: Vec<Vec<usize>> = deps
        .iter()
        .map(|d| {
            let mut d = d.clone();
            d.sort_unstable();
            d.dedup();
            d
        })
        .collect();
    const NEW: u8 = 0;
    const OPEN: u8 = 1;
    const DONE: u8 = 2;
    let mut state = vec![NEW; deps.len()];
    let mut order = Vec::with_capacity(deps.len());
    let mut cycles: Vec<Vec<usize>> = Vec::new();
    for root in 0..deps.len() {
        if state[root] != NEW {
            continue;
        }
        state[root] = OPEN;
        let mut stack: Vec<(usize, usize)> = vec![(root, 0)];
        while let Some(top) = stack.last_mut() {
            let (node, next) = (top.0, top.1);
            match deps[node].get(next) {
                Some(&child) => {
                    top.1 += 1;
                    match state.get(child).copied() {
                        Some(NEW) => {
                            state[child] = OPEN;
                            stack.push((child, 0));
                        }
                        Some(OPEN) => {
                            let pos = stack.iter().position(|&(k, _)| k == child).unwrap_or(0);
                            cycles.push(stack[pos..].iter().map(|&(k, _)| k).collect());
                        }
                        _ => {}
                    }
                }
                None => {
                    state[node] = DONE;
                    order.push(node);
                    stack.pop();
                }
            }
        }
    }
    (order, cycles)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestions_are_close_names() {
        assert_eq!(
            suggest("radus", ["radius", "depth"]).as_deref(),
            Some("radius")
        );
        assert_eq!(
            suggest("Depth", ["radius", "depth"]).as_deref(),
            Some("depth")
        );
        assert_eq!(suggest("q", ["radius", "depth"]), None);
        assert_eq!(
            suggest("sine", ["sin", "sinh", "cos"]).as_deref(),
            Some("sin")
        );
    }

    #[test]
    fn topological_order_and_cycles() {
        // 0 uses 1, 1 uses 2: order 2, 1, 0.
        let (order, cycles) = topo_order(&[vec![1], vec![2], vec![]]);
        assert_eq!(order, vec![2, 1, 0]);
        assert!(cycles.is_empty());
        // 0 → 1 → 0 and 2 → 2.
        let (order, cycles) = topo_order(&[vec![1], vec![0], vec![2, 2]]);
        assert_eq!(order.len(), 3);
        assert_eq!(cycles, vec![vec![0, 1], vec![2]]);
    }
}
