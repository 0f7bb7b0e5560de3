//! Games other than our test game: an installed archive such as Balanced Annihilation (`.sdz`),
//! found by name or path, and what its run's write dir needs so that it plays headless in Spring 106
//! and reports its statistics (see `shared/games/README.md` next to the repository):
//!  * the archive linked into the write dir's `games/`;
//!  * `LuaIntro/main.lua` of ours, read before the archive's, that turns water rendering off (BA's
//!    loading screen turns it on, and headless aborts on its shader), and `Water=0` in the engine
//!    config;
//!  * a widget of ours (`LuaUI/widgets/`), enabled in the game's widget config, that writes the
//!    result line the summary parses ([`crate::summary::RESULT_TAG`]) and a progress line every
//!    game minute ([`crate::summary::PROGRESS_TAG`]);
//!  * modoptions: commander-death ending, user widgets allowed, full speed, 1000 metal and energy at
//!    the start.

use std::fmt;
use std::fs;
use std::io::{self, Read};
use std::path::{Path, PathBuf};
use std::str::FromStr;

use braiin_sim::testgame::{MapKind, MapSpec, TerrainSpec};
use serde::{Deserialize, Serialize};

use crate::summary::{MAP_TAG, PROGRESS_TAG, RESULT_TAG};

/// Environment variable naming the directory that holds game archives.
pub const GAMES_DIR_ENV: &str = "BRAIIN_GAMES_DIR";
/// The games directory's path relative to an ancestor of the repository (or working dir).
pub const SHARED_GAMES: &str = "shared/games";
/// Balanced Annihilation's archive file, as `shared/games/` holds it.
pub const BA_ARCHIVE_FILE: &str = "balanced-annihilation-v15.8.2.sdz";
/// Balanced Annihilation's name as start scripts give it (`GameType`).
pub const BA_GAME_TYPE: &str = "Balanced Annihilation V15.8.2";
/// The stats widget's name (its `GetInfo().name`, the key in the widget config's order list).
pub const WIDGET_NAME: &str = "brAIIn match stats";
/// The widget's file in the write dir.
pub const WIDGET_PATH: &str = "LuaUI/widgets/braiin_match_stats.lua";
/// Game seconds between two progress lines.
pub const PROGRESS_SECONDS: u32 = 60;
/// The engine config written into the write dir of an archive game's run.
pub const ENGINE_CONFIG: &str = "springsettings.cfg";

const WIDGET_TEMPLATE: &str = concat!(
    include_str!("../content/json.lua"),
    include_str!("match_stats_widget.lua")
);

/// A faction: the start script's `Side` of a team.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Side {
    #[default]
    Arm,
    Core,
}

impl Side {
    /// The side's name in Balanced Annihilation's side data.
    pub fn ba_name(self) -> &'static str {
        match self {
            Side::Arm => "ARM",
            Side::Core => "CORE",
        }
    }

    pub fn other(self) -> Side {
        match self {
            Side::Arm => Side::Core,
            Side::Core => Side::Arm,
        }
    }
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.ba_name())
    }
}

impl FromStr for Side {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_uppercase().as_str() {
            "ARM" => Ok(Side::Arm),
            "CORE" | "COR" => Ok(Side::Core),
            _ => Err(format!("{s:?} is not a side (ARM or CORE)")),
        }
    }
}

/// One `--side`: `CORE` for every team or `TEAM:CORE` for one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SideOption {
    pub team: Option<usize>,
    pub side: Side,
}

impl FromStr for SideOption {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, String> {
        match text.split_once(':') {
            Some((team, side)) => Ok(SideOption {
                team: Some(
                    team.parse()
                        .map_err(|_| format!("'{team}' in '{text}' is not a team number"))?,
                ),
                side: side.parse()?,
            }),
            None => Ok(SideOption {
                team: None,
                side: text.parse()?,
            }),
        }
    }
}

/// The side of each of `teams` teams: ARM unless an option names another (later options win).
pub fn sides_for(options: &[SideOption], teams: usize) -> Vec<Side> {
    (0..teams)
        .map(|team| {
            options
                .iter()
                .filter(|o| o.team.map_or(true, |t| t == team))
                .map(|o| o.side)
                .next_back()
                .unwrap_or_default()
        })
        .collect()
}

