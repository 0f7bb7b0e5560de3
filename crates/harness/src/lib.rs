//! The real engine: the generated test game and map, and the headless match runner behind
//! `braiin match`.
//!
//! ```no_run
//! use braiin_harness::{play, MatchConfig};
//! let summary = play(&MatchConfig::new(&["KAIK", "NullAI"], 5.0, 1)).unwrap();
//! println!("{summary}");
//! ```

#![forbid(unsafe_code)]

pub mod combat;
pub mod content;
pub mod dump;
pub mod fidelity;
pub mod game;
pub mod install;
pub mod map;
mod runner;
mod s3o;
pub mod script;
pub mod summary;
pub mod timed;

use std::path::PathBuf;
use std::time::Duration;

pub use braiin_sim::testgame::{MapKind, MapLayout, MapSpec, TerrainSpec};
pub use combat::{run_combat, Combat, CombatOptions, CombatReport};
pub use content::{generate_content, generate_content_with_map, Content, GAME_NAME, UNIT_NAMES};
pub use dump::{dump_game, DumpOptions, Dumped};
pub use fidelity::{run_fidelity, Fidelity, FidelityOptions, FidelityReport, Opening};
pub use game::{
    default_map_kind, default_map_size, generated_map, GameArchive, GameChoice, MapChoice, Side,
    SideOption,
};
pub use runner::{
    engine_installed, play, relevant_lines, AiSpec, MatchConfig, MatchError, DEFAULT_ENGINE,
    SYSTEM_DATA_DIRS,
};
pub use summary::{MapFacts, MatchSummary, Outcome, Progress, TeamProgress, TeamSummary};

/// Options of `braiin match` (the command line's flags, in `braiin-cli`).
#[derive(Debug, Clone)]
pub struct MatchOptions {
    /// An AI per team, in team order: a Skirmish AI short name, optionally with `:version`
    /// (e.g. BrAIIn, NullAI, KAIK, AAI, KAIK:0.13). Give it 2 to 4 times.
    pub ais: Vec<AiSpec>,
    /// Game-time limit in minutes.
    pub minutes: f64,
    /// Seed choosing the start positions.
    pub seed: u64,
    /// Play on this installed map instead of the generated one.
    pub map: Option<String>,
    /// Side length of the generated map in squares of 8 elmos (a multiple of 128; default 256 for
    /// the test game, 512 for other games).
    pub map_size: Option<u32>,
    /// The game: `test` (our generated test game, the default), `ba` (Balanced Annihilation from
    /// $BRAIIN_GAMES_DIR or a `shared/games` dir beside the repository), a game's name, or the path
    /// of an .sdz archive.
    pub game: Option<String>,
    /// A team's side (faction) in games that have several: `CORE` for every team or `TEAM:CORE`
    /// for one (repeatable; default ARM).
    pub sides: Vec<SideOption>,
    /// In a series (--repeat), every second pair of matches flips every team's side (ARM <-> CORE):
    /// the sides go A, A, B, B, A, A, ... while the seed, which picks the generated map's diagonal
    /// of starts, alternates, so each side plays from both diagonals.
    pub swap_sides: bool,
    /// The kind of generated map: plain (the test game's, its default), land (hills, geothermal
    /// vents; the default for other games), lakes (land with lakes deep enough for ships) or island
    /// (islands in a sea).
    pub map_kind: Option<MapKind>,
    /// Seed of the generated map's relief.
    pub map_seed: u64,
    /// Wall-clock limit in seconds (default: 60, or 120 for a game other than the test game, plus
    /// 30 per game minute).
    pub timeout: Option<f64>,
    /// Write dir for the engine (kept afterwards; a series there keeps each game's log as
    /// infolog-SEED.txt); default: a temporary one.
    pub write_dir: Option<PathBuf>,
    /// Keep the temporary write dir (infolog.txt, script.txt) after a successful match.
    pub keep: bool,
    /// Another data dir to read, e.g. one holding an AI under AI/Skirmish/ (repeatable).
    pub data_dirs: Vec<PathBuf>,
    /// The spring-headless binary.
    pub engine: Option<PathBuf>,
    /// Print the summary as one JSON object (one line per match).
    pub json: bool,
    /// Play this many matches, seeds `seed`, `seed + 1`, ..., and report the engine's speed
    /// (wall seconds per game minute) over them. A failed match is reported (with `--json` as
    /// `{"seed": S, "error": "..."}`) and the others still play; the command then exits non-zero.
    pub repeat: u32,
    /// An AI option for the start script, `KEY=VALUE` for every team or `TEAM:KEY=VALUE` for one
    /// (e.g. `pretrained=out/train/builders.bin`, `0:learning=false`); repeatable.
    pub ai_options: Vec<AiOption>,
    /// Hold the game at this speed (1: real time) instead of as fast as the machine runs it.
    pub speed: Option<f64>,
}

use braiin_sim::ai_options::options_for_team;
pub use braiin_sim::ai_options::{parse_ai_option, AiOption};

impl Default for MatchOptions {
    /// The command line's defaults, with no AIs.
    fn default() -> Self {
        MatchOptions {
            ais: Vec::new(),
            minutes: 10.0,
            seed: 1,
            map: None,
            map_size: None,
            game: None,
            sides: Vec::new(),
            swap_sides: false,
            map_kind: None,
            map_seed: 0,
            timeout: None,
            write_dir: None,
            keep: false,
            data_dirs: Vec::new(),
            engine: None,
            json: false,
            repeat: 1,
            ai_options: Vec::new(),
            speed: None,
        }
    }
}

