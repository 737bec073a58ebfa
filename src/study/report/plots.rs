//! The report's figures, in the simulate plots' style (`crate::plot::style`): for each metric,
//! one panel per factor with the runs as dots (failed runs in red) and the trend (mean of the
//! metric in up to 20 bins of the factor, about ten runs per bin); for a two-factor grid, a heatmap of each metric's mean
//! per grid cell over the runs that did not fail (grey: every run of the cell failed), the
//! other factors, if any, averaged over.

use crate::plot::style::{self, Range, FONT};
use crate::plot::{draw_err, write_figure, Figure};
use crate::study::store::Meta;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// The runs kept for plotting: factor values and metric values per run.
#[derive(Debug, Clone)]
pub struct Points {
    x: Vec<Vec<f64>>,
    y: Vec<Vec<f64>>,
    failed: Vec<bool>,
}

impl Points {
    pub fn new(factors: usize, metrics: usize) -> Points {
        Points {
            x: vec![Vec::new(); factors],
            y: vec![Vec::new(); metrics],
            failed: Vec::new(),
        }
    }

    pub fn push(&mut self, x: &[f64], y: &[f64], failed: bool) {
        for (col, v) in self.x.iter_mut().zip(x) {
            col.push(*v);
        }
        for (col, v) in self.y.iter_mut().zip(y) {
            col.push(*v);
        }
        self.failed.push(failed);
    }
}

const FAILED: RGBColor = RGBColor(210, 40, 40);

struct Scatter<'a> {
    metric: &'a str,
    factors: &'a [String],
    x: &'a [Vec<f64>],
    y: &'a [f64],
    failed: &'a [bool],
}

impl Figure for Scatter<'_> {
    fn size(&self) -> (u32, u32) {
        let cols = self.factors.len().clamp(1, 3) as u32;
        let rows = self.factors.len().div_ceil(3).max(1) as u32;
        (cols * 480, 70 + rows * 380)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let body = root
            .titled(
                &format!("{} against each factor", self.metric),
                (FONT, style::TITLE_SIZE),
            )
            .map_err(draw_err)?;
        let cols = self.factors.len().clamp(1, 3);
        let rows = self.factors.len().div_ceil(3).max(1);
        let areas = body.split_evenly((rows, cols));
        let yr = Range::of(self.y.iter().copied())
            .unwrap_or(Range { lo: 0.0, hi: 1.0 })
            .padded(0.05);
        for (j, area) in areas.iter().enumerate().take(self.factors.len()) {
            let x = &self.x[j];
            let xr = Range::of(x.iter().copied())
                .unwrap_or(Range { lo: 0.0, hi: 1.0 })
                .padded(0.03);
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(50)
                .y_label_area_size(80)
                .build_cartesian_2d(xr.lo..xr.hi, yr.lo..yr.hi)
                .map_err(draw_err)?;
            chart
                .configure_mesh()
                .bold_line_style(style::GRID)
                .light_line_style(TRANSPARENT)
                .axis_style(style::AXIS)
                .label_style((FONT, style::TICK_SIZE))
                .axis_desc_style((FONT, style::LABEL_SIZE))
                .x_labels(6)
                .y_labels(6)
                .x_desc(self.factors[j].as_str())
                .y_desc(self.metric)
                .draw()
                .map_err(draw_err)?;
            let dot = |ok: bool| {
                let pts: Vec<(f64, f64)> = x
                    .iter()
                    .zip(self.y)
                    .zip(self.failed)
                    .filter(|((a, b), f)| a.is_finite() && b.is_finite() && **f != ok)
                    .map(|((a, b), _)| (*a, *b))
                    .collect();
                pts
            };
            let radius = if x.len() > 2000 { 1 } else { 3 };
            chart
                .draw_series(
                    dot(true)
                        .into_iter()
                        .map(|p| Circle::new(p, radius, style::SERIES[0].mix(0.45).filled())),
                )
                .map_err(draw_err)?;
            chart
                .draw_series(
                    dot(false)
                        .into_iter()
                        .map(|p| Circle::new(p, radius, FAILED.mix(0.6).filled())),
                )
                .map_err(draw_err)?;
            let bins = (x.len() / 10).clamp(3, 20);
            let trend = binned_means(x, self.y, self.failed, xr, bins);
            chart
                .draw_series(LineSeries::new(trend, style::SERIES[1].stroke_width(3)))
                .map_err(draw_err)?;
        }
        Ok(())
    }
}

