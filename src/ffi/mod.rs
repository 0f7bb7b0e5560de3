//! The engine boundary: the C entry points the Spring engine calls, the decoding of its events and
//! a safe wrapper over its callback table. The only module of the crate with `unsafe` code.
//!
//! Layout: [`bindings`] (generated from `spring-headers/`), [`exports`] (the four exported
//! functions and the per-instance state), [`events`] (raw event structs to [`crate::game::Event`]),
//! [`engine`] (`EngineGame`, the callback table behind [`crate::game::Game`]) and [`logger`] (the
//! `log` backend that writes into the engine's log).

pub mod bindings;
mod engine;
mod events;
mod exports;
mod logger;
