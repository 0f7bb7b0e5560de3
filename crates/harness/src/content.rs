//! The generated test game (`games/BraiinBA.sdd`) and map (`maps/BraiinMap_256.sdd`) in a Spring data
//! directory. The Lua sources of the game live in `crates/harness/content/game/`; the models are written here.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::map;
use braiin_sim::testgame::{MapLayout, MapSpec};

pub use braiin_sim::testgame::{game_type, GAME_NAME, GAME_VERSION};
/// The side every team plays (gamedata/sidedata.lua).
pub const SIDE: &str = "Arm";

/// Unit def names of the game, as the engine and AIs see them.
pub const UNIT_NAMES: [&str; 7] = [
    "commander",
    "conkbot",
    "lightkbot",
    "kbotlab",
    "mex",
    "solar",
    "llt",
];

/// The game's Lua and text files: (path inside the archive, contents).
const GAME_FILES: [(&str, &str); 7] = [
    (
        "LuaRules/main.lua",
        concat!(
            include_str!("../content/json.lua"),
            include_str!("../content/game/LuaRules/main.lua")
        ),
    ),
    (
        "LuaRules/draw.lua",
        include_str!("../content/game/LuaRules/draw.lua"),
    ),
    (
        "units/tier1.lua",
        include_str!("../content/game/units/tier1.lua"),
    ),
    (
        "weapons/tier1.lua",
        include_str!("../content/game/weapons/tier1.lua"),
    ),
    (
        "gamedata/movedefs.lua",
        include_str!("../content/game/gamedata/movedefs.lua"),
    ),
    (
        "gamedata/sidedata.lua",
        include_str!("../content/game/gamedata/sidedata.lua"),
    ),
    ("modinfo.lua", include_str!("../content/game/modinfo.lua")),
];

/// Box sizes of the unit models (width, height, depth in elmos), matching the footprints.
const MODELS: [(&str, f32, f32, f32); 7] = [
    ("commander", 14.0, 22.0, 14.0),
    ("conkbot", 12.0, 14.0, 12.0),
    ("lightkbot", 10.0, 12.0, 10.0),
    ("kbotlab", 44.0, 24.0, 44.0),
    ("mex", 22.0, 10.0, 22.0),
    ("solar", 30.0, 8.0, 30.0),
    ("llt", 14.0, 30.0, 14.0),
];

/// Generated content in a data directory.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Content {
    /// The data directory holding `games/` and `maps/`.
    pub data_dir: PathBuf,
    /// The game as start scripts name it (`GameType`): name and version.
    pub game: String,
    /// The generated map.
    pub map: MapLayout,
}

/// Writes the test game and the default test map into `data_dir`.
pub fn generate_content(data_dir: &Path) -> io::Result<Content> {
    generate_content_with_map(data_dir, &MapSpec::default())
}

/// Writes the test game and a map made to `spec` into `data_dir`.
pub fn generate_content_with_map(data_dir: &Path, spec: &MapSpec) -> io::Result<Content> {
    write_game(&data_dir.join("games"))?;
    let map = map::write_map(&data_dir.join("maps"), spec)?;
    Ok(Content {
        data_dir: data_dir.to_path_buf(),
        game: game_type(),
        map,
    })
}

/// Writes `<games_dir>/BraiinBA.sdd` and returns its path.
pub fn write_game(games_dir: &Path) -> io::Result<PathBuf> {
    let dir = games_dir.join(format!("{GAME_NAME}.sdd"));
    for (path, text) in GAME_FILES {
        let file = dir.join(path);
        fs::create_dir_all(file.parent().expect("archive paths have a parent"))?;
        fs::write(file, text)?;
    }
    let models = dir.join("objects3d");
    fs::create_dir_all(&models)?;
    for (name, w, h, d) in MODELS {
        fs::write(
            models.join(format!("{name}.s3o")),
            crate::s3o::box_model(w, h, d),
        )?;
    }
    Ok(dir)
}

/// AAI reads a per-game configuration from `AI/Skirmish/AAI/<version>/cfg/mod/<game>.cfg` in any data
/// dir; without one it does nothing. Writes ours under `data_dir`.
pub fn write_aai_config(data_dir: &Path, aai_version: &str) -> io::Result<PathBuf> {
    let dir = data_dir
        .join("AI/Skirmish/AAI")
        .join(aai_version)
        .join("cfg/mod");
    fs::create_dir_all(&dir)?;
    let file = dir.join(format!("{}.cfg", aai_file_name(&game_type())));
    fs::write(&file, include_str!("../content/aai.cfg"))?;
    Ok(file)
}

/// AAI's file name for a game: characters other than letters, digits, '-' and '.' become '_'.
fn aai_file_name(game: &str) -> String {
    game.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_unit_has_a_model_and_a_def() {
        let units = GAME_FILES
            .iter()
            .find(|(p, _)| *p == "units/tier1.lua")
            .unwrap()
            .1;
        for name in UNIT_NAMES {
            assert!(MODELS.iter().any(|m| m.0 == name), "{name} has no model");
            assert!(
                units.contains(&format!("\n  {name} = ")),
                "{name} has no unit def"
            );
            assert!(
                units.contains(&format!("objectname = \"{name}.s3o\"")),
                "{name} model name"
            );
        }
    }

    #[test]
    fn aai_names_files_with_underscores() {
        assert_eq!(aai_file_name("BraiinBA 1"), "BraiinBA_1");
    }
}