/// Mean of `y` over the runs that did not fail, in `bins` equal bins of `x` (empty bins
/// skipped), at each bin's mean `x`.
fn binned_means(x: &[f64], y: &[f64], failed: &[bool], r: Range, bins: usize) -> Vec<(f64, f64)> {
    let mut sums = vec![(0.0, 0.0, 0usize); bins];
    for ((a, b), f) in x.iter().zip(y).zip(failed) {
        if *f || !a.is_finite() || !b.is_finite() {
            continue;
        }
        let k = (((a - r.lo) / r.span()) * bins as f64).clamp(0.0, bins as f64 - 1.0) as usize;
        sums[k].0 += a;
        sums[k].1 += b;
        sums[k].2 += 1;
    }
    sums.into_iter()
        .filter(|s| s.2 > 0)
        .map(|(sx, sy, n)| (sx / n as f64, sy / n as f64))
        .collect()
}

struct Heatmap<'a> {
    metric: &'a str,
    names: [&'a str; 2],
    /// Levels of each factor and the mean per cell (row = first factor).
    levels: [Vec<f64>; 2],
    cells: Vec<Vec<Option<f64>>>,
}

impl Figure for Heatmap<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 720)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let body = root
            .titled(
                &format!("mean {} over the grid", self.metric),
                (FONT, style::TITLE_SIZE),
            )
            .map_err(draw_err)?;
        let (plot, legend) = body.split_horizontally(780);
        let (n0, n1) = (self.levels[0].len(), self.levels[1].len());
        let values = self.cells.iter().flatten().flatten().copied();
        let vr = Range::of(values)
            .unwrap_or(Range { lo: 0.0, hi: 1.0 })
            .padded(0.0);
        let mut chart = ChartBuilder::on(&plot)
            .margin(12)
            .x_label_area_size(60)
            .y_label_area_size(90)
            .build_cartesian_2d(
                (0..n1 as i32 - 1).into_segmented(),
                (0..n0 as i32 - 1).into_segmented(),
            )
            .map_err(draw_err)?;
        let label = |levels: &[f64], v: &SegmentValue<i32>| match v {
            SegmentValue::CenterOf(k) if *k >= 0 && (*k as usize) < levels.len() => {
                format!("{}", levels[*k as usize])
            }
            _ => String::new(),
        };
        let (l0, l1) = (&self.levels[0], &self.levels[1]);
        chart
            .configure_mesh()
            .disable_mesh()
            .axis_style(style::AXIS)
            .label_style((FONT, style::TICK_SIZE))
            .axis_desc_style((FONT, style::LABEL_SIZE))
            .x_labels(n1 + 1)
            .y_labels(n0 + 1)
            .x_label_formatter(&|v| label(l1, v))
            .y_label_formatter(&|v| label(l0, v))
            .x_desc(self.names[1])
            .y_desc(self.names[0])
            .draw()
            .map_err(draw_err)?;
        for (i, row) in self.cells.iter().enumerate() {
            for (j, cell) in row.iter().enumerate() {
                let colour = match cell {
                    Some(v) => colour_of((v - vr.lo) / vr.span()),
                    None => RGBColor(200, 200, 200),
                };
                let (i, j) = (i as i32, j as i32);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [
                            (SegmentValue::Exact(j), SegmentValue::Exact(i)),
                            (SegmentValue::Exact(j + 1), SegmentValue::Exact(i + 1)),
                        ],
                        colour.filled(),
                    )))
                    .map_err(draw_err)?;
            }
        }
        // The colour scale.
        let (_, h) = legend.dim_in_pixel();
        let top = 30i32;
        let bottom = h as i32 - 80;
        for k in 0..100 {
            let y0 = bottom - (bottom - top) * k / 100;
            let y1 = bottom - (bottom - top) * (k + 1) / 100;
            legend
                .draw(&Rectangle::new(
                    [(10, y1), (40, y0)],
                    colour_of(k as f64 / 99.0).filled(),
                ))
                .map_err(draw_err)?;
        }
        for (frac, y) in [(0.0, bottom), (1.0, top)] {
            let v = vr.lo + frac * vr.span();
            legend
                .draw(&Text::new(
                    format!("{v:.3}"),
                    (44, y - 8),
                    (FONT, style::TICK_SIZE),
                ))
                .map_err(draw_err)?;
        }
        Ok(())
    }
}