/// A game archive to play.
#[derive(Debug, Clone, PartialEq)]
pub struct GameArchive {
    /// The archive (`.sdz` file or `.sdd` directory).
    pub path: PathBuf,
    /// The game's name and version as start scripts give it (`GameType`).
    pub game_type: String,
    /// The game's short name (modinfo `shortname`), which names its widget config file.
    pub short_name: String,
}

/// Which game a match plays.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum GameChoice {
    /// Our generated 7-unit test game.
    #[default]
    Test,
    /// An installed game archive.
    Archive(GameArchive),
}

impl GameChoice {
    /// The name start scripts give the game.
    pub fn game_type(&self) -> String {
        match self {
            GameChoice::Test => crate::content::game_type(),
            GameChoice::Archive(a) => a.game_type.clone(),
        }
    }

    pub fn is_test(&self) -> bool {
        matches!(self, GameChoice::Test)
    }
}

/// Where game archives are: `$BRAIIN_GAMES_DIR`, else the first `shared/games` found walking up
/// from the working dir, then from this program's dir, then from the source tree it was built from.
pub fn games_dir() -> Result<PathBuf, String> {
    if let Some(dir) = std::env::var_os(GAMES_DIR_ENV) {
        let dir = PathBuf::from(dir);
        return if dir.is_dir() {
            Ok(dir)
        } else {
            Err(format!(
                "{GAMES_DIR_ENV}={} is not a directory",
                dir.display()
            ))
        };
    }
    let mut starts: Vec<PathBuf> = Vec::new();
    starts.extend(std::env::current_dir().ok());
    starts.extend(
        std::env::current_exe()
            .ok()
            .and_then(|e| e.parent().map(Path::to_path_buf)),
    );
    starts.push(PathBuf::from(env!("CARGO_MANIFEST_DIR")));
    find_shared_games(&starts).ok_or_else(|| {
        format!(
            "no games directory: set {GAMES_DIR_ENV}, or put the archives in a `{SHARED_GAMES}` directory \
             beside the repository (searched upwards from {})",
            starts
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )
    })
}

/// The first `<ancestor>/shared/games` directory of any of `starts`, nearest ancestor first.
pub fn find_shared_games(starts: &[PathBuf]) -> Option<PathBuf> {
    starts.iter().find_map(|start| {
        start
            .ancestors()
            .map(|a| a.join(SHARED_GAMES))
            .find(|d| d.is_dir())
    })
}

/// Balanced Annihilation from the games directory.
pub fn ba_archive() -> Result<GameArchive, String> {
    let dir = games_dir()?;
    let path = dir.join(BA_ARCHIVE_FILE);
    if !path.is_file() {
        return Err(format!(
            "Balanced Annihilation ({BA_ARCHIVE_FILE}) is not in {} (set {GAMES_DIR_ENV} to the directory that \
             holds it; see shared/games/README.md)",
            dir.display()
        ));
    }
    read_archive(&path)
}

/// `--game`: `test` (our game), `ba` or a game's name (an archive in the games directory whose
/// modinfo names it), or a path to an `.sdz` archive or `.sdd` directory.
pub fn resolve_game(text: &str) -> Result<GameChoice, String> {
    let lower = text.to_ascii_lowercase();
    if [
        "test",
        "braiinba",
        &crate::content::game_type().to_ascii_lowercase(),
    ]
    .contains(&lower.as_str())
    {
        return Ok(GameChoice::Test);
    }
    let path = Path::new(text);
    let looks_like_path = text.contains('/') || lower.ends_with(".sdz") || lower.ends_with(".sdd");
    if looks_like_path {
        if !path.exists() {
            return Err(format!("game archive {text} does not exist"));
        }
        return read_archive(path).map(GameChoice::Archive);
    }
    if [
        "ba",
        "balanced annihilation",
        &BA_GAME_TYPE.to_ascii_lowercase(),
    ]
    .contains(&lower.as_str())
    {
        return ba_archive().map(GameChoice::Archive);
    }
    // a game by name: the archives in the games directory whose name, short name or file matches
    let dir = games_dir()?;
    let mut names = Vec::new();
    for entry in fs::read_dir(&dir)
        .map_err(|e| format!("cannot read {}: {e}", dir.display()))?
        .flatten()
    {
        let file = entry.path();
        let Ok(archive) = read_archive(&file) else {
            continue;
        };
        let stem = file
            .file_stem()
            .map(|s| s.to_string_lossy().to_ascii_lowercase());
        if archive.game_type.eq_ignore_ascii_case(text)
            || archive.short_name.eq_ignore_ascii_case(text)
            || stem.as_deref() == Some(lower.as_str())
        {
            return Ok(GameChoice::Archive(archive));
        }
        names.push(archive.game_type);
    }
    Err(format!(
        "no game {text:?} in {} (it has: {}); name `test`, `ba`, a game's name or an archive's path",
        dir.display(),
        joined_or(&names, ", ", "none")
    ))
}

