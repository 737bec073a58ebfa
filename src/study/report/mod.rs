//! `study report`: what users would otherwise write in a notebook — the share of runs per
//! finish reason, a sensitivity ranking of the factors for each metric, and plots of each
//! metric against each factor (with a trend) and, for a two-factor grid, a heatmap.
//!
//! The sensitivity measure is the **standardised regression coefficient** (SRC): the
//! least-squares fit `y = b₀ + Σ bⱼ xⱼ` over the runs that did not fail, scaled to
//! `SRCⱼ = bⱼ sd(xⱼ) / sd(y)`. With nearly independent factors (every design here) `SRCⱼ²`
//! is the share of the variance of `y` that factor `j` explains linearly, and `R²` says how
//! much of the variance a linear model explains at all (a low `R²` means the ranking is of a
//! non-linear response and only indicative). Everything is accumulated in one pass over
//! `results.csv` (sums of products), so a report of 10⁷ runs needs no more memory than one
//! of 10³; the plots use at most [`PLOT_POINTS`] runs, evenly spread over the run index.

mod plots;

use super::store::Meta;
use crate::output::row::Kind;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use tumbleweed_runtime::nalgebra::{DMatrix, DVector};

/// The most runs drawn in a scatter plot.
pub const PLOT_POINTS: usize = 20_000;

/// The metrics plotted and ranked when none are asked for (those the study has).
pub const DEFAULT_METRICS: [&str; 4] = [
    "harvested_energy",
    "distance",
    "min_normal_force",
    "max_abs_roll_deg",
];

/// One factor's sensitivity for one metric.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Sensitivity {
    pub factor: String,
    /// Standardised regression coefficient.
    pub src: f64,
}

/// The ranking for one metric.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct MetricRanking {
    pub metric: String,
    /// Runs the fit used (finite metric, run not failed).
    pub runs: u64,
    pub mean: f64,
    pub sd: f64,
    pub min: f64,
    pub max: f64,
    /// Of the linear fit on all factors.
    pub r_squared: f64,
    /// By |SRC|, largest first.
    pub ranking: Vec<Sensitivity>,
}

/// `report.json`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Report {
    pub study: String,
    pub runs: u64,
    /// Runs per finish reason, and their share.
    pub finish: BTreeMap<String, (u64, f64)>,
    pub method: &'static str,
    pub sensitivity: Vec<MetricRanking>,
    pub plots: Vec<PathBuf>,
    /// The report as printed.
    #[serde(skip)]
    pub text: String,
}

/// Streaming sums for the least-squares fit of one metric on the factors.
struct Fit {
    n: u64,
    /// `[1, x…, y]` cross products.
    xtx: DMatrix<f64>,
    min: f64,
    max: f64,
}

