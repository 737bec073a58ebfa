// Division by a literal zero.
tumbleweed_macros::surface! {
    surface Broken {
        f = z - x / (2 - 2);
    }
}

fn main() {
    let _ = Broken::<f64>::default();
}