/// Reads an archive's `modinfo.lua` for its name, version and short name.
pub fn read_archive(path: &Path) -> Result<GameArchive, String> {
    let text = if path.is_dir() {
        fs::read(path.join("modinfo.lua")).map_err(|e| format!("{}: {e}", path.display()))?
    } else {
        read_zip_entry(path, "modinfo.lua")
            .map_err(|e| format!("{}: {e}", path.display()))?
            .ok_or_else(|| format!("{} has no modinfo.lua", path.display()))?
    };
    let text = String::from_utf8_lossy(&text);
    let name = lua_string_field(&text, "name")
        .ok_or_else(|| format!("{}: modinfo.lua has no name", path.display()))?;
    let version = lua_string_field(&text, "version").unwrap_or_default();
    let short_name = lua_string_field(&text, "shortname").unwrap_or_else(|| name.clone());
    let game_type = if version.is_empty() {
        name
    } else {
        format!("{name} {version}")
    };
    Ok(GameArchive {
        path: path
            .canonicalize()
            .map_err(|e| format!("{}: {e}", path.display()))?,
        game_type,
        short_name,
    })
}

/// The string value of `key = '...'` (or `"..."`) at the top of a Lua table (first match, any
/// case of the key).
fn lua_string_field(text: &str, key: &str) -> Option<String> {
    let lower = text.to_ascii_lowercase();
    let mut from = 0;
    while let Some(at) = lower[from..].find(key) {
        let start = from + at;
        from = start + key.len();
        let before_ok = start == 0
            || !lower.as_bytes()[start - 1].is_ascii_alphanumeric()
                && lower.as_bytes()[start - 1] != b'_';
        let rest = text[from..].trim_start();
        if !before_ok || !rest.starts_with('=') {
            continue;
        }
        let value = rest[1..].trim_start();
        let quote = value.chars().next()?;
        if quote != '\'' && quote != '"' {
            continue;
        }
        let end = value[1..].find(quote)?;
        return Some(value[1..1 + end].to_string());
    }
    None
}

/// One file of a zip archive by its path inside (compared without case), stored or deflated.
pub fn read_zip_entry(zip: &Path, name: &str) -> io::Result<Option<Vec<u8>>> {
    let bytes = fs::read(zip)?;
    let bad = |what: &str| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("not a zip file: {what}"),
        )
    };
    let u16_at = |at: usize| -> io::Result<usize> {
        bytes
            .get(at..at + 2)
            .map(|b| u16::from_le_bytes([b[0], b[1]]) as usize)
            .ok_or_else(|| bad("truncated"))
    };
    let u32_at = |at: usize| -> io::Result<usize> {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
            .ok_or_else(|| bad("truncated"))
    };
    // the end-of-central-directory record: the last signature within the final 64 KiB + 22 bytes
    let search_from = bytes.len().saturating_sub(65_557);
    let eocd = (search_from..bytes.len().saturating_sub(21))
        .rev()
        .find(|&i| bytes[i..i + 4] == [0x50, 0x4b, 0x05, 0x06])
        .ok_or_else(|| bad("no end of central directory"))?;
    let entries = u16_at(eocd + 10)?;
    let mut at = u32_at(eocd + 16)?;
    for _ in 0..entries {
        if bytes.get(at..at + 4) != Some(&[0x50, 0x4b, 0x01, 0x02]) {
            return Err(bad("broken central directory"));
        }
        let method = u16_at(at + 10)?;
        let compressed = u32_at(at + 20)?;
        let size = u32_at(at + 24)?;
        let name_len = u16_at(at + 28)?;
        let extra_len = u16_at(at + 30)?;
        let comment_len = u16_at(at + 32)?;
        let local = u32_at(at + 42)?;
        let entry_name = bytes
            .get(at + 46..at + 46 + name_len)
            .ok_or_else(|| bad("truncated name"))?;
        at += 46 + name_len + extra_len + comment_len;
        if !String::from_utf8_lossy(entry_name).eq_ignore_ascii_case(name) {
            continue;
        }
        let data_at = local + 30 + u16_at(local + 26)? + u16_at(local + 28)?;
        let data = bytes
            .get(data_at..data_at + compressed)
            .ok_or_else(|| bad("truncated data"))?;
        return match method {
            0 => Ok(Some(data.to_vec())),
            8 => {
                let mut out = Vec::with_capacity(size);
                flate2::read::DeflateDecoder::new(data).read_to_end(&mut out)?;
                Ok(Some(out))
            }
            other => Err(io::Error::new(
                io::ErrorKind::Unsupported,
                format!("{name}: zip compression method {other} is not supported"),
            )),
        };
    }
    Ok(None)
}

