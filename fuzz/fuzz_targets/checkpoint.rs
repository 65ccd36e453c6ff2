//! libFuzzer target `checkpoint`: `tests::fuzz::checkpoint` under the checks of `tests::fuzz::check`.
#![no_main]

use tests::fuzz::BudgetAlloc;

#[global_allocator]
static ALLOC: BudgetAlloc = BudgetAlloc::new();

libfuzzer_sys::fuzz_target!(|data: &[u8]| tests::fuzz::fuzz_one("checkpoint", data, &ALLOC));