impl Fit {
    fn new(p: usize) -> Fit {
        Fit {
            n: 0,
            xtx: DMatrix::zeros(p + 2, p + 2),
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }

    fn add(&mut self, x: &[f64], y: f64) {
        let mut v = Vec::with_capacity(x.len() + 2);
        v.push(1.0);
        v.extend_from_slice(x);
        v.push(y);
        let v = DVector::from_vec(v);
        self.xtx += &v * v.transpose();
        self.n += 1;
        self.min = self.min.min(y);
        self.max = self.max.max(y);
    }

    /// (mean, sd of y, R², SRC per factor).
    fn solve(&self, p: usize) -> (f64, f64, f64, Vec<f64>) {
        let n = self.n as f64;
        let m = &self.xtx;
        let mean = |i: usize| m[(0, i)] / n;
        let var = |i: usize| (m[(i, i)] / n - mean(i).powi(2)).max(0.0);
        let (my, vy) = (mean(p + 1), var(p + 1));
        // Centred normal equations: Cov(x) b = Cov(x, y).
        let cov = DMatrix::from_fn(p, p, |i, j| {
            m[(i + 1, j + 1)] / n - mean(i + 1) * mean(j + 1)
        });
        let cxy = DVector::from_fn(p, |i, _| m[(i + 1, p + 1)] / n - mean(i + 1) * my);
        // Factors that do not vary drop out (their coefficient is 0).
        let keep: Vec<usize> = (0..p).filter(|&i| cov[(i, i)] > 1e-300).collect();
        let mut src = vec![0.0; p];
        let mut r2 = f64::NAN;
        if vy > 0.0 && !keep.is_empty() && self.n as usize > keep.len() + 1 {
            let c = DMatrix::from_fn(keep.len(), keep.len(), |i, j| cov[(keep[i], keep[j])]);
            let d = DVector::from_fn(keep.len(), |i, _| cxy[keep[i]]);
            if let Some(b) = c.clone().lu().solve(&d) {
                for (k, &i) in keep.iter().enumerate() {
                    src[i] = b[k] * cov[(i, i)].sqrt() / vy.sqrt();
                }
                r2 = (b.dot(&d) / vy).clamp(0.0, 1.0);
            }
        }
        (my, vy.sqrt(), r2, src)
    }
}

/// Reads `DIR/results.csv` and writes `DIR/report.json` and the plots in `DIR/report/`.
pub fn write(dir: &Path, asked: &[String]) -> Result<Report, String> {
    let meta = Meta::read(dir)?;
    let kinds = meta.kinds();
    let factors: Vec<String> = meta.columns[1..1 + meta.factors].to_vec();
    let metric_names: Vec<String> = if asked.is_empty() {
        DEFAULT_METRICS
            .iter()
            .filter(|m| meta.columns.iter().any(|c| c == *m))
            .map(|m| m.to_string())
            .collect()
    } else {
        asked.to_vec()
    };
    let mut metric_cols = Vec::new();
    for m in &metric_names {
        match meta.columns.iter().position(|c| c == m) {
            Some(i) if kinds[i] != Kind::Text && i > meta.factors => metric_cols.push(i),
            _ => {
                return Err(format!(
                    "`{m}` is not a numeric result column of this study (columns: {})",
                    meta.columns[1 + meta.factors..].join(", ")
                ))
            }
        }
    }
    let finish_col = meta.columns.iter().position(|c| c == "finish");
    let path = dir.join("results.csv");
    let stride = (meta.runs as usize).div_ceil(PLOT_POINTS).max(1);

    let p = factors.len();
    let mut fits: Vec<Fit> = metric_cols.iter().map(|_| Fit::new(p)).collect();
    let mut finish: BTreeMap<String, u64> = BTreeMap::new();
    let mut points = plots::Points::new(p, metric_cols.len());
    let mut reader =
        csv::Reader::from_path(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut runs = 0u64;
    for (row_index, record) in reader.records().enumerate() {
        let record = record.map_err(|e| format!("{}: {e}", path.display()))?;
        runs += 1;
        let reason = finish_col.map_or("", |i| &record[i]).to_owned();
        let failed = matches!(reason.as_str(), "failed" | "lost_contact" | "error");
        *finish.entry(reason.clone()).or_default() += 1;
        let x: Vec<f64> = (1..=p)
            .map(|i| record[i].parse().unwrap_or(f64::NAN))
            .collect();
        let ys: Vec<f64> = metric_cols
            .iter()
            .map(|&i| record[i].parse().unwrap_or(f64::NAN))
            .collect();
        if row_index % stride == 0 {
            points.push(&x, &ys, failed);
        }
        if failed || x.iter().any(|v| !v.is_finite()) {
            continue;
        }
        for (fit, &y) in fits.iter_mut().zip(&ys) {
            if y.is_finite() {
                fit.add(&x, y);
            }
        }
    }

    let mut sensitivity = Vec::new();
    for (fit, name) in fits.iter().zip(&metric_names) {
        let (mean, sd, r_squared, src) = if fit.n > 0 {
            fit.solve(p)
        } else {
            (f64::NAN, f64::NAN, f64::NAN, vec![f64::NAN; p])
        };
        let mut ranking: Vec<Sensitivity> = factors
            .iter()
            .zip(src)
            .map(|(f, s)| Sensitivity {
                factor: f.clone(),
                src: s,
            })
            .collect();
        ranking.sort_by(|a, b| b.src.abs().total_cmp(&a.src.abs()));
        sensitivity.push(MetricRanking {
            metric: name.clone(),
            runs: fit.n,
            mean,
            sd,
            min: fit.min,
            max: fit.max,
            r_squared,
            ranking,
        });
    }
    let finish: BTreeMap<String, (u64, f64)> = finish
        .into_iter()
        .map(|(k, n)| (k, (n, n as f64 / runs.max(1) as f64)))
        .collect();

    let plot_dir = dir.join("report");
    let plots = plots::write(&plot_dir, &meta, &factors, &metric_names, &points)
        .map_err(|e| format!("cannot write the plots in {}: {e}", plot_dir.display()))?;

    let mut report = Report {
        study: meta.name.clone(),
        runs,
        finish,
        method:
            "standardised regression coefficients (least squares over the runs that did not fail)",
        sensitivity,
        plots,
        text: String::new(),
    };
    report.text = text(&report);
    let json = serde_json::to_string_pretty(&report).expect("the report serialises");
    let json_path = dir.join("report.json");
    crate::output::write_atomic(&json_path, |f| f.write_all((json + "\n").as_bytes()))
        .map_err(|e| e.to_string())?;
    Ok(report)
}

/// The report as printed.
fn text(r: &Report) -> String {
    let mut s = format!("study {}: {} runs\n", r.study, r.runs);
    s.push_str("finish:");
    for (k, (n, share)) in &r.finish {
        s.push_str(&format!("  {k} {n} ({:.1} %)", share * 100.0));
    }
    s.push('\n');
    s.push_str("sensitivity (standardised regression coefficients, |SRC| largest first):\n");
    for m in &r.sensitivity {
        s.push_str(&format!(
            "  {} (mean {:.4}, sd {:.4}, R² {:.3}, {} runs):",
            m.metric, m.mean, m.sd, m.r_squared, m.runs
        ));
        for x in &m.ranking {
            s.push_str(&format!("  {} {:+.3}", x.factor, x.src));
        }
        s.push('\n');
    }
    if !r.plots.is_empty() {
        s.push_str(&format!(
            "plots: {} files in {}\n",
            r.plots.len(),
            r.plots[0]
                .parent()
                .map_or(String::new(), |p| p.display().to_string())
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::Fit;

    #[test]
    fn src_recovers_a_linear_model() {
        // y = 3 x0 − x1 + 0 x2 over a grid: SRC ∝ coefficient × sd(x).
        let mut fit = Fit::new(3);
        for i in 0..10 {
            for j in 0..10 {
                for k in 0..3 {
                    let x = [i as f64, j as f64 * 2.0, k as f64];
                    fit.add(&x, 3.0 * x[0] - x[1] + 5.0);
                }
            }
        }
        let (mean, _, r2, src) = fit.solve(3);
        assert!((r2 - 1.0).abs() < 1e-9, "{r2}");
        // sd(x0) = sd(i), sd(x1) = 2 sd(i): SRC0 : SRC1 = 3 : −2.
        assert!((src[0] / src[1] + 1.5).abs() < 1e-9, "{src:?}");
        assert!(src[2].abs() < 1e-9);
        assert!((src[0].powi(2) + src[1].powi(2) - 1.0).abs() < 1e-9);
        assert!((mean - (3.0 * 4.5 - 9.0 + 5.0)).abs() < 1e-9);
    }
}