/// The stats widget's Lua source, with the line tags and period filled in.
pub fn widget_source() -> String {
    WIDGET_TEMPLATE
        .replace("@RESULT_TAG@", RESULT_TAG.trim_end())
        .replace("@PROGRESS_TAG@", PROGRESS_TAG.trim_end())
        .replace("@MAP_TAG@", MAP_TAG.trim_end())
        .replace("@PROGRESS_SECONDS@", &PROGRESS_SECONDS.to_string())
        .replace("@WIDGET_NAME@", WIDGET_NAME)
}

/// Modoptions of an archive game's start script (besides the time limit and speed, which every
/// script has).
pub fn modoptions() -> Vec<(String, String)> {
    [
        ("deathmode", "com"),
        ("mo_allowuserwidgets", "1"),
        ("startmetal", "1000"),
        ("startenergy", "1000"),
        ("mo_armageddontime", "0"),
    ]
    .iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect()
}

/// Our loading screen: nothing drawn; water rendering off before the game's settings load.
const LUA_INTRO: &str = r#"-- brAIIn's headless runs: no loading screen, and no water shader (headless has none).
Spring.SetConfigInt("Water", 0)
Spring.SetConfigInt("bawater", 0)
Spring.SetConfigInt("ReflectiveWater", 0)
"#;

/// Writes what a run of `game` needs into `write_dir`; returns the engine config to pass with
/// `--config`.
pub fn prepare_write_dir(write_dir: &Path, game: &GameArchive) -> io::Result<PathBuf> {
    let games = write_dir.join("games");
    fs::create_dir_all(&games)?;
    let file_name = game.path.file_name().ok_or_else(|| {
        io::Error::new(io::ErrorKind::InvalidInput, "archive path has no file name")
    })?;
    let link = games.join(file_name);
    if fs::symlink_metadata(&link).is_err() {
        #[cfg(unix)]
        let linked = std::os::unix::fs::symlink(&game.path, &link);
        #[cfg(not(unix))]
        let linked: io::Result<()> = Err(io::Error::other("no symlinks"));
        if linked.is_err() {
            if game.path.is_dir() {
                return Err(io::Error::other(format!(
                    "cannot link {} into {}",
                    game.path.display(),
                    games.display()
                )));
            }
            fs::copy(&game.path, &link)?;
        }
    }
    let intro = write_dir.join("LuaIntro");
    fs::create_dir_all(&intro)?;
    fs::write(intro.join("main.lua"), LUA_INTRO)?;
    let widget = write_dir.join(WIDGET_PATH);
    fs::create_dir_all(widget.parent().expect("the widget path has a parent"))?;
    fs::write(&widget, widget_source())?;
    let config_dir = write_dir.join("LuaUI/Config");
    fs::create_dir_all(&config_dir)?;
    fs::write(
        config_dir.join(format!("{}.lua", game.short_name)),
        format!(
            "-- written by braiin match: user widgets allowed, ours enabled\nreturn {{\n  allowUserWidgets = true,\n  \
             order = {{ [\"{WIDGET_NAME}\"] = 1 }},\n  data = {{}},\n}}\n"
        ),
    )?;
    let config = write_dir.join(ENGINE_CONFIG);
    fs::write(
        &config,
        // HangTimeout: on a loaded machine a frame can stall for more than the default 10 s; the
        // watchdog's report then names whatever AI code was running as a crashed AI
        "Water = 0\nReflectiveWater = 0\nbawater = 0\nAdvMapShading = 0\nAdvUnitShading = 0\nHangTimeout = 60\n",
    )?;
    Ok(config)
}

