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

    /// Widens the range to the largest and smallest of a step's values (`spread`'s first two),
    /// as [`add`](Self::add) of each.
    #[inline(always)]
    pub(super) fn include(&mut self, (hi, lo, _): &(T, T, T)) {
        self.add(*hi);
        if *lo < self.min {
            self.min = *lo;
        }
    }
}

impl<T: RealField + Copy> Metrics<T> {
    /// Whether no cubic through the step's four node values of the roll term, the swing or
    /// the speed can reach a new extreme, from their [`spread`]s (`[roll, swing, speed]`):
    /// each quantity's values stay the margins of [`refine_at`](Self::refine_at) inside its
    /// range (most steps), so no cubic is formed.
    #[inline(always)]
    pub(super) fn extremes_clear(&self, [roll, swing, speed]: &[(T, T, T); 3]) -> bool {
        spread_inside(roll, &self.sin_roll, lit(1.5))
            && spread_inside(swing, &self.swing, lit(3.0))
            && speed.0 + speed.2 * lit(1.5) <= self.max_speed
    }

    /// The extremes between the nodes of a step that [`extremes_clear`](Self::extremes_clear)
    /// could not rule out, from the four node values of the roll term, the swing and the
    /// speed (`values`, and their `spreads`); the step runs from the last step end's start to
    /// its end. First the
    /// exact tests that need no cubic ([`ruled_out`], [`angle::well_inside`],
    /// [`angle::monotone`]: most of these steps end there), then [`refine_at`](Self::refine_at) and
    /// [`refine`](Self::refine).
    #[inline(never)]
    pub(super) fn refine_extremes<S: Surface<T>, I: Interpolant<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: &I,
        values: &[[T; 4]; 3],
        spreads: &[(T, T, T); 3],
    ) {
        let [roll, swing, speed] = values;
        let cubic = &self.cubic;
        let clear = [
            spread_inside(&spreads[0], &self.sin_roll, lit(1.5))
                || ruled_out(cubic, roll, &spreads[0], &self.sin_roll),
            angle::well_inside(&spreads[1], &self.swing) || angle::monotone(cubic, swing),
            spreads[2].0 + spreads[2].2 * lit(1.5) <= self.max_speed
                || ruled_out(cubic, speed, &spreads[2], &self.speed_range()),
        ];
        if clear != [true; 3] {
            self.refine_cubics(dynamics, dense, values, clear);
        }
    }

    /// [`refine_at`](Self::refine_at) and [`refine`](Self::refine), for
    /// [`refine_extremes`](Self::refine_extremes): the quantities its tests cleared
    /// (`clear`) have no candidates (the tests `refine_at` starts with).
    #[cold]
    #[inline(never)]
    fn refine_cubics<S: Surface<T>, I: Interpolant<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: &I,
        values: &[[T; 4]; 3],
        clear: [bool; 3],
    ) {
        let refined = self.refine_at(values, clear);
        if refined.iter().flatten().any(Option::is_some) {
            self.refine(dynamics, &dense.dense(), &values[1], &refined);
        }
    }

    /// The speed's range as the extremes track it: its largest value only.
    fn speed_range(&self) -> Range<T> {
        Range {
            min: T::min_value().unwrap_or_else(|| lit(f64::MIN)),
            max: self.max_speed,
        }
    }

    /// Extremes between the nodes of a step: where the cubic through the four node values of
    /// a quantity has a critical point inside the step whose value could be a new extreme
    /// (it comes within the spread of the four values of the running one), the dense output
    /// is evaluated there ([`refine`](Self::refine)). These are those points (`θ` in the
    /// step) for the roll term, the swing and the speed (`[roll, swing, speed]`, their
    /// values at the four nodes), but for those that
    /// [`refine_extremes`](Self::refine_extremes)' tests cleared (`clear`): the tests
    /// [`critical_candidates`] starts with, so the others go straight to their cubics.
    pub(super) fn refine_at(
        &mut self,
        values: &[[T; 4]; 3],
        clear: [bool; 3],
    ) -> [[Option<T>; 2]; 3] {
        let [roll, swing, speed] = values;
        let none = [None, None];
        // The swing's cubic is the angle's, as the extremes reported are; no angle was taken
        // where the pseudo-angles show that the angles stay 1.5 spreads inside their range
        // or that the angles' cubic is monotone ([`angle::well_inside`], [`angle::monotone`]).
        let swing = if clear[1] {
            none
        } else {
            let range = self.swing_angles();
            // The step's start is the last step end: its angle may be the one kept last time.
            let (p, a) = self.swing_end_angle;
            let first = if p == swing[0] {
                a
            } else {
                angle::angle(swing[0])
            };
            let angles = [
                first,
                angle::angle(swing[1]),
                angle::angle(swing[2]),
                angle::angle(swing[3]),
            ];
            self.swing_end_angle = (swing[3], angles[3]);
            critical_candidates(&self.cubic, &angles, &range)
        };
        [
            if clear[0] {
                none
            } else {
                candidates_of_cubic(&self.cubic, roll, &self.sin_roll)
            },
            swing,
            if clear[2] {
                none
            } else {
                candidates_of_cubic(&self.cubic, speed, &self.speed_range())
            },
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
    /// `swing` holds the swing at the step's four nodes (the interior ones are the references
    /// for unwrapping).
    pub(super) fn refine<S: Surface<T>>(
        &mut self,
        dynamics: &Dynamics<T, S>,
        dense: &DenseStep<T, STATE_LEN>,
        swing: &[T; 4],
        at: &[[Option<T>; 2]; 3],
    ) {
        let t0 = self.start.t;
        let h = self.end.t - t0;
        if !(h > T::zero()) {
            return;
        }
        for (q, at) in at.iter().enumerate() {
            for theta in at.iter().flatten() {
                let t = t0 + *theta * h;
                // The nearest node's swing is the reference for unwrapping.
                let near = if *theta < lit(0.5) {
                    swing[1]
                } else {
                    swing[2]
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
/// when the node values stay `1.5` spreads inside the range, no cubic is formed at all; nor
/// when its Bernstein coefficients rule every candidate out ([`ruled_out`]).
#[inline]
pub(super) fn critical_candidates<T: RealField + Copy>(
    nodes: &LobattoCubic<T>,
    g: &[T; 4],
    range: &Range<T>,
) -> [Option<T>; 2] {
    let spreads = spread(g);
    if spread_inside(&spreads, range, lit(1.5)) || ruled_out(nodes, g, &spreads, range) {
        return [None, None];
    }
    candidates_of_cubic(nodes, g, range)
}

/// Whether the cubic through the node values `g` (their [`spread`] given) has no critical point that
/// [`candidates_of_cubic`] could keep, by its Bernstein coefficients
/// ([`LobattoCubic::bernstein`], `g₀, β₁, β₂, g₃`), without forming it:
/// - its values stay within their hull, so if the hull stays a spread inside `range`, no
///   value at a critical point comes within a spread of the range's ends;
/// - `p'` stays within the hull of `3 (β₁ − g₀, β₂ − β₁, g₃ − β₂)`: all of one sign, the
///   cubic is monotone on the step and has no critical point there (most steps that reach a
///   new extreme at their end).
///
/// Both with a margin `τ = 2¹⁸ ε` times the largest coefficient, far above the rounding of
/// the cubic's coefficients, of its values and of its derivative's roots (a few thousand
/// `ε` at most: the Lobatto rows reach ±34), so that the cubic as computed agrees.
#[inline]
pub(super) fn ruled_out<T: RealField + Copy>(
    nodes: &LobattoCubic<T>,
    g: &[T; 4],
    &(hi, lo, spread): &(T, T, T),
    range: &Range<T>,
) -> bool {
    let [b1, b2] = nodes.bernstein(g);
    let top = if b1 > hi { b1 } else { hi };
    let top = if b2 > top { b2 } else { top };
    let bottom = if b1 < lo { b1 } else { lo };
    let bottom = if b2 < bottom { b2 } else { bottom };
    let size = if top.abs() > bottom.abs() {
        top.abs()
    } else {
        bottom.abs()
    };
    let tau = size * T::default_epsilon() * lit(262_144.0);
    let (d0, d1, d2) = (b1 - g[0], b2 - b1, g[3] - b2);
    let monotone = (d0 > tau && d1 > tau && d2 > tau) || (d0 < -tau && d1 < -tau && d2 < -tau);
    monotone || (top + spread + tau <= range.max && bottom - spread - tau >= range.min)
}

/// [`critical_candidates`] from the cubic itself: its critical points inside the step, kept
/// where its value there comes within the values' spread of the range's ends.
#[inline]
pub(super) fn candidates_of_cubic<T: RealField + Copy>(
    nodes: &LobattoCubic<T>,
    g: &[T; 4],
    range: &Range<T>,
) -> [Option<T>; 2] {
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

/// Whether the values `g` stay `margin` spreads inside `range` (the tests' form of
/// [`spread_inside`]).
#[cfg(test)]
pub(super) fn well_inside<T: RealField + Copy>(g: &[T; 4], range: &Range<T>, margin: T) -> bool {
    spread_inside(&spread(g), range, margin)
}

/// Whether values with the [`spread`] `(hi, lo, spread)` stay `margin` spreads inside `range`.
#[inline(always)]
pub(super) fn spread_inside<T: RealField + Copy>(
    (hi, lo, spread): &(T, T, T),
    range: &Range<T>,
    margin: T,
) -> bool {
    let reach = *spread * margin;
    *hi + reach <= range.max && *lo - reach >= range.min
}

#[cfg(test)]
mod tests {
    use super::{candidates_of_cubic, ruled_out, Range};
    use crate::metrics::cubic::LobattoCubic;
    use crate::metrics::integrals::lobatto;

    /// What `ruled_out` rules out, the cubic would not have kept: random node values (smooth
    /// steps, monotone ones with tiny slopes, steps through a peak, noise) against ranges
    /// near their values.
    #[test]
    fn ruled_out_steps_have_no_candidates() {
        let (a, b) = lobatto::<f64>();
        let nodes = LobattoCubic::new(a, b);
        let x = [0.0, a, b, 1.0];
        let mut next = tumbleweed_testkit::uniform(0x2545_f491_4f6c_dd1d_u64);
        let (mut ruled, mut total) = (0, 0);
        for _ in 0..400_000 {
            let (c0, c1, c2, c3) = (next() - 0.5, next() - 0.5, next() - 0.5, next() - 0.5);
            let scale = 10f64.powf(-12.0 * next());
            let kind = (next() * 4.0) as u32;
            let g = x.map(|t: f64| match kind {
                0 => c0 + scale * (c1 * t + c2 * t * t + c3 * t * t * t),
                1 => c0 + scale * (t + 1e-9 * c1 * (t - 0.5).powi(2)),
                2 => c0 - scale * (t - 0.5 - 0.5 * c1).powi(2),
                _ => c0 + scale * (next() - 0.5),
            });
            let (hi, lo) = (
                g.iter().copied().fold(f64::MIN, f64::max),
                g.iter().copied().fold(f64::MAX, f64::min),
            );
            let s = hi - lo;
            let range = Range {
                min: lo - s * 3.0 * next(),
                max: hi + s * 3.0 * next(),
            };
            total += 1;
            if ruled_out(&nodes, &g, &super::spread(&g), &range) {
                ruled += 1;
                assert_eq!(
                    candidates_of_cubic(&nodes, &g, &range),
                    [None, None],
                    "{g:?} {range:?}"
                );
            }
        }
        assert!(ruled > total / 4, "{ruled} of {total}");
    }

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
