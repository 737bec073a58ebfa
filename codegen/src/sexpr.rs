//! Graphs as S-expressions, egg style: `(+ x (* 2 y))`. Tests read as one-liners:
//! `"(d x (ln x))" => "(/ 1 x)"`.
//!
//! Grammar: an atom is a number (`2`, `-1.5e-3`, `inf`, `NaN`), a coordinate `x` `y` `z`, a
//! parameter `p0` `p1` …, or `pi` / `e`. A list is `(op args…)` with `op` one of `+ - * / ^`
//! (`(- a)` is negation, `(^ a n)` with an integer literal `n` is `powi`, any other exponent
//! `powf`), a function name of the language (`exp`, `ln`, …), or `(d VAR expr)`, the
//! derivative of `expr` with respect to `VAR`. Parsing goes through the simplifying builder, so
//! `parse` of a printed simplified graph gives back the same nodes.

use std::fmt::Write as _;

use thiserror::Error;

use crate::diff;
use crate::graph::{Func, Graph, GridRef, Id, Node, Var};

/// Why an S-expression does not parse.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum SexprError {
    /// The text ended inside a list.
    #[error("unexpected end of input, expected `)` or an expression")]
    UnexpectedEnd,
    /// A `)` without its `(`, or text after the expression.
    #[error("unexpected `{0}` at byte {1}")]
    Unexpected(String, usize),
    /// An atom that is no number, coordinate, parameter or constant.
    #[error("unknown atom `{0}`")]
    UnknownAtom(String),
    /// A list whose head is no operator or function.
    #[error("unknown operator `{0}`")]
    UnknownOperator(String),
    /// An operator given the wrong number of arguments.
    #[error("`{op}` takes {expected} argument(s), got {got}")]
    Arity {
        /// The operator.
        op: String,
        /// What it takes.
        expected: &'static str,
        /// What it got.
        got: usize,
    },
}

/// `id` of `graph` as an S-expression (a tree: shared nodes are printed at each use).
pub fn to_sexpr(graph: &Graph, id: Id) -> String {
    let mut out = String::new();
    write(graph, id, &mut out);
    out
}

/// Parses `text` into `graph` (through the simplifying builder) and returns its root.
pub fn parse(graph: &mut Graph, text: &str) -> Result<Id, SexprError> {
    let tokens = tokenize(text);
    let mut pos = 0;
    let tree = read(&tokens, &mut pos)?;
    if let Some(&(ref t, at)) = tokens.get(pos) {
        return Err(SexprError::Unexpected(t.clone(), at));
    }
    build(graph, &tree)
}

/// Parses `text` into a fresh graph, simplifies it, and prints it back: the normal form.
pub fn normalize(text: &str) -> Result<String, SexprError> {
    let mut g = Graph::new();
    let id = parse(&mut g, text)?;
    Ok(to_sexpr(&g, id))
}

fn write(g: &Graph, id: Id, out: &mut String) {
    let bin = |op: &str, a: Id, b: Id, out: &mut String| {
        let _ = write!(out, "({op} ");
        write(g, a, out);
        out.push(' ');
        write(g, b, out);
        out.push(')');
    };
    match g.node(id) {
        Node::Const(c) => {
            let _ = write!(out, "{}", c.0);
        }
        Node::Var(v) => out.push_str(v.name()),
        Node::Param(i) => {
            let _ = write!(out, "p{i}");
        }
        Node::Add(a, b) => bin("+", a, b, out),
        Node::Sub(a, b) => bin("-", a, b, out),
        Node::Mul(a, b) => bin("*", a, b, out),
        Node::Div(a, b) => bin("/", a, b, out),
        Node::Powf(a, b) => bin("^", a, b, out),
        Node::Neg(a) => {
            out.push_str("(- ");
            write(g, a, out);
            out.push(')');
        }
        Node::Powi(a, n) => {
            out.push_str("(^ ");
            write(g, a, out);
            let _ = write!(out, " {n})");
        }
        Node::Call(f, a) => {
            let _ = write!(out, "({} ", f.name());
            write(g, a, out);
            out.push(')');
        }
        Node::Grid(r, a, b) => {
            let suffix = "x".repeat(r.dx.into()) + &"y".repeat(r.dy.into());
            let sep = if suffix.is_empty() { "" } else { "_" };
            bin(&format!("grid{}{sep}{suffix}", r.grid), a, b, out);
        }
    }
}

enum Tree {
    Atom(String),
    List(Vec<Tree>),
}

fn tokenize(text: &str) -> Vec<(String, usize)> {
    let mut tokens = Vec::new();
    let mut current: Option<(String, usize)> = None;
    for (i, ch) in text.char_indices() {
        if ch == '(' || ch == ')' || ch.is_whitespace() {
            tokens.extend(current.take());
            if !ch.is_whitespace() {
                tokens.push((ch.to_string(), i));
            }
        } else {
            current.get_or_insert_with(|| (String::new(), i)).0.push(ch);
        }
    }
    tokens.extend(current);
    tokens
}

fn read(tokens: &[(String, usize)], pos: &mut usize) -> Result<Tree, SexprError> {
    let (tok, at) = tokens.get(*pos).ok_or(SexprError::UnexpectedEnd)?;
    *pos += 1;
    match tok.as_str() {
        "(" => {
            let mut items = Vec::new();
            loop {
                match tokens.get(*pos) {
                    None => return Err(SexprError::UnexpectedEnd),
                    Some((t, _)) if t == ")" => {
                        *pos += 1;
                        return Ok(Tree::List(items));
                    }
                    Some(_) => items.push(read(tokens, pos)?),
                }
            }
        }
        ")" => Err(SexprError::Unexpected(tok.clone(), *at)),
        _ => Ok(Tree::Atom(tok.clone())),
    }
}

