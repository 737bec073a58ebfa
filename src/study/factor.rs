//! A study's factors: a scenario key and how its values are chosen — a distribution sampled
//! through its quantile function, or a list of values.

/// A factor: a scenario key and how its values are chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct Factor {
    /// The scenario key, exactly as written (the column's name).
    pub key: String,
    pub dist: Dist,
    /// The line of the study file where it is given.
    pub line: Option<usize>,
}

/// How a factor's values are chosen.
#[derive(Debug, Clone, PartialEq)]
pub enum Dist {
    /// Uniform on `[low, high]`.
    Uniform { low: f64, high: f64 },
    /// `exp` of a uniform on `[ln low, ln high]`, `0 < low`.
    LogUniform { low: f64, high: f64 },
    /// Normal, truncated to `[min, max]` (either may be infinite).
    Normal {
        mean: f64,
        sd: f64,
        min: f64,
        max: f64,
    },
    /// These values.
    Values(Vec<f64>),
    /// `count` evenly spaced values from `start` to `stop`, both included.
    Linspace { start: f64, stop: f64, count: u64 },
}

impl Dist {
    /// For a list of values (`values`, `linspace`): how many.
    pub fn levels(&self) -> Option<u64> {
        match self {
            Dist::Values(v) => Some(v.len() as u64),
            Dist::Linspace { count, .. } => Some(*count),
            _ => None,
        }
    }

    /// Level `k` of a list of values.
    pub fn level(&self, k: u64) -> f64 {
        match self {
            Dist::Values(v) => v[k as usize],
            Dist::Linspace { start, stop, count } => {
                if *count <= 1 {
                    *start
                } else if k + 1 == *count {
                    *stop
                } else {
                    start + (stop - start) * k as f64 / (count - 1) as f64
                }
            }
            _ => unreachable!("level() is only called for lists of values"),
        }
    }

    /// The value at probability `u ∈ (0, 1)`: the quantile function (for a list of values,
    /// level ⌊u n⌋, each level equally likely).
    pub fn quantile(&self, u: f64) -> f64 {
        match *self {
            Dist::Uniform { low, high } => low + (high - low) * u,
            Dist::LogUniform { low, high } => (low.ln() + (high.ln() - low.ln()) * u).exp(),
            Dist::Normal { mean, sd, min, max } => {
                if sd == 0.0 {
                    return mean.clamp(min, max);
                }
                let (a, b) = (phi((min - mean) / sd), phi((max - mean) / sd));
                let p = a + (b - a) * u;
                (mean + sd * phi_inverse(p)).clamp(min, max)
            }
            Dist::Values(_) | Dist::Linspace { .. } => {
                let n = self.levels().expect("a list of values has levels");
                self.level(((u * n as f64) as u64).min(n - 1))
            }
        }
    }
}

/// The standard normal distribution function Φ.
pub fn phi(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

/// Φ⁻¹ (Acklam's rational approximation, relative error 1.15e-9, then one Halley step on
/// `Φ(x) − p` with libm's erfc, which brings it to about machine precision).
pub fn phi_inverse(p: f64) -> f64 {
    if p <= 0.0 {
        return f64::NEG_INFINITY;
    }
    if p >= 1.0 {
        return f64::INFINITY;
    }
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383_577_518_672_69e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let x = if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    };
    let e = phi(x) - p;
    let u = e * (2.0 * std::f64::consts::PI).sqrt() * (x * x / 2.0).exp();
    x - u / (1.0 + x * u / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_inverse_inverts_phi() {
        for &p in &[
            1e-12, 1e-6, 0.01, 0.02425, 0.1, 0.3, 0.5, 0.7, 0.975, 0.999_999,
        ] {
            let x = phi_inverse(p);
            assert!((phi(x) - p).abs() <= 1e-14 * p.max(1e-3), "{p}: {x}");
        }
        assert!((phi_inverse(0.975) - 1.959_963_984_540_054).abs() < 1e-12);
    }

    #[test]
    fn quantiles_cover_their_ranges() {
        let u = Dist::Uniform {
            low: 5.0,
            high: 15.0,
        };
        assert_eq!(u.quantile(0.5), 10.0);
        let l = Dist::LogUniform {
            low: 0.5,
            high: 5.0,
        };
        assert!((l.quantile(0.5) - (2.5f64).sqrt()).abs() < 1e-12);
        let n = Dist::Normal {
            mean: 8.3,
            sd: 1.0,
            min: 8.0,
            max: f64::INFINITY,
        };
        for k in 1..100 {
            assert!(n.quantile(k as f64 / 100.0) >= 8.0);
        }
        let n = Dist::Normal {
            mean: 0.0,
            sd: 2.0,
            min: f64::NEG_INFINITY,
            max: f64::INFINITY,
        };
        assert!((n.quantile(0.975) - 2.0 * 1.959_963_984_540_054).abs() < 1e-11);
        let s = Dist::Linspace {
            start: 3.0,
            stop: 9.0,
            count: 4,
        };
        let levels: Vec<f64> = (0..4).map(|k| s.level(k)).collect();
        assert_eq!(levels, [3.0, 5.0, 7.0, 9.0]);
        assert_eq!(s.quantile(0.999), 9.0);
        assert_eq!(Dist::Values(vec![0.0, 5.0]).quantile(0.2), 0.0);
    }
}
