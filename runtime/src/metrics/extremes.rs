//! The extremes of the roll term, the swing and the speed between a step's nodes: a
//! division-free test that none can be new (most steps), else the cubic through the four node
//! values and the dense output at its critical points that could be new extremes.

#![allow(clippy::neg_cmp_op_on_partial_ord)] // reason: `!(x > 0)` is meant to reject NaN too

use nalgebra::RealField;

use crate::dynamics::Dynamics;
use crate::integrate::DenseStep;
use crate::kinematics::lit;
use crate::state::STATE_LEN;
use crate::surface::Surface;

use super::angle;
use super::cubic::LobattoCubic;
use super::interp::Interpolant;
use super::node::Node;
use super::Metrics;

/// The running min and max of a quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Range<T> {
    pub(super) min: T,
    pub(super) max: T,
}

impl<T: RealField + Copy> Range<T> {
    pub(super) fn new(v: T) -> Self {
        Range { min: v, max: v }
    }
    #[inline]
    pub(super) fn add(&mut self, v: T) {
        // `max`/`min` of RealField propagate NaN inconsistently; compare explicitly.
        if v > self.max {
            self.max = v;
        }
        if v < self.min {
            self.min = v;
        }
    }
}

impl<T: RealField + Copy> Metrics<T> {
    /// Whether no cubic through the step's four node values of the roll term, the swing or
    /// the speed (`roll`, `swing`, `speed`) can reach a new extreme: each quantity's values stay the margins of
    /// [`refine_at`](Self::refine_at) inside its range (most steps), so no cubic is formed.
    #[inline(always)]
    pub(super) fn extremes_clear(&self, roll: &[T; 4], swing: &[T; 4], speed: &[T; 4]) -> bool {
        let (hi, _, spread) = spread(speed);
        well_inside(roll, &self.sin_roll, lit(1.5))
            && well_inside(swing, &self.swing, lit(3.0))
            && hi + spread * lit(1.5) <= self.max_speed
    }

    /// The extremes between the nodes of a step that [`extremes_clear`](Self::extremes_clear)
    /// could not rule out ([`refine_at`](Self::refine_at), [`refine`](Self::refine)).
    #[cold]
    #[inline(never)]
    pub(super) fn refine_extremes<S: Surface<T>, I: Interpolant<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: &I,
        nodes: &[&Node<T>; 4],
    ) {
        let refined = self.refine_at(nodes);
        if refined != [[None; 2]; 3] {
            self.refine(dynamics, &dense.dense(), nodes, &refined);
        }
    }

    /// Extremes between the nodes of a step: where the cubic through the four node values of
    /// a quantity has a critical point inside the step whose value could be a new extreme
    /// (it comes within the spread of the four values of the running one), the dense output
    /// is evaluated there ([`refine`](Self::refine)). These are those points (`θ` in the
    /// step) for the roll term, the swing and the speed.
    #[inline]
    pub(super) fn refine_at(&mut self, nodes: &[&Node<T>; 4]) -> [[Option<T>; 2]; 3] {
        let roll = nodes.map(|n| n.sin_roll);
        let swing = nodes.map(|n| n.swing);
        let speed = nodes.map(|n| n.rates.distance);
        let speed_range = Range {
            min: T::min_value().unwrap_or_else(|| lit(f64::MIN)),
            max: self.max_speed,
        };
        // The swing's cubic is the angle's, as the extremes reported are: the pseudo-angle
        // `P` grows 1 to 2 times as fast as the angle, so values 3 spreads of `P` inside its
        // range are 1.5 spreads of the angle inside the angle's, where no cubic is needed.
        let swing = if well_inside(&swing, &self.swing, lit(3.0)) {
            [None, None]
        } else {
            let range = self.swing_angles();
            critical_candidates(&self.cubic, &swing.map(angle::angle), &range)
        };
        [
            critical_candidates(&self.cubic, &roll, &self.sin_roll),
            swing,
            critical_candidates(&self.cubic, &speed, &speed_range),
        ]
    }

    /// The swing's range as angles: the pseudo-angles' (module `angle`), converted once for
    /// each range (it rarely changes between the steps that ask).
    fn swing_angles(&mut self) -> Range<T> {
        let (p, angles) = self.swing_angle_cache;
        if p == self.swing {
            return angles;
        }
        let angles = Range {
            min: angle::angle(self.swing.min),
            max: angle::angle(self.swing.max),
        };
        self.swing_angle_cache = (self.swing, angles);
        angles
    }

    /// The dense output at the points of [`refine_at`](Self::refine_at), into the extremes.
    #[cold]
    pub(super) fn refine<S: Surface<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: &DenseStep<T, STATE_LEN>,
        nodes: &[&Node<T>; 4],
        at: &[[Option<T>; 2]; 3],
    ) {
        let t0 = nodes[0].t;
        let h = nodes[3].t - t0;
        if !(h > T::zero()) {
            return;
        }
        for (q, at) in at.iter().enumerate() {
            for theta in at.iter().flatten() {
                let t = t0 + *theta * h;
                // The nearest node's swing is the reference for unwrapping.
                let near = if *theta < lit(0.5) {
                    nodes[1].swing
                } else {
                    nodes[2].swing
                };
                // Only the extremes are read here, not the rates: no torque needed.
                let n = Node::interpolated(dynamics, t, &dense.eval(t), near, T::zero());
                match q {
                    0 => self.sin_roll.add(n.sin_roll),
                    1 => self.swing.add(n.swing),
                    _ => {
                        if n.rates.distance > self.max_speed {
                            self.max_speed = n.rates.distance;
                        }
                    }
                }
            }
        }
    }
}

