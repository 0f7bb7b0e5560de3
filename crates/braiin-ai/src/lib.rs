//! brAIIn's AI: everything it knows and decides, seeing whoever runs it only through [`game::Game`].
//!
//! Two hosts run it: the real engine (the `braiin` cdylib's `ffi` module wraps the engine's callback
//! table as a [`game::Game`] and feeds decoded events to a [`Player`]) and the simulator (which
//! implements [`game::Game`] itself). The learning algorithms live in `braiin-learn`, which knows
//! nothing of Spring.

#![forbid(unsafe_code)]

pub mod ai;
pub mod combat;
pub mod game;
pub mod game_file;
pub mod log_lines;
mod player;
pub mod scripted;
pub mod trace;

pub use player::Player;

/// The AI's version, from Cargo.toml: the one source of truth, written into the installed AIInfo.lua.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The AI's short name, as the engine and lobbies know it.
pub const SHORT_NAME: &str = "BrAIIn";

/// The engine-facing info file (AIInfo.lua), installed with `@VERSION@` replaced by [`VERSION`].
pub const AI_INFO_LUA: &str = include_str!("../../../AIInfo.lua");

/// The lobby options file (AIOptions.lua), installed as is.
pub const AI_OPTIONS_LUA: &str = include_str!("../../../AIOptions.lua");

/// The text of a panic payload (`&str` or `String`; anything else has no message).
pub fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}
