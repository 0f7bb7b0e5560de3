//! `braiin experiment ch3|ch4|ch5` and `braiin bench`.

use super::{options_args, value_enum};
use std::path::PathBuf;

/// The `braiin experiment` subcommands.
#[derive(clap::Subcommand, Debug)]
pub enum ExperimentCommand {
    /// Ch. 3: one builder, goal 4 labs; Q-learning+TRS, Q(lambda)+TRS, SMDPQ, SMDPQ+TRS against the
    /// exact optimal build time.
    Ch3(Ch3Args),
    /// Ch. 4: 2-10 builders sharing one table; approaches S0-S4, tau_all and tau_cont, time factors.
    Ch4(Ch4Args),
    /// Ch. 5: train the attack selector on random layouts; learned values on Fig. 5.7 and 5.8.
    Ch5(Ch5Args),
}

impl ExperimentCommand {
    /// Runs the experiment.
    pub fn run(self) -> anyhow::Result<()> {
        match self {
            ExperimentCommand::Ch3(args) => braiin_experiments::ch3::run(&args.into()),
            ExperimentCommand::Ch4(args) => braiin_experiments::ch4::run(&args.into()),
            ExperimentCommand::Ch5(args) => braiin_experiments::ch5::run(&args.into()),
        }
    }
}

value_enum! {
    /// The four settings of Fig. 3.3.
    pub enum Algorithm => braiin_experiments::ch3::Algorithm {
        /// One-step Q-learning with time-based reward shaping.
        QTrs,
        /// Watkins' Q(lambda) with time-based reward shaping.
        QLambdaTrs,
        /// SMDP Q-learning (discount gamma^tau), terminal reward only.
        Smdpq,
        /// SMDP Q-learning with time-based reward shaping.
        SmdpqTrs,
    }
}

options_args! {
    pub struct Ch3Args => braiin_experiments::ch3::Ch3Options {
        /// Independent runs per algorithm.
        #[arg(long, default_value_t = 10)]
        pub seeds: u64,
        /// The first seed (runs use seed, seed+1, ...).
        #[arg(long, default_value_t = 1)]
        pub seed: u64,
        /// Learning episodes per run.
        #[arg(long, default_value_t = 100_000)]
        pub episodes: usize,
        /// Algorithms to run (comma-separated).
        #[arg(long, value_delimiter = ',', value_enum, default_values_t = Algorithm::ALL.to_vec())]
        pub algorithms: Vec<Algorithm>,
        #[command(flatten)]
        pub params: Ch3Params,
        /// Scenario file (TOML or JSON) overriding the built-in ch. 3 scenario.
        #[arg(long)]
        pub scenario: Option<PathBuf>,
        /// Output directory for CSV, JSON and plots.
        #[arg(long, default_value = "out/ch3")]
        pub out: PathBuf,
        #[command(flatten)]
        pub run: RunArgs,
        /// Game seconds per time step of the time penalty and of SMDP discounting (default: the
        /// scenario's `reward.time_step`).
        #[arg(long)]
        pub time_step: Option<f64>,
    }
}

options_args! {
    /// How a ch. 3 or 4 experiment runs and reports.
    pub struct RunArgs => braiin_experiments::RunOptions {
        /// Print the summary as JSON on stdout.
        #[arg(long)]
        pub json: bool,
        /// Worker threads (0: all cores). Results do not depend on it.
        #[arg(long, default_value_t = 0)]
        pub threads: usize,
        /// Exponential smoothing factor of the plotted curves.
        #[arg(long, default_value_t = 0.02)]
        pub smoothing: f64,
    }
}

options_args! {
    /// The learning constants (thesis: alpha 0.1, epsilon 0.1, gamma 0.9).
    pub struct Ch3Params => braiin_experiments::ch3::Ch3Params {
        #[arg(long, default_value_t = 0.1)]
        pub alpha: f64,
        #[arg(long, default_value_t = 0.1)]
        pub epsilon: f64,
        /// Discount per time step of the SMDPQ variants.
        #[arg(long, default_value_t = 0.9)]
        pub gamma: f64,
        /// Discount per decision of one-step Q-learning and Q(lambda) with TRS.
        #[arg(long, default_value_t = 1.0)]
        pub trs_gamma: f64,
        /// Trace decay of Q(lambda).
        #[arg(long, default_value_t = 0.9)]
        pub lambda: f64,
        /// Reward when the goal is reached (the same for every terminal state).
        #[arg(long, default_value_t = 100.0)]
        pub terminal_reward: f64,
    }
}

value_enum! {
    /// Concurrency approaches as the thesis' figures name them.
    pub enum ApproachName => braiin_experiments::ch4::ApproachName {
        /// No information about the other builders.
        S0,
        /// The action of each other builder.
        S1,
        /// The action of each other builder and its progress (3 intervals).
        S2,
        /// How many other builders run each action.
        S3,
        /// Whether any other builder runs each action.
        S4,
    }
}

