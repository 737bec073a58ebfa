//! Quantities against time (or another abscissa) in stacked panels with a legend column on
//! the right, so a legend never hides data: `attitude` (Fig. 7/10), `energy`, `contact`; the
//! side view reuses the layout.

use plotters::coord::ranged1d::{KeyPointHint, NoDefaultFormatting, Ranged, ValueFormatter};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::style::{self, finite_runs, nice_ticks, tick_label, Range, FONT};
use super::{draw_err, Figure, PlotInput};

/// One curve of a panel.
#[derive(Debug, Clone)]
pub(crate) struct Line {
    pub label: String,
    pub color: RGBColor,
    pub dashed: bool,
    pub points: Vec<(f64, f64)>,
}

/// One panel: its curves, the ordinate's label with unit and, if its x axis is not shared, its
/// own abscissa label.
#[derive(Debug, Clone)]
pub(crate) struct Panel {
    pub y_label: String,
    pub x_label: String,
    pub lines: Vec<Line>,
    /// Fit the ordinate to the 0.5–99.5 % quantiles when the extremes are isolated spikes
    /// (μ_req as N → 0); points off the scale are left out and the label says so.
    pub robust: bool,
    /// The curves are angles wrapped to ±180°: a jump of more than 180° between samples is a
    /// wrap, where the line breaks instead of crossing the panel.
    pub wrapped_deg: bool,
}

/// Panels stacked top to bottom under a title.
#[derive(Debug, Clone)]
pub(crate) struct Stacked {
    pub title: String,
    pub panels: Vec<Panel>,
    /// All panels share one abscissa range; only the bottom one labels it.
    pub shared_x: bool,
    pub size: (u32, u32),
}

/// Width of the legend column right of each panel.
const LEGEND_W: u32 = 230;
/// Most points drawn per curve; longer series are thinned keeping each bucket's extremes.
const MAX_POINTS: usize = 3000;

pub(crate) fn attitude(input: &PlotInput) -> Stacked {
    let s = input.samples;
    let t = |f: &dyn Fn(&super::PlotSample) -> f64| -> Vec<(f64, f64)> {
        s.iter().map(|p| (p.t, f(p))).collect()
    };
    let c = style::SERIES;
    let line = |label: &str, color, dashed, points| Line {
        label: label.to_string(),
        color,
        dashed,
        points,
    };
    let time = "time t (s)".to_string();
    Stacked {
        title: format!("{} — attitude, pendulum and rates", input.title),
        shared_x: true,
        size: (1100, 1200),
        panels: vec![
            Panel {
                y_label: "Euler angles (deg)".into(),
                x_label: time.clone(),
                robust: false,
                wrapped_deg: true,
                lines: vec![
                    line("α pitch", c[0], false, t(&|p| p.euler_deg[0])),
                    line("β roll", c[1], false, t(&|p| p.euler_deg[1])),
                    line("γ yaw", c[2], true, t(&|p| p.euler_deg[2])),
                ],
            },
            Panel {
                y_label: "swing angle θ (deg)".into(),
                x_label: time.clone(),
                robust: false,
                wrapped_deg: false,
                lines: vec![line("θ swing", c[3], false, t(&|p| p.swing_deg))],
            },
            Panel {
                y_label: "ω_s (rad/s)".into(),
                x_label: time.clone(),
                robust: false,
                wrapped_deg: false,
                lines: vec![
                    line("ω₁ (s1)", c[0], false, t(&|p| p.omega_s[0])),
                    line("ω₂ (s2)", c[1], false, t(&|p| p.omega_s[1])),
                    line("ω₃ (s3)", c[2], true, t(&|p| p.omega_s[2])),
                ],
            },
            Panel {
                y_label: "hinge rate dθ/dt (rad/s)".into(),
                x_label: time,
                robust: false,
                wrapped_deg: false,
                lines: vec![line("dθ/dt", c[3], false, t(&|p| p.theta_dot))],
            },
        ],
    }
}

