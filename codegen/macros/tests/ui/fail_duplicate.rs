// A name defined twice.
tumbleweed_macros::surface! {
    surface Hill {
        param height = 2;
        param height = 3;
        f = z - height * exp(-x^2);
    }
}

fn main() {
    let hill = Hill::<f64>::default();
    let _ = hill.height;
}
