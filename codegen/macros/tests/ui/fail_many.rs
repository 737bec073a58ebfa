// Every error is reported, each once, at its own token.
tumbleweed_macros::surface! {
    surface A {
        f = z + radus;
    }
    surface B {
        let h = sine(x);
        f = z - h;
    }
}

fn main() {
    let _ = (A::<f64>::default(), B::<f64>::default());
}
