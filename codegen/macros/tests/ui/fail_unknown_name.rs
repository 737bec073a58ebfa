// A typo: one error with a suggestion, and no cascade at the use of the type below.
use tumbleweed_runtime::nalgebra::Vector3;
use tumbleweed_runtime::Surface;

tumbleweed_macros::surface! {
    surface Crater {
        param depth = 1.5;
        param radius = 30;
        f = z + exp(depth * (1 - (x / radus)^2 - (y / radius)^2));
    }
}

fn main() {
    let crater = Crater::<f64> { depth: 2.0, ..Default::default() };
    let _ = crater.eval(&Vector3::zeros());
}
