//! Operation counts of emitted kernels, for the generated doc comments and the benchmarks.
//! The emitter counts while it lowers, so the count is of the code as written, not of the graph.

use std::collections::BTreeMap;
use std::fmt;

/// Operations of one emitted function.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct OpCount {
    /// Additions and subtractions.
    pub adds: u32,
    /// Multiplications.
    pub muls: u32,
    /// Divisions.
    pub divs: u32,
    /// Negations.
    pub negs: u32,
    /// Sign manipulations (`abs`, `copysign`): bit operations, nearly free.
    pub signs: u32,
    /// Calls of library functions (`exp`, `exp_m1`, `sin_cos`, `powi`, …) by name.
    pub calls: BTreeMap<&'static str, u32>,
}

impl OpCount {
    /// Total number of library calls.
    pub fn transcendental(&self) -> u32 {
        self.calls.values().sum()
    }

    /// All operations, library calls counted once each.
    pub fn total(&self) -> u32 {
        self.adds + self.muls + self.divs + self.negs + self.signs + self.transcendental()
    }

    pub(crate) fn call(&mut self, name: &'static str) {
        *self.calls.entry(name).or_default() += 1;
    }
}

impl fmt::Display for OpCount {
    /// `12 adds, 20 muls, 2 divs, 1 neg, 2 sign ops, 3 calls (2 exp_m1, 1 sin_cos)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let plural = |n: u32, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
        write!(
            f,
            "{}, {}, {}, {}, {}, {}",
            plural(self.adds, "add"),
            plural(self.muls, "mul"),
            plural(self.divs, "div"),
            plural(self.negs, "neg"),
            plural(self.signs, "sign op"),
            plural(self.transcendental(), "call")
        )?;
        if !self.calls.is_empty() {
            let list: Vec<String> = self.calls.iter().map(|(k, v)| format!("{v} {k}")).collect();
            write!(f, " ({})", list.join(", "))?;
        }
        Ok(())
    }
}
