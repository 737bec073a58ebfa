//! The interpreter: a surface's differentiated graph compiled to a compact tape, evaluated
//! without recompiling, so a new `.surf` file can be tried at once.
//!
//! The tape is a `Vec` of three-address instructions over a register file of `f64`:
//! registers `0..3` hold x, y, z, then come the parameters and the constants (an image copied
//! in at each call, so [`SurfaceParams::set_param_value`] only writes the image), then the
//! temporaries. Temporaries are reused once their value is dead (last-use allocation), which
//! keeps the file small: the wavefield's f, ∇f and H need 40 registers for 70 instructions.
//!
//! # No allocation on the hot path
//! [`Surface::eval`] takes `&self`, so scratch space cannot live in `self` without a `RefCell`
//! (which would make the surface `!Sync`, and the dynamics shares surfaces across threads) or
//! a lock. The register file is therefore a stack array, sized by the smallest of a few
//! const-generic buckets (32 … 1024 registers) that fits the tape; zeroing 32–64 `f64`s costs a
//! few nanoseconds. Only a tape needing more than 1024 registers falls back to a heap `Vec`.
//!
//! The instructions compute exactly what the emitted code computes — the same graph, the same
//! `tanh`/`sinh`/`cosh` formulas (`plan::formulas`), `sin_cos` for paired sines and
//! cosines, the same expansion of small integer powers — so the two agree to rounding (in
//! practice bit for bit).

use std::collections::HashMap;

use tumbleweed_runtime::nalgebra::{Matrix3, Vector3};
use tumbleweed_runtime::terrain::{grid_domain, SharedSpline};
use tumbleweed_runtime::{Domain, Surface, SurfaceEval, SurfaceParams};

use crate::diff::derivatives;
use crate::graph::{Func, Graph, Id, Node};
use crate::grid::grid_calls;
use crate::ir::{ParamDef, SurfaceIr};
use crate::plan::{formulas, Plan};

/// A surface evaluated by interpreting its tape.
#[derive(Clone, Debug)]
pub struct InterpretedSurface {
    name: String,
    params: Vec<ParamDef>,
    /// f, ∇f and H: outputs `[f, gx, gy, gz, hxx, hxy, hxz, hyy, hyz, hzz]`.
    eval_tape: Tape,
    /// f alone.
    value_tape: Tape,
    /// The splines of the surface's `grid`s, in order (shared, not copied).
    grids: Vec<SharedSpline>,
    /// Per grid call: which grid, and the outputs `[u0, du, v0, dv]` of `domain_tape` at the
    /// origin (see [`crate::grid`]).
    calls: Vec<u16>,
    domain_tape: Tape,
    /// Whether `f = z − h(x, y)` symbolically (see [`InterpretedSurface::into_height_field`]).
    height_field: bool,
}

impl InterpretedSurface {
    /// Differentiates `ir` and compiles the tapes of `eval` and `value`. A surface with
    /// `grid`s needs their splines: see [`InterpretedSurface::with_grids`] (here they are NaN).
    pub fn new(ir: &SurfaceIr) -> Self {
        Self::with_grids(ir, Vec::new())
    }

    /// [`InterpretedSurface::new`] for a surface with `grid`s: `grids[k]` is the spline of
    /// `ir.grids[k]` (a grid not given evaluates to NaN, which stops a run, never to a number).
    pub fn with_grids(ir: &SurfaceIr, grids: Vec<SharedSpline>) -> Self {
        let mut graph = ir.graph.clone();
        let d = derivatives(&mut graph, ir.f);
        let calls = grid_calls(&mut graph, ir.f);
        let domain_outputs: Vec<Id> = calls.iter().flat_map(|c| c.nodes()).collect();
        let values: Vec<f64> = ir.params.iter().map(|p| p.default).collect();
        InterpretedSurface {
            name: ir.name.clone(),
            params: ir.params.clone(),
            eval_tape: Tape::compile(&graph, &d.outputs(), &values),
            value_tape: Tape::compile(&graph, &[d.f], &values),
            domain_tape: Tape::compile(&graph, &domain_outputs, &values),
            calls: calls.iter().map(|c| c.grid).collect(),
            grids,
            height_field: d.is_height_field(&graph),
        }
    }

