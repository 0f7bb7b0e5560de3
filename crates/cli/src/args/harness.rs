//! `braiin match`, `braiin install`, `braiin install-timed` and `braiin cost`: the real engine.

use super::options_args;
use braiin_harness::{AiOption, AiSpec, MapKind, SideOption};
use std::path::PathBuf;

options_args! {
    /// Arguments of `braiin match`.
    pub struct MatchArgs => braiin_harness::MatchOptions {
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
        /// Side length of the generated map in squares of 8 elmos (a multiple of 128; default 256 for
        /// the test game, 512 for other games).
        #[arg(long)]
        pub map_size: Option<u32>,
        /// The game: `test` (our generated test game, the default), `ba` (Balanced Annihilation from
        /// $BRAIIN_GAMES_DIR or a `shared/games` dir beside the repository), a game's name, or the path
        /// of an .sdz archive.
        #[arg(long)]
        pub game: Option<String>,
        /// A team's side (faction) in games that have several: `CORE` for every team or `TEAM:CORE`
        /// for one (repeatable; default ARM).
        #[arg(long = "side")]
        pub sides: Vec<SideOption>,
        /// In a series (--repeat), every second pair of matches flips every team's side (ARM <->
        /// CORE; the seed's parity picks the generated map's diagonal of starts, so each side
        /// plays from both).
        #[arg(long)]
        pub swap_sides: bool,
        /// The kind of generated map: plain (the test game's, its default), land (hills, geothermal
        /// vents; the default for other games), lakes (land with lakes deep enough for ships), island
        /// (islands in a sea) or flat (the land map's layout on level ground).
        #[arg(long)]
        pub map_kind: Option<MapKind>,
        /// Seed of the generated map's relief.
        #[arg(long, default_value_t = 0)]
        pub map_seed: u64,
        /// Wall-clock limit in seconds (default: 60, or 120 for a game other than the test game, plus
        /// 30 per game minute).
        #[arg(long)]
        pub timeout: Option<f64>,
        /// Write dir for the engine (kept afterwards; a series there keeps each game's log as
        /// infolog-SEED.txt); default: a temporary one.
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
        #[arg(long = "ai-option", value_parser = braiin_harness::parse_ai_option)]
        pub ai_options: Vec<AiOption>,
        /// Hold the game at this speed (1: real time, as a player's game runs) instead of as fast
        /// as the machine can run it.
        #[arg(long)]
        pub speed: Option<f64>,
    }
}

options_args! {
    /// Arguments of `braiin install`.
    pub struct InstallArgs => braiin_harness::install::InstallOptions {
        /// The Spring data dir to install into (default: ~/.spring).
        #[arg(long)]
        pub data_dir: Option<PathBuf>,
        /// The built AI library (default: $BRAIIN_AI_LIB, else libbraiin.so next to this program).
        #[arg(long)]
        pub lib: Option<PathBuf>,
    }
}

options_args! {
    /// Arguments of `braiin install-timed`.
    pub struct InstallTimedArgs => braiin_harness::timed::InstallTimedOptions {
        /// The AI to wrap, `ShortName` or `ShortName:version` (e.g. KAIK, AAI:0.9, BrAIIn); repeatable.
        #[arg(long = "ai", required = true)]
        pub ais: Vec<AiSpec>,
        /// The data dir to install into (pass it to `braiin match --data-dir`).
        #[arg(long)]
        pub into: PathBuf,
        /// More data dirs to find the AIs in (searched before ~/.spring and the engine's dirs).
        #[arg(long = "data-dir")]
        pub data_dirs: Vec<PathBuf>,
        /// The timing wrapper (default: $BRAIIN_TIMED_AI_LIB, else libbraiin_timed_ai.so next to this program).
        #[arg(long)]
        pub wrapper: Option<PathBuf>,
    }
}

options_args! {
    /// Arguments of `braiin cost`.
    pub struct CostArgs => braiin_harness::timed::CostOptions {
        /// The AIs to measure, each as team 0 against the opponent (repeatable).
        #[arg(long = "ai", default_values = ["NullAI", "KAIK", "AAI", "BrAIIn"])]
        pub ais: Vec<AiSpec>,
        /// The opponent, team 1 (not timed).
        #[arg(long, default_value = "NullAI")]
        pub opponent: AiSpec,
        /// Game-time limit per match in minutes.
        #[arg(long, default_value_t = 10.0)]
        pub minutes: f64,
        /// The first seed (start positions); matches use seed, seed + 1, ...
        #[arg(long, default_value_t = 1)]
        pub seed: u64,
        /// Matches per AI.
        #[arg(long, default_value_t = 3)]
        pub repeat: u32,
        /// Data dirs holding AIs to measure (e.g. where `braiin install` put BrAIIn); repeatable.
        #[arg(long = "data-dir")]
        pub data_dirs: Vec<PathBuf>,
        /// Where to install the timed AIs (kept); default: a temporary dir, removed at the end.
        #[arg(long)]
        pub timed_dir: Option<PathBuf>,
        /// The timing wrapper (default: $BRAIIN_TIMED_AI_LIB, else libbraiin_timed_ai.so next to this program).
        #[arg(long)]
        pub wrapper: Option<PathBuf>,
        /// Print one JSON object per match instead of the tables.
        #[arg(long)]
        pub json: bool,
        /// The game, as for `braiin match --game` (`test` by default, `ba`, a name or an .sdz path).
        #[arg(long)]
        pub game: Option<String>,
        /// A team's side, as for `braiin match --side` (team 0 is the measured AI, 1 the opponent).
        #[arg(long = "side")]
        pub sides: Vec<SideOption>,
        /// The kind of generated map, as for `braiin match --map-kind`.
        #[arg(long)]
        pub map_kind: Option<MapKind>,
        /// Side length of the generated map in squares, as for `braiin match --map-size`.
        #[arg(long)]
        pub map_size: Option<u32>,
    }
}
