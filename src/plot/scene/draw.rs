//! Painting a built [`Scene`]: far walls and grid, mesh quads far to near, hidden then
//! visible track runs, markers, axes with non-overlapping tick labels, the legend column.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::super::series::{draw_legend, Line};
use super::super::style::{self, mix, nice_ticks, tick_label, FONT};
use super::super::{draw_err, Figure};
use super::{height_colour, Scene, LEGEND_W, WIDTH};

fn px(p: (f64, f64)) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
}

impl Figure for Scene {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = draw_err;
        root.draw(&Text::new(
            self.title.clone(),
            ((WIDTH - LEGEND_W) as i32 / 2, 22),
            (FONT, style::TITLE_SIZE)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(e)?;
        for w in &self.walls {
            root.draw(&Polygon::new(
                w.iter().map(|p| px(*p)).collect::<Vec<_>>(),
                RGBColor(246, 246, 246),
            ))
            .map_err(e)?;
        }
        for l in &self.grid_lines {
            root.draw(&PathElement::new(
                vec![px(l[0]), px(l[1])],
                style::GRID.stroke_width(1),
            ))
            .map_err(e)?;
        }
        for w in &self.walls {
            let mut ring: Vec<_> = w.iter().map(|p| px(*p)).collect();
            ring.push(ring[0]);
            root.draw(&PathElement::new(
                ring,
                RGBColor(170, 170, 170).stroke_width(1),
            ))
            .map_err(e)?;
        }
        for q in &self.quads {
            let pts: Vec<(i32, i32)> = q.pts.iter().map(|p| px(*p)).collect();
            root.draw(&Polygon::new(pts.clone(), q.fill.filled()))
                .map_err(e)?;
            let mut ring = pts;
            ring.push(ring[0]);
            root.draw(&PathElement::new(ring, q.edge.stroke_width(1)))
                .map_err(e)?;
        }
        // Hidden parts first (faint, dashed), then the visible ones on top.
        for pass_visible in [false, true] {
            for t in &self.tracks {
                for (vis, run) in &t.runs {
                    if *vis != pass_visible || run.is_empty() {
                        continue;
                    }
                    let pts: Vec<(i32, i32)> = run.iter().map(|p| px(*p)).collect();
                    if *vis {
                        root.draw(&PathElement::new(pts, t.color.stroke_width(t.width)))
                            .map_err(e)?;
                    } else {
                        let faint = mix(t.color, WHITE, 0.45);
                        root.draw(&DashedPathElement::new(pts, 6, 5, faint.stroke_width(1)))
                            .map_err(e)?;
                    }
                }
            }
        }
        for m in &self.markers {
            let at = px(m.at);
            if m.end {
                root.draw(&Rectangle::new(
                    [(at.0 - 6, at.1 - 6), (at.0 + 6, at.1 + 6)],
                    m.color.filled(),
                ))
                .map_err(e)?;
                root.draw(&Rectangle::new(
                    [(at.0 - 6, at.1 - 6), (at.0 + 6, at.1 + 6)],
                    BLACK.stroke_width(1),
                ))
                .map_err(e)?;
            } else {
                root.draw(&Circle::new(at, 7, WHITE.filled())).map_err(e)?;
                root.draw(&Circle::new(at, 7, m.color.stroke_width(3)))
                    .map_err(e)?;
            }
        }
        self.draw_axes(root)?;
        self.draw_legend_column(root)?;
        if let Some(note) = &self.note {
            root.draw(&Text::new(
                note.clone(),
                ((WIDTH - LEGEND_W) as i32 / 2, 60),
                (FONT, style::LABEL_SIZE)
                    .into_font()
                    .color(&style::MUTED_TEXT)
                    .pos(Pos::new(HPos::Center, VPos::Top)),
            ))
            .map_err(e)?;
        }
        Ok(())
    }
}

impl Scene {
    fn draw_axes<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = draw_err;
        let tick_font = (FONT, style::TICK_SIZE).into_font().color(&BLACK);
        let title_font = (FONT, style::LABEL_SIZE).into_font().color(&BLACK);
        // Tick labels that would overlap one already placed are left out; z goes first, so
        // at the corner it shares with y its labels win.
        let mut placed: Vec<[f64; 4]> = Vec::new();
        for a in self.axes.iter().rev() {
            root.draw(&PathElement::new(
                vec![px(a.edge[0]), px(a.edge[1])],
                style::AXIS.stroke_width(1),
            ))
            .map_err(e)?;
            let anchor = anchor_for(a.out);
            for (p, label) in &a.ticks {
                let tip = (p.0 + 7.0 * a.out.0, p.1 + 7.0 * a.out.1);
                root.draw(&PathElement::new(
                    vec![px(*p), px(tip)],
                    style::AXIS.stroke_width(1),
                ))
                .map_err(e)?;
                let at = (p.0 + 12.0 * a.out.0, p.1 + 12.0 * a.out.1);
                let bx = label_box(at, label, style::TICK_SIZE, anchor);
                if placed.iter().any(|q| overlaps(q, &bx)) {
                    continue;
                }
                placed.push(bx);
                root.draw(&Text::new(label.clone(), px(at), tick_font.pos(anchor)))
                    .map_err(e)?;
            }
            let at = (a.mid.0 + 52.0 * a.out.0, a.mid.1 + 52.0 * a.out.1);
            let font = title_font.pos(Pos::new(HPos::Center, VPos::Center));
            if a.out.0 < -0.9 {
                // The z axis title reads upwards beside its tick labels.
                root.draw(&Text::new(
                    a.title.clone(),
                    px((at.0 - 20.0, at.1)),
                    font.transform(FontTransform::Rotate270),
                ))
                .map_err(e)?;
            } else {
                root.draw(&Text::new(a.title.clone(), px(at), font))
                    .map_err(e)?;
            }
        }
        Ok(())
    }