/// Which map to play on.
#[derive(Debug, Clone, PartialEq)]
pub enum MapChoice {
    /// The generated test map.
    Generated(MapSpec),
    /// A generated map of any kind (land, lakes, island, or the test map's plain kind).
    Terrain(TerrainSpec),
    /// A map installed in a data dir, by name; start positions are the map's own.
    Installed(String),
}

/// The generated map's default side length for a game, in squares.
pub fn default_map_size(game: &GameChoice) -> u32 {
    if game.is_test() {
        256
    } else {
        512
    }
}

/// The generated map's default kind for a game: plain for the test game, land for others.
pub fn default_map_kind(game: &GameChoice) -> MapKind {
    if game.is_test() {
        MapKind::Plain
    } else {
        MapKind::Land
    }
}

/// The generated map for `game`: of `kind` and `size` when given, else the game's defaults.
pub fn generated_map(
    game: &GameChoice,
    kind: Option<MapKind>,
    size: Option<u32>,
    seed: u64,
) -> MapChoice {
    let size = size.unwrap_or_else(|| default_map_size(game));
    match kind.unwrap_or_else(|| default_map_kind(game)) {
        // the test map, exactly as it always was
        MapKind::Plain => MapChoice::Generated(MapSpec { size, seed }),
        kind => MapChoice::Terrain(TerrainSpec { kind, size, seed }),
    }
}