/// The critical points inside the step of the cubic through the node values `g` that could
/// be new extremes of `range`: maxima within the values' spread below its max, minima within
/// the spread above its min. No value of that cubic lies further than `(Λ − 1)/2` spreads
/// beyond the node values (`Λ < 2`, the Lebesgue constant of the nodes: the test below), so
/// when the node values stay `1.5` spreads inside the range, no cubic is formed at all.
#[inline]
pub(super) fn critical_candidates<T: RealField + Copy>(
    nodes: &LobattoCubic<T>,
    g: &[T; 4],
    range: &Range<T>,
) -> [Option<T>; 2] {
    if well_inside(g, range, lit(1.5)) {
        return [None, None];
    }
    let spread = spread(g).2;
    let cubic = nodes.through(g);
    cubic.critical_points().map(|r| {
        r.filter(|&x| {
            let (v, k) = (cubic.at(x), cubic.curvature(x));
            // `!(k > 0)`: a maximum (or an inflection, or NaN); `!(k < 0)`: a minimum.
            (!(k > T::zero()) && !(v + spread <= range.max))
                || (!(k < T::zero()) && !(v - spread >= range.min))
        })
    })
}

/// Largest and smallest of `g`, and their difference. Plain comparisons (`RealField::max`
/// spends instructions on NaN, which only makes the spread NaN here, so that tests on it fail).
#[inline(always)]
pub(super) fn spread<T: RealField + Copy>(g: &[T; 4]) -> (T, T, T) {
    let (mut hi, mut lo) = (g[0], g[0]);
    for &v in &g[1..] {
        hi = if v > hi { v } else { hi };
        lo = if v < lo { v } else { lo };
    }
    (hi, lo, hi - lo)
}

/// Whether the values `g` stay `margin` spreads inside `range`.
#[inline(always)]
pub(super) fn well_inside<T: RealField + Copy>(g: &[T; 4], range: &Range<T>, margin: T) -> bool {
    let (hi, lo, spread) = spread(g);
    let reach = spread * margin;
    hi + reach <= range.max && lo - reach >= range.min
}

#[cfg(test)]
mod tests {
    use crate::metrics::integrals::lobatto;

    /// The bound `critical_candidates` skips by: the Lebesgue function of the Lobatto nodes
    /// (`Σ |L_i|`, the largest factor a cubic through them can reach beyond its values)
    /// stays below 2 on the step.
    #[test]
    fn lobatto_nodes_lebesgue_constant_is_below_two() {
        let (a, b) = lobatto::<f64>();
        let x = [0.0, a, b, 1.0];
        let lebesgue = |t: f64| -> f64 {
            (0..4)
                .map(|i| {
                    (0..4)
                        .filter(|&j| j != i)
                        .map(|j| (t - x[j]) / (x[i] - x[j]))
                        .product::<f64>()
                        .abs()
                })
                .sum()
        };
        let worst = (0..=100_000)
            .map(|k| lebesgue(k as f64 / 1e5))
            .fold(0.0, f64::max);
        assert!(worst < 2.0, "{worst}");
    }
}
