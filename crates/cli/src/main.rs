//! `braiin`: train and inspect brAIIn's learners, run the thesis' experiments, play real-engine matches.

#![forbid(unsafe_code)]

mod args;

use args::{experiment, harness, report, simulate, train};
use clap::{Parser, Subcommand};
use std::path::PathBuf;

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
    Match(harness::MatchArgs),
    /// Write a game file: run the engine for a few frames and let BrAIIn write the unit defs, the
    /// map and the start resources it reads into a versioned JSON file.
    DumpGame(DumpGameArgs),
    /// Play the simulator's scripted opening in the real engine and in the frame-stepped world, and
    /// compare when each building finished and the metal and energy at each game minute.
    Fidelity(FidelityArgs),
    /// Install the built AI library into a Spring data dir as the Skirmish AI BrAIIn.
    Install(harness::InstallArgs),
    /// Install Skirmish AIs behind the timing wrapper, as <ShortName>:<version>-timed.
    InstallTimed(harness::InstallTimedArgs),
    /// Measure AIs' handleEvent time per game frame in the real engine, each against NullAI.
    Cost(harness::CostArgs),
    /// Train the builders' table offline (the AI's pre-trained start), with plots and a policy page.
    Train(train::TrainArgs),
    /// Train the whole AI (builders and attack tables) over many games in the frame-stepped
    /// simulator, with a greedy learning curve on held-out seeds.
    TrainWorld(train::TrainWorldArgs),
    /// Draw one greedy episode of a builders table as each builder's actions over time (HTML).
    Policy(report::PolicyArgs),
    /// Show a saved Q-table: decoded states, action values, greedy actions.
    Qtable(report::QtableArgs),
    /// Measure learning speed in the simulator (decisions per second, 10-builder run time).
    Bench(experiment::BenchArgs),
    /// Run one of the thesis' experiments in the event-driven simulator.
    #[command(subcommand)]
    Experiment(experiment::ExperimentCommand),
    /// Play a game in the frame-stepped simulator (brAIIn against an opponent) and summarise it.
    Simulate(simulate::SimulateArgs),
}

fn main() -> anyhow::Result<()> {
    let command = Cli::parse().command;
    // Training plays thousands of games: the AI's own lines of each (tables loaded, groups
    // formed, the summary) would bury the progress bar. RUST_LOG still sets any level.
    let default_filter = match command {
        Command::TrainWorld(_) => "info,braiin_ai=warn",
        _ => "info",
    };
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or(default_filter))
        .init();
    match command {
        Command::Match(args) => braiin_harness::run_match(&args.into()),
        Command::DumpGame(args) => dump_game(&args),
        Command::Fidelity(args) => fidelity(&args),
        Command::Install(args) => braiin_harness::install::run(&args.into()),
        Command::InstallTimed(args) => braiin_harness::timed::run_install(&args.into()),
        Command::Cost(args) => braiin_harness::timed::run_cost(&args.into()),
        Command::Experiment(cmd) => cmd.run(),
        Command::Train(args) => braiin_experiments::train::run(&args.into()),
        Command::TrainWorld(args) => braiin_experiments::train_world::run(&args.into()),
        Command::Policy(args) => braiin_experiments::report::policy::run(&args.into()),
        Command::Qtable(args) => braiin_experiments::report::qtable::run(&args.into()),
        Command::Bench(args) => braiin_experiments::bench::run(&args.into()),
        Command::Simulate(args) => braiin_sim::world::run_simulate(&args.into()),
    }
}

/// The game, map and engine of a command that runs the engine on one (`dump-game`, `fidelity`).
#[derive(clap::Args, Debug)]
struct GameMapArgs {
    /// Another data dir to read, e.g. one holding BrAIIn under AI/Skirmish/ (repeatable).
    #[arg(long = "data-dir")]
    data_dirs: Vec<PathBuf>,
    /// The spring-headless binary.
    #[arg(long)]
    engine: Option<PathBuf>,
    /// The game: `test` (our generated test game, the default), `ba` (Balanced Annihilation from
    /// $BRAIIN_GAMES_DIR or a `shared/games` dir beside the repository), a game's name, or the path
    /// of an .sdz archive.
    #[arg(long)]
    game: Option<String>,
    /// Read this installed map instead of a generated one.
    #[arg(long)]
    map: Option<String>,
    /// The kind of generated map (plain, land, lakes, island, flat; default: the game's).
    #[arg(long)]
    map_kind: Option<braiin_sim::testgame::MapKind>,
    /// Side length of the generated map in squares of 8 elmos (a multiple of 128).
    #[arg(long)]
    map_size: Option<u32>,
    /// Seed of the generated map's relief.
    #[arg(long, default_value_t = 0)]
    map_seed: u64,
}