    /// This surface as an [`InterpretedHeightField`] when `f = z − h(x, y)` (∂f/∂z is the
    /// constant 1 and the Hessian has no z entries, symbolically — as for the compiled
    /// surfaces that set `Surface::HEIGHT_FIELD`), else itself back.
    #[allow(
        clippy::result_large_err,
        reason = "the surface comes back whole; boxing it would allocate for nothing"
    )]
    pub fn into_height_field(self) -> Result<InterpretedHeightField, InterpretedSurface> {
        if self.height_field {
            Ok(InterpretedHeightField(self))
        } else {
            Err(self)
        }
    }

    /// The splines of the surface's grids.
    pub fn grids(&self) -> &[SharedSpline] {
        &self.grids
    }

    /// Where each call of a grid in the expression reads it, under the current parameters:
    /// `(grid, [u0, du, v0, dv])` for a call `grid(u0 + du·x, v0 + dv·y)` (`grid` indexes
    /// [`InterpretedSurface::grids`]), in the order of the calls.
    pub fn grid_placements(&self) -> Vec<(usize, [f64; 4])> {
        let mut o = vec![0.0; 4 * self.calls.len()];
        self.domain_tape.run(&Vector3::zeros(), &mut o, &self.grids);
        self.calls
            .iter()
            .zip(o.chunks_exact(4))
            .map(|(&k, c)| (usize::from(k), [c[0], c[1], c[2], c[3]]))
            .collect()
    }

    /// Number of instructions of the `eval` tape.
    pub fn eval_tape_len(&self) -> usize {
        self.eval_tape.code.len()
    }

    /// Number of registers the `eval` tape uses.
    pub fn eval_registers(&self) -> usize {
        self.eval_tape.registers
    }
}

impl Surface<f64> for InterpretedSurface {
    fn eval(&self, p: &Vector3<f64>) -> SurfaceEval<f64> {
        let mut o = [0.0; 10];
        self.eval_tape.run(p, &mut o, &self.grids);
        let [f, gx, gy, gz, xx, xy, xz, yy, yz, zz] = o;
        SurfaceEval {
            f,
            grad: Vector3::new(gx, gy, gz),
            hessian: Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
        }
    }

    fn value(&self, p: &Vector3<f64>) -> f64 {
        let mut o = [0.0; 1];
        self.value_tape.run(p, &mut o, &self.grids);
        o[0]
    }

    /// The intersection of the boxes the grid calls cover; `None` without grids.
    fn domain(&self) -> Option<Domain<f64>> {
        let mut domain: Option<Domain<f64>> = None;
        for (k, c) in self.grid_placements() {
            let extent = self
                .grids
                .get(k)
                .map_or((f64::NAN, f64::NAN), |g| g.extent());
            let b = grid_domain(extent, c[0], c[1], c[2], c[3]);
            domain = Some(domain.map_or(b, |d| d.intersect(&b)));
        }
        domain
    }
}

/// An interpreted surface that is a height field, `f = z − h(x, y)`
/// ([`InterpretedSurface::into_height_field`]): the same tapes, with `Surface::HEIGHT_FIELD`
/// set, so that the dynamics takes its height-field form (the 2 × 2 Hessian, `∂f/∂z = 1`).
#[derive(Clone, Debug)]
pub struct InterpretedHeightField(InterpretedSurface);

impl InterpretedHeightField {
    /// The interpreted surface.
    pub fn surface(&self) -> &InterpretedSurface {
        &self.0
    }
}

impl Surface<f64> for InterpretedHeightField {
    /// Checked symbolically when it was made.
    const HEIGHT_FIELD: bool = true;
    fn eval(&self, p: &Vector3<f64>) -> SurfaceEval<f64> {
        self.0.eval(p)
    }
    fn value(&self, p: &Vector3<f64>) -> f64 {
        self.0.value(p)
    }
    fn domain(&self) -> Option<Domain<f64>> {
        self.0.domain()
    }
}

impl SurfaceParams for InterpretedHeightField {
    fn surface_name(&self) -> &str {
        self.0.surface_name()
    }
    fn param_count(&self) -> usize {
        self.0.param_count()
    }
    fn param_name(&self, index: usize) -> &str {
        self.0.param_name(index)
    }
    fn param_value(&self, index: usize) -> f64 {
        self.0.param_value(index)
    }
    fn set_param_value(&mut self, index: usize, value: f64) {
        self.0.set_param_value(index, value)
    }
}

