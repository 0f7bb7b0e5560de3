//! `braiin`: train and inspect brAIIn's learners, run the thesis' experiments, play real-engine matches.

#![forbid(unsafe_code)]

use clap::{Parser, Subcommand};

#[derive(Parser, Debug)]
#[command(
    name = "braiin",
    version,
    about = "brAIIn: a reinforcement-learning Skirmish AI for Spring"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Play a headless match in the real Spring engine and summarise it.
    Match(braiin_harness::MatchArgs),
    /// Install the built AI library into a Spring data dir as the Skirmish AI BrAIIn.
    Install(braiin_harness::install::InstallArgs),
    /// Install Skirmish AIs behind the timing wrapper, as <ShortName>:<version>-timed.
    InstallTimed(braiin_harness::timed::InstallTimedArgs),
    /// Measure AIs' handleEvent time per game frame in the real engine, each against NullAI.
    Cost(braiin_harness::timed::CostArgs),
    /// Train the builders' table offline (the AI's pre-trained start), with plots and a policy page.
    Train(braiin_experiments::train::TrainArgs),
    /// Train the whole AI (builders and attack tables) over many games in the frame-stepped
    /// simulator, with a greedy learning curve on held-out seeds.
    TrainWorld(braiin_experiments::train_world::TrainWorldArgs),
    /// Draw one greedy episode of a builders table as each builder's actions over time (HTML).
    Policy(braiin_experiments::report::policy::PolicyArgs),
    /// Show a saved Q-table: decoded states, action values, greedy actions.
    Qtable(braiin_experiments::report::qtable::QtableArgs),
    /// Measure learning speed in the simulator (decisions per second, 10-builder run time).
    Bench(braiin_experiments::bench::BenchArgs),
    /// Run one of the thesis' experiments in the event-driven simulator.
    #[command(subcommand)]
    Experiment(braiin_experiments::ExperimentCommand),
    /// Play a game in the frame-stepped simulator (brAIIn against an opponent) and summarise it.
    Simulate(braiin_sim::world::SimulateArgs),
}

fn main() -> anyhow::Result<()> {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("info")).init();
    match Cli::parse().command {
        Command::Match(args) => braiin_harness::run_match(&args),
        Command::Install(args) => braiin_harness::install::run(&args),
        Command::InstallTimed(args) => braiin_harness::timed::run_install(&args),
        Command::Cost(args) => braiin_harness::timed::run_cost(&args),
        Command::Experiment(cmd) => braiin_experiments::run(&cmd),
        Command::Train(args) => braiin_experiments::train::run(&args),
        Command::TrainWorld(args) => braiin_experiments::train_world::run(&args),
        Command::Policy(args) => braiin_experiments::report::policy::run(&args),
        Command::Qtable(args) => braiin_experiments::report::qtable::run(&args),
        Command::Bench(args) => braiin_experiments::bench::run(&args),
        Command::Simulate(args) => braiin_sim::world::run_simulate(&args),
    }
}
