//! `braiin dump-game`: a game file ([`braiin_ai::game_file::GameFile`]) made by the engine. BrAIIn
//! plays team 0 of a match of a few game seconds against NullAI with its `dump_game` option set;
//! it writes the file at the first frame, and the match ends at its time limit.

use std::path::{Path, PathBuf};
use std::time::Duration;

use braiin_ai::game_file::{GameFile, OPTION_DUMP_GAME};
use braiin_ai::log_lines::GAME_FILE_TAG;

use crate::game::{GameChoice, MapChoice};
use crate::runner::{play, relevant_lines, AiSpec, MatchConfig};
use crate::summary::MapFacts;

/// Game seconds the dump's match lasts: the file is written at the first frame; the time limit
/// ends the game soon after.
pub const DUMP_GAME_SECONDS: f64 = 2.0;

/// What to dump.
#[derive(Debug, Clone)]
pub struct DumpOptions {
    pub game: GameChoice,
    pub map: MapChoice,
    /// Where the game file goes (its directory is created).
    pub out: PathBuf,
    /// More data dirs to read, e.g. one BrAIIn is installed in.
    pub data_dirs: Vec<PathBuf>,
    /// The spring-headless binary; `None`: the match runner's default.
    pub engine: Option<PathBuf>,
    /// Wall-clock limit; `None`: the match runner's default.
    pub timeout: Option<Duration>,
    /// Write dir for the engine (kept); `None`: a temporary one, removed after success.
    pub write_dir: Option<PathBuf>,
}

impl DumpOptions {
    /// A dump of `game` on `map` into `out`, with every other setting at its default.
    pub fn new(game: GameChoice, map: MapChoice, out: &Path) -> Self {
        DumpOptions {
            game,
            map,
            out: out.to_path_buf(),
            data_dirs: Vec::new(),
            engine: None,
            timeout: None,
            write_dir: None,
        }
    }
}

/// A game file written and read back.
#[derive(Debug, Clone)]
pub struct Dumped {
    pub file: GameFile,
    /// Where it is (absolute).
    pub path: PathBuf,
    pub bytes: u64,
    /// Wall seconds of the engine's run.
    pub wall_seconds: f64,
    /// The map as the game's rules (Lua) saw it, when they report it: a check on the file's map.
    pub map_facts: Option<MapFacts>,
}

/// Runs the engine with BrAIIn asked to write the game file, then reads the file back. The match
/// must end normally, the AI must say it wrote the file, and the file must load.
pub fn dump_game(options: &DumpOptions) -> anyhow::Result<Dumped> {
    let out = std::path::absolute(&options.out)
        .map_err(|e| anyhow::anyhow!("bad --out {}: {e}", options.out.display()))?;
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
    }
    let mut braiin = AiSpec::new(braiin_ai::SHORT_NAME);
    braiin.options = vec![
        (OPTION_DUMP_GAME.to_string(), out.display().to_string()),
        // a dump learns nothing and saves no tables
        ("learning".to_string(), "false".to_string()),
    ];
    let mut config = MatchConfig::new(&[], DUMP_GAME_SECONDS / 60.0, 1);
    config.ais = vec![braiin, AiSpec::new("NullAI")];
    config.game = options.game.clone();
    config.map = options.map.clone();
    config.data_dirs = options.data_dirs.clone();
    config.engine = options.engine.clone();
    config.timeout = options.timeout;
    config.write_dir = options.write_dir.clone();
    let summary = play(&config)
        .map_err(|e| anyhow::anyhow!("the engine run for the game file failed: {e}"))?;
    let written = format!("{GAME_FILE_TAG}{}", out.display());
    if !summary.infolog.contains(&written) {
        let failure: Vec<&str> = summary
            .infolog
            .lines()
            .filter(|l| l.contains("game file"))
            .collect();
        anyhow::bail!(
            "BrAIIn did not write the game file {} (its log: {}):\n{}",
            out.display(),
            crate::game::joined_or(&failure, "\n", "nothing about the game file"),
            relevant_lines(&summary.infolog)
        );
    }
    let file = GameFile::load(&out)?;
    let bytes = std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0);
    Ok(Dumped {
        file,
        path: out,
        bytes,
        wall_seconds: summary.wall_seconds,
        map_facts: summary.map_facts,
    })
}

/// One line about a dumped file, for the command line.
pub fn describe(dumped: &Dumped) -> String {
    let f = &dumped.file;
    let map = &f.map.info;
    format!(
        "{}: game '{}' {}, {} unit defs; map '{}' {}x{} elmos, {} metal spots, wind {}-{}, tide {}, \
         heights {}x{} every {} elmos; start metal {}/{}, energy {}/{}; {} bytes in {:.1} s",
        dumped.path.display(),
        f.game.name,
        f.game.version,
        f.unit_defs.len(),
        f.map.name,
        map.width,
        map.height,
        map.metal_spots.len(),
        map.min_wind,
        map.max_wind,
        map.tidal_strength,
        f.map.heights.columns,
        f.map.heights.rows,
        f.map.heights.step,
        f.start.metal.current,
        f.start.metal.storage,
        f.start.energy.current,
        f.start.energy.storage,
        dumped.bytes,
        dumped.wall_seconds
    )
}
