//! The PNG backend: plotters' RGB bitmap backend with two of its drawing routines replaced.
//!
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

pub(crate) struct Raster<'a> {
    inner: BitMapBackend<'a>,
    font: Option<FontRef<'static>>,
}

impl<'a> Raster<'a> {
    pub fn new(buf: &'a mut [u8], size: (u32, u32)) -> Raster<'a> {
        Raster {
            inner: BitMapBackend::with_buffer(buf, size),
            font: FontRef::try_from_slice(FONT_BYTES).ok(),
        }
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
        self.inner.get_size()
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
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let width = style.stroke_width();
        if width <= 1 || style.color().alpha == 0.0 {
            return self.inner.draw_path(path, style);
        }
        // Drop repeated points: a zero-length segment has no direction.
        let mut pts: Vec<BackendCoord> = Vec::new();
        for p in path {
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
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let Some(font) = self.font.clone() else {
            return self.inner.draw_text(text, style, pos);
        };
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let lay = layout(&font, style.size(), text);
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
        let (w, h) = self.get_size();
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
            None => self.inner.estimate_text_size(text, style),
        }
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        (iw, ih): (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, (iw, ih), src)
    }
}
