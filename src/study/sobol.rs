//! Scrambled Sobol points: Joe–Kuo direction numbers (new-joe-kuo-6.21201, see
//! `sobol_table.py`), randomised by a **linear matrix scramble plus a digital shift**
//! (Matoušek 1998; what `scipy.stats.qmc.Sobol(scramble=True)` does): each dimension's
//! direction numbers are multiplied by a random lower-triangular binary matrix with unit
//! diagonal, then every point is XORed with a random shift. The scrambled points are still a
//! (t, m, s)-net, and each coordinate is uniform on (0, 1). Point `i` is computed directly
//! from the Gray code of `i` (no sequence state), so shards need no coordination.

use super::rng::{hash, mix};
use super::sobol_table as table;

/// Bits of each coordinate: 2³² points before the sequence repeats (studies stop at 10⁹).
const BITS: usize = 32;

/// The largest dimension (number of factors) supported.
pub const MAX_DIMS: usize = table::DIMS;

/// The unscrambled direction numbers `v_j = m_j 2^(32-j)` of dimension `d`.
fn directions(d: usize) -> [u32; BITS] {
    let mut v = [0u32; BITS];
    if d == 0 {
        for (j, vj) in v.iter_mut().enumerate() {
            *vj = 1 << (BITS - 1 - j);
        }
        return v;
    }
    let poly = table::POLY[d];
    let s = (32 - poly.leading_zeros() - 1) as usize;
    for (j, vj) in v.iter_mut().enumerate().take(s) {
        *vj = table::M_INIT[d][j] << (BITS - 1 - j);
    }
    for j in s..BITS {
        // v_j = a_1 v_{j-1} ⊕ … ⊕ a_{s-1} v_{j-s+1} ⊕ v_{j-s} ⊕ (v_{j-s} >> s), with a_k the
        // coefficient of x^(s-k) of the polynomial.
        let mut x = v[j - s] ^ (v[j - s] >> s);
        for k in 1..s {
            if (poly >> (s - k)) & 1 == 1 {
                x ^= v[j - k];
            }
        }
        v[j] = x;
    }
    v
}

/// The scrambled direction numbers and shift of a set of dimensions.
#[derive(Debug, Clone)]
pub struct Sobol {
    v: Vec<[u32; BITS]>,
    shift: Vec<u32>,
}

impl Sobol {
    /// `dims` dimensions (at most [`MAX_DIMS`]); `key` picks the scramble (`None`: unscrambled).
    pub fn new(dims: usize, key: Option<u64>) -> Sobol {
        assert!(
            dims <= MAX_DIMS,
            "the caller checks the number of Sobol dimensions"
        );
        let mut v: Vec<[u32; BITS]> = (0..dims).map(directions).collect();
        let mut shift = vec![0u32; dims];
        if let Some(key) = key {
            for (d, vd) in v.iter_mut().enumerate() {
                // Row k (output digit k, most significant first) of the lower-triangular
                // matrix: 1 on the diagonal, random bits for the more significant digits.
                let rows: [u32; BITS] = std::array::from_fn(|k| {
                    let diagonal = 1u32 << (BITS - 1 - k);
                    let above = !(((1u64 << (BITS - k)) - 1) as u32);
                    diagonal | (mix(hash(&[key, d as u64, k as u64])) as u32 & above)
                });
                for vj in vd.iter_mut() {
                    let x = *vj;
                    *vj = rows.iter().enumerate().fold(0u32, |acc, (k, row)| {
                        acc | (((row & x).count_ones() & 1) << (BITS - 1 - k))
                    });
                }
                shift[d] = hash(&[key, d as u64, u64::MAX]) as u32;
            }
        }
        Sobol { v, shift }
    }

    /// Coordinate `d` of point `i` (`i < 2³²`), in the open interval (0, 1).
    pub fn coordinate(&self, i: u64, d: usize) -> f64 {
        let gray = i ^ (i >> 1);
        let mut x = self.shift[d];
        for (j, vj) in self.v[d].iter().enumerate() {
            if (gray >> j) & 1 == 1 {
                x ^= vj;
            }
        }
        (x as f64 + 0.5) / (1u64 << BITS) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unscrambled_points_are_scipys() {
        let s = Sobol::new(8, None);
        for (i, point) in table::FIRST_POINTS.iter().enumerate() {
            for (d, &x) in point.iter().enumerate() {
                // Ours are centred in their 2⁻³² cell.
                let ours = s.coordinate(i as u64, d) - 0.5 / (1u64 << BITS) as f64;
                assert_eq!(ours, x, "point {i}, dimension {d}");
            }
        }
    }

    #[test]
    fn scrambled_points_stratify_every_dimension() {
        // A scrambled Sobol net of 2^m points has exactly one point in each of the 2^m
        // intervals [k/2^m, (k+1)/2^m) of every coordinate, and two-dimensional projections
        // are balanced on 2^(m/2) × 2^(m/2) boxes for the first dimensions (t = 0 there).
        let m = 10;
        let n = 1u64 << m;
        let s = Sobol::new(20, Some(7));
        for d in 0..20 {
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let k = (s.coordinate(i, d) * n as f64) as usize;
                assert!(!seen[k], "dimension {d}: interval {k} twice");
                seen[k] = true;
            }
        }
        let mut boxes = vec![0u32; 1 << m];
        for i in 0..n {
            let a = (s.coordinate(i, 0) * 32.0) as usize;
            let b = (s.coordinate(i, 1) * 32.0) as usize;
            boxes[a * 32 + b] += 1;
        }
        assert!(
            boxes.iter().all(|&c| c == 1),
            "dimensions 0 and 1 form a (0, 10, 2)-net"
        );
        // Different keys scramble differently.
        let t = Sobol::new(20, Some(8));
        assert!((0..n).any(|i| s.coordinate(i, 3) != t.coordinate(i, 3)));
    }

    #[test]
    fn scrambled_means_are_near_one_half() {
        let s = Sobol::new(10, Some(1));
        for d in 0..10 {
            let mean = (0..4096).map(|i| s.coordinate(i, d)).sum::<f64>() / 4096.0;
            assert!((mean - 0.5).abs() < 1e-3, "dimension {d}: {mean}");
        }
    }
}
