//! Side view (Fig. 6/9): heights of the centre, the contact point and the lateral points A, B,
//! against x (the paper's view along y) and against the distance the centre has travelled,
//! which unrolls a curved path (the crater's spiral) into one profile.

use super::series::{Line, Panel, Stacked};
use super::style;
use super::{PlotInput, PlotSample};

pub(crate) fn side_view(input: &PlotInput) -> Stacked {
    let s = input.samples;
    let dist = travelled(s);
    type Pick = fn(&PlotSample) -> [f64; 3];
    let tracks: [(&str, _, bool, Pick); 4] = [
        ("centre r_s", style::CENTRE, false, |p| p.r_s),
        ("contact point r_w", style::CONTACT, false, |p| p.r_w),
        ("lateral point A", style::POINT_A, true, |p| p.a),
        ("lateral point B", style::POINT_B, true, |p| p.b),
    ];
    let lines = |by_x: bool| -> Vec<Line> {
        tracks
            .iter()
            .map(|(label, color, dashed, pick)| Line {
                label: label.to_string(),
                color: *color,
                dashed: *dashed,
                points: s
                    .iter()
                    .zip(&dist)
                    .map(|(p, d)| {
                        let r = pick(p);
                        (if by_x { r[0] } else { *d }, r[2])
                    })
                    .collect(),
            })
            .collect()
    };
    Stacked {
        title: format!("{} — side view", input.title),
        shared_x: false,
        size: (1100, 900),
        panels: vec![
            Panel {
                y_label: "height z (m)".into(),
                x_label: "x (m)   — view along y".into(),
                robust: false,
                wrapped_deg: false,
                lines: lines(true),
            },
            Panel {
                y_label: "height z (m)".into(),
                x_label: "distance travelled by the centre (m)".into(),
                robust: false,
                wrapped_deg: false,
                lines: lines(false),
            },
        ],
    }
}

/// Arc length of the centre's path at each sample; a non-finite step adds nothing, so one bad
/// sample does not poison every later distance.
fn travelled(s: &[PlotSample]) -> Vec<f64> {
    let mut out = Vec::with_capacity(s.len());
    let mut acc = 0.0;
    let mut prev: Option<[f64; 3]> = None;
    for p in s {
        if let Some(q) = prev {
            let d =
                ((p.r_s[0] - q[0]).powi(2) + (p.r_s[1] - q[1]).powi(2) + (p.r_s[2] - q[2]).powi(2))
                    .sqrt();
            if d.is_finite() {
                acc += d;
            }
        }
        if p.r_s.iter().all(|v| v.is_finite()) {
            prev = Some(p.r_s);
        }
        out.push(acc);
    }
    out
}
