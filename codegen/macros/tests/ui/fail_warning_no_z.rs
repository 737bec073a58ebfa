// Warnings reach the user as deprecation warnings at the warning's span; denied here, so that
// the test sees them.
#![deny(deprecated)]

tumbleweed_macros::surface! {
    surface Pillar {
        f = x^2 + y^2 - 1;
    }
}

fn main() {
    let _ = Pillar::<f64>::default();
}
