//! The shipped terrains (`surfaces/*.surf`) compile without warnings, one surface per file
//! named after the file, and are terrains a sphere of radius r = 1 m can roll on: no hollow
//! curves more than 1/r (SPEC section 2), checked on a grid over the region the scenarios use.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use tumbleweed_codegen::compile;
use tumbleweed_codegen::diff::derivatives;
use tumbleweed_codegen::eval::evaluate;
use tumbleweed_codegen::ir::SurfaceIr;

fn shipped() -> Vec<(PathBuf, SurfaceIr)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../surfaces");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("surfaces/ exists")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "surf"))
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|path| {
            let src = std::fs::read_to_string(&path).expect("read .surf");
            let name = path.display().to_string();
            let c = compile(&src, &name).unwrap_or_else(|e| panic!("{}", e.render(&src)));
            assert!(
                c.warnings.is_empty(),
                "{}",
                tumbleweed_codegen::Diagnostics(c.warnings).render(&src)
            );
            assert_eq!(c.surfaces.len(), 1, "{name}: one surface per file");
            let ir = c.surfaces.into_iter().next().expect("one surface");
            (path, ir)
        })
        .collect()
}

#[test]
fn every_file_is_one_documented_surface_named_like_the_file() {
    let all = shipped();
    let stems: Vec<String> = all
        .iter()
        .map(|(p, _)| {
            p.file_stem()
                .and_then(|s| s.to_str())
                .expect("UTF-8 name")
                .to_owned()
        })
        .collect();
    for ((_, ir), stem) in all.iter().zip(&stems) {
        assert_eq!(&ir.name.to_lowercase(), stem);
        assert!(!ir.doc.is_empty(), "{stem} has no doc comment");
    }
    for required in ["bowl", "crater", "incline", "plane", "wavefield"] {
        assert!(
            stems.iter().any(|s| s == required),
            "missing surfaces/{required}.surf"
        );
    }
    assert!(stems.len() >= 7, "at least two terrains of our own design");
}

/// The largest curvature of a hollow of the surface through `p`: minus the most negative
/// eigenvalue of (1 − n nᵀ) H (1 − n nᵀ) / ‖∇f‖ (`1 + Q` of SPEC section 3 turns singular
/// when it reaches 1/r).
fn hollow_curvature(grad: Vector3<f64>, hessian: Matrix3<f64>) -> f64 {
    let norm = grad.norm();
    let n = grad / norm;
    let p = Matrix3::identity() - n * n.transpose();
    let k = p * hessian * p / norm;
    let eig = SymmetricEigen::new(k);
    (-eig.eigenvalues.min()).max(0.0)
}

#[test]
fn hollows_curve_less_than_the_rover() {
    // The largest hollow curvature allowed per surface (1/m); the rover's radius is 1 m.
    let limit = |name: &str| match name {
        // SPEC section 2: its sin(2y)/4 troughs curve by (h1 − h2)/‖∇f‖ ≤ 1 /m: it only just
        // qualifies (0.986 at most on a 0.05 × 0.01 m grid; 0.977 on the grid below).
        "WaveField" => 1.0,
        _ => 0.5,
    };
    for (path, ir) in shipped() {
        let mut graph = ir.graph.clone();
        let d = derivatives(&mut graph, ir.f);
        let params: Vec<f64> = ir.params.iter().map(|p| p.default).collect();
        let mut worst = (0.0f64, [0.0; 2]);
        for i in 0..=180 {
            for j in 0..=120 {
                let (x, y) = (-60.0 + i as f64, -60.0 + j as f64);
                let v = evaluate(&graph, [x, y, 0.0], &params);
                let [_, gx, gy, gz, hxx, hxy, hxz, hyy, hyz, hzz] =
                    d.outputs().map(|id| v[id.index()]);
                let h = Matrix3::new(hxx, hxy, hxz, hxy, hyy, hyz, hxz, hyz, hzz);
                let k = hollow_curvature(Vector3::new(gx, gy, gz), h);
                if k > worst.0 {
                    worst = (k, [x, y]);
                }
            }
        }
        println!(
            "{}: largest hollow curvature {:.4} /m at {:?}",
            ir.name, worst.0, worst.1
        );
        assert!(
            worst.0 < limit(&ir.name),
            "{}: hollow curvature {} at {:?}",
            path.display(),
            worst.0,
            worst.1
        );
    }
}
