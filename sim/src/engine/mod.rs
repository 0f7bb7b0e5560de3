//! The real engine: the generated test game and map, and the headless match runner behind
//! `braiin match`.
//!
//! ```no_run
//! use braiin_sim::engine::{play, MatchConfig};
//! let summary = play(&MatchConfig::new(&["KAIK", "NullAI"], 5.0, 1)).unwrap();
//! println!("{summary}");
//! ```

pub mod content;
pub mod map;
mod runner;
mod s3o;
pub mod script;
pub mod summary;

use std::path::PathBuf;
use std::time::Duration;

pub use content::{generate_content, generate_content_with_map, Content, GAME_NAME, UNIT_NAMES};
pub use map::{MapInfo, MapSpec};
pub use runner::{
    play, relevant_lines, AiSpec, MapChoice, MatchConfig, MatchError, DEFAULT_ENGINE,
};
pub use summary::{MatchSummary, Outcome, TeamSummary};

/// Arguments of `braiin match`.
#[derive(clap::Args, Debug)]
pub struct MatchArgs {
    /// An AI per team, in team order: a Skirmish AI short name, optionally with `:version`
    /// (e.g. BrAIIn, NullAI, KAIK, AAI, KAIK:0.13). Give it 2 to 4 times.
    #[arg(long = "ai", required = true, num_args = 1)]
    pub ais: Vec<AiSpec>,
    /// Game-time limit in minutes.
    #[arg(long, default_value_t = 10.0)]
    pub minutes: f64,
    /// Seed choosing the start positions.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Play on this installed map instead of the generated one.
    #[arg(long)]
    pub map: Option<String>,
    /// Side length of the generated map in squares (a multiple of 128).
    #[arg(long, default_value_t = 256)]
    pub map_size: u32,
    /// Wall-clock limit in seconds (default: 60 plus 30 per game minute).
    #[arg(long)]
    pub timeout: Option<f64>,
    /// Write dir for the engine (kept afterwards); default: a temporary one.
    #[arg(long)]
    pub write_dir: Option<PathBuf>,
    /// Keep the temporary write dir (infolog.txt, script.txt) after a successful match.
    #[arg(long)]
    pub keep: bool,
    /// Another data dir to read, e.g. one holding an AI under AI/Skirmish/ (repeatable).
    #[arg(long = "data-dir")]
    pub data_dirs: Vec<PathBuf>,
    /// The spring-headless binary.
    #[arg(long)]
    pub engine: Option<PathBuf>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
}

impl MatchArgs {
    pub fn to_config(&self) -> MatchConfig {
        MatchConfig {
            ais: self.ais.clone(),
            minutes: self.minutes,
            seed: self.seed,
            map: match &self.map {
                Some(name) => MapChoice::Installed(name.clone()),
                None => MapChoice::Generated(MapSpec {
                    size: self.map_size,
                    seed: 0,
                }),
            },
            timeout: self.timeout.map(Duration::from_secs_f64),
            write_dir: self.write_dir.clone(),
            keep_write_dir: self.keep,
            data_dirs: self.data_dirs.clone(),
            engine: self.engine.clone(),
        }
    }
}

/// `braiin match`: plays the match and prints its summary; an engine failure is an error.
pub fn run_match(args: &MatchArgs) -> anyhow::Result<()> {
    let summary = play(&args.to_config())?;
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        print!("{summary}");
        if let Some(dir) = &summary.write_dir {
            println!("write dir: {}", dir.display());
        }
    }
    Ok(())
}
