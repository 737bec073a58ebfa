//! Shared look of every figure: the embedded font, the palette, text sizes, "nice" axis ticks
//! and the handling of non-finite data.

use std::sync::OnceLock;

use plotters::style::{FontStyle, RGBColor};

use super::PlotError;

/// The font family every text element asks for. The SVG output names it as is (viewers pick
/// their own sans-serif face); the bitmap output draws it with the embedded DejaVu Sans subset.
pub(crate) const FONT: &str = "sans-serif";

/// DejaVu Sans, cut down to Latin, Greek and a few signs (see `assets/fonts/README.md`).
pub(crate) static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf");

/// Registers the embedded font with plotters once per process. plotters' `ab_glyph` text
/// rendering knows no font until one is registered, and it never asks the system for one.
pub(crate) fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

/// Text sizes in pixels (bitmap) or user units (SVG).
pub(crate) const TITLE_SIZE: f64 = 26.0;
pub(crate) const LABEL_SIZE: f64 = 20.0;
pub(crate) const TICK_SIZE: f64 = 16.0;
pub(crate) const LEGEND_SIZE: f64 = 17.0;

/// Track colours, shared by the 3D scene and the side view so that one legend reads for both:
/// the centre in blue and the contact point in red as in the paper's Fig. 5, A and B in two
/// greys-with-a-tint so they read as "the sides of the rover" yet stay distinguishable.
pub(crate) const CENTRE: RGBColor = RGBColor(31, 100, 190);
pub(crate) const CONTACT: RGBColor = RGBColor(210, 40, 40);
pub(crate) const POINT_A: RGBColor = RGBColor(60, 150, 70);
pub(crate) const POINT_B: RGBColor = RGBColor(150, 90, 180);

/// Three-component series (α β γ, ω₁ ω₂ ω₃): blue, orange, green — distinct also in greyscale
/// print by their dash pattern (see `series.rs`).
pub(crate) const SERIES: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(230, 120, 20),
    RGBColor(44, 160, 44),
    RGBColor(120, 60, 160),
];

pub(crate) const GRID: RGBColor = RGBColor(225, 225, 225);
pub(crate) const AXIS: RGBColor = RGBColor(60, 60, 60);
pub(crate) const MUTED_TEXT: RGBColor = RGBColor(110, 110, 110);

/// A closed range `[lo, hi]` with `lo < hi`, widened from the finite values of a data set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Range {
    pub lo: f64,
    pub hi: f64,
}

impl Range {
    /// The smallest range holding every finite value, or `None` if there is none.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Range> {
        let mut out: Option<Range> = None;
        for v in values.into_iter().filter(|v| v.is_finite()) {
            out = Some(match out {
                None => Range { lo: v, hi: v },
                Some(r) => Range {
                    lo: r.lo.min(v),
                    hi: r.hi.max(v),
                },
            });
        }
        out
    }

    pub fn union(self, other: Option<Range>) -> Range {
        match other {
            None => self,
            Some(o) => Range {
                lo: self.lo.min(o.lo),
                hi: self.hi.max(o.hi),
            },
        }
    }

    pub fn span(self) -> f64 {
        self.hi - self.lo
    }

    /// Widens the range by `frac` of its span on each side; a range of zero width (one sample,
    /// a constant signal) becomes one of width `max(|value|·0.1, 1)` about its value, so that an
    /// axis can always be drawn.
    pub fn padded(self, frac: f64) -> Range {
        let span = self.span();
        let tiny = 1e-12 * self.lo.abs().max(self.hi.abs()).max(1e-300);
        if span.is_nan() || span <= tiny {
            let mid = 0.5 * (self.lo + self.hi);
            let half = (mid.abs() * 0.1).max(1.0) * 0.5;
            return Range {
                lo: mid - half,
                hi: mid + half,
            };
        }
        Range {
            lo: self.lo - frac * span,
            hi: self.hi + frac * span,
        }
    }
}

