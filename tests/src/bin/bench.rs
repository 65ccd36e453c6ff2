//! `cargo xtask bench` runs this binary in release mode: every benchmark case, one JSON
//! record each under `target/bench/`, and `docs/benchmarks.md`.
fn main() {
    tests::driver::main(tests::case::Kind::Bench)
}
