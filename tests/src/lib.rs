//! Cross-crate integration tests live in `tests/tests/`; this library only checks that the
//! README's example compiles and runs.

#[doc = include_str!("../../README.md")]
pub mod readme {}
