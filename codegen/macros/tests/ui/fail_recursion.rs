// A recursive fn (fns are inlined).
tumbleweed_macros::surface! {
    fn fact(n) = n * fact(n - 1);

    surface Hill {
        f = z - fact(x);
    }
}

fn main() {
    let _ = Hill::<f64>::default();
}