impl GameMapArgs {
    fn resolve(&self) -> anyhow::Result<(braiin_harness::GameChoice, braiin_harness::MapChoice)> {
        use braiin_harness::{game, MapChoice};
        let choice = match &self.game {
            Some(name) => game::resolve_game(name).map_err(anyhow::Error::msg)?,
            None => game::GameChoice::Test,
        };
        let map = match &self.map {
            Some(name) => MapChoice::Installed(name.clone()),
            None => {
                braiin_harness::generated_map(&choice, self.map_kind, self.map_size, self.map_seed)
            }
        };
        Ok((choice, map))
    }
}

/// Arguments of `braiin dump-game`.
#[derive(clap::Args, Debug)]
struct DumpGameArgs {
    #[command(flatten)]
    game: GameMapArgs,
    /// Where the game file goes.
    #[arg(long)]
    out: PathBuf,
    /// Wall-clock limit in seconds (default: the match runner's).
    #[arg(long)]
    timeout: Option<f64>,
    /// Write dir for the engine (kept afterwards); default: a temporary one.
    #[arg(long)]
    write_dir: Option<PathBuf>,
}

fn dump_game(args: &DumpGameArgs) -> anyhow::Result<()> {
    let (choice, map) = args.game.resolve()?;
    let mut options = braiin_harness::DumpOptions::new(choice, map, &args.out);
    options.data_dirs = args.game.data_dirs.clone();
    options.engine = args.game.engine.clone();
    options.timeout = args
        .timeout
        .map(std::time::Duration::try_from_secs_f64)
        .transpose()
        .map_err(|e| anyhow::anyhow!("--timeout: {e}"))?;
    options.write_dir = args.write_dir.clone();
    let dumped = braiin_harness::dump_game(&options)?;
    println!("{}", braiin_harness::dump::describe(&dumped));
    Ok(())
}

/// Arguments of `braiin fidelity`.
#[derive(clap::Args, Debug)]
struct FidelityArgs {
    #[command(flatten)]
    game: GameMapArgs,
    /// The engine match's seed (start positions).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The scripted team's side in games that have several (ARM or CORE).
    #[arg(long, default_value = "ARM")]
    side: braiin_harness::Side,
    /// Game minutes compared.
    #[arg(long, default_value_t = 5)]
    minutes: u32,
    /// The opening played: `scripted` (energy built as needed) or `metal-first` (extractors and
    /// the factory first, so energy is short for minutes).
    #[arg(long, default_value = "scripted")]
    opening: braiin_harness::Opening,
    /// Where the game file, both traces, the engine's write dir and fidelity.json go.
    #[arg(long, default_value = "fidelity")]
    out: PathBuf,
    /// Print the comparison as JSON.
    #[arg(long)]
    json: bool,
    /// Compare a fight instead of the opening: team 0's units, then team 1's, each as
    /// `DEF:COUNT[,DEF:COUNT...]` (give it twice), placed facing each other across the map's centre.
    #[arg(long, num_args = 1, value_name = "UNITS")]
    combat: Vec<String>,
    /// Game seconds a fight is played.
    #[arg(long, default_value_t = 120)]
    seconds: u32,
}

fn fidelity(args: &FidelityArgs) -> anyhow::Result<()> {
    let (choice, map) = args.game.resolve()?;
    let (data_dirs, engine) = (args.game.data_dirs.clone(), args.game.engine.clone());
    let (json, text) = if args.combat.is_empty() {
        let mut options = braiin_harness::FidelityOptions::new(choice, map, &args.out);
        options.seed = args.seed;
        options.side = args.side;
        options.minutes = args.minutes;
        options.opening = args.opening;
        (options.data_dirs, options.engine) = (data_dirs, engine);
        let report = braiin_harness::run_fidelity(&options)?.report;
        (report.to_json(), report.to_string())
    } else {
        let units: [String; 2] = args
            .combat
            .clone()
            .try_into()
            .map_err(|given: Vec<String>| {
                anyhow::anyhow!(
                    "--combat is given twice (team 0's units, then team 1's), not {} times",
                    given.len()
                )
            })?;
        let mut options = braiin_harness::CombatOptions::new(choice, map, units, &args.out);
        options.seconds = args.seconds;
        (options.data_dirs, options.engine) = (data_dirs, engine);
        let report = braiin_harness::run_combat(&options)?.report;
        (report.to_json(), report.to_string())
    };
    println!("{}", if args.json { json } else { text });
    Ok(())
}
