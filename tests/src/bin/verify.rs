//! `cargo xtask verify` runs this binary in release mode: every verification case at full
//! size, one JSON record each under `target/verify/`, and `docs/verification.md`.
fn main() {
    tests::driver::main(tests::case::Kind::Verify)
}
