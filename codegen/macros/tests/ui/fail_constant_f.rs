// An f that depends on no coordinate.
tumbleweed_macros::surface! {
    surface Nothing {
        f = 1;
    }
}

fn main() {
    let _ = Nothing::<f64>::default();
}