value_enum! {
    /// Task termination strategy.
    pub enum Termination => braiin_experiments::ch4::Termination {
        /// τ_all: builders wait for each other after every lab (non-interleaved tasks).
        All,
        /// τ_cont: builders go on with the next task at once (interleaved tasks).
        Cont,
    }
}

options_args! {
    pub struct Ch4Args => braiin_experiments::ch4::Ch4Options {
        /// Builder counts (comma-separated).
        #[arg(long, value_delimiter = ',', default_values_t = vec![2usize, 5, 10])]
        pub builders: Vec<usize>,
        /// Concurrency approaches (comma-separated).
        #[arg(long, value_delimiter = ',', value_enum, default_values_t = ApproachName::ALL.to_vec())]
        pub approaches: Vec<ApproachName>,
        /// Task termination strategies (comma-separated).
        #[arg(long, value_delimiter = ',', value_enum, default_values_t = vec![Termination::All, Termination::Cont])]
        pub terminations: Vec<Termination>,
        /// Time factors (comma-separated, e.g. 1,0.2,0.1).
        #[arg(long, value_delimiter = ',', default_values_t = vec![1.0])]
        pub time_factors: Vec<f64>,
        /// Learning episodes per run.
        #[arg(long, default_value_t = 30_000)]
        pub episodes: usize,
        /// Runs per setting (curves are averaged).
        #[arg(long, default_value_t = 1)]
        pub seeds: u64,
        #[arg(long, default_value_t = 1)]
        pub seed: u64,
        #[command(flatten)]
        pub params: Ch4Params,
        /// Settings whose table would hold more values than this are skipped (memory).
        #[arg(long, default_value_t = 20_000_000)]
        pub max_table: usize,
        /// Scenario file (TOML or JSON) overriding the built-in ch. 4 scenario.
        #[arg(long)]
        pub scenario: Option<PathBuf>,
        #[arg(long, default_value = "out/ch4")]
        pub out: PathBuf,
        #[command(flatten)]
        pub run: RunArgs,
        /// Convergence band, as a share of the curve's rise.
        #[arg(long, default_value_t = 0.05)]
        pub band: f64,
        /// Also save each setting's learnt table (first seed) under `<out>/tables/` for `braiin policy`
        /// and `braiin qtable`.
        #[arg(long)]
        pub save_tables: bool,
    }
}

options_args! {
    /// Hyperparameters of the ch. 4 learners.
    pub struct Ch4Params => braiin_experiments::ch4::Ch4Params {
        #[arg(long, default_value_t = 0.1)]
        pub alpha: f64,
        #[arg(long, default_value_t = 0.1)]
        pub epsilon: f64,
        /// Discount per time step (SMDP).
        #[arg(long, default_value_t = 0.99)]
        pub gamma: f64,
    }
}

options_args! {
    /// Arguments of `braiin experiment ch5`.
    pub struct Ch5Args => braiin_experiments::ch5::Ch5Options {
        /// Training attacks (one episode each).
        #[arg(long, default_value_t = 40_000)]
        pub episodes: usize,
        #[arg(long, default_value_t = 1)]
        pub seed: u64,
        /// Learning rate of the state values.
        #[arg(long, default_value_t = 0.05)]
        pub alpha: f64,
        /// Exploration rate while training.
        #[arg(long, default_value_t = 0.3)]
        pub epsilon: f64,
        /// Attacks fought per candidate group of each figure layout to measure its actual mean reward.
        #[arg(long, default_value_t = 400)]
        pub eval_runs: usize,
        /// Write the learned table here (`.json` or `.postcard`), in the AI's table format.
        #[arg(long)]
        pub save: Option<PathBuf>,
        /// Print the report as JSON on stdout.
        #[arg(long)]
        pub json: bool,
        /// Worker threads (0: all cores). Results do not depend on it.
        #[arg(long, default_value_t = 0)]
        pub threads: usize,
    }
}

options_args! {
    pub struct BenchArgs => braiin_experiments::bench::BenchOptions {
        /// Seconds to spend on each decision-rate measurement (at least).
        #[arg(long, default_value_t = 3.0)]
        pub seconds: f64,
        /// Episodes of the 10-builder run the 5M-episode time is estimated from.
        #[arg(long, default_value_t = 20_000)]
        pub sample_episodes: usize,
        /// Run the full 10-builder 5,000,000-episode ch. 4 run and time it (long).
        #[arg(long)]
        pub full_run: bool,
        /// Print JSON.
        #[arg(long)]
        pub json: bool,
    }
}
