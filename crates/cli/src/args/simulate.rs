//! `braiin simulate`: a game in the frame-stepped simulator.

use super::{options_args, value_enum};
use std::path::PathBuf;

value_enum! {
    /// Who plays a team, for configurations built from the command line.
    pub enum PlayerKind => braiin_sim::world::PlayerKind {
        /// brAIIn itself (`braiin_ai::ai::Ai`).
        Braiin,
        /// The scripted opponent: a small defended base.
        Scripted,
        /// The scripted opponent that also attacks the enemy start in waves of eight light kbots.
        Attacker,
        /// Does nothing (like NullAI).
        Idle,
    }
}

options_args! {
    /// Arguments of `braiin simulate`.
    pub struct SimulateArgs => braiin_sim::world::SimulateOptions {
        /// Time limit in game minutes.
        #[arg(long, default_value_t = 20.0)]
        pub minutes: f64,
        /// Chooses the start positions (as `braiin match --seed`); the same seed plays the same game.
        #[arg(long, default_value_t = 1)]
        pub seed: u64,
        /// Who plays team 0.
        #[arg(long, value_enum, default_value_t = PlayerKind::Braiin)]
        pub player: PlayerKind,
        /// Who plays team 1.
        #[arg(long, value_enum, default_value_t = PlayerKind::Scripted)]
        pub opponent: PlayerKind,
        /// Map side in map squares (8 elmos each; a multiple of 128, the real-engine test map is
        /// 256); the test game's map only.
        #[arg(long, default_value_t = braiin_sim::world::DEFAULT_MAP_SQUARES)]
        pub map_size: u32,
        /// Play the game of this game file (`braiin dump-game`) instead of the built-in test game.
        #[arg(long)]
        pub game: Option<PathBuf>,
        /// A team's side, `TEAM:COMMANDER` (the start commander's def name, e.g. `1:corcom`, or
        /// its index among the game's commanders); repeatable. Default: team i plays the i-th
        /// commander.
        #[arg(long = "side", value_name = "TEAM:COMMANDER")]
        pub sides: Vec<String>,
        /// The writable data dir brAIIn players get (`Game::data_dir`: their learned tables live
        /// there across games); none by default.
        #[arg(long)]
        pub data_dir: Option<PathBuf>,
        /// A lobby option for brAIIn players, `[TEAM:]KEY=VALUE` (e.g. `learning=off`,
        /// `1:builder_policy=rule`); without a team for both; repeatable.
        #[arg(
            long = "ai-option",
            value_name = "[TEAM:]KEY=VALUE",
            value_parser = braiin_sim::ai_options::parse_ai_option
        )]
        pub ai_options: Vec<braiin_sim::ai_options::AiOption>,
        /// Print the summary as JSON.
        #[arg(long)]
        pub json: bool,
    }
}
