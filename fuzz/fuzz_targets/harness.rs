//! Fuzz target `harness`: the sample-dump and child-answer parsers of the harness; see
//! `fuzz/checks.rs` for what is checked, and docs/fuzzing.md.
#![no_main]

#[path = "../checks.rs"]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::harness(data));
