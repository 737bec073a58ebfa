//! Maps of a terrain model seen from above — shaded relief, curvature margin — as one
//! coloured cell per grid node (thinned to at most [`MAX_CELLS`] per axis), with the plots'
//! axes, ticks, font and a legend line.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

use super::style::{self, nice_ticks, Range, FONT};
use super::{draw_err, Figure, PlotError};

/// Most cells drawn along an axis.
pub const MAX_CELLS: usize = 300;

/// A map: `colors[j·cols + i]`, row `j` from the south, covering `[0, x_max] × [0, y_max]`.
#[derive(Debug, Clone)]
pub struct MapImage {
    pub title: String,
    /// One line under the title (what the colours mean).
    pub caption: String,
    pub x_max: f64,
    pub y_max: f64,
    pub cols: usize,
    pub rows: usize,
    pub colors: Vec<RGBColor>,
    /// Points to mark (e.g. the worst place), with a label.
    pub marks: Vec<((f64, f64), String)>,
}

impl Figure for MapImage {
    fn size(&self) -> (u32, u32) {
        let aspect = (self.y_max / self.x_max).clamp(0.25, 4.0);
        let w = 1000u32;
        let plot_h = (860.0 * aspect) as u32;
        (w, plot_h + 160)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (title_area, rest) = root.split_vertically(80);
        title_area
            .draw(&Text::new(
                self.title.clone(),
                (20, 12),
                (FONT, style::TITLE_SIZE).into_font().color(&style::AXIS),
            ))
            .map_err(draw_err)?;
        title_area
            .draw(&Text::new(
                self.caption.clone(),
                (20, 48),
                (FONT, style::LEGEND_SIZE)
                    .into_font()
                    .color(&style::MUTED_TEXT),
            ))
            .map_err(draw_err)?;
        let xr = Range {
            lo: 0.0,
            hi: self.x_max,
        };
        let yr = Range {
            lo: 0.0,
            hi: self.y_max,
        };
        let mut chart = ChartBuilder::on(&rest)
            .margin(12)
            .x_label_area_size(55)
            .y_label_area_size(90)
            .build_cartesian_2d(xr.lo..xr.hi, yr.lo..yr.hi)
            .map_err(draw_err)?;
        let xt = nice_ticks(xr, 8);
        let yt = nice_ticks(yr, 8);
        let (xs, ys) = (step(&xt), step(&yt));
        let fx = |v: &f64| style::tick_label(*v, xs);
        let fy = |v: &f64| style::tick_label(*v, ys);
        chart
            .configure_mesh()
            .disable_mesh()
            .axis_style(style::AXIS)
            .label_style((FONT, style::TICK_SIZE))
            .axis_desc_style((FONT, style::LABEL_SIZE))
            .x_desc("x (m, east, from the south-west node)")
            .y_desc("y (m, north)")
            .x_labels(xt.len().max(2))
            .y_labels(yt.len().max(2))
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .draw()
            .map_err(draw_err)?;
        let (cw, ch) = (self.x_max / self.cols as f64, self.y_max / self.rows as f64);
        chart
            .draw_series(self.colors.iter().enumerate().map(|(k, c)| {
                let (i, j) = ((k % self.cols) as f64, (k / self.cols) as f64);
                Rectangle::new(
                    [(i * cw, j * ch), ((i + 1.0) * cw, (j + 1.0) * ch)],
                    c.filled(),
                )
            }))
            .map_err(draw_err)?;
        for (p, label) in &self.marks {
            chart
                .draw_series(std::iter::once(Circle::new(*p, 9, BLACK.stroke_width(3))))
                .map_err(draw_err)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    *p,
                    (FONT, style::LEGEND_SIZE).into_font().color(&BLACK),
                )))
                .map_err(draw_err)?;
        }
        Ok(())
    }
}

fn step(ticks: &[f64]) -> f64 {
    if ticks.len() >= 2 {
        ticks[1] - ticks[0]
    } else {
        1.0
    }
}

/// Writes `map` as a PNG, whole or not at all.
pub fn write_map(path: &Path, map: &MapImage) -> Result<(), PlotError> {
    style::ensure_font()?;
    let png = super::render_png(map).map_err(|message| PlotError::Render {
        plot: "map".to_owned(),
        message,
    })?;
    super::write_atomic(path, &png)
}

/// The colour of `t ∈ [0, 1]` on a ramp through `stops`.
pub fn ramp(stops: &[(f64, RGBColor)], t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    for w in stops.windows(2) {
        let ((a, ca), (b, cb)) = (w[0], w[1]);
        if t <= b {
            let u = if b > a { (t - a) / (b - a) } else { 0.0 };
            let mix = |x: u8, y: u8| (x as f64 + (y as f64 - x as f64) * u).round() as u8;
            return RGBColor(mix(ca.0, cb.0), mix(ca.1, cb.1), mix(ca.2, cb.2));
        }
    }
    stops.last().map(|s| s.1).unwrap_or(BLACK)
}