impl SurfaceParams for InterpretedSurface {
    fn surface_name(&self) -> &str {
        &self.name
    }
    fn param_count(&self) -> usize {
        self.params.len()
    }
    fn param_name(&self, index: usize) -> &str {
        &self.params[index].name
    }
    fn param_value(&self, index: usize) -> f64 {
        self.eval_tape.init[FIRST_PARAM + index]
    }
    fn set_param_value(&mut self, index: usize, value: f64) {
        assert!(
            index < self.params.len(),
            "{} has {} parameter(s)",
            self.name,
            self.params.len()
        );
        for tape in [
            &mut self.eval_tape,
            &mut self.value_tape,
            &mut self.domain_tape,
        ] {
            if let Some(slot) = tape.init.get_mut(FIRST_PARAM + index) {
                *slot = value;
            }
        }
    }
}

/// Register of the first parameter (x, y, z come first).
const FIRST_PARAM: usize = 3;

/// What an instruction computes; operands are registers `a` and `b`.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Op {
    Add,
    Sub,
    Mul,
    Div,
    Neg,
    /// `a · a`.
    Square,
    /// `a · a · a`.
    Cube,
    /// `1 / a`.
    Recip,
    /// `1 / (a · a)`.
    RecipSquare,
    Powi(i32),
    Powf,
    Call(Func),
    /// `dst = sin a`, `b = cos a` (b is a destination here).
    SinCos,
    /// `dst = sinh a`, `b = cosh a` (b is a destination here).
    SinhCosh,
    /// Grid `.0`'s spline at `(a, b)`: `h hx hy hxx hxy hyy` into registers `dst … dst + 5`
    /// (NaN for a grid not given).
    Grid(u16),
}

#[derive(Clone, Copy, Debug)]
struct Instr {
    op: Op,
    dst: u16,
    a: u16,
    b: u16,
}

#[derive(Clone, Debug)]
struct Tape {
    /// Initial register image: x, y, z (overwritten), parameters, constants.
    init: Vec<f64>,
    code: Vec<Instr>,
    registers: usize,
    outputs: Vec<u16>,
}