    fn draw_legend_column<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), String> {
        let e = draw_err;
        let x0 = (WIDTH - LEGEND_W) as i32;
        let area = root
            .clone()
            .shrink((x0, 90), (LEGEND_W, self.size.1.saturating_sub(90)));
        // Tracks are painted A, B, contact, centre (the centre on top); listed centre first.
        let lines: Vec<Line> = [3, 2, 0, 1]
            .iter()
            .filter_map(|&i| self.tracks.get(i))
            .map(|t| Line {
                label: t.label.to_string(),
                color: t.color,
                dashed: false,
                points: vec![],
            })
            .collect();
        draw_legend(&area, &lines)?;
        let font = (FONT, style::LEGEND_SIZE).into_font().color(&BLACK);
        let left = Pos::new(HPos::Left, VPos::Center);
        let mut y = 22 + 28 * lines.len() as i32 + 10;
        area.draw(&DashedPathElement::new(
            vec![(8, y), (48, y)],
            6,
            5,
            RGBColor(140, 140, 140).stroke_width(1),
        ))
        .map_err(e)?;
        area.draw(&Text::new("hidden by the surface", (58, y), font.pos(left)))
            .map_err(e)?;
        y += 30;
        area.draw(&Circle::new((28, y), 7, style::CENTRE.stroke_width(3)))
            .map_err(e)?;
        area.draw(&Text::new("start", (58, y), font.pos(left)))
            .map_err(e)?;
        y += 28;
        area.draw(&Rectangle::new(
            [(22, y - 6), (34, y + 6)],
            style::CENTRE.filled(),
        ))
        .map_err(e)?;
        area.draw(&Text::new("end", (58, y), font.pos(left)))
            .map_err(e)?;

        // Colour bar of the surface height (unshaded colour map).
        y += 50;
        area.draw(&Text::new("surface height z (m)", (8, y), font.pos(left)))
            .map_err(e)?;
        let (bar_top, bar_h) = (y + 20, 260);
        let steps = 64;
        for k in 0..steps {
            let t0 = bar_top + bar_h * k / steps;
            let t1 = bar_top + bar_h * (k + 1) / steps;
            let c = height_colour(1.0 - (k as f64 + 0.5) / steps as f64);
            area.draw(&Rectangle::new([(12, t0), (40, t1)], c.filled()))
                .map_err(e)?;
        }
        area.draw(&Rectangle::new(
            [(12, bar_top), (40, bar_top + bar_h)],
            style::AXIS.stroke_width(1),
        ))
        .map_err(e)?;
        let zr = self.z_range;
        let ticks = nice_ticks(zr, 5);
        let step = if ticks.len() >= 2 {
            ticks[1] - ticks[0]
        } else {
            1.0
        };
        for z in ticks {
            let yy = bar_top + ((zr.hi - z) / zr.span() * bar_h as f64).round() as i32;
            area.draw(&PathElement::new(
                vec![(40, yy), (46, yy)],
                style::AXIS.stroke_width(1),
            ))
            .map_err(e)?;
            area.draw(&Text::new(
                tick_label(z, step),
                (52, yy),
                (FONT, style::TICK_SIZE).into_font().color(&BLACK).pos(left),
            ))
            .map_err(e)?;
        }
        Ok(())
    }
}

/// Estimated screen box `[x0, y0, x1, y1]` of a label (DejaVu Sans digits are 0.64 em wide),
/// with a few pixels of air.
fn label_box(at: (f64, f64), text: &str, size: f64, anchor: Pos) -> [f64; 4] {
    let w = 0.64 * size * text.chars().count() as f64 + 6.0;
    let h = size + 4.0;
    let x0 = match anchor.h_pos {
        HPos::Left => at.0,
        HPos::Center => at.0 - w / 2.0,
        HPos::Right => at.0 - w,
    };
    let y0 = match anchor.v_pos {
        VPos::Top => at.1,
        VPos::Center => at.1 - h / 2.0,
        VPos::Bottom => at.1 - h,
    };
    [x0, y0, x0 + w, y0 + h]
}

fn overlaps(a: &[f64; 4], b: &[f64; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// Text anchor for a label placed in screen direction `out` from its point.
fn anchor_for(out: (f64, f64)) -> Pos {
    let h = if out.0 > 0.35 {
        HPos::Left
    } else if out.0 < -0.35 {
        HPos::Right
    } else {
        HPos::Center
    };
    let v = if out.1 > 0.35 {
        VPos::Top
    } else if out.1 < -0.35 {
        VPos::Bottom
    } else {
        VPos::Center
    };
    Pos::new(h, v)
}
