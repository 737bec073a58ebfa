// A param's default must be a constant.
tumbleweed_macros::surface! {
    surface Hill {
        param a = x;
        f = z - a;
    }
}

fn main() {
    let _ = Hill::<f64>::default().a;
}
