// A forgotten `;`: the error points at the end of the statement.
tumbleweed_macros::surface! {
    surface Hill {
        param height = 2
        f = z - height * exp(-x^2);
    }
}

fn main() {
    let _ = Hill::<f64>::default().height;
}