impl Tape {
    fn compile(g: &Graph, outputs: &[Id], params: &[f64]) -> Tape {
        let plan = Plan::new(g, outputs);
        // Registers of leaves: coordinates, parameters (as many as any Param node needs),
        // then constants.
        let n_params = plan
            .order
            .iter()
            .filter_map(|&id| match g.node(id) {
                Node::Param(i) => Some(i as usize + 1),
                _ => None,
            })
            .max()
            .unwrap_or(0)
            .max(params.len());
        let mut init = vec![0.0; FIRST_PARAM];
        init.extend((0..n_params).map(|i| params.get(i).copied().unwrap_or(f64::NAN)));
        let mut reg: HashMap<Id, u16> = HashMap::new();
        let mut const_reg: HashMap<u64, u16> = HashMap::new();
        // Position of the last use of each node in `plan.order` (outputs: never dead).
        let mut last_use: HashMap<Id, usize> = HashMap::new();
        for (pos, &id) in plan.order.iter().enumerate() {
            for c in g.node(id).children() {
                last_use.insert(c, pos);
            }
        }
        for &o in outputs {
            last_use.insert(o, usize::MAX);
        }
        for &id in &plan.order {
            let r = match g.node(id) {
                Node::Var(v) => v as usize,
                Node::Param(i) => FIRST_PARAM + i as usize,
                Node::Const(c) => *const_reg.entry(c.0.to_bits()).or_insert_with(|| {
                    init.push(c.0);
                    to_reg(init.len() - 1)
                }) as usize,
                // A grid derivative above the second order is NaN (see `GridRef::MAX_ORDER`).
                Node::Grid(gr, ..) if gr.part().is_none() => {
                    *const_reg.entry(f64::NAN.to_bits()).or_insert_with(|| {
                        init.push(f64::NAN);
                        to_reg(init.len() - 1)
                    }) as usize
                }
                _ => continue,
            };
            reg.insert(id, to_reg(r));
        }
        let first_temp = init.len();
        let mut free: Vec<u16> = Vec::new();
        let mut next = first_temp;
        let alloc = |free: &mut Vec<u16>, next: &mut usize| {
            free.pop().unwrap_or_else(|| {
                *next += 1;
                to_reg(*next - 1)
            })
        };
        let mut code = Vec::new();
        // Each grid call's 6 output registers (consecutive, never freed), by (grid, u, v).
        let mut grid_base: HashMap<(u16, Id, Id), u16> = HashMap::new();
        let mut pinned: Vec<u16> = Vec::new();
        for (pos, &id) in plan.order.iter().enumerate() {
            let node = g.node(id);
            if reg.contains_key(&id) {
                // A leaf, or the partner of an earlier sin_cos / sinh_cosh.
                continue;
            }
            if let Node::Grid(gr, u, v) = node {
                let base = match grid_base.get(&(gr.grid, u, v)) {
                    Some(&base) => base,
                    None => {
                        let base = to_reg(next);
                        next += 6;
                        pinned.extend(base..base + 6);
                        grid_base.insert((gr.grid, u, v), base);
                        code.push(Instr {
                            op: Op::Grid(gr.grid),
                            dst: base,
                            a: reg[&u],
                            b: reg[&v],
                        });
                        base
                    }
                };
                // (Parts above the second order are NaN constants, placed with the leaves.)
                reg.insert(id, base + gr.part().unwrap_or(0) as u16);
                for c in [u, v] {
                    if last_use.get(&c) == Some(&pos)
                        && usize::from(reg[&c]) >= first_temp
                        && !pinned.contains(&reg[&c])
                    {
                        free.push(reg[&c]);
                    }
                }
                continue;
            }
            let r = |x: Id| reg[&x];
            let (op, a, b) = match node {
                Node::Add(a, b) => (Op::Add, r(a), r(b)),
                Node::Sub(a, b) => (Op::Sub, r(a), r(b)),
                Node::Mul(a, b) => (Op::Mul, r(a), r(b)),
                Node::Div(a, b) => (Op::Div, r(a), r(b)),
                Node::Powf(a, b) => (Op::Powf, r(a), r(b)),
                Node::Neg(a) => (Op::Neg, r(a), 0),
                Node::Powi(a, n) => {
                    let op = match n {
                        2 => Op::Square,
                        3 => Op::Cube,
                        -1 => Op::Recip,
                        -2 => Op::RecipSquare,
                        n => Op::Powi(n),
                    };
                    (op, r(a), 0)
                }
                Node::Call(f, a) => (Op::Call(f), r(a), 0),
                Node::Const(_) | Node::Var(_) | Node::Param(_) | Node::Grid(..) => continue,
            };
            // Operands dead after this node free their registers first, so the destination
            // may reuse one of them (every instruction reads its operands before writing).
            let mut kids: Vec<Id> = node.children().collect();
            kids.dedup();
            for c in kids {
                if last_use.get(&c) == Some(&pos)
                    && usize::from(reg[&c]) >= first_temp
                    && !pinned.contains(&reg[&c])
                {
                    free.push(reg[&c]);
                }
            }
            let dst = alloc(&mut free, &mut next);
            reg.insert(id, dst);
            let mut ins = Instr { op, dst, a, b };
            if let (Op::Call(f), Some(&other)) = (op, plan.partner.get(&id)) {
                let other_reg = alloc(&mut free, &mut next);
                reg.insert(other, other_reg);
                let (first_is_sin, pair) = match f {
                    Func::Sin => (true, Op::SinCos),
                    Func::Cos => (false, Op::SinCos),
                    Func::Sinh => (true, Op::SinhCosh),
                    _ => (false, Op::SinhCosh),
                };
                let (s, c) = if first_is_sin {
                    (dst, other_reg)
                } else {
                    (other_reg, dst)
                };
                ins = Instr {
                    op: pair,
                    dst: s,
                    a,
                    b: c,
                };
            }
            code.push(ins);
        }
        Tape {
            init,
            code,
            registers: next,
            outputs: outputs.iter().map(|o| reg[o]).collect(),
        }
    }

    /// Runs the tape at `p` and writes the outputs into `out`.
    #[inline]
    fn run(&self, p: &Vector3<f64>, out: &mut [f64], grids: &[SharedSpline]) {
        match self.registers {
            0..=32 => self.run_in(&mut [0.0; 32], p, out, grids),
            33..=64 => self.run_in(&mut [0.0; 64], p, out, grids),
            65..=128 => self.run_in(&mut [0.0; 128], p, out, grids),
            129..=256 => self.run_in(&mut [0.0; 256], p, out, grids),
            257..=1024 => self.run_in(&mut [0.0; 1024], p, out, grids),
            n => self.run_in(&mut vec![0.0; n.next_power_of_two()], p, out, grids),
        }
    }