fn build(g: &mut Graph, tree: &Tree) -> Result<Id, SexprError> {
    match tree {
        Tree::Atom(a) => atom(g, a),
        Tree::List(items) => {
            let Some((Tree::Atom(op), args)) = items.split_first() else {
                return Err(SexprError::UnknownOperator(
                    "(a list must start with an operator)".into(),
                ));
            };
            let arity = |expected: &'static str| SexprError::Arity {
                op: op.clone(),
                expected,
                got: args.len(),
            };
            if op == "d" {
                let [Tree::Atom(v), e] = args else {
                    return Err(arity("2 (a coordinate and an expression)"));
                };
                let var = Var::ALL
                    .into_iter()
                    .find(|x| x.name() == v)
                    .ok_or_else(|| SexprError::UnknownAtom(v.clone()))?;
                let e = build(g, e)?;
                return Ok(diff::derivative(g, e, var));
            }
            if op == "^" {
                let [a, b] = args else {
                    return Err(arity("2"));
                };
                let a = build(g, a)?;
                if let Tree::Atom(n) = b {
                    if let Ok(n) = n.parse::<i32>() {
                        return Ok(g.powi(a, n));
                    }
                }
                let b = build(g, b)?;
                return Ok(g.powf(a, b));
            }
            let ids = args
                .iter()
                .map(|t| build(g, t))
                .collect::<Result<Vec<_>, _>>()?;
            match (op.as_str(), ids.as_slice()) {
                ("-", &[a]) => Ok(g.neg(a)),
                ("+", &[a, b]) => Ok(g.add(a, b)),
                ("-", &[a, b]) => Ok(g.sub(a, b)),
                ("*", &[a, b]) => Ok(g.mul(a, b)),
                ("/", &[a, b]) => Ok(g.div(a, b)),
                ("+" | "*" | "/", _) => Err(arity("2")),
                ("-", _) => Err(arity("1 or 2")),
                (name, ids) if grid_ref(name).is_some() => match (grid_ref(name), ids) {
                    (Some(r), &[u, v]) => Ok(g.grid(r, u, v)),
                    _ => Err(arity("2")),
                },
                (name, ids) => {
                    let f = Func::from_name(name)
                        .ok_or_else(|| SexprError::UnknownOperator(name.to_string()))?;
                    match ids {
                        &[a] => Ok(g.call(f, a)),
                        _ => Err(arity("1")),
                    }
                }
            }
        }
    }
}

/// `grid3_xy` → grid 3, `dx = 1`, `dy = 1`.
fn grid_ref(name: &str) -> Option<GridRef> {
    let rest = name.strip_prefix("grid")?;
    let (k, orders) = rest.split_once('_').unwrap_or((rest, ""));
    let grid = k.parse::<u16>().ok()?;
    let dx = orders.chars().take_while(|&c| c == 'x').count();
    let dy = orders[dx..].chars().take_while(|&c| c == 'y').count();
    if dx + dy != orders.len() || dx + dy > usize::from(GridRef::MAX_ORDER) + 1 {
        return None;
    }
    Some(GridRef {
        grid,
        dx: dx as u8,
        dy: dy as u8,
    })
}

fn atom(g: &mut Graph, a: &str) -> Result<Id, SexprError> {
    if let Some(v) = Var::ALL.into_iter().find(|v| v.name() == a) {
        return Ok(g.var(v));
    }
    match a {
        "pi" => return Ok(g.constant(std::f64::consts::PI)),
        "e" => return Ok(g.constant(std::f64::consts::E)),
        _ => {}
    }
    if let Some(i) = a.strip_prefix('p').and_then(|n| n.parse::<u32>().ok()) {
        return Ok(g.param(i));
    }
    a.parse::<f64>()
        .map(|v| g.constant(v))
        .map_err(|_| SexprError::UnknownAtom(a.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn print_parse_round_trip() {
        let text = "(+ (* 2 (sin x)) (/ p0 (^ y 3)))";
        let mut g = Graph::new();
        let id = parse(&mut g, text).unwrap();
        let printed = to_sexpr(&g, id);
        let mut g2 = Graph::new();
        let id2 = parse(&mut g2, &printed).unwrap();
        assert_eq!(to_sexpr(&g2, id2), printed);
    }

    #[test]
    fn errors() {
        let mut g = Graph::new();
        assert_eq!(parse(&mut g, "(+ x"), Err(SexprError::UnexpectedEnd));
        assert!(matches!(
            parse(&mut g, "(+ x y))"),
            Err(SexprError::Unexpected(..))
        ));
        assert!(matches!(
            parse(&mut g, "(foo x)"),
            Err(SexprError::UnknownOperator(..))
        ));
        assert!(matches!(
            parse(&mut g, "(+ x)"),
            Err(SexprError::Arity { .. })
        ));
        assert!(matches!(
            parse(&mut g, "(+ x w)"),
            Err(SexprError::UnknownAtom(..))
        ));
        assert!(matches!(
            parse(&mut g, "()"),
            Err(SexprError::UnknownOperator(..))
        ));
        assert_eq!(parse(&mut g, ""), Err(SexprError::UnexpectedEnd));
    }
}
