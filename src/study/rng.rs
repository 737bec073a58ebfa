//! Counter-based pseudo-randomness: every draw is a hash of (seed, stream, indices), so the
//! values of run `i` are computable from `i` alone — the same on every machine and for every
//! shard count — and nothing is drawn in sequence.

/// SplitMix64's finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A hash of a sequence of words (each word mixed into the running state).
pub fn hash(words: &[u64]) -> u64 {
    words
        .iter()
        .fold(0x5745_4544_5354_5544, |h, &w| mix(h ^ mix(w)))
}

/// A number in the open interval (0, 1) from 53 bits of `h`.
pub fn unit(h: u64) -> f64 {
    ((h >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

/// A keyed pseudo-random permutation of `0..n`: a four-round Feistel network on the smallest
/// even number of bits covering `n`, cycle-walked back into range (fewer than four steps on
/// average, since the domain is less than 4n).
#[derive(Debug, Clone, Copy)]
pub struct Permutation {
    n: u64,
    half_bits: u32,
    key: u64,
}

impl Permutation {
    pub fn new(n: u64, key: u64) -> Permutation {
        let bits = 64 - n.saturating_sub(1).leading_zeros();
        Permutation {
            n,
            half_bits: bits.div_ceil(2).max(1),
            key,
        }
    }

    /// The image of `i < n`.
    pub fn apply(&self, mut i: u64) -> u64 {
        debug_assert!(i < self.n);
        loop {
            i = self.feistel(i);
            if i < self.n {
                return i;
            }
        }
    }

    fn feistel(&self, x: u64) -> u64 {
        let mask = (1u64 << self.half_bits) - 1;
        let (mut left, mut right) = (x >> self.half_bits, x & mask);
        for round in 0..4 {
            let f = hash(&[self.key, round, right]) & mask;
            (left, right) = (right, left ^ f);
        }
        (left << self.half_bits) | right
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutations_are_bijections() {
        for n in [1u64, 2, 3, 5, 16, 17, 1000] {
            let p = Permutation::new(n, 42);
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let j = p.apply(i) as usize;
                assert!(!seen[j], "n = {n}: {j} twice");
                seen[j] = true;
            }
        }
        // Different keys, different orders.
        let (a, b) = (Permutation::new(1000, 1), Permutation::new(1000, 2));
        assert!((0..1000).any(|i| a.apply(i) != b.apply(i)));
    }

    #[test]
    fn units_are_inside_and_uniform() {
        let n = 100_000;
        let mut bins = [0u32; 10];
        for i in 0..n {
            let u = unit(hash(&[7, i]));
            assert!(u > 0.0 && u < 1.0);
            bins[(u * 10.0) as usize] += 1;
        }
        // χ² with 9 degrees of freedom; 27.9 is its 0.999 quantile.
        let e = n as f64 / 10.0;
        let chi2: f64 = bins.iter().map(|&b| (b as f64 - e).powi(2) / e).sum();
        assert!(chi2 < 27.9, "{chi2} {bins:?}");
    }
}
