//! The `libSkirmishAI.so` the Spring engine loads: the C entry points (`init`, `release`,
//! `handleEvent`, `getLevelOfSupportFor`) over the AI of `braiin-ai`.
//!
//! This crate is only the engine boundary: [`ffi`] decodes the engine's events, wraps its callback
//! table as a safe `braiin_ai::game::Game` and catches every panic before it could reach the engine.
//! It is the one crate of the AI with `unsafe` code, besides the raw declarations in `spring-ai-sys`.

#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]

mod ffi;

// The AI's modules under the paths the boundary code names them by.
use braiin_ai::{ai, game, SHORT_NAME, VERSION};