impl MatchOptions {
    /// The game `--game` names (the test game without one).
    pub fn game(&self) -> Result<GameChoice, String> {
        match &self.game {
            Some(name) => game::resolve_game(name),
            None => Ok(GameChoice::Test),
        }
    }

    /// The match config of the series' first match; the game is [`GameChoice::Test`] (see
    /// [`MatchOptions::to_config_for`]).
    pub fn to_config(&self) -> MatchConfig {
        self.to_config_for(&GameChoice::Test, 0)
    }

    /// The match config of match `index` (0-based) of the series, playing `game`.
    pub fn to_config_for(&self, game: &GameChoice, index: u32) -> MatchConfig {
        let mut ais = self.ais.clone();
        for (team, ai) in ais.iter_mut().enumerate() {
            ai.options.extend(options_for_team(&self.ai_options, team));
        }
        let mut sides = game::sides_for(&self.sides, ais.len());
        // In pairs: the generated map's diagonal of starts follows the seed's parity (see
        // `runner::choose_starts`), so flipping every second match would give each side one
        // diagonal only.
        if self.swap_sides && (index / 2) % 2 == 1 {
            sides = sides.into_iter().map(Side::other).collect();
        }
        MatchConfig {
            ais,
            minutes: self.minutes,
            seed: self.seed + u64::from(index),
            map: match &self.map {
                Some(name) => MapChoice::Installed(name.clone()),
                None => generated_map(game, self.map_kind, self.map_size, self.map_seed),
            },
            timeout: self.timeout.map(Duration::from_secs_f64),
            write_dir: self.write_dir.clone(),
            keep_write_dir: self.keep,
            data_dirs: self.data_dirs.clone(),
            engine: self.engine.clone(),
            game: game.clone(),
            sides,
            ally_teams: Vec::new(),
            speed: self.speed,
        }
    }
}

/// An error naming the first of `options` (given with `flag`) for a team past the last of `teams`.
fn check_teams<T: std::fmt::Debug>(
    flag: &str,
    options: &[T],
    team: impl Fn(&T) -> Option<usize>,
    teams: usize,
) -> anyhow::Result<()> {
    match options.iter().find(|o| team(o).is_some_and(|t| t >= teams)) {
        Some(bad) => anyhow::bail!("{flag} {bad:?}: there are only teams 0 to {}", teams - 1),
        None => Ok(()),
    }
}

/// `braiin match`: plays the match(es) and prints the summary; an engine failure is an error.
pub fn run_match(args: &MatchOptions) -> anyhow::Result<()> {
    let teams = args.ais.len();
    check_teams("--ai-option", &args.ai_options, |o| o.team, teams)?;
    check_teams("--side", &args.sides, |o| o.team, teams)?;
    if let Some(speed) = args.speed.filter(|s| !(s.is_finite() && *s > 0.0)) {
        anyhow::bail!("--speed {speed}: a game speed is a positive number (1: real time)");
    }
    let game = args.game().map_err(anyhow::Error::msg)?;
    let mut per_minute = Vec::new();
    let mut failed = Vec::new();
    let repeat = args.repeat.max(1);
    for i in 0..repeat {
        let config = args.to_config_for(&game, i);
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
        // One write dir for a whole series (tables carried over) keeps only the last game's
        // infolog.txt; each game's is kept beside it.
        if let (true, Some(dir)) = (repeat > 1 && args.write_dir.is_some(), &summary.write_dir) {
            let kept = dir.join(format!("infolog-{}.txt", config.seed));
            if let Err(e) = std::fs::write(&kept, &summary.infolog) {
                eprintln!("cannot keep the infolog as {}: {e}", kept.display());
            }
        }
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

    #[test]
    fn ai_options_reach_the_teams_they_name() {
        let options = MatchOptions {
            ais: vec!["BrAIIn".parse().unwrap(), "KAIK".parse().unwrap()],
            ai_options: vec![
                parse_ai_option("pretrained=t.bin").unwrap(),
                parse_ai_option("0:learning=false").unwrap(),
            ],
            ..MatchOptions::default()
        };
        let config = options.to_config();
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
    fn swapped_sides_meet_both_diagonals_of_starts() {
        let options = MatchOptions {
            ais: vec!["BrAIIn".parse().unwrap(), "KAIK".parse().unwrap()],
            sides: vec!["1:CORE".parse().unwrap()],
            swap_sides: true,
            seed: 83,
            ..MatchOptions::default()
        };
        let played: Vec<(Side, u64)> = (0..8)
            .map(|i| {
                let config = options.to_config_for(&GameChoice::Test, i);
                (config.sides[0], config.seed % 2)
            })
            .collect();
        for side in [Side::Arm, Side::Core] {
            for parity in [0, 1] {
                let n = played.iter().filter(|&&p| p == (side, parity)).count();
                assert_eq!(n, 2, "{side:?} on seed parity {parity}: {played:?}");
            }
        }
        let config = options.to_config_for(&GameChoice::Test, 2);
        assert_eq!(config.sides, vec![Side::Core, Side::Arm]);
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