    /// Runs the tape in the register file `r`, whose length is a power of two at least
    /// `self.registers`. Register indices are masked with `len − 1` — a no-op for valid
    /// indices — which lets the compiler drop the bounds checks of the fixed-size files.
    #[inline(always)]
    fn run_in(&self, r: &mut [f64], p: &Vector3<f64>, out: &mut [f64], grids: &[SharedSpline]) {
        debug_assert!(r.len().is_power_of_two() && r.len() >= self.registers);
        let mask = r.len() - 1;
        let at = |i: u16| usize::from(i) & mask;
        r[..self.init.len()].copy_from_slice(&self.init);
        r[0] = p.x;
        r[1] = p.y;
        r[2] = p.z;
        for ins in &self.code {
            let a = r[at(ins.a)];
            let b = r[at(ins.b)];
            let v = match ins.op {
                Op::Add => a + b,
                Op::Sub => a - b,
                Op::Mul => a * b,
                Op::Div => a / b,
                Op::Neg => -a,
                Op::Square => a * a,
                Op::Cube => a * a * a,
                Op::Recip => 1.0 / a,
                Op::RecipSquare => 1.0 / (a * a),
                Op::Powi(n) => a.powi(n),
                Op::Powf => a.powf(b),
                Op::Call(f) => call(f, a),
                Op::SinCos => {
                    let (s, c) = a.sin_cos();
                    r[at(ins.b)] = c;
                    s
                }
                Op::SinhCosh => {
                    let (s, c) = formulas::sinh_cosh(a);
                    r[at(ins.b)] = c;
                    s
                }
                Op::Grid(k) => {
                    let e = grids.get(usize::from(k)).map(|g| g.eval(a, b));
                    let parts = e.map_or([f64::NAN; 6], |e| [e.h, e.hx, e.hy, e.hxx, e.hxy, e.hyy]);
                    for (i, v) in parts.into_iter().enumerate().skip(1) {
                        r[at(ins.dst + i as u16)] = v;
                    }
                    parts[0]
                }
            };
            r[at(ins.dst)] = v;
        }
        for (o, &reg) in out.iter_mut().zip(&self.outputs) {
            *o = r[at(reg)];
        }
    }
}

/// `func(a)` as the emitted code computes it.
#[inline]
fn call(func: Func, a: f64) -> f64 {
    match func {
        Func::Tanh => formulas::tanh(a),
        Func::Exp => a.exp(),
        Func::Ln => a.ln(),
        Func::Sqrt => a.sqrt(),
        Func::Sin => a.sin(),
        Func::Cos => a.cos(),
        Func::Tan => a.tan(),
        Func::Sinh => formulas::sinh_cosh(a).0,
        Func::Cosh => formulas::sinh_cosh(a).1,
        Func::Atan => a.atan(),
        Func::Asin => a.asin(),
        Func::Acos => a.acos(),
    }
}

/// A register index; tapes beyond `u16::MAX` registers are not supported (a surface that large
/// has millions of nodes).
fn to_reg(i: usize) -> u16 {
    u16::try_from(i).expect("interpreter tape exceeds 65535 registers")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sexpr::parse;

    fn surface(text: &str) -> InterpretedSurface {
        let mut graph = Graph::new();
        let f = parse(&mut graph, text).expect("valid S-expression");
        InterpretedSurface::new(&SurfaceIr {
            name: "T".into(),
            doc: String::new(),
            params: vec![ParamDef {
                name: "a".into(),
                default: 2.0,
            }],
            grids: Vec::new(),
            source: text.into(),
            graph,
            f,
        })
    }

    #[test]
    fn constant_surface() {
        let s = surface("(+ 1 2)");
        let e = s.eval(&Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(
            (e.f, e.grad, e.hessian),
            (3.0, Vector3::zeros(), Matrix3::zeros())
        );
        assert_eq!(s.value(&Vector3::zeros()), 3.0);
    }

    /// `x / x` (not simplified: x may be 0) reads one register twice; freeing it once only
    /// keeps later values intact.
    #[test]
    fn repeated_operand() {
        let s = surface("(+ (/ (sin x) (sin x)) (* p0 (^ y 3)))");
        let e = s.eval(&Vector3::new(0.7, 1.5, 0.0));
        assert!((e.f - (1.0 + 2.0 * 1.5f64.powi(3))).abs() < 1e-14);
        assert!((e.grad.y - 6.0 * 1.5 * 1.5).abs() < 1e-13);
        assert_eq!(e.grad.x, 0.0);
    }

    #[test]
    fn parameters_are_settable() {
        let mut s = surface("(* p0 z)");
        assert_eq!(
            (s.param_count(), s.param_name(0), s.param_value(0)),
            (1, "a", 2.0)
        );
        s.set_param_value(0, -4.0);
        assert_eq!(s.eval(&Vector3::new(0.0, 0.0, 1.5)).f, -6.0);
        assert_eq!(s.value(&Vector3::new(0.0, 0.0, 1.5)), -6.0);
    }
}
