//! The PNG backend: plotters' RGB bitmap backend, supersampled, with two of its drawing
//! routines replaced.
//!
//! - Supersampling: figures draw on a canvas of the logical size; everything lands on a
//!   buffer `SS` times larger in each direction (coordinates, stroke widths, radii and text
//!   scaled), which [`downsample`] averages back, so edges come out anti-aliased.
//! - Text: plotters' `ab_glyph` path places each glyph at its ink box and drops the side
//!   bearing, so "centre" reads "centr e". Here glyphs are laid out on the font's advances
//!   and kerning with their true bounds, anchored and rotated as plotters asks.
//! - Wide lines: plotters turns a whole polyline into one polygon with mitre joins, which
//!   shoots spikes at sharp turns (an angle wrapping from +180° to −180°, pixel-rounding
//!   zigzags). Here a polyline is cut at turns sharper than 60° and the pieces are joined
//!   with round dots.
//!
//! Everything else is delegated unchanged.

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use plotters::prelude::*;
use plotters_backend::{
    rasterizer,
    text_anchor::{HPos, VPos},
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

use super::style::FONT_BYTES;

/// Supersampling factor per direction.
pub(crate) const SS: u32 = 2;

pub(crate) struct Raster<'a> {
    /// Draws on the `SS`× buffer.
    inner: BitMapBackend<'a>,
    /// Logical size, what the figures see.
    size: (u32, u32),
    font: Option<FontRef<'static>>,
}

impl<'a> Raster<'a> {
    /// `buf` holds `(SS·w) × (SS·h)` RGB pixels for a logical canvas of `size = (w, h)`.
    pub fn new(buf: &'a mut [u8], size: (u32, u32)) -> Raster<'a> {
        Raster {
            inner: BitMapBackend::with_buffer(buf, (size.0 * SS, size.1 * SS)),
            size,
            font: FontRef::try_from_slice(FONT_BYTES).ok(),
        }
    }
}

/// The RGB buffer of logical size `(w, h)` averaged from the `SS`× buffer `big`.
pub(crate) fn downsample(big: &[u8], (w, h): (u32, u32)) -> Vec<u8> {
    let (w, h, ss) = (w as usize, h as usize, SS as usize);
    let big_w = w * ss;
    let mut out = vec![0u8; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..ss {
                    let row = (y * ss + dy) * big_w;
                    for dx in 0..ss {
                        sum += u32::from(big[(row + x * ss + dx) * 3 + c]);
                    }
                }
                out[(y * w + x) * 3 + c] = ((sum + (ss * ss / 2) as u32) / (ss * ss) as u32) as u8;
            }
        }
    }
    out
}

/// A logical coordinate on the `SS`× buffer.
fn up(p: BackendCoord) -> BackendCoord {
    let s = SS as i32;
    (p.0.saturating_mul(s), p.1.saturating_mul(s))
}

/// A style with the stroke width scaled to the `SS`× buffer.
struct Scaled {
    color: BackendColor,
    width: u32,
}

impl BackendStyle for Scaled {
    fn color(&self) -> BackendColor {
        self.color
    }
    fn stroke_width(&self) -> u32 {
        self.width
    }
}

fn scaled<S: BackendStyle>(style: &S) -> Scaled {
    Scaled {
        color: style.color(),
        width: style.stroke_width().max(1) * SS,
    }
}

/// A laid-out string: glyphs positioned on a baseline at y = `ascent`, its advance width
/// and line height.
struct Layout {
    glyphs: Vec<ab_glyph::Glyph>,
    width: f32,
    height: f32,
}

fn layout(font: &FontRef<'static>, size: f64, text: &str) -> Layout {
    let scaled = font.as_scaled(PxScale::from(size as f32));
    let ascent = scaled.ascent();
    let mut caret = 0.0f32;
    let mut prev = None;
    let mut glyphs = Vec::with_capacity(text.len());
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = prev {
            caret += scaled.kern(p, id);
        }
        glyphs.push(id.with_scale_and_position(scaled.scale(), point(caret, ascent)));
        caret += scaled.h_advance(id);
        prev = Some(id);
    }
    Layout {
        glyphs,
        width: caret,
        height: scaled.ascent() - scaled.descent(),
    }
}

