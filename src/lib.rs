//! brAIIn: a reinforcement-learning Skirmish AI for the Spring RTS engine.
//!
//! Layers, outermost first: `ffi` (the only module with `unsafe`: the C entry points the engine calls
//! and a safe wrapper over its callback table), [`game`] (the narrow [`game::Game`] interface that the
//! engine wrapper and the simulator both implement), and [`ai`] (the AI itself, which sees only
//! `Game`). The learning algorithms live in the separate crate `braiin-learn`, which knows nothing of
//! Spring.

#![deny(unsafe_code)]

pub mod ai;
#[allow(unsafe_code)]
mod ffi;
pub mod game;

/// The C types of Spring's Skirmish AI interface as Rust sees them (generated from
/// `spring-headers/`), for Rust programs that host the AI library, such as the tests' fake engine.
pub use ffi::bindings as spring_abi;

/// The AI's version, from Cargo.toml: the one source of truth, written into the installed AIInfo.lua.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The AI's short name, as the engine and lobbies know it.
pub const SHORT_NAME: &str = "BrAIIn";

/// The engine-facing info file (AIInfo.lua), installed with `@VERSION@` replaced by [`VERSION`].
pub const AI_INFO_LUA: &str = include_str!("../AIInfo.lua");

/// The lobby options file (AIOptions.lua), installed as is.
pub const AI_OPTIONS_LUA: &str = include_str!("../AIOptions.lua");
