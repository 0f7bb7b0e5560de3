//! Plays one headless match: prepares a private write dir (content, AI configs, start script),
//! runs spring-headless with a wall-clock timeout and reads the result from the infolog.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::str::FromStr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::content;
use crate::game::{self, GameChoice, MapChoice, Side};
use crate::map;
use crate::script::{check_ally_teams, ScriptTeam, StartScript};
use crate::summary::{parse_map_facts, parse_progress, parse_result, MatchSummary, RESULT_TAG};
use braiin_sim::testgame::MapSpec;

/// Where Debian's `spring` package puts the headless engine.
pub const DEFAULT_ENGINE: &str = "/usr/games/spring-headless";

/// Whether a spring-headless to run is there: [`DEFAULT_ENGINE`], or one `$BRAIIN_SPRING_HEADLESS`
/// names.
pub fn engine_installed() -> bool {
    std::path::Path::new(DEFAULT_ENGINE).is_file()
        || std::env::var_os("BRAIIN_SPRING_HEADLESS").is_some()
}
/// Data dirs of the installed engine that hold bundled AIs.
pub const SYSTEM_DATA_DIRS: [&str; 2] = ["/usr/lib/spring", "/usr/share/games/spring"];
/// Exit code of spring-headless when a Skirmish AI crashed it.
pub const AI_CRASH_EXIT_CODE: i32 = 21;

/// The version suffix of an AI installed behind the timing wrapper (`braiin install-timed`).
pub const TIMED_SUFFIX: &str = "-timed";

/// An AI to play a team: `ShortName` or `ShortName:version` on the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct AiSpec {
    pub short_name: String,
    /// `None`: the highest version installed.
    pub version: Option<String>,
    /// AI options for the start script.
    pub options: Vec<(String, String)>,
}

impl AiSpec {
    pub fn new(short_name: &str) -> Self {
        AiSpec {
            short_name: short_name.to_string(),
            version: None,
            options: Vec::new(),
        }
    }
}

impl FromStr for AiSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (name, version) = match s.split_once(':') {
            Some((n, v)) => (n, Some(v.to_string())),
            None => (s, None),
        };
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(format!(
                "{s:?} is not an AI short name (e.g. KAIK or KAIK:0.13)"
            ));
        }
        Ok(AiSpec {
            short_name: name.to_string(),
            version,
            options: Vec::new(),
        })
    }
}

/// One match to play.
#[derive(Debug, Clone)]
pub struct MatchConfig {
    /// One AI per team (2 to 4 teams).
    pub ais: Vec<AiSpec>,
    /// Game-time limit in minutes.
    pub minutes: f64,
    /// Chooses the start positions; recorded in the summary and the start script.
    pub seed: u64,
    pub map: MapChoice,
    /// Wall-clock limit; `None`: 60 s (120 s for an archive game) plus 30 s per game minute.
    pub timeout: Option<Duration>,
    /// The write dir to use (created); `None`: a fresh directory under the system temp dir.
    pub write_dir: Option<PathBuf>,
    /// Keep the write dir after a successful match (it is always kept after a failure).
    pub keep_write_dir: bool,
    /// More data dirs to read (e.g. one that holds an AI installed under `AI/Skirmish/`).
    pub data_dirs: Vec<PathBuf>,
    /// The spring-headless binary; `None`: $BRAIIN_SPRING_HEADLESS or [`DEFAULT_ENGINE`].
    pub engine: Option<PathBuf>,
    /// The game: our test game (default) or an installed archive such as Balanced Annihilation.
    pub game: GameChoice,
    /// Each team's side (faction), by team; teams without one play ARM. The test game has one side.
    pub sides: Vec<Side>,
    /// Each team's ally team, by team, numbered from 0 without gaps (e.g. `[0, 0, 1]`: teams 0 and
    /// 1 allied against team 2); empty: free for all.
    pub ally_teams: Vec<usize>,
    /// The game speed the engine holds (1: real time, as players play); `None`: as fast as the
    /// machine runs it.
    pub speed: Option<f64>,
}

