//! What the emitter and the interpreter both need to know about a set of outputs before they
//! lower them: which nodes are needed, how often each is used, and which transcendental calls
//! pair up (`sin u` with `cos u`, `sinh u` with `cosh u`) so that one library call computes both.

use std::collections::HashMap;

use crate::graph::{Func, Graph, Id, Node};

/// The needed part of a graph for some outputs.
#[derive(Debug)]
pub(crate) struct Plan {
    /// The needed nodes, ascending (children before parents).
    pub order: Vec<Id>,
    /// Uses of each node (indexed by id) by needed parents and by the outputs.
    pub uses: Vec<u32>,
    /// For a `sin`/`cos`/`sinh`/`cosh` node whose partner of the same argument is needed too:
    /// the partner.
    pub partner: HashMap<Id, Id>,
}

impl Plan {
    /// The plan of `outputs` (an output listed twice counts as two uses).
    pub fn new(g: &Graph, outputs: &[Id]) -> Self {
        Plan::with_leaves(g, outputs, &[])
    }

    /// The plan of `outputs` where the nodes `leaves` are given (their operands are not
    /// needed for them; they are in `order`, and never paired as calls).
    pub fn with_leaves(g: &Graph, outputs: &[Id], leaves: &[Id]) -> Self {
        let mut leaf = vec![false; g.len()];
        for l in leaves {
            leaf[l.index()] = true;
        }
        let mut seen = vec![false; g.len()];
        let mut stack: Vec<Id> = outputs.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) || leaf[id.index()] {
                continue;
            }
            stack.extend(g.node(id).children());
        }
        let order: Vec<Id> = (0..g.len())
            .filter(|&i| seen[i])
            .map(|i| Id(i as u32))
            .collect();
        let mut uses = vec![0u32; g.len()];
        let mut calls: HashMap<(Func, Id), Id> = HashMap::new();
        for &id in &order {
            if leaf[id.index()] {
                continue;
            }
            let node = g.node(id);
            for c in node.children() {
                uses[c.index()] += 1;
            }
            if let Node::Call(f, u) = node {
                calls.insert((f, u), id);
            }
        }
        for o in outputs {
            uses[o.index()] += 1;
        }
        let mut partner = HashMap::new();
        for (&(f, u), &id) in &calls {
            let other = match f {
                Func::Sin => Func::Cos,
                Func::Cos => Func::Sin,
                Func::Sinh => Func::Cosh,
                Func::Cosh => Func::Sinh,
                _ => continue,
            };
            if let Some(&p) = calls.get(&(other, u)) {
                partner.insert(id, p);
            }
        }
        Plan {
            order,
            uses,
            partner,
        }
    }
}

/// How `tanh`, and `sinh` with `cosh`, are computed from one `exp_m1` (shared by the emitted
/// code and the interpreter, which must agree to rounding).
///
/// `tanh u = sign(u) · (1 − e) / (1 + e)` with `e = exp(−2|u|)`: an exact identity, no
/// overflow for any `u` (`e ∈ [0, 1]`), ±1 for large `|u|`; one `exp` (libm's `tanh` costs
/// about two). Near 0 the numerator cancels, so for `|u| < ½` it is computed as
/// `−m / (2 + m)` with `m = expm1(−2|u|)` instead, accurate to a few ulps there too.
///
/// `sinh u = sign(u) · ½ m (1 + r)`, `cosh u = ½ (e + r)` with `m = expm1(|u|)`, `e = m + 1`,
/// `r = 1/e`: no cancellation for small `|u|` (unlike `½(e − 1/e)`), and none for large
/// negative `u` either (working with `|u|` keeps `e ≥ 1`).
pub mod formulas {
    /// `tanh u` through one `expm1`.
    #[inline]
    pub fn tanh(u: f64) -> f64 {
        let a = u.abs();
        let t = if a < TANH_SWITCH {
            let m = (-2.0 * a).exp_m1();
            -m / (m + 2.0)
        } else {
            let e = (-2.0 * a).exp();
            (1.0 - e) / (1.0 + e)
        };
        t.copysign(u)
    }

    /// Below this `|u|`, `tanh` uses `expm1` (accurate near 0); above, the cheaper `exp`
    /// (there `1 − e^{−2|u|} ≥ 0.63`, no cancellation).
    pub const TANH_SWITCH: f64 = 0.5;

    /// `(sinh u, cosh u)` through one `expm1` and one division.
    #[inline]
    pub fn sinh_cosh(u: f64) -> (f64, f64) {
        let m = u.abs().exp_m1();
        let e = m + 1.0;
        let r = 1.0 / e;
        ((0.5 * (m * (1.0 + r))).copysign(u), 0.5 * (e + r))
    }
}

#[cfg(test)]
mod tests {
    use super::formulas::*;

    #[test]
    fn tanh_is_accurate_everywhere_and_finite() {
        for &u in &[
            0.0, -0.0, 1e-300, 1e-10, -1e-5, 0.3, -1.0, 5.0, 19.0, -40.0, 400.0, 1e308,
        ] {
            let (got, want) = (tanh(u), u.tanh());
            assert!(got.is_finite(), "tanh({u}) = {got}");
            assert!(
                (got - want).abs() <= 4.0 * f64::EPSILON * want.abs(),
                "tanh({u}): {got} vs {want}"
            );
        }
        assert_eq!(tanh(f64::INFINITY), 1.0);
        assert_eq!(tanh(f64::NEG_INFINITY), -1.0);
        assert!(tanh(f64::NAN).is_nan());
    }

    #[test]
    fn sinh_cosh_are_accurate() {
        for &u in &[0.0, 1e-12, -1e-6, 0.5, -2.0, 10.0, -30.0, 300.0] {
            let (s, c) = sinh_cosh(u);
            assert!(
                (s - u.sinh()).abs() <= 4.0 * f64::EPSILON * u.sinh().abs(),
                "sinh({u})"
            );
            assert!(
                (c - u.cosh()).abs() <= 4.0 * f64::EPSILON * u.cosh(),
                "cosh({u})"
            );
        }
    }
}
