//! The real engine: the generated test game and map, and the headless match runner behind
//! `braiin match`.
//!
//! ```no_run
//! use braiin_harness::{play, MatchConfig};
//! let summary = play(&MatchConfig::new(&["KAIK", "NullAI"], 5.0, 1)).unwrap();
//! println!("{summary}");
//! ```

#![forbid(unsafe_code)]

pub mod content;
pub mod install;
pub mod map;
mod runner;
mod s3o;
pub mod script;
pub mod summary;
pub mod timed;

use std::path::PathBuf;
use std::time::Duration;

pub use braiin_sim::testgame::{MapLayout, MapSpec};
pub use content::{generate_content, generate_content_with_map, Content, GAME_NAME, UNIT_NAMES};
pub use runner::{
    play, relevant_lines, AiSpec, MapChoice, MatchConfig, MatchError, DEFAULT_ENGINE,
    SYSTEM_DATA_DIRS,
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
    /// Print the summary as one JSON object (one line per match).
    #[arg(long)]
    pub json: bool,
    /// Play this many matches, seeds `seed`, `seed + 1`, ..., and report the engine's speed
    /// (wall seconds per game minute) over them. A failed match is reported (with `--json` as
    /// `{"seed": S, "error": "..."}`) and the others still play; the command then exits non-zero.
    #[arg(long, default_value_t = 1)]
    pub repeat: u32,
    /// An AI option for the start script, `KEY=VALUE` for every team or `TEAM:KEY=VALUE` for one
    /// (e.g. `pretrained=out/train/builders.bin`, `0:learning=false`); repeatable.
    #[arg(long = "ai-option", value_parser = parse_ai_option)]
    pub ai_options: Vec<AiOption>,
}

/// One `--ai-option`: a key and value for one team, or for all when `team` is `None`.
#[derive(Clone, Debug, PartialEq)]
pub struct AiOption {
    pub team: Option<usize>,
    pub key: String,
    pub value: String,
}

fn parse_ai_option(text: &str) -> Result<AiOption, String> {
    let (target, value) = text
        .split_once('=')
        .ok_or_else(|| format!("'{text}' is not KEY=VALUE or TEAM:KEY=VALUE"))?;
    let (team, key) = match target.split_once(':') {
        Some((team, key)) => {
            let team = team
                .parse()
                .map_err(|_| format!("'{team}' in '{text}' is not a team number"))?;
            (Some(team), key)
        }
        None => (None, target),
    };
    if key.is_empty() {
        return Err(format!("'{text}' has an empty option name"));
    }
    Ok(AiOption {
        team,
        key: key.to_string(),
        value: value.to_string(),
    })
}

impl MatchArgs {
    pub fn to_config(&self) -> MatchConfig {
        let mut ais = self.ais.clone();
        for option in &self.ai_options {
            for (team, ai) in ais.iter_mut().enumerate() {
                if option.team.map_or(true, |t| t == team) {
                    ai.options.push((option.key.clone(), option.value.clone()));
                }
            }
        }
        MatchConfig {
            ais,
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

/// `braiin match`: plays the match(es) and prints the summary; an engine failure is an error.
pub fn run_match(args: &MatchArgs) -> anyhow::Result<()> {
    if let Some(bad) = args
        .ai_options
        .iter()
        .find(|o| o.team.is_some_and(|t| t >= args.ais.len()))
    {
        anyhow::bail!(
            "--ai-option {:?}: there are only teams 0 to {}",
            bad,
            args.ais.len() - 1
        );
    }
    let mut per_minute = Vec::new();
    let mut failed = Vec::new();
    let repeat = args.repeat.max(1);
    for i in 0..repeat {
        let mut config = args.to_config();
        config.seed = args.seed + u64::from(i);
        let summary = match play(&config) {
            Ok(summary) => summary,
            // One match alone: its failure is the command's. In a series the others still
            // count (an opponent that crashes now and then must not end it).
            Err(e) if repeat == 1 => return Err(e.into()),
            Err(e) => {
                if args.json {
                    println!(
                        "{}",
                        serde_json::json!({ "seed": config.seed, "error": e.to_string() })
                    );
                } else {
                    println!("seed {}: match failed: {e}", config.seed);
                }
                failed.push(config.seed);
                continue;
            }
        };
        if args.json {
            println!("{}", serde_json::to_string(&summary)?);
        } else {
            print!("{summary}");
            if let Some(dir) = &summary.write_dir {
                println!("write dir: {}", dir.display());
            }
        }
        per_minute.push(summary.wall_seconds_per_game_minute());
    }
    if args.repeat > 1 && !per_minute.is_empty() {
        let mean = per_minute.iter().sum::<f64>() / per_minute.len() as f64;
        let min = per_minute.iter().copied().fold(f64::INFINITY, f64::min);
        let max = per_minute.iter().copied().fold(0.0, f64::max);
        eprintln!(
            "wall seconds per game minute over {} matches: mean {mean:.2}, min {min:.2}, max {max:.2}",
            per_minute.len()
        );
    }
    if !failed.is_empty() {
        anyhow::bail!(
            "{} of {repeat} matches failed (seeds {failed:?})",
            failed.len()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: MatchArgs,
    }

    #[test]
    fn ai_options_reach_the_teams_they_name() {
        let cli = Cli::try_parse_from([
            "match",
            "--ai",
            "BrAIIn",
            "--ai",
            "KAIK",
            "--ai-option",
            "pretrained=t.bin",
            "--ai-option",
            "0:learning=false",
        ])
        .unwrap();
        let config = cli.args.to_config();
        assert_eq!(
            config.ais[0].options,
            vec![
                ("pretrained".to_string(), "t.bin".to_string()),
                ("learning".to_string(), "false".to_string())
            ]
        );
        assert_eq!(
            config.ais[1].options,
            vec![("pretrained".to_string(), "t.bin".to_string())]
        );
    }

    #[test]
    fn malformed_ai_options_are_refused() {
        assert!(parse_ai_option("novalue").is_err());
        assert!(parse_ai_option("x:key=1").is_err());
        assert!(parse_ai_option("=1").is_err());
        assert_eq!(
            parse_ai_option("2:a=b=c").unwrap(),
            AiOption {
                team: Some(2),
                key: "a".into(),
                value: "b=c".into()
            }
        );
    }
}