impl MatchConfig {
    /// A match of these AIs on the generated map.
    pub fn new(ais: &[&str], minutes: f64, seed: u64) -> Self {
        MatchConfig {
            ais: ais.iter().map(|a| AiSpec::new(a)).collect(),
            minutes,
            seed,
            map: MapChoice::Generated(MapSpec::default()),
            timeout: None,
            write_dir: None,
            keep_write_dir: false,
            data_dirs: Vec::new(),
            engine: None,
            game: GameChoice::Test,
            sides: Vec::new(),
            ally_teams: Vec::new(),
            speed: None,
        }
    }

    /// The side of team `team`.
    pub fn side(&self, team: usize) -> Side {
        self.sides.get(team).copied().unwrap_or_default()
    }

    fn timeout(&self) -> Duration {
        // an archive game such as BA takes longer to load than the test game
        let start = if self.game.is_test() { 60.0 } else { 120.0 };
        // a held speed takes 60 / speed wall seconds per game minute, on top of the margin
        let held = self.speed.map_or(0.0, |speed| 60.0 / speed.max(0.01));
        self.timeout
            .unwrap_or_else(|| Duration::from_secs_f64(start + (30.0 + held) * self.minutes))
    }

    fn engine(&self) -> PathBuf {
        self.engine
            .clone()
            .or_else(|| std::env::var_os("BRAIIN_SPRING_HEADLESS").map(PathBuf::from))
            .unwrap_or_else(|| PathBuf::from(DEFAULT_ENGINE))
    }
}

/// Why a match produced no result.
#[derive(Debug, thiserror::Error)]
pub enum MatchError {
    #[error("bad match setup: {0}")]
    Config(String),
    #[error("cannot prepare the write dir {dir}: {source}")]
    Io {
        dir: PathBuf,
        source: std::io::Error,
    },
    #[error("the engine {0} was not found (install the Debian package `spring`, or set BRAIIN_SPRING_HEADLESS)")]
    EngineMissing(PathBuf),
    #[error(
        "Skirmish AI {name} (version {version}) is not installed in any of: {searched} \
         (an AI lives in <data dir>/AI/Skirmish/<name>/<version>/; pass its data dir with --data-dir; \
         `cargo xtask install` installs BrAIIn into ~/.spring)"
    )]
    AiNotFound {
        name: String,
        version: String,
        searched: String,
    },
    #[error("a Skirmish AI failed to load or crashed (infolog {infolog}):\n{lines}")]
    AiFailed { infolog: PathBuf, lines: String },
    #[error("the engine exited with {status} (infolog {infolog}):\n{lines}")]
    EngineFailed {
        status: String,
        infolog: PathBuf,
        lines: String,
    },
    #[error("no result after {seconds:.0} wall seconds; the engine was stopped (infolog {infolog}):\n{lines}")]
    Timeout {
        seconds: f64,
        infolog: PathBuf,
        lines: String,
    },
    #[error("the game ended without a result line (infolog {infolog}):\n{lines}")]
    NoResult { infolog: PathBuf, lines: String },
    #[error("the game's rules (LuaRules) raised an error, so its statistics are not to be trusted (infolog {infolog}):\n{lines}")]
    RulesFailed { infolog: PathBuf, lines: String },
}

impl MatchError {
    /// The match's infolog, when the engine ran.
    pub fn infolog_path(&self) -> Option<&Path> {
        match self {
            MatchError::AiFailed { infolog, .. }
            | MatchError::EngineFailed { infolog, .. }
            | MatchError::Timeout { infolog, .. }
            | MatchError::NoResult { infolog, .. }
            | MatchError::RulesFailed { infolog, .. } => Some(infolog),
            _ => None,
        }
    }
}

/// A resolved AI: where it is installed.
#[derive(Debug, Clone)]
struct InstalledAi {
    short_name: String,
    version: String,
}

fn io_err(dir: &Path) -> impl FnOnce(std::io::Error) -> MatchError + '_ {
    move |source| MatchError::Io {
        dir: dir.to_path_buf(),
        source,
    }
}

fn fresh_write_dir() -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    std::env::temp_dir().join(format!(
        "braiin-match-{}-{}-{nanos}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ))
}

/// The user's own data dir (`~/.spring`), when there is one. The engine runs with HOME set to the
/// write dir, so this one is passed on explicitly.
fn user_data_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(std::env::var_os("HOME")?).join(".spring");
    dir.is_dir().then_some(dir)
}

