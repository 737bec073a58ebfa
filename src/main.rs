//! The `tumbleweed` command-line program.

fn main() {
    println!("tumbleweed {}", env!("CARGO_PKG_VERSION"));
}