/// Tick positions at 1, 2 or 5 × 10ᵏ covering `r` with about `target` ticks, all inside `r`.
pub(crate) fn nice_ticks(r: Range, target: usize) -> Vec<f64> {
    let span = r.span();
    if !(span.is_finite() && span > 0.0) {
        return vec![];
    }
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (r.lo / step).ceil();
    let last = (r.hi / step).floor();
    if !(first.is_finite() && last.is_finite()) || last - first > 1000.0 {
        return vec![];
    }
    let mut out = Vec::new();
    let mut k = first;
    while k <= last {
        let v = k * step;
        // Print 0, not -0 or 1e-17.
        out.push(if v.abs() < step * 1e-9 { 0.0 } else { v });
        k += 1.0;
    }
    out
}

/// A tick label with as many decimals as the tick spacing needs and a real minus sign.
pub(crate) fn tick_label(v: f64, step: f64) -> String {
    let decimals = if step > 0.0 && step.is_finite() {
        (-(step.log10().floor())).clamp(0.0, 6.0) as usize
    } else {
        2
    };
    // 2.5 × 10ᵏ steps need one more decimal.
    let decimals = if step > 0.0 && ((step / 10f64.powi(-(decimals as i32))) % 1.0).abs() > 1e-6 {
        decimals + 1
    } else {
        decimals
    };
    let s = format!("{v:.decimals$}");
    if let Some(rest) = s.strip_prefix('-') {
        if rest.chars().all(|c| c == '0' || c == '.') {
            rest.to_string()
        } else {
            format!("\u{2212}{rest}")
        }
    } else {
        s
    }
}

/// Splits a series into runs of consecutive finite points: a NaN or infinite value breaks the
/// line instead of pulling it off the chart.
pub(crate) fn finite_runs(points: impl IntoIterator<Item = (f64, f64)>) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut cur = Vec::new();
    for (x, y) in points {
        if x.is_finite() && y.is_finite() {
            cur.push((x, y));
        } else if !cur.is_empty() {
            runs.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs
}

/// Linear blend of two colours, `t = 0` gives `a`.
pub(crate) fn mix(a: RGBColor, b: RGBColor, t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let ch = |x: u8, y: u8| (x as f64 + (y as f64 - x as f64) * t).round() as u8;
    RGBColor(ch(a.0, b.0), ch(a.1, b.1), ch(a.2, b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice_and_inside() {
        let t = nice_ticks(Range { lo: -0.3, hi: 4.7 }, 5);
        assert_eq!(t, vec![0.0, 1.0, 2.0, 3.0, 4.0]);
        let t = nice_ticks(
            Range {
                lo: -47.0,
                hi: 12.0,
            },
            6,
        );
        assert_eq!(t, vec![-40.0, -30.0, -20.0, -10.0, 0.0, 10.0]);
        assert!(nice_ticks(Range { lo: 1.0, hi: 1.0 }, 5).is_empty());
        assert!(nice_ticks(
            Range {
                lo: 0.0,
                hi: f64::NAN
            },
            5
        )
        .is_empty());
    }

    #[test]
    fn labels_use_needed_decimals_and_minus_sign() {
        assert_eq!(tick_label(-20.0, 10.0), "\u{2212}20");
        assert_eq!(tick_label(0.5, 0.5), "0.5");
        assert_eq!(tick_label(0.25, 0.25), "0.25");
        assert_eq!(tick_label(-0.0, 1.0), "0");
    }

    #[test]
    fn ranges_pad_degenerate_data() {
        let r = Range::of([3.0, f64::NAN, 3.0]).map(|r| r.padded(0.05));
        assert_eq!(r, Some(Range { lo: 2.5, hi: 3.5 }));
        assert_eq!(Range::of([f64::NAN]), None);
        let r = Range::of([0.0, 10.0]).map(|r| r.padded(0.1));
        assert_eq!(r, Some(Range { lo: -1.0, hi: 11.0 }));
    }

    #[test]
    fn nan_breaks_runs() {
        let runs = finite_runs([(0.0, 1.0), (1.0, f64::NAN), (2.0, 2.0), (3.0, 3.0)]);
        assert_eq!(runs, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }
}