/// Data dirs the engine reads besides the write dir and its system dirs.
fn extra_data_dirs(config: &MatchConfig) -> Vec<PathBuf> {
    config
        .data_dirs
        .iter()
        .map(PathBuf::as_path)
        .map(absolute)
        .chain(user_data_dir())
        .collect()
}

/// `path` from the root: the engine refuses relative data dirs, and runs in the write dir.
fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// Data dirs searched for Skirmish AIs, in the engine's order of preference.
fn ai_search_dirs(write_dir: &Path, config: &MatchConfig) -> Vec<PathBuf> {
    let mut dirs = vec![write_dir.to_path_buf()];
    dirs.extend(extra_data_dirs(config));
    dirs.extend(SYSTEM_DATA_DIRS.iter().map(PathBuf::from));
    dirs
}

/// Orders versions like "0.9" < "0.13" (numeric parts compared as numbers).
fn version_key(version: &str) -> Vec<(u64, String)> {
    version
        .split(['.', '-'])
        .map(|part| (part.parse().unwrap_or(0), part.to_string()))
        .collect()
}

/// The newest version, leaving out timed copies (`braiin install-timed`) unless nothing else is
/// installed: a timed copy is asked for by its full version.
fn newest_version(versions: &[String]) -> Option<String> {
    let is_timed = |v: &&String| v.ends_with(TIMED_SUFFIX);
    let newest = |timed: bool| {
        versions
            .iter()
            .filter(|v| is_timed(v) == timed)
            .max_by_key(|v| version_key(v))
            .cloned()
    };
    newest(false).or_else(|| newest(true))
}

