// Two equations.
tumbleweed_macros::surface! {
    surface Hill {
        f = z - exp(-x^2);
        f = z;
    }
}

fn main() {
    let _ = Hill::<f64>::default();
}