/// A perceptually ordered colour map from dark blue (0) through teal to yellow (1).
fn colour_of(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let s = t * 4.0;
    let k = (s.floor() as usize).min(3);
    let f = s - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |x: f64, y: f64| (x + (y - x) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Writes every figure into `dir`; returns the paths.
pub fn write(
    dir: &Path,
    meta: &Meta,
    factors: &[String],
    metrics: &[String],
    points: &Points,
) -> Result<Vec<PathBuf>, String> {
    if factors.is_empty() || metrics.is_empty() {
        return Ok(Vec::new());
    }
    style::ensure_font().map_err(|e| e.to_string())?;
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let mut written = Vec::new();
    for (m, metric) in metrics.iter().enumerate() {
        let fig = Scatter {
            metric,
            factors,
            x: &points.x,
            y: &points.y[m],
            failed: &points.failed,
        };
        write_figure(dir, &format!("scatter_{metric}"), &fig, &mut written)
            .map_err(|e| e.to_string())?;
    }
    // A grid of two lists of values (other factors drawn at random): a heatmap per metric,
    // and one of the share of runs that did not fail.
    let listed: Vec<usize> = (0..meta.levels.len())
        .filter(|&f| meta.levels[f].is_some())
        .collect();
    if meta.design == crate::study::design::Kind::Grid && listed.len() == 2 {
        let (f0, f1) = (listed[0], listed[1]);
        let ok: Vec<f64> = points
            .failed
            .iter()
            .map(|&f| if f { 0.0 } else { 1.0 })
            .collect();
        let share = "share of runs that did not fail".to_owned();
        let all = vec![false; ok.len()];
        let series: Vec<(&String, &[f64], &[bool], String)> = metrics
            .iter()
            .enumerate()
            .map(|(m, metric)| {
                (
                    metric,
                    points.y[m].as_slice(),
                    points.failed.as_slice(),
                    format!("heatmap_{metric}"),
                )
            })
            .chain(std::iter::once((
                &share,
                ok.as_slice(),
                all.as_slice(),
                "heatmap_not_failed".to_owned(),
            )))
            .collect();
        for (metric, ys, failed, file) in series {
            let levels: [Vec<f64>; 2] = [f0, f1].map(|f| {
                let mut v: Vec<f64> = points.x[f]
                    .iter()
                    .copied()
                    .filter(|x| x.is_finite())
                    .collect();
                v.sort_by(f64::total_cmp);
                v.dedup();
                v
            });
            let mut sums = vec![vec![(0.0, 0usize); levels[1].len()]; levels[0].len()];
            for r in 0..points.failed.len() {
                let (a, b, y) = (points.x[f0][r], points.x[f1][r], ys[r]);
                if failed[r] || !y.is_finite() {
                    continue;
                }
                let i = levels[0].partition_point(|v| *v < a);
                let j = levels[1].partition_point(|v| *v < b);
                if i < levels[0].len() && j < levels[1].len() {
                    sums[i][j].0 += y;
                    sums[i][j].1 += 1;
                }
            }
            let cells = sums
                .iter()
                .map(|row| {
                    row.iter()
                        .map(|&(s, n)| (n > 0).then(|| s / n as f64))
                        .collect()
                })
                .collect();
            let fig = Heatmap {
                metric,
                names: [&factors[f0], &factors[f1]],
                levels,
                cells,
            };
            write_figure(dir, &file, &fig, &mut written).map_err(|e| e.to_string())?;
        }
    }
    Ok(written)
}