impl DrawingBackend for Raster<'_> {
    type ErrorType = <BitMapBackend<'static> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let p = up(point);
        for dy in 0..SS as i32 {
            for dx in 0..SS as i32 {
                self.inner.draw_pixel((p.0 + dx, p.1 + dy), color)?;
            }
        }
        Ok(())
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if style.stroke_width() > 1 {
            return self.draw_path([from, to], style);
        }
        // A one-pixel line is `SS` parallel hairlines on the big buffer, offset across the
        // line's main direction: exact coverage, no polygon rounding.
        let (a, b) = (up(from), up(to));
        let horizontal = (b.0 - a.0).abs() >= (b.1 - a.1).abs();
        let hair = Scaled {
            color: style.color(),
            width: 1,
        };
        for k in 0..SS as i32 {
            let d = if horizontal { (0, k) } else { (k, 0) };
            self.inner
                .draw_line((a.0 + d.0, a.1 + d.1), (b.0 + d.0, b.1 + d.1), &hair)?;
        }
        Ok(())
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if fill {
            let (a, b) = (up(upper_left), up(bottom_right));
            let s = SS as i32 - 1;
            return self.inner.draw_rect(a, (b.0 + s, b.1 + s), style, true);
        }
        let (x0, y0, x1, y1) = (upper_left.0, upper_left.1, bottom_right.0, bottom_right.1);
        self.draw_line((x0, y0), (x1, y0), style)?;
        self.draw_line((x1, y0), (x1, y1), style)?;
        self.draw_line((x1, y1), (x0, y1), style)?;
        self.draw_line((x0, y1), (x0, y0), style)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        if style.stroke_width() <= 1 {
            let mut prev: Option<BackendCoord> = None;
            for p in path {
                if let Some(q) = prev {
                    self.draw_line(q, p, style)?;
                }
                prev = Some(p);
            }
            return Ok(());
        }
        let width = style.stroke_width() * SS;
        // Drop repeated points: a zero-length segment has no direction.
        let mut pts: Vec<BackendCoord> = Vec::new();
        for p in path.into_iter().map(up) {
            if pts.last() != Some(&p) {
                pts.push(p);
            }
        }
        let radius = (width as f64 / 2.0).max(1.0) as u32;
        let mut start = 0;
        for k in 1..pts.len() {
            let sharp = k + 1 < pts.len() && {
                let (a, b, c) = (pts[k - 1], pts[k], pts[k + 1]);
                let u = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
                let v = ((c.0 - b.0) as f64, (c.1 - b.1) as f64);
                let cos = (u.0 * v.0 + u.1 * v.1) / (u.0.hypot(u.1) * v.0.hypot(v.1));
                cos < 0.5
            };
            if sharp || k + 1 == pts.len() {
                let piece = &pts[start..=k];
                let poly = rasterizer::polygonize(piece, width);
                self.inner.fill_polygon(poly, &style.color())?;
                if sharp {
                    self.inner
                        .draw_circle(pts[k], radius, &style.color(), true)?;
                }
                start = k;
            }
        }
        if pts.len() == 1 {
            self.inner
                .draw_circle(pts[0], radius, &style.color(), true)?;
        }
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner
            .draw_circle(up(center), radius * SS, &scaled(style), fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert.into_iter().map(up), style)
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let Some(font) = self.font.clone() else {
            return Ok(());
        };
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let lay = layout(&font, style.size() * f64::from(SS), text);
        let pos = up(pos);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0.0,
            HPos::Center => -lay.width / 2.0,
            HPos::Right => -lay.width,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0.0,
            VPos::Center => -lay.height / 2.0,
            VPos::Bottom => -lay.height,
        };
        let trans = style.transform();
        let (w, h) = self.inner.get_size();
        for g in lay.glyphs {
            let Some(outline) = font.outline_glyph(g) else {
                continue;
            };
            let b = outline.px_bounds();
            // One integer offset per glyph: rounding each pixel's position on its own would
            // skip a row or column where the coordinate crosses zero.
            let (ox, oy) = ((b.min.x + dx).floor() as i32, (b.min.y + dy).floor() as i32);
            let mut pixels = Vec::new();
            outline.draw(|x, y, c| pixels.push((x, y, c)));
            for (x, y, c) in pixels {
                if c <= 0.0 {
                    continue;
                }
                let (lx, ly) = (ox + x as i32, oy + y as i32);
                let (tx, ty) = trans.transform(lx, ly);
                let (px, py) = (pos.0 + tx, pos.1 + ty);
                if px >= 0 && py >= 0 && (px as u32) < w && (py as u32) < h {
                    self.inner.draw_pixel(
                        (px, py),
                        BackendColor {
                            alpha: color.alpha * f64::from(c.min(1.0)),
                            rgb: color.rgb,
                        },
                    )?;
                }
            }
        }
        Ok(())
    }

    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        match &self.font {
            Some(font) => {
                let lay = layout(font, style.size(), text);
                Ok((lay.width.ceil() as u32, lay.height.ceil() as u32))
            }
            None => Ok((0, 0)),
        }
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        (iw, ih): (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        // Nearest-neighbour upscale of the source (plotters' own figures never blit).
        let mut big = Vec::with_capacity(src.len() * (SS * SS) as usize);
        for y in 0..ih as usize * SS as usize {
            let row = y / SS as usize;
            for x in 0..iw as usize * SS as usize {
                let i = (row * iw as usize + x / SS as usize) * 3;
                big.extend_from_slice(src.get(i..i + 3).unwrap_or(&[0, 0, 0]));
            }
        }
        self.inner.blit_bitmap(up(pos), (iw * SS, ih * SS), &big)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::style::text_anchor::Pos;

    #[test]
    fn downsample_averages_blocks() {
        // 2×1 logical: left block black, right block half white.
        let mut big = vec![0u8; 4 * 2 * 3];
        for (i, px) in big.chunks_exact_mut(3).enumerate() {
            let (x, y) = (i % 4, i / 4);
            if x >= 2 && y == 0 {
                px.copy_from_slice(&[255, 255, 255]);
            }
        }
        assert_eq!(downsample(&big, (2, 1)), vec![0, 0, 0, 128, 128, 128]);
    }

    /// Text anchored at its centre: every row of an "H" between its top and bottom has ink,
    /// at many sizes (rounding each pixel's position on its own once skipped the row where
    /// the coordinate crossed zero), and the ink lies within the estimated size.
    #[test]
    fn centred_text_has_no_gaps_and_fits_its_estimate() {
        super::super::style::ensure_font().unwrap();
        let (w, h) = (120u32, 120u32);
        for tenth in 100..300 {
            let size = f64::from(tenth) / 10.0;
            let mut big = vec![255u8; (w * h * SS * SS * 3) as usize];
            let font = ("sans-serif", size)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Center));
            let est = {
                let mut r = Raster::new(&mut big, (w, h));
                r.draw_text("H", &font, (60, 60)).unwrap();
                r.estimate_text_size("H", &font).unwrap()
            };
            // On the supersampled buffer, where a skipped row would show.
            let bw = w * SS;
            let ink = |x: u32, y: u32| big[((y * bw + x) * 3) as usize] < 128;
            let rows: Vec<u32> = (0..h * SS)
                .filter(|&y| (0..bw).any(|x| ink(x, y)))
                .collect();
            let (top, bottom) = (rows[0], rows[rows.len() - 1]);
            assert_eq!(
                rows.len() as u32,
                bottom - top + 1,
                "a row without ink at {size}"
            );
            assert!(top < 60 * SS && bottom > 60 * SS, "{size}");
            assert!(
                (bottom - top) / SS <= est.1,
                "{size}: {top}..{bottom} vs {est:?}"
            );
        }
    }
}
