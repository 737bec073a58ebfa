// Lets defined in terms of each other.
tumbleweed_macros::surface! {
    surface Loop {
        let a = b + x;
        let b = a * 2;
        f = z - a;
    }
}

fn main() {
    let _ = Loop::<f64>::default();
}
