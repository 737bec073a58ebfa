// `**` is not the power operator.
tumbleweed_macros::surface! {
    surface Bowl {
        f = z - x**2;
    }
}

fn main() {
    let _ = Bowl::<f64>::default();
}
