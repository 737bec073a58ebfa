//! Shared by the codegen tests: random expressions (a tree independent of the graph), their
//! reference evaluation with a first-order rounding-error bound, and num-dual evaluation of any
//! graph for exact derivatives.
#![allow(dead_code)] // reason: each test file uses a different part of this module

use num_dual::{hessian, DualNum};
use proptest::prelude::*;
use tumbleweed_codegen::graph::{Const, Func, Graph, Id, Node, Var};

/// A random expression, as a tree.
#[derive(Clone, Debug)]
pub enum Expr {
    Var(Var),
    Param(u32),
    Const(f64),
    Add(Box<Expr>, Box<Expr>),
    Sub(Box<Expr>, Box<Expr>),
    Mul(Box<Expr>, Box<Expr>),
    Div(Box<Expr>, Box<Expr>),
    Neg(Box<Expr>),
    Powi(Box<Expr>, i32),
    Powf(Box<Expr>, f64),
    Call(Func, Box<Expr>),
}

/// Number of parameters random expressions use.
pub const PARAMS: u32 = 2;

/// Random expressions of moderate depth. Constants come from a set rich in 0, ±1 and ±2 so
/// that the neutral-element rules fire; `same` combinators use one subtree twice so that
/// `x − x`, `x / x` and `x · x` occur.
pub fn expr() -> impl Strategy<Value = Expr> {
    let leaf = prop_oneof![
        prop_oneof![Just(Var::X), Just(Var::Y), Just(Var::Z)].prop_map(Expr::Var),
        (0..PARAMS).prop_map(Expr::Param),
        prop_oneof![
            Just(0.0),
            Just(1.0),
            Just(-1.0),
            Just(2.0),
            Just(0.5),
            Just(-2.0),
            -4.0..4.0f64
        ]
        .prop_map(Expr::Const),
    ];
    leaf.prop_recursive(5, 48, 2, |inner| {
        let b = |e: Expr| Box::new(e);
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Expr::Add(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Expr::Sub(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Expr::Mul(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Expr::Div(b(x), b(y))),
            inner
                .clone()
                .prop_map(move |x| Expr::Sub(b(x.clone()), b(x))),
            inner
                .clone()
                .prop_map(move |x| Expr::Div(b(x.clone()), b(x))),
            inner
                .clone()
                .prop_map(move |x| Expr::Mul(b(x.clone()), b(x))),
            inner.clone().prop_map(move |x| Expr::Neg(b(x))),
            (inner.clone(), -3..=4i32).prop_map(move |(x, n)| Expr::Powi(b(x), n)),
            (
                inner.clone(),
                prop_oneof![Just(0.5), Just(1.5), Just(-0.5), Just(2.5)]
            )
                .prop_map(move |(x, c)| Expr::Powf(b(x), c)),
            (inner.clone(), proptest::sample::select(Func::ALL.to_vec()))
                .prop_map(move |(x, f)| Expr::Call(f, b(x))),
        ]
    })
}

/// A point in `[-3, 3]³` and parameters in `[0.5, 2]`.
pub fn point() -> impl Strategy<Value = ([f64; 3], [f64; PARAMS as usize])> {
    (
        [-3.0..3.0f64, -3.0..3.0f64, -3.0..3.0f64],
        [0.5..2.0f64, 0.5..2.0f64],
    )
}

/// `e` built through the simplifying builder.
pub fn build(g: &mut Graph, e: &Expr) -> Id {
    match e {
        Expr::Var(v) => g.var(*v),
        Expr::Param(i) => g.param(*i),
        Expr::Const(c) => g.constant(*c),
        Expr::Add(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.add(a, b)
        }
        Expr::Sub(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.sub(a, b)
        }
        Expr::Mul(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.mul(a, b)
        }
        Expr::Div(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.div(a, b)
        }
        Expr::Neg(a) => {
            let a = build(g, a);
            g.neg(a)
        }
        Expr::Powi(a, n) => {
            let a = build(g, a);
            g.powi(a, *n)
        }
        Expr::Powf(a, c) => {
            let a = build(g, a);
            let c = g.constant(*c);
            g.powf(a, c)
        }
        Expr::Call(f, a) => {
            let a = build(g, a);
            g.call(*f, a)
        }
    }
}

/// `e` inserted as it is, without simplification.
pub fn build_raw(g: &mut Graph, e: &Expr) -> Id {
    let node = match e {
        Expr::Var(v) => Node::Var(*v),
        Expr::Param(i) => Node::Param(*i),
        Expr::Const(c) => Node::Const(Const(*c)),
        Expr::Add(a, b) => Node::Add(build_raw(g, a), build_raw(g, b)),
        Expr::Sub(a, b) => Node::Sub(build_raw(g, a), build_raw(g, b)),
        Expr::Mul(a, b) => Node::Mul(build_raw(g, a), build_raw(g, b)),
        Expr::Div(a, b) => Node::Div(build_raw(g, a), build_raw(g, b)),
        Expr::Neg(a) => Node::Neg(build_raw(g, a)),
        Expr::Powi(a, n) => Node::Powi(build_raw(g, a), *n),
        Expr::Powf(a, c) => {
            let a = build_raw(g, a);
            let c = g.insert(Node::Const(Const(*c)));
            Node::Powf(a, c)
        }
        Expr::Call(f, a) => Node::Call(*f, build_raw(g, a)),
    };
    g.insert(node)
}

/// Unit roundoff of `f64`.
const U: f64 = f64::EPSILON / 2.0;

/// The value of `e` and a first-order bound on its rounding error (running error analysis:
/// each operation adds its inputs' errors times the partial derivatives plus half an ulp of
/// its result, two for library functions). `None` when any intermediate value is not finite,
/// or the bound is so large that first order no longer describes the error.
pub fn eval_bound(e: &Expr, p: &[f64; 3], params: &[f64]) -> Option<(f64, f64)> {
    let (v, err) = match e {
        Expr::Var(v) => (p[*v as usize], 0.0),
        Expr::Param(i) => (params[*i as usize], 0.0),
        Expr::Const(c) => (*c, 0.0),
        Expr::Add(a, b) | Expr::Sub(a, b) => {
            let ((a, ea), (b, eb)) = (eval_bound(a, p, params)?, eval_bound(b, p, params)?);
            let v = if matches!(e, Expr::Add(..)) {
                a + b
            } else {
                a - b
            };
            (v, ea + eb + U * v.abs())
        }
        Expr::Mul(a, b) => {
            let ((a, ea), (b, eb)) = (eval_bound(a, p, params)?, eval_bound(b, p, params)?);
            let v = a * b;
            (v, b.abs() * ea + a.abs() * eb + ea * eb + U * v.abs())
        }
        Expr::Div(a, b) => {
            let ((a, ea), (b, eb)) = (eval_bound(a, p, params)?, eval_bound(b, p, params)?);
            if eb > 0.5 * b.abs() {
                return None;
            }
            let v = a / b;
            (v, 2.0 * (ea + v.abs() * eb) / b.abs() + U * v.abs())
        }
        Expr::Neg(a) => {
            let (a, ea) = eval_bound(a, p, params)?;
            (-a, ea)
        }
        Expr::Powi(a, n) => {
            let (a, ea) = eval_bound(a, p, params)?;
            let v = a.powi(*n);
            let d = f64::from(*n) * a.powi(n - 1);
            (
                v,
                2.0 * d.abs() * ea + f64::from(n.unsigned_abs() + 1) * U * v.abs(),
            )
        }
        Expr::Powf(a, c) => {
            let (a, ea) = eval_bound(a, p, params)?;
            let v = a.powf(*c);
            let d = c * a.powf(c - 1.0);
            (v, 2.0 * d.abs() * ea + 2.0 * U * v.abs())
        }
        Expr::Call(f, a) => {
            let (a, ea) = eval_bound(a, p, params)?;
            let v = tumbleweed_codegen::simplify::apply(*f, a);
            let d = match f {
                Func::Exp => v,
                Func::Ln => 1.0 / a,
                Func::Sqrt => 0.5 / v,
                Func::Sin => a.cos(),
                Func::Cos => a.sin(),
                Func::Tan => 1.0 + v * v,
                Func::Tanh => 1.0 - v * v,
                Func::Sinh => a.cosh(),
                Func::Cosh => a.sinh(),
                Func::Atan => 1.0 / (1.0 + a * a),
                Func::Asin | Func::Acos => 1.0 / (1.0 - a * a).sqrt(),
            };
            // Twice the first-order term covers the curvature over the error interval.
            (v, 2.0 * d.abs() * ea + 2.0 * U * v.abs())
        }
    };
    (v.is_finite() && err.is_finite() && err <= 1e-3 * v.abs().max(1.0)).then_some((v, err))
}

/// `graph`'s node `f` evaluated over any dual number type.
pub fn eval_dual<D: DualNum<Primitive = f64> + Copy>(
    graph: &Graph,
    f: Id,
    p: [D; 3],
    params: &[f64],
) -> D {
    let mut v: Vec<D> = Vec::with_capacity(f.index() + 1);
    for &node in &graph.nodes()[..=f.index()] {
        let val = |id: Id| v[id.index()];
        let x = match node {
            Node::Const(c) => D::from(c.0),
            Node::Var(var) => p[var as usize],
            Node::Param(i) => D::from(params[i as usize]),
            Node::Add(a, b) => val(a) + val(b),
            Node::Sub(a, b) => val(a) - val(b),
            Node::Mul(a, b) => val(a) * val(b),
            Node::Div(a, b) => val(a) / val(b),
            Node::Neg(a) => -val(a),
            Node::Powi(a, n) => val(a).powi(n),
            Node::Powf(a, b) => match graph.as_const(b) {
                Some(c) => val(a).powf(c),
                None => (val(a).ln() * val(b)).exp(),
            },
            Node::Call(func, a) => {
                let a = val(a);
                match func {
                    Func::Exp => a.exp(),
                    Func::Ln => a.ln(),
                    Func::Sqrt => a.sqrt(),
                    Func::Sin => a.sin(),
                    Func::Cos => a.cos(),
                    Func::Tan => a.tan(),
                    Func::Tanh => a.tanh(),
                    Func::Sinh => a.sinh(),
                    Func::Cosh => a.cosh(),
                    Func::Atan => a.atan(),
                    Func::Asin => a.asin(),
                    Func::Acos => a.acos(),
                }
            }
            // No grids here (see tests/grid.rs for those).
            Node::Grid(..) => D::from(f64::NAN),
        };
        v.push(x);
    }
    v[f.index()]
}

/// f, ∇f and H of node `f` by num-dual's second-order dual numbers.
pub fn dual_eval(
    graph: &Graph,
    f: Id,
    p: [f64; 3],
    params: &[f64],
) -> (f64, [f64; 3], [[f64; 3]; 3]) {
    let x = nalgebra::SVector::<f64, 3>::from(p);
    let (v, g, h) = hessian(
        |x: nalgebra::SVector<num_dual::Dual2SVec64<3>, 3>| {
            eval_dual(graph, f, [x[0], x[1], x[2]], params)
        },
        &x,
    );
    (
        v,
        [g[0], g[1], g[2]],
        [
            [h[(0, 0)], h[(0, 1)], h[(0, 2)]],
            [h[(1, 0)], h[(1, 1)], h[(1, 2)]],
            [h[(2, 0)], h[(2, 1)], h[(2, 2)]],
        ],
    )
}

/// `|a - b| <= rel * scale + abs`, NaN-aware: two NaNs agree, a NaN and a number do not.
pub fn close(a: f64, b: f64, rel: f64, scale: f64, abs: f64) -> bool {
    if a.is_nan() || b.is_nan() {
        return a.is_nan() && b.is_nan();
    }
    if a == b {
        return true;
    }
    (a - b).abs() <= rel * scale + abs
}

/// Every surface of every `.surf` file in `dir` (the workspace's `surfaces/`), compiled, with
/// the file's name; panics on a file that does not compile (the shipped ones must).
pub fn shipped_surfaces(dir: &std::path::Path) -> Vec<(String, tumbleweed_codegen::ir::SurfaceIr)> {
    let files = tumbleweed_codegen::surf_files(dir).expect("the workspace's surfaces/ folder");
    let mut out = Vec::new();
    for path in files {
        let name = path
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        let src = std::fs::read_to_string(&path).expect("a readable .surf file");
        let compiled = tumbleweed_codegen::compile(&src, &name)
            .unwrap_or_else(|d| panic!("{name} does not compile: {d:?}"));
        out.extend(compiled.surfaces.into_iter().map(|ir| (name.clone(), ir)));
    }
    out
}

/// A deterministic generator of points (splitmix64), so failures reproduce.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        lo + (hi - lo) * (z >> 11) as f64 / (1u64 << 53) as f64
    }
}
