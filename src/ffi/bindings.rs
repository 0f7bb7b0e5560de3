//! The raw declarations of the engine's interface, from `spring-ai-sys`.

pub use spring_ai_sys::*;
