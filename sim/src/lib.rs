//! brAIIn's simulators: hosts that stand in for the Spring engine, so the whole AI and its learners
//! run, are tested and are trained without it.
//!
//! - [`ai_options`]: the `[TEAM:]KEY=VALUE` AI options both `braiin match` and `braiin simulate` take.
//! - [`economy`]: the shared metal/energy economy (continuous rates between events).
//! - [`scenario`]: the numbers of a simulated game (BA-like by default, overridable from a file).
//! - [`base`]: the event-driven base of the thesis' chapters 3 and 4 (builders choosing actions).
//! - [`world`]: the frame-stepped world: whole games of the test game through the AI's `Game` seam.
//! - [`battle`]: chapter 5's attack battles, fought out fast.
//! - [`testgame`]: the test game's name and map layout, shared with the real-engine harness.

#![forbid(unsafe_code)]

pub mod ai_options;
pub mod base;
pub mod battle;
pub mod economy;
pub mod scenario;
pub mod testgame;
pub mod world;
