// A surface without its equation.
tumbleweed_macros::surface! {
    surface Hill {
        param height = 2;
    }
}

fn main() {
    let _ = Hill::<f64>::default().height;
}
