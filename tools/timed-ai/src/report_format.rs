//! The timing wrapper's report line, shared word for word by the wrapper that writes it and by
//! `braiin cost` (crate braiin-harness) that reads it: the harness includes this file as a module.

/// Every report line starts with this (after the engine's own prefix).
pub const LINE_TAG: &str = "timed-ai ";
/// Before the wall-clock figures.
pub const WALL_MARKER: &str = "handleEvent time per frame:";
/// Before the thread CPU time figures.
pub const CPU_MARKER: &str = "thread CPU time per frame:";
/// Before the time of the init call.
pub const INIT_MARKER: &str = "init call";
