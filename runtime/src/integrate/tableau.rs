//! The Butcher tableau of Dormand–Prince 5(4) (Dormand & Prince 1980, "A family of embedded
//! Runge–Kutta formulae") and Shampine's continuous extension (Shampine 1986, "Some practical
//! Runge–Kutta formulas"), as in Hairer's `dopri5.f` (Hairer, Nørsett & Wanner, *Solving
//! Ordinary Differential Equations I*, 2nd ed., II.5 and II.6).
//!
//! Seven stages; the seventh is evaluated at the new point `(t + h, y₁)`, so it is the first
//! stage of the next step ("first same as last", FSAL) and a step costs six evaluations:
//!
//! ```text
//!   k_i = f(t + c_i h, y + h Σ_{j<i} a_ij k_j),   i = 1..7
//!   y₁  = y + h Σ b_i k_i          (order 5; b = the last row of a, b₇ = 0)
//!   ŷ₁  = y + h Σ b̂_i k_i          (order 4, only its difference is used)
//!   err = y₁ − ŷ₁ = h Σ e_i k_i,   e = b − b̂
//! ```
//!
//! The constants are `f64` and exact to the last bit of the rationals; the integrators convert
//! them to the scalar type once, in [`Coefficients::new`].

use nalgebra::RealField;

/// Nodes `c_i` (`c₁ = 0`, `c₆ = c₇ = 1`).
pub const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];

/// The strictly lower-triangular coupling coefficients `a_ij`, row `i` (stage `i + 1`).
pub const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];

/// Weights `b_i` of the 5th-order solution (propagated: local extrapolation).
pub const B: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];

/// Weights `b̂_i` of the embedded 4th-order solution.
pub const B_HAT: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// Error weights `e_i = b_i − b̂_i`, as written in `dopri5.f` (E1..E7).
pub const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// Shampine's coefficients `d_i` of the 4th-order continuous extension (`dopri5.f` D1..D7);
/// see [`DenseStep`](super::DenseStep) for the interpolant they define.
pub const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// The classic 4-stage Runge–Kutta method ("RK4"): nodes, couplings on the diagonal below the
/// main one, and weights.
pub mod rk4 {
    /// Nodes `c_i`.
    pub const C: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
    /// Weights `b_i`.
    pub const B: [f64; 4] = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];
}

/// The Dormand–Prince coefficients converted to the scalar type `T` (once per integrator).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients<T> {
    /// See [`C`].
    pub c: [T; 7],
    /// See [`A`].
    pub a: [[T; 6]; 7],
    /// See [`E`].
    pub e: [T; 7],
    /// See [`D`].
    pub d: [T; 7],
}

impl<T: RealField + Copy> Coefficients<T> {
    /// Converts the `f64` constants to `T` (rounding to nearest for `f32`).
    pub fn new() -> Self {
        let cv = |x: f64| -> T { nalgebra::convert(x) };
        Self {
            c: C.map(cv),
            a: A.map(|row| row.map(cv)),
            e: E.map(cv),
            d: D.map(cv),
        }
    }
}

impl<T: RealField + Copy> Default for Coefficients<T> {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 4e-16 * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn rows_sum_to_nodes() {
        for i in 0..7 {
            assert!(close(A[i].iter().sum(), C[i]), "row {i}");
        }
    }

    #[test]
    fn fsal_row_is_the_fifth_order_weights() {
        for j in 0..6 {
            assert_eq!(A[6][j], B[j]);
        }
    }

    #[test]
    fn error_weights_are_b_minus_b_hat() {
        for i in 0..7 {
            assert!(close(E[i], B[i] - B_HAT[i]), "e{i}");
        }
    }

    /// The order conditions up to order 5 for `b` and order 4 for `b̂` (Butcher's trees).
    #[test]
    fn order_conditions() {
        let ac = |v: [f64; 7]| -> [f64; 7] {
            let mut out = [0.0; 7];
            for i in 0..7 {
                out[i] = (0..6).map(|j| A[i][j] * v[j]).sum();
            }
            out
        };
        let dot = |w: &[f64; 7], v: [f64; 7]| -> f64 { (0..7).map(|i| w[i] * v[i]).sum() };
        let pow = |k: i32| C.map(|c| c.powi(k));
        let mul = |u: [f64; 7], v: [f64; 7]| -> [f64; 7] {
            let mut out = [0.0; 7];
            for i in 0..7 {
                out[i] = u[i] * v[i];
            }
            out
        };
        // (tree value Φ(w), 1/γ) for the 17 trees of order ≤ 5.
        let conds = |w: &[f64; 7]| -> [(f64, f64, u32); 17] {
            let c1 = pow(1);
            let c2 = pow(2);
            let c3 = pow(3);
            let ac1 = ac(c1);
            let ac2 = ac(c2);
            [
                (dot(w, pow(0)), 1.0, 1),
                (dot(w, c1), 1.0 / 2.0, 2),
                (dot(w, c2), 1.0 / 3.0, 3),
                (dot(w, ac1), 1.0 / 6.0, 3),
                (dot(w, c3), 1.0 / 4.0, 4),
                (dot(w, mul(c1, ac1)), 1.0 / 8.0, 4),
                (dot(w, ac2), 1.0 / 12.0, 4),
                (dot(w, ac(ac1)), 1.0 / 24.0, 4),
                (dot(w, pow(4)), 1.0 / 5.0, 5),
                (dot(w, mul(c2, ac1)), 1.0 / 10.0, 5),
                (dot(w, mul(ac1, ac1)), 1.0 / 20.0, 5),
                (dot(w, mul(c1, ac2)), 1.0 / 15.0, 5),
                (dot(w, ac(c3)), 1.0 / 20.0, 5),
                (dot(w, mul(c1, ac(ac1))), 1.0 / 30.0, 5),
                (dot(w, ac(mul(c1, ac1))), 1.0 / 40.0, 5),
                (dot(w, ac(ac2)), 1.0 / 60.0, 5),
                (dot(w, ac(ac(ac1))), 1.0 / 120.0, 5),
            ]
        };
        for (k, (phi, g, order)) in conds(&B).into_iter().enumerate() {
            assert!(
                (phi - g).abs() < 1e-14,
                "b, tree {k} (order {order}): {phi} vs {g}"
            );
        }
        for (k, (phi, g, order)) in conds(&B_HAT).into_iter().enumerate() {
            if order <= 4 {
                assert!((phi - g).abs() < 1e-14, "b̂, tree {k}: {phi} vs {g}");
            }
        }
        // b̂ is exactly of order 4: some order-5 condition must fail.
        assert!(conds(&B_HAT)
            .iter()
            .any(|&(phi, g, o)| o == 5 && (phi - g).abs() > 1e-6));
    }

    #[test]
    fn f32_conversion_rounds() {
        let c32 = Coefficients::<f32>::new();
        assert_eq!(c32.a[4][1], (-25360.0f64 / 2187.0) as f32);
    }
}