/// `items` joined with `separator`, or `none` when there are none (for error messages).
pub(crate) fn joined_or<S: std::borrow::Borrow<str>>(
    items: &[S],
    separator: &str,
    none: &str,
) -> String {
    if items.is_empty() {
        none.to_string()
    } else {
        items.join(separator)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sides_parse_and_apply_per_team() {
        let opts: Vec<SideOption> = ["core", "1:ARM"]
            .iter()
            .map(|s| s.parse().unwrap())
            .collect();
        assert_eq!(sides_for(&opts, 3), vec![Side::Core, Side::Arm, Side::Core]);
        assert_eq!(sides_for(&[], 2), vec![Side::Arm, Side::Arm]);
        assert!("x:ARM".parse::<SideOption>().is_err());
        assert!("GDI".parse::<SideOption>().is_err());
        assert_eq!(Side::Core.to_string(), "CORE");
    }

    #[test]
    fn modinfo_fields_are_read() {
        let text =
            "return {\n  name='Balanced Annihilation',\n  description='Balanced Annihilation',\n  \
                    shortname='BA',\n  version=\"V15.8.2\",\n  shortGame='BA',\n}\n";
        assert_eq!(
            lua_string_field(text, "name").as_deref(),
            Some("Balanced Annihilation")
        );
        assert_eq!(lua_string_field(text, "shortname").as_deref(), Some("BA"));
        assert_eq!(
            lua_string_field(text, "version").as_deref(),
            Some("V15.8.2")
        );
        assert_eq!(lua_string_field(text, "mutator"), None);
    }

    #[test]
    fn games_dir_is_found_above_a_start() {
        let root = tempfile::tempdir().unwrap();
        let games = root.path().join(SHARED_GAMES);
        fs::create_dir_all(&games).unwrap();
        let deep = root.path().join("repo/target/release");
        fs::create_dir_all(&deep).unwrap();
        assert_eq!(find_shared_games(&[deep]), Some(games));
        let elsewhere = tempfile::tempdir().unwrap();
        assert_eq!(find_shared_games(&[elsewhere.path().to_path_buf()]), None);
    }

    /// A zip with one stored and one deflated file, written here byte by byte.
    fn tiny_zip(dir: &Path) -> PathBuf {
        use std::io::Write;
        let files: [(&str, &[u8], bool); 2] = [
            ("a.txt", b"stored text", false),
            (
                "ModInfo.lua",
                b"return { name = 'Tiny', version = '2', shortname = 'TY' }",
                true,
            ),
        ];
        let mut out = Vec::new();
        let mut central = Vec::new();
        for (name, data, deflate) in files {
            let body = if deflate {
                let mut enc =
                    flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::default());
                enc.write_all(data).unwrap();
                enc.finish().unwrap()
            } else {
                data.to_vec()
            };
            let method: u16 = if deflate { 8 } else { 0 };
            let offset = out.len() as u32;
            let mut local = vec![0x50, 0x4b, 0x03, 0x04, 20, 0, 0, 0];
            local.extend_from_slice(&method.to_le_bytes());
            local.extend_from_slice(&[0; 8]); // time, date, crc (not checked)
            local.extend_from_slice(&(body.len() as u32).to_le_bytes());
            local.extend_from_slice(&(data.len() as u32).to_le_bytes());
            local.extend_from_slice(&(name.len() as u16).to_le_bytes());
            local.extend_from_slice(&0u16.to_le_bytes());
            local.extend_from_slice(name.as_bytes());
            out.extend_from_slice(&local);
            out.extend_from_slice(&body);
            let mut c = vec![0x50, 0x4b, 0x01, 0x02, 20, 0, 20, 0, 0, 0];
            c.extend_from_slice(&method.to_le_bytes());
            c.extend_from_slice(&[0; 8]);
            c.extend_from_slice(&(body.len() as u32).to_le_bytes());
            c.extend_from_slice(&(data.len() as u32).to_le_bytes());
            c.extend_from_slice(&(name.len() as u16).to_le_bytes());
            c.extend_from_slice(&[0; 12]); // extra, comment, disk, attributes
            c.extend_from_slice(&offset.to_le_bytes());
            c.extend_from_slice(name.as_bytes());
            central.extend_from_slice(&c);
        }
        let cd_at = out.len() as u32;
        out.extend_from_slice(&central);
        out.extend_from_slice(&[0x50, 0x4b, 0x05, 0x06, 0, 0, 0, 0, 2, 0, 2, 0]);
        out.extend_from_slice(&(central.len() as u32).to_le_bytes());
        out.extend_from_slice(&cd_at.to_le_bytes());
        out.extend_from_slice(&[0, 0]);
        let path = dir.join("tiny.sdz");
        fs::write(&path, out).unwrap();
        path
    }

    #[test]
    fn a_zip_archive_names_its_game() {
        let dir = tempfile::tempdir().unwrap();
        let zip = tiny_zip(dir.path());
        assert_eq!(
            read_zip_entry(&zip, "a.txt").unwrap().as_deref(),
            Some(&b"stored text"[..])
        );
        assert_eq!(read_zip_entry(&zip, "missing.lua").unwrap(), None);
        let archive = read_archive(&zip).unwrap();
        assert_eq!(archive.game_type, "Tiny 2");
        assert_eq!(archive.short_name, "TY");
        assert_eq!(
            resolve_game(zip.to_str().unwrap()).unwrap(),
            GameChoice::Archive(archive)
        );
        assert_eq!(resolve_game("test").unwrap(), GameChoice::Test);
        assert!(resolve_game("/no/such/game.sdz").is_err());
    }

    #[test]
    fn the_widget_carries_the_summary_tags() {
        let source = widget_source();
        assert!(!source.contains('@'), "a field was not filled in");
        assert!(source.contains(&format!("\"{}\"", RESULT_TAG.trim_end())));
        assert!(source.contains(&format!("\"{}\"", PROGRESS_TAG.trim_end())));
        assert!(source.contains(&format!("\"{}\"", MAP_TAG.trim_end())));
        assert!(source.contains(&format!("name = \"{WIDGET_NAME}\"")));
    }

    #[test]
    fn the_write_dir_gets_the_compatibility_files() {
        let dir = tempfile::tempdir().unwrap();
        let zip = tiny_zip(dir.path());
        let archive = read_archive(&zip).unwrap();
        let wd = dir.path().join("run");
        let config = prepare_write_dir(&wd, &archive).unwrap();
        assert!(fs::read_to_string(config).unwrap().contains("Water = 0"));
        assert!(wd.join("games/tiny.sdz").exists());
        assert!(fs::read_to_string(wd.join("LuaIntro/main.lua"))
            .unwrap()
            .contains("\"Water\", 0"));
        let widget_config = fs::read_to_string(wd.join("LuaUI/Config/TY.lua")).unwrap();
        assert!(widget_config.contains("allowUserWidgets = true"));
        assert!(widget_config.contains(WIDGET_NAME));
        assert!(wd.join(WIDGET_PATH).is_file());
        // a second run into the same dir keeps working
        prepare_write_dir(&wd, &archive).unwrap();
    }
}
