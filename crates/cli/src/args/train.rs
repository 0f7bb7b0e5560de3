//! `braiin train` and `braiin train-world`.

use super::options_args;
use super::simulate::PlayerKind;
use std::path::PathBuf;

options_args! {
    pub struct TrainArgs => braiin_experiments::train::TrainOptions {
        /// Output directory.
        #[arg(long, default_value = "out/train")]
        pub out: PathBuf,
        /// Learning episodes (each: the builders build the goal's labs).
        #[arg(long, default_value_t = 100_000)]
        pub episodes: usize,
        /// Builders in the simulated team.
        #[arg(long, default_value_t = braiin_experiments::train::MAX_COUNTED_BUILDERS)]
        pub builders: usize,
        #[arg(long, default_value_t = 1)]
        pub seed: u64,
        /// Scenario file (TOML or JSON) overriding the built-in ch. 4 scenario.
        #[arg(long)]
        pub scenario: Option<PathBuf>,
        /// Exponential smoothing factor of the plotted curve.
        #[arg(long, default_value_t = 0.02)]
        pub smoothing: f64,
    }
}

options_args! {
    /// Arguments of `braiin train-world`.
    pub struct TrainWorldArgs => braiin_experiments::train_world::TrainWorldOptions {
        /// Training games (2,048: enough for the builders' table to overrule the rule somewhere,
        /// since 95% of its starts are the rule's own).
        #[arg(long, default_value_t = 2048)]
        pub games: u32,
        /// Time limit of every game, in game minutes.
        #[arg(long, default_value_t = 20.0)]
        pub minutes: f64,
        /// Opponents, played in turn (repeatable).
        #[arg(long = "opponent", value_enum, default_values_t = [PlayerKind::Scripted, PlayerKind::Attacker])]
        pub opponents: Vec<PlayerKind>,
        /// Seed of the first training game; game k plays seed SEED + k (start positions and map).
        #[arg(long, default_value_t = 1)]
        pub seed: u64,
        /// Evaluate every this many training games (and always before the first and after the last).
        #[arg(long, default_value_t = 512)]
        pub eval_every: u32,
        /// Held-out games per opponent and builders' policy at each evaluation (seeds from 1000001).
        #[arg(long, default_value_t = 32)]
        pub eval_games: u32,
        /// Exploration while training (the AI's `epsilon` option; 0.3: with 0.1 too few actions
        /// besides the rule's were tried for the table to overrule it anywhere that held up).
        #[arg(long, default_value_t = 0.3)]
        pub epsilon: f64,
        /// Who decides for the builders in the training games (`learned` or `rule`; with the rule the
        /// builders' table learns the rule's values).
        #[arg(long, default_value = "learned", value_parser = ["learned", "rule"])]
        pub builder_policy: String,
        /// Training games played in parallel from the same tables, merged after the batch (a batch
        /// also ends at an evaluation or a snapshot).
        #[arg(long, default_value_t = 32, value_parser = clap::value_parser!(u32).range(1..))]
        pub batch: u32,
        /// Freeze a copy of the tables as a league opponent every this many training games (0: no
        /// league).
        #[arg(long, default_value_t = 64)]
        pub snapshot_every: u32,
        /// Share of the training games played against a frozen copy, once there is one.
        #[arg(long, default_value_t = 0.5)]
        pub league_share: f64,
        /// Threads playing games (0: all cores); the results do not depend on it.
        #[arg(long, default_value_t = 0)]
        pub threads: usize,
        /// Play the game of this game file (`braiin dump-game`) instead of the built-in test game.
        #[arg(long)]
        pub game: Option<PathBuf>,
        /// Output directory; its `learned/` holds the tables.
        #[arg(long, default_value = "out/train-world")]
        pub out: PathBuf,
        /// Go on from the tables already in OUT instead of removing them first.
        #[arg(long)]
        pub resume: bool,
        /// Evaluate a third way too: the learned builders with the rule choosing the attack
        /// targets (the ablation of the attack learner).
        #[arg(long)]
        pub eval_attack_rule: bool,
        /// Evaluate against brAIIn itself too (`braiin-rule` in eval.csv): the same tables with
        /// the rule deciding for its builders, so the learned builders meet the rule head to head.
        #[arg(long)]
        pub eval_head_to_head: bool,
    }
}
