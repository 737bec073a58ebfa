// A helper fn called with the wrong number of arguments.
tumbleweed_macros::surface! {
    fn blend(s, centre, width) = 0.5 * (1 + tanh((s - centre) / width));

    surface Step {
        f = z - blend(x, 40);
    }
}

fn main() {
    let _ = Step::<f32>::default();
}