/// The energy figure: total, harvested and dissipated energy over the speed. When a motor
/// acts (a sample with non-zero motor work), also the motor's work and the balance
/// `E + dissipated − wind work − motor work`, flat at `E(0)` when the run is right.
pub(crate) fn energy(input: &PlotInput) -> Stacked {
    let s = input.samples;
    let c = style::SERIES;
    let pts = |f: fn(&super::PlotSample) -> f64| s.iter().map(|p| (p.t, f(p))).collect();
    let mut lines = vec![
        Line {
            label: "total E".into(),
            color: c[0],
            dashed: false,
            points: pts(|p| p.energy),
        },
        Line {
            label: "harvested".into(),
            color: c[2],
            dashed: false,
            points: pts(|p| p.harvested),
        },
        Line {
            label: "dissipated".into(),
            color: c[1],
            dashed: true,
            points: pts(|p| p.dissipated),
        },
    ];
    if s.iter().any(|p| p.motor_work != 0.0) {
        lines.push(Line {
            label: "motor work".into(),
            color: c[3],
            dashed: false,
            points: pts(|p| p.motor_work),
        });
        lines.push(Line {
            // Short enough for the legend column: E + dissipated − wind work − motor work.
            label: "E+diss−wind−motor".into(),
            color: c[0],
            dashed: true,
            points: pts(|p| p.energy + p.dissipated - p.wind_work - p.motor_work),
        });
    }
    Stacked {
        title: format!("{} — energy and speed", input.title),
        shared_x: true,
        size: (1100, 900),
        panels: vec![
            Panel {
                y_label: "energy (J)".into(),
                x_label: "time t (s)".into(),
                robust: false,
                wrapped_deg: false,
                lines,
            },
            Panel {
                y_label: "speed of the centre (m/s)".into(),
                x_label: "time t (s)".into(),
                robust: false,
                wrapped_deg: false,
                lines: vec![Line {
                    label: "|dr_s/dt|".into(),
                    color: c[3],
                    dashed: false,
                    points: pts(|p| p.speed),
                }],
            },
        ],
    }
}

pub(crate) fn contact(input: &PlotInput) -> Stacked {
    let s = input.samples;
    let c = style::SERIES;
    let pts = |f: fn(&super::PlotSample) -> f64| s.iter().map(|p| (p.t, f(p))).collect();
    Stacked {
        title: format!("{} — contact", input.title),
        shared_x: true,
        size: (1100, 800),
        panels: vec![
            Panel {
                y_label: "normal force N (N)".into(),
                x_label: "time t (s)".into(),
                robust: false,
                wrapped_deg: false,
                lines: vec![Line {
                    label: "N".into(),
                    color: c[0],
                    dashed: false,
                    points: pts(|p| p.normal_force),
                }],
            },
            Panel {
                y_label: "μ_req = |f_t| / N (–)".into(),
                x_label: "time t (s)".into(),
                robust: true,
                wrapped_deg: false,
                lines: vec![Line {
                    label: "μ_req".into(),
                    color: c[1],
                    dashed: false,
                    points: pts(|p| p.mu_req),
                }],
            },
        ],
    }
}

impl Figure for Stacked {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let body = root
            .titled(&self.title, (FONT, style::TITLE_SIZE))
            .map_err(draw_err)?;
        let n = self.panels.len().max(1);
        let shared = self.shared_x.then(|| {
            shared_range(
                self.panels.iter().flat_map(|p| &p.lines).map(|l| &l.points),
                |p| p.0,
            )
        });
        // The bottom panel needs room for tick labels and the axis title; the others only a
        // gap. Split the height so every plotting area gets the same height.
        let (_, h) = body.dim_in_pixel();
        let bottom_extra = if self.shared_x { 55 } else { 0 };
        let per = (h.saturating_sub(bottom_extra)) / n as u32;
        let mut breaks: Vec<i32> = (1..n).map(|k| (per * k as u32) as i32).collect();
        breaks.sort_unstable();
        let areas = body.split_by_breakpoints::<i32, i32, _, _>([], breaks);
        for (k, (panel, area)) in self.panels.iter().zip(areas.iter()).enumerate() {
            let last = k + 1 == n;
            let show_x = !self.shared_x || last;
            let xr = shared
                .unwrap_or_else(|| shared_range(panel.lines.iter().map(|l| &l.points), |p| p.0));
            draw_panel(area, panel, xr, show_x)?;
        }
        Ok(())
    }
}

/// The padded range of one coordinate over all curves, [0, 1] if there is no finite value.
fn shared_range<'a>(
    lines: impl Iterator<Item = &'a Vec<(f64, f64)>>,
    coord: fn(&(f64, f64)) -> f64,
) -> Range {
    let mut r: Option<Range> = None;
    for l in lines {
        if let Some(lr) = Range::of(
            l.iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(coord),
        ) {
            r = Some(lr.union(r));
        }
    }
    match r {
        Some(r) if r.span() > 0.0 => r,
        Some(r) => r.padded(0.0),
        None => Range { lo: 0.0, hi: 1.0 },
    }
}

