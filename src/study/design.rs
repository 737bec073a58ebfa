//! Designs: which factor values run `i` uses, computed from `i` alone (no design is ever
//! materialised, so a 10⁹-point grid costs nothing until it runs, and shards and resumed
//! studies agree on every run).
//!
//! Run `i` is replicate `i mod R` of design point `⌊i / R⌋`. The designs:
//! - `grid`: every combination of the `values`/`linspace` factors (the last varying fastest);
//!   factors with a distribution are drawn afresh for every run, replicates included.
//! - `random`: independent draws of every factor.
//! - `lhs`: Latin hypercube — the `runs` points put exactly one sample in each of the `runs`
//!   equal-probability strata of every factor (a keyed permutation of strata per factor,
//!   uniform jitter inside the stratum).
//! - `sobol`: scrambled Sobol points (see `sobol`).
//!
//! For `random`, `lhs` and `sobol`, each replicate is an independent randomisation of the
//! design (fresh permutations, jitter, scramble), so replicates estimate the design's spread.
//! A list of values in a sampled design takes level ⌊u n⌋.

use super::factor::{Dist, Factor};
use super::rng::{hash, unit, Permutation};
use super::sobol::Sobol;

/// The most runs a study may have.
pub const MAX_RUNS: u64 = 1_000_000_000;

/// The kind of design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    Grid,
    Lhs,
    Sobol,
    Random,
}

/// A design over some factors.
#[derive(Debug, Clone)]
pub struct Design {
    pub kind: Kind,
    dists: Vec<Dist>,
    /// Design points (before replicates).
    pub points: u64,
    pub replicates: u64,
    pub seed: u64,
    /// The Sobol scramble of replicate 0 (the others are made when needed).
    sobol0: Option<Sobol>,
}

/// Stream tags, so that different uses of the seed never share draws.
const RANDOM: u64 = 1;
const LHS_PERMUTATION: u64 = 2;
const LHS_JITTER: u64 = 3;
const SOBOL: u64 = 4;

impl Design {
    /// `points`: the number of design points of a sampled design (`runs`); the grid's is the
    /// product of its lists' lengths. Errors say what is wrong in words; the caller adds where.
    pub fn new(
        kind: Kind,
        factors: &[Factor],
        points: Option<u64>,
        replicates: u64,
        seed: u64,
    ) -> Result<Design, String> {
        if replicates == 0 {
            return Err("`replicates` must be at least 1".into());
        }
        let points = match kind {
            Kind::Grid => {
                if points.is_some() {
                    return Err(
                        "a grid's runs are every combination of its `values`/`linspace` \
                                factors: leave `runs` out (or choose design = \"lhs\", \"sobol\" \
                                or \"random\")"
                            .into(),
                    );
                }
                factors
                    .iter()
                    .filter_map(|f| f.dist.levels())
                    .try_fold(1u64, |n, k| n.checked_mul(k).filter(|&n| n <= MAX_RUNS))
                    .ok_or_else(|| format!("the grid has more than {MAX_RUNS} points"))?
            }
            _ => match points {
                None => return Err("`runs` is needed for lhs, sobol and random designs".into()),
                Some(0) => return Err("`runs` must be at least 1".into()),
                Some(n) if n > MAX_RUNS => {
                    return Err(format!("`runs` = {n} is more than {MAX_RUNS}"))
                }
                Some(n) => n,
            },
        };
        match points.checked_mul(replicates) {
            Some(n) if n <= MAX_RUNS => {}
            _ => {
                return Err(format!(
                    "{points} points × {replicates} replicates is more than {MAX_RUNS} runs"
                ))
            }
        }
        if kind == Kind::Sobol && factors.len() > super::sobol::MAX_DIMS {
            return Err(format!(
                "a Sobol design takes at most {} factors",
                super::sobol::MAX_DIMS
            ));
        }
        let sobol0 =
            (kind == Kind::Sobol).then(|| Sobol::new(factors.len(), Some(hash(&[seed, SOBOL, 0]))));
        Ok(Design {
            kind,
            dists: factors.iter().map(|f| f.dist.clone()).collect(),
            points,
            replicates,
            seed,
            sobol0,
        })
    }

    /// The number of runs.
    pub fn runs(&self) -> u64 {
        self.points * self.replicates
    }

