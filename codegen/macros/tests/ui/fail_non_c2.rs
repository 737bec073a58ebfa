// abs is rejected, saying why.
tumbleweed_macros::surface! {
    surface Ridge {
        f = z + abs(x);
    }
}

fn main() {
    let _ = Ridge::<f64>::default();
}