/// The ordinate range of a panel and whether points were left off the scale.
fn y_range(panel: &Panel) -> (Range, bool) {
    let values: Vec<f64> = panel
        .lines
        .iter()
        .flat_map(|l| l.points.iter())
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .map(|p| p.1)
        .collect();
    let Some(full) = Range::of(values.iter().copied()) else {
        return (Range { lo: 0.0, hi: 1.0 }, false);
    };
    if panel.robust && values.len() >= 20 {
        let mut sorted = values.clone();
        sorted.sort_by(f64::total_cmp);
        let q = |f: f64| sorted[((sorted.len() - 1) as f64 * f).round() as usize];
        let (qlo, qhi) = (q(0.005), q(0.995));
        let spread = (qhi - qlo).max(1e-12);
        let lo = if full.lo < qlo - 2.0 * spread {
            qlo - 0.1 * spread
        } else {
            full.lo
        };
        let hi = if full.hi > qhi + 2.0 * spread {
            qhi + 0.1 * spread
        } else {
            full.hi
        };
        let clipped = lo > full.lo || hi < full.hi;
        return (Range { lo, hi }.padded(0.05), clipped);
    }
    (full.padded(0.05), false)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    xr: Range,
    show_x: bool,
) -> Result<(), String> {
    let (w, _) = area.dim_in_pixel();
    let (plot_area, legend_area) = area.split_horizontally(w.saturating_sub(LEGEND_W));
    let (yr, clipped) = y_range(panel);
    // Our own ticks, so each label's decimals match the spacing actually drawn.
    let xt = nice_ticks(xr, 10);
    let yt = if panel.wrapped_deg && yr.span() > 240.0 {
        // Angles over most of a turn read best at quarter turns.
        let first = (yr.lo / 90.0).ceil() as i64;
        let last = (yr.hi / 90.0).floor() as i64;
        (first..=last).map(|k| 90.0 * k as f64).collect()
    } else {
        nice_ticks(yr, 6)
    };
    let y_label = if clipped {
        format!("{} — spikes off scale", panel.y_label)
    } else {
        panel.y_label.clone()
    };
    let mut chart = ChartBuilder::on(&plot_area)
        .margin_top(10)
        .margin_right(12)
        .margin_left(8)
        .x_label_area_size(if show_x { 55 } else { 6 })
        .y_label_area_size(100)
        .build_cartesian_2d(TickedAxis::new(xr, xt), TickedAxis::new(yr, yt))
        .map_err(draw_err)?;
    let no_label = |_: &f64| String::new();
    let mut mesh = chart.configure_mesh();
    mesh.bold_line_style(style::GRID)
        .light_line_style(TRANSPARENT)
        .axis_style(style::AXIS)
        .label_style((FONT, style::TICK_SIZE))
        .axis_desc_style((FONT, style::LABEL_SIZE))
        .y_desc(y_label);
    if show_x {
        mesh.x_desc(panel.x_label.clone());
    } else {
        mesh.x_label_formatter(&no_label);
    }
    mesh.draw().map_err(draw_err)?;

    if yr.lo < 0.0 && yr.hi > 0.0 {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(xr.lo, 0.0), (xr.hi, 0.0)],
                style::MUTED_TEXT.stroke_width(1),
            )))
            .map_err(draw_err)?;
    }
    let mut any = false;
    for line in &panel.lines {
        let in_range = |p: &(f64, f64)| p.1 >= yr.lo && p.1 <= yr.hi;
        let pts = decimate(&line.points, MAX_POINTS);
        let mut masked = Vec::with_capacity(pts.len() + 16);
        for (k, p) in pts.iter().enumerate() {
            let wrap = panel.wrapped_deg && k > 0 && (p.1 - pts[k - 1].1).abs() > 180.0;
            if wrap {
                masked.push((p.0, f64::NAN));
            }
            masked.push(if in_range(p) { *p } else { (p.0, f64::NAN) });
        }
        for run in finite_runs(masked) {
            any = true;
            let st = line.color.stroke_width(2);
            if run.len() == 1 {
                chart
                    .draw_series(std::iter::once(Circle::new(run[0], 3, st.filled())))
                    .map_err(draw_err)?;
            } else if line.dashed {
                chart
                    .draw_series(DashedLineSeries::new(run, 12, 6, st))
                    .map_err(draw_err)?;
            } else {
                chart
                    .draw_series(LineSeries::new(run, st))
                    .map_err(draw_err)?;
            }
        }
    }
    if !any {
        let (pw, ph) = plot_area.dim_in_pixel();
        plot_area
            .draw(&Text::new(
                "no data",
                (pw as i32 / 2 - 30, ph as i32 / 2 - 10),
                (FONT, style::LABEL_SIZE)
                    .into_font()
                    .color(&style::MUTED_TEXT),
            ))
            .map_err(draw_err)?;
    }
    draw_legend(&legend_area, &panel.lines)
}

