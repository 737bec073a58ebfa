// Two surfaces and a helper fn inline; the generated types work for f64 and f32.
use tumbleweed_runtime::nalgebra::Vector3;
use tumbleweed_runtime::{Surface, SurfaceParams};

tumbleweed_macros::surface! {
    /// Martian crater.
    surface Crater {
        param depth = 1.5;
        param radius = 30;
        f = z + exp(depth * (1 - (x / radius)^2 - (y / radius)^2));
    }

    fn blend(s, centre, width) = 0.5 * (1 + tanh((s - centre) / width));

    /// Hill into a wave field.
    surface WaveField {
        let g1 = (40 - x) / 3;
        let g2 = (sin(x / 2) + sin(2 * y)) / 4;
        let h1 = blend(x, 40, 8);
        let h2 = blend(x, 80, 8);
        f = z - (1 - h1) * g1 - (h1 - h2) * g2;
    }
}

fn main() {
    let crater = Crater::<f64>::default();
    assert_eq!((crater.depth, crater.radius), (1.5, 30.0));
    let p = Vector3::new(-40.0, 40.0, 0.5);
    let e = crater.eval(&p);
    let h = (1.5f64 * (1.0 - 2.0 * (40.0f64 / 30.0).powi(2))).exp();
    assert!((e.f - (0.5 + h)).abs() < 1e-14);
    assert!((e.grad.x - h * 1.5 * (80.0 / 900.0)).abs() < 1e-14);
    assert_eq!(e.grad.z, 1.0);
    assert!((e.hessian - e.hessian.transpose()).norm() == 0.0);
    assert_eq!(crater.param_name(1), "radius");

    let mut deeper = Crater::<f64> { depth: 2.0, ..Default::default() };
    deeper.set_param_value(1, 10.0);
    assert_eq!(deeper.radius, 10.0);

    let w = WaveField::<f32>::default();
    let v = w.value(&Vector3::new(0.0f32, -1.0, 0.0));
    // At x = 0: h1 = (1 + tanh(-5)) / 2 ≈ 4.5e-5 and h2 ≈ 0, so f ≈ -(40/3) (1 - h1).
    let h1 = 0.5 * (1.0 + (-5.0f32).tanh());
    assert!((v + 40.0 / 3.0 * (1.0 - h1)).abs() < 1e-4, "{v}");
}
