//! libFuzzer target `run_state`: `tests::fuzz::run_state` under the checks of `tests::fuzz::check`.
#![no_main]

use cap::Cap;
use std::alloc::System;

#[global_allocator]
static ALLOC: Cap<System> = Cap::new(System, usize::MAX);

libfuzzer_sys::fuzz_target!(|data: &[u8]| tests::fuzz::fuzz_one("run_state", data, &ALLOC));
