//! `braiin`: train and inspect brAIIn's learners, run the thesis' experiments, play real-engine matches.

use clap::{Parser, Subcommand};

#[derive(Parser, Debug)]
#[command(name = "braiin", version, about = "brAIIn: a reinforcement-learning Skirmish AI for Spring")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Play a headless match in the real Spring engine and summarise it.
    Match(braiin_sim::engine::MatchArgs),
    /// Install the built AI library into a Spring data dir as the Skirmish AI BrAIIn.
    Install(braiin_sim::install::InstallArgs),
    /// Play a game in the frame-stepped simulator (brAIIn against an opponent) and summarise it.
    Simulate(braiin_sim::world::SimulateArgs),
}

fn main() -> anyhow::Result<()> {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("info")).init();
    match Cli::parse().command {
        Command::Match(args) => braiin_sim::engine::run_match(&args),
        Command::Install(args) => braiin_sim::install::run(&args),
        Command::Simulate(args) => braiin_sim::world::run_simulate(&args),
    }
}