/// The legend column: a sample of each curve's stroke and its label, top-aligned.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    lines: &[Line],
) -> Result<(), String> {
    let font = (FONT, style::LEGEND_SIZE).into_font().color(&BLACK);
    for (k, line) in lines.iter().enumerate() {
        let y = 22 + 28 * k as i32;
        let st = line.color.stroke_width(3);
        if line.dashed {
            area.draw(&DashedPathElement::new(vec![(8, y), (48, y)], 10, 5, st))
                .map_err(draw_err)?;
        } else {
            area.draw(&PathElement::new(vec![(8, y), (48, y)], st))
                .map_err(draw_err)?;
        }
        area.draw(&Text::new(
            line.label.clone(),
            (58, y),
            font.pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Left,
                plotters::style::text_anchor::VPos::Center,
            )),
        ))
        .map_err(draw_err)?;
    }
    Ok(())
}

/// A linear axis over `[lo, hi]` with the given ticks: plotters draws grid lines and labels
/// exactly there, each label with the decimals the tick spacing needs.
#[derive(Debug, Clone)]
pub(crate) struct TickedAxis {
    range: Range,
    ticks: Vec<f64>,
}

impl TickedAxis {
    fn new(range: Range, ticks: Vec<f64>) -> TickedAxis {
        TickedAxis { range, ticks }
    }
}

impl Ranged for TickedAxis {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let t = (v - self.range.lo) / self.range.span();
        // Far-off values map far off the panel, but stay within i32.
        let t = if t.is_finite() {
            t.clamp(-100.0, 100.0)
        } else {
            0.5
        };
        limit.0 + (t * f64::from(limit.1 - limit.0)).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.range.lo..self.range.hi
    }
}

impl ValueFormatter<f64> for TickedAxis {
    fn format_ext(&self, v: &f64) -> String {
        tick_label(*v, step_of(&self.ticks))
    }
}

fn step_of(ticks: &[f64]) -> f64 {
    if ticks.len() >= 2 {
        ticks[1] - ticks[0]
    } else {
        1.0
    }
}

/// At most about `max` points of `pts`, keeping in each bucket of consecutive points the first
/// and those with the smallest and largest ordinate (in their order), so oscillations keep
/// their envelope instead of aliasing. Non-finite points are kept, so they still break lines.
pub(crate) fn decimate(pts: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    if pts.len() <= max || max < 4 {
        return pts.to_vec();
    }
    let buckets = max / 3;
    let size = pts.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(3 * buckets + 1);
    for chunk in pts.chunks(size) {
        if chunk.iter().any(|p| !(p.0.is_finite() && p.1.is_finite())) {
            out.extend_from_slice(chunk);
            continue;
        }
        let (mut imin, mut imax) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[imin].1 {
                imin = i;
            }
            if p.1 > chunk[imax].1 {
                imax = i;
            }
        }
        let mut idx = [0, imin.min(imax), imin.max(imax)];
        idx.sort_unstable();
        let mut last = usize::MAX;
        for i in idx {
            if i != last {
                out.push(chunk[i]);
                last = i;
            }
        }
    }
    if let (Some(l), Some(o)) = (pts.last(), out.last()) {
        if l != o {
            out.push(*l);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_extremes_and_ends() {
        let pts: Vec<(f64, f64)> = (0..10_000)
            .map(|i| {
                (
                    i as f64,
                    ((i as f64) * 0.7).sin() * (1.0 + (i == 5000) as i32 as f64),
                )
            })
            .collect();
        let d = decimate(&pts, 900);
        assert!(d.len() <= 905, "{}", d.len());
        assert_eq!(d.first(), pts.first());
        assert_eq!(d.last(), pts.last());
        let max = d.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let full = pts.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert_eq!(max, full);
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
    }
}
