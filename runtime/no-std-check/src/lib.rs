//! Built alone (`cargo build -p tumbleweed-no-std-check`), this proves that the runtime
//! compiles without `std`.
#![no_std]

use nalgebra::{Matrix3, Vector3};
use tumbleweed_runtime::{Surface, SurfaceEval};

/// The plane `z = 0`.
#[derive(Debug, Clone, Copy)]
pub struct Plane;

impl Surface<f32> for Plane {
    fn eval(&self, p: &Vector3<f32>) -> SurfaceEval<f32> {
        SurfaceEval {
            f: p.z,
            grad: Vector3::z(),
            hessian: Matrix3::zeros(),
        }
    }
    fn value(&self, p: &Vector3<f32>) -> f32 {
        p.z
    }
}

/// Evaluates the surface through the runtime's trait, so the trait is used without std.
pub fn height(p: [f32; 3]) -> f32 {
    Plane.value(&Vector3::from(p))
}