fn resolve_ai(spec: &AiSpec, dirs: &[PathBuf]) -> Result<InstalledAi, MatchError> {
    let mut versions: Vec<String> = Vec::new();
    for dir in dirs {
        let ai_dir = dir.join("AI/Skirmish").join(&spec.short_name);
        let Ok(entries) = fs::read_dir(&ai_dir) else {
            continue;
        };
        for entry in entries.flatten() {
            if entry.path().join("AIInfo.lua").is_file() {
                versions.push(entry.file_name().to_string_lossy().into_owned());
            }
        }
    }
    let found = match &spec.version {
        Some(v) => versions.iter().find(|x| *x == v).cloned(),
        None => newest_version(&versions),
    };
    found
        .map(|version| InstalledAi {
            short_name: spec.short_name.clone(),
            version,
        })
        .ok_or_else(|| MatchError::AiNotFound {
            name: spec.short_name.clone(),
            version: spec.version.clone().unwrap_or_else(|| "any".into()),
            searched: dirs
                .iter()
                .filter(|d| d.is_dir())
                .map(|d| d.join("AI/Skirmish").display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// Start positions for `teams` teams from the map's list: opposite corners for two teams, picked
/// and ordered by the seed.
fn choose_starts(
    starts: &[(f32, f32)],
    teams: usize,
    seed: u64,
) -> Result<Vec<(f32, f32)>, MatchError> {
    if teams > starts.len() {
        return Err(MatchError::Config(format!(
            "{teams} teams but the map has {} start positions",
            starts.len()
        )));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut order: Vec<usize> = (0..starts.len()).collect();
    if teams == 2 && starts.len() >= 4 {
        // the generated map lists its corners as diagonal pairs (0,1) and (2,3)
        let pair = if seed % 2 == 0 { [0, 1] } else { [2, 3] };
        order = pair.to_vec();
    }
    order.shuffle(&mut rng);
    Ok(order.into_iter().take(teams).map(|i| starts[i]).collect())
}

/// Messages every headless run prints (no OpenGL), never the cause of a failure.
const HEADLESS_NOISE: [&str; 7] = [
    "FBO",
    "PBO",
    "atlas",
    "TreeDrawer",
    "InfoTexture",
    "GLDebug",
    "[VFS]",
];

/// Lines of the infolog worth showing when something went wrong: errors and AI messages, then the
/// last lines of game time.
pub fn relevant_lines(infolog: &str) -> String {
    let useful: Vec<&str> = infolog
        .lines()
        .filter(|l| !HEADLESS_NOISE.iter().any(|n| l.contains(n)))
        .collect();
    let mut picked: Vec<&str> = useful
        .iter()
        .copied()
        .filter(|l| {
            let lower = l.to_lowercase();
            [
                "error",
                "fail",
                "skirmish ai",
                "exception",
                "signal",
                "crash",
            ]
            .iter()
            .any(|w| lower.contains(w))
        })
        .collect();
    if picked.len() > 40 {
        picked.drain(..picked.len() - 40);
    }
    // the game's last lines, before the engine's shutdown messages
    let end = useful
        .iter()
        .position(|l| l.contains(RESULT_TAG) || l.contains("[Game::KillLua]"))
        .unwrap_or(useful.len());
    let in_game: Vec<&str> = useful[..end]
        .iter()
        .copied()
        .filter(|l| l.contains("[f="))
        .collect();
    for l in &in_game[in_game.len().saturating_sub(10)..] {
        if !picked.contains(l) {
            picked.push(l);
        }
    }
    // stack traces have very long lines; the start says enough
    picked
        .iter()
        .map(|l| match l.char_indices().nth(MAX_LINE_CHARS) {
            Some((cut, _)) => format!("{}...", &l[..cut]),
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

const MAX_LINE_CHARS: usize = 240;

/// Engine messages that mean a Skirmish AI is not playing: it was not found, its library did not
/// load, its INIT failed (the engine then removes it), it was removed from its team, or it crashed
/// the engine (the crash handler names the AI).
const AI_FAILURE_MARKERS: [&str; 8] = [
    "This stacktrace indicates a problem with a skirmish AI",
    "handling EVENT_INIT",
    "Failed to initialize an AI for team",
    "has no handleEvent function",
    REMOVED_MARKER,
    "unknown skirmish AI",
    "required AI Interface for Skirmish AI",
    "AI Interface <C-0.1>: severety",
];

/// The infolog lines of Lua errors in the game's rules (the engine logs them and plays on).
fn rules_errors(infolog: &str) -> Vec<&str> {
    infolog
        .lines()
        .filter(|l| l.contains("[LuaRules::") && l.contains("error="))
        .collect()
}

/// The infolog lines saying an AI failed before the game's result (empty: none did). The result
/// ends the game: BA then removes the losing team, and its AI with it; the engine may remove a
/// defeated team's AI a frame or so before the result is written (seen at real-time speed), so a
/// removal in the last second before the result is the game's end too.
fn ai_failures(infolog: &str) -> Vec<&str> {
    let result = infolog.find(RESULT_TAG);
    let played = result.map_or(infolog, |at| &infolog[..at]);
    let end_frame = result.and_then(|at| {
        let line_start = infolog[..at].rfind('\n').map_or(0, |n| n + 1);
        line_frame(&infolog[line_start..at])
    });
    played
        .lines()
        .filter(|l| AI_FAILURE_MARKERS.iter().any(|m| l.contains(m)))
        .filter(|l| {
            let at_the_end = end_frame
                .zip(line_frame(l))
                .is_some_and(|(end, f)| f + REMOVAL_GRACE_FRAMES >= end);
            !(l.contains(REMOVED_MARKER) && at_the_end)
        })
        .collect()
}

/// The engine's message when it takes an AI off its team.
const REMOVED_MARKER: &str = "being removed from team";
/// A removal this close to the result (frames) is the defeated team's, not a failure.
const REMOVAL_GRACE_FRAMES: i64 = 30;

/// The game frame an infolog line was written at (`[f=0033579]`), if it says.
fn line_frame(line: &str) -> Option<i64> {
    let start = line.find("[f=")? + 3;
    let end = start + line[start..].find(']')?;
    line[start..end].trim().parse().ok()
}

/// What [`prepare`] wrote: the start script, the map's name and the engine config (archive games).
struct Prepared {
    script: PathBuf,
    map_name: String,
    engine_config: Option<PathBuf>,
}

/// Writes content, AI configs and the start script into `write_dir`.
fn prepare(
    write_dir: &Path,
    config: &MatchConfig,
    ais: &[InstalledAi],
) -> Result<Prepared, MatchError> {
    fs::create_dir_all(write_dir).map_err(io_err(write_dir))?;
    // a non-empty certificate file stops the engine's online check at every start
    let dot_spring = write_dir.join(".spring");
    fs::create_dir_all(&dot_spring).map_err(io_err(write_dir))?;
    fs::write(
        dot_spring.join("cacert.pem"),
        "# offline: headless matches need no certificates\n",
    )
    .map_err(io_err(write_dir))?;

    let archive = match &config.game {
        GameChoice::Test => {
            if let Some(team) = (0..ais.len()).find(|&t| config.side(t) != Side::Arm) {
                return Err(MatchError::Config(format!(
                    "team {team}: the test game has one side ({})",
                    content::SIDE
                )));
            }
            None
        }
        GameChoice::Archive(archive) => Some(archive),
    };
    let maps_dir = write_dir.join("maps");
    // Ok: the map written here; Err: an installed map's name
    let written = match &config.map {
        MapChoice::Generated(spec) => Ok(map::write_map(&maps_dir, spec)),
        MapChoice::Terrain(spec) => Ok(map::write_terrain(&maps_dir, spec)),
        MapChoice::Installed(name) => Err(name.clone()),
    };
    let (map_name, starts) = match written {
        Ok(map) => {
            let map = map.map_err(io_err(write_dir))?;
            (
                map.name.clone(),
                Some(choose_starts(&map.start_positions, ais.len(), config.seed)?),
            )
        }
        Err(name) => (name, None),
    };
    if archive.is_none() {
        content::write_game(&write_dir.join("games")).map_err(io_err(write_dir))?;
    }
    let engine_config = match archive {
        Some(archive) => {
            Some(game::prepare_write_dir(write_dir, archive).map_err(io_err(write_dir))?)
        }
        // AAI brings its own configs for real games; ours is for the test game
        None => {
            for ai in ais.iter().filter(|a| a.short_name == "AAI") {
                content::write_aai_config(write_dir, &ai.version).map_err(io_err(write_dir))?;
            }
            None
        }
    };
    let script = StartScript {
        game_type: config.game.game_type(),
        map_name: map_name.clone(),
        teams: ais
            .iter()
            .zip(&config.ais)
            .enumerate()
            .map(|(i, (ai, spec))| ScriptTeam {
                ai_short_name: ai.short_name.clone(),
                ai_version: ai.version.clone(),
                start: starts.as_ref().map(|s| s[i]),
                options: spec.options.clone(),
                side: match archive {
                    None => content::SIDE.to_string(),
                    Some(_) => config.side(i).ba_name().to_string(),
                },
            })
            .collect(),
        max_game_seconds: (config.minutes * 60.0).round() as u32,
        speed: config.speed,
        seed: config.seed,
        modoptions: match archive {
            None => Vec::new(),
            Some(_) => game::modoptions(),
        },
        ally_teams: config.ally_teams.clone(),
    };
    let path = write_dir.join("script.txt");
    fs::write(&path, script.render()).map_err(io_err(write_dir))?;
    Ok(Prepared {
        script: path,
        map_name,
        engine_config,
    })
}

/// Plays the match and summarises it.
pub fn play(config: &MatchConfig) -> Result<MatchSummary, MatchError> {
    if !(2..=4).contains(&config.ais.len()) {
        return Err(MatchError::Config(format!(
            "a match needs 2 to 4 AIs, got {}",
            config.ais.len()
        )));
    }
    check_ally_teams(&config.ally_teams, config.ais.len()).map_err(MatchError::Config)?;
    if !(config.minutes > 0.0 && config.minutes <= 600.0) {
        return Err(MatchError::Config(format!(
            "--minutes {} is not in (0, 600]",
            config.minutes
        )));
    }
    let engine = config.engine();
    if !engine.is_file() {
        return Err(MatchError::EngineMissing(engine));
    }
    let (write_dir, chosen_dir) = match &config.write_dir {
        Some(d) => (absolute(d), true),
        None => (fresh_write_dir(), false),
    };
    let search = ai_search_dirs(&write_dir, config);
    let ais: Vec<InstalledAi> = config
        .ais
        .iter()
        .map(|a| resolve_ai(a, &search))
        .collect::<Result<_, _>>()?;
    let Prepared {
        script,
        map_name,
        engine_config,
    } = prepare(&write_dir, config, &ais)?;

    let infolog_path = write_dir.join("infolog.txt");
    let stdout = fs::File::create(write_dir.join("stdout.txt")).map_err(io_err(&write_dir))?;
    let stderr = fs::File::create(write_dir.join("stderr.txt")).map_err(io_err(&write_dir))?;
    let extra: Vec<String> = extra_data_dirs(config)
        .iter()
        .map(|d| d.display().to_string())
        .collect();
    let started = Instant::now();
    let mut command = Command::new(&engine);
    if let Some(engine_config) = &engine_config {
        command.arg("--config").arg(engine_config);
    }
    let mut child = command
        .arg("--write-dir")
        .arg(&write_dir)
        .arg(&script)
        .current_dir(&write_dir)
        // the engine reads ~/.spring (and its cacert.pem) from HOME; keep the user's own out of it
        .env("HOME", &write_dir)
        .env("SPRING_DATADIR", extra.join(":"))
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(stderr)
        .spawn()
        .map_err(|e| MatchError::Io {
            dir: engine.clone(),
            source: e,
        })?;

    let timeout = config.timeout();
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break Some(status),
            Ok(None) if started.elapsed() >= timeout => {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(50)),
            Err(e) => {
                return Err(MatchError::Io {
                    dir: write_dir.clone(),
                    source: e,
                })
            }
        }
    };
    let wall_seconds = started.elapsed().as_secs_f64();
    // the engine logs game text as it is, not always UTF-8 (BA's does not)
    let read_lossy =
        |path: &Path| fs::read(path).map(|bytes| String::from_utf8_lossy(&bytes).into_owned());
    let infolog = read_lossy(&infolog_path);
    let Some(status) = status else {
        return Err(MatchError::Timeout {
            seconds: wall_seconds,
            infolog: infolog_path,
            lines: relevant_lines(&infolog.unwrap_or_default()),
        });
    };
    let Ok(infolog) = infolog else {
        // it stopped before its log opened: what it said is on its stderr
        let stderr = read_lossy(&write_dir.join("stderr.txt")).unwrap_or_default();
        return Err(MatchError::EngineFailed {
            status: status.to_string(),
            infolog: infolog_path,
            lines: format!(
                "no infolog was written; its stderr:\n{}",
                relevant_lines(&stderr)
            ),
        });
    };
    let lines = || relevant_lines(&infolog);

    let failures = ai_failures(&infolog);
    if status.code() == Some(AI_CRASH_EXIT_CODE) || !failures.is_empty() {
        // a crashed or removed AI: whatever the game did next says nothing about the AI
        return Err(MatchError::AiFailed {
            infolog: infolog_path,
            lines: format!("{}\n...\n{}", failures.join("\n"), lines()),
        });
    }
    if !status.success() {
        return Err(MatchError::EngineFailed {
            status: status.to_string(),
            infolog: infolog_path,
            lines: lines(),
        });
    }
    let names: Vec<String> = ais
        .iter()
        .map(|a| format!("{} {}", a.short_name, a.version))
        .collect();
    let rules_failures = rules_errors(&infolog);
    if !rules_failures.is_empty() {
        return Err(MatchError::RulesFailed {
            infolog: infolog_path,
            lines: rules_failures.join("\n"),
        });
    }
    let mut result = match parse_result(&infolog, &names) {
        Ok(Some(r)) => r,
        Ok(None) => {
            return Err(MatchError::NoResult {
                infolog: infolog_path,
                lines: lines(),
            })
        }
        Err(e) => {
            return Err(MatchError::NoResult {
                infolog: infolog_path,
                lines: format!("{e}\n{}", lines()),
            })
        }
    };
    if !config.game.is_test() {
        for team in &mut result.teams {
            team.side = config.side(team.team as usize).ba_name().to_string();
        }
    }
    let (progress, map_facts) = match (parse_progress(&infolog), parse_map_facts(&infolog)) {
        (Ok(p), Ok(m)) => (p, m),
        (Err(e), _) | (_, Err(e)) => {
            return Err(MatchError::NoResult {
                infolog: infolog_path,
                lines: e,
            })
        }
    };
    let keep = config.keep_write_dir || chosen_dir;
    if !keep {
        let _ = fs::remove_dir_all(&write_dir);
    }
    Ok(MatchSummary {
        game: config.game.game_type(),
        map: map_name,
        seed: config.seed,
        minutes_limit: config.minutes,
        outcome: result.outcome,
        winner: result.winner,
        teams: result.teams,
        game_seconds: result.game_seconds,
        wall_seconds,
        progress,
        map_facts,
        write_dir: keep.then_some(write_dir),
        infolog,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ai_specs_parse() {
        assert_eq!("KAIK".parse::<AiSpec>().unwrap().version, None);
        assert_eq!(
            "KAIK:0.13".parse::<AiSpec>().unwrap().version.as_deref(),
            Some("0.13")
        );
        assert!("".parse::<AiSpec>().is_err());
        assert!("../x".parse::<AiSpec>().is_err());
    }

    #[test]
    fn two_teams_start_in_opposite_corners_and_the_seed_varies_them() {
        let starts = [
            (300.0, 300.0),
            (1700.0, 1700.0),
            (1700.0, 300.0),
            (300.0, 1700.0),
        ];
        let mut seen = std::collections::HashSet::new();
        for seed in 0..16 {
            let s = choose_starts(&starts, 2, seed).unwrap();
            assert_ne!(s[0], s[1]);
            assert_eq!(s[0].0 + s[1].0, 2000.0);
            assert_eq!(s[0].1 + s[1].1, 2000.0);
            seen.insert(format!("{:?}", s));
        }
        assert_eq!(seen.len(), 4);
        assert!(choose_starts(&starts, 5, 0).is_err());
    }

    #[test]
    fn engine_failure_lines_are_recognised() {
        let log = "[f=0000010] [LuaRules::RunCallInTraceback] error=2 (LUA_ERRRUN) callin=GameFrame trace=x\n\
                   [f=0000030] [Game::ClientReadNet] local skirmish AI \"X_0\" (ID: 0) being removed from team 0\n\
                   [f=0000040] Skirmish AI <BrAIIn-0.1.0>: [error] lost a unit\n";
        assert_eq!(rules_errors(log).len(), 1);
        assert_eq!(
            ai_failures(log).len(),
            1,
            "an AI's own error message is not a failure"
        );
        assert!(relevant_lines(log).contains("being removed"));
        let crash = "[f=0012961] [CrashHandler] Error: This stacktrace indicates a problem with a skirmish AI.";
        assert_eq!(ai_failures(crash).len(), 1);
        let after_the_end = format!(
            "[f=0021813] {RESULT_TAG}{{}}\n[f=0021815] [Game::ClientReadNet] local skirmish AI \"AAI_1\" (ID: 1) being removed from team 1\n"
        );
        assert!(ai_failures(&after_the_end).is_empty());
        let just_before_the_end = format!(
            "[f=0033579] [Game::ClientReadNet] local skirmish AI \"BrAIIn_0\" (ID: 0) being removed from team 0\n[f=0033580] {RESULT_TAG}{{}}\n"
        );
        assert!(ai_failures(&just_before_the_end).is_empty());
        let long_before_the_end = format!(
            "[f=0030000] [Game::ClientReadNet] local skirmish AI \"BrAIIn_0\" (ID: 0) being removed from team 0\n[f=0033580] {RESULT_TAG}{{}}\n"
        );
        assert_eq!(ai_failures(&long_before_the_end).len(), 1);
        let long = format!("[f=1] Error: {}", "x".repeat(1000));
        assert!(relevant_lines(&long).len() < 300);
    }

    #[test]
    fn versions_compare_by_number() {
        let mut v = vec!["0.13", "0.9", "1.0", "0.10"];
        v.sort_by_key(|x| version_key(x));
        assert_eq!(v, ["0.9", "0.10", "0.13", "1.0"]);
    }

    #[test]
    fn timed_copies_are_chosen_only_by_name() {
        let versions = |vs: &[&str]| vs.iter().map(|v| v.to_string()).collect::<Vec<_>>();
        assert_eq!(
            newest_version(&versions(&["0.1", "0.1-timed", "0.9-timed"])).as_deref(),
            Some("0.1")
        );
        assert_eq!(
            newest_version(&versions(&["0.1-timed"])).as_deref(),
            Some("0.1-timed")
        );
        assert_eq!(newest_version(&[]), None);
    }

    #[test]
    fn missing_ai_is_a_clear_error() {
        let dir = std::env::temp_dir().join("braiin-no-such-data-dir");
        let err = resolve_ai(&AiSpec::new("NoSuchAI"), &[dir]).unwrap_err();
        assert!(err.to_string().contains("NoSuchAI"), "{err}");
    }
}