    /// The factor values of run `run` (`< runs()`), in factor order.
    pub fn values(&self, run: u64) -> Vec<f64> {
        let (point, rep) = (run / self.replicates, run % self.replicates);
        let seed = self.seed;
        match self.kind {
            Kind::Grid => {
                let mut rest = point;
                let mut values = vec![0.0; self.dists.len()];
                for (f, d) in self.dists.iter().enumerate().rev() {
                    values[f] = match d.levels() {
                        Some(n) => {
                            let k = rest % n;
                            rest /= n;
                            d.level(k)
                        }
                        None => d.quantile(unit(hash(&[seed, RANDOM, run, f as u64]))),
                    };
                }
                values
            }
            Kind::Random => self
                .dists
                .iter()
                .enumerate()
                .map(|(f, d)| d.quantile(unit(hash(&[seed, RANDOM, rep, point, f as u64]))))
                .collect(),
            Kind::Lhs => self
                .dists
                .iter()
                .enumerate()
                .map(|(f, d)| {
                    let key = hash(&[seed, LHS_PERMUTATION, rep, f as u64]);
                    let stratum = Permutation::new(self.points, key).apply(point);
                    let jitter = unit(hash(&[seed, LHS_JITTER, rep, point, f as u64]));
                    d.quantile((stratum as f64 + jitter) / self.points as f64)
                })
                .collect(),
            Kind::Sobol => {
                let other;
                let sobol = if rep == 0 {
                    self.sobol0
                        .as_ref()
                        .expect("a Sobol design has its scramble")
                } else {
                    other = Sobol::new(self.dists.len(), Some(hash(&[seed, SOBOL, rep])));
                    &other
                };
                self.dists
                    .iter()
                    .enumerate()
                    .map(|(f, d)| d.quantile(sobol.coordinate(point, f)))
                    .collect()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn factor(key: &str, dist: Dist) -> Factor {
        Factor {
            key: key.into(),
            dist,
            line: None,
        }
    }

    #[test]
    fn grids_enumerate_every_combination_with_the_last_fastest() {
        let f = [
            factor("a", Dist::Values(vec![1.0, 2.0])),
            factor(
                "b",
                Dist::Linspace {
                    start: 10.0,
                    stop: 30.0,
                    count: 3,
                },
            ),
        ];
        let d = Design::new(Kind::Grid, &f, None, 1, 0).unwrap();
        assert_eq!(d.runs(), 6);
        assert_eq!(d.values(0), [1.0, 10.0]);
        assert_eq!(d.values(1), [1.0, 20.0]);
        assert_eq!(d.values(5), [2.0, 30.0]);
    }

    #[test]
    fn a_huge_grid_is_refused_without_allocating_it() {
        let f: Vec<Factor> = (0..10)
            .map(|i| {
                factor(
                    &format!("k{i}"),
                    Dist::Linspace {
                        start: 0.0,
                        stop: 1.0,
                        count: 10,
                    },
                )
            })
            .collect();
        let e = Design::new(Kind::Grid, &f, None, 1, 0).unwrap_err();
        assert!(e.contains("more than"), "{e}");
        let d = Design::new(Kind::Grid, &f[..9], None, 1, 0).unwrap();
        assert_eq!(d.runs(), 1_000_000_000);
        assert_eq!(d.values(999_999_999), [1.0; 9]);
        assert!(
            Design::new(Kind::Grid, &f[..9], None, 2, 0).is_err(),
            "replicates count"
        );
    }

    #[test]
    fn lhs_puts_one_sample_in_every_stratum() {
        let f = [
            factor(
                "a",
                Dist::Uniform {
                    low: 0.0,
                    high: 1.0,
                },
            ),
            factor(
                "b",
                Dist::Uniform {
                    low: -2.0,
                    high: 2.0,
                },
            ),
        ];
        let n = 97;
        let d = Design::new(Kind::Lhs, &f, Some(n), 2, 7).unwrap();
        for rep in 0..2 {
            let mut seen = vec![[false; 2]; n as usize];
            for p in 0..n {
                let v = d.values(p * 2 + rep);
                for (j, x) in [v[0], (v[1] + 2.0) / 4.0].into_iter().enumerate() {
                    let k = (x * n as f64) as usize;
                    assert!(
                        !seen[k][j],
                        "replicate {rep}, factor {j}, stratum {k} twice"
                    );
                    seen[k][j] = true;
                }
            }
        }
        assert_ne!(
            d.values(0),
            d.values(1),
            "replicates are fresh randomisations"
        );
    }

    #[test]
    fn the_same_seed_gives_the_same_values_and_another_seed_others() {
        let f = [factor(
            "a",
            Dist::Normal {
                mean: 8.3,
                sd: 1.0,
                min: 0.0,
                max: f64::INFINITY,
            },
        )];
        for kind in [Kind::Random, Kind::Lhs, Kind::Sobol] {
            let a = Design::new(kind, &f, Some(64), 1, 1).unwrap();
            let b = Design::new(kind, &f, Some(64), 1, 1).unwrap();
            let c = Design::new(kind, &f, Some(64), 1, 2).unwrap();
            assert_eq!(a.values(17), b.values(17));
            assert_ne!(a.values(17), c.values(17));
            // Summary statistics of the normal factor.
            let x: Vec<f64> = (0..64).map(|i| a.values(i)[0]).collect();
            let mean = x.iter().sum::<f64>() / 64.0;
            assert!((mean - 8.3).abs() < 0.5, "{kind:?}: {mean}");
        }
    }

    #[test]
    fn bad_designs_are_refused() {
        let f = [factor(
            "a",
            Dist::Uniform {
                low: 0.0,
                high: 1.0,
            },
        )];
        assert!(Design::new(Kind::Lhs, &f, Some(0), 1, 0).is_err());
        assert!(Design::new(Kind::Lhs, &f, None, 1, 0).is_err());
        assert!(Design::new(Kind::Lhs, &f, Some(MAX_RUNS + 1), 1, 0).is_err());
        assert!(Design::new(Kind::Grid, &f, Some(3), 1, 0).is_err());
        assert!(Design::new(Kind::Lhs, &f, Some(3), 0, 0).is_err());
    }
}
