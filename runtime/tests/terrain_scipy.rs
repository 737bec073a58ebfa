//! The runtime's spline against SciPy: `RectBivariateSpline(x, y, h, kx=3, ky=3, s=0)` on three
//! grids (13 × 9, 4 × 5, 6 × 4), at every node and at 1100 random points, values and first and
//! second derivatives, to 1e-9 relative. The reference values come from
//! `scripts/spline-reference.py` (committed as `tests/data/scipy_spline.txt`).

use tumbleweed_runtime::terrain::{fit_in_place, BicubicSpline};

struct Case {
    nx: usize,
    ny: usize,
    dx: f64,
    dy: f64,
    heights: Vec<f64>,
    points: Vec<[f64; 8]>,
}

fn cases() -> Vec<Case> {
    let text = include_str!("data/scipy_spline.txt");
    let mut cases: Vec<Case> = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let mut words = line.split_whitespace();
        let kind = words.next().expect("every record starts with its kind");
        let numbers: Vec<f64> = words.map(|w| w.parse().expect("a number")).collect();
        match kind {
            "grid" => cases.push(Case {
                nx: numbers[0] as usize,
                ny: numbers[1] as usize,
                dx: numbers[2],
                dy: numbers[3],
                heights: Vec::new(),
                points: Vec::new(),
            }),
            "h" => cases.last_mut().expect("a grid first").heights = numbers,
            "p" => cases
                .last_mut()
                .expect("a grid first")
                .points
                .push(numbers.try_into().expect("8 numbers per point")),
            other => panic!("unknown record {other}"),
        }
    }
    cases
}

#[test]
fn agrees_with_scipy_rect_bivariate_spline() {
    let cases = cases();
    assert_eq!(cases.len(), 3);
    let mut compared = 0;
    let mut worst: f64 = 0.0;
    for case in &cases {
        let mut c = case.heights.clone();
        fit_in_place(&mut c, case.nx, case.ny);
        let s = BicubicSpline::new(case.nx, case.ny, case.dx, case.dy, c).unwrap();
        // The scale of each quantity over the grid, for a relative comparison.
        let mut scale = [0.0f64; 6];
        for p in &case.points {
            for q in 0..6 {
                scale[q] = scale[q].max(p[2 + q].abs());
            }
        }
        for p in &case.points {
            let e = s.eval(p[0], p[1]);
            let ours = [e.h, e.hx, e.hy, e.hxx, e.hxy, e.hyy];
            for q in 0..6 {
                let err = (ours[q] - p[2 + q]).abs() / scale[q].max(1.0);
                worst = worst.max(err);
                assert!(
                    err < 1e-9,
                    "{}×{} at ({}, {}): quantity {q} is {} here, {} in SciPy",
                    case.nx,
                    case.ny,
                    p[0],
                    p[1],
                    ours[q],
                    p[2 + q]
                );
            }
            compared += 1;
        }
    }
    println!("{compared} points, largest relative difference {worst:.2e}");
    assert!(compared >= 1000 + 13 * 9 + 20 + 24);
}
