//! The terrain compiler (language → expression graph → Rust).
