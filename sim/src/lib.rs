//! brAIIn's simulator and tools: a headless world that stands in for the Spring engine, the thesis'
//! experiments, and the real-engine match runner behind the `braiin` command.

pub mod attack;
pub mod bench;
pub mod economy;
pub mod engine;
pub mod experiments;
pub mod install;
pub mod plot;
pub mod policy;
pub mod qtable;
pub mod scenario;
pub mod timed;
pub mod train;
pub mod train_world;
pub mod world;
